//! Helpers for the cross-crate tests: the shared assets, small generated
//! scenes and a seeded random generator.

use std::path::PathBuf;

/// The shared asset folder (`SHARED_ASSETS`, else
/// `<workspace>/../shared/assets`), or `None` with a printed note when it is
/// missing. With `REQUIRE_SHARED_ASSETS=1` (as in CI) a missing folder fails
/// the test instead.
#[must_use]
pub fn shared_assets() -> Option<PathBuf> {
    let dir = std::env::var_os("SHARED_ASSETS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/assets"),
        PathBuf::from,
    );
    if dir.join("README.md").is_file() {
        return Some(dir);
    }
    assert!(
        std::env::var("REQUIRE_SHARED_ASSETS").as_deref() != Ok("1"),
        "REQUIRE_SHARED_ASSETS=1 but the shared assets are not at {} (set SHARED_ASSETS)",
        dir.display()
    );
    eprintln!(
        "note: skipping, shared assets not found at {} (set SHARED_ASSETS)",
        dir.display()
    );
    None
}

/// `SplitMix64`: a tiny seeded generator, the same sequence everywhere.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// A GLB file from a JSON document and a binary chunk (both padded here).
#[must_use]
pub fn glb(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(json).expect("JSON serialises");
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    out
}
