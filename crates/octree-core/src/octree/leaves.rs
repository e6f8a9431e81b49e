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
pub(crate) fn coarsest_in_gap(position: u64, gap: &std::ops::Range<u64>) -> MortonKey {
    (0..=MAX_LEVEL)
        .map(|level| MortonKey::from_curve(position, level))
        .find(|k| {
            let r = k.curve_range();
            r.start >= gap.start && r.end <= gap.end
        })
        .unwrap_or_else(|| MortonKey::from_curve(position, MAX_LEVEL))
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
        let i = self.gray.partition_point(|k| k.curve_start() <= position);
        if i > 0 && position < self.gray[i - 1].curve_range().end {
            Ok(i - 1)
        } else {
            Err(i)
        }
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
        match self.search(position) {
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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::octree::PayloadKind;
    use crate::octree::RootCube;
    use glam::UVec3;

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
