//! One face's cells: the face cut into convex pieces where the crawler's
//! body fits, each piece a fan of triangles.
//!
//! What blocks a crawler on face `f` is what crosses its column along
//! `f`'s normal up to its head ([`SurfaceModel::column_blocked`]): the
//! part of another triangle within that height over `f`, seen along the
//! normal, is a region where the column meets it, and a triangle standing
//! across `f` is a wall (its region a segment), which the markers cannot
//! cross. Each region is cut out of the pieces (half-planes of convex
//! polygons, in `f64`), each wall and contact splits the pieces it
//! passes through, and a piece is kept when the column at its centroid
//! fits. Pieces side by side join where no wall stands between them.

use glam::{DVec2, DVec3, Vec3};

use crate::surface::SurfaceModel;

/// A face's cells where the crawler fits, and how they join.
#[derive(Clone, Debug, Default)]
pub(super) struct FaceCells {
    /// Each cell's corners, counter-clockwise seen from the face's front.
    pub(super) cells: Vec<[Vec3; 3]>,
    /// Cells of this face joined across a shared edge (local indices).
    pub(super) inner: Vec<(u32, u32, [Vec3; 2])>,
    /// Cell edges on a constraint (the face's border, contacts, walls):
    /// other faces' cells may meet them there.
    pub(super) rim: Vec<(u32, [Vec3; 2])>,
    /// Walls standing across the face (segments), with the triangle that
    /// stands there.
    pub(super) walls: Vec<(u32, [Vec3; 2])>,
    /// Each convex piece's first cell (a piece is a fan of cells).
    first: Vec<u32>,
}

/// A plane frame of a face: `origin + x u + y v`.
struct Frame {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
    n: DVec3,
}

impl Frame {
    fn new(tri: [DVec3; 3]) -> Option<Self> {
        let u = (tri[1] - tri[0]).normalize_or_zero();
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
        (u != DVec3::ZERO && n != DVec3::ZERO).then(|| Self {
            origin: tri[0],
            u,
            v: n.cross(u),
            n,
        })
    }

    fn to_2d(&self, p: DVec3) -> DVec2 {
        let d = p - self.origin;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }

    fn to_3d(&self, p: DVec2) -> DVec3 {
        self.origin + self.u * p.x + self.v * p.y
    }
}

/// The part of convex polygon `poly` where `keep(p) >= 0` (`keep` affine).
fn clip(poly: &[DVec3], keep: impl Fn(DVec3) -> f64) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (da, db) = (keep(a), keep(b));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// Twice the signed area of a 2D polygon.
fn area2(poly: &[DVec2]) -> f64 {
    (0..poly.len())
        .map(|i| poly[i].perp_dot(poly[(i + 1) % poly.len()]))
        .sum()
}

/// The constraints on face `f` (in its frame, clipped to it): the
/// outlines of other triangles' parts within the crawler's height over
/// it, seen along its normal (a segment where that is a sliver), and
/// `cuts` (contacts on `f`).
fn constraints(model: &SurfaceModel, f: u32, frame: &Frame, tol: f64) -> Vec<(u32, Outline)> {
    let scene = &*model.scene;
    let tri = scene.triangle(f as usize).map(Vec3::as_dvec3);
    let tri2 = tri.map(|p| frame.to_2d(p));
    let height = f64::from(model.body.heights[2]);
    let behind = 2.0 * f64::from(model.body.heights[0]);
    let n = frame.n.as_vec3();
    let ft = scene.triangle(f as usize);
    let lo = ft
        .iter()
        .fold(Vec3::INFINITY, |m, &p| m.min(p).min(p + n * height as f32));
    let hi = ft.iter().fold(Vec3::NEG_INFINITY, |m, &p| {
        m.max(p).max(p + n * height as f32)
    });
    let mut out: Vec<(u32, Outline)> = Vec::new();
    let in_face = |poly: Vec<DVec2>| -> Vec<DVec2> {
        let mut poly = poly;
        for k in 0..3 {
            let (a, b) = (tri2[k], tri2[(k + 1) % 3]);
            let d = b - a;
            let cut: Vec<DVec2> = {
                let as3: Vec<DVec3> = poly.iter().map(|p| p.extend(0.0)).collect();
                clip(&as3, |p| d.perp_dot(p.truncate() - a) + tol * d.length())
                    .into_iter()
                    .map(DVec3::truncate)
                    .collect()
            };
            poly = cut;
            if poly.is_empty() {
                break;
            }
        }
        poly
    };
    model.bvh.any_in_box(lo - model.eps, hi + model.eps, |t| {
        if t == f {
            return false;
        }
        let other = scene.triangle(t as usize).map(Vec3::as_dvec3);
        let nt = model.normal[t as usize].as_dvec3();
        // The surface the crawler stands on (coplanar, facing the same
        // way) is no obstacle, as in the column test.
        if nt.dot(frame.n) > 0.99 && nt.dot(other[0] - tri[0]).abs() <= behind {
            return false;
        }
        let part = clip(&other, |p| frame.n.dot(p - frame.origin));
        let part = clip(&part, |p| height - frame.n.dot(p - frame.origin));
        if part.len() < 2 {
            return false;
        }
        let flat = in_face(part.iter().map(|&p| frame.to_2d(p)).collect());
        out.extend(outline(&flat, tol).map(|o| (t, o)));
        false
    });
    out
}

