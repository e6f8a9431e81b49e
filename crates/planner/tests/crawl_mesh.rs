//! A crawler's navigation mesh (`SurfaceModel::build_crawl_mesh`) on
//! generated scenes with known shortest paths: over a box the unfolded
//! length, up a trunk through its contact with the ground; on random
//! pairs against the surface graph (within 0.06 % of the geodesic on the
//! box); every answer passes the path check; the same mesh and answers on
//! one thread and two.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod rng;
mod scenes;

use std::sync::Arc;

use scenes::floor;

use glam::{DVec3, Vec3};
use octree_core::{LinearOctree, Scene, SceneBuilder, TriangleParams, UpAxis};
use planner::forbidden::ForbiddenSet;
use planner::surface::{CrawlMesh, DEFAULT_MAX_NODES, SurfaceModel, SurfaceOptions};
use planner::{Answer, Status};
use planner::{Character, Role};

fn crawler() -> Character {
    Character::new("gecko", Role::Crawl, Vec3::splat(0.25))
}

fn model(scene: &Arc<Scene>) -> SurfaceModel {
    let tree = LinearOctree::build_triangles(scene, &TriangleParams::default()).unwrap();
    SurfaceModel::build(
        scene,
        tree,
        &crawler(),
        &ForbiddenSet::resolve(scene, &[]),
        DEFAULT_MAX_NODES,
        &octree_core::BuildLimits::default(),
    )
    .unwrap()
}

/// The mesh's answer from `s` to `g` (scene frame), checked.
fn on_mesh(
    m: &SurfaceModel,
    mesh: &CrawlMesh,
    scene: &Scene,
    s: DVec3,
    g: DVec3,
) -> Option<Answer> {
    let path = m.plan_on_crawl_mesh(
        mesh,
        scene.to_local(s),
        scene.to_local(g),
        &SurfaceOptions::default(),
    )?;
    assert_eq!(path.status, Status::Found);
    assert_eq!(path.waypoints.len(), path.faces.len());
    m.check_path(&path)
        .unwrap_or_else(|e| panic!("{s} -> {g}: {e}"));
    Some(path)
}

/// A 2 x 0.5 x 10 box on a 20 m ground of 0.5 m squares (not welded).
fn box_on_ground() -> Scene {
    let mut b = SceneBuilder::new("box-on-ground", UpAxis::Y);
    floor(&mut b, "ground", [-10.0, 10.0], 0.0, [-10.0, 10.0], 40);
    b.add_box(
        "box",
        DVec3::new(-1.0, 0.0, -5.0),
        DVec3::new(1.0, 0.5, 5.0),
    )
    .unwrap();
    b.build().unwrap()
}

#[test]
fn over_a_box_the_mesh_takes_the_unfolded_shortest_path() {
    let scene = Arc::new(box_on_ground());
    let m = model(&scene);
    let mesh = m.build_crawl_mesh().unwrap();
    assert!(mesh.stats.cells > 0 && mesh.stats.portals > 0);
    let path = on_mesh(
        &m,
        &mesh,
        &scene,
        DVec3::new(-3.0, 0.0, -2.0),
        DVec3::new(3.0, 0.0, 2.0),
    )
    .unwrap();
    // Unfolded, ground - side - top - side - ground is 2 + 0.5 + 2 + 0.5
    // + 2 = 7 m long and the ends are 4 m apart across it: the funnel in
    // the unfolded strip is that straight line where the strip holds it
    // (the cells A* chose bend it by 0.1 % round a corner of the ground's
    // squares).
    let (length, unfolded) = (path.length.unwrap(), 65f64.sqrt());
    assert!(
        length >= unfolded * (1.0 - 1e-4) && length <= unfolded * 1.002,
        "{length} against {unfolded}"
    );
    assert!(path.waypoints.iter().any(|p| scene.to_world(*p).y > 0.49));
    for p in &path.waypoints {
        let w = scene.to_world(*p);
        let inside = w.x.abs() < 1.0 - 1e-3 && w.y < 0.5 - 1e-3 && w.z.abs() < 5.0 - 1e-3;
        assert!(w.y > -1e-4 && !inside, "{w}");
    }
    // From one side of the box to the other past its end, where going
    // round is shorter than over: no longer than the graph's path.
    let (s, g) = (DVec3::new(-2.0, 0.0, 6.0), DVec3::new(2.0, 0.0, 4.0));
    let meshed = on_mesh(&m, &mesh, &scene, s, g).unwrap();
    let graph = m.plan(
        scene.to_local(s),
        scene.to_local(g),
        &SurfaceOptions::default(),
    );
    assert!(meshed.length.unwrap() <= graph.length.unwrap() * 1.001);
}

