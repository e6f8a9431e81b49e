//! TOML character profiles (no folder: `forbidden_file` is refused).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use planner::character::Profiles;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(p) = Profiles::from_toml(text, Path::new("f.toml"), None)
    {
        for name in p.names() {
            let c = p.get(name).expect("listed");
            assert!(c.size.is_finite() && c.size.min_element() > 0.0);
            assert!(c.speed.is_finite() && c.speed > 0.0);
        }
    }
});