/// An obstacle's outline on a face: a region the column meets, or a
/// wall standing across the face (a segment).
#[derive(Clone)]
enum Outline {
    Region(Vec<DVec2>),
    Wall([DVec2; 2]),
}

/// The outline of the 2D polygon `flat` (counter-clockwise), or its
/// longest span where it is thinner than `tol`.
fn outline(flat: &[DVec2], tol: f64) -> Option<Outline> {
    if flat.len() < 2 {
        return None;
    }
    if flat.len() >= 3 && !sliver(flat, tol) {
        let mut ring = flat.to_vec();
        if area2(&ring) < 0.0 {
            ring.reverse();
        }
        return Some(Outline::Region(ring));
    }
    // A sliver: its two farthest corners.
    let mut best = (0.0, flat[0], flat[0]);
    for (i, &a) in flat.iter().enumerate() {
        for &b in &flat[i + 1..] {
            let d = a.distance_squared(b);
            if d > best.0 {
                best = (d, a, b);
            }
        }
    }
    (best.0.sqrt() > tol).then_some(Outline::Wall([best.1, best.2]))
}

/// Convex polygon `poly` without corners closer than `tol` to the one
/// before or to the line through their neighbours (so no fan triangle of
/// it is flat).
fn simplify(mut poly: Vec<DVec2>, tol: f64) -> Vec<DVec2> {
    loop {
        let n = poly.len();
        if n < 3 {
            return poly;
        }
        let drop = (0..n).find(|&i| {
            let (a, v, b) = (poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]);
            let d = b - a;
            v.distance(a) <= tol
                || d.length() <= tol
                || (d.perp_dot(v - a) / d.length()).abs() <= tol
        });
        match drop {
            Some(i) => {
                poly.remove(i);
            }
            None => return poly,
        }
    }
}

/// Whether a polygon is thinner than `tol` (or empty).
fn sliver(poly: &[DVec2], tol: f64) -> bool {
    if poly.len() < 3 {
        return true;
    }
    let perimeter: f64 = (0..poly.len())
        .map(|i| poly[i].distance(poly[(i + 1) % poly.len()]))
        .sum();
    area2(poly).abs() <= tol * perimeter
}

/// The part of convex polygon `poly` left of the line `a -> b` (`keep`
/// true) or right of it.
fn half(poly: &[DVec2], a: DVec2, b: DVec2, left: bool) -> Vec<DVec2> {
    let d = b - a;
    let as3: Vec<DVec3> = poly.iter().map(|p| p.extend(0.0)).collect();
    let sign = if left { 1.0 } else { -1.0 };
    clip(&as3, |p| sign * d.perp_dot(p.truncate() - a))
        .into_iter()
        .map(DVec3::truncate)
        .collect()
}

/// Whether segment `s` passes through convex polygon `poly`'s inside
/// (by more than `tol`).
fn cuts_through(poly: &[DVec2], s: [DVec2; 2], tol: f64) -> bool {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let d = s[1] - s[0];
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let e = b - a;
        // Inside: e.perp_dot(p - a) > 0.
        let (f0, df) = (e.perp_dot(s[0] - a), e.perp_dot(d));
        let len = e.length().max(1e-300);
        if df.abs() < 1e-300 {
            if f0 <= tol * len {
                return false;
            }
            continue;
        }
        let t = (tol * len - f0) / df;
        if df > 0.0 {
            lo = lo.max(t);
        } else {
            hi = hi.min(t);
        }
    }
    (hi - lo) * d.length() > tol
}

