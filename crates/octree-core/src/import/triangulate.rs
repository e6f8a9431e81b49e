//! Polygon triangulation by ear clipping, for OBJ faces with more than three
//! corners. A fan (what `tobj` does) is only right for convex polygons; a
//! concave face fanned from the wrong corner covers area outside itself.

use glam::{DVec2, DVec3};

/// Twice the signed area of the 2D triangle `a b c` (positive when
/// counter-clockwise).
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Whether `p` is inside or on the counter-clockwise triangle `a b c`.
fn in_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    orient(a, b, p) >= 0.0 && orient(b, c, p) >= 0.0 && orient(c, a, p) >= 0.0
}

/// Triangulates the polygon with corners `corners` (positions in order) and
/// appends triangles of corner indices (`0..n`) to `out`, keeping the
/// polygon's winding. Convex polygons come out as a fan from corner 0; a
/// polygon ear clipping cannot handle (self-intersecting, or degenerate to a
/// line) falls back to the fan too.
pub(super) fn triangulate(corners: &[DVec3], out: &mut Vec<[usize; 3]>) {
    let n = corners.len();
    if n < 3 {
        return;
    }
    let fan = |out: &mut Vec<[usize; 3]>| out.extend((1..n - 1).map(|k| [0, k, k + 1]));
    if n == 3 {
        fan(out);
        return;
    }
    // Newell's normal gives the polygon's plane and winding.
    let mut normal = DVec3::ZERO;
    for i in 0..n {
        let (p, q) = (corners[i], corners[(i + 1) % n]);
        normal += DVec3::new(
            (p.y - q.y) * (p.z + q.z),
            (p.z - q.z) * (p.x + q.x),
            (p.x - q.x) * (p.y + q.y),
        );
    }
    let Some(normal) = normal.try_normalize() else {
        fan(out);
        return;
    };
    // Project on the plane so the polygon is counter-clockwise in 2D.
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    let flat: Vec<DVec2> = corners
        .iter()
        .map(|&p| DVec2::new(p.dot(u), p.dot(v)))
        .collect();
    let convex = (0..n).all(|i| orient(flat[i], flat[(i + 1) % n], flat[(i + 2) % n]) >= 0.0);
    if convex {
        fan(out);
        return;
    }
    let start = out.len();
    let mut ring: Vec<usize> = (0..n).collect();
    while ring.len() > 3 {
        let m = ring.len();
        let ear = (0..m).find(|&i| {
            let (a, b, c) = (ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
            orient(flat[a], flat[b], flat[c]) > 0.0
                && ring.iter().all(|&k| {
                    k == a || k == b || k == c || !in_triangle(flat[k], flat[a], flat[b], flat[c])
                })
        });
        let Some(i) = ear else {
            // Not a simple polygon: undo and fan.
            out.truncate(start);
            fan(out);
            return;
        };
        out.push([ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]]);
        ring.remove(i);
    }
    out.push([ring[0], ring[1], ring[2]]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(corners: &[DVec3], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| corners[i]);
                (b - a).cross(c - a).length() / 2.0
            })
            .sum()
    }

    #[test]
    fn concave_polygon_keeps_its_area() {
        // An L shape in the XZ plane, counter-clockwise seen from +Y, with
        // its reflex corner first so that a fan from corner 0 would be wrong.
        let l = [
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
        ]
        .map(|(x, z)| DVec3::new(x, 0.0, -z));
        let mut tris = Vec::new();
        triangulate(&l, &mut tris);
        assert_eq!(tris.len(), 4);
        assert!((area(&l, &tris) - 3.0).abs() < 1e-12);
        // Every triangle keeps the polygon's winding (+Y normal).
        for t in &tris {
            let [a, b, c] = t.map(|i| l[i]);
            assert!((b - a).cross(c - a).y > 0.0);
        }
    }

    #[test]
    fn convex_polygon_is_a_fan() {
        let square =
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| DVec3::new(x, y, 0.0));
        let mut tris = Vec::new();
        triangulate(&square, &mut tris);
        assert_eq!(tris, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn degenerate_polygons_do_not_fail() {
        let line = [0.0, 1.0, 2.0, 3.0].map(|x| DVec3::new(x, 0.0, 0.0));
        let mut tris = Vec::new();
        triangulate(&line, &mut tris);
        assert_eq!(tris.len(), 2);
        let bow = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0), (0.5, 2.0)]
            .map(|(x, y)| DVec3::new(x, y, 0.0));
        tris.clear();
        triangulate(&bow, &mut tris);
        assert_eq!(tris.len(), 3);
    }
}
