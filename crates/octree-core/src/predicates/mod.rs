//! Exact-as-floating-point geometric predicates, in `f64`.
//!
//! Boxes are closed: a triangle that only touches a box overlaps it.

use glam::DVec3;

mod tri_tri;

pub use tri_tri::{TriangleContact, triangle_triangle};

/// Whether the triangle `tri` overlaps the closed axis-aligned box with
/// centre `center` and half extents `half`, by the separating axis theorem
/// (Akenine-Möller): the box's three axes, the triangle's normal and the
/// nine cross products of edges and box axes. Degenerate triangles (a
/// segment or a point) are handled: their zero axes separate nothing.
#[must_use]
pub fn triangle_box_overlap(tri: [DVec3; 3], center: DVec3, half: DVec3) -> bool {
    let v = tri.map(|p| p - center);
    // Box axes: the triangle's bounds against the box.
    let lo = v[0].min(v[1]).min(v[2]);
    let hi = v[0].max(v[1]).max(v[2]);
    if lo.cmpgt(half).any() || hi.cmplt(-half).any() {
        return false;
    }
    let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    // Nine edge x axis directions.
    for edge in e {
        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            let a = edge.cross(axis);
            let p = [a.dot(v[0]), a.dot(v[1]), a.dot(v[2])];
            let r = half.dot(a.abs());
            let (min, max) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            if min > r || max < -r {
                return false;
            }
        }
    }
    // The triangle's plane.
    let n = e[0].cross(e[1]);
    let d = n.dot(v[0]);
    let r = half.dot(n.abs());
    d.abs() <= r
}

/// The parameter `t >= 0` where the ray `origin + t dir` meets the closed
/// triangle (Möller-Trumbore), `None` when it misses or runs parallel to the
/// triangle's plane. A ray in the plane counts as a miss.
#[must_use]
pub fn ray_triangle(origin: DVec3, dir: DVec3, tri: [DVec3; 3]) -> Option<f64> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - tri[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t >= 0.0).then_some(t)
}

