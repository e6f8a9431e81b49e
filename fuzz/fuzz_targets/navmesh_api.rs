//! The walker's navigation mesh on arbitrary small triangle sets, and its
//! paths laid on the faces (`navmesh_check::navmesh_api`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::navmesh_check;

fuzz_target!(|data: &[u8]| navmesh_check::navmesh_api(data));
