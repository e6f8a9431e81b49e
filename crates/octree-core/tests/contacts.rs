//! The triangle-intersection pass against brute force, and the
//! triangle-triangle predicate against a clipping oracle.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use common::{Rng, random_scene};

use glam::{DVec2, DVec3, Vec3};
use octree_core::contacts::contacts_between_groups;
use octree_core::predicates::{TriangleContact, triangle_triangle};
use octree_core::{LinearOctree, TriangleParams, object_contacts};

/// Triangles of about a metre packed in a 3 m box, so that many cross,
/// plus a floor that everything else may touch.
fn dense_scene(seed: u64, n: usize) -> octree_core::Scene {
    let mut rng = Rng(seed);
    let mut b = octree_core::SceneBuilder::new("dense", octree_core::UpAxis::Y);
    let objects: Vec<_> = (0..5).map(|i| b.add_object(&format!("o{i}"))).collect();
    let floor = b.add_object("floor");
    let base = b
        .add_vertices([
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(4.0, 0.0, -1.0),
            DVec3::new(-1.0, 0.0, 4.0),
        ])
        .unwrap();
    b.add_triangle(floor, [base, base + 2, base + 1]);
    for t in 0..n {
        let c = rng.v() * 3.0;
        let p = [c, c + (rng.v() - 0.5) * 1.5, c + (rng.v() - 0.5) * 1.5];
        let base = b.add_vertices(p).unwrap();
        b.add_triangle(objects[t % 5], [base, base + 1, base + 2]);
    }
    b.build().unwrap()
}

#[test]
fn contacts_equal_all_pairs() {
    for seed in 30..34 {
        let scene = dense_scene(seed, 150);
        let tree = LinearOctree::build_triangles(
            &scene,
            &TriangleParams {
                max_per_leaf: 4,
                ..TriangleParams::default()
            },
        )
        .unwrap();
        let eps = scene.eps();
        let got = object_contacts(&scene, &tree, eps);
        let n = scene.triangles().len();
        let mut expected = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if scene.triangle_objects()[a] == scene.triangle_objects()[b] {
                    continue;
                }
                let ta = scene.triangle(a).map(Vec3::as_dvec3);
                let tb = scene.triangle(b).map(Vec3::as_dvec3);
                if let Some(shape) = triangle_triangle(ta, tb, f64::from(eps)) {
                    expected.push((a as u32, b as u32, shape));
                }
            }
        }
        assert!(expected.len() > 20, "seed {seed}: {}", expected.len());
        let got: Vec<_> = got.into_iter().map(|c| (c.a, c.b, c.shape)).collect();
        assert_eq!(got, expected, "seed {seed}");
        // One group for everything: no pairs at all.
        assert!(contacts_between_groups(&scene, &tree, &vec![0; n], eps).is_empty());
    }
}

#[test]
fn contacts_are_identical_with_one_and_two_threads() {
    let scene = random_scene(77, 2500, 6);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let run = || {
        let tree = LinearOctree::build_triangles(
            &scene,
            &TriangleParams {
                parallel_threshold: 0,
                ..TriangleParams::default()
            },
        )
        .unwrap();
        object_contacts(&scene, &tree, scene.eps())
    };
    let one = pool(1).install(run);
    let two = pool(2).install(run);
    assert!(one.len() > 300, "{}", one.len());
    assert_eq!(one, two);
}

/// Oracle: the part of `a` in `b`'s plane (by clipping `a`'s edges), then
/// clipped by the three half-spaces through `b`'s edges.
fn oracle(a: [DVec3; 3], b: [DVec3; 3]) -> Option<[DVec3; 2]> {
    let nb = (b[1] - b[0]).cross(b[2] - b[0]).normalize();
    let d = a.map(|p| nb.dot(p - b[0]));
    let mut pts = Vec::new();
    for i in 0..3 {
        let j = (i + 1) % 3;
        if (d[i] < 0.0) != (d[j] < 0.0) {
            pts.push(a[i] + (a[j] - a[i]) * (d[i] / (d[i] - d[j])));
        }
    }
    if pts.len() != 2 {
        return None;
    }
    let (mut p, mut q) = (pts[0], pts[1]);
    for i in 0..3 {
        let e = b[(i + 1) % 3] - b[i];
        let inward = nb.cross(e);
        let (sp, sq) = (inward.dot(p - b[i]), inward.dot(q - b[i]));
        match (sp >= 0.0, sq >= 0.0) {
            (true, true) => {}
            (false, false) => return None,
            (true, false) => q = p + (q - p) * (sp / (sp - sq)),
            (false, true) => p = p + (q - p) * (sp / (sp - sq)),
        }
    }
    Some([p, q])
}

