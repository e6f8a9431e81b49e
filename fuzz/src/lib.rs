//! The fuzz targets' checks (`checks`, and `navmesh_check` for the
//! navigation mesh), shared by the libFuzzer binaries in `fuzz_targets/`
//! and the stable test `tests/tests/fuzz_inputs.rs`.

pub mod checks;
pub mod navmesh_check;
