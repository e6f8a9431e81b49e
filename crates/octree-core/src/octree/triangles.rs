//! The triangle ("precise") build for walking and crawling characters: each
//! triangle goes to every leaf it overlaps; a leaf splits while it holds
//! more than `max_per_leaf` triangles and depth allows.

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
    /// Triangles in a node above which its children are built in parallel.
    pub parallel_threshold: usize,
}

impl Default for TriangleParams {
    fn default() -> Self {
        Self {
            max_per_leaf: 8,
            max_depth: MAX_LEVEL,
            parallel_threshold: 2048,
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

struct Builder<'s> {
    scene: &'s Scene,
    root: RootCube,
    params: TriangleParams,
    /// Growth of every cell, so that triangles touching within the scene's
    /// tolerance land in both cells.
    slack: f64,
}

type Leaves = Vec<(MortonKey, Vec<u32>)>;

impl Builder<'_> {
    fn overlaps(&self, t: u32, key: MortonKey) -> bool {
        let b = self.root.cell_bounds(key);
        let center = (b.min.as_dvec3() + b.max.as_dvec3()) * 0.5;
        let half = (b.max.as_dvec3() - b.min.as_dvec3()) * 0.5 + DVec3::splat(self.slack);
        triangle_box_overlap(
            self.scene.triangle(t as usize).map(glam::Vec3::as_dvec3),
            center,
            half,
        )
    }

    fn split(&self, key: MortonKey, triangles: Vec<u32>) -> Leaves {
        if triangles.is_empty() {
            return Vec::new();
        }
        if triangles.len() <= self.params.max_per_leaf || key.level() >= self.params.max_depth {
            return vec![(key, triangles)];
        }
        let child = |octant: u8| {
            let child = key.child(octant).unwrap_or(key);
            let inside: Vec<u32> = triangles
                .iter()
                .copied()
                .filter(|&t| self.overlaps(t, child))
                .collect();
            self.split(child, inside)
        };
        let parts: Vec<Leaves> = if triangles.len() >= self.params.parallel_threshold {
            (0..8u8).into_par_iter().map(child).collect()
        } else {
            (0..8u8).map(child).collect()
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
        let builder = Builder {
            scene,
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
