//! Path validation independent of any octree: the character's box swept
//! along each segment against the triangles, by an exact separating-axis
//! test on the Minkowski sum. [`TriangleBvh`] finds the candidate triangles
//! with an `obvhs` bounding volume hierarchy; [`first_collision`] tries
//! every triangle and is the oracle the BVH is tested against.

use glam::{DVec3, Vec3, Vec3A};
use obvhs::aabb::Aabb as BvhAabb;
use obvhs::bvh2::Bvh2;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};
use octree_core::Scene;

/// Whether the box of half extents `half` swept from centre `a` to centre
/// `b` meets the triangle `tri` (closed sets).
///
/// The swept box meets the triangle iff the segment `a..b` meets the
/// Minkowski sum of the triangle and the box, a convex polytope; the
/// candidate separating axes are the polytope's face normals (box axes,
/// triangle normal, triangle edges x box axes) and the segment direction
/// crossed with the polytope's edge directions (triangle edges, box axes).
#[must_use]
pub fn swept_box_meets_triangle(a: DVec3, b: DVec3, half: DVec3, tri: [DVec3; 3]) -> bool {
    let d = b - a;
    let e = [tri[1] - tri[0], tri[2] - tri[1], tri[0] - tri[2]];
    let axes_box = [DVec3::X, DVec3::Y, DVec3::Z];
    let mut axes: Vec<DVec3> = Vec::with_capacity(19);
    axes.extend(axes_box);
    axes.push(e[0].cross(e[1]));
    for edge in e {
        for axis in axes_box {
            axes.push(edge.cross(axis));
        }
        axes.push(d.cross(edge));
    }
    for axis in axes_box {
        axes.push(d.cross(axis));
    }
    for axis in axes {
        if axis.length_squared() < 1e-30 {
            continue;
        }
        let (sa, sb) = (axis.dot(a), axis.dot(b));
        let (seg_lo, seg_hi) = (sa.min(sb), sa.max(sb));
        let p = tri.map(|v| axis.dot(v));
        let r = half.dot(axis.abs());
        let (tri_lo, tri_hi) = (p[0].min(p[1]).min(p[2]) - r, p[0].max(p[1]).max(p[2]) + r);
        if seg_hi < tri_lo || seg_lo > tri_hi {
            return false;
        }
    }
    true
}

/// The first triangle (by index) that the box of half extents `half`,
/// shrunk by the scene's tolerance, meets when swept along the polyline
/// `points` (local frame), with the segment index.
#[must_use]
pub fn first_collision(scene: &Scene, points: &[Vec3], half: Vec3) -> Option<(usize, u32)> {
    let half = (half - scene.eps()).max(Vec3::ZERO).as_dvec3();
    for (s, w) in points.windows(2).enumerate() {
        let (a, b) = (w[0].as_dvec3(), w[1].as_dvec3());
        let lo = a.min(b) - half;
        let hi = a.max(b) + half;
        for t in 0..scene.triangles().len() {
            let tri = scene.triangle(t).map(Vec3::as_dvec3);
            let tlo = tri[0].min(tri[1]).min(tri[2]);
            let thi = tri[0].max(tri[1]).max(tri[2]);
            if tlo.cmpgt(hi).any() || thi.cmplt(lo).any() {
                continue;
            }
            if swept_box_meets_triangle(a, b, half, tri) {
                return Some((s, t as u32));
            }
        }
    }
    None
}

/// A bounding volume hierarchy (`obvhs` PLOC BVH2) over a scene's
/// triangles, for validating many paths: the same answers as
/// [`first_collision`], without trying every triangle.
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

    /// [`first_collision`] through the hierarchy: the segment and the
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

    #[test]
    fn swept_box_against_a_floor() {
        let floor = [
            DVec3::new(-5.0, 0.0, -5.0),
            DVec3::new(5.0, 0.0, -5.0),
            DVec3::new(0.0, 0.0, 5.0),
        ];
        let half = DVec3::splat(0.5);
        // Flying level above the floor: clear by 0.1.
        assert!(!swept_box_meets_triangle(
            DVec3::new(-2.0, 0.6, 0.0),
            DVec3::new(2.0, 0.6, 0.0),
            half,
            floor
        ));
        // Diving through it.
        assert!(swept_box_meets_triangle(
            DVec3::new(0.0, 3.0, 0.0),
            DVec3::new(0.0, -3.0, 0.0),
            half,
            floor
        ));
        // Passing beside the triangle's corner, outside its bounds.
        assert!(!swept_box_meets_triangle(
            DVec3::new(6.0, 0.0, -8.0),
            DVec3::new(6.0, 0.0, 8.0),
            half,
            floor
        ));
        // A pass that only a swept test catches: both end boxes are clear of
        // the post, the sweep between them clips its edge at z = 0.
        let post = [
            DVec3::new(0.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 0.1),
        ];
        assert!(swept_box_meets_triangle(
            DVec3::new(-2.0, 0.0, -0.45),
            DVec3::new(2.0, 0.0, -0.45),
            half,
            post
        ));
        assert!(!swept_box_meets_triangle(
            DVec3::new(-2.0, 0.0, -0.55),
            DVec3::new(2.0, 0.0, -0.55),
            half,
            post
        ));
    }
}
