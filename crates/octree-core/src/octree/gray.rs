//! The gray leaves of a linear octree, in one of two layouts: sorted keys
//! (leaves of any levels, as the triangle octree's and the paper's
//! sampled octrees have them) or, when every gray leaf has one level of
//! two or more, the 4x4x4 block masks of [`Blocks`]. Look-ups give the
//! same answers in both.

use std::ops::Range;

use super::Leaf;
use super::blocks::{BlockKeys, Blocks};
use super::leaves::{CURVE_END, coarsest_in_gap, partition_from};
use crate::morton::{MAX_LEVEL, MortonKey};

/// The raw key of the cell at `level` holding the deepest-level curve
/// position `position`: for keys of that level, `key.raw() <= this`
/// exactly when `key.curve_start() <= position`.
fn raw_at_level(position: u64, level: u8) -> u64 {
    let level = u32::from(level);
    (position >> (3 * (u32::from(MAX_LEVEL) - level))) | (1u64 << (3 * level))
}

/// Gray leaves as sorted, disjoint keys.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct SortedKeys {
    keys: Vec<MortonKey>,
    /// The level every key has, when they all have one: then the raw keys
    /// order like the curve, and look-ups compare them directly.
    level: Option<u8>,
}

impl SortedKeys {
    pub(crate) fn new(keys: Vec<MortonKey>) -> Self {
        let level = keys
            .first()
            .map(|k| k.level())
            .filter(|&level| keys.iter().all(|k| k.level() == level));
        Self { keys, level }
    }

    /// Index of the gray leaf whose curve range holds `position`, or the
    /// index where such a leaf would be inserted (as `Err`).
    pub(crate) fn search(&self, position: u64) -> Result<usize, usize> {
        let i = match self.level {
            Some(level) => {
                let target = raw_at_level(position, level);
                self.keys.partition_point(|k| k.raw() <= target)
            }
            None => self.keys.partition_point(|k| k.curve_start() <= position),
        };
        self.found_at(i, position)
    }

    /// The search's answer from the partition point `i` (the number of
    /// gray leaves that start at or before `position`).
    fn found_at(&self, i: usize, position: u64) -> Result<usize, usize> {
        if i > 0 && position < self.keys[i - 1].curve_range().end {
            Ok(i - 1)
        } else {
            Err(i)
        }
    }

    /// [`SortedKeys::search`] started from index `hint` (the answer of a
    /// nearby position): an exponential search outwards from it, then a
    /// binary one, so a walk from cell to neighbouring cell touches a few
    /// nearby keys instead of the whole array's binary search. The answer
    /// is the same for every hint.
    pub(crate) fn search_near(&self, position: u64, hint: usize) -> Result<usize, usize> {
        let i = match self.level {
            Some(level) => {
                let target = raw_at_level(position, level);
                partition_from(self.keys.len(), hint, |i| self.keys[i].raw() <= target)
            }
            None => partition_from(self.keys.len(), hint, |i| {
                self.keys[i].curve_start() <= position
            }),
        };
        self.found_at(i, position)
    }

    /// The leaf holding `position` and its gap, from the answer of
    /// [`SortedKeys::search`] (or [`SortedKeys::search_near`]).
    pub(crate) fn leaf_and_gap_from(
        &self,
        found: Result<usize, usize>,
        position: u64,
    ) -> (Leaf, Range<u64>) {
        match found {
            Ok(i) => (
                Leaf {
                    key: self.keys[i],
                    gray: Some(i as u32),
                },
                0..0,
            ),
            Err(i) => {
                let lo = if i == 0 {
                    0
                } else {
                    self.keys[i - 1].curve_range().end
                };
                let hi = self
                    .keys
                    .get(i)
                    .map_or(CURVE_END, |k| k.curve_range().start);
                let gap = lo..hi;
                let key = coarsest_in_gap(position, &gap);
                (Leaf { key, gray: None }, gap)
            }
        }
    }
}

/// The gray leaves of a [`super::LinearOctree`] (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Gray {
    /// Sorted keys.
    Keys(SortedKeys),
    /// Block masks: every gray leaf has the blocks' level.
    Blocks(Blocks),
}

