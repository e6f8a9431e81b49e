//! The triangle ("precise") build for walking and crawling characters: each
//! triangle goes to every leaf it overlaps; a leaf splits while it holds
//! more than `max_per_leaf` triangles and depth allows, unless the split
//! cannot separate them: below twice the scene's tolerance, or when two
//! children would each keep all of the leaf's triangles (a fan of more than
//! `max_per_leaf` triangles around an edge or a vertex on a child boundary
//! would otherwise split to the deepest level all along that edge).

use glam::DVec3;
use rayon::prelude::*;

use super::{LinearOctree, PayloadKind, RootCube};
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
}

impl Default for TriangleParams {
    fn default() -> Self {
        Self {
            max_per_leaf: 8,
            max_depth: MAX_LEVEL,
            parallel_threshold: 64,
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

struct Builder {
    /// Triangle corners in `f64`, with their bounds (min, max) for a quick
    /// rejection before the separating-axis test.
    corners: Vec<[DVec3; 3]>,
    bounds: Vec<(DVec3, DVec3)>,
    root: RootCube,
    params: TriangleParams,
    /// Growth of every cell, so that triangles touching within the scene's
    /// tolerance land in both cells.
    slack: f64,
}

type Leaves = Vec<(MortonKey, Vec<u32>)>;

impl Builder {
    fn overlaps(&self, t: u32, center: DVec3, half: DVec3) -> bool {
        let (lo, hi) = self.bounds[t as usize];
        if (lo - center).cmpgt(half).any() || (center - hi).cmpgt(half).any() {
            return false;
        }
        triangle_box_overlap(self.corners[t as usize], center, half)
    }

    fn split(&self, key: MortonKey, triangles: Vec<u32>) -> Leaves {
        if triangles.is_empty() {
            return Vec::new();
        }
        if triangles.len() <= self.params.max_per_leaf || key.level() >= self.params.max_depth {
            return vec![(key, triangles)];
        }
        // Below the tolerance every triangle touches everything near it:
        // splitting further cannot separate triangles.
        if self.root.cell_size(key.level() + 1) < 2.0 * self.slack {
            return vec![(key, triangles)];
        }
        let parallel = triangles.len() >= self.params.parallel_threshold;
        let child_sets: Vec<Vec<u32>> = {
            let child = |octant: u8| {
                let child = key.child(octant).unwrap_or(key);
                let b = self.root.cell_bounds(child);
                let center = (b.min.as_dvec3() + b.max.as_dvec3()) * 0.5;
                let half = (b.max.as_dvec3() - b.min.as_dvec3()) * 0.5 + DVec3::splat(self.slack);
                triangles
                    .iter()
                    .copied()
                    .filter(|&t| self.overlaps(t, center, half))
                    .collect::<Vec<u32>>()
            };
            if parallel {
                (0..8u8).into_par_iter().map(child).collect()
            } else {
                (0..8u8).map(child).collect()
            }
        };
        // When two children both keep every triangle, the triangles meet
        // along an edge or at a point on a child boundary: no split can
        // separate them, and splitting again would only repeat the leaf
        // along that edge down to the deepest level.
        if child_sets
            .iter()
            .filter(|c| c.len() == triangles.len())
            .count()
            >= 2
        {
            return vec![(key, triangles)];
        }
        let recurse = |(octant, set): (usize, Vec<u32>)| {
            self.split(key.child(octant as u8).unwrap_or(key), set)
        };
        let parts: Vec<Leaves> = if parallel {
            child_sets
                .into_par_iter()
                .enumerate()
                .map(recurse)
                .collect()
        } else {
            child_sets.into_iter().enumerate().map(recurse).collect()
        };
        parts.concat()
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
        };
        let all: Vec<u32> = (0..scene.triangles().len() as u32).collect();
        let leaves = builder.split(MortonKey::ROOT, all);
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
