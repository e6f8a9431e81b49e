//! The triangle ("precise") build for walking and crawling characters: each
//! triangle goes to every leaf it overlaps; a leaf splits while it holds
//! more than `max_per_leaf` triangles and depth allows, unless the split
//! cannot separate them: below twice the scene's tolerance, or when two
//! children would each keep all of the leaf's triangles (a fan of more than
//! `max_per_leaf` triangles around an edge or a vertex on a child boundary
//! would otherwise split to the deepest level all along that edge).

use glam::DVec3;
use rayon::prelude::*;

use super::{BuildLimits, LinearOctree, PayloadKind, RootCube};
use crate::error::OctreeError;
use crate::morton::{MAX_LEVEL, MortonKey};
use crate::predicates::triangle_box_overlap;
use crate::scene::Scene;

/// Parameters of the triangle build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleParams {
    /// A leaf holding more triangles than this splits (if depth allows).
    pub max_per_leaf: usize,
    /// The deepest level a leaf may have (at most 21).
    pub max_depth: u8,
    /// Triangles in a node from which its children are built in parallel.
    /// The default (64) comes from the `threshold` benchmark: parallel
    /// children were faster on 2 threads for every scene size measured (50
    /// to 8,000 triangles, 1.5 to 1.7 times).
    pub parallel_threshold: usize,
    /// The most gray leaves the build makes; `None` is 64 a triangle plus
    /// 2^20.
    /// The build goes level by level and, when splitting the next level
    /// would pass the bound, keeps that level's cells as leaves (whatever
    /// they hold), so a scene whose triangles cannot be separated (stacks
    /// of overlapping, nearly coplanar triangles) cannot blow up; the result
    /// is the same for any number of threads.
    pub max_leaves: Option<usize>,
}

impl Default for TriangleParams {
    fn default() -> Self {
        Self {
            max_per_leaf: 8,
            max_depth: MAX_LEVEL,
            parallel_threshold: 64,
            max_leaves: None,
        }
    }
}

impl RootCube {
    /// The cube centred on `scene`'s bounds with side its largest extent.
    #[must_use]
    pub fn around(scene: &Scene) -> Self {
        let b = scene.bounds();
        let size = b.extent().max_element().max(scene.eps());
        Self {
            min: b.center() - size / 2.0,
            size,
        }
    }
}

struct Builder<'l> {
    /// Triangle corners in `f64`, with their bounds (min, max) for a quick
    /// rejection before the separating-axis test.
    corners: Vec<[DVec3; 3]>,
    bounds: Vec<(DVec3, DVec3)>,
    root: RootCube,
    params: TriangleParams,
    /// Growth of every cell, so that triangles touching within the scene's
    /// tolerance land in both cells.
    slack: f64,
    limits: &'l BuildLimits,
    /// Bytes held before the levels start (corners and bounds).
    upfront_bytes: u64,
}

type Leaves = Vec<(MortonKey, Vec<u32>)>;

impl Builder<'_> {
    fn overlaps(&self, t: u32, center: DVec3, half: DVec3) -> bool {
        let (lo, hi) = self.bounds[t as usize];
        if (lo - center).cmpgt(half).any() || (center - hi).cmpgt(half).any() {
            return false;
        }
        triangle_box_overlap(self.corners[t as usize], center, half)
    }

    /// One cell's fate: a leaf, or its non-empty children with their
    /// triangles. The rules: at most `max_per_leaf` triangles, the depth
    /// limit, cells not below twice the tolerance, and no split when two
    /// children would each keep every triangle (fans round an edge).
    fn step(&self, key: MortonKey, triangles: &[u32]) -> Option<Leaves> {
        if triangles.len() <= self.params.max_per_leaf || key.level() >= self.params.max_depth {
            return None;
        }
        if self.root.cell_size(key.level() + 1) < 2.0 * self.slack {
            return None;
        }
        let parallel = crate::parallel::take(triangles.len() >= self.params.parallel_threshold);
        let child = |octant: u8| {
            let child = key.child(octant).unwrap_or(key);
            let b = self.root.cell_bounds(child);
            let center = (b.min.as_dvec3() + b.max.as_dvec3()) * 0.5;
            let half = (b.max.as_dvec3() - b.min.as_dvec3()) * 0.5 + DVec3::splat(self.slack);
            let set = triangles
                .iter()
                .copied()
                .filter(|&t| self.overlaps(t, center, half))
                .collect::<Vec<u32>>();
            (child, set)
        };
        let children: Leaves = if parallel {
            (0..8u8).into_par_iter().map(child).collect()
        } else {
            (0..8u8).map(child).collect()
        };
        let full = children
            .iter()
            .filter(|c| c.1.len() == triangles.len())
            .count();
        if full >= 2 {
            return None;
        }
        Some(children.into_iter().filter(|c| !c.1.is_empty()).collect())
    }

    /// The leaves, level by level (see [`TriangleParams::max_leaves`]),
    /// in curve order.
    fn build(&self, all: Vec<u32>, max_leaves: usize) -> Result<Leaves, OctreeError> {
        let mut leaves: Leaves = Vec::new();
        let mut frontier: Leaves = if all.is_empty() {
            Vec::new()
        } else {
            vec![(MortonKey::ROOT, all)]
        };
        let mut kept_bytes = 0u64;
        while !frontier.is_empty() {
            self.limits.check_cancel()?;
            let work: usize = frontier.iter().map(|c| c.1.len()).sum();
            let steps: Vec<Option<Leaves>> =
                if crate::parallel::take(work >= self.params.parallel_threshold) {
                    frontier.par_iter().map(|(k, t)| self.step(*k, t)).collect()
                } else {
                    frontier.iter().map(|(k, t)| self.step(*k, t)).collect()
                };
            let new_cells: usize = steps.iter().flatten().map(Vec::len).sum();
            let staying = steps.iter().filter(|s| s.is_none()).count();
            let level_bytes: u64 = steps
                .iter()
                .flatten()
                .flatten()
                .map(|c| 4 * c.1.len() as u64)
                .sum();
            let frontier_bytes: u64 = frontier.iter().map(|c| 4 * c.1.len() as u64).sum();
            self.limits.check_memory(
                "the triangle octree",
                self.upfront_bytes + kept_bytes + frontier_bytes + level_bytes,
            )?;
            if leaves.len() + staying + new_cells > max_leaves {
                // Splitting this level would pass the bound: its cells stay.
                leaves.extend(frontier);
                break;
            }
            let mut next = Vec::with_capacity(new_cells);
            for (cell, step) in frontier.into_iter().zip(steps) {
                if let Some(children) = step {
                    next.extend(children);
                } else {
                    kept_bytes += 4 * cell.1.len() as u64;
                    leaves.push(cell);
                }
            }
            frontier = next;
        }
        // Disjoint cells: their curve starts give the curve order.
        if crate::parallel::take(leaves.len() >= self.params.parallel_threshold) {
            leaves.par_sort_unstable_by_key(|c| c.0.curve_start());
        } else {
            leaves.sort_unstable_by_key(|c| c.0.curve_start());
        }
        Ok(leaves)
    }
}