#[test]
fn the_mesh_climbs_a_trunk_through_its_contact_with_the_ground() {
    let scene = Arc::new(scenes::trunk(4));
    let m = model(&scene);
    let mesh = m.build_crawl_mesh().unwrap();
    let path = on_mesh(
        &m,
        &mesh,
        &scene,
        DVec3::new(-3.0, 0.0, 0.0),
        DVec3::new(-0.5, 2.0, 0.0),
    )
    .unwrap();
    let length = path.length.unwrap();
    assert!((length - 4.5).abs() < 4.5e-4, "{length}");
    // Round the trunk to its far side, never down its buried part.
    let path = on_mesh(
        &m,
        &mesh,
        &scene,
        DVec3::new(-3.0, 0.0, 0.0),
        DVec3::new(0.5, 0.5, 0.0),
    )
    .unwrap();
    for p in &path.waypoints {
        assert!(scene.to_world(*p).y > -1e-4, "underground: {p}");
    }
}

/// `n` random points on the scene's faces, area weighted.
fn points(scene: &Scene, n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = rng::Rng(seed);
    let mut unit = move || rng.unit();
    let areas: Vec<f64> = (0..scene.triangles().len())
        .scan(0.0, |sum, t| {
            let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
            *sum += 0.5 * (b - a).cross(c - a).length();
            Some(*sum)
        })
        .collect();
    let total = areas[areas.len() - 1];
    (0..n)
        .map(|_| {
            let t = areas
                .partition_point(|&a| a < unit() * total)
                .min(areas.len() - 1);
            let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
            let (mut u, mut v) = (unit(), unit());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            scene.to_world((a + (b - a) * u + (c - a) * v).as_vec3())
        })
        .collect()
}

#[test]
fn on_random_pairs_the_mesh_answers_as_short_as_the_graph() {
    let scene = Arc::new(box_on_ground());
    let m = model(&scene);
    let mesh = m.build_crawl_mesh().unwrap();
    let ends = points(&scene, 240, 7);
    let (mut ratios, mut graph_only) = (Vec::new(), 0);
    for pair in ends.chunks(2) {
        let (s, g) = (pair[0], pair[1]);
        let graph = m.plan(
            scene.to_local(s),
            scene.to_local(g),
            &SurfaceOptions::default(),
        );
        match (on_mesh(&m, &mesh, &scene, s, g), graph.status) {
            (Some(meshed), Status::Found) => {
                ratios.push(meshed.length.unwrap() / graph.length.unwrap());
            }
            (None, Status::Found) => graph_only += 1,
            _ => {}
        }
    }
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
    eprintln!(
        "{} pairs both, {graph_only} graph only; mesh / graph p50 {:.5} p95 {:.5} max {:.5}",
        ratios.len(),
        at(0.5),
        at(0.95),
        at(1.0)
    );
    // Points inside the box (its bottom on the ground, the ground under
    // it) have no way out on either; every other pair both answer.
    assert!(ratios.len() >= 80 && graph_only == 0, "{graph_only}");
    assert!(
        at(0.5) <= 1.0005 && at(0.95) <= 1.03,
        "{:?}",
        (at(0.5), at(0.95))
    );
}

#[test]
fn the_mesh_is_the_same_on_one_thread_and_two() {
    let scene = Arc::new(box_on_ground());
    let m = model(&scene);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| m.build_crawl_mesh().unwrap());
    let two = pool(2).install(|| m.build_crawl_mesh().unwrap());
    let shape = |mesh: &CrawlMesh| {
        (
            mesh.stats.cells,
            mesh.stats.portals,
            mesh.stats.components,
            mesh.cells().collect::<Vec<_>>(),
            mesh.portal_segments(),
        )
    };
    assert_eq!(shape(&one), shape(&two));
    let ends = points(&scene, 40, 11);
    for pair in ends.chunks(2) {
        let a = on_mesh(&m, &one, &scene, pair[0], pair[1]).map(|p| p.waypoints);
        let b = on_mesh(&m, &two, &scene, pair[0], pair[1]).map(|p| p.waypoints);
        assert_eq!(a, b);
    }
}
