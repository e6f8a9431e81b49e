//! Octree queries against linear scans over all leaves or all triangles on
//! seeded random scenes: neighbours across levels, segment traversal, box
//! queries and ray hits.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use common::{Rng, random_scene};
use glam::{DVec3, U64Vec3, Vec3};
use octree_core::octree::Adjacency;
use octree_core::predicates::ray_triangle;
use octree_core::{
    Aabb, Leaf, LinearOctree, MAX_LEVEL, MortonKey, OccupancyParams, TriangleParams,
};

fn trees() -> Vec<(octree_core::Scene, LinearOctree)> {
    let mut out = Vec::new();
    for seed in [3, 4] {
        let scene = random_scene(seed, 80, 3);
        let t = LinearOctree::build_triangles(
            &scene,
            &TriangleParams {
                max_per_leaf: 3,
                max_depth: 7,
                ..TriangleParams::default()
            },
        )
        .unwrap();
        let o = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.8)).unwrap();
        // Configuration space: thick gray walls, whole 4x4x4 blocks gray.
        let c = LinearOctree::build_occupancy(
            &scene,
            &OccupancyParams {
                inflate: Vec3::splat(1.2),
                ..OccupancyParams::cell(0.6)
            },
        )
        .unwrap();
        assert!(o.has_gray_blocks() && c.has_gray_blocks() && !t.has_gray_blocks());
        out.push((scene.clone(), t));
        out.push((scene.clone(), o));
        out.push((scene, c));
    }
    out
}

fn range(key: MortonKey) -> (U64Vec3, U64Vec3) {
    let shift = u32::from(MAX_LEVEL - key.level());
    let lo = key.cell().as_u64vec3() << shift;
    (lo, lo + U64Vec3::splat(1 << shift))
}

/// Positive-volume overlap of two integer boxes.
fn overlap(a: (U64Vec3, U64Vec3), b: (U64Vec3, U64Vec3)) -> bool {
    (0..3).all(|i| a.0[i] < b.1[i] && b.0[i] < a.1[i])
}

/// Closed contact.
fn contact(a: (U64Vec3, U64Vec3), b: (U64Vec3, U64Vec3)) -> bool {
    (0..3).all(|i| a.0[i] <= b.1[i] && b.0[i] <= a.1[i])
}

#[test]
fn neighbors_match_a_scan_of_all_leaves() {
    for (_, tree) in trees() {
        let leaves: Vec<Leaf> = tree.leaves().collect();
        for leaf in leaves.iter().step_by(7) {
            for delta in octree_core::morton::neighbor_offsets() {
                let got = tree.neighbors(leaf.key, delta);
                let expected: Vec<Leaf> = match leaf.key.neighbor(delta) {
                    None => Vec::new(),
                    Some(n) => leaves
                        .iter()
                        .filter(|l| {
                            overlap(range(l.key), range(n))
                                && contact(range(l.key), range(leaf.key))
                        })
                        .copied()
                        .collect(),
                };
                let mut got_sorted = got.clone();
                got_sorted.sort_by_key(|l| l.key);
                assert_eq!(got_sorted, expected, "{:?} {delta:?}", leaf.key);
            }
            // Face neighbours: exactly the leaves sharing a face of positive area.
            let faces = tree.all_neighbors(leaf.key, Adjacency::Face);
            let expected: Vec<Leaf> = leaves
                .iter()
                .filter(|l| {
                    let (a, b) = (range(l.key), range(leaf.key));
                    let touching = (0..3)
                        .filter(|&i| a.0[i] == b.1[i] || b.0[i] == a.1[i])
                        .count();
                    let overlapping = (0..3)
                        .filter(|&i| a.0[i] < b.1[i] && b.0[i] < a.1[i])
                        .count();
                    touching == 1 && overlapping == 2
                })
                .copied()
                .collect();
            assert_eq!(faces, expected, "{:?}", leaf.key);
            // All 26 directions: every leaf in closed contact.
            let all = tree.all_neighbors(leaf.key, Adjacency::All);
            let expected: Vec<Leaf> = leaves
                .iter()
                .filter(|l| l.key != leaf.key && contact(range(l.key), range(leaf.key)))
                .copied()
                .collect();
            assert_eq!(all, expected, "{:?}", leaf.key);
            // The free ones, found with whole gray blocks skipped.
            let mut free = Vec::new();
            for adjacency in [Adjacency::Face, Adjacency::All] {
                tree.free_neighbors_into(leaf.key, adjacency, &mut free);
                let mut expected = tree.all_neighbors(leaf.key, adjacency);
                expected.retain(Leaf::is_empty);
                assert_eq!(free, expected, "{:?} {adjacency:?}", leaf.key);
            }
        }
    }
}

