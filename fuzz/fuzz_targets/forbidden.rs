//! The paper's forbidden-objects text format, and its glob matching.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use planner::forbidden::{glob_match, parse_forbidden};

fuzz_target!(|data: &[u8]| {
    if let Ok(names) = parse_forbidden(data, Path::new("f.txt")) {
        for n in &names {
            assert!(!n.is_empty());
            // Every pattern matches itself once its globs are taken literally
            // or not: never a panic either way.
            let _ = glob_match(n, n);
            let _ = glob_match(n, "tree-01");
        }
    }
});
