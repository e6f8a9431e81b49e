//! The walker's navigation mesh on Recast's dungeon against Recast and
//! Detour themselves: the same polygon mesh as Recast's published build
//! (`../shared/peers/results/final/recast.jsonl`: polygons, vertices and
//! detail triangles), and Detour's answers row by row
//! (`../shared/assets/recast/detour_dungeon.csv`): every row Detour
//! completes is found, none it leaves partial is, and the lengths agree.

use std::sync::Arc;

use glam::DVec3;
use octree_core::{LoadOptions, UpAxis, load};
use planner::Status;
use planner::forbidden::ForbiddenSet;
use planner::navmesh::{NavmeshParams, WalkMesh};

/// One of Detour's rows on dungeon: the ends (local frame), whether
/// Detour completed it and its length, and the line itself.
struct Row {
    start: glam::Vec3,
    goal: glam::Vec3,
    complete: bool,
    length: f64,
    line: String,
}

/// The rows of `detour_dungeon.csv`, each `complete` or `partial`.
fn detour_rows(assets: &std::path::Path, scene: &octree_core::Scene) -> Vec<Row> {
    let path = assets.join("recast/detour_dungeon.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            let number = |x: &str| -> f64 { x.parse().unwrap_or_else(|e| panic!("{line}: {e}")) };
            let n: Vec<f64> = f[..6].iter().map(|x| number(x)).collect();
            assert!(
                matches!(f[6], "complete" | "partial"),
                "{line}: status {}",
                f[6]
            );
            Row {
                start: scene.to_local(DVec3::new(n[0], n[1], n[2])),
                goal: scene.to_local(DVec3::new(n[3], n[4], n[5])),
                complete: f[6] == "complete",
                length: number(f[7]),
                line: line.to_owned(),
            }
        })
        .collect()
}

#[test]
fn dungeon_mesh_and_paths_match_recast_and_detour() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let recast = assets.join("recast");
    let options = LoadOptions {
        up: UpAxis::Y,
        cancel: None,
    };
    let scene = load(recast.join("dungeon.obj"), &options).unwrap_or_else(|e| panic!("{e}"));
    let profiles = tests::profiles();
    let agent = profiles.get("recast-agent").unwrap();
    let mesh = WalkMesh::build(&scene, agent, &ForbiddenSet::resolve(&scene, &[]))
        .unwrap_or_else(|e| panic!("{e}"));
    // Recast's own build of the same mesh with the same agent.
    let published = assets.join("../peers/results/final/recast.jsonl");
    let text = std::fs::read_to_string(&published)
        .unwrap_or_else(|e| panic!("{}: {e}", published.display()));
    let peer: serde_json::Value = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|v| v["mesh"] == "dungeon" && v["recast_lib"] == "source")
        .expect("a dungeon line");
    let stats = mesh.stats();
    let count = |key: &str| peer[key].as_u64().unwrap() as usize;
    assert_eq!(stats.polygons, count("polys"), "{stats:?}");
    assert_eq!(stats.vertices, count("poly_verts"), "{stats:?}");
    assert_eq!(stats.detail_triangles, count("detail_tris"), "{stats:?}");

    let mut ratios = Vec::new();
    let (mut complete, mut partial) = (0, 0);
    for row in detour_rows(&assets, &scene) {
        let path = mesh.find_path(row.start, row.goal, 1.0, 4096);
        if row.complete {
            complete += 1;
            assert_eq!(path.status, Status::Found, "{}: {path:?}", row.line);
            ratios.push(path.length.unwrap() / row.length);
        } else {
            partial += 1;
            // Detour's partial answer: the goal is on another island.
            assert_eq!(path.status, Status::Unreachable, "{}: {path:?}", row.line);
        }
    }
    assert_eq!((complete, partial), (8153, 1847));
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
    // Our search picks the polygons by the points where the line to the
    // goal crosses their edges, Detour's by edge midpoints: the same mesh,
    // sometimes another corridor.
    assert!((at(0.5) - 1.0).abs() < 1e-3, "median {}", at(0.5));
    assert!(
        at(0.95) < 1.01 && at(0.05) > 0.99,
        "{} {}",
        at(0.05),
        at(0.95)
    );
    assert!(
        ratios[0] > 0.95 && at(1.0) < 1.1,
        "{} {}",
        ratios[0],
        at(1.0)
    );
}

