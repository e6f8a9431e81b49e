//! A bounding volume hierarchy of a scene's triangles (`obvhs`).

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb as BvhAabb;
use obvhs::bvh2::Bvh2;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};
use octree_core::Scene;

use super::swept_box_meets_triangle;

/// A bounding volume hierarchy (`obvhs` PLOC BVH2) over a scene's
/// triangles, for validating many paths: the same answers as
/// [`first_collision`](super::first_collision), without trying every triangle.
pub struct TriangleBvh<'a> {
    scene: &'a Scene,
    bvh: Bvh2,
}

impl<'a> TriangleBvh<'a> {
    /// Builds the hierarchy over `scene`'s triangles (local frame). The
    /// boxes are grown by the scene's tolerance so that f32 rounding never
    /// drops a candidate; the exact test runs in f64 after.
    #[must_use]
    pub fn new(scene: &'a Scene) -> Self {
        let pad = Vec3A::splat(scene.eps());
        let boxes: Vec<BvhAabb> = (0..scene.triangles().len())
            .map(|t| {
                let [a, b, c] = scene.triangle(t).map(Vec3A::from);
                BvhAabb::new(a.min(b).min(c) - pad, a.max(b).max(c) + pad)
            })
            .collect();
        let indices = (0..boxes.len() as u32).collect();
        let bvh = PlocBuilder::with_capacity(boxes.len()).build(
            PlocSearchDistance::Low,
            &boxes,
            indices,
            SortPrecision::U64,
            0,
        );
        Self { scene, bvh }
    }

    /// [`first_collision`](super::first_collision) through the hierarchy: the segment and the
    /// lowest-numbered triangle of the first segment that meets the swept
    /// box (shrunk by the tolerance), if any.
    #[must_use]
    pub fn first_collision(&self, points: &[Vec3], half: Vec3) -> Option<(usize, u32)> {
        let scene = self.scene;
        let half = (half - scene.eps()).max(Vec3::ZERO).as_dvec3();
        for (s, w) in points.windows(2).enumerate() {
            let (a, b) = (w[0].as_dvec3(), w[1].as_dvec3());
            let lo = (a.min(b) - half).as_vec3();
            let hi = (a.max(b) + half).as_vec3();
            // f32 rounding of the query box: widen by one tolerance.
            let query = BvhAabb::new(Vec3A::from(lo) - scene.eps(), Vec3A::from(hi) + scene.eps());
            let mut hit: Option<u32> = None;
            self.bvh.aabb_traverse(query, |bvh, node| {
                let node = &bvh.nodes[node as usize];
                let first = node.first_index as usize;
                for &t in &bvh.primitive_indices[first..first + node.prim_count as usize] {
                    if hit.is_some_and(|h| h <= t) {
                        continue;
                    }
                    let tri = scene.triangle(t as usize).map(Vec3::as_dvec3);
                    if swept_box_meets_triangle(a, b, half, tri) {
                        hit = Some(t);
                    }
                }
                true
            });
            if let Some(t) = hit {
                return Some((s, t));
            }
        }
        None
    }
}

impl TriangleBvh<'_> {
    /// Whether `test` holds for some triangle whose (tolerance-grown)
    /// bounds meet the box `lo..hi` (local frame); stops at the first.
    /// Triangles are tried in no fixed order, each at most once.
    pub fn any_in_box(&self, lo: Vec3, hi: Vec3, mut test: impl FnMut(u32) -> bool) -> bool {
        let query = BvhAabb::new(Vec3A::from(lo), Vec3A::from(hi));
        let mut found = false;
        self.bvh.aabb_traverse(query, |bvh, node| {
            let node = &bvh.nodes[node as usize];
            let first = node.first_index as usize;
            for &t in &bvh.primitive_indices[first..first + node.prim_count as usize] {
                if test(t) {
                    found = true;
                    return false;
                }
            }
            true
        });
        found
    }

    /// Whether the box of half extents `half`, shrunk by the scene's
    /// tolerance, swept from `a` to `b` (local frame) meets any triangle.
    #[must_use]
    pub fn sweep_hits(&self, a: Vec3, b: Vec3, half: Vec3) -> bool {
        let scene = self.scene;
        let eps = scene.eps();
        let half = (half - eps).max(Vec3::ZERO);
        let (da, db, dh) = (a.as_dvec3(), b.as_dvec3(), half.as_dvec3());
        self.any_in_box(a.min(b) - half - eps, a.max(b) + half + eps, |t| {
            swept_box_meets_triangle(da, db, dh, scene.triangle(t as usize).map(Vec3::as_dvec3))
        })
    }

    /// The scene the hierarchy was built over.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        self.scene
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collide::first_collision;
    use glam::DVec3;
    use octree_core::{SceneBuilder, UpAxis};

    #[test]
    fn bvh_agrees_with_trying_every_triangle() {
        let mut state = 0x9E37_79B9_u64;
        let mut rand = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut builder = SceneBuilder::new("soup", UpAxis::Y);
        let object = builder.add_object("soup");
        for _ in 0..300 {
            let centre = DVec3::new(rand(), rand(), rand()) * 20.0;
            let corners: Vec<DVec3> = (0..3)
                .map(|_| centre + DVec3::new(rand(), rand(), rand()) * 2.0 - 1.0)
                .collect();
            let base = builder.add_vertices(corners).unwrap();
            builder.add_triangle(object, [base, base + 1, base + 2]);
        }
        let scene = builder.build().unwrap();
        let bvh = TriangleBvh::new(&scene);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..2_000 {
            let mut point = || scene.to_local(DVec3::new(rand(), rand(), rand()) * 22.0 - 1.0);
            let points = [point(), point(), point()];
            let half = Vec3::splat(rand() as f32 * 0.5);
            let expected = first_collision(&scene, &points, half);
            assert_eq!(bvh.first_collision(&points, half), expected);
            if expected.is_some() {
                hits += 1;
            } else {
                misses += 1;
            }
        }
        // Both answers must be exercised for the comparison to mean much.
        assert!(hits > 100 && misses > 100, "{hits} hits, {misses} misses");
    }
}
