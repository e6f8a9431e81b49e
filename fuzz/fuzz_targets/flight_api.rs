//! The flight planner's API with arbitrary numbers (`checks::flight_api`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::flight_api(data));
