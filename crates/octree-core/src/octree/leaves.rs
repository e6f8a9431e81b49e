//! The empty leaves: the coarsest cells of the gaps between gray leaves
//! along the Morton curve, enumerated and located on demand.

use glam::Vec3;

use super::{Leaf, LinearOctree};
use crate::morton::{MAX_LEVEL, MortonKey};

/// Calls `emit` with the coarsest cells that tile the curve range `a..b`
/// (positions at [`MAX_LEVEL`]), in order.
pub(crate) fn fill_gap(mut a: u64, b: u64, mut emit: impl FnMut(MortonKey)) {
    while a < b {
        let mut k = if a == 0 {
            u32::from(MAX_LEVEL)
        } else {
            (a.trailing_zeros() / 3).min(u32::from(MAX_LEVEL))
        };
        while (1u64 << (3 * k)) > b - a {
            k -= 1;
        }
        emit(MortonKey::from_curve(a, MAX_LEVEL - k as u8));
        a += 1u64 << (3 * k);
    }
}

/// The coarsest cell around curve position `position` that lies inside
/// the empty `gap` (which holds `position`): the leaf the implicit empty
/// leaves of [`fill_gap`] give there.
///
/// The cell of `8^k` positions around `position` starts at or after
/// `gap.start` exactly when `position` and `gap.start - 1` first differ at
/// a bit `>= 3k`, and ends at or before `gap.end` when `position` and
/// `gap.end` do: so `k` is a third of the lower of those two bits.
pub(crate) fn coarsest_in_gap(position: u64, gap: &std::ops::Range<u64>) -> MortonKey {
    if !gap.contains(&position) {
        return MortonKey::from_curve(position, MAX_LEVEL);
    }
    // Both differences are non-zero: `gap.start <= position < gap.end`.
    let mut k = (position ^ gap.end).ilog2() / 3;
    if gap.start > 0 {
        k = k.min((position ^ (gap.start - 1)).ilog2() / 3);
    }
    MortonKey::from_curve(position, MAX_LEVEL - k.min(u32::from(MAX_LEVEL)) as u8)
}

