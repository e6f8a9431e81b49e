//! Saved octree files: checks, decoding, and queries on what decodes.
#![no_main]

use std::path::Path;

use glam::Vec3;
use libfuzzer_sys::fuzz_target;
use planner::store::decode;

fuzz_target!(|data: &[u8]| {
    // Most inputs stop at the checksum; the fuzzer also reaches past it
    // because the checksum is of the input itself when it ends with one.
    if let Ok(stored) = decode(Path::new("f.octree"), data.to_vec())
        && let Ok(tree) = stored.octree(100)
    {
        let root = tree.root();
        let c = root.min + Vec3::splat(root.size * 0.5);
        let _ = tree.locate(c);
        let _ = tree.segment_leaves(root.min, root.min + Vec3::splat(root.size));
        let _ = tree.leaf_stats();
    }
});
