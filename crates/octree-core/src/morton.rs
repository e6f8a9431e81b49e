//! Morton keys: locational codes of octree cells.
//!
//! A key is a `u64` holding a sentinel bit followed by three bits a level
//! (`x` in the lowest bit of each triple, then `y`, then `z`), so the root is
//! `1` and a cell at level 21 uses all 64 bits. The octal digits after the
//! sentinel are the paper's octal code: the path of octants from the root.

use std::cmp::Ordering;
use std::fmt;

use glam::UVec3;

/// The deepest level a key can address.
pub const MAX_LEVEL: u8 = 21;

/// Bits of the x coordinate in a dilated code (every third bit).
const X_BITS: u64 = 0x1249_2492_4924_9249;

/// Spreads the low 21 bits of `v` to every third bit.
#[must_use]
#[inline]
pub fn dilate(v: u32) -> u64 {
    let mut x = u64::from(v) & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & X_BITS;
    x
}

/// Gathers every third bit of `x` (from bit 0) into the low 21 bits.
#[must_use]
#[inline]
pub fn undilate(x: u64) -> u32 {
    let mut x = x & X_BITS;
    x = (x ^ (x >> 2)) & 0x10c3_0c30_c30c_30c3;
    x = (x ^ (x >> 4)) & 0x100f_00f0_0f00_f00f;
    x = (x ^ (x >> 8)) & 0x001f_0000_ff00_00ff;
    x = (x ^ (x >> 16)) & 0x001f_0000_0000_ffff;
    x = (x ^ (x >> 32)) & 0x1f_ffff;
    x as u32
}

/// Interleaves three 21-bit coordinates into a 63-bit Morton code.
#[must_use]
#[inline]
pub fn encode(cell: UVec3) -> u64 {
    dilate(cell.x) | (dilate(cell.y) << 1) | (dilate(cell.z) << 2)
}

/// The coordinates of a 63-bit Morton code.
#[must_use]
#[inline]
pub fn decode(code: u64) -> UVec3 {
    UVec3::new(undilate(code), undilate(code >> 1), undilate(code >> 2))
}

/// The locational code of one octree cell. See the module docs for the bit
/// layout. Ordered along the Morton curve: by the first deepest-level cell
/// the key covers, then ancestors before descendants.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct MortonKey(u64);

impl MortonKey {
    /// The root cell.
    pub const ROOT: Self = Self(1);

    /// A key from its raw bits; `None` unless it has a sentinel bit at a
    /// multiple of three, at most `3 * MAX_LEVEL`.
    #[must_use]
    pub fn from_raw(raw: u64) -> Option<Self> {
        if raw == 0 || !raw.ilog2().is_multiple_of(3) {
            return None;
        }
        Some(Self(raw))
    }

    /// The raw bits.
    #[must_use]
    pub fn raw(self) -> u64 {
        self.0
    }

    /// The cell at `level` with integer coordinates `cell` (each below
    /// `2^level`); `None` when out of range.
    #[must_use]
    pub fn from_cell(level: u8, cell: UVec3) -> Option<Self> {
        if level > MAX_LEVEL || cell.max_element() >= 1u32 << level {
            return None;
        }
        Some(Self((1u64 << (3 * u32::from(level))) | encode(cell)))
    }

    /// Depth below the root (the root is level 0).
    #[must_use]
    pub fn level(self) -> u8 {
        (self.0.ilog2() / 3) as u8
    }

    /// The Morton code without the sentinel (3 bits a level).
    #[must_use]
    pub fn code(self) -> u64 {
        self.0 ^ (1u64 << (3 * u32::from(self.level())))
    }

    /// Integer coordinates of the cell at its level.
    #[must_use]
    pub fn cell(self) -> UVec3 {
        decode(self.code())
    }

    /// The enclosing cell, `None` for the root.
    #[must_use]
    pub fn parent(self) -> Option<Self> {
        (self.0 > 1).then_some(Self(self.0 >> 3))
    }

    /// The ancestor at `level` (itself at its own level), `None` when
    /// `level` is deeper than the key.
    #[must_use]
    pub fn ancestor(self, level: u8) -> Option<Self> {
        let own = self.level();
        (level <= own).then(|| Self(self.0 >> (3 * u32::from(own - level))))
    }

