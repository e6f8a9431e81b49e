//! TOML character profiles (`checks::profiles`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::profiles(data));
