//! The linear octree: leaves only, in Morton order.
//!
//! Only the *gray* leaves (cells that hold geometry) are stored, as sorted
//! [`MortonKey`]s with a CSR payload (triangle or sample ids); the *empty*
//! leaves are the rest of the root cube, split into the coarsest cells that
//! hold no gray leaf. That is exactly the set of empty leaves a top-down
//! build produces (a cell is split only when it holds geometry), so the
//! structure is complete (its leaves tile the root cube) while storing
//! nothing for empty space, as in Gargantini's linear octrees. Empty leaves
//! are enumerated and located on demand in `O(depth)` each.

mod components;
mod occupancy;
mod query;
mod triangles;
mod voxelize;

pub use components::{BUCKET_LEVELS, ComponentLookup, FreeComponents, RawComponents};
pub use occupancy::{Marking, OccupancyParams, Resolution, sample_triangle};
pub use query::{Adjacency, Crossing, Hit};
pub use triangles::TriangleParams;

use glam::{DVec3, UVec3, Vec3};

use crate::error::OctreeError;
use crate::geometry::Aabb;
use crate::morton::{MAX_LEVEL, MortonKey};

/// The cube the octree subdivides, in the scene's local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootCube {
    /// Smallest corner.
    pub min: Vec3,
    /// Edge length in metres (positive, finite).
    pub size: f32,
}

impl RootCube {
    /// Edge length of the cells at `level`.
    #[must_use]
    pub fn cell_size(&self, level: u8) -> f64 {
        f64::from(self.size) / f64::from(1u32 << level.min(31))
    }

    /// Bounds of the cell `key`.
    #[must_use]
    pub fn cell_bounds(&self, key: MortonKey) -> Aabb {
        let h = self.cell_size(key.level());
        let min = self.min.as_dvec3() + key.cell().as_dvec3() * h;
        Aabb {
            min: min.as_vec3(),
            max: (min + DVec3::splat(h)).as_vec3(),
        }
    }

    /// Integer coordinates of the cell at `level` holding `p`, clamped into
    /// the cube (a point on the far faces belongs to the last cell).
    #[must_use]
    pub fn cell_of(&self, p: Vec3, level: u8) -> UVec3 {
        self.cell_of_f64(p.as_dvec3(), level)
    }

    /// As [`RootCube::cell_of`], for an `f64` point.
    #[must_use]
    pub fn cell_of_f64(&self, p: DVec3, level: u8) -> UVec3 {
        let n = f64::from(1u32 << level);
        let max = n - 1.0;
        let t = (p - self.min.as_dvec3()) / f64::from(self.size) * n;
        // NaN clamps to 0 through `max`/`min` on each side.
        t.floor().clamp(DVec3::ZERO, DVec3::splat(max)).as_uvec3()
    }

    /// Whether `p` lies in the closed cube.
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.min + self.size).all()
    }
}

/// One leaf: its cell and, for a gray leaf, its index among the gray leaves
/// (and so into the payload).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leaf {
    /// The leaf's cell.
    pub key: MortonKey,
    /// Index into [`LinearOctree::gray_keys`] for a gray leaf, `None` for an
    /// empty one.
    pub gray: Option<u32>,
}

impl Leaf {
    /// Whether the leaf holds no geometry.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.gray.is_none()
    }
}

/// What the payload ids of a gray leaf refer to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PayloadKind {
    /// No payload is stored (occupancy only).
    None,
    /// Indices into the scene's triangles.
    Triangles,
    /// Indices into [`LinearOctree::samples`].
    Samples,
}

/// A complete linear octree over a [`RootCube`]. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearOctree {
    root: RootCube,
    depth: u8,
    gray: Vec<MortonKey>,
    payload_kind: PayloadKind,
    payload_start: Vec<u32>,
    payload: Vec<u32>,
    samples: Vec<Vec3>,
}

