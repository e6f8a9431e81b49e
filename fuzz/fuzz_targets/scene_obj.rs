//! OBJ text through the importer (`checks::scene_obj`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::scene_obj(data));
