//! Helpers shared by the benchmarks: where the shared assets are.

use std::path::PathBuf;

/// The shared asset folder: `SHARED_ASSETS`, else `<workspace>/../shared/assets`.
#[must_use]
pub fn shared_assets() -> PathBuf {
    std::env::var_os("SHARED_ASSETS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/assets"),
        PathBuf::from,
    )
}