impl Gray {
    /// The layout for sorted, disjoint `keys`: blocks when they share a
    /// level of two or more (and fit `u32` indices), else the keys.
    pub(crate) fn from_keys(keys: Vec<MortonKey>) -> Self {
        let keys = SortedKeys::new(keys);
        match keys.level.and_then(|level| Blocks::new(&keys.keys, level)) {
            Some(blocks) => Self::Blocks(blocks),
            None => Self::Keys(keys),
        }
    }

    /// The block masks, when the gray leaves are stored as blocks.
    pub(crate) fn blocks(&self) -> Option<&Blocks> {
        match self {
            Self::Blocks(b) => Some(b),
            Self::Keys(_) => None,
        }
    }

    /// The number of gray leaves.
    pub(crate) fn len(&self) -> usize {
        match self {
            Self::Keys(k) => k.keys.len(),
            Self::Blocks(b) => b.len(),
        }
    }

    /// The level every gray leaf has, when they all have one.
    pub(crate) fn level(&self) -> Option<u8> {
        match self {
            Self::Keys(k) => k.level,
            Self::Blocks(b) => Some(b.level()),
        }
    }

    /// The key of gray leaf `i` (below [`Gray::len`]); `O(log n)` for
    /// blocks.
    pub(crate) fn key(&self, i: usize) -> MortonKey {
        match self {
            Self::Keys(k) => k.keys[i],
            Self::Blocks(b) => b.key_at(i),
        }
    }

    /// Every gray leaf, in curve order.
    pub(crate) fn keys(&self) -> GrayKeys<'_> {
        GrayKeys {
            inner: match self {
                Self::Keys(k) => Inner::Keys(k.keys.iter()),
                Self::Blocks(b) => Inner::Blocks(b.keys()),
            },
            remaining: self.len(),
        }
    }

    /// The gray leaves that start at or after deepest-level curve position
    /// `position`, with the index of the first.
    pub(crate) fn keys_from(&self, position: u64) -> (usize, GrayKeys<'_>) {
        let (at, inner) = match self {
            Self::Keys(k) => {
                let at = k.keys.partition_point(|k| k.curve_start() < position);
                (at, Inner::Keys(k.keys[at..].iter()))
            }
            Self::Blocks(b) => {
                let (at, keys) = b.keys_from(position);
                (at, Inner::Blocks(keys))
            }
        };
        let remaining = self.len() - at;
        (at, GrayKeys { inner, remaining })
    }

    /// The leaf holding deepest-level curve position `position` and, for
    /// an empty leaf, the gap of the curve between gray leaves it lies in
    /// (empty for a gray leaf).
    pub(crate) fn leaf_and_gap(&self, position: u64) -> (Leaf, Range<u64>) {
        match self {
            Self::Keys(k) => k.leaf_and_gap_from(k.search(position), position),
            Self::Blocks(b) => {
                let mut no_hint = usize::MAX;
                b.leaf_and_gap(position, &mut no_hint)
            }
        }
    }

    /// [`Gray::leaf_and_gap`] from `hint`, where the last look-up landed
    /// (`usize::MAX` for none), updated.
    pub(crate) fn leaf_and_gap_near(&self, position: u64, hint: &mut usize) -> (Leaf, Range<u64>) {
        match self {
            Self::Blocks(b) => b.leaf_and_gap(position, hint),
            Self::Keys(k) => {
                let found = if *hint > k.keys.len() {
                    k.search(position)
                } else {
                    k.search_near(position, *hint)
                };
                *hint = found.unwrap_or_else(|i| i);
                k.leaf_and_gap_from(found, position)
            }
        }
    }

    /// Whether cell `key` is known to be gray all through from one block's
    /// mask (cells from the blocks' level down; `false` when not known).
    /// `hint` as for [`Gray::leaf_and_gap_near`].
    pub(crate) fn all_gray(&self, key: MortonKey, hint: &mut usize) -> bool {
        match self {
            Self::Blocks(b) => b.all_gray(key, hint) == Some(true),
            Self::Keys(_) => false,
        }
    }

    /// Heap bytes.
    pub(crate) fn bytes(&self) -> usize {
        match self {
            Self::Keys(k) => k.keys.capacity() * size_of::<MortonKey>(),
            Self::Blocks(b) => b.bytes(),
        }
    }
}