/// The face's free pieces: the face cut by every region (the part inside
/// dropped) and split along every wall and contact passing through.
fn pieces(
    tri2: [DVec2; 3],
    outlines: &[(u32, Outline)],
    cuts: &[[DVec2; 2]],
    tol: f64,
) -> Vec<Vec<DVec2>> {
    let mut pieces = vec![tri2.to_vec()];
    let split = |pieces: Vec<Vec<DVec2>>, s: [DVec2; 2]| -> Vec<Vec<DVec2>> {
        let mut out = Vec::with_capacity(pieces.len() + 1);
        for p in pieces {
            if cuts_through(&p, s, 1e-3 * tol) {
                for left in [true, false] {
                    let part = half(&p, s[0], s[1], left);
                    if !sliver(&part, tol) {
                        out.push(part);
                    }
                }
            } else {
                out.push(p);
            }
        }
        out
    };
    for (_, o) in outlines {
        match o {
            Outline::Region(ring) => {
                let mut out = Vec::with_capacity(pieces.len() + ring.len());
                for p in pieces {
                    let mut rest = p;
                    for k in 0..ring.len() {
                        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                        let outside = half(&rest, a, b, false);
                        if !sliver(&outside, tol) {
                            out.push(outside);
                        }
                        rest = half(&rest, a, b, true);
                        if sliver(&rest, tol) {
                            break;
                        }
                    }
                }
                pieces = out;
            }
            Outline::Wall(s) => pieces = split(pieces, *s),
        }
    }
    for &s in cuts {
        pieces = split(pieces, s);
    }
    pieces
}

/// The cells of face `f` with contacts `cuts` on it.
pub(super) fn face_cells(model: &SurfaceModel, f: u32, cuts: &[[Vec3; 2]]) -> FaceCells {
    let tri = model.scene.triangle(f as usize).map(Vec3::as_dvec3);
    let Some(frame) = Frame::new(tri) else {
        return FaceCells::default();
    };
    let tol = 4.0 * f64::from(model.eps);
    let outlines = constraints(model, f, &frame, tol);
    let walls: Vec<[DVec2; 2]> = outlines
        .iter()
        .filter_map(|o| match o.1 {
            Outline::Wall(s) => Some(s),
            Outline::Region(_) => None,
        })
        .collect();
    let cuts2: Vec<[DVec2; 2]> = cuts
        .iter()
        .map(|s| s.map(|p| frame.to_2d(p.as_dvec3())))
        .collect();
    let tri2 = tri.map(|p| frame.to_2d(p));
    let n = frame.n.as_vec3();
    let cap = f64::from(super::CAP) * f64::from(model.body.heights[0]);
    let cut_out = with_caps(&outlines, tri2, cap, tol);
    let free: Vec<Vec<DVec2>> = pieces(tri2, &cut_out, &cuts2, tol)
        .into_iter()
        .map(|p| simplify(p, tol))
        .filter(|p| p.len() >= 3)
        .filter(|p| {
            let c = p.iter().copied().sum::<DVec2>() / p.len() as f64;
            !model.column_blocked(frame.to_3d(c).as_vec3(), n)
        })
        .collect();
    let mut out = fans(&free, &frame);
    out.walls = outlines
        .iter()
        .filter_map(|(t, o)| match o {
            Outline::Wall(s) => Some((*t, s.map(|q| frame.to_3d(q).as_vec3()))),
            Outline::Region(_) => None,
        })
        .collect();
    // Pieces side by side, where no wall stands between them.
    let first = out.first.clone();
    let cell_of = |i: usize, k: usize| fan_cell(&first, &free, i, k);
    for i in 0..free.len() {
        for j in i + 1..free.len() {
            for (ki, kj, seg) in shared_edges(&free[i], &free[j], tol) {
                for open in minus_walls(seg, &walls, tol) {
                    let e = open.map(|q| frame.to_3d(q).as_vec3());
                    out.inner.push((cell_of(i, ki), cell_of(j, kj), e));
                }
            }
        }
    }
    out
}