/// The arrays of a [`LinearOctree`] as plain numbers, for storing it
/// (`planner build --out`) and reading it back with
/// [`LinearOctree::from_raw`], which checks every invariant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawOctree {
    /// The root cube's smallest corner (local frame).
    pub root_min: [f32; 3],
    /// The root cube's side.
    pub root_size: f32,
    /// Deepest level.
    pub depth: u8,
    /// Gray leaves: raw Morton keys, in curve order.
    pub gray: Vec<u64>,
    /// 0 none, 1 triangles, 2 samples.
    pub payload_kind: u8,
    /// Payload offsets per gray leaf (empty without payload).
    pub payload_start: Vec<u32>,
    /// Payload ids.
    pub payload: Vec<u32>,
    /// Sample points (paper sampling).
    pub samples: Vec<[f32; 3]>,
}

/// Limits every build honours: a memory budget, checked against an
/// estimate before the big arrays are allocated (and, for the triangle
/// octree, against the payload as it grows), and a flag another thread can
/// set to cancel the build.
#[derive(Clone, Debug)]
pub struct BuildLimits {
    /// Bytes a build may use (default 8 GiB).
    pub memory_budget: u64,
    /// Set to `true` to stop the build with [`OctreeError::Cancelled`].
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// The default memory budget of a build: 8 GiB.
pub const DEFAULT_MEMORY_BUDGET: u64 = 8 << 30;

impl Default for BuildLimits {
    fn default() -> Self {
        Self {
            memory_budget: DEFAULT_MEMORY_BUDGET,
            cancel: None,
        }
    }
}

impl BuildLimits {
    /// [`OctreeError::Cancelled`] once the cancel flag is set.
    ///
    /// # Errors
    /// As said.
    pub fn check_cancel(&self) -> Result<(), OctreeError> {
        match &self.cancel {
            Some(flag) if flag.load(std::sync::atomic::Ordering::Relaxed) => {
                Err(OctreeError::Cancelled)
            }
            _ => Ok(()),
        }
    }

    /// [`OctreeError::OverBudget`] when `estimate` bytes exceed the budget.
    ///
    /// # Errors
    /// As said.
    pub fn check_memory(&self, what: &str, estimate: u64) -> Result<(), OctreeError> {
        if estimate > self.memory_budget {
            return Err(OctreeError::OverBudget {
                what: what.to_owned(),
                estimate,
                limit: self.memory_budget,
            });
        }
        Ok(())
    }

