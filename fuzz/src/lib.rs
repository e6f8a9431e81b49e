//! The fuzz targets' checks (`checks`, `navmesh_check` for the
//! navigation mesh, `edits_check` for scene edits), shared by the libFuzzer binaries in `fuzz_targets/`
//! and the stable test `tests/tests/fuzz_inputs.rs`.

pub mod checks;
pub mod edits_check;
pub mod navmesh_check;
