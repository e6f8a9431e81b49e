//! Saved octree files: checks, decoding, and queries on what decodes
//! (`checks::saved_octree`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::checks;

fuzz_target!(|data: &[u8]| checks::saved_octree(data));
