//! Octree leaves as boxes: which to draw under the cap ([`select_boxes`]),
//! and how gray leaves over it merge by distance to the eye
//! ([`lod_cells`]) or to one display level.

use glam::Vec3;
use octree_core::MortonKey;
use octree_core::octree::LinearOctree;

use super::BoxInstance;
use crate::palette::{self, Rgba};

/// Boxes drawn at most, whatever the filter lets through: beyond it the
/// gray leaves are merged into the cells that hold them ([`lod_cells`]
/// with an eye, else the cells of one *display level*; each drawn once,
/// so the picture still covers every gray leaf), and every k-th empty
/// leaf (in Morton order) is drawn, k = ceil(matching / cap), so it stays
/// spread over the whole tree. 50,000
/// boxes keep a
/// 1280x720 frame of munich.glb with the eagle's octree (90 million gray
/// leaves) at about 80 ms on lavapipe, inside the viewer issue's 100 ms
/// (100,000 boxes: about 106 ms; docs/viewer.md has the figures).
pub const MAX_BOXES: usize = 50_000;

/// Which octree leaves to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BoxFilter {
    /// Draw empty leaves.
    pub empty: bool,
    /// Draw gray leaves.
    pub gray: bool,
    /// Shallowest level drawn (0 is the root).
    pub min_level: u8,
    /// Deepest level drawn.
    pub max_level: u8,
    /// Boxes drawn at most (see [`MAX_BOXES`]).
    pub cap: usize,
}

impl Default for BoxFilter {
    fn default() -> Self {
        Self {
            empty: false,
            gray: true,
            min_level: 0,
            max_level: octree_core::MAX_LEVEL,
            cap: MAX_BOXES,
        }
    }
}

/// The boxes a filter selected.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BoxSelection {
    /// What to draw.
    pub boxes: Vec<BoxInstance>,
    /// Leaves that passed the filter (drawn or not).
    pub matching: usize,
    /// The coarsest and finest levels the gray leaves were merged to,
    /// when they did not fit the cap (one level without an eye).
    pub merged_levels: Option<(u8, u8)>,
    /// The eye they were merged for (`None`: merged to one level, or not
    /// merged).
    pub eye: Option<Vec3>,
}

/// Leaves of `tree` passing `filter`, thinned to its cap (see
/// [`MAX_BOXES`]); empty leaves [`palette::EMPTY_LEAF`], gray ones
/// [`palette::GRAY_LEAF`]. Gray leaves over the cap are merged into the
/// cells that hold them: by how large each looks from `eye` when one is
/// given and the filter keeps every level (see [`lod_cells`]), else into
/// the cells of one display level.
#[must_use]
pub fn select_boxes(tree: &LinearOctree, filter: &BoxFilter, eye: Option<Vec3>) -> BoxSelection {
    let levels = filter.min_level..=filter.max_level;
    let gray_keys = || {
        tree.gray_keys()
            .filter(|k| filter.gray && levels.contains(&k.level()))
    };
    let empty_keys = || {
        tree.leaves()
            .filter(|l| filter.empty && l.is_empty() && levels.contains(&l.key.level()))
            .map(|l| l.key)
    };
    let gray = if filter.gray { gray_keys().count() } else { 0 };
    let empty = if filter.empty {
        empty_keys().count()
    } else {
        0
    };
    let matching = gray + empty;
    let stride = matching.div_ceil(filter.cap.max(1)).max(1);
    let root = tree.root();
    let make = |key: MortonKey, color: Rgba| {
        let b = root.cell_bounds(key);
        BoxInstance {
            min: b.min.to_array(),
            color,
            size: (b.max - b.min).to_array(),
            pad: 0,
        }
    };
    let mut boxes = Vec::with_capacity(matching.min(filter.cap));
    let mut merged_levels = None;
    let mut merged_for = None;
    if filter.gray {
        if matching <= filter.cap {
            boxes.extend(gray_keys().map(|k| make(k, palette::GRAY_LEAF)));
        } else {
            // The gray leaves' share of the cap.
            let cap = ((filter.cap as f64 * gray as f64 / matching as f64) as usize).max(1);
            let every_level = filter.min_level == 0 && filter.max_level >= tree.depth();
            let cells = match eye {
                Some(eye) if every_level => {
                    merged_for = Some(eye);
                    lod_cells(tree, eye, cap)
                }
                _ => cells_at(gray_keys(), display_level(gray_keys, cap)).collect(),
            };
            merged_levels = cells
                .iter()
                .map(|k| k.level())
                .fold(None, |range, l| match range {
                    None => Some((l, l)),
                    Some((lo, hi)) => Some((l.min(lo), l.max(hi))),
                });
            boxes.extend(cells.into_iter().map(|k| make(k, palette::GRAY_LEAF)));
        }
    }
    if filter.empty {
        boxes.extend(
            empty_keys()
                .step_by(stride)
                .map(|k| make(k, palette::EMPTY_LEAF)),
        );
    }
    boxes.truncate(filter.cap);
    BoxSelection {
        boxes,
        matching,
        merged_levels,
        eye: merged_for,
    }
}