    pub(crate) fn cancelled(&self) -> bool {
        self.check_cancel().is_err()
    }
}

/// An invariant [`LinearOctree::validate`] found broken.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("octree invariant broken: {0}")]
pub struct InvariantError(pub String);

/// Calls `emit` with the coarsest cells that tile the curve range `a..b`
/// (positions at [`MAX_LEVEL`]), in order.
fn fill_gap(mut a: u64, b: u64, mut emit: impl FnMut(MortonKey)) {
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
const CURVE_END: u64 = 1u64 << (3 * MAX_LEVEL as u32);

impl LinearOctree {
    /// Assembles an octree from sorted, disjoint gray keys and their payload.
    /// Builders call this; [`LinearOctree::validate`] checks the result.
    pub(crate) fn from_parts(
        root: RootCube,
        depth: u8,
        gray: Vec<MortonKey>,
        payload_kind: PayloadKind,
        payload_start: Vec<u32>,
        payload: Vec<u32>,
        samples: Vec<Vec3>,
    ) -> Self {
        Self {
            root,
            depth,
            gray,
            payload_kind,
            payload_start,
            payload,
            samples,
        }
    }

    /// An occupancy octree (no payload) from gray cells given directly,
    /// such as blocked voxels of a voxel map: sorted along the curve and
    /// deduplicated here. Cells may have any level up to `depth`.
    ///
    /// # Errors
    /// An [`InvariantError`] when two cells overlap, a cell is deeper than
    /// `depth`, or the root cube is not finite and positive.
    pub fn from_cells(
        root: RootCube,
        depth: u8,
        mut cells: Vec<MortonKey>,
    ) -> Result<Self, InvariantError> {
        cells.sort_unstable();
        cells.dedup();
        let tree = Self::from_parts(
            root,
            depth,
            cells,
            PayloadKind::None,
            vec![],
            vec![],
            vec![],
        );
        tree.validate()?;
        Ok(tree)
    }

    /// The subdivided cube.
    #[must_use]
    pub fn root(&self) -> RootCube {
        self.root
    }

    /// The deepest level a leaf may have (the finest cells have side
    /// `root.size / 2^depth`).
    #[must_use]
    pub fn depth(&self) -> u8 {
        self.depth
    }

    /// The gray leaves' keys, sorted along the Morton curve.
    #[must_use]
    pub fn gray_keys(&self) -> &[MortonKey] {
        &self.gray
    }

    /// What the payload ids refer to.
    #[must_use]
    pub fn payload_kind(&self) -> PayloadKind {
        self.payload_kind
    }

    /// Payload ids (triangle or sample indices) of gray leaf `gray`; empty
    /// when the octree stores no payload.
    #[must_use]
    pub fn payload(&self, gray: u32) -> &[u32] {
        let g = gray as usize;
        match (self.payload_start.get(g), self.payload_start.get(g + 1)) {
            (Some(&a), Some(&b)) => &self.payload[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Surface samples (paper sampling mode only), in the local frame.
    #[must_use]
    pub fn samples(&self) -> &[Vec3] {
        &self.samples
    }

    /// Number of gray leaves.
    #[must_use]
    pub fn gray_count(&self) -> usize {
        self.gray.len()
    }

    /// Number of empty leaves and the deepest leaf level, in one pass over
    /// the gaps (empty leaves are counted, not stored).
    #[must_use]
    pub fn leaf_stats(&self) -> (usize, u8) {
        let mut empty = 0;
        let mut level = self.gray.iter().map(|k| k.level()).max().unwrap_or(0);
        self.for_each_gap(|a, b| {
            fill_gap(a, b, |k| {
                empty += 1;
                level = level.max(k.level());
            });
        });
        (empty, level)
    }

    /// Number of empty leaves.
    #[must_use]
    pub fn empty_count(&self) -> usize {
        self.leaf_stats().0
    }

    /// Number of leaves, gray and empty.
    #[must_use]
    pub fn leaf_count(&self) -> usize {
        self.gray_count() + self.empty_count()
    }

    /// Deepest level of any leaf.
    #[must_use]
    pub fn max_leaf_level(&self) -> u8 {
        self.leaf_stats().1
    }

    /// The octree's arrays as plain numbers.
    #[must_use]
    pub fn to_raw(&self) -> RawOctree {
        RawOctree {
            root_min: self.root.min.to_array(),
            root_size: self.root.size,
            depth: self.depth,
            gray: self.gray.iter().map(|k| k.raw()).collect(),
            payload_kind: match self.payload_kind {
                PayloadKind::None => 0,
                PayloadKind::Triangles => 1,
                PayloadKind::Samples => 2,
            },
            payload_start: self.payload_start.clone(),
            payload: self.payload.clone(),
            samples: self.samples.iter().map(Vec3::to_array).collect(),
        }
    }

    /// An octree from stored arrays, after checking them: keys, order,
    /// depth, payload offsets and ids ([`LinearOctree::validate`]), and, for
    /// a triangle payload, ids below `triangles` (the scene's count).
    ///
    /// # Errors
    /// [`InvariantError`] naming the first broken invariant.
    pub fn from_raw(raw: RawOctree, triangles: usize) -> Result<Self, InvariantError> {
        if let Some((i, k)) = raw
            .gray
            .iter()
            .enumerate()
            .find(|(_, k)| MortonKey::from_raw(**k).is_none())
        {
            return Err(InvariantError(format!(
                "gray leaf {i}: {k:#x} is not a key"
            )));
        }
        // Checked above; a plain map collects in place (no second array).
        let gray: Vec<MortonKey> = raw
            .gray
            .into_iter()
            .map(|k| MortonKey::from_raw(k).unwrap_or(MortonKey::ROOT))
            .collect();
        let payload_kind = match raw.payload_kind {
            0 => PayloadKind::None,
            1 => PayloadKind::Triangles,
            2 => PayloadKind::Samples,
            k => return Err(InvariantError(format!("unknown payload kind {k}"))),
        };
        if payload_kind == PayloadKind::Triangles
            && let Some(&t) = raw.payload.iter().find(|&&t| t as usize >= triangles)
        {
            return Err(InvariantError(format!(
                "triangle {t} out of range ({triangles} triangles)"
            )));
        }
        let tree = Self::from_parts(
            RootCube {
                min: Vec3::from_array(raw.root_min),
                size: raw.root_size,
            },
            raw.depth,
            gray,
            payload_kind,
            raw.payload_start,
            raw.payload,
            raw.samples.into_iter().map(Vec3::from_array).collect(),
        );
        tree.validate()?;
        Ok(tree)
    }

    /// Heap bytes of the whole structure (every array, by capacity).
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.gray.capacity() * size_of::<MortonKey>()
            + (self.payload_start.capacity() + self.payload.capacity()) * size_of::<u32>()
            + self.samples.capacity() * size_of::<Vec3>()
    }

    fn for_each_gap(&self, mut f: impl FnMut(u64, u64)) {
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
    fn search(&self, position: u64) -> Result<usize, usize> {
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

    /// Checks every structural invariant: gray keys sorted, disjoint and no
    /// deeper than `depth`; the root cube finite and positive; payload
    /// offsets monotone and in range, each gray leaf with a non-empty
    /// payload when a payload is kept; sample ids in range.
    ///
    /// # Errors
    /// The first broken invariant.
    pub fn validate(&self) -> Result<(), InvariantError> {
        let fail = |m: String| Err(InvariantError(m));
        if !(self.root.min.is_finite() && self.root.size.is_finite() && self.root.size > 0.0) {
            return fail(format!("bad root cube {:?}", self.root));
        }
        if self.depth > MAX_LEVEL {
            return fail(format!("depth {} > {MAX_LEVEL}", self.depth));
        }
        let mut previous_end = 0u64;
        for (i, key) in self.gray.iter().enumerate() {
            let level = key.level();
            if level > self.depth {
                return fail(format!("gray leaf {i} {key:?} deeper than {}", self.depth));
            }
            let start = key.curve_start();
            if i > 0 && start < previous_end {
                return fail(format!(
                    "gray leaves {} and {i} overlap or are unsorted",
                    i - 1
                ));
            }
            previous_end = start + (1u64 << (3 * u32::from(MAX_LEVEL - level)));
        }
        match self.payload_kind {
            PayloadKind::None => {
                if !self.payload.is_empty() || !self.payload_start.is_empty() {
                    return fail("payload stored for an occupancy octree".to_owned());
                }
            }
            PayloadKind::Triangles | PayloadKind::Samples => {
                if self.payload_start.len() != self.gray.len() + 1 {
                    return fail("payload offsets do not match the gray leaves".to_owned());
                }
                if self.payload_start.first() != Some(&0)
                    || self.payload_start.last().map(|&n| n as usize) != Some(self.payload.len())
                {
                    return fail("payload offsets do not span the payload".to_owned());
                }
                if let Some(i) = self.payload_start.windows(2).position(|w| w[0] >= w[1]) {
                    return fail(format!("gray leaf {i} has an empty or negative payload"));
                }
                if self.payload_kind == PayloadKind::Samples
                    && self
                        .payload
                        .iter()
                        .any(|&s| s as usize >= self.samples.len())
                {
                    return fail("sample id out of range".to_owned());
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