/// Dungeon built in tiles of 64 cells (4 x 6 tiles, Recast's tiled
/// build, joined across the tile edges) answers Detour's rows as the mesh
/// of one tile does: every complete row found, every partial one
/// `unreachable`, lengths near Detour's; each link has its way back over
/// the same stretch of edge; and the build is the same on 1 and 2
/// threads.
#[test]
fn dungeon_in_tiles_answers_as_one_tile() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let scene = tests::recast_mesh(&assets, "dungeon");
    let profiles = tests::profiles();
    let agent = profiles.get("recast-agent").unwrap();
    let params = NavmeshParams::for_character(agent).unwrap();
    let none = ForbiddenSet::resolve(&scene, &[]);
    let build = |threads: usize| {
        tests::pool(threads)
            .install(|| WalkMesh::build_tiled(&scene, &params, &none, 64))
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let mesh = build(2);
    let one = build(1);
    assert_eq!(mesh.polygon_count(), one.polygon_count());
    for p in 0..mesh.polygon_count() {
        assert!(mesh.polygon(p).eq(one.polygon(p)), "polygon {p}");
        assert!(mesh.neighbours(p).eq(one.neighbours(p)), "links of {p}");
        assert_eq!(mesh.detail_triangles(p), one.detail_triangles(p));
    }
    // Links both ways, over edges that meet in the ground plane.
    let xz = |v: glam::Vec3| glam::Vec2::new(v.x, v.z);
    for p in 0..mesh.polygon_count() {
        let ring: Vec<_> = mesh.polygon(p).collect();
        for (k, q) in mesh.neighbours(p).enumerate() {
            let Some(q) = q else { continue };
            let (a, b) = (xz(ring[k]), xz(ring[(k + 1) % ring.len()]));
            let back: Vec<_> = mesh.polygon(q as usize).collect();
            let found = mesh.neighbours(q as usize).enumerate().any(|(j, r)| {
                let (c, d) = (xz(back[j]), xz(back[(j + 1) % back.len()]));
                r == Some(p as u32) && a.distance(d) < 1e-3 && b.distance(c) < 1e-3
            });
            assert!(found, "polygon {p} edge {k} -> {q} has no way back");
        }
    }
    let mut ratios = Vec::new();
    for row in detour_rows(&assets, &scene) {
        let path = mesh.find_path(row.start, row.goal, 1.0, 4096);
        if row.complete {
            assert_eq!(path.status, Status::Found, "{}: {path:?}", row.line);
            ratios.push(path.length.unwrap() / row.length);
        } else {
            assert_eq!(path.status, Status::Unreachable, "{}: {path:?}", row.line);
        }
    }
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
    // One tile's figures: median within 1e-3, 5th to 95th percentile
    // within 1 %; the tiles' edges add polygons and so corridors.
    assert!((at(0.5) - 1.0).abs() < 2e-3, "median {}", at(0.5));
    assert!(
        at(0.95) < 1.015 && at(0.05) > 0.985,
        "{} {}",
        at(0.05),
        at(0.95)
    );
}

/// Through the planner (`Planner::attach_navmesh`): on a spread of
/// Detour's rows every answer passes the independent check, the mesh
/// answers nearly every row Detour completes, nothing the surface graph
/// finds is lost (the graph answers where the meshes cannot), and the
/// lengths stay near Detour's (the corners the box needs moved out, and
/// the path follows the ground: README, "The walker's navigation mesh").
/// Plan options with a 1 m snap: Detour's query points lie on its detail
/// mesh, up to about a metre off the triangles.
fn snapped() -> planner::PlanOptions {
    planner::PlanOptions {
        surface: planner::surface::SurfaceOptions {
            snap: Some(1.0),
            ..planner::surface::SurfaceOptions::default()
        },
        ..planner::PlanOptions::default()
    }
}

