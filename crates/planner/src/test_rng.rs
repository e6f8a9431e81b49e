//! Seeded numbers for unit tests (xorshift64): the same on every run and
//! platform.

/// Numbers uniform in `[0, 1)`, the sequence set by `seed`.
pub(crate) fn units(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}
