//! Triangle-triangle intersection with the intersection set: a segment (or
//! a point) for triangles in different planes, the overlap polygon for
//! coplanar ones. Distances within a tolerance `eps` count as touching.

use glam::{DVec2, DVec3};

/// Where two triangles meet.
#[derive(Clone, Debug, PartialEq)]
pub enum TriangleContact {
    /// The triangles cross or touch along a segment (its ends may coincide:
    /// a point contact).
    Segment([DVec3; 2]),
    /// The triangles are coplanar (within `eps`) and overlap in this convex
    /// polygon (at least three corners, in order).
    Coplanar(Vec<DVec3>),
}

/// Signed distances of `tri`'s corners to the plane through `p0` with unit
/// normal `n`, snapped to zero within `eps`.
fn distances(tri: &[DVec3; 3], p0: DVec3, n: DVec3, eps: f64) -> [f64; 3] {
    tri.map(|v| {
        let d = n.dot(v - p0);
        if d.abs() <= eps { 0.0 } else { d }
    })
}

/// The part of `tri` on the plane its distances `d` are measured to: the
/// corners on it and the edge crossings (one or two points, as the plane
/// cuts through or touches).
fn plane_section(tri: &[DVec3; 3], d: &[f64; 3]) -> Vec<DVec3> {
    let mut points = Vec::with_capacity(3);
    for i in 0..3 {
        let j = (i + 1) % 3;
        if d[i] == 0.0 {
            points.push(tri[i]);
        }
        if d[i] * d[j] < 0.0 {
            points.push(tri[i] + (tri[j] - tri[i]) * (d[i] / (d[i] - d[j])));
        }
    }
    points
}

/// Exact-as-floating-point triangle-triangle intersection (after Möller's
/// interval test). Both triangles must have non-zero area. `eps` is the
/// touching tolerance in metres (the scene's `eps`).
#[must_use]
pub fn triangle_triangle(a: [DVec3; 3], b: [DVec3; 3], eps: f64) -> Option<TriangleContact> {
    let na = (a[1] - a[0]).cross(a[2] - a[0]).try_normalize()?;
    let nb = (b[1] - b[0]).cross(b[2] - b[0]).try_normalize()?;
    let da = distances(&a, b[0], nb, eps);
    if da.iter().all(|&d| d > 0.0) || da.iter().all(|&d| d < 0.0) {
        return None;
    }
    let db = distances(&b, a[0], na, eps);
    if db.iter().all(|&d| d > 0.0) || db.iter().all(|&d| d < 0.0) {
        return None;
    }
    if da.iter().all(|&d| d == 0.0) || db.iter().all(|&d| d == 0.0) {
        // Coplanar triangles that only touch (at tolerance 0: along an edge
        // or at a corner) overlap in fewer than three corners.
        return coplanar(a, b, na, eps).and_then(|poly| match poly.len() {
            0 => None,
            1 | 2 => Some(TriangleContact::Segment([poly[0], poly[poly.len() - 1]])),
            _ => Some(TriangleContact::Coplanar(poly)),
        });
    }
    // Both sections lie on the planes' common line: overlap their intervals
    // along it.
    let sa = plane_section(&a, &da);
    let sb = plane_section(&b, &db);
    let dir = na.cross(nb);
    let dir = dir.try_normalize().unwrap_or(dir);
    let interval = |s: &[DVec3]| {
        let (mut lo, mut hi) = (
            (f64::INFINITY, DVec3::ZERO),
            (f64::NEG_INFINITY, DVec3::ZERO),
        );
        for &p in s {
            let t = dir.dot(p);
            if t < lo.0 {
                lo = (t, p);
            }
            if t > hi.0 {
                hi = (t, p);
            }
        }
        (lo, hi)
    };
    let (a_lo, a_hi) = interval(&sa);
    let (b_lo, b_hi) = interval(&sb);
    let lo = if a_lo.0 >= b_lo.0 { a_lo } else { b_lo };
    let hi = if a_hi.0 <= b_hi.0 { a_hi } else { b_hi };
    if lo.0 > hi.0 + eps {
        return None;
    }
    if lo.0 > hi.0 {
        // Touching within eps along the line: a point contact.
        let mid = (lo.1 + hi.1) * 0.5;
        return Some(TriangleContact::Segment([mid, mid]));
    }
    Some(TriangleContact::Segment([lo.1, hi.1]))
}

