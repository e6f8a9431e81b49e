//! GLB and glTF bytes through the importer (no folder: external buffers
//! are refused); a loaded scene is also built into both octrees.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use octree_core::{LinearOctree, LoadOptions, OccupancyParams, TriangleParams, load_slice};

fuzz_target!(|data: &[u8]| {
    let name = if data.starts_with(b"glTF") { "f.glb" } else { "f.gltf" };
    if let Ok(scene) = load_slice(data, Path::new(name), None, &LoadOptions::default()) {
        let cell = scene.bounds().extent().max_element().max(1e-3) / 16.0;
        if let Ok(tree) = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(cell)) {
            assert!(tree.validate().is_ok());
        }
        if let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default()) {
            assert!(tree.validate().is_ok());
        }
    }
});
