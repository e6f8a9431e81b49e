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

/// The end of the root's curve range.
pub(crate) const CURVE_END: u64 = 1u64 << (3 * MAX_LEVEL as u32);

impl LinearOctree {
    pub(crate) fn for_each_gap(&self, mut f: impl FnMut(u64, u64)) {
        let mut at = 0u64;
        for key in self.gray.keys() {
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
        let mut gray = self.gray.keys().enumerate();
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
                            key,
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

    /// [`LinearOctree::leaf_and_gap`] from `hint`, where the last look-up
    /// landed (in the blocks when the tree has them, else in the keys;
    /// `usize::MAX` for none), updated: a walk from cell to neighbouring
    /// cell looks up nearby.
    pub(crate) fn leaf_and_gap_near(
        &self,
        position: u64,
        hint: &mut usize,
    ) -> (Leaf, std::ops::Range<u64>) {
        self.gray.leaf_and_gap_near(position, hint)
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
        self.gray.leaf_and_gap(position)
    }

    /// The leaf holding `p` (local frame); points outside the root cube are
    /// clamped onto it, so check
    /// [`RootCube::contains`](super::RootCube::contains) first when that
    /// matters.
    #[must_use]
    pub fn locate(&self, p: Vec3) -> Leaf {
        let cell = self.root.cell_of(p, MAX_LEVEL);
        self.leaf_at_curve(crate::morton::encode(cell))
    }

    /// The gray leaves inside cell `key`, in curve order (none when `key`
    /// lies inside one leaf, gray or empty).
    pub fn gray_keys_in(&self, key: MortonKey) -> impl Iterator<Item = MortonKey> + '_ {
        let range = key.curve_range();
        self.gray
            .keys_from(range.start)
            .1
            .take_while(move |k| k.curve_start() < range.end)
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
        let (first, keys) = self.gray.keys_from(range.start);
        let mut out = Vec::new();
        let mut at = range.start;
        for (i, k) in (first..).zip(keys) {
            let r = k.curve_range();
            if r.start >= range.end {
                break;
            }
            fill_gap(at, r.start, |k| out.push(Leaf { key: k, gray: None }));
            out.push(Leaf {
                key: k,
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
