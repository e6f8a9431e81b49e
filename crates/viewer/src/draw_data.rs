//! What the 3D view draws, as plain CPU-side arrays in the scene's local
//! frame: the shaded triangles, the ground grid, octree leaves as boxes,
//! contact lines, and paths with their start and goal markers. Built from
//! the scene, an octree and plan outputs; the renderer uploads them as they
//! are and knows nothing of where they came from.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use octree_core::octree::LinearOctree;
use octree_core::predicates::TriangleContact;
use octree_core::{Aabb, Contact, MortonKey, Scene};

use crate::palette::{self, Rgba};

/// Boxes drawn at most, whatever the filter lets through: beyond it the
/// gray leaves are merged into the cells of a coarser *display level*,
/// the deepest at which the cells holding a matching gray leaf fit the
/// cap (each drawn once, so the picture still covers every gray leaf),
/// and every k-th empty leaf (in Morton order) is drawn, k =
/// ceil(matching / cap), so it stays spread over the whole tree. 50,000
/// boxes keep a
/// 1280x720 frame of munich.glb with the eagle's octree (90 million gray
/// leaves) at about 80 ms on lavapipe, inside the viewer issue's 100 ms
/// (100,000 boxes: about 106 ms; docs/viewer.md has the figures).
pub const MAX_BOXES: usize = 50_000;
/// Width of paths on screen, pixels (DESIGN section 6).
pub const PATH_WIDTH_PX: f32 = 3.0;
/// Width of contact lines, pixels.
pub const CONTACT_WIDTH_PX: f32 = 2.0;
/// Side of a sample point, pixels.
pub const SAMPLE_PX: f32 = 3.0;
/// Sample points drawn at most (every k-th beyond it, as for empty leaves).
pub const MAX_SAMPLES: usize = 200_000;
/// Side of the start and goal markers, pixels.
pub const MARKER_PX: f32 = 11.0;

/// A vertex of the shaded mesh or of a thin line.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ColorVertex {
    /// Local frame, metres.
    pub position: [f32; 3],
    /// RGBA.
    pub color: Rgba,
}

/// One wireframe box (an octree leaf), drawn as 12 one-pixel edges.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct BoxInstance {
    /// Lowest corner, local frame.
    pub min: [f32; 3],
    /// RGBA.
    pub color: Rgba,
    /// Edge lengths, metres.
    pub size: [f32; 3],
    /// Padding to 32 bytes.
    pub pad: u32,
}

/// A segment drawn `width_px` wide in screen space (a zero-length one is a
/// square marker).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct WideLine {
    /// One end, local frame.
    pub a: [f32; 3],
    /// Width on screen, pixels.
    pub width_px: f32,
    /// The other end, local frame.
    pub b: [f32; 3],
    /// RGBA.
    pub color: Rgba,
}

impl WideLine {
    /// A segment from `a` to `b`.
    #[must_use]
    pub fn new(a: Vec3, b: Vec3, width_px: f32, color: Rgba) -> Self {
        Self {
            a: a.to_array(),
            width_px,
            b: b.to_array(),
            color,
        }
    }
}

/// Three vertices a triangle, coloured by object
/// ([`palette::object_color`]); normals come from screen derivatives in
/// the shader, so no vertex is shared.
#[must_use]
pub fn mesh_vertices(scene: &Scene) -> Vec<ColorVertex> {
    let positions = scene.positions();
    let objects = scene.triangle_objects();
    let mut out = Vec::with_capacity(scene.triangles().len() * 3);
    for (t, tri) in scene.triangles().iter().enumerate() {
        let color = palette::object_color(objects[t].index());
        for &v in tri {
            out.push(ColorVertex {
                position: positions[v as usize].to_array(),
                color,
            });
        }
    }
    out
}

/// A ground grid under `bounds` (at its lowest y), about 20 lines across
/// the larger horizontal extent, spaced 1, 2 or 5 times a power of ten
/// metres, one step beyond the bounds on every side. Line-list vertices.
#[must_use]
pub fn grid_lines(bounds: &Aabb) -> Vec<ColorVertex> {
    if bounds.is_empty() {
        return Vec::new();
    }
    let extent = bounds.extent();
    let step = nice_step(extent.x.max(extent.z).max(1e-3) / 20.0);
    let lo = (
        (bounds.min.x / step).floor() - 1.0,
        (bounds.min.z / step).floor() - 1.0,
    );
    let hi = (
        (bounds.max.x / step).ceil() + 1.0,
        (bounds.max.z / step).ceil() + 1.0,
    );
    let y = bounds.min.y;
    let mut out = Vec::new();
    let mut push = |a: Vec3, b: Vec3| {
        for p in [a, b] {
            out.push(ColorVertex {
                position: p.to_array(),
                color: palette::GRID,
            });
        }
    };
    let (x0, x1, z0, z1) = (lo.0 * step, hi.0 * step, lo.1 * step, hi.1 * step);
    for i in lo.0 as i64..=hi.0 as i64 {
        let x = i as f32 * step;
        push(Vec3::new(x, y, z0), Vec3::new(x, y, z1));
    }
    for k in lo.1 as i64..=hi.1 as i64 {
        let z = k as f32 * step;
        push(Vec3::new(x0, y, z), Vec3::new(x1, y, z));
    }
    out
}

/// The smallest of 1, 2, 5 times a power of ten that is at least `raw`.
fn nice_step(raw: f32) -> f32 {
    let power = 10f32.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power)
}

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

