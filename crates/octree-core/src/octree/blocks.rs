//! The gray leaves of a tree whose gray leaves share one level of two or
//! more (the occupancy and configuration-space octrees, where every gray
//! leaf is a cell of the finest level), stored as blocks of 4x4x4 cells
//! with a 64-bit mask each, as Warframe's and UESVON's octrees store their
//! finest cells.
//!
//! A block is the cell two levels above the gray leaves. Its 64 cells are
//! in Morton order, so one bit a cell says which are gray, the gray leaves
//! of a block are contiguous along the curve, and a popcount gives a gray
//! leaf's index. A block holding one gray leaf costs 20 bytes where a key
//! costs 8; a block of a configuration-space octree's thick walls holds
//! about 34 (munich with the eagle), 0.6 bytes a gray leaf.
//!
//! A walk from cell to neighbouring cell stays in one block for several
//! steps and reads them off the mask; moving to another block searches the
//! block indices from the last one.

use std::ops::Range;

use super::Leaf;
use super::leaves::{CURVE_END, coarsest_in_gap, partition_from};
use super::raw::InvariantError;
use crate::morton::{MAX_LEVEL, MortonKey};

/// The blocks of a tree's gray leaves (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Blocks {
    /// The level of the gray leaves (at least 2).
    level: u8,
    /// A deepest-level curve position shifted right by this is the index
    /// of its block.
    shift: u32,
    /// The indices of the blocks that hold a gray leaf (their Morton codes
    /// at `level - 2`), ascending.
    index: Vec<u64>,
    /// Their gray cells, bit `i` for the `i`-th cell along the curve;
    /// never zero.
    mask: Vec<u64>,
    /// The index of each block's first gray leaf among all gray leaves.
    first: Vec<u32>,
    /// The number of gray leaves.
    count: usize,
}

impl Blocks {
    /// The blocks of `gray` (keys of one level `level >= 2`); `None` for a
    /// lower level, more than `u32::MAX` keys, or keys that are not
    /// strictly ascending (left to the keys' own checks).
    pub(crate) fn new(gray: &[MortonKey], level: u8) -> Option<Self> {
        if level < 2
            || u32::try_from(gray.len()).is_err()
            || gray.windows(2).any(|w| w[0].code() >= w[1].code())
        {
            return None;
        }
        let (mut index, mut mask) = (Vec::new(), Vec::new());
        for key in gray {
            let code = key.code();
            if index.last() != Some(&(code >> 6)) {
                index.push(code >> 6);
                mask.push(0);
            }
            if let Some(m) = mask.last_mut() {
                *m |= 1 << (code & 63);
            }
        }
        Self::from_masks(level, index, mask).ok()
    }

    /// Blocks from their indices and masks, after checking them: the level
    /// is at least 2 and at most [`MAX_LEVEL`], the indices ascend and fit
    /// the level, no mask is empty, and there are at most `u32::MAX` gray
    /// leaves.
    ///
    /// # Errors
    /// The first broken invariant.
    pub(crate) fn from_masks(
        level: u8,
        index: Vec<u64>,
        mask: Vec<u64>,
    ) -> Result<Self, InvariantError> {
        let fail = |m: String| Err(InvariantError(m));
        if !(2..=MAX_LEVEL).contains(&level) {
            return fail(format!("gray blocks of level {level} (2 to {MAX_LEVEL})"));
        }
        if index.len() != mask.len() {
            return fail(format!(
                "{} gray blocks with {} masks",
                index.len(),
                mask.len()
            ));
        }
        let blocks_per_axis = 3 * u32::from(level - 2);
        let end = 1u64 << blocks_per_axis;
        if let Some(j) = (0..index.len())
            .find(|&j| index[j] >= end || (j > 0 && index[j] <= index[j - 1]) || mask[j] == 0)
        {
            return fail(format!(
                "gray block {j} ({:#x}, mask {:#x}) is empty, out of range or unsorted",
                index[j], mask[j]
            ));
        }
        let mut first = Vec::with_capacity(index.len());
        let mut count = 0usize;
        for m in &mask {
            let Ok(at) = u32::try_from(count) else {
                return fail("more than u32::MAX gray leaves".to_owned());
            };
            first.push(at);
            count += m.count_ones() as usize;
        }
        if u32::try_from(count).is_err() {
            return fail("more than u32::MAX gray leaves".to_owned());
        }
        Ok(Self {
            level,
            shift: 3 * u32::from(MAX_LEVEL - level) + 6,
            index,
            mask,
            first,
            count,
        })
    }