fn slab(a: DVec3, d: DVec3, min: DVec3, max: DVec3) -> (f64, f64) {
    let mut lo = 0.0f64;
    let mut hi = 1.0f64;
    for i in 0..3 {
        if d[i] == 0.0 {
            if a[i] < min[i] || a[i] > max[i] {
                return (1.0, 0.0);
            }
        } else {
            let (t0, t1) = ((min[i] - a[i]) / d[i], (max[i] - a[i]) / d[i]);
            lo = lo.max(t0.min(t1));
            hi = hi.min(t0.max(t1));
        }
    }
    (lo, hi)
}

#[test]
fn segment_traversal_matches_slab_tests() {
    let mut rng = Rng(5);
    for (_, tree) in trees() {
        let root = tree.root();
        let leaves: Vec<Leaf> = tree.leaves().collect();
        for i in 0..300 {
            // Segments inside, crossing out of, and axis-aligned.
            let span = f64::from(root.size) * 1.2;
            let a = root.min.as_dvec3() + rng.v() * span - 0.1 * f64::from(root.size);
            let mut b = root.min.as_dvec3() + rng.v() * span - 0.1 * f64::from(root.size);
            if i % 5 == 0 {
                b.y = a.y;
                b.z = a.z;
            }
            let (a32, b32) = (a.as_vec3(), b.as_vec3());
            let (a, b) = (a32.as_dvec3(), b32.as_dvec3());
            let got: Vec<_> = tree
                .segment_leaves(a32, b32)
                .into_iter()
                .filter(|c| c.t_exit - c.t_enter > 1e-9)
                .collect();
            // Order: entry parameters increase, and each leaf is entered
            // where the previous one was left.
            for w in got.windows(2) {
                assert!(w[1].t_enter >= w[0].t_enter - 1e-12);
            }
            let mut expected: Vec<(f64, f64, Leaf)> = leaves
                .iter()
                .filter_map(|l| {
                    // Exact f64 cell bounds from the integer ranges.
                    let scale = f64::from(root.size) / f64::from(1u32 << MAX_LEVEL);
                    let (lo, hi) = range(l.key);
                    let min = root.min.as_dvec3() + lo.as_dvec3() * scale;
                    let max = root.min.as_dvec3() + hi.as_dvec3() * scale;
                    let (lo, hi) = slab(a, b - a, min, max);
                    (hi - lo > 1e-9).then_some((lo, hi, *l))
                })
                .collect();
            expected.sort_by(|x, y| x.0.total_cmp(&y.0));
            let got_keys: Vec<MortonKey> = got.iter().map(|c| c.leaf.key).collect();
            let expected_keys: Vec<MortonKey> = expected.iter().map(|e| e.2.key).collect();
            assert_eq!(got_keys, expected_keys, "segment {a} -> {b}");
            for (c, e) in got.iter().zip(&expected) {
                assert!(
                    (c.t_enter - e.0).abs() < 1e-6 && (c.t_exit - e.1).abs() < 1e-6,
                    "{c:?} {e:?}"
                );
            }
        }
    }
}

/// Segments between cells of a fine random voxel tree that cross cell
/// edges and corners (two or three coordinates on cell planes at nearly
/// the same parameter, as between voxel centres): each walk reaches the
/// segment's end, every leaf entered where the last was left. The walk's
/// rounded step used to go back across such an edge, between two leaves
/// at one parameter, until its step limit stopped it short of the end
/// (and a line of sight through a blocked voxel passed).
#[test]
fn segment_walks_through_edges_and_corners_reach_the_end() {
    let mut rng = Rng(11);
    let depth = 4;
    let side = 1u32 << depth;
    let cells: Vec<MortonKey> = (0..side * side * side)
        .map(|i| glam::UVec3::new(i % side, i / side % side, i / (side * side)))
        .filter(|_| rng.f() < 0.3)
        .filter_map(|c| MortonKey::from_cell(depth, c))
        .collect();
    let root = octree_core::RootCube {
        min: Vec3::ZERO,
        size: side as f32,
    };
    let tree = LinearOctree::from_cells(root, depth, cells).unwrap();
    let graph =
        octree_core::octree::FreeGraph::build(&tree, &octree_core::BuildLimits::default()).unwrap();
    let n = f64::from(side);
    for i in 0..4000 {
        let (u, v, w) = (rng.v(), rng.v(), rng.f());
        let a = (u * n).floor() + 0.5;
        let sign = (v * 2.0).floor() * 2.0 - 1.0;
        let mut d = sign * (1.0 + w * (n - 2.0));
        if i % 2 == 0 {
            d.z = (u.z - 0.5) * n;
        }
        let b = (a + d).clamp(DVec3::splat(0.01), DVec3::splat(n - 0.01));
        let (a, b) = (a.as_vec3(), b.as_vec3());
        for through_graph in [false, true] {
            let mut last = 0.0;
            let mut contiguous = true;
            let visit = |c: octree_core::octree::Crossing| {
                contiguous &= c.t_enter == last;
                last = c.t_exit;
                true
            };
            let done = if through_graph {
                tree.walk_segment_in(&graph, None, a, b, visit)
            } else {
                tree.walk_segment(a, b, visit)
            };
            assert!(
                done && contiguous && last == 1.0,
                "{a} -> {b}: ended at {last}"
            );
        }
    }
}