#[test]
fn triangle_triangle_matches_clipping() {
    let mut rng = Rng(12);
    let mut hits = 0;
    for _ in 0..50_000 {
        let a = [rng.v(), rng.v(), rng.v()];
        let b = [rng.v(), rng.v(), rng.v()];
        let got = triangle_triangle(a, b, 0.0);
        let expected = oracle(a, b);
        match (got, expected) {
            (None, None) => {}
            (Some(TriangleContact::Segment([p, q])), Some([r, s])) => {
                hits += 1;
                let same = ((p - r).length() < 1e-9 && (q - s).length() < 1e-9)
                    || ((p - s).length() < 1e-9 && (q - r).length() < 1e-9);
                assert!(same, "{p} {q} vs {r} {s}");
            }
            (Some(TriangleContact::Coplanar(poly)), _) => {
                // Random triangles are never coplanar: at tolerance 0 that
                // answer is always wrong.
                panic!("coplanar {poly:?} for {a:?} and {b:?}");
            }
            (got, expected) => {
                // Only contacts of (near) zero length may disagree.
                let len = match (&got, &expected) {
                    (Some(TriangleContact::Segment([p, q])), _) => (*p - *q).length(),
                    (_, Some([r, s])) => (*r - *s).length(),
                    _ => unreachable!("both answers agree on None"),
                };
                assert!(len < 1e-9, "{got:?} vs {expected:?}");
            }
        }
    }
    assert!(hits > 2000, "{hits}");
}

/// Closest point to `p` on the segment `p0 q0`.
fn closest_on_segment(p: DVec3, p0: DVec3, q0: DVec3) -> DVec3 {
    let d = q0 - p0;
    let len2 = d.length_squared();
    if len2 == 0.0 {
        return p0;
    }
    p0 + d * ((p - p0).dot(d) / len2).clamp(0.0, 1.0)
}

/// Closest point to `p` on triangle `t`, by its Voronoi regions (Ericson,
/// Real-Time Collision Detection, 5.1.5).
fn closest_on_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> DVec3 {
    let (ab, ac) = (b - a, c - a);
    let (d1, d2) = (ab.dot(p - a), ac.dot(p - a));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let (d3, d4) = (ab.dot(p - b), ac.dot(p - b));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let (d5, d6) = (ab.dot(p - c), ac.dot(p - c));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Distance from `p` to triangle `t`.
fn point_triangle_distance(p: DVec3, t: [DVec3; 3]) -> f64 {
    closest_on_triangle(p, t).distance(p)
}

/// Distance between the segments `p1 q1` and `p2 q2` (Ericson 5.1.9).
fn segment_distance(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e) = (d1.length_squared(), d2.length_squared());
    if a == 0.0 {
        return closest_on_segment(p1, p2, q2).distance(p1);
    }
    if e == 0.0 {
        return closest_on_segment(p2, p1, q1).distance(p2);
    }
    let (b, c, f) = (d1.dot(d2), d1.dot(r), d2.dot(r));
    let denom = a * e - b * b;
    let mut s = if denom > 0.0 {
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
    (p1 + d1 * s).distance(p2 + d2 * t)
}

/// Distance between two triangles that do not cross: the least of the six
/// corner-to-triangle and nine edge-to-edge distances.
fn disjoint_triangle_distance(a: [DVec3; 3], b: [DVec3; 3]) -> f64 {
    let mut d = f64::INFINITY;
    for i in 0..3 {
        d = d.min(point_triangle_distance(a[i], b));
        d = d.min(point_triangle_distance(b[i], a));
        for j in 0..3 {
            d = d.min(segment_distance(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3]));
        }
    }
    d
}

