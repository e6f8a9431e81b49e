//! The lattice oracle: a shortest path over a lattice on the faces,
//! every move of it one the checker passed.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use glam::{DVec3, Vec3};
use planner::Answer as SurfacePath;
use planner::Status;

use super::{Checker, geometry::triangle_intersection, key};

/// A path found by [`lattice_path`], with the size of its graph.
#[derive(Clone, Debug)]
pub struct LatticePath {
    /// The path (it passes [`Checker::check`] when the moves did).
    pub path: SurfacePath,
    /// Graph nodes.
    pub nodes: usize,
    /// Faces in the graph.
    pub faces: usize,
    /// Contact segments between faces of different objects.
    pub contacts: usize,
    /// Moves tested by the checker.
    pub moves_tested: usize,
}

/// A shortest path over a lattice on the faces the character may stand on
/// whose vertices `keep` (all of them for `|_| true`): the triangles'
/// vertices, points along every edge at most `spacing` apart, points along
/// the segments where faces of different objects meet, and `start` and
/// `goal` on their faces; nodes inside closed objects are dropped. Two
/// nodes are joined when they lie on a common face and
/// [`Checker::check_move`] passes the straight move between them (a
/// crawler's feet leaving each node along the sum of its faces' normals);
/// Dijkstra, moves tested lazily. Every move of the result is one
/// the checker passed, so its length bounds the shortest path from above.
#[must_use]
#[expect(
    clippy::too_many_lines,
    reason = "build and search, read top to bottom"
)]
pub fn lattice_path(
    checker: &Checker,
    start: (Vec3, u32),
    goal: (Vec3, u32),
    spacing: f64,
    keep: impl Fn(Vec3) -> bool,
) -> Option<LatticePath> {
    let scene = checker.scene();
    let n_tri = scene.triangles().len();
    let mut in_set = vec![false; n_tri];
    for (t, slot) in in_set.iter_mut().enumerate() {
        let t32 = t as u32;
        *slot = checker.allowed(t32) && scene.triangle(t).iter().any(|&v| keep(v));
    }
    in_set[start.1 as usize] = true;
    in_set[goal.1 as usize] = true;
    let mut pos: Vec<Vec3> = Vec::new();
    let mut node_faces: Vec<Vec<u32>> = Vec::new();
    let mut face_nodes: Vec<Vec<u32>> = vec![Vec::new(); n_tri];
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut add = |p: Vec3, f: u32, pos: &mut Vec<Vec3>, node_faces: &mut Vec<Vec<u32>>| {
        let id = *index.entry(key(p)).or_insert_with(|| {
            pos.push(p);
            node_faces.push(Vec::new());
            (pos.len() - 1) as u32
        });
        if !node_faces[id as usize].contains(&f) {
            node_faces[id as usize].push(f);
            face_nodes[f as usize].push(id);
        }
        id
    };
    // Points along a segment, the same on both faces of an edge: from the
    // smaller end by its bits.
    let along = |a: Vec3, b: Vec3| -> Vec<Vec3> {
        let (a, b) = if key(a) <= key(b) { (a, b) } else { (b, a) };
        let (a, b) = (a.as_dvec3(), b.as_dvec3());
        let n = ((a.distance(b) / spacing).ceil() as usize).max(1);
        (0..=n)
            .map(|k| a.lerp(b, k as f64 / n as f64).as_vec3())
            .collect()
    };
    let faces: Vec<u32> = (0..n_tri as u32).filter(|&t| in_set[t as usize]).collect();
    for &t in &faces {
        let tri = scene.triangle(t as usize);
        for k in 0..3 {
            for p in along(tri[k], tri[(k + 1) % 3]) {
                add(p, t, &mut pos, &mut node_faces);
            }
        }
    }
    let mut contacts = 0;
    let tol = checker.derived().tol as f32;
    for &t in &faces {
        let tri = scene.triangle(t as usize);
        let (lo, hi) = (
            tri[0].min(tri[1]).min(tri[2]),
            tri[0].max(tri[1]).max(tri[2]),
        );
        let object = scene.triangle_objects()[t as usize];
        let mut partners = Vec::new();
        checker.bvh.any_in_box(lo - tol, hi + tol, |u| {
            if u > t && in_set[u as usize] && scene.triangle_objects()[u as usize] != object {
                partners.push(u);
            }
            false
        });
        partners.sort_unstable();
        for u in partners {
            let a = tri.map(Vec3::as_dvec3);
            let b = scene.triangle(u as usize).map(Vec3::as_dvec3);
            let Some([p, q]) = triangle_intersection(a, b) else {
                continue;
            };
            if p.distance(q) <= f64::from(tol) {
                continue;
            }
            contacts += 1;
            for x in along(p.as_vec3(), q.as_vec3()) {
                add(x, t, &mut pos, &mut node_faces);
                add(x, u, &mut pos, &mut node_faces);
            }
        }
    }
    let s = add(start.0, start.1, &mut pos, &mut node_faces);
    let g = add(goal.0, goal.1, &mut pos, &mut node_faces);
    let dirs: Vec<DVec3> = node_faces.iter().map(|f| checker.off_surface(f)).collect();
    let usable: Vec<bool> = pos
        .iter()
        .zip(&dirs)
        .map(|(p, &d)| checker.inside_at(p.as_dvec3(), d).is_none())
        .collect();
    let n = pos.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut parent: Vec<Option<(u32, u32)>> = vec![None; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    let mut tested = 0;
    dist[s as usize] = 0.0;
    heap.push(Reverse((0u64, s)));
    while let Some(Reverse((bits, u))) = heap.pop() {
        let ui = u as usize;
        if done[ui] || f64::from_bits(bits) > dist[ui] {
            continue;
        }
        done[ui] = true;
        if u == g {
            break;
        }
        for &f in &node_faces[ui] {
            for &v in &face_nodes[f as usize] {
                let vi = v as usize;
                if done[vi] || !usable[vi] {
                    continue;
                }
                let nd = dist[ui] + pos[ui].as_dvec3().distance(pos[vi].as_dvec3());
                if nd >= dist[vi] {
                    continue;
                }
                tested += 1;
                if checker
                    .check_move(1, pos[ui], dirs[ui], pos[vi], dirs[vi], f, false)
                    .is_ok()
                {
                    dist[vi] = nd;
                    parent[vi] = Some((u, f));
                    heap.push(Reverse((nd.to_bits(), v)));
                }
            }
        }
    }
    if !done[g as usize] {
        return None;
    }
    let mut ways = vec![(g, parent[g as usize].map_or(goal.1, |p| p.1))];
    let mut v = g;
    while let Some((u, _)) = parent[v as usize] {
        let f = parent[u as usize].map_or(start.1, |p| p.1);
        ways.push((u, f));
        v = u;
    }
    ways.reverse();
    let waypoints: Vec<Vec3> = ways.iter().map(|&(v, _)| pos[v as usize]).collect();
    let length = waypoints
        .windows(2)
        .map(|w| w[0].as_dvec3().distance(w[1].as_dvec3()))
        .sum();
    Some(LatticePath {
        path: SurfacePath {
            status: Status::Found,
            reason: None,
            faces: ways.iter().map(|&(_, f)| f).collect(),
            links: vec![false; waypoints.len()],
            waypoints,
            length: Some(length),
            start_snap: 0.0,
            goal_snap: 0.0,
            expanded: 0,
            tests: tested,
            plan_ms: 0.0,
        },
        nodes: n,
        faces: faces.len(),
        contacts,
        moves_tested: tested,
    })
}
