//! The character's box swept along a segment against a triangle.

use glam::{DVec3, Vec3};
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

#[cfg(test)]
mod tests {
    use super::*;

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