    /// Child `octant` (0..8: bit 0 is +x, bit 1 +y, bit 2 +z); `None` at
    /// the deepest level or for an octant above 7.
    #[must_use]
    pub fn child(self, octant: u8) -> Option<Self> {
        (self.level() < MAX_LEVEL && octant < 8).then(|| Self((self.0 << 3) | u64::from(octant)))
    }

    /// The octant of this cell in its parent (its last octal digit).
    #[must_use]
    pub fn octant(self) -> u8 {
        (self.0 & 7) as u8
    }

    /// The paper's octal code: one digit a level from the root (empty for
    /// the root).
    #[must_use]
    pub fn octal_code(self) -> String {
        let level = self.level();
        (0..level)
            .map(|i| {
                let digit = (self.0 >> (3 * u32::from(level - 1 - i))) & 7;
                char::from(b'0' + digit as u8)
            })
            .collect()
    }

    /// Whether `other` is this cell or inside it.
    #[must_use]
    pub fn contains(self, other: Self) -> bool {
        other
            .ancestor(self.level())
            .is_some_and(|ancestor| ancestor == self)
    }

    /// The cells of the deepest level this key covers, as a half-open range
    /// of Morton codes at [`MAX_LEVEL`]: its position on the curve.
    #[must_use]
    pub fn curve_range(self) -> std::ops::Range<u64> {
        let shift = 3 * u32::from(MAX_LEVEL - self.level());
        let start = self.code() << shift;
        start..start + (1u64 << shift)
    }

    /// The first deepest-level curve position inside the cell: the start
    /// of [`MortonKey::curve_range`], with a shift and a mask (the sentinel
    /// bit moves to bit 63 and is dropped).
    #[must_use]
    #[inline]
    pub fn curve_start(self) -> u64 {
        (self.0 << (63 - self.0.ilog2())) & (u64::MAX >> 1)
    }

    /// The cell at `level` that holds the deepest-level curve position
    /// `index`.
    #[must_use]
    pub fn from_curve(index: u64, level: u8) -> Self {
        let level = level.min(MAX_LEVEL);
        let code = (index & ((1u64 << 63) - 1)) >> (3 * u32::from(MAX_LEVEL - level));
        Self((1u64 << (3 * u32::from(level))) | code)
    }

    /// The same-size neighbour offset by `delta` cells (each component in
    /// `-1..=1`), computed on the dilated code without decoding; `None`
    /// outside the root cube.
    #[must_use]
    pub fn neighbor(self, delta: [i8; 3]) -> Option<Self> {
        let level = u32::from(self.level());
        let used = (1u64 << (3 * level)) - 1;
        let mut code = self.code();
        for (axis, &d) in delta.iter().enumerate() {
            let mask = (X_BITS << axis) & used;
            let bits = code & mask;
            let moved = match d {
                0 => continue,
                1 if bits == mask => return None,
                1 => ((bits | !mask).wrapping_add(1)) & mask,
                -1 if bits == 0 => return None,
                -1 => bits.wrapping_sub(1) & mask,
                _ => return None,
            };
            code = (code & !mask) | moved;
        }
        Some(Self((1u64 << (3 * level)) | code))
    }
}

impl Ord for MortonKey {
    fn cmp(&self, other: &Self) -> Ordering {
        self.curve_range()
            .start
            .cmp(&other.curve_range().start)
            .then(self.level().cmp(&other.level()))
    }
}

impl PartialOrd for MortonKey {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Debug for MortonKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "MortonKey(level {}, '{}')",
            self.level(),
            self.octal_code()
        )
    }
}