/// How large cell `key` looks from `eye`: its side over its distance from
/// the eye plus its side (1 for a cell around the eye, falling with
/// distance).
fn looks(tree: &LinearOctree, key: MortonKey, eye: Vec3) -> f32 {
    let b = tree.root().cell_bounds(key);
    let side = b.max.x - b.min.x;
    side / (eye.clamp(b.min, b.max).distance(eye) + side)
}

/// The cells of `tree` that hold its gray leaves, at most `cap` of them
/// (one at least), merged by how large they look from `eye` (a cell's
/// side over its distance from the eye plus its side): from the root down, the cell that looks largest is split
/// into its children that hold gray while they fit the cap; a gray leaf
/// is never split. Near cells come out fine and far ones coarse, and
/// every gray leaf lies in one cell. In curve order.
#[must_use]
pub fn lod_cells(tree: &LinearOctree, eye: Vec3, cap: usize) -> Vec<MortonKey> {
    use std::cmp::Reverse;
    // Whether a cell holds gray: `Some(true)` when it can be split,
    // `Some(false)` when it is a gray leaf.
    let state = |key: MortonKey| {
        let leaf = tree.leaf_at_curve(key.curve_start());
        if leaf.key.contains(key) {
            (!leaf.is_empty()).then_some(false)
        } else {
            tree.gray_keys_in(key).next().map(|_| true)
        }
    };
    let mut done = Vec::new();
    // Cells to split, the largest-looking first (`looks` is positive, so
    // its bits order like it), ties in curve order.
    let mut heap = std::collections::BinaryHeap::new();
    match state(MortonKey::ROOT) {
        None => return done,
        Some(false) => return vec![MortonKey::ROOT],
        Some(true) => heap.push((
            looks(tree, MortonKey::ROOT, eye).to_bits(),
            Reverse(MortonKey::ROOT),
        )),
    }
    let mut count = 1;
    while let Some((_, Reverse(key))) = heap.pop() {
        let children: Vec<(MortonKey, bool)> = (0..8)
            .filter_map(|o| key.child(o))
            .filter_map(|c| state(c).map(|split| (c, split)))
            .collect();
        if count - 1 + children.len() > cap {
            done.push(key);
            break;
        }
        count += children.len() - 1;
        for (child, split) in children {
            if split {
                heap.push((looks(tree, child, eye).to_bits(), Reverse(child)));
            } else {
                done.push(child);
            }
        }
    }
    done.extend(heap.into_iter().map(|(_, Reverse(k))| k));
    done.sort_unstable();
    done
}

/// The cells at `level` that hold the keys (sorted along the curve, as
/// gray keys are), each once; a key at `level` or coarser is its own cell.
fn cells_at(keys: impl Iterator<Item = MortonKey>, level: u8) -> impl Iterator<Item = MortonKey> {
    let mut last = None;
    // The keys inside one cell are contiguous along the curve.
    keys.filter_map(move |k| {
        let cell = k.ancestor(level).unwrap_or(k);
        (last != Some(cell)).then(|| {
            last = Some(cell);
            cell
        })
    })
}

