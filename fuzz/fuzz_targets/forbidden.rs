//! The paper's forbidden-objects text format, and its glob matching
//! (`checks::forbidden`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::forbidden(data));