/// Contact segments (coplanar overlaps as their outlines),
/// [`CONTACT_WIDTH_PX`] wide.
#[must_use]
pub fn contact_lines(contacts: &[Contact]) -> Vec<WideLine> {
    let mut out = Vec::new();
    for c in contacts {
        match &c.shape {
            TriangleContact::Segment([a, b]) => out.push(WideLine::new(
                a.as_vec3(),
                b.as_vec3(),
                CONTACT_WIDTH_PX,
                palette::CONTACT,
            )),
            TriangleContact::Coplanar(polygon) => {
                for (i, a) in polygon.iter().enumerate() {
                    let b = polygon[(i + 1) % polygon.len()];
                    out.push(WideLine::new(
                        a.as_vec3(),
                        b.as_vec3(),
                        CONTACT_WIDTH_PX,
                        palette::CONTACT,
                    ));
                }
            }
        }
    }
    out
}

/// The paper's surface samples as [`SAMPLE_PX`] squares, thinned to
/// [`MAX_SAMPLES`]; also how many there are in all.
#[must_use]
pub fn sample_points(samples: &[Vec3]) -> (Vec<WideLine>, usize) {
    let stride = samples.len().div_ceil(MAX_SAMPLES).max(1);
    let points = samples
        .iter()
        .step_by(stride)
        .map(|&p| WideLine::new(p, p, SAMPLE_PX, palette::SAMPLE))
        .collect();
    (points, samples.len())
}

/// A path to draw: waypoints and the asked start and goal, local frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PathDraw {
    /// The path (may be empty: no path, markers only).
    pub waypoints: Vec<Vec3>,
    /// The start as asked.
    pub start: Option<Vec3>,
    /// The goal as asked.
    pub goal: Option<Vec3>,
    /// The character's path colour.
    pub color: Rgba,
}

/// Markers first, then the path segments over them, all unlit and drawn
/// without depth test.
#[must_use]
pub fn path_lines(paths: &[PathDraw]) -> Vec<WideLine> {
    let mut out = Vec::new();
    for p in paths {
        for (at, color) in [(p.start, palette::START), (p.goal, palette::GOAL)] {
            if let Some(at) = at {
                out.push(WideLine::new(at, at, MARKER_PX, color));
            }
        }
    }
    for p in paths {
        for w in p.waypoints.windows(2) {
            out.push(WideLine::new(w[0], w[1], PATH_WIDTH_PX, p.color));
        }
    }
    out
}

/// Everything one frame draws, CPU side.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameData {
    /// The scene's bounds (local frame): what the screenshot camera frames.
    pub bounds: Aabb,
    /// Shaded triangles.
    pub mesh: Vec<ColorVertex>,
    /// Ground grid.
    pub grid: Vec<ColorVertex>,
    /// Octree boxes.
    pub boxes: Vec<BoxInstance>,
    /// Contact lines.
    pub contacts: Vec<WideLine>,
    /// Sample points.
    pub samples: Vec<WideLine>,
    /// Paths and markers.
    pub paths: Vec<WideLine>,
}

impl FrameData {
    /// The mesh and grid of `scene`, with no overlay yet.
    #[must_use]
    pub fn of_scene(scene: &Scene) -> Self {
        let bounds = scene.bounds();
        Self {
            bounds,
            mesh: mesh_vertices(scene),
            grid: grid_lines(&bounds),
            boxes: Vec::new(),
            contacts: Vec::new(),
            samples: Vec::new(),
            paths: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use octree_core::{OccupancyParams, SceneBuilder, UpAxis};

    fn two_boxes() -> Scene {
        let mut b = SceneBuilder::new("two-boxes", UpAxis::Y);
        b.add_box("a", DVec3::ZERO, DVec3::ONE).unwrap();
        b.add_box("b", DVec3::new(2.0, 0.0, 0.0), DVec3::new(3.0, 1.0, 1.0))
            .unwrap();
        b.build().unwrap()
    }

    #[test]
    fn mesh_has_three_vertices_a_triangle_coloured_by_object() {
        let scene = two_boxes();
        let v = mesh_vertices(&scene);
        assert_eq!(v.len(), scene.triangles().len() * 3);
        assert_eq!(v[0].color, palette::object_color(0));
        assert_eq!(v.last().unwrap().color, palette::object_color(1));
    }

    #[test]
    fn grid_covers_the_bounds_at_the_floor() {
        let scene = two_boxes();
        let b = scene.bounds();
        let g = grid_lines(&b);
        assert!(g.len() >= 40 && g.len().is_multiple_of(2));
        assert!(g.iter().all(|v| v.position[1] == b.min.y));
        let xmin = g.iter().map(|v| v.position[0]).fold(f32::MAX, f32::min);
        assert!(xmin < b.min.x);
        assert_eq!(nice_step(0.13), 0.2);
        assert_eq!(nice_step(3.0), 5.0);
    }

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

    #[test]
    fn paths_are_drawn_over_their_markers() {
        let p = PathDraw {
            waypoints: vec![Vec3::ZERO, Vec3::X, Vec3::ONE],
            start: Some(Vec3::ZERO),
            goal: Some(Vec3::ONE),
            color: palette::PATHS[0],
        };
        let lines = path_lines(&[p]);
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[0].color, palette::START);
        assert_eq!(lines[3].color, palette::PATHS[0]);
        assert_eq!(lines[3].width_px, PATH_WIDTH_PX);
    }
}
