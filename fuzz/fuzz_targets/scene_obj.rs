//! OBJ text through the importer (no folder: no .mtl files are read).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use octree_core::{LinearOctree, LoadOptions, TriangleParams, load_slice};

fuzz_target!(|data: &[u8]| {
    if let Ok(scene) = load_slice(data, Path::new("f.obj"), None, &LoadOptions::default())
        && let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default())
    {
        assert!(tree.validate().is_ok());
    }
});
