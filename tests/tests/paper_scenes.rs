//! The paper's experiments on the shipped scenes (`assets/scenes`), each
//! bounded on both sides: the generator reproduces them byte for byte; the
//! eagle flies S to T within [0.97, 1.02] of a configuration-space grid
//! path at L/4 smoothed by line of sight (any build profile); the rabbit
//! walks S1 to T1 round the two steep slopes, the squirrel crosses the
//! river S2 to T2 by the bridge, each path passing the independent checker
//! (`tests::surface_check`), no longer than a lattice path on the allowed
//! faces (an achievable path, so an upper bound on the optimum) and no
//! shorter than the shortest way round what it must go round (a lower
//! bound); with the bridge forbidden too the squirrel's answer is
//! `unreachable`.

use std::collections::BinaryHeap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::{DVec2, DVec3, Vec3};
use octree_core::predicates::{segment_triangle, triangle_box_overlap};
use octree_core::{LoadOptions, Scene, UpAxis, load};
use planner::PlanOptions;
use planner::Status;
use planner::collide::TriangleBvh;
use planner::surface::SurfaceOptions;
use planner::{Character, Profiles};
use tests::planner;
use tests::surface_check::{Checker, lattice_path};

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scenes")
}

fn scene(n: u8) -> Scene {
    load(
        scenes_dir().join(format!("paper_scene{n}.glb")),
        &LoadOptions::up(UpAxis::Y),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn character(name: &str) -> Character {
    Profiles::load(scenes_dir().join("../characters.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .get(name)
        .unwrap_or_else(|| panic!("no {name}"))
        .clone()
}

fn marker(scene: &Scene, name: &str) -> DVec3 {
    scene.to_world(
        scene
            .marker(name)
            .unwrap_or_else(|| panic!("no marker {name}"))
            .position,
    )
}

#[test]
fn the_generator_reproduces_the_committed_scenes() {
    for (n, generated) in [(1, tests::paper::scene1()), (2, tests::paper::scene2())] {
        let path = scenes_dir().join(format!("paper_scene{n}.glb"));
        let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            generated.to_glb() == committed,
            "{} differs from the generator's output: run `cargo run -p tests --bin paper-scenes`",
            path.display()
        );
    }
    let s2 = scene(2);
    assert!(s2.triangles().len() > 41_000, "{}", s2.triangles().len());
    for name in [
        "river",
        "bridge",
        "slope-1",
        "slope-2",
        "cave",
        "hill",
        "tunnel",
        "spiral-road",
    ] {
        assert!(s2.object_by_name(name).is_some(), "{name}");
    }
    let s1 = scene(1);
    let trees = s1
        .objects()
        .iter()
        .filter(|o| o.name.ends_with("-crown"))
        .count();
    assert_eq!(trees, 13);
}

/// A 26-connected grid path for the box of half extents `half` over cells
/// of side `cell`: a cell is free when the box grown by half a cell meets
/// no triangle anywhere in it, so every move between free neighbours is
/// safe; then shortcut by line of sight (the swept box against a BVH).
#[expect(clippy::too_many_lines, reason = "one oracle, read top to bottom")]
fn grid_oracle(scene: &Arc<Scene>, half: Vec3, cell: f64, start: Vec3, goal: Vec3) -> f64 {
    let b = scene.bounds();
    let margin = half.as_dvec3() + cell * 2.0;
    let lo = b.min.as_dvec3() - margin;
    let dims = ((b.max.as_dvec3() + margin - lo) / cell).ceil().as_uvec3();
    let (nx, ny, nz) = (dims.x as usize, dims.y as usize, dims.z as usize);
    let index = |i: usize, j: usize, k: usize| (i * ny + j) * nz + k;
    let centre =
        |i: usize, j: usize, k: usize| lo + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * cell;
    let grown = half.as_dvec3() + cell / 2.0;
    let mut blocked = vec![false; nx * ny * nz];
    for t in 0..scene.triangles().len() {
        let tri = scene.triangle(t).map(Vec3::as_dvec3);
        let tlo = tri[0].min(tri[1]).min(tri[2]) - grown;
        let thi = tri[0].max(tri[1]).max(tri[2]) + grown;
        let c0 = ((tlo - lo) / cell).floor().max(DVec3::ZERO).as_uvec3();
        let c1 = ((thi - lo) / cell).floor().as_uvec3().min(dims - 1);
        for i in c0.x..=c1.x {
            for j in c0.y..=c1.y {
                for k in c0.z..=c1.z {
                    let (i, j, k) = (i as usize, j as usize, k as usize);
                    if !blocked[index(i, j, k)] && triangle_box_overlap(tri, centre(i, j, k), grown)
                    {
                        blocked[index(i, j, k)] = true;
                    }
                }
            }
        }
    }
    let cell_of = |p: Vec3| ((p.as_dvec3() - lo) / cell).floor().as_uvec3();
    let (s, g) = (cell_of(start), cell_of(goal));
    let (s, g) = (
        index(s.x as usize, s.y as usize, s.z as usize),
        index(g.x as usize, g.y as usize, g.z as usize),
    );
    assert!(!blocked[s] && !blocked[g], "start or goal cell blocked");
    let coords = |c: usize| (c / (ny * nz), (c / nz) % ny, c % nz);
    let h = |c: usize| {
        let (i, j, k) = coords(c);
        let (gi, gj, gk) = coords(g);
        DVec3::new(
            i as f64 - gi as f64,
            j as f64 - gj as f64,
            k as f64 - gk as f64,
        )
        .length()
            * cell
    };
    let mut dist = vec![f64::INFINITY; blocked.len()];
    let mut parent = vec![usize::MAX; blocked.len()];
    let mut heap = BinaryHeap::new();
    dist[s] = 0.0;
    heap.push((std::cmp::Reverse(h(s).to_bits()), s));
    while let Some((std::cmp::Reverse(f), c)) = heap.pop() {
        if c == g {
            break;
        }
        let (i, j, k) = coords(c);
        if f64::from_bits(f) > dist[c] + h(c) + 1e-9 {
            continue;
        }
        for di in -1i64..=1 {
            for dj in -1i64..=1 {
                for dk in -1i64..=1 {
                    let (a, b2, d) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                    if (di, dj, dk) == (0, 0, 0)
                        || a < 0
                        || b2 < 0
                        || d < 0
                        || a >= nx as i64
                        || b2 >= ny as i64
                        || d >= nz as i64
                    {
                        continue;
                    }
                    let n = index(a as usize, b2 as usize, d as usize);
                    if blocked[n] {
                        continue;
                    }
                    let nd = dist[c] + cell * ((di * di + dj * dj + dk * dk) as f64).sqrt();
                    if nd < dist[n] {
                        dist[n] = nd;
                        parent[n] = c;
                        heap.push((std::cmp::Reverse((nd + h(n)).to_bits()), n));
                    }
                }
            }
        }
    }
    assert!(dist[g].is_finite(), "the grid finds no path");
    let mut points = vec![goal];
    let mut c = parent[g];
    while c != s && c != usize::MAX {
        let (i, j, k) = coords(c);
        points.push(centre(i, j, k).as_vec3());
        c = parent[c];
    }
    points.push(start);
    points.reverse();
    // Greedy line-of-sight shortcuts.
    let bvh = TriangleBvh::new(scene);
    let mut out = vec![points[0]];
    let mut i = 0;
    while i + 1 < points.len() {
        let mut j = points.len() - 1;
        while j > i + 1 && bvh.first_collision(&[points[i], points[j]], half).is_some() {
            j -= 1;
        }
        out.push(points[j]);
        i = j;
    }
    out.windows(2).map(|w| f64::from(w[0].distance(w[1]))).sum()
}

#[test]
fn the_eagle_flies_from_s_to_t_near_the_grid_optimum() {
    let scene = Arc::new(scene(1));
    let eagle = character("eagle");
    let pool = planner::octree_build::pool(None).unwrap_or_else(|e| panic!("{e}"));
    let p = planner(&scene, &eagle, &pool);
    let (s, t) = (marker(&scene, "S"), marker(&scene, "T"));
    let out = p
        .plan(s, t, &PlanOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.status, Status::Found);
    assert_eq!(out.validated, Some("swept_box"));
    let length = out.length.unwrap_or(f64::NAN);
    let l = f64::from(eagle.largest_edge());
    let cell = l / 4.0;
    let grid = grid_oracle(
        &scene,
        eagle.half_extents(),
        cell,
        scene.to_local(s),
        scene.to_local(t),
    );
    let ends = |p: &[f64; 3]| DVec3::from(*p);
    let straight = match (out.waypoints.first(), out.waypoints.last()) {
        (Some(a), Some(b)) => ends(a).distance(ends(b)),
        _ => panic!("no waypoints"),
    };
    let ratio = length / grid;
    eprintln!(
        "scene 1 eagle: {length:.3} m (straight {straight:.3} m), grid at {cell} m smoothed \
         {grid:.3} m, ratio {ratio:.4}"
    );
    // The grid's smoothed path is a valid path: the optimum is at most
    // `grid`, and the planner's any-angle path is within 2 % of it. Its
    // excess over the optimum comes from cells grown by half a cell (0.125
    // m more clearance round each tree) and waypoints at cell centres: a
    // few tenths of a metre on 48 m (measured: the planner is 0.998 of it).
    // More than 3 % shorter than the grid would be a path through the
    // clearance the grid keeps, so suspicious; no path beats the straight
    // line.
    assert!(length >= straight * (1.0 - 1e-9), "{length} < {straight}");
    assert!((0.97..=1.02).contains(&ratio), "{length} vs {grid}");
}

/// The surface paths of `who` on scene 2 between two markers, one per
/// `partial` option (one graph for all), each checked by the planner;
/// `extra` forbidden objects added.
fn walk(
    scene: &Arc<Scene>,
    who: &str,
    from: &str,
    to: &str,
    extra: &[&str],
    partial: &[bool],
) -> Vec<planner::Answer> {
    let mut c = character(who);
    c.forbidden.extend(extra.iter().map(|s| (*s).to_owned()));
    let pool = planner::octree_build::pool(None).unwrap_or_else(|e| panic!("{e}"));
    let p = planner(scene, &c, &pool);
    assert!(p.setup.warnings.is_empty(), "{:?}", p.setup.warnings);
    let model = p.surface_model().expect("a surface character");
    partial
        .iter()
        .map(|&partial| {
            let options = SurfaceOptions {
                partial,
                ..SurfaceOptions::default()
            };
            let path = model.plan(
                scene.to_local(marker(scene, from)),
                scene.to_local(marker(scene, to)),
                &options,
            );
            if !path.waypoints.is_empty() {
                model
                    .check_path(&path)
                    .unwrap_or_else(|e| panic!("{who}: {e:?}"));
            }
            path
        })
        .collect()
}

fn object_of(scene: &Scene, face: u32) -> &str {
    &scene.objects()[scene.triangle_objects()[face as usize].index()].name
}

/// Whether a path segment, lifted 1 cm, passes through a face of `object`.
fn crosses_object(scene: &Scene, path: &planner::Answer, object: &str) -> bool {
    let id = scene
        .object_by_name(object)
        .unwrap_or_else(|| panic!("{object}"));
    let lift = Vec3::Y * 0.01;
    path.waypoints.windows(2).any(|w| {
        (0..scene.triangles().len()).any(|t| {
            scene.triangle_objects()[t] == id
                && segment_triangle(
                    (w[0] + lift).as_dvec3(),
                    (w[1] + lift).as_dvec3(),
                    scene.triangle(t).map(Vec3::as_dvec3),
                )
                .is_some()
        })
    })
}

/// Whether segment `p..q` (in the x-z plane) meets the open rectangle
/// `r = [x0, x1, z0, z1]` (Liang–Barsky clipping).
fn meets_rectangle(p: DVec2, q: DVec2, r: [f64; 4]) -> bool {
    let d = q - p;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (start, step, lo, hi) in [(p.x, d.x, r[0], r[1]), (p.y, d.y, r[2], r[3])] {
        if step.abs() < 1e-15 {
            if start <= lo || start >= hi {
                return false;
            }
        } else {
            let (a, b) = ((lo - start) / step, (hi - start) / step);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
    }
    t1 - t0 > 1e-9
}

/// The shortest path from `s` to `t` in the plane avoiding the open
/// rectangles: Dijkstra over the visibility graph of their corners (exact
/// for polygonal obstacles).
fn shortest_round(s: DVec2, t: DVec2, rects: &[[f64; 4]]) -> f64 {
    let mut nodes = vec![s, t];
    for r in rects {
        for (x, z) in [(r[0], r[2]), (r[0], r[3]), (r[1], r[2]), (r[1], r[3])] {
            nodes.push(DVec2::new(x, z));
        }
    }
    let free = |a: DVec2, b: DVec2| rects.iter().all(|&r| !meets_rectangle(a, b, r));
    let mut dist = vec![f64::INFINITY; nodes.len()];
    let mut done = vec![false; nodes.len()];
    dist[0] = 0.0;
    while let Some(u) = (0..nodes.len())
        .filter(|&i| !done[i] && dist[i].is_finite())
        .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
    {
        done[u] = true;
        for v in 0..nodes.len() {
            if !done[v] && free(nodes[u], nodes[v]) {
                dist[v] = dist[v].min(dist[u] + nodes[u].distance(nodes[v]));
            }
        }
    }
    dist[1]
}

/// The world bounds of object `name`.
fn object_bounds(scene: &Scene, name: &str) -> (DVec3, DVec3) {
    let id = scene
        .object_by_name(name)
        .unwrap_or_else(|| panic!("{name}"));
    let b = scene.objects()[id.index()].bounds.expect("triangles");
    (scene.to_world(b.min), scene.to_world(b.max))
}

/// A path's points in the world x-z plane.
fn plan_view(scene: &Scene, path: &planner::Answer) -> Vec<DVec2> {
    path.waypoints
        .iter()
        .map(|&p| {
            let w = scene.to_world(p);
            DVec2::new(w.x, w.z)
        })
        .collect()
}

/// How much longer than the lattice path a planner's path may be. The
/// lattice (points every 0.125 m along the edges of 0.5 m terrain faces,
/// straight moves across each face) is an achievable path, so the optimum
/// is no longer; the planner's refined path (converging to the geodesic of
/// its strip of faces) measured 1.0009 (rabbit) and 1.0012 (squirrel) of
/// it: 0.5 % (0.2 m on the rabbit's 42 m) leaves room for that, not for
/// a detour.
const LATTICE_SLACK: f64 = 1.005;

/// The lattice path of `who` between markers `from` and `to` of scene 2,
/// over the faces with a vertex inside the ellipse of focal sum 1.4 x the
/// straight distance (only a path longer than that leaves the ellipse;
/// the planner's are 1.30 x and 1.34 x); it must pass the checker. Returns
/// its length, graph nodes, moves tested and seconds.
fn lattice(scene: &Scene, checker: &Checker, from: &str, to: &str) -> (f64, usize, usize, f64) {
    let clock = Instant::now();
    let at = |name: &str| {
        checker
            .snap(scene.to_local(marker(scene, name)), 0.5)
            .unwrap_or_else(|| panic!("{name} is off the surface"))
    };
    let (s, t) = (at(from), at(to));
    let sum = 1.4 * s.0.distance(t.0);
    let found = lattice_path(checker, s, t, 0.125, |v| {
        v.distance(s.0) + v.distance(t.0) <= sum
    })
    .unwrap_or_else(|| panic!("no lattice path {from} -> {to}"));
    checker
        .check(&found.path)
        .unwrap_or_else(|e| panic!("the lattice path {from} -> {to}: {e:?}"));
    (
        found.path.length.unwrap_or(f64::NAN),
        found.nodes,
        found.moves_tested,
        clock.elapsed().as_secs_f64(),
    )
}

#[test]
fn the_rabbit_walks_round_the_two_steep_slopes() {
    let scene = Arc::new(scene(2));
    let path = walk(&scene, "rabbit", "S1", "T1", &[], &[false]).remove(0);
    assert_eq!(path.status, Status::Found);
    let cos30 = 30f32.to_radians().cos();
    for &f in &path.faces {
        let name = object_of(&scene, f);
        assert!(name != "slope-1" && name != "slope-2", "on {name}");
        let [a, b, c] = scene.triangle(f as usize);
        let n = (b - a).cross(c - a).normalize();
        assert!(
            n.y >= cos30 - 1e-4,
            "face {f} ({name}) is steeper than 30 degrees"
        );
    }
    for slope in ["slope-1", "slope-2"] {
        assert!(!crosses_object(&scene, &path, slope), "through {slope}");
    }
    let straight = marker(&scene, "S1").distance(marker(&scene, "T1"));
    let checker = Checker::new(&scene, &character("rabbit"));
    checker
        .check(&path)
        .unwrap_or_else(|e| panic!("rabbit: {e:?}"));
    let length = path.length.unwrap_or(f64::NAN);
    // Lower bound. Each ridge is a prism (a triangle section along z): over
    // |x - apex| < a its faces stand higher than the highest terrain vertex
    // under it, a the half width at that height, so no foot stands there
    // (it would be inside the ridge). The path's plan view avoids those
    // rectangles (asserted), so it is no shorter than the shortest way
    // round them in the plane (the 3D length is at least the plan view's).
    let terrain = scene.object_by_name("terrain").expect("terrain");
    let rects: Vec<[f64; 4]> = ["slope-1", "slope-2"]
        .iter()
        .map(|name| {
            let (lo, hi) = object_bounds(&scene, name);
            let ground = (0..scene.triangles().len())
                .filter(|&t| scene.triangle_objects()[t] == terrain)
                .flat_map(|t| scene.triangle(t))
                .map(|v| scene.to_world(v))
                .filter(|v| (lo.x..=hi.x).contains(&v.x) && (lo.z..=hi.z).contains(&v.z))
                .map(|v| v.y)
                .fold(f64::NEG_INFINITY, f64::max);
            let apex = 0.5 * (lo.x + hi.x);
            let a = 0.5 * (hi.x - lo.x) * (hi.y - ground) / (hi.y - lo.y);
            [apex - a, apex + a, lo.z, hi.z]
        })
        .collect();
    let plan = plan_view(&scene, &path);
    for (i, w) in plan.windows(2).enumerate() {
        for r in &rects {
            assert!(!meets_rectangle(w[0], w[1], *r), "segment {i} over {r:?}");
        }
    }
    let (first, last) = (plan[0], plan[plan.len() - 1]);
    let round = shortest_round(first, last, &rects);
    // Upper bound: a lattice path on the faces the rabbit may stand on,
    // every move passing the checker (see `lattice`).
    let (grid, nodes, tested, seconds) = lattice(&scene, &checker, "S1", "T1");
    eprintln!(
        "scene 2 rabbit: {length:.3} m (straight {straight:.3} m, round the ridges {round:.3} m \
         (ratio {:.4}), lattice {grid:.3} m (ratio {:.4}) of {nodes} nodes, {tested} moves \
         tested, {seconds:.2} s), {} waypoints",
        length / round,
        length / grid,
        path.waypoints.len()
    );
    assert!(length >= round * (1.0 - 1e-9), "{length} < {round}");
    assert!(length <= grid * LATTICE_SLACK, "{length} > {grid}");
}

#[test]
#[expect(
    clippy::too_many_lines,
    reason = "one scenario: the run, then each claim about its path in turn"
)]
fn the_squirrel_crosses_the_river_by_the_bridge() {
    let scene = Arc::new(scene(2));
    let path = walk(&scene, "squirrel", "S2", "T2", &[], &[false]).remove(0);
    assert_eq!(path.status, Status::Found);
    assert!(path.faces.iter().all(|&f| object_of(&scene, f) != "river"));
    assert!(path.faces.iter().any(|&f| object_of(&scene, f) == "bridge"));
    assert!(!crosses_object(&scene, &path, "river"));
    let checker = Checker::new(&scene, &character("squirrel"));
    checker
        .check(&path)
        .unwrap_or_else(|e| panic!("squirrel: {e:?}"));
    let length = path.length.unwrap_or(f64::NAN);
    // Lower bound. Over the river channel (the river's x range) the only
    // thing the squirrel may be on is the bridge (asserted: every piece of
    // the path there lies within the bridge's z range), so the path
    // crosses x = x0 and then x = x1 at points of that range: no shorter
    // than the best such pair in the plan view.
    let (river_lo, river_hi) = object_bounds(&scene, "river");
    let (bridge_lo, bridge_hi) = object_bounds(&scene, "bridge");
    let (x0, x1) = (river_lo.x, river_hi.x);
    let (z0, z1) = (bridge_lo.z, bridge_hi.z);
    let plan = plan_view(&scene, &path);
    for (i, w) in plan.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        // The piece of the segment over the channel, if any.
        let d = b - a;
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        if d.x.abs() > 1e-12 {
            let (u, v) = ((x0 - a.x) / d.x, (x1 - a.x) / d.x);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
        } else if a.x <= x0 || a.x >= x1 {
            continue;
        }
        if t0 < t1 {
            for t in [t0, t1] {
                let z = a.y + d.y * t;
                assert!(
                    (z0 - 1e-3..=z1 + 1e-3).contains(&z),
                    "segment {i} over the river at z {z}"
                );
            }
        }
    }
    let (first, last) = (plan[0], plan[plan.len() - 1]);
    assert!(first.x < x0 && last.x > x1, "{first} {last}");
    let legs = |za: f64, zb: f64| {
        let (p, q) = (DVec2::new(x0, za), DVec2::new(x1, zb));
        first.distance(p) + p.distance(q) + q.distance(last)
    };
    // Convex in both: nested ternary searches.
    let ternary = |f: &dyn Fn(f64) -> f64| {
        let (mut lo, mut hi) = (z0, z1);
        for _ in 0..100 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if f(m1) <= f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        f(0.5 * (lo + hi))
    };
    let inner = |za: f64| ternary(&|zb: f64| legs(za, zb));
    let across = ternary(&inner);
    let (grid, nodes, tested, seconds) = lattice(&scene, &checker, "S2", "T2");
    eprintln!(
        "scene 2 squirrel: {length:.3} m (over the bridge at least {across:.3} m, ratio {:.4}; \
         lattice {grid:.3} m, ratio {:.4}, of {nodes} nodes, {tested} moves tested, \
         {seconds:.2} s), {} waypoints",
        length / across,
        length / grid,
        path.waypoints.len()
    );
    assert!(length >= across * (1.0 - 1e-9), "{length} < {across}");
    assert!(length <= grid * LATTICE_SLACK, "{length} > {grid}");
    // With the bridge forbidden as well nothing joins the banks.
    let mut answers = walk(&scene, "squirrel", "S2", "T2", &["bridge"], &[false, true]);
    let (none, partial) = (answers.remove(0), answers.remove(0));
    assert_eq!(none.status, Status::Unreachable);
    assert!(none.waypoints.is_empty());
    assert_eq!(partial.status, Status::Partial);
    let mut no_bridge = character("squirrel");
    no_bridge.forbidden.push("bridge".into());
    Checker::new(&scene, &no_bridge)
        .check(&partial)
        .unwrap_or_else(|e| panic!("squirrel, bridge forbidden: {e:?}"));
    assert!(
        partial
            .faces
            .iter()
            .all(|&f| !matches!(object_of(&scene, f), "river" | "bridge"))
    );
    assert!(
        partial
            .waypoints
            .iter()
            .all(|p| scene.to_world(*p).x < 16.0 + 1e-3)
    );
}
