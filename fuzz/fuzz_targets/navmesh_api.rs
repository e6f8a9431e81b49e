//! The walker's navigation mesh on arbitrary small triangle sets, and its
//! paths laid on the faces (`checks::navmesh_api`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::navmesh_api(data));