    /// The level of the gray leaves.
    pub(crate) fn level(&self) -> u8 {
        self.level
    }

    /// The number of gray leaves.
    pub(crate) fn len(&self) -> usize {
        self.count
    }

    /// The block indices and masks (what a saved octree holds).
    pub(crate) fn parts(&self) -> (&[u64], &[u64]) {
        (&self.index, &self.mask)
    }

    /// Heap bytes.
    pub(crate) fn bytes(&self) -> usize {
        (self.index.capacity() + self.mask.capacity()) * 8 + self.first.capacity() * 4
    }

    /// The key of cell `bit` of block `j`.
    fn key(&self, j: usize, bit: u32) -> MortonKey {
        let sentinel = 1u64 << (3 * u32::from(self.level));
        MortonKey::from_raw(sentinel | (self.index[j] << 6) | u64::from(bit))
            .unwrap_or(MortonKey::ROOT)
    }

    /// The key of gray leaf `i` (below [`Blocks::len`]).
    pub(crate) fn key_at(&self, i: usize) -> MortonKey {
        let j = self
            .first
            .partition_point(|&f| f as usize <= i)
            .saturating_sub(1);
        let mut bits = self.mask[j];
        for _ in 0..i - self.first[j] as usize {
            bits &= bits - 1;
        }
        self.key(j, bits.trailing_zeros())
    }

    /// The gray leaves from the first block at or after deepest-level
    /// curve position `position`, in order, with the index of the first.
    pub(crate) fn keys_from(&self, position: u64) -> (usize, BlockKeys<'_>) {
        let j = self.index.partition_point(|&i| i < position >> self.shift);
        let mut keys = BlockKeys {
            blocks: self,
            j,
            bits: self.mask.get(j).copied().unwrap_or(0),
        };
        // Cells of that block before the position.
        if self.index.get(j) == Some(&(position >> self.shift)) {
            let bit = (position >> (self.shift - 6)) & 63;
            let starts_at = position & ((1u64 << (self.shift - 6)) - 1) == 0;
            let skip = bit + u64::from(!starts_at);
            keys.bits &= u64::MAX.checked_shl(skip as u32).unwrap_or(0);
        }
        let at = self.first.get(j).map_or(self.count, |&f| {
            f as usize + (self.mask[j] & !keys.bits).count_ones() as usize
        });
        if keys.bits == 0 {
            keys.next_block();
        }
        (at, keys)
    }