/// The gray leaves' keys of a [`crate::LinearOctree`] in curve order (see
/// [`crate::LinearOctree::gray_keys`]).
#[derive(Clone, Debug)]
pub struct GrayKeys<'a> {
    inner: Inner<'a>,
    remaining: usize,
}

#[derive(Clone, Debug)]
enum Inner<'a> {
    Keys(std::slice::Iter<'a, MortonKey>),
    Blocks(BlockKeys<'a>),
}

impl Iterator for GrayKeys<'_> {
    type Item = MortonKey;

    #[inline]
    fn next(&mut self) -> Option<MortonKey> {
        let key = match &mut self.inner {
            Inner::Keys(keys) => keys.next().copied(),
            Inner::Blocks(blocks) => blocks.next(),
        };
        self.remaining = self.remaining.saturating_sub(usize::from(key.is_some()));
        key
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.remaining, Some(self.remaining))
    }
}

impl ExactSizeIterator for GrayKeys<'_> {}

impl std::iter::FusedIterator for GrayKeys<'_> {}

#[cfg(test)]
mod tests {
    use glam::UVec3;

    use super::*;

    /// The search over keys, plain and from every hint, against a scan (and
    /// the leaves of both layouts against the keys' leaves), on gray cells of mixed levels and on cells of one
    /// level (where the raw keys are compared); with the keys from any
    /// position and by index.
    #[test]
    fn a_search_from_any_hint_gives_the_scan_answer() {
        for levels in [3u32, 1] {
            let mut keys: Vec<MortonKey> = (0u32..40)
                .map(|i| {
                    let level = 3 + (i % levels) as u8;
                    let n = 1u32 << level;
                    let cell = UVec3::new(i * 7 % n, i * 3 % n, (i * 11 + 5) % n);
                    MortonKey::from_cell(level, cell).unwrap()
                })
                .collect();
            keys.sort_by_key(|k| k.curve_start());
            // Nested or repeated cells are dropped: gray leaves are disjoint.
            keys.dedup_by(|b, a| a.curve_range().end > b.curve_start());
            let sorted = SortedKeys::new(keys.clone());
            assert_eq!(sorted.level.is_some(), levels == 1);
            let gray = Gray::from_keys(keys.clone());
            assert_eq!(matches!(gray, Gray::Blocks(_)), levels == 1);
            assert_eq!(gray.keys().collect::<Vec<_>>(), keys);
            assert_eq!(gray.keys().len(), keys.len());
            let n = keys.len();
            for (i, &key) in keys.iter().enumerate() {
                assert_eq!(gray.key(i), key);
            }
            let positions =
                (0..200u64)
                    .map(|i| i * (CURVE_END / 200) + i % 7)
                    .chain(keys.iter().flat_map(|k| {
                        let r = k.curve_range();
                        [
                            r.start,
                            r.end - 1,
                            r.end.min(CURVE_END - 1),
                            r.start.saturating_sub(1),
                        ]
                    }));
            for position in positions {
                let scan = keys
                    .iter()
                    .position(|k| k.curve_range().contains(&position))
                    .ok_or_else(|| keys.iter().filter(|k| k.curve_start() <= position).count());
                assert_eq!(sorted.search(position), scan, "{position}");
                for hint in 0..=n + 1 {
                    assert_eq!(
                        sorted.search_near(position, hint),
                        scan,
                        "{position} {hint}"
                    );
                }
                assert_eq!(
                    gray.leaf_and_gap(position),
                    sorted.leaf_and_gap_from(scan, position)
                );
                let after: Vec<MortonKey> = keys
                    .iter()
                    .copied()
                    .filter(|k| k.curve_start() >= position)
                    .collect();
                let (at, from) = gray.keys_from(position);
                assert_eq!(at, n - after.len(), "{position}");
                assert_eq!(from.len(), after.len());
                assert_eq!(from.collect::<Vec<_>>(), after, "{position}");
            }
        }
    }
}
