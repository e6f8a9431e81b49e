//! Geometric predicates of surface planning: the closest point of a
//! triangle, a strict segment-triangle crossing, and the shortest point
//! of a segment for a path through it.

use glam::{DVec3, Vec3};

/// The closest point of triangle `t` to `p` (Ericson, Real-Time Collision
/// Detection 5.1.5).
#[must_use]
pub(crate) fn closest_on_triangle(p: DVec3, t: [DVec3; 3]) -> DVec3 {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Whether segment `a..b` crosses triangle `tri`: one end lies behind the
/// plane (against the winding normal) by more than `eps` and the other does
/// not, and the crossing point (or the end within `eps` of the plane) is
/// inside the triangle grown by `grow` (shrunk when negative). Touching the
/// plane from the front, or running within `eps` of it, is no crossing;
/// going from touching it to behind it is (into a solid from its surface).
#[must_use]
pub(crate) fn segment_crosses(a: DVec3, b: DVec3, tri: [DVec3; 3], eps: f64, grow: f64) -> bool {
    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    let len = n.length();
    if len < 1e-300 {
        return false;
    }
    let n = n / len;
    let (da, db) = (n.dot(a - tri[0]), n.dot(b - tri[0]));
    if (da < -eps) == (db < -eps) {
        return false;
    }
    let x = a + (b - a) * (da / (da - db)).clamp(0.0, 1.0);
    (0..3).all(|k| {
        let e = tri[(k + 1) % 3] - tri[k];
        n.dot(e.cross(x - tri[k])) >= -grow * e.length()
    })
}

/// The parameter `t` in `[0, 1]` of the point `x = p + t (q - p)` with the
/// least `|a - x| + |x - b|`: unfolding `b` about the line `pq` into the
/// plane of `a`, on the other side, the straight line from `a` crosses it
/// at `t_a + (t_b - t_a) r_a / (r_a + r_b)` (the `t` of each point's foot
/// and its distance from the line); the sum is convex in `t`, so the
/// clamped value is the minimum on the segment.
#[must_use]
pub(crate) fn shortest_via_segment(p: Vec3, q: Vec3, a: Vec3, b: Vec3) -> f32 {
    let (p, d) = (p.as_dvec3(), (q - p).as_dvec3());
    let len2 = d.length_squared();
    if len2 <= 0.0 {
        return 0.0;
    }
    let foot = |x: Vec3| {
        let v = x.as_dvec3() - p;
        let t = v.dot(d) / len2;
        (t, (v - d * t).length())
    };
    let ((ta, ra), (tb, rb)) = (foot(a), foot(b));
    let t = if ra + rb > 0.0 {
        ta + (tb - ta) * ra / (ra + rb)
    } else {
        // Both on the line: any point between them; the nearer end of
        // that stretch to `p`'s side is as good as another.
        ta.min(tb).max(0.0).min(ta.max(tb))
    };
    t.clamp(0.0, 1.0) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_matches_dense_sampling() {
        let t = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.5, 1.5, 0.3),
        ];
        let mut state = 7u64;
        let mut r = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
        };
        for _ in 0..200 {
            let p = DVec3::new(r(), r(), r());
            let c = closest_on_triangle(p, t);
            let mut best = f64::INFINITY;
            for u in 0..=200 {
                for v in 0..=(200 - u) {
                    let (u, v) = (f64::from(u) / 200.0, f64::from(v) / 200.0);
                    let q = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                    best = best.min(q.distance(p));
                }
            }
            assert!(c.distance(p) <= best + 1e-9, "{p}");
            assert!(c.distance(p) >= best - 0.02, "{p}");
        }
    }

    #[test]
    fn the_shortest_point_via_a_segment_matches_dense_sampling() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            ((seed >> 33) as f32 / (1u64 << 31) as f32) * 4.0 - 2.0
        };
        for _ in 0..500 {
            let mut v = || Vec3::new(next(), next(), next());
            let (p, q, a, b) = (v(), v(), v(), v());
            let cost = |t: f32| {
                let x = p.lerp(q, t);
                a.distance(x) + x.distance(b)
            };
            let best = (0..=20_000)
                .map(|i| cost(i as f32 / 20_000.0))
                .fold(f32::INFINITY, f32::min);
            let t = shortest_via_segment(p, q, a, b);
            assert!((0.0..=1.0).contains(&t));
            assert!(cost(t) <= best + 1e-4, "{} vs {best}", cost(t));
        }
        // Both points on the line, and a zero-length segment.
        let (p, q) = (Vec3::ZERO, Vec3::X);
        let t = shortest_via_segment(p, q, Vec3::new(0.25, 0.0, 0.0), Vec3::new(0.75, 0.0, 0.0));
        assert!((0.25..=0.75).contains(&t));
        assert_eq!(shortest_via_segment(p, p, Vec3::Y, Vec3::Z), 0.0);
    }

    #[test]
    fn touching_is_no_crossing() {
        let t = [DVec3::ZERO, DVec3::X * 2.0, DVec3::Z * 2.0];
        let e = 1e-6;
        assert!(segment_crosses(
            DVec3::new(0.5, 1.0, 0.5),
            DVec3::new(0.5, -1.0, 0.5),
            t,
            e,
            e
        ));
        // Through a corner: inside when grown, outside when shrunk.
        assert!(segment_crosses(
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, -1.0, 0.0),
            t,
            e,
            e
        ));
        assert!(!segment_crosses(
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, -1.0, 0.0),
            t,
            e,
            -e
        ));
        // An end on the plane and the other in front (the normal is -y),
        // or beside the triangle: no crossing.
        assert!(!segment_crosses(
            DVec3::new(0.5, 0.0, 0.5),
            DVec3::new(0.5, -1.0, 0.5),
            t,
            e,
            e
        ));
        // From on the plane (within eps) to behind it, either way: into
        // the solid the triangle bounds.
        for start in [0.0, 0.5 * e, -0.5 * e] {
            let on = DVec3::new(0.5, start, 0.5);
            let behind = DVec3::new(0.5, 1.0, 0.5);
            assert!(segment_crosses(on, behind, t, e, e), "{start}");
            assert!(segment_crosses(behind, on, t, e, e), "{start}");
        }
        assert!(!segment_crosses(
            DVec3::new(3.0, 1.0, 3.0),
            DVec3::new(3.0, -1.0, 3.0),
            t,
            e,
            e
        ));
        // In the plane.
        assert!(!segment_crosses(
            DVec3::new(-1.0, 0.0, 0.5),
            DVec3::new(3.0, 0.0, 0.5),
            t,
            e,
            e
        ));
    }
}
