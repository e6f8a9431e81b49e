//! The triangle-intersection pass against brute force, and the
//! triangle-triangle predicate against a clipping oracle.

#![allow(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use common::{Rng, random_scene};

use glam::{DVec3, Vec3};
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
            (got, expected) => {
                // Only contacts of (near) zero length may disagree.
                let len = match (&got, &expected) {
                    (Some(TriangleContact::Segment([p, q])), _) => (*p - *q).length(),
                    (_, Some([r, s])) => (*r - *s).length(),
                    _ => 0.0,
                };
                assert!(len < 1e-9, "{got:?} vs {expected:?}");
            }
        }
    }
    assert!(hits > 2000, "{hits}");
}