/// The overlap polygon of two coplanar triangles: `b` clipped by `a`'s
/// edges, each pushed out by `eps` so that triangles touching along an edge
/// give a thin polygon rather than nothing.
fn coplanar(a: [DVec3; 3], b: [DVec3; 3], n: DVec3, eps: f64) -> Option<Vec<DVec3>> {
    // Work in 2D on the plane.
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    let flat = |p: DVec3| DVec2::new(p.dot(u), p.dot(v));
    let origin = a[0];
    let lift = |q: DVec2| origin + u * (q.x - flat(origin).x) + v * (q.y - flat(origin).y);
    let a2 = a.map(flat);
    // `a` is counter-clockwise in this frame (its normal is `n`).
    let mut poly: Vec<DVec2> = b.iter().map(|&p| flat(p)).collect();
    for i in 0..3 {
        let (p, q) = (a2[i], a2[(i + 1) % 3]);
        let edge = q - p;
        let inward = DVec2::new(-edge.y, edge.x).try_normalize()?;
        let side = |x: DVec2| inward.dot(x - p) + eps;
        let mut next = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let (x, y) = (poly[k], poly[(k + 1) % poly.len()]);
            let (sx, sy) = (side(x), side(y));
            if sx >= 0.0 {
                next.push(x);
            }
            if (sx >= 0.0) != (sy >= 0.0) {
                next.push(x + (y - x) * (sx / (sx - sy)));
            }
        }
        poly = next;
        if poly.is_empty() {
            return None;
        }
    }
    poly.dedup_by(|x, y| (*x - *y).length() <= eps * 1e-3);
    if poly.len() > 1 && (poly[0] - poly[poly.len() - 1]).length() <= eps * 1e-3 {
        poly.pop();
    }
    // Fewer than three corners: a touching point or segment in the plane.
    Some(poly.into_iter().map(lift).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(p: [[f64; 3]; 3]) -> [DVec3; 3] {
        p.map(DVec3::from)
    }

    #[test]
    fn crossing_triangles_give_their_segment() {
        let a = tri([[-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [0.0, 0.0, 1.0]]);
        let b = tri([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 5.0]]);
        let Some(TriangleContact::Segment([p, q])) = triangle_triangle(a, b, 1e-9) else {
            panic!()
        };
        // b meets the plane y = 0 on x = 0 from z = 0 up; a spans z in
        // [-1, 1] on x = 0: the segment is z in [0, 1].
        let (lo, hi) = if p.z < q.z { (p, q) } else { (q, p) };
        assert!((lo - DVec3::ZERO).length() < 1e-12 && (hi - DVec3::Z).length() < 1e-12);
        let far = b.map(|p| p + DVec3::X * 5.0);
        assert!(triangle_triangle(a, far, 1e-9).is_none());
    }

    #[test]
    fn touching_within_eps() {
        let ground = tri([[-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [0.0, 0.0, 1.0]]);
        // A triangle standing on the ground, its lowest corner 1e-7 above.
        let standing = tri([[0.0, 1e-7, 0.0], [0.2, 1.0, 0.0], [-0.2, 1.0, 0.0]]);
        assert!(triangle_triangle(ground, standing, 1e-9).is_none());
        match triangle_triangle(ground, standing, 1e-6) {
            Some(TriangleContact::Segment([p, q])) => assert!((p - q).length() < 1e-6),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn coplanar_overlap_is_a_polygon() {
        let a = tri([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0], [2.0, 0.0, 0.0]]);
        let b = a.map(|p| p + DVec3::new(0.5, 0.0, 0.5));
        let Some(TriangleContact::Coplanar(poly)) = triangle_triangle(a, b, 1e-9) else {
            panic!()
        };
        // The overlap is the triangle (0.5, 0.5) (0.5, 1.5) (1.5, 0.5): area 0.5.
        let mut area = 0.0;
        for i in 1..poly.len() - 1 {
            area += (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]).length() / 2.0;
        }
        assert!((area - 0.5).abs() < 1e-8, "{poly:?}");
        let apart = a.map(|p| p + DVec3::new(5.0, 0.0, 0.0));
        assert!(triangle_triangle(a, apart, 1e-9).is_none());
    }
}