#[test]
fn planner_walks_on_the_mesh_and_falls_back_to_the_graph() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let recast = assets.join("recast");
    let scene = Arc::new(tests::recast_mesh(&assets, "dungeon"));
    let profiles = tests::profiles();
    let agent = profiles.get("recast-agent").unwrap();
    let pool = tests::pool(1);
    let graph = tests::planner(&scene, agent, &pool);
    let mut meshed = tests::planner(&scene, agent, &pool);
    assert!(meshed.attach_navmesh().unwrap());
    assert!(
        meshed.setup.navmesh_polygons.unwrap() > 50,
        "{:?}",
        meshed.setup
    );
    let options = snapped();
    let rows = std::fs::read_to_string(recast.join("detour_dungeon.csv")).unwrap();
    let (mut complete, mut on_mesh, mut ratios) = (0, 0, Vec::new());
    let mut partial_on_mesh = 0;
    for line in rows
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .step_by(20)
    {
        let f: Vec<&str> = line.split(',').collect();
        let n: Vec<f64> = f[..6].iter().map(|x| x.parse().unwrap()).collect();
        let (start, goal) = (DVec3::new(n[0], n[1], n[2]), DVec3::new(n[3], n[4], n[5]));
        let plain = graph
            .plan(start, goal, &options)
            .unwrap_or_else(|e| panic!("{line}: {e}"));
        let fast = meshed
            .plan(start, goal, &options)
            .unwrap_or_else(|e| panic!("{line}: {e}"));
        assert_eq!(plain.navmesh, None);
        if fast.status == Status::Found {
            assert_eq!(fast.validated, Some(planner::CHECK_SURFACE_BODY), "{line}");
        }
        if plain.status == Status::Found {
            assert_eq!(fast.status, Status::Found, "{line}: lost");
        }
        if f[6] == "complete" {
            complete += 1;
            if fast.navmesh == Some(true) {
                on_mesh += 1;
                ratios.push(fast.length.unwrap() / f[7].parse::<f64>().unwrap());
            }
        } else if fast.navmesh == Some(true) {
            // Detour's partial rows (the goal on another island): from
            // the mesh only a partial path, to where the graph's ends.
            partial_on_mesh += 1;
            assert_eq!(fast.status, Status::Partial, "{line}");
            assert_eq!(plain.status, Status::Partial, "{line}");
            let end = |a: &planner::PlanOutput| DVec3::from_array(*a.waypoints.last().unwrap());
            assert!(
                end(&fast).distance(end(&plain)) < 1e-3,
                "{line}: another end"
            );
        }
    }
    // Most of them (1,285 of the 1,847 on all rows).
    assert!(
        partial_on_mesh >= 40,
        "{partial_on_mesh} partial paths on the mesh"
    );
    // All of them: where the box does not fit at an end the mesh located
    // (a border cuts a wall's corner), the path runs between the ends
    // where the graph puts them.
    assert_eq!(on_mesh, complete, "{on_mesh} of {complete} on the mesh");
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
    assert!(at(0.5) > 1.0 && at(0.5) < 1.01, "median {}", at(0.5));
    assert!(at(0.95) < 1.04, "p95 {}", at(0.95));
}