#[test]
fn box_queries_match_a_scan() {
    let mut rng = Rng(6);
    for (_, tree) in trees() {
        let root = tree.root();
        let leaves: Vec<Leaf> = tree.leaves().collect();
        for _ in 0..200 {
            let a = root.min + (rng.v() * f64::from(root.size)).as_vec3();
            let b = a + (rng.v() * f64::from(root.size) * 0.3).as_vec3();
            let query = Aabb::from_corners(a, b);
            let got = tree.leaves_in_box(&query);
            let expected: Vec<Leaf> = leaves
                .iter()
                .filter(|l| {
                    let c = root.cell_bounds(l.key);
                    c.min.cmple(query.max).all() && c.max.cmpge(query.min).all()
                })
                .copied()
                .collect();
            assert_eq!(got, expected);
        }
    }
}

#[test]
fn first_hit_matches_all_triangles() {
    let mut rng = Rng(7);
    // The triangle octrees (the others hold no triangles to hit).
    let with_triangles = trees()
        .into_iter()
        .filter(|(_, t)| t.payload_kind() == octree_core::PayloadKind::Triangles);
    for (scene, tree) in with_triangles {
        let root = tree.root();
        let mut hits = 0;
        for _ in 0..500 {
            let origin = root.min + (rng.v() * f64::from(root.size)).as_vec3();
            // Half the rays aim at a triangle's centre.
            let dir = if rng.f() < 0.5 {
                (rng.v() - 0.5).as_vec3()
            } else {
                let t = (rng.f() * scene.triangles().len() as f64) as usize;
                let [a, b, c] = scene.triangle(t);
                ((a + b + c) / 3.0 - origin) * 0.2
            };
            let max_t = 30.0;
            let got = tree.first_hit(&scene, origin, dir, max_t);
            let expected = (0..scene.triangles().len() as u32)
                .filter_map(|t| {
                    let tri = scene.triangle(t as usize).map(Vec3::as_dvec3);
                    ray_triangle(origin.as_dvec3(), dir.as_dvec3(), tri)
                        .filter(|&h| h <= f64::from(max_t))
                        .map(|h| (h, t))
                })
                .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            match (got, expected) {
                (None, None) => {}
                (Some(g), Some((t, _))) => {
                    hits += 1;
                    assert!((g.t - t).abs() < 1e-9, "{g:?} vs {t}");
                }
                other => panic!("{other:?}"),
            }
        }
        assert!(hits > 50, "{hits}");
    }
}

#[test]
fn ray_triangle_matches_plane_and_barycentric() {
    let mut rng = Rng(8);
    let mut hits = 0;
    for _ in 0..100_000 {
        let tri = [rng.v(), rng.v(), rng.v()];
        let o = rng.v() * 2.0 - 0.5;
        let d = rng.v() - 0.5;
        let got = ray_triangle(o, d, tri);
        // Oracle: intersect the plane, then test barycentric signs by areas.
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let denom = n.dot(d);
        let expected = (denom.abs() > 1e-12)
            .then(|| n.dot(tri[0] - o) / denom)
            .filter(|&t| t >= 0.0)
            .filter(|&t| {
                let p = o + d * t;
                let s = |a: DVec3, b: DVec3| (b - a).cross(p - a).dot(n);
                s(tri[0], tri[1]) >= -1e-12
                    && s(tri[1], tri[2]) >= -1e-12
                    && s(tri[2], tri[0]) >= -1e-12
            });
        match (got, expected) {
            (Some(a), Some(b)) => {
                hits += 1;
                assert!((a - b).abs() < 1e-6 * (1.0 + b.abs()));
            }
            (None, None) => {}
            (a, b) => {
                // Only grazing cases may differ: the point is on an edge.
                let t = a.or(b).unwrap();
                let p = o + d * t;
                let edge_distance = (0..3)
                    .map(|i| {
                        let (u, v) = (tri[i], tri[(i + 1) % 3]);
                        let e = v - u;
                        let s = ((p - u).dot(e) / e.length_squared()).clamp(0.0, 1.0);
                        (u + e * s - p).length()
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(edge_distance < 1e-6, "{a:?} {b:?}");
            }
        }
    }
    assert!(hits > 500, "{hits}");
}