impl LinearOctree {
    /// Builds the triangle octree of `scene` over [`RootCube::around`]:
    /// gray leaves list the triangles that overlap them (exact test, cells
    /// grown by the scene's tolerance). Deterministic for any thread count.
    ///
    /// # Errors
    /// [`OctreeError::InvalidParameter`] for `max_per_leaf == 0` or a depth
    /// above 21.
    pub fn build_triangles(scene: &Scene, params: &TriangleParams) -> Result<Self, OctreeError> {
        Self::build_triangles_limited(scene, params, &BuildLimits::default())
    }

    /// [`LinearOctree::build_triangles`] under `limits`: before each level
    /// is kept, the triangle lists held (leaves so far, the level, its
    /// children) are checked against the memory budget, and the cancel flag
    /// is polled at every level.
    ///
    /// # Errors
    /// Bad parameters, [`OctreeError::OverBudget`], [`OctreeError::Cancelled`].
    pub fn build_triangles_limited(
        scene: &Scene,
        params: &TriangleParams,
        limits: &BuildLimits,
    ) -> Result<Self, OctreeError> {
        if params.max_per_leaf == 0 {
            return Err(OctreeError::InvalidParameter {
                name: "max per leaf".to_owned(),
                message: "must be at least 1".to_owned(),
            });
        }
        if params.max_depth > MAX_LEVEL {
            return Err(OctreeError::InvalidParameter {
                name: "max depth".to_owned(),
                message: format!("must be at most {MAX_LEVEL}, not {}", params.max_depth),
            });
        }
        let root = RootCube::around(scene);
        // The per-triangle corners and bounds, and the root's list.
        let upfront = scene.triangles().len() as u64 * (72 + 48 + 4);
        limits.check_memory("the triangle octree", upfront)?;
        limits.check_cancel()?;
        let corners: Vec<[DVec3; 3]> = (0..scene.triangles().len())
            .map(|t| scene.triangle(t).map(glam::Vec3::as_dvec3))
            .collect();
        let bounds = corners
            .iter()
            .map(|c| (c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2])))
            .collect();
        let builder = Builder {
            corners,
            bounds,
            root,
            params: *params,
            slack: f64::from(scene.eps()),
            limits,
            upfront_bytes: upfront,
        };
        let all: Vec<u32> = (0..scene.triangles().len() as u32).collect();
        let max_leaves = params
            .max_leaves
            .unwrap_or_else(|| 64usize.saturating_mul(all.len()).saturating_add(1 << 20));
        let leaves = builder.build(all, max_leaves)?;
        let mut gray = Vec::with_capacity(leaves.len());
        let mut start = Vec::with_capacity(leaves.len() + 1);
        let mut payload = Vec::new();
        for (key, triangles) in leaves {
            gray.push(key);
            start.push(payload.len() as u32);
            payload.extend(triangles);
        }
        start.push(payload.len() as u32);
        Ok(Self::from_parts(
            root,
            params.max_depth,
            gray,
            PayloadKind::Triangles,
            start,
            payload,
            Vec::new(),
        ))
    }
}