    /// Every gray leaf, in order.
    pub(crate) fn keys(&self) -> BlockKeys<'_> {
        BlockKeys {
            blocks: self,
            j: 0,
            bits: self.mask.first().copied().unwrap_or(0),
        }
    }

    /// The curve range of cell `bit` of block `j`.
    fn cell(&self, j: usize, bit: u32) -> Range<u64> {
        let fine = self.shift - 6;
        let start = (self.index[j] << self.shift) | (u64::from(bit) << fine);
        start..start + (1 << fine)
    }

    /// The number of blocks whose index is at most `index`, searched
    /// outwards from `hint` (the answer for a nearby position; anything
    /// above the block count for none).
    fn count_upto(&self, index: u64, hint: usize) -> usize {
        let n = self.index.len();
        if hint > n {
            return self.index.partition_point(|&i| i <= index);
        }
        let below = |j: usize| self.index[j] <= index;
        // Most steps of a walk stay in the block of the last look-up.
        if hint < n && below(hint) && (hint + 1 >= n || !below(hint + 1)) {
            return hint + 1;
        }
        partition_from(n, hint, below)
    }

    /// Whether cell `key` is gray all through, for a cell between the
    /// blocks' level and the gray leaves' (`None` for other levels): its
    /// cells are a run of bits of one block's mask. `hint` as for
    /// [`Blocks::leaf_and_gap`].
    pub(crate) fn all_gray(&self, key: MortonKey, hint: &mut usize) -> Option<bool> {
        let level = key.level();
        if level + 2 < self.level || level > self.level {
            return None;
        }
        // Levels between the key and the block.
        let up = 3 * u32::from(level + 2 - self.level);
        let code = key.code();
        let index = code >> up;
        let upto = self.count_upto(index, *hint);
        *hint = upto.saturating_sub(1);
        let Some(j) = upto.checked_sub(1).filter(|&j| self.index[j] == index) else {
            return Some(false);
        };
        // The key's cells: 8^(level - key level) bits from its place.
        let span = 6 - up;
        let offset = ((code & ((1 << up) - 1)) << span) as u32;
        let cells = u64::MAX >> (64 - (1u32 << span)) << offset;
        Some(self.mask[j] & cells == cells)
    }

    /// The leaf holding the deepest-level curve position `position` and,
    /// for an empty leaf, the gap between gray leaves it lies in (empty
    /// for a gray leaf), as [`LinearOctree::leaf_and_gap`] gives them;
    /// `hint` is the block of the last look-up (anything above the block
    /// count for none), updated.
    ///
    /// [`LinearOctree::leaf_and_gap`]: super::LinearOctree
    pub(crate) fn leaf_and_gap(&self, position: u64, hint: &mut usize) -> (Leaf, Range<u64>) {
        let index = position >> self.shift;
        // Blocks with an index at most the position's: the last of them is
        // the position's block, or the one before it.
        let upto = self.count_upto(index, *hint);
        *hint = upto.saturating_sub(1);
        // The gray cell before the position (its end) and after it.
        let end_of_last = |j: usize| {
            let bit = self.mask[j].ilog2();
            self.cell(j, bit).end
        };
        let start_of_first = |j: usize| {
            self.index.get(j).map_or(CURVE_END, |_| {
                self.cell(j, self.mask[j].trailing_zeros()).start
            })
        };
        let gap = match upto.checked_sub(1) {
            Some(j) if self.index[j] == index => {
                let bit = ((position >> (self.shift - 6)) & 63) as u32;
                let mask = self.mask[j];
                if mask >> bit & 1 == 1 {
                    let i =
                        self.first[j] as usize + (mask & ((1u64 << bit) - 1)).count_ones() as usize;
                    return (
                        Leaf {
                            key: self.key(j, bit),
                            gray: Some(i as u32),
                        },
                        0..0,
                    );
                }
                let before = mask & ((1u64 << bit) - 1);
                let after = mask & u64::MAX.checked_shl(bit + 1).unwrap_or(0);
                let start = if before != 0 {
                    self.cell(j, before.ilog2()).end
                } else if j > 0 {
                    end_of_last(j - 1)
                } else {
                    0
                };
                let end = if after != 0 {
                    self.cell(j, after.trailing_zeros()).start
                } else {
                    start_of_first(j + 1)
                };
                start..end
            }
            Some(j) => end_of_last(j)..start_of_first(j + 1),
            None => 0..start_of_first(0),
        };
        let key = coarsest_in_gap(position, &gap);
        (Leaf { key, gray: None }, gap)
    }
}

/// The gray leaves of [`Blocks`] from some block on, in order.
#[derive(Clone, Debug)]
pub(crate) struct BlockKeys<'a> {
    blocks: &'a Blocks,
    /// The current block.
    j: usize,
    /// Its cells not yet given.
    bits: u64,
}

impl BlockKeys<'_> {
    fn next_block(&mut self) {
        self.j += 1;
        self.bits = self.blocks.mask.get(self.j).copied().unwrap_or(0);
    }
}

impl Iterator for BlockKeys<'_> {
    type Item = MortonKey;

    #[inline]
    fn next(&mut self) -> Option<MortonKey> {
        if self.bits == 0 {
            return None;
        }
        let bit = self.bits.trailing_zeros();
        let key = self.blocks.key(self.j, bit);
        self.bits &= self.bits - 1;
        if self.bits == 0 {
            self.next_block();
        }
        Some(key)
    }
}

#[cfg(test)]
mod tests {
    use glam::UVec3;

    use super::*;
    use crate::octree::gray::SortedKeys;

    /// [`Blocks::all_gray`] on cells from the blocks' level down (and one
    /// level above, where it cannot tell) against the keys.
    fn assert_all_gray(blocks: &Blocks, keys: &[MortonKey], level: u8) {
        let set: std::collections::HashSet<MortonKey> = keys.iter().copied().collect();
        let mut hint = usize::MAX;
        for key in keys.iter().step_by(3) {
            for up in 0..=3u8 {
                let Some(cell) = key.ancestor(level.saturating_sub(up)) else {
                    continue;
                };
                let span = level - cell.level();
                let base = cell.cell() << u32::from(span);
                let side = 1u32 << span;
                let full = (0..side * side * side).all(|i| {
                    let d = UVec3::new(i % side, i / side % side, i / side / side);
                    set.contains(&MortonKey::from_cell(level, base + d).unwrap())
                });
                let want = (cell.level() + 2 >= level).then_some(full);
                assert_eq!(blocks.all_gray(cell, &mut hint), want, "{cell:?}");
                let mut no_hint = usize::MAX;
                assert_eq!(blocks.all_gray(cell, &mut no_hint), want);
            }
        }
    }