/// Unsigned distances of `t`'s corners to the plane of `other`.
fn plane_distances(t: [DVec3; 3], other: [DVec3; 3]) -> [f64; 3] {
    let n = (other[1] - other[0]).cross(other[2] - other[0]).normalize();
    t.map(|p| n.dot(p - other[0]).abs())
}

/// Random pairs for the tolerance tests: even ones independent in the unit
/// cube, odd ones with `b`'s first corner put within 1.5 `eps` of a random
/// point of `a` along `a`'s normal, so that many touch within `eps` (the
/// cases where the tolerance changes the answer).
fn tolerance_pairs(seed: u64, n: usize, eps: f64) -> Vec<([DVec3; 3], [DVec3; 3])> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|k| {
            let a = [rng.v(), rng.v(), rng.v()];
            let mut b = [rng.v(), rng.v(), rng.v()];
            if k % 2 == 1 {
                let na = (a[1] - a[0]).cross(a[2] - a[0]).normalize();
                let (u, v) = (rng.f(), rng.f());
                let (u, v) = if u + v > 1.0 {
                    (1.0 - u, 1.0 - v)
                } else {
                    (u, v)
                };
                let on_a = a[0] + (a[1] - a[0]) * u + (a[2] - a[0]) * v;
                b[0] = on_a + na * ((rng.f() * 3.0 - 1.5) * eps);
            }
            (a, b)
        })
        .collect()
}

/// The tolerances the comparisons run at: 1e-6 (the floor of
/// `Scene::eps`) and 5e-5 (`Scene::eps` of a scene 5 m across, its
/// triangles a metre in size as here).
const TOLERANCES: [f64; 2] = [1e-6, 5e-5];

#[test]
fn triangle_triangle_with_a_tolerance_differs_from_clipping_only_within_it() {
    // At tolerance eps the predicate snaps corner distances within eps to
    // zero and accepts gaps within eps along the planes' line. So against
    // the exact oracle exactly these disagreements are allowed:
    // * a contact where the oracle has none, if the triangles are at most
    //   eps apart (brute-force distance);
    // * a different segment where the oracle has one, if some corner lies
    //   within eps of the other triangle's plane (it was snapped);
    // and never a missed crossing, nor a coplanar answer for triangles not
    // coplanar within eps. Every other answer equals the oracle's.
    for eps in TOLERANCES {
        let (mut agree, mut touching, mut snapped) = (0, 0, 0);
        for (a, b) in tolerance_pairs(12, 100_000, eps) {
            let (da, db) = (plane_distances(a, b), plane_distances(b, a));
            let margin = da.into_iter().chain(db).fold(f64::INFINITY, f64::min);
            let got = triangle_triangle(a, b, eps);
            match (&got, oracle(a, b)) {
                (Some(TriangleContact::Coplanar(poly)), _) => {
                    let coplanar = da.iter().all(|&d| d <= eps) || db.iter().all(|&d| d <= eps);
                    assert!(coplanar, "eps {eps}: coplanar {poly:?} for {a:?} {b:?}");
                }
                (None, None) => {}
                (None, Some(seg)) => panic!("eps {eps}: missed {seg:?} of {a:?} {b:?}"),
                (Some(TriangleContact::Segment(_)), None) => {
                    let gap = disjoint_triangle_distance(a, b);
                    assert!(
                        gap <= eps * (1.0 + 1e-9),
                        "eps {eps}: contact {got:?} for triangles {gap} apart: {a:?} {b:?}"
                    );
                    touching += 1;
                }
                (Some(TriangleContact::Segment([p, q])), Some([r, s])) => {
                    let same = (p.distance(r) < 1e-9 && q.distance(s) < 1e-9)
                        || (p.distance(s) < 1e-9 && q.distance(r) < 1e-9);
                    if same {
                        agree += 1;
                    } else {
                        assert!(
                            margin <= eps,
                            "eps {eps}: {p} {q} vs {r} {s}, no corner within eps of a plane \
                             (nearest {margin}): {a:?} {b:?}"
                        );
                        snapped += 1;
                    }
                }
            }
        }
        eprintln!(
            "eps {eps}: {agree} segments as the oracle's, {touching} touching within eps, \
             {snapped} changed by a snapped corner"
        );
        assert!(agree > 2000 && touching > 1000 && snapped > 1000);
    }
}

