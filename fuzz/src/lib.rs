//! The fuzz targets' checks (`checks`), shared by the libFuzzer binaries in
//! `fuzz_targets/` and the stable test `tests/tests/fuzz_inputs.rs`.

pub mod checks;