/// `outlines` with a small square round each wall's end inside the face:
/// a path hugging a wall's foot passes the end of one standing across it
/// at no distance otherwise. (Ends on the face's border need none: the
/// border is no way through.)
fn with_caps(
    outlines: &[(u32, Outline)],
    tri2: [DVec2; 3],
    cap: f64,
    tol: f64,
) -> Vec<(u32, Outline)> {
    let mut out: Vec<(u32, Outline)> = Vec::with_capacity(outlines.len());
    for (t, o) in outlines {
        if let Outline::Wall([a, b]) = o {
            let e = (*b - *a).normalize_or_zero() * cap;
            let w = e.perp();
            for c in [*a, *b] {
                let inside = (0..3).all(|k| {
                    let (p, q) = (tri2[k], tri2[(k + 1) % 3]);
                    (q - p).normalize_or_zero().perp_dot(c - p) > tol
                });
                if inside {
                    let ring = vec![c - e - w, c + e - w, c + e + w, c - e + w];
                    out.push((*t, Outline::Region(ring)));
                }
            }
        }
    }
    out.extend(outlines.iter().map(|(t, o)| (*t, o.clone())));
    out
}

/// The fan cell of piece `i` (first cells `first`) holding its edge `k`
/// (corners `k`, `k + 1`).
fn fan_cell(first: &[u32], free: &[Vec<DVec2>], i: usize, k: usize) -> u32 {
    let m = free[i].len();
    first[i] + (k.max(1) - 1).min(m - 3) as u32
}

/// Each piece of `free` a fan of cells, joined along its diagonals, with
/// every piece edge a rim edge of its cell.
fn fans(free: &[Vec<DVec2>], frame: &Frame) -> FaceCells {
    let mut out = FaceCells::default();
    for p in free {
        let base = out.cells.len() as u32;
        out.first.push(base);
        for k in 1..p.len() - 1 {
            out.cells
                .push([p[0], p[k], p[k + 1]].map(|q| frame.to_3d(q).as_vec3()));
            if k > 1 {
                let diagonal = [p[0], p[k]].map(|q| frame.to_3d(q).as_vec3());
                out.inner
                    .push((base + k as u32 - 2, base + k as u32 - 1, diagonal));
            }
        }
    }
    for (i, p) in free.iter().enumerate() {
        for k in 0..p.len() {
            let e = [p[k], p[(k + 1) % p.len()]].map(|q| frame.to_3d(q).as_vec3());
            out.rim.push((fan_cell(&out.first, free, i, k), e));
        }
    }
    out
}

/// Where convex polygons `p` and `q` share a stretch of boundary: edge
/// `k` of `p`, edge `l` of `q` and the stretch.
fn shared_edges(p: &[DVec2], q: &[DVec2], tol: f64) -> Vec<(usize, usize, [DVec2; 2])> {
    let mut out = Vec::new();
    for k in 0..p.len() {
        let (a, b) = (p[k], p[(k + 1) % p.len()]);
        let len = a.distance(b);
        if len <= tol {
            continue;
        }
        let e = (b - a) / len;
        for l in 0..q.len() {
            let (c, d) = (q[l], q[(l + 1) % q.len()]);
            if e.perp_dot(c - a).abs() > tol || e.perp_dot(d - a).abs() > tol {
                continue;
            }
            let (tc, td) = (e.dot(c - a), e.dot(d - a));
            let (lo, hi) = (tc.min(td).max(0.0), tc.max(td).min(len));
            if hi - lo > tol {
                out.push((k, l, [a + e * lo, a + e * hi]));
            }
        }
    }
    out
}

/// The parts of segment `seg` that no wall (collinear within `tol`)
/// covers.
fn minus_walls(seg: [DVec2; 2], walls: &[[DVec2; 2]], tol: f64) -> Vec<[DVec2; 2]> {
    let len = seg[0].distance(seg[1]);
    let e = (seg[1] - seg[0]) / len.max(1e-300);
    let mut covered: Vec<(f64, f64)> = walls
        .iter()
        .filter(|w| w.iter().all(|&p| e.perp_dot(p - seg[0]).abs() <= tol))
        .map(|w| {
            let (a, b) = (e.dot(w[0] - seg[0]), e.dot(w[1] - seg[0]));
            (a.min(b), a.max(b))
        })
        .collect();
    covered.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut at = 0.0;
    for (a, b) in covered {
        if a - at > tol {
            out.push([seg[0] + e * at, seg[0] + e * a.min(len)]);
        }
        at = at.max(b);
        if at >= len {
            break;
        }
    }
    if len - at > tol {
        out.push([seg[0] + e * at, seg[1]]);
    }
    out
}