/// The parameter in `[0, 1]` where the segment `a..b` meets the closed
/// triangle, `None` when it misses (see [`ray_triangle`]).
#[must_use]
pub fn segment_triangle(a: DVec3, b: DVec3, tri: [DVec3; 3]) -> Option<f64> {
    ray_triangle(a, b - a, tri).filter(|&t| t <= 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Slow oracle: clip the triangle by the six box planes and see whether
    /// anything is left (Sutherland-Hodgman in 3D).
    fn clip_oracle(tri: [DVec3; 3], center: DVec3, half: DVec3) -> bool {
        let mut poly: Vec<DVec3> = tri.to_vec();
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let limit = half[axis];
                // Keep sign * (p - c)[axis] <= limit.
                let inside = |p: DVec3| sign * (p[axis] - center[axis]) <= limit;
                let mut next = Vec::new();
                for i in 0..poly.len() {
                    let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                    let (ia, ib) = (inside(a), inside(b));
                    if ia {
                        next.push(a);
                    }
                    if ia != ib {
                        let fa = sign * (a[axis] - center[axis]) - limit;
                        let fb = sign * (b[axis] - center[axis]) - limit;
                        let t = fa / (fa - fb);
                        let mut p = a + (b - a) * t;
                        // Snap onto the plane so later planes see it inside.
                        p[axis] = center[axis] + sign * limit;
                        next.push(p);
                    }
                }
                poly = next;
                if poly.is_empty() {
                    return false;
                }
            }
        }
        true
    }

    use crate::test_rng::Rng;

    impl Rng {
        fn f(&mut self) -> f64 {
            self.unit()
        }
        fn v(&mut self, s: f64) -> DVec3 {
            DVec3::new(self.f() - 0.5, self.f() - 0.5, self.f() - 0.5) * s
        }
    }

    #[test]
    fn sat_matches_clipping_on_random_triangles() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..200_000 {
            let tri = [rng.v(3.0), rng.v(3.0), rng.v(3.0)];
            let center = rng.v(1.0);
            let half = DVec3::new(rng.f(), rng.f(), rng.f()) * 0.5 + 0.01;
            let fast = triangle_box_overlap(tri, center, half);
            let slow = clip_oracle(tri, center, half);
            if fast != slow {
                // Disagreement is allowed only for near-touching cases:
                // shrink and grow the box by a hair to see the margin.
                let shrunk = triangle_box_overlap(tri, center, half * (1.0 - 1e-9));
                let grown = triangle_box_overlap(tri, center, half * (1.0 + 1e-9));
                assert!(
                    shrunk != grown,
                    "{tri:?} {center} {half}: fast {fast} slow {slow}"
                );
            }
            if slow { hits += 1 } else { misses += 1 }
        }
        assert!(hits > 10_000 && misses > 10_000, "{hits} {misses}");
    }

    #[test]
    fn degenerate_and_non_finite_input_gives_no_nan() {
        let nan = DVec3::splat(f64::NAN);
        let p = DVec3::new(0.3, 0.2, 0.1);
        let degenerate = [
            [DVec3::ZERO, DVec3::ZERO, DVec3::ZERO],
            [DVec3::ZERO, DVec3::X, DVec3::X * 2.0],
            [nan, DVec3::X, DVec3::Z],
            [DVec3::splat(f64::INFINITY), DVec3::X, DVec3::Z],
        ];
        let good = [DVec3::ZERO, DVec3::X, DVec3::Z];
        for tri in degenerate {
            let _ = triangle_box_overlap(tri, DVec3::ZERO, DVec3::splat(0.5));
            assert!(ray_triangle(p, DVec3::NEG_Y, tri).is_none_or(f64::is_finite));
            assert!(segment_triangle(p, -p, tri).is_none_or(f64::is_finite));
            assert!(triangle_triangle(tri, good, 1e-9).is_none_or(|c| match c {
                TriangleContact::Segment(s) => s.iter().all(|v| v.is_finite()),
                TriangleContact::Coplanar(poly) => poly.iter().all(|v| v.is_finite()),
            }));
        }
        assert!(ray_triangle(nan, DVec3::Y, good).is_none());
        assert!(ray_triangle(p, nan, good).is_none());
        assert!(ray_triangle(DVec3::new(0.2, 1.0, 0.2), DVec3::NEG_Y, good).is_some());
    }

    #[test]
    fn touching_and_degenerate_cases() {
        let unit = DVec3::splat(0.5);
        // A triangle lying on the box's top face touches it.
        let top = [
            DVec3::new(-1.0, 0.5, -1.0),
            DVec3::new(1.0, 0.5, -1.0),
            DVec3::new(0.0, 0.5, 1.0),
        ];
        assert!(triangle_box_overlap(top, DVec3::ZERO, unit));
        let above = top.map(|p| p + DVec3::Y * 1e-9);
        assert!(!triangle_box_overlap(above, DVec3::ZERO, unit));
        // A segment-like triangle through the box, and a point outside.
        let seg = [
            DVec3::new(-2.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.0),
        ];
        assert!(triangle_box_overlap(seg, DVec3::ZERO, unit));
        let point = [DVec3::splat(0.6); 3];
        assert!(!triangle_box_overlap(point, DVec3::ZERO, unit));
        // A large triangle whose plane cuts the box corner only.
        let corner = [
            DVec3::new(1.4, 0.0, 0.0),
            DVec3::new(0.0, 1.4, 0.0),
            DVec3::new(0.0, 0.0, 1.4),
        ];
        assert!(triangle_box_overlap(corner, DVec3::ZERO, unit));
        let past = [
            DVec3::new(1.6, 0.0, 0.0),
            DVec3::new(0.0, 1.6, 0.0),
            DVec3::new(0.0, 0.0, 1.6),
        ];
        assert!(!triangle_box_overlap(past, DVec3::ZERO, unit));
    }
}