#[test]
fn tolerant_segment_contacts_are_within_eps_of_both_triangles() {
    // "Distances within eps count as touching": every end of a reported
    // segment (the segment is convex, so every point of it) lies near both
    // triangles, by brute-force point-triangle distance. A corner within
    // eps of the other plane is snapped onto it and stands for its
    // section's end, so an end may lie off the planes' common line by up
    // to eps / sin(angle between the planes): the bound below. (Found by
    // this test: at eps 5e-5, 9 of 100,000 nearly parallel pairs have an
    // end 1.2-46 eps off a triangle, within that bound.)
    for eps in TOLERANCES {
        let (mut worst, mut worst_bound) = ((0.0, None), 0.0f64);
        for (a, b) in tolerance_pairs(12, 100_000, eps) {
            if let Some(TriangleContact::Segment(ends)) = triangle_triangle(a, b, eps) {
                let normal = |t: [DVec3; 3]| (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                let sin = normal(a).cross(normal(b)).length();
                let bound = eps * (1.0 + 1.0 / sin.max(1e-300)) * (1.0 + 1e-9);
                for p in ends {
                    let d = point_triangle_distance(p, a).max(point_triangle_distance(p, b));
                    assert!(
                        d <= bound,
                        "eps {eps}: an end {} eps off a triangle (bound {} eps): {a:?} {b:?} {ends:?}",
                        d / eps,
                        bound / eps
                    );
                    if d > worst.0 {
                        worst = (d, Some((a, b, ends)));
                        worst_bound = bound;
                    }
                }
            }
        }
        eprintln!(
            "eps {eps}: ends at most {:.3} eps off a triangle (that pair's bound {:.3} eps)",
            worst.0 / eps,
            worst_bound / eps
        );
    }
}

/// Area of a simple polygon (shoelace about its first corner), whatever
/// its orientation.
fn polygon_area(p: &[DVec2]) -> f64 {
    let mut twice = 0.0;
    for i in 1..p.len().saturating_sub(1) {
        twice += (p[i] - p[0]).perp_dot(p[i + 1] - p[0]);
    }
    twice.abs() / 2.0
}

/// `t` counter-clockwise.
fn ccw(t: [DVec2; 3]) -> [DVec2; 3] {
    if (t[1] - t[0]).perp_dot(t[2] - t[0]) < 0.0 {
        [t[0], t[2], t[1]]
    } else {
        t
    }
}

/// The counter-clockwise triangle `t` with each edge's line moved `eps`
/// outwards: corner `i` moves along the sum of its edges' outward normals
/// `m`, `n` by `eps (m + n) / (1 + m . n)`, which puts it `eps` beyond
/// both edges.
fn grown(t: [DVec2; 3], eps: f64) -> [DVec2; 3] {
    let outward = |i: usize| {
        let e = t[(i + 1) % 3] - t[i];
        DVec2::new(e.y, -e.x).normalize()
    };
    std::array::from_fn(|i| {
        let (m, n) = (outward((i + 2) % 3), outward(i));
        t[i] + (m + n) * (eps / (1.0 + m.dot(n)))
    })
}

/// Sutherland-Hodgman: the convex `subject` clipped to the
/// counter-clockwise triangle `clip` (empty when they do not meet).
fn clip_2d(subject: &[DVec2], clip: [DVec2; 3]) -> Vec<DVec2> {
    let mut poly = subject.to_vec();
    for i in 0..3 {
        let (p, q) = (clip[i], clip[(i + 1) % 3]);
        let inside = |x: DVec2| (q - p).perp_dot(x - p);
        let input = std::mem::take(&mut poly);
        for k in 0..input.len() {
            let (x, y) = (input[k], input[(k + 1) % input.len()]);
            let (sx, sy) = (inside(x), inside(y));
            if sx >= 0.0 {
                poly.push(x);
            }
            if (sx >= 0.0) != (sy >= 0.0) {
                poly.push(x + (y - x) * (sx / (sx - sy)));
            }
        }
    }
    poly
}

/// Unit normal of `t`'s edge `t[0] t[1]`, away from `t[2]`.
fn outward_of_first_edge(t: [DVec2; 3]) -> DVec2 {
    let e = t[1] - t[0];
    let n = DVec2::new(e.y, -e.x).normalize();
    if n.dot(t[2] - t[0]) > 0.0 { -n } else { n }
}

/// A random unit vector.
fn unit(rng: &mut Rng) -> DVec3 {
    loop {
        let v = rng.v() * 2.0 - DVec3::ONE;
        if (0.01..=1.0).contains(&v.length_squared()) {
            return v.normalize();
        }
    }
}

/// A random triangle in the unit square, not a sliver.
fn flat_triangle(rng: &mut Rng) -> [DVec2; 3] {
    loop {
        let t = [(); 3].map(|()| DVec2::new(rng.f(), rng.f()));
        if (t[1] - t[0]).perp_dot(t[2] - t[0]).abs() > 0.02 {
            return t;
        }
    }
}

#[test]
#[expect(
    clippy::too_many_lines,
    reason = "a table of coplanar cases, each with its clipped answer"
)]
fn coplanar_triangles_match_clipping_in_their_plane() {
    // Pairs in a random plane; `b` is either in it or moved out of it by
    // less than eps at each corner (tilted and offset). The library clips
    // `b` by `a`'s edges pushed out by eps (so that triangles touching
    // along an edge or in a point, or less than eps apart, give a thin
    // polygon); the oracle clips `a` grown that way by `b`, in the plane's
    // own 2D frame, and must give the same area (relative 1e-9) and the
    // same corners. Pairs further apart than eps give None.
    let mut rng = Rng(5);
    for eps in TOLERANCES {
        let mut counts = [[0usize; 2]; 5];
        let (mut worst_area, mut worst_corner) = (0.0f64, 0.0f64);
        for k in 0..10_000 {
            let origin = rng.v();
            let n = unit(&mut rng);
            let e1 = n.cross(unit(&mut rng)).normalize();
            let e2 = n.cross(e1);
            let a2 = flat_triangle(&mut rng);
            let class = k % 5;
            let b2 = match class {
                // Any two triangles of the square: most overlap.
                0 | 1 => flat_triangle(&mut rng),
                // Sharing the edge a0 a1, on its other side.
                2 => {
                    let out = outward_of_first_edge(a2);
                    let along = a2[0] + (a2[1] - a2[0]) * rng.f();
                    [a2[0], a2[1], along + out * (0.1 + rng.f())]
                }
                // Sharing the corner a0 only: `a` mirrored through it.
                3 => a2.map(|p| a2[0] * 2.0 - p),
                // The edge case moved apart by under 0.9 eps or over 1.1 eps.
                _ => {
                    let out = outward_of_first_edge(a2);
                    let gap = if rng.f() < 0.5 {
                        0.9 * rng.f()
                    } else {
                        1.1 + 2.0 * rng.f()
                    } * eps;
                    let along = a2[0] + (a2[1] - a2[0]) * rng.f();
                    [a2[0], a2[1], along + out * (0.1 + rng.f())].map(|p| p + out * gap)
                }
            };
            let lift = |p: DVec2| origin + e1 * p.x + e2 * p.y;
            let a = a2.map(lift);
            let tilted = class != 0;
            let b = b2.map(|p| {
                let off = if tilted {
                    (rng.f() * 1.8 - 0.9) * eps
                } else {
                    0.0
                };
                lift(p) + n * off
            });
            let expected = clip_2d(&grown(ccw(a2), eps), ccw(b2));
            let got = triangle_triangle(a, b, eps);
            let Some(TriangleContact::Coplanar(poly)) = got else {
                assert!(
                    got.is_none() && expected.is_empty(),
                    "eps {eps} class {class}: {got:?}, expected {expected:?}"
                );
                counts[class][0] += 1;
                continue;
            };
            counts[class][1] += 1;
            assert!(poly.len() >= 3, "eps {eps} class {class}: {poly:?}");
            // Back in the plane's frame: on the plane, same area, corners.
            let flat: Vec<DVec2> = poly
                .iter()
                .map(|&p| {
                    assert!(n.dot(p - origin).abs() < 1e-9, "{p} off the plane");
                    DVec2::new(e1.dot(p - origin), e2.dot(p - origin))
                })
                .collect();
            let (area, oracle_area) = (polygon_area(&flat), polygon_area(&expected));
            assert!(
                // Plus 1e-15 m2: the perimeter (under 4 m) times the rounding
                // of the corners (about 1e-16 m), which matters for polygons
                // of about eps squared (a corner touch).
                (area - oracle_area).abs() <= 1e-9 * oracle_area + 1e-15,
                "eps {eps} class {class}: area {area} vs {oracle_area}: {flat:?} vs {expected:?}"
            );
            worst_area = worst_area.max((area - oracle_area).abs() / (1e-9 * oracle_area + 1e-15));
            // Each corner of one within 2e-3 eps of a corner of the other
            // (the library merges corners within 1e-3 eps).
            let nearest = |x: DVec2, set: &[DVec2]| {
                set.iter()
                    .map(|y| x.distance(*y))
                    .fold(f64::INFINITY, f64::min)
            };
            for (x, set) in expected
                .iter()
                .map(|x| (x, &flat))
                .chain(flat.iter().map(|x| (x, &expected)))
            {
                let d = nearest(*x, set);
                worst_corner = worst_corner.max(d);
                assert!(
                    d <= 2e-3 * eps,
                    "eps {eps} class {class}: corners {flat:?} vs {expected:?}"
                );
            }
            // Touching pairs give a thin polygon: within eps of the edge or
            // the corner.
            if class >= 2 {
                let thin = 2.0 * eps * (a2[1] - a2[0]).length();
                assert!(
                    area <= thin,
                    "eps {eps} class {class}: area {area} > {thin}"
                );
            }
        }
        eprintln!(
            "eps {eps}: (none, polygon) by class {counts:?}; area differences up to \
             {worst_area:.2} of the allowance, corners within {worst_corner:.1e} m"
        );
        // Every class seen both ways where it can be: overlaps and misses
        // among the random pairs, touching pairs always met, far ones never.
        assert!(counts[0].iter().chain(&counts[1]).all(|&c| c > 200));
        assert_eq!(counts[2], [0, 2000]);
        assert_eq!(counts[3], [0, 2000]);
        assert!(counts[4].iter().all(|&c| c > 800));
    }
}