/// The 26 offsets to face (6), edge (12) and corner (8) neighbours.
pub fn neighbor_offsets() -> impl Iterator<Item = [i8; 3]> {
    (0..27)
        .map(|i| {
            [
                (i % 3) as i8 - 1,
                ((i / 3) % 3) as i8 - 1,
                (i / 9) as i8 - 1,
            ]
        })
        .filter(|d| *d != [0, 0, 0])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The naive key: digits appended one level at a time from coordinates.
    fn naive(level: u8, cell: UVec3) -> u64 {
        let mut key = 1u64;
        for l in (0..level).rev() {
            let bit = |v: u32| u64::from((v >> l) & 1);
            key = (key << 3) | bit(cell.x) | (bit(cell.y) << 1) | (bit(cell.z) << 2);
        }
        key
    }

    #[test]
    fn every_cell_of_small_grids_round_trips() {
        for level in 0..=4u8 {
            let n = 1u32 << level;
            for x in 0..n {
                for y in 0..n {
                    for z in 0..n {
                        let cell = UVec3::new(x, y, z);
                        let key = MortonKey::from_cell(level, cell).unwrap();
                        assert_eq!(key.raw(), naive(level, cell));
                        assert_eq!(key.level(), level);
                        assert_eq!(key.cell(), cell);
                        assert_eq!(MortonKey::from_raw(key.raw()), Some(key));
                        if let Some(parent) = key.parent() {
                            assert_eq!(parent.cell(), cell / 2);
                            assert_eq!(parent.child(key.octant()), Some(key));
                            assert!(parent.contains(key) && !key.contains(parent));
                        }
                        assert_eq!(key.octal_code().len(), usize::from(level));
                        let range = key.curve_range();
                        assert_eq!(key.curve_start(), range.start);
                        assert_eq!(MortonKey::from_curve(range.start, level), key);
                        assert_eq!(MortonKey::from_curve(range.end - 1, level), key);
                    }
                }
            }
            assert!(MortonKey::from_cell(level, UVec3::new(n, 0, 0)).is_none());
        }
    }

    #[test]
    fn curve_start_at_the_deepest_levels() {
        let n = (1u32 << MAX_LEVEL) - 1;
        for level in [MAX_LEVEL - 1, MAX_LEVEL] {
            for cell in [
                UVec3::ZERO,
                UVec3::splat(n >> (MAX_LEVEL - level)),
                UVec3::new(5, 0, 9),
            ] {
                let key = MortonKey::from_cell(level, cell).unwrap();
                assert_eq!(key.curve_start(), key.curve_range().start);
            }
        }
        assert_eq!(MortonKey::ROOT.curve_start(), 0);
    }

    #[test]
    fn neighbors_match_decoded_arithmetic() {
        for level in 1..=3u8 {
            let n = 1i64 << level;
            for raw_cell in 0..(1u32 << (3 * level)) {
                let key = MortonKey::from_cell(level, decode(u64::from(raw_cell))).unwrap();
                let c = key.cell().as_i64vec3();
                for d in neighbor_offsets() {
                    let target = c + glam::I64Vec3::new(d[0].into(), d[1].into(), d[2].into());
                    let inside = target.min_element() >= 0 && target.max_element() < n;
                    let expected =
                        inside.then(|| MortonKey::from_cell(level, target.as_uvec3()).unwrap());
                    assert_eq!(key.neighbor(d), expected, "{key:?} {d:?}");
                }
            }
        }
        // Deepest level, far corner.
        let far = MortonKey::from_cell(MAX_LEVEL, UVec3::splat((1 << 21) - 1)).unwrap();
        assert_eq!(far.raw(), u64::MAX);
        assert!(far.neighbor([1, 0, 0]).is_none());
        assert_eq!(
            far.neighbor([-1, -1, -1]).unwrap().cell(),
            UVec3::splat((1 << 21) - 2)
        );
        assert_eq!(neighbor_offsets().count(), 26);
    }

    #[test]
    fn dilation_round_trips_on_random_values() {
        let mut x = 0x1234_5678_9abc_def0u64;
        for _ in 0..10_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v =
                UVec3::new(x as u32, (x >> 21) as u32, (x >> 42) as u32) & UVec3::splat(0x1f_ffff);
            assert_eq!(decode(encode(v)), v);
            assert_eq!(encode(v), naive(21, v) ^ (1 << 63));
        }
    }

    #[test]
    fn order_follows_the_curve() {
        let root = MortonKey::ROOT;
        let a = root.child(0).unwrap();
        let a7 = a.child(7).unwrap();
        let b = root.child(1).unwrap();
        assert!(root < a && a < a7 && a7 < b);
        assert_eq!(a7.octal_code(), "07");
        assert!(MortonKey::from_raw(0b10).is_none());
        assert!(MortonKey::from_raw(0).is_none());
    }
}
