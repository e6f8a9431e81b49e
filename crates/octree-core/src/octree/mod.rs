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

mod blocks;
mod components;
mod graph;
mod gray;
mod leaves;
mod occupancy;
mod query;
mod raw;
mod triangles;
mod voxelize;

pub use components::{BUCKET_LEVELS, ComponentLookup, FreeComponents, RawComponents};
pub use graph::FreeGraph;
pub use gray::GrayKeys;
pub use occupancy::{Marking, OccupancyParams, Resolution, sample_triangle};
pub use query::{Adjacency, Crossing, Hit};
pub use raw::{InvariantError, RawOctree};
pub use triangles::TriangleParams;

use glam::{DVec3, UVec3, Vec3};

use crate::error::OctreeError;
use crate::geometry::Aabb;
use crate::morton::MortonKey;

use gray::Gray;
use leaves::fill_gap;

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
        self.bounds_at(key.level(), key.cell())
    }

    /// Bounds of the cell at `level` with integer coordinates `cell`.
    pub(crate) fn bounds_at(&self, level: u8, cell: UVec3) -> Aabb {
        let h = self.cell_size(level);
        let min = self.min.as_dvec3() + cell.as_dvec3() * h;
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

/// What a local update of an octree did (see
/// [`LinearOctree::update_occupancy`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OctreeUpdate {
    /// The buckets of 64^3 finest cells built again (the cells six levels
    /// above the finest, or the root in a shallower tree), in curve order:
    /// the octree differs from the one it was updated from only inside
    /// them ([`FreeGraph::update`](graph::FreeGraph::update) takes them).
    pub buckets: Vec<MortonKey>,
    /// Triangles that differ between the two scenes (both counted).
    pub triangles: usize,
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
    /// The gray leaves: 4x4x4 block masks when they share a level of two
    /// or more (the usual case: gray leaves sit at the finest level), else
    /// sorted keys.
    gray: Gray,
    payload_kind: PayloadKind,
    payload_start: Vec<u32>,
    payload: Vec<u32>,
    samples: Vec<Vec3>,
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
    /// Whether the build may go on.
    ///
    /// # Errors
    /// [`OctreeError::Cancelled`] once the cancel flag is set.
    pub fn check_cancel(&self) -> Result<(), OctreeError> {
        match &self.cancel {
            Some(flag) if flag.load(std::sync::atomic::Ordering::Relaxed) => {
                Err(OctreeError::Cancelled)
            }
            _ => Ok(()),
        }
    }

    /// Whether a build estimated at `estimate` bytes fits the budget.
    ///
    /// # Errors
    /// [`OctreeError::OverBudget`], naming `what`, the estimate and the
    /// budget, when `estimate` exceeds it.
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
            gray: Gray::from_keys(gray),
            payload_kind,
            payload_start,
            payload,
            samples,
        }
    }

    /// An occupancy octree (no payload) from the voxeliser's words of 64
    /// cells of level `depth` (cell `64 * index[j] + bit` for each set bit
    /// of `mask[j]`): stored as blocks from two levels on, as keys below.
    ///
    /// # Errors
    /// [`OctreeError::InvalidParameter`] for more than `u32::MAX` gray
    /// cells (gray leaves are numbered with `u32`).
    pub(crate) fn from_words(
        root: RootCube,
        depth: u8,
        index: Vec<u64>,
        mask: Vec<u64>,
    ) -> Result<Self, OctreeError> {
        let gray = if depth >= 2 {
            let blocks = blocks::Blocks::from_masks(depth, index, mask).map_err(|e| {
                OctreeError::InvalidParameter {
                    name: "resolution".to_owned(),
                    message: e.0,
                }
            })?;
            Gray::Blocks(blocks)
        } else {
            let sentinel = 1u64 << (3 * u32::from(depth));
            let mut keys = Vec::new();
            for (&i, &m) in index.iter().zip(&mask) {
                let mut bits = m;
                while bits != 0 {
                    let raw = sentinel | (i << 6) | u64::from(bits.trailing_zeros());
                    keys.extend(MortonKey::from_raw(raw));
                    bits &= bits - 1;
                }
            }
            Gray::from_keys(keys)
        };
        Ok(Self {
            root,
            depth,
            gray,
            payload_kind: PayloadKind::None,
            payload_start: vec![],
            payload: vec![],
            samples: vec![],
        })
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

    /// The gray leaves' keys, in curve order (gray leaf `i` is the
    /// `i`-th). They are stored as 4x4x4 block masks when they share a
    /// level of two or more, and made as they are read.
    #[must_use]
    pub fn gray_keys(&self) -> GrayKeys<'_> {
        self.gray.keys()
    }

    /// The key of gray leaf `gray` (below [`LinearOctree::gray_count`]);
    /// a binary search over the blocks when the tree has them.
    ///
    /// # Panics
    /// When `gray` is out of range.
    #[must_use]
    pub fn gray_key(&self, gray: u32) -> MortonKey {
        self.gray.key(gray as usize)
    }

    /// Whether the gray leaves are stored as 4x4x4 block masks (see
    /// [`LinearOctree::gray_keys`]).
    #[must_use]
    pub fn has_gray_blocks(&self) -> bool {
        matches!(self.gray, Gray::Blocks(_))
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
        let mut level = match self.gray.level() {
            Some(level) if self.gray.len() > 0 => level,
            _ => self.gray_keys().map(MortonKey::level).max().unwrap_or(0),
        };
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

    /// Heap bytes of the whole structure (every array, by capacity).
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.gray.bytes()
            + (self.payload_start.capacity() + self.payload.capacity()) * size_of::<u32>()
            + self.samples.capacity() * size_of::<Vec3>()
    }
}