/// The partition point of `0..n` under `below` (true for a prefix of the
/// indices), searched outwards from `hint` (clamped to `n`) and then
/// binary: `O(log d)` probes for an answer `d` away from the hint.
pub(crate) fn partition_from(n: usize, hint: usize, below: impl Fn(usize) -> bool) -> usize {
    let hint = hint.min(n);
    // The answer lies in `lo..=hi`.
    let (lo, hi) = if hint < n && below(hint) {
        let mut lo = hint + 1;
        let mut step = 1;
        while lo + step <= n && below(lo + step - 1) {
            lo += step;
            step *= 2;
        }
        (lo, (lo + step - 1).min(n))
    } else {
        let mut hi = hint;
        let mut step = 1;
        while hi >= step && !below(hi - step) {
            hi -= step;
            step *= 2;
        }
        (hi.saturating_sub(step - 1), hi)
    };
    let (mut lo, mut hi) = (lo, hi);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if below(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The raw key of the cell at `level` holding the deepest-level curve
/// position `position`: for keys of that level, `key.raw() <= this`
/// exactly when `key.curve_start() <= position`.
fn raw_at_level(position: u64, level: u8) -> u64 {
    let level = u32::from(level);
    (position >> (3 * (u32::from(MAX_LEVEL) - level))) | (1u64 << (3 * level))
}

/// The end of the root's curve range.
pub(crate) const CURVE_END: u64 = 1u64 << (3 * MAX_LEVEL as u32);

impl LinearOctree {
    pub(crate) fn for_each_gap(&self, mut f: impl FnMut(u64, u64)) {
        let mut at = 0u64;
        for key in &self.gray {
            let range = key.curve_range();
            if range.start > at {
                f(at, range.start);
            }
            at = range.end;
        }
        if at < CURVE_END {
            f(at, CURVE_END);
        }
    }

    /// Every leaf, gray and empty, in Morton order.
    pub fn leaves(&self) -> impl Iterator<Item = Leaf> + '_ {
        let mut out = Vec::new();
        let mut at = 0u64;
        // Materialised per gap: gaps are O(depth) cells each.
        let mut gray = self.gray.iter().enumerate();
        std::iter::from_fn(move || {
            loop {
                if let Some(leaf) = out.pop() {
                    return Some(leaf);
                }
                match gray.next() {
                    Some((i, key)) => {
                        let range = key.curve_range();
                        let mut gap = Vec::new();
                        fill_gap(at, range.start, |k| gap.push(Leaf { key: k, gray: None }));
                        at = range.end;
                        out.push(Leaf {
                            key: *key,
                            gray: Some(i as u32),
                        });
                        out.extend(gap.into_iter().rev());
                    }
                    None if at < CURVE_END => {
                        let mut gap = Vec::new();
                        fill_gap(at, CURVE_END, |k| gap.push(Leaf { key: k, gray: None }));
                        at = CURVE_END;
                        out.extend(gap.into_iter().rev());
                    }
                    None => return None,
                }
            }
        })
    }

    /// Index of the gray leaf whose curve range holds `position`, or the
    /// index where such a leaf would be inserted (as `Err`).
    pub(crate) fn search(&self, position: u64) -> Result<usize, usize> {
        let i = match self.gray_level {
            Some(level) => {
                let target = raw_at_level(position, level);
                self.gray.partition_point(|k| k.raw() <= target)
            }
            None => self.gray.partition_point(|k| k.curve_start() <= position),
        };
        self.found_at(i, position)
    }

    /// The search's answer from the partition point `i` (the number of
    /// gray leaves that start at or before `position`).
    fn found_at(&self, i: usize, position: u64) -> Result<usize, usize> {
        if i > 0 && position < self.gray[i - 1].curve_range().end {
            Ok(i - 1)
        } else {
            Err(i)
        }
    }

    /// [`LinearOctree::search`] started from index `hint` (the answer of
    /// a nearby position): an exponential search outwards from it, then
    /// a binary one, so a walk from cell to neighbouring cell touches a
    /// few nearby keys instead of the whole array's binary search. The
    /// answer is the same for every hint.
    pub(crate) fn search_near(&self, position: u64, hint: usize) -> Result<usize, usize> {
        match self.gray_level {
            Some(level) => {
                let target = raw_at_level(position, level);
                self.search_near_by(position, hint, |k| k.raw() <= target)
            }
            None => self.search_near_by(position, hint, |k| k.curve_start() <= position),
        }
    }

    /// [`LinearOctree::search_near`] with the partition's predicate.
    fn search_near_by(
        &self,
        position: u64,
        hint: usize,
        starts_before: impl Fn(MortonKey) -> bool,
    ) -> Result<usize, usize> {
        let i = partition_from(self.gray.len(), hint, |i| starts_before(self.gray[i]));
        self.found_at(i, position)
    }

    /// [`LinearOctree::leaf_and_gap`] from `hint`, where the last look-up
    /// landed (in the blocks when the tree has them, else in the keys;
    /// `usize::MAX` for none), updated: a walk from cell to neighbouring
    /// cell looks up nearby.
    pub(crate) fn leaf_and_gap_near(
        &self,
        position: u64,
        hint: &mut usize,
    ) -> (Leaf, std::ops::Range<u64>) {
        if let Some(blocks) = &self.blocks {
            return blocks.leaf_and_gap(&self.gray, position, hint);
        }
        let found = if *hint > self.gray.len() {
            self.search(position)
        } else {
            self.search_near(position, *hint)
        };
        *hint = found.unwrap_or_else(|i| i);
        self.leaf_and_gap_from(found, position)
    }

    /// The leaf holding the deepest-level curve position `position`.
    #[must_use]
    pub fn leaf_at_curve(&self, position: u64) -> Leaf {
        self.leaf_and_gap(position).0
    }

    /// The leaf holding `position` and, for an empty leaf, the whole gap
    /// of the curve between gray leaves that it lies in (empty for a gray
    /// leaf).
    pub(crate) fn leaf_and_gap(&self, position: u64) -> (Leaf, std::ops::Range<u64>) {
        self.leaf_and_gap_from(self.search(position), position)
    }

    /// [`LinearOctree::leaf_and_gap`] from the answer of
    /// [`LinearOctree::search`] (or [`LinearOctree::search_near`]) for
    /// `position`.
    pub(crate) fn leaf_and_gap_from(
        &self,
        found: Result<usize, usize>,
        position: u64,
    ) -> (Leaf, std::ops::Range<u64>) {
        match found {
            Ok(i) => (
                Leaf {
                    key: self.gray[i],
                    gray: Some(i as u32),
                },
                0..0,
            ),
            Err(i) => {
                let lo = if i == 0 {
                    0
                } else {
                    self.gray[i - 1].curve_range().end
                };
                let hi = self
                    .gray
                    .get(i)
                    .map_or(CURVE_END, |k| k.curve_range().start);
                let gap = lo..hi;
                let key = coarsest_in_gap(position, &gap);
                (Leaf { key, gray: None }, gap)
            }
        }
    }

    /// The leaf holding `p` (local frame); points outside the root cube are
    /// clamped onto it, so check [`RootCube::contains`] first when that
    /// matters.
    #[must_use]
    pub fn locate(&self, p: Vec3) -> Leaf {
        let cell = self.root.cell_of(p, MAX_LEVEL);
        self.leaf_at_curve(crate::morton::encode(cell))
    }

    /// The leaves inside cell `key` (the leaf holding it when `key` lies
    /// inside one leaf), in Morton order.
    #[must_use]
    pub fn leaves_in(&self, key: MortonKey) -> Vec<Leaf> {
        let range = key.curve_range();
        let outer = self.leaf_at_curve(range.start);
        if outer.key.contains(key) {
            return vec![outer];
        }
        let first = self
            .gray
            .partition_point(|k| k.curve_range().start < range.start);
        let mut out = Vec::new();
        let mut at = range.start;
        for (i, k) in self.gray.iter().enumerate().skip(first) {
            let r = k.curve_range();
            if r.start >= range.end {
                break;
            }
            fill_gap(at, r.start, |k| out.push(Leaf { key: k, gray: None }));
            out.push(Leaf {
                key: *k,
                gray: Some(i as u32),
            });
            at = r.end;
        }
        fill_gap(at, range.end, |k| out.push(Leaf { key: k, gray: None }));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::octree::PayloadKind;
    use crate::octree::RootCube;
    use glam::UVec3;

    /// The search, plain and from every hint, against a scan, on gray
    /// cells of mixed levels and on cells of one level (where the raw keys
    /// are compared).
    #[test]
    fn a_search_from_any_hint_gives_the_scan_answer() {
        let root = RootCube {
            min: Vec3::ZERO,
            size: 1.0,
        };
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
            let tree =
                LinearOctree::from_parts(root, 5, keys, PayloadKind::None, vec![], vec![], vec![]);
            tree.validate().unwrap();
            assert_eq!(tree.gray_level.is_some(), levels == 1);
            let n = tree.gray.len();
            let positions = (0..200u64).map(|i| i * (CURVE_END / 200) + i % 7).chain(
                tree.gray.iter().flat_map(|k| {
                    let r = k.curve_range();
                    [
                        r.start,
                        r.end - 1,
                        r.end.min(CURVE_END - 1),
                        r.start.saturating_sub(1),
                    ]
                }),
            );
            for position in positions {
                let scan = tree
                    .gray
                    .iter()
                    .position(|k| k.curve_range().contains(&position))
                    .ok_or_else(|| {
                        tree.gray
                            .iter()
                            .filter(|k| k.curve_start() <= position)
                            .count()
                    });
                assert_eq!(tree.search(position), scan, "{position}");
                for hint in 0..=n + 1 {
                    assert_eq!(tree.search_near(position, hint), scan, "{position} {hint}");
                }
            }
        }
    }

    /// The closed form against trying every level from the root down.
    #[test]
    fn the_coarsest_cell_in_a_gap_is_the_first_level_that_fits() {
        let by_levels = |position: u64, gap: &std::ops::Range<u64>| {
            (0..=MAX_LEVEL)
                .map(|level| MortonKey::from_curve(position, level))
                .find(|k| {
                    let r = k.curve_range();
                    r.start >= gap.start && r.end <= gap.end
                })
                .unwrap_or_else(|| MortonKey::from_curve(position, MAX_LEVEL))
        };
        let mut state = 7u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            state >> 1
        };
        for case in 0..20_000u64 {
            // Ends on coarse boundaries, on fine ones, at 0 and at the end.
            let snap = |x: u64| x & !((1u64 << (3 * (case % 22))) - 1);
            let (a, b) = (snap(next() % CURVE_END), snap(next() % CURVE_END));
            let (start, end) = match case % 5 {
                0 => (0, a.max(1)),
                1 => (a, CURVE_END),
                _ => (a.min(b), a.max(b)),
            };
            let gap = start..end;
            for position in [
                start,
                end.saturating_sub(1),
                start + (end - start) / 2,
                a,
                b,
            ] {
                assert_eq!(
                    coarsest_in_gap(position, &gap),
                    by_levels(position, &gap),
                    "{position} in {gap:?}"
                );
            }
        }
    }

    #[test]
    fn gaps_tile_with_coarsest_cells() {
        let root = RootCube {
            min: Vec3::ZERO,
            size: 1.0,
        };
        let deep = MortonKey::from_cell(3, UVec3::new(1, 2, 3)).unwrap();
        let tree = LinearOctree::from_parts(
            root,
            3,
            vec![deep],
            PayloadKind::None,
            vec![],
            vec![],
            vec![],
        );
        tree.validate().unwrap();
        // One gray cell at level 3: 7 siblings at level 3, 7 at level 2 and
        // 7 at level 1.
        assert_eq!(tree.empty_count(), 21);
        let leaves: Vec<Leaf> = tree.leaves().collect();
        assert_eq!(leaves.len(), 22);
        let volume: f64 = leaves
            .iter()
            .map(|l| 8f64.powi(-i32::from(l.key.level())))
            .sum();
        assert!((volume - 1.0).abs() < 1e-12);
        assert!(
            leaves
                .windows(2)
                .all(|w| w[0].key.curve_range().end == w[1].key.curve_range().start)
        );
        for leaf in &leaves {
            let c = root.cell_bounds(leaf.key).center();
            assert_eq!(tree.locate(c), *leaf);
        }
        let empty =
            LinearOctree::from_parts(root, 3, vec![], PayloadKind::None, vec![], vec![], vec![]);
        assert_eq!(
            empty.leaves().collect::<Vec<_>>(),
            vec![Leaf {
                key: MortonKey::ROOT,
                gray: None
            }]
        );
    }
}