/// A walker steps onto a platform 0.25 m high: the mesh's path, laid on
/// the faces, crosses the floor's and the platform's triangles and climbs
/// by one step link (within the 0.3 m step, as the check requires); with
/// a 0.2 m step the platform is out of reach for both the mesh and the
/// graph.
#[test]
fn a_laid_mesh_path_steps_onto_a_platform() {
    use octree_core::SceneBuilder;
    use planner::{Character, Role};
    let mut b = SceneBuilder::new("step", UpAxis::Y);
    b.add_box(
        "floor",
        DVec3::new(-8.0, -0.2, -4.0),
        DVec3::new(8.0, 0.0, 4.0),
    )
    .unwrap();
    b.add_box(
        "platform",
        DVec3::new(2.0, 0.0, -4.0),
        DVec3::new(8.0, 0.25, 4.0),
    )
    .unwrap();
    let scene = Arc::new(b.build().unwrap());
    let pool = tests::pool(1);
    let (start, goal) = (DVec3::new(-6.0, 0.0, 0.5), DVec3::new(6.0, 0.25, -0.5));
    for (step, reachable) in [(0.3, true), (0.2, false)] {
        let mut walker = Character::new("w", Role::Walk, glam::Vec3::new(0.6, 1.8, 0.6));
        walker.radius = Some(0.3);
        walker.max_step = step;
        walker.max_slope_rad = 45f32.to_radians();
        let mut planner = tests::planner(&scene, &walker, &pool);
        assert!(planner.attach_navmesh().unwrap());
        let out = planner
            .plan(start, goal, &planner::PlanOptions::default())
            .unwrap_or_else(|e| panic!("{e}"));
        if !reachable {
            assert_ne!(out.status, Status::Found, "{out:?}");
            continue;
        }
        assert_eq!(
            (out.status, out.navmesh),
            (Status::Found, Some(true)),
            "{out:?}"
        );
        assert_eq!(out.validated, Some(planner::CHECK_SURFACE_BODY));
        // It starts on the floor and ends on the platform's top, near the
        // points asked, and is not much longer than straight.
        let p = |w: [f64; 3]| DVec3::from_array(w);
        let (first, last) = (
            p(out.waypoints[0]),
            p(out.waypoints[out.waypoints.len() - 1]),
        );
        assert!(
            first.distance(start) < 0.05 && last.distance(goal) < 0.05,
            "{out:?}"
        );
        let len = out.length.unwrap();
        assert!(len >= first.distance(last) - 1e-6, "{len}");
        assert!(len < start.distance(goal) * 1.01, "{len}");
    }
}

/// With the character's `recast_filters` on, the surface graph keeps off
/// what Recast erodes (ledges, the feet of slopes too steep to stand on):
/// on a spread of Detour's rows, none it leaves partial is found (without
/// the filters the graph finds 244 of all 1,847, all through one stretch
/// between steep slopes), and nearly all it completes still are.
#[test]
fn recast_filters_drop_the_rows_detour_leaves_partial() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let recast = assets.join("recast");
    let scene = Arc::new(tests::recast_mesh(&assets, "dungeon"));
    let profiles = tests::profiles();
    let mut agent = profiles.get("recast-agent").unwrap().clone();
    agent.recast_filters = true;
    let pool = tests::pool(2);
    let planner = tests::planner(&scene, &agent, &pool);
    let options = snapped();
    let rows = std::fs::read_to_string(recast.join("detour_dungeon.csv")).unwrap();
    let (mut complete, mut found, mut partial) = (0, 0, 0);
    for line in rows
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .step_by(10)
    {
        let f: Vec<&str> = line.split(',').collect();
        let n: Vec<f64> = f[..6].iter().map(|x| x.parse().unwrap()).collect();
        let out = planner
            .plan(
                DVec3::new(n[0], n[1], n[2]),
                DVec3::new(n[3], n[4], n[5]),
                &options,
            )
            .unwrap_or_else(|e| panic!("{line}: {e}"));
        if f[6] == "complete" {
            complete += 1;
            found += usize::from(out.status == Status::Found);
        } else {
            partial += 1;
            assert_ne!(
                out.status,
                Status::Found,
                "{line}: Detour's partial row found"
            );
        }
    }
    assert!(partial > 100, "{partial}");
    assert!(
        found * 1000 >= complete * 985,
        "{found} of {complete} complete rows found"
    );
}
