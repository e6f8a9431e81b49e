//! The checker's own geometry: the glob matcher, point, segment and
//! triangle distances, the strict segment-triangle crossing and
//! triangle-triangle intersection (written here, not the planner's).

use glam::DVec3;

/// Whether `name` matches `pattern` (`*` any run, `?` any one character).
/// Written here, not the planner's matcher.
#[must_use]
pub fn glob(pattern: &str, name: &str) -> bool {
    fn go(p: &[char], s: &[char]) -> bool {
        match p.split_first() {
            None => s.is_empty(),
            Some(('*', rest)) => (0..=s.len()).any(|k| go(rest, &s[k..])),
            Some((&c, rest)) => s
                .split_first()
                .is_some_and(|(&d, tail)| (c == '?' || c == d) && go(rest, tail)),
        }
    }
    let p: Vec<char> = pattern.chars().collect();
    let s: Vec<char> = name.chars().collect();
    go(&p, &s)
}

/// The distance from `p` to the closed triangle `t`.
#[must_use]
pub fn point_triangle_distance(p: DVec3, t: [DVec3; 3]) -> f64 {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let len = n.length();
    if len > 0.0 {
        let n = n / len;
        let inside = (0..3).all(|k| n.dot((t[(k + 1) % 3] - t[k]).cross(p - t[k])) >= 0.0);
        if inside {
            return n.dot(p - t[0]).abs();
        }
    }
    (0..3)
        .map(|k| point_segment_distance(p, t[k], t[(k + 1) % 3]))
        .fold(f64::INFINITY, f64::min)
}

/// The distance from `p` to the segment `a..b`.
fn point_segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + d * t)
}

/// The distance between segments `p1..q1` and `p2..q2` (Ericson,
/// Real-Time Collision Detection 5.1.9).
fn segment_segment_distance(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    let tiny = 1e-30;
    let (s, t) = if a <= tiny && e <= tiny {
        (0.0, 0.0)
    } else if a <= tiny {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= tiny {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > tiny {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s).distance(p2 + d2 * t)
}

/// Whether segment `a..b` crosses triangle `t` strictly: its ends more than
/// `e` on opposite sides of the plane, the crossing point inside the
/// triangle grown by `grow` (shrunk when negative).
#[must_use]
pub fn crosses_strictly(a: DVec3, b: DVec3, t: [DVec3; 3], e: f64, grow: f64) -> bool {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let len = n.length();
    if len == 0.0 {
        return false;
    }
    let n = n / len;
    let (da, db) = (n.dot(a - t[0]), n.dot(b - t[0]));
    if !((da > e && db < -e) || (da < -e && db > e)) {
        return false;
    }
    let x = a + (b - a) * (da / (da - db));
    (0..3).all(|k| {
        let edge = t[(k + 1) % 3] - t[k];
        n.dot(edge.cross(x - t[k])) >= -grow * edge.length()
    })
}

/// The distance between segment `a..b` and triangle `t` (0 when it passes
/// through): else the closest pair has an end of the segment or an edge of
/// the triangle in it.
#[must_use]
pub fn segment_triangle_distance(a: DVec3, b: DVec3, t: [DVec3; 3]) -> f64 {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    if n.length() > 0.0 {
        let n = n.normalize();
        let (da, db) = (n.dot(a - t[0]), n.dot(b - t[0]));
        if da * db <= 0.0 && da != db {
            let x = a + (b - a) * (da / (da - db));
            if (0..3).all(|k| n.dot((t[(k + 1) % 3] - t[k]).cross(x - t[k])) >= 0.0) {
                return 0.0;
            }
        }
    }
    let ends = point_triangle_distance(a, t).min(point_triangle_distance(b, t));
    (0..3)
        .map(|k| segment_segment_distance(a, b, t[k], t[(k + 1) % 3]))
        .fold(ends, f64::min)
}

/// The segment where two non-coplanar triangles meet, if they do.
#[must_use]
pub fn triangle_intersection(a: [DVec3; 3], b: [DVec3; 3]) -> Option<[DVec3; 2]> {
    let na = (a[1] - a[0]).cross(a[2] - a[0]);
    let nb = (b[1] - b[0]).cross(b[2] - b[0]);
    let line = na.cross(nb);
    if line.length_squared() <= 1e-12 * na.length_squared() * nb.length_squared() {
        return None;
    }
    // Each triangle's piece in the other's plane, as an interval along
    // the line of the two planes.
    let cut = |t: [DVec3; 3], n: DVec3, p0: DVec3| -> Option<(f64, f64, DVec3, DVec3)> {
        let n = n.normalize();
        let d = t.map(|v| n.dot(v - p0));
        let scale = 1e-12 * t.iter().map(|v| (*v - p0).length()).fold(1.0, f64::max);
        let mut points = Vec::new();
        for k in 0..3 {
            let (i, j) = (k, (k + 1) % 3);
            if d[i].abs() <= scale {
                points.push(t[i]);
            }
            if (d[i] > scale && d[j] < -scale) || (d[i] < -scale && d[j] > scale) {
                points.push(t[i] + (t[j] - t[i]) * (d[i] / (d[i] - d[j])));
            }
        }
        let (mut lo, mut hi) = (None::<(f64, DVec3)>, None::<(f64, DVec3)>);
        for p in points {
            let s = line.dot(p);
            if lo.is_none_or(|(l, _)| s < l) {
                lo = Some((s, p));
            }
            if hi.is_none_or(|(h, _)| s > h) {
                hi = Some((s, p));
            }
        }
        let ((l, pl), (h, ph)) = (lo?, hi?);
        Some((l, h, pl, ph))
    };
    let (la, ha, pla, pha) = cut(a, nb, b[0])?;
    let (lb, hb, plb, phb) = cut(b, na, a[0])?;
    let (lo, plo) = if la >= lb { (la, pla) } else { (lb, plb) };
    let (hi, phi) = if ha <= hb { (ha, pha) } else { (hb, phb) };
    (lo <= hi).then_some([plo, phi])
}