    /// The blocks' look-up against the search over the keys, from every
    /// kind of hint, on seeded random cells of one level: sparse (mostly
    /// gaps between blocks) and dense (mostly cells inside blocks).
    #[test]
    fn blocks_give_the_leaves_and_gaps_of_the_key_search() {
        let mut state = 11u64;
        let mut next = move |n: u32| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 33) % u64::from(n)) as u32
        };
        for (level, count) in [(4u8, 30), (4, 1500), (2, 20), (5, 400)] {
            let n = 1u32 << level;
            let mut keys: Vec<MortonKey> = (0..count)
                .map(|_| {
                    let cell = UVec3::new(next(n), next(n), next(n));
                    MortonKey::from_cell(level, cell).unwrap()
                })
                .collect();
            keys.sort_by_key(|k| k.curve_start());
            keys.dedup();
            let sorted = SortedKeys::new(keys.clone());
            let blocks = Blocks::new(&keys, level).unwrap();
            let mut positions: Vec<u64> = keys
                .iter()
                .flat_map(|k| {
                    let r = k.curve_range();
                    [
                        r.start,
                        r.end - 1,
                        r.end.min(CURVE_END - 1),
                        r.start.saturating_sub(1),
                    ]
                })
                .collect();
            let fine = 3 * u32::from(MAX_LEVEL - level);
            positions.extend((0..2000).map(|_| {
                let cell = UVec3::new(next(n), next(n), next(n));
                (crate::morton::encode(cell) << fine) + u64::from(next(1000))
            }));
            positions.extend([0, CURVE_END - 1]);
            let mut walk_hint = usize::MAX;
            for &position in &positions {
                let want = sorted.leaf_and_gap_from(sorted.search(position), position);
                let blocks_count = blocks.index.len();
                for hint in [
                    usize::MAX,
                    0,
                    blocks_count / 2,
                    blocks_count,
                    next(64) as usize,
                ] {
                    let mut h = hint;
                    assert_eq!(
                        blocks.leaf_and_gap(position, &mut h),
                        want,
                        "level {level}, {position}, hint {hint}"
                    );
                }
                assert_eq!(blocks.leaf_and_gap(position, &mut walk_hint), want);
                let (at, mut from) = blocks.keys_from(position);
                let first = keys.partition_point(|k| k.curve_start() < position);
                assert_eq!((at, from.next()), (first, keys.get(first).copied()));
            }
            assert_eq!(blocks.keys().collect::<Vec<_>>(), keys);
            assert_all_gray(&blocks, &keys, level);
            for i in (0..keys.len()).step_by(7) {
                assert_eq!(blocks.key_at(i), keys[i]);
            }
            let (index, mask) = blocks.parts();
            let again = Blocks::from_masks(level, index.to_vec(), mask.to_vec()).unwrap();
            assert_eq!(again, blocks);
        }
        // Gray leaves of one level below two, or of two levels: no blocks.
        let one = [MortonKey::from_cell(1, UVec3::ZERO).unwrap()];
        assert!(Blocks::new(&one, 1).is_none());
    }

    /// Stored blocks that break an invariant are refused with a reason.
    #[test]
    fn bad_blocks_are_refused() {
        let cases: [(u8, Vec<u64>, Vec<u64>, &str); 5] = [
            (1, vec![0], vec![1], "level 1"),
            (3, vec![0, 1], vec![1], "2 gray blocks with 1 masks"),
            (3, vec![1, 1], vec![1, 2], "gray block 1"),
            (3, vec![0, 2], vec![1, 0], "gray block 1"),
            (3, vec![8], vec![1], "gray block 0"),
        ];
        for (level, index, mask, want) in cases {
            let e = Blocks::from_masks(level, index, mask).unwrap_err();
            assert!(e.0.contains(want), "{e}");
        }
        assert_eq!(
            Blocks::from_masks(3, vec![7], vec![u64::MAX])
                .unwrap()
                .len(),
            64
        );
    }
}