#[test]
fn exactly_coplanar_triangles_touching_at_tolerance_zero_give_a_segment() {
    // At tolerance 0, triangles of one plane that share only an edge, part
    // of one or a corner meet in a segment or a point: `Segment`, as for
    // triangles in different planes (a `Coplanar` polygon has at least
    // three corners). In the plane y = 0 every step is exact.
    let p = |x: f64, z: f64| DVec3::new(x, 0.0, z);
    let a = [p(0.0, 0.0), p(2.0, 0.0), p(0.0, 2.0)];
    for (b, ends) in [
        // The whole edge (0,0)-(2,0).
        (
            [p(0.0, 0.0), p(2.0, 0.0), p(1.0, -1.0)],
            [p(0.0, 0.0), p(2.0, 0.0)],
        ),
        // Part of it: (1,0)-(2,0).
        (
            [p(1.0, 0.0), p(3.0, 0.0), p(2.0, -1.0)],
            [p(1.0, 0.0), p(2.0, 0.0)],
        ),
        // The corner (0,0).
        (
            [p(0.0, 0.0), p(-1.0, 0.0), p(0.0, -1.0)],
            [p(0.0, 0.0), p(0.0, 0.0)],
        ),
    ] {
        for (s, t) in [(a, b), (b, a)] {
            let got = triangle_triangle(s, t, 0.0);
            let Some(TriangleContact::Segment([q, r])) = got else {
                panic!("{s:?} {t:?}: {got:?}, expected the segment {ends:?}")
            };
            assert!(
                (q == ends[0] && r == ends[1]) || (q == ends[1] && r == ends[0]),
                "{s:?} {t:?}: {q} {r}, expected {ends:?}"
            );
        }
    }
    // Overlapping: a polygon; apart: nothing.
    let inside = a.map(|q| q * 0.5 + p(0.25, 0.25));
    assert!(matches!(
        triangle_triangle(a, inside, 0.0),
        Some(TriangleContact::Coplanar(poly)) if poly.len() == 3
    ));
    assert!(triangle_triangle(a, a.map(|q| q + p(0.0, -3.0)), 0.0).is_none());
}
