//! The gray leaves grouped in blocks of 4x4x4 cells, each with a 64-bit
//! mask of its gray cells: a look-up index for trees whose gray leaves
//! share one level (the occupancy and configuration-space octrees, where
//! every gray leaf is a cell of the finest level).
//!
//! A block is the cell two levels above the gray leaves. Its gray leaves
//! are contiguous in the sorted keys and its 64 cells are in Morton order,
//! so one bit a cell says which are gray and a popcount gives a gray
//! leaf's index. A walk from cell to neighbouring cell stays in one block
//! for several steps and reads them off the mask; moving to another block
//! searches the block indices, an array several times shorter than the
//! keys. The answers are those of the search over the keys.

use std::ops::Range;

use super::Leaf;
use super::leaves::{CURVE_END, coarsest_in_gap, partition_from};
use crate::morton::{MAX_LEVEL, MortonKey};

/// The blocks of a tree's gray leaves (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Blocks {
    /// A deepest-level curve position shifted right by this is the index
    /// of its block.
    shift: u32,
    /// The indices of the blocks that hold a gray leaf, ascending.
    index: Vec<u64>,
    /// Their gray cells, bit `i` for the `i`-th cell along the curve.
    mask: Vec<u64>,
    /// The position of each block's first gray leaf in the keys.
    first: Vec<u32>,
}

impl Blocks {
    /// The blocks of `gray` (sorted keys of one level `level >= 2`);
    /// `None` for fewer than two levels or more than `u32::MAX` keys.
    pub(crate) fn new(gray: &[MortonKey], level: u8) -> Option<Self> {
        if level < 2 || u32::try_from(gray.len()).is_err() {
            return None;
        }
        let shift = 3 * u32::from(MAX_LEVEL - level) + 6;
        let mut blocks = Self {
            shift,
            ..Self::default()
        };
        for (i, key) in gray.iter().enumerate() {
            let start = key.curve_start();
            let index = start >> shift;
            if blocks.index.last() != Some(&index) {
                blocks.index.push(index);
                blocks.mask.push(0);
                blocks.first.push(i as u32);
            }
            if let Some(mask) = blocks.mask.last_mut() {
                *mask |= 1 << ((start >> (shift - 6)) & 63);
            }
        }
        Some(blocks)
    }

    /// Bytes of the index.
    pub(crate) fn bytes(&self) -> usize {
        self.index.len() * (8 + 8 + 4)
    }

    /// The curve range of cell `bit` of block `j`.
    fn cell(&self, j: usize, bit: u32) -> Range<u64> {
        let fine = self.shift - 6;
        let start = (self.index[j] << self.shift) | (u64::from(bit) << fine);
        start..start + (1 << fine)
    }

    /// The number of blocks whose index is at most `index`, searched
    /// outwards from `hint` (the answer for a nearby position).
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

    /// The leaf holding the deepest-level curve position `position` and,
    /// for an empty leaf, the gap between gray leaves it lies in (empty
    /// for a gray leaf), as [`LinearOctree::leaf_and_gap`] gives them;
    /// `hint` is the block of the last look-up (anything above the block
    /// count for none), updated.
    ///
    /// [`LinearOctree::leaf_and_gap`]: super::LinearOctree
    pub(crate) fn leaf_and_gap(
        &self,
        gray: &[MortonKey],
        position: u64,
        hint: &mut usize,
    ) -> (Leaf, Range<u64>) {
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
                            key: gray[i],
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

#[cfg(test)]
mod tests {
    use glam::{UVec3, Vec3};

    use super::*;
    use crate::octree::{LinearOctree, PayloadKind, RootCube};

    /// The blocks' look-up against the search over the keys, from every
    /// kind of hint, on seeded random cells of one level: sparse (mostly
    /// gaps between blocks) and dense (mostly cells inside blocks).
    #[test]
    fn blocks_give_the_leaves_and_gaps_of_the_key_search() {
        let root = RootCube {
            min: Vec3::ZERO,
            size: 1.0,
        };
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
            let tree = LinearOctree::from_parts(
                root,
                level,
                keys.clone(),
                PayloadKind::None,
                vec![],
                vec![],
                vec![],
            );
            tree.validate().unwrap();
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
                let want = tree.leaf_and_gap(position);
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
                        blocks.leaf_and_gap(&keys, position, &mut h),
                        want,
                        "level {level}, {position}, hint {hint}"
                    );
                }
                assert_eq!(blocks.leaf_and_gap(&keys, position, &mut walk_hint), want);
            }
        }
        // Gray leaves of one level below two, or of two levels: no blocks.
        let one = [MortonKey::from_cell(1, UVec3::ZERO).unwrap()];
        assert!(Blocks::new(&one, 1).is_none());
    }
}
