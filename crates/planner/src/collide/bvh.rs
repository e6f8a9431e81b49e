//! A bounding volume hierarchy of a scene's triangles (`obvhs`).

use std::sync::Arc;

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb as BvhAabb;
use obvhs::bvh2::Bvh2;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};
use octree_core::Scene;

use super::swept_box_meets_triangle;

/// A bounding volume hierarchy (`obvhs` PLOC BVH2) over a scene's
/// triangles, for validating many paths: the same answers as
/// [`first_collision`](super::first_collision), without trying every triangle.
pub struct TriangleBvh {
    scene: Arc<Scene>,
    bvh: Bvh2,
}

impl TriangleBvh {
    /// Builds the hierarchy over `scene`'s triangles (local frame). The
    /// boxes are grown by the scene's tolerance so that f32 rounding never
    /// drops a candidate; the exact test runs in f64 after.
    #[must_use]
    pub fn new(scene: &Arc<Scene>) -> Self {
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
        Self {
            scene: Arc::clone(scene),
            bvh,
        }
    }

    /// [`first_collision`](super::first_collision) through the hierarchy: the segment and the
    /// lowest-numbered triangle of the first segment that meets the swept
    /// box (shrunk by the tolerance), if any.
    #[must_use]
    pub fn first_collision(&self, points: &[Vec3], half: Vec3) -> Option<(usize, u32)> {
        let scene = &*self.scene;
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

/// A segment from `a` along `d` (fractions 0 to 1), for slab tests.
struct Slabs {
    a: Vec3,
    /// `1 / d`, 0 on an axis the segment does not move along.
    inv: Vec3,
    /// The axes the segment does not move along.
    still: [bool; 3],
}

impl Slabs {
    fn new(a: Vec3, d: Vec3) -> Self {
        let still = [d.x == 0.0, d.y == 0.0, d.z == 0.0];
        let inv = Vec3::select(d.cmpeq(Vec3::ZERO), Vec3::ZERO, d.recip());
        Self { a, inv, still }
    }

    /// Whether the segment meets the box `lo..hi`: the slab test, an axis
    /// the segment does not move along passing where `a` lies between the
    /// box's faces.
    fn meet(&self, lo: Vec3, hi: Vec3) -> bool {
        let (t1, t2) = ((lo - self.a) * self.inv, (hi - self.a) * self.inv);
        let (mut enter, mut leave) = (0.0f32, 1.0f32);
        for i in 0..3 {
            if self.still[i] {
                if self.a[i] < lo[i] || self.a[i] > hi[i] {
                    return false;
                }
            } else {
                enter = enter.max(t1[i].min(t2[i]));
                leave = leave.min(t1[i].max(t2[i]));
            }
        }
        enter <= leave
    }
}

impl TriangleBvh {
    /// Calls `visit` on each triangle of every leaf whose box, grown by
    /// `grow`, the segment `a..b` meets (local frame): every triangle whose
    /// (tolerance-grown) bounds come within `grow` of the segment, and
    /// others of the same leaves; each at most once, in no fixed order,
    /// until `visit` says `false`. A long diagonal segment's box holds many
    /// leaves nowhere near it, which this leaves out.
    pub fn along_segment(&self, a: Vec3, b: Vec3, grow: Vec3, mut visit: impl FnMut(u32) -> bool) {
        let bvh = &self.bvh;
        let slabs = Slabs::new(a, b - a);
        let meets = |node: &obvhs::bvh2::node::Bvh2Node| {
            slabs.meet(
                Vec3::from(node.aabb().min) - grow,
                Vec3::from(node.aabb().max) + grow,
            )
        };
        let Some(root) = bvh.nodes.first() else {
            return;
        };
        let mut stack = vec![0u32];
        if !meets(root) {
            return;
        }
        while let Some(index) = stack.pop() {
            let node = &bvh.nodes[index as usize];
            if node.is_leaf() {
                let first = node.first_index as usize;
                for &t in &bvh.primitive_indices[first..first + node.prim_count as usize] {
                    if !visit(t) {
                        return;
                    }
                }
                continue;
            }
            for child in [node.first_index, node.first_index + 1] {
                if meets(&bvh.nodes[child as usize]) {
                    stack.push(child);
                }
            }
        }
    }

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
        let scene = &*self.scene;
        let eps = scene.eps();
        let half = (half - eps).max(Vec3::ZERO);
        let (da, db, dh) = (a.as_dvec3(), b.as_dvec3(), half.as_dvec3());
        self.any_in_box(a.min(b) - half - eps, a.max(b) + half + eps, |t| {
            swept_box_meets_triangle(da, db, dh, scene.triangle(t as usize).map(Vec3::as_dvec3))
        })
    }

    /// The scene the hierarchy was built over.
    #[must_use]
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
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
        let scene = Arc::new(builder.build().unwrap());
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

    /// Whether the segment `a..b` comes within `grow` of the box
    /// `lo..hi` (f64, by sampling the segment's nearest approach exactly:
    /// the distance to a box is convex along a segment, so a ternary
    /// search finds its minimum).
    fn near_box(a: DVec3, b: DVec3, lo: DVec3, hi: DVec3, grow: DVec3) -> bool {
        let outside = |t: f64| {
            let p = a.lerp(b, t);
            // Per axis, how far past the grown box's faces.
            ((lo - grow - p).max(p - hi - grow))
                .max(DVec3::ZERO)
                .max_element()
        };
        let (mut l, mut r) = (0.0f64, 1.0f64);
        for _ in 0..200 {
            let (m1, m2) = (l + (r - l) / 3.0, r - (r - l) / 3.0);
            if outside(m1) <= outside(m2) {
                r = m2;
            } else {
                l = m1;
            }
        }
        outside(0.5 * (l + r)) <= 1e-9
    }

    #[test]
    fn leaves_along_a_segment_hold_every_triangle_near_it_and_no_leaf_off_its_box() {
        let mut rand = crate::test_rng::units(7);
        let mut builder = SceneBuilder::new("soup", UpAxis::Y);
        let object = builder.add_object("soup");
        for _ in 0..400 {
            let centre = DVec3::new(rand(), rand() * 0.2, rand()) * 20.0;
            let corners: Vec<DVec3> = (0..3)
                .map(|_| centre + DVec3::new(rand(), rand(), rand()) - 0.5)
                .collect();
            let base = builder.add_vertices(corners).unwrap();
            builder.add_triangle(object, [base, base + 1, base + 2]);
        }
        let scene = Arc::new(builder.build().unwrap());
        let bvh = TriangleBvh::new(&scene);
        let eps = f64::from(scene.eps());
        let (mut near, mut visited, mut boxed_total) = (0, 0, 0);
        for case in 0..500 {
            let mut point = || scene.to_local(DVec3::new(rand(), rand() * 0.2, rand()) * 20.0);
            let (a, mut b) = (point(), point());
            // Some segments level, as the drape's are, or along an axis.
            match case % 4 {
                0 => b.y = a.y,
                1 => (b.y, b.z) = (a.y, a.z),
                _ => {}
            }
            let grow = Vec3::new(0.01, rand() as f32 * 2.0, 0.01);
            let mut seen = Vec::new();
            bvh.along_segment(a, b, grow, |t| {
                seen.push(t);
                true
            });
            visited += seen.len();
            let mut sorted = seen.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), seen.len(), "case {case}: a triangle twice");
            // Every triangle whose padded bounds come within `grow` of
            // the segment is visited (with a margin for f32 rounding).
            for t in 0..scene.triangles().len() as u32 {
                let tri = scene.triangle(t as usize).map(Vec3::as_dvec3);
                let lo = tri[0].min(tri[1]).min(tri[2]) - eps;
                let hi = tri[0].max(tri[1]).max(tri[2]) + eps;
                let (da, db) = (a.as_dvec3(), b.as_dvec3());
                if near_box(da, db, lo, hi, grow.as_dvec3() - 1e-4) {
                    near += 1;
                    assert!(
                        sorted.binary_search(&t).is_ok(),
                        "case {case}: triangle {t} missed"
                    );
                }
            }
            // And every visited one is in the segment's grown box's leaves.
            let mut boxed = Vec::new();
            bvh.any_in_box(a.min(b) - grow, a.max(b) + grow, |t| {
                boxed.push(t);
                false
            });
            boxed.sort_unstable();
            boxed_total += boxed.len();
            assert!(
                sorted.iter().all(|t| boxed.binary_search(t).is_ok()),
                "case {case}"
            );
        }
        assert!(near > 1_000, "{near} triangles near the segments");
        // The segment test leaves out most of the boxes' leaves.
        assert!(
            2 * visited < boxed_total,
            "{visited} visited of {boxed_total}"
        );
    }
}
