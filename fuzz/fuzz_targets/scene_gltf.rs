//! GLB and glTF bytes through the importer and both octree builds
//! (`checks::scene_gltf`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::scene_gltf(data));