/// The deepest level at which [`cells_at`] gives at most `cap` cells (the
/// root's level 0 when none does): their number grows with the level, so
/// a binary search over the levels finds it.
fn display_level<I: Iterator<Item = MortonKey>>(keys: impl Fn() -> I, cap: usize) -> u8 {
    let (mut lo, mut hi) = (0u8, octree_core::MAX_LEVEL);
    while lo < hi {
        let mid = lo + (hi - lo).div_ceil(2);
        if cells_at(keys(), mid).count() <= cap {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw_data::tests::two_boxes;
    use octree_core::OccupancyParams;

    #[test]
    fn box_selection_filters_and_caps() {
        let scene = two_boxes();
        let tree = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.25)).unwrap();
        let gray = tree.gray_count();
        let all = select_boxes(&tree, &BoxFilter::default(), None);
        assert_eq!((all.matching, all.boxes.len()), (gray, gray));
        assert!(all.boxes.iter().all(|b| b.color == palette::GRAY_LEAF));
        let capped = select_boxes(
            &tree,
            &BoxFilter {
                cap: 10,
                ..BoxFilter::default()
            },
            None,
        );
        assert_eq!(capped.matching, gray);
        assert!(!capped.boxes.is_empty() && capped.boxes.len() <= 10);
        let both = select_boxes(
            &tree,
            &BoxFilter {
                empty: true,
                ..BoxFilter::default()
            },
            None,
        );
        assert_eq!(both.matching, tree.leaf_count());
        let none = select_boxes(
            &tree,
            &BoxFilter {
                min_level: 30,
                ..BoxFilter::default()
            },
            None,
        );
        assert!(none.boxes.is_empty() && none.matching == 0);
    }

    /// Merged gray leaves against brute force: at the display level the
    /// distinct ancestors fit the cap and one level deeper they do not,
    /// the drawn boxes are those ancestors, and every gray leaf lies in
    /// one of them.
    #[test]
    fn gray_leaves_over_the_cap_merge_to_the_deepest_level_that_fits() {
        let scene = two_boxes();
        let tree = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.1)).unwrap();
        let keys: Vec<MortonKey> = tree.gray_keys().collect();
        let root = tree.root();
        let ancestors = |level: u8| {
            keys.iter()
                .map(|k| k.ancestor(level).unwrap_or(*k))
                .collect::<std::collections::BTreeSet<_>>()
        };
        for cap in [1, 7, 40, 300, keys.len() - 1] {
            let s = select_boxes(
                &tree,
                &BoxFilter {
                    cap,
                    ..BoxFilter::default()
                },
                None,
            );
            let (level, finest) = s.merged_levels.expect("over the cap");
            assert_eq!(level, finest, "one level without an eye");
            let want = ancestors(level);
            assert!(want.len() <= cap, "cap {cap}: {}", want.len());
            if level < tree.depth() {
                assert!(ancestors(level + 1).len() > cap, "cap {cap}, level {level}");
            }
            let drawn: Vec<[f32; 3]> = s.boxes.iter().map(|b| b.min).collect();
            let expected: Vec<[f32; 3]> = want
                .iter()
                .map(|&k| root.cell_bounds(k).min.to_array())
                .collect();
            assert_eq!(drawn, expected, "cap {cap}");
            for k in &keys {
                let c = root.cell_bounds(*k).center();
                assert!(
                    s.boxes.iter().any(|b| {
                        (0..3).all(|i| c[i] >= b.min[i] && c[i] <= b.min[i] + b.size[i])
                    }),
                    "cap {cap}: {k:?} not covered"
                );
            }
        }
        let fits = select_boxes(&tree, &BoxFilter::default(), None);
        assert_eq!((fits.merged_levels, fits.boxes.len()), (None, keys.len()));
    }

    /// Cells merged by distance against their definition: within the cap,
    /// every gray leaf in exactly one drawn cell, each drawn cell holding
    /// gray, no drawn cell looking larger than a cell that was split (the
    /// drawn cells' ancestors) unless it is a gray leaf, near cells finer
    /// than far ones, and one more cell of cap would not be coarser.
    #[test]
    fn gray_leaves_over_the_cap_merge_by_distance_to_the_eye() {
        let scene = two_boxes();
        let tree = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.05)).unwrap();
        let keys: Vec<MortonKey> = tree.gray_keys().collect();
        let b = tree.root().cell_bounds(MortonKey::ROOT);
        let eye = b.min - (b.max - b.min) * 0.1;
        for cap in [1, 9, 60, 500, keys.len() / 3] {
            let cells = lod_cells(&tree, eye, cap);
            assert!(
                !cells.is_empty() && cells.len() <= cap,
                "cap {cap}: {}",
                cells.len()
            );
            assert!(cells.windows(2).all(|w| w[0] < w[1]));
            for k in &keys {
                let holders = cells.iter().filter(|c| c.contains(*k)).count();
                assert_eq!(holders, 1, "cap {cap}: {k:?}");
            }
            let split: std::collections::BTreeSet<MortonKey> = cells
                .iter()
                .flat_map(|c| std::iter::successors(c.parent(), |p| p.parent()))
                .collect();
            let smallest_split = split
                .iter()
                .map(|&k| looks(&tree, k, eye))
                .fold(f32::INFINITY, f32::min);
            for &c in &cells {
                assert!(
                    tree.gray_keys_in(c).next().is_some()
                        || !tree.leaf_at_curve(c.curve_start()).is_empty()
                );
                let gray_leaf = !tree.leaf_at_curve(c.curve_start()).is_empty();
                assert!(
                    gray_leaf || looks(&tree, c, eye) <= smallest_split,
                    "cap {cap}: {c:?}"
                );
            }
            if cap >= 60 {
                // The cell nearest the eye is finer than the farthest.
                let distance = |k: &MortonKey| {
                    let cb = tree.root().cell_bounds(*k);
                    eye.clamp(cb.min, cb.max).distance(eye)
                };
                let near = cells
                    .iter()
                    .min_by(|a, b| distance(a).total_cmp(&distance(b)))
                    .unwrap();
                let far = cells
                    .iter()
                    .max_by(|a, b| distance(a).total_cmp(&distance(b)))
                    .unwrap();
                assert!(near.level() > far.level(), "cap {cap}: {near:?} {far:?}");
            }
            let s = select_boxes(
                &tree,
                &BoxFilter {
                    cap,
                    ..BoxFilter::default()
                },
                Some(eye),
            );
            assert_eq!(s.boxes.len(), cells.len());
            let levels = s.merged_levels.unwrap();
            assert!(levels.0 <= levels.1);
        }
        // No gray leaf, no cell.
        let empty = LinearOctree::from_cells(tree.root(), 3, vec![]).unwrap();
        assert!(lod_cells(&empty, eye, 10).is_empty());
    }
}
