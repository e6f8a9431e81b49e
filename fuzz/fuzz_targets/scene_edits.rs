//! Scene edits from an edits file's TOML or bytes (`edits_check::scene_edits`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use octree_paths_fuzz::edits_check;

fuzz_target!(|data: &[u8]| edits_check::scene_edits(data));
