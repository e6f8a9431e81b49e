//! The paper's experiments on the shipped scenes (`assets/scenes`): the
//! generator reproduces them byte for byte; the eagle flies S to T within
//! 1.10 of a configuration-space grid path smoothed by line of sight; the
//! rabbit walks S1 to T1 round the two steep slopes; the squirrel crosses
//! the river S2 to T2 by the bridge, and with the bridge forbidden too
//! the answer is `unreachable`. The grid oracle works at L/4 in an
//! optimised build (`scripts/test.sh`, the `ci` profile) and L/2 in an
//! unoptimised one.

use std::collections::BinaryHeap;
use std::path::PathBuf;

use glam::{DVec3, Vec3};
use octree_core::predicates::{segment_triangle, triangle_box_overlap};
use octree_core::{BuildLimits, LoadOptions, Scene, UpAxis, load};
use planner::character::{Character, Profiles};
use planner::flight::Status;
use planner::plan::{PlanOptions, Planner};
use planner::surface_plan::SurfaceOptions;
use planner::validate::TriangleBvh;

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

fn planner<'s>(scene: &'s Scene, who: &Character, pool: &rayon::ThreadPool) -> Planner<'s> {
    Planner::new(
        scene,
        UpAxis::Y,
        who,
        planner::flight::DEFAULT_REFINE,
        None,
        pool,
        &BuildLimits::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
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
#[allow(clippy::too_many_lines, reason = "one oracle, read top to bottom")]
fn grid_oracle(scene: &Scene, half: Vec3, cell: f64, start: Vec3, goal: Vec3) -> f64 {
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
    let scene = scene(1);
    let eagle = character("eagle");
    let pool = planner::build::pool(None).unwrap_or_else(|e| panic!("{e}"));
    let p = planner(&scene, &eagle, &pool);
    let (s, t) = (marker(&scene, "S"), marker(&scene, "T"));
    let out = p
        .plan(s, t, &PlanOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.status, "found");
    assert_eq!(out.validated, Some("swept_box"));
    let length = out.length.unwrap_or(f64::NAN);
    let l = f64::from(eagle.largest_edge());
    let cell = if cfg!(optimized) { l / 4.0 } else { l / 2.0 };
    let grid = grid_oracle(
        &scene,
        eagle.half_extents(),
        cell,
        scene.to_local(s),
        scene.to_local(t),
    );
    eprintln!(
        "scene 1 eagle: {length:.3} m, grid at {cell} m smoothed {grid:.3} m, ratio {:.4}",
        length / grid
    );
    assert!(length <= 1.10 * grid, "{length} vs {grid}");
}

/// The surface path of `who` on scene 2 between two markers, with its
/// faces, checked by the planner; `extra` forbidden objects added.
fn walk(
    scene: &Scene,
    who: &str,
    from: &str,
    to: &str,
    extra: &[&str],
    partial: bool,
) -> planner::surface_plan::SurfacePath {
    let mut c = character(who);
    c.forbidden.extend(extra.iter().map(|s| (*s).to_owned()));
    let pool = planner::build::pool(None).unwrap_or_else(|e| panic!("{e}"));
    let p = planner(scene, &c, &pool);
    assert!(p.setup.warnings.is_empty(), "{:?}", p.setup.warnings);
    let model = p.surface_model().expect("a surface character");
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
}

fn object_of(scene: &Scene, face: u32) -> &str {
    &scene.objects()[scene.triangle_objects()[face as usize].index()].name
}

/// Whether a path segment, lifted 1 cm, passes through a face of `object`.
fn crosses_object(scene: &Scene, path: &planner::surface_plan::SurfacePath, object: &str) -> bool {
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

#[test]
fn the_rabbit_walks_round_the_two_steep_slopes() {
    let scene = scene(2);
    let path = walk(&scene, "rabbit", "S1", "T1", &[], false);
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
    eprintln!(
        "scene 2 rabbit: {:.3} m (straight {straight:.3} m), {} waypoints",
        path.length.unwrap_or(f64::NAN),
        path.waypoints.len()
    );
    assert!(path.length.unwrap_or(0.0) > straight + 1.0);
}

#[test]
fn the_squirrel_crosses_the_river_by_the_bridge() {
    let scene = scene(2);
    let path = walk(&scene, "squirrel", "S2", "T2", &[], false);
    assert_eq!(path.status, Status::Found);
    assert!(path.faces.iter().all(|&f| object_of(&scene, f) != "river"));
    assert!(path.faces.iter().any(|&f| object_of(&scene, f) == "bridge"));
    assert!(!crosses_object(&scene, &path, "river"));
    eprintln!(
        "scene 2 squirrel: {:.3} m, {} waypoints",
        path.length.unwrap_or(f64::NAN),
        path.waypoints.len()
    );
    // With the bridge forbidden as well nothing joins the banks.
    let none = walk(&scene, "squirrel", "S2", "T2", &["bridge"], false);
    assert_eq!(none.status, Status::Unreachable);
    assert!(none.waypoints.is_empty());
    let partial = walk(&scene, "squirrel", "S2", "T2", &["bridge"], true);
    assert_eq!(partial.status, Status::Partial);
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
