//! The surface planner's API with arbitrary numbers; every returned path
//! must pass `check_path` (`checks::surface_api`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::surface_api(data));
