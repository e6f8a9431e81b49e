//! Walking and crawling on generated scenes whose shortest paths are known
//! analytically: a crawler over a box (the unfolded length), a walker
//! round a box (the eroded shortest path), up a ramp and a staircase, a
//! crawler from the ground onto a trunk through their contact, forbidden
//! objects, and a tunnel lower than the walker.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod scenes;

use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::{LinearOctree, Scene, SceneBuilder, TriangleParams, UpAxis};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Triangle;
use planner::forbidden::ForbiddenSet;
use planner::surface::{DEFAULT_MAX_NODES, MarkerSearch, SurfaceModel, SurfaceOptions};
use planner::{Answer, Status};
use planner::{Character, Role};

/// A quad `a b c d`, counter-clockwise seen from its front.
fn quad(b: &mut SceneBuilder, name: &str, corners: [[f64; 3]; 4]) {
    let o = b.add_object(name);
    let base = b.add_vertices(corners.map(DVec3::from)).unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 2, base + 3]);
}

/// A horizontal quad over `x0..x1`, `z0..z1` at height `y`, facing up.
fn floor(b: &mut SceneBuilder, name: &str, x: [f64; 2], y: f64, z: [f64; 2]) {
    scenes::floor(b, name, x, y, z, 1);
}

fn crawler() -> Character {
    let mut c = Character::new("squirrel", Role::Crawl, Vec3::new(0.25, 0.25, 0.25));
    c.max_step = 0.05;
    c
}

fn walker(foot: f32, height: f32, step: f32, slope_deg: f32) -> Character {
    let mut c = Character::new(
        "walker",
        Role::Walk,
        Vec3::new(2.0 * foot, height, 2.0 * foot),
    );
    c.max_step = step;
    c.max_slope_rad = slope_deg.to_radians();
    c
}

fn model(scene: &Arc<Scene>, character: &Character, forbidden: &[&str]) -> SurfaceModel {
    let tree = LinearOctree::build_triangles(scene, &TriangleParams::default()).unwrap();
    let patterns: Vec<String> = forbidden.iter().map(|s| (*s).to_owned()).collect();
    let set = ForbiddenSet::resolve(scene, &patterns);
    assert!(set.warnings.is_empty(), "{:?}", set.warnings);
    SurfaceModel::build(
        scene,
        tree,
        character,
        &set,
        DEFAULT_MAX_NODES,
        &octree_core::BuildLimits::default(),
    )
    .unwrap()
}

fn plan(m: &SurfaceModel, scene: &Scene, s: [f64; 3], g: [f64; 3], partial: bool) -> Answer {
    let options = SurfaceOptions {
        partial,
        ..SurfaceOptions::default()
    };
    m.plan(
        scene.to_local(DVec3::from(s)),
        scene.to_local(DVec3::from(g)),
        &options,
    )
}

/// Every waypoint on (within 1e-4 of the scene size) the face recorded for
/// it, and that face of no forbidden object.
fn assert_on_surface(scene: &Scene, path: &Answer, forbidden: &[&str]) {
    let tol = 1e-4 * f64::from(scene.bounds().diagonal());
    assert_eq!(path.waypoints.len(), path.faces.len());
    for (p, &f) in path.waypoints.iter().zip(&path.faces) {
        // parry3d's point query: an oracle of our own closest-point code.
        let [a, b, c] = scene.triangle(f as usize).map(Vec3::as_dvec3);
        let d = Triangle::new(a, b, c).distance_to_local_point(p.as_dvec3(), true);
        assert!(d <= tol, "waypoint {p} is {d} m off face {f}");
        let object = &scene.objects()[scene.triangle_objects()[f as usize].index()].name;
        assert!(
            !forbidden.contains(&object.as_str()),
            "waypoint {p} on forbidden {object}"
        );
    }
}

/// Asserts that `length` is what the README quotes: at most `claimed` (its
/// ratio to the analytic shortest length `expected`, to four decimals) plus
/// 5e-4, a few millimetres on these paths, for float-level changes in where
/// nodes fall; and at least `expected` less 1e-4 of it, since the
/// waypoints are `f32` and may sit within the scene's eps (1e-5 of its
/// diagonal) off their faces, while any real shortcut (through the
/// obstacle, inside the footprint, up a riser on the slant) is over 1 %.
fn within(length: f64, expected: f64, claimed: f64) {
    let ratio = length / expected;
    eprintln!("length {length:.5}, analytic {expected:.5}, ratio {ratio:.6} (claimed {claimed})");
    assert!(
        ratio >= 1.0 - 1e-4 && ratio <= claimed + 5e-4,
        "length {length}, expected {expected} (ratio {ratio}, claimed {claimed})"
    );
}

#[test]
fn boxes_face_outward() {
    let mut b = SceneBuilder::new("box", UpAxis::Y);
    b.add_box(
        "box",
        DVec3::new(-1.0, 0.0, -2.0),
        DVec3::new(1.0, 0.5, 2.0),
    )
    .unwrap();
    let scene = b.build().unwrap();
    // Divergence theorem: the signed volume of an outward mesh is positive.
    let volume: f64 = (0..scene.triangles().len())
        .map(|t| {
            let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    assert!((volume - 4.0).abs() < 1e-5, "{volume}");
}

#[test]
fn crawler_over_a_box_takes_the_unfolded_shortest_path() {
    let mut b = SceneBuilder::new("box-on-plane", UpAxis::Y);
    floor(&mut b, "ground", [-10.0, 10.0], 0.0, [-10.0, 10.0]);
    b.add_box(
        "box",
        DVec3::new(-1.0, 0.0, -5.0),
        DVec3::new(1.0, 0.5, 5.0),
    )
    .unwrap();
    let scene = Arc::new(b.build().unwrap());
    let m = model(&scene, &crawler(), &[]);
    let path = plan(&m, &scene, [-3.0, 0.0, -2.0], [3.0, 0.0, 2.0], false);
    assert_eq!(path.status, Status::Found);
    assert_on_surface(&scene, &path, &[]);
    // Unfolded, the strip ground - side - top - side - ground is 2 + 0.5 +
    // 2 + 0.5 + 2 = 7 m long and the ends are 4 m apart across it.
    within(path.length.unwrap(), 65f64.sqrt(), 1.0006);
    // It went over: a waypoint on the top.
    assert!(path.waypoints.iter().any(|p| scene.to_world(*p).y > 0.49));
    // Never under the ground or inside the box.
    for p in &path.waypoints {
        let w = scene.to_world(*p);
        assert!(w.y > -1e-4, "{w}");
        let inside = w.x.abs() < 1.0 - 1e-3 && w.y < 0.5 - 1e-3 && w.z.abs() < 5.0 - 1e-3;
        assert!(!inside, "{w} inside the box");
    }
}

#[test]
fn walker_goes_round_a_box_on_the_eroded_shortest_path() {
    let mut b = SceneBuilder::new("floor-box", UpAxis::Y);
    floor(&mut b, "floor", [-10.0, 10.0], 0.0, [-10.0, 10.0]);
    b.add_box(
        "box",
        DVec3::new(-1.0, 0.0, -1.0),
        DVec3::new(1.0, 2.0, 1.0),
    )
    .unwrap();
    let scene = Arc::new(b.build().unwrap());
    let r = 0.3f64;
    let m = model(&scene, &walker(r as f32, 1.0, 0.1, 30.0), &[]);
    let path = plan(&m, &scene, [-4.0, 0.0, 0.0], [4.0, 0.0, 0.0], false);
    assert_eq!(path.status, Status::Found);
    assert_on_surface(&scene, &path, &[]);
    // The box grown by the square footprint is 2 + 2r wide; the path runs
    // from the start to two of its corners and on to the goal.
    let c = 1.0 + r;
    let expected = 2.0 * ((4.0 - c).hypot(c)) + 2.0 * c;
    within(path.length.unwrap(), expected, 1.0018);
}

#[test]
fn walker_climbs_a_gentle_ramp_and_not_a_steep_one() {
    for (degrees, walkable) in [(20.0f64, true), (40.0, false)] {
        let mut b = SceneBuilder::new("ramp", UpAxis::Y);
        let h = 4.0 * degrees.to_radians().tan();
        floor(&mut b, "low", [-5.0, 0.0], 0.0, [-3.0, 3.0]);
        quad(
            &mut b,
            "ramp",
            [
                [0.0, 0.0, -3.0],
                [0.0, 0.0, 3.0],
                [4.0, h, 3.0],
                [4.0, h, -3.0],
            ],
        );
        floor(&mut b, "high", [4.0, 9.0], h, [-3.0, 3.0]);
        let scene = Arc::new(b.build().unwrap());
        let m = model(&scene, &walker(0.2, 0.5, 0.1, 30.0), &[]);
        let path = plan(&m, &scene, [-3.0, 0.0, -1.0], [7.0, h, 1.0], false);
        if walkable {
            assert_eq!(path.status, Status::Found);
            assert_on_surface(&scene, &path, &[]);
            // Unfolded along x: 3 + 4 / cos + 3 long, 2 across.
            let along = 6.0 + 4.0 / degrees.to_radians().cos();
            within(path.length.unwrap(), along.hypot(2.0), 1.0);
        } else {
            assert_eq!(path.status, Status::Unreachable, "{path:?}");
            assert!(path.waypoints.is_empty());
        }
    }
}

#[test]
fn walker_climbs_stairs_by_step_links() {
    // Ten steps 0.08 high and 0.4 deep, each its own piece (no shared
    // vertices), risers included; the walker steps 0.1.
    let mut b = SceneBuilder::new("stairs", UpAxis::Y);
    floor(&mut b, "bottom", [-3.0, 0.0], 0.0, [-2.0, 2.0]);
    let (rise, run) = (0.08, 0.4);
    for i in 0..10 {
        let x0 = f64::from(i) * run;
        let y = f64::from(i + 1) * rise;
        let name = format!("step-{i}");
        floor(&mut b, &name, [x0, x0 + run], y, [-2.0, 2.0]);
        quad(
            &mut b,
            &format!("riser-{i}"),
            [
                [x0, y - rise, -2.0],
                [x0, y, -2.0],
                [x0, y, 2.0],
                [x0, y - rise, 2.0],
            ],
        );
    }
    let top = 10.0 * rise;
    floor(&mut b, "top", [4.0, 7.0], top, [-2.0, 2.0]);
    let scene = Arc::new(b.build().unwrap());
    let m = model(&scene, &walker(0.15, 0.3, 0.1, 30.0), &[]);
    let path = plan(&m, &scene, [-2.0, 0.0, 0.0], [6.0, top, 0.0], false);
    assert_eq!(path.status, Status::Found, "{path:?}");
    assert_on_surface(&scene, &path, &[]);
    // Straight along x, up every riser: 8 m across plus 0.8 m up (a step
    // link joins a border node to the nearest point of the next tread,
    // straight above it, so no path on the treads and links is shorter).
    within(path.length.unwrap(), 8.0 + top, 1.0003);
    // With a step too low for the risers the top is out of reach.
    let m = model(&scene, &walker(0.15, 0.3, 0.05, 30.0), &[]);
    let path = plan(&m, &scene, [-2.0, 0.0, 0.0], [6.0, top, 0.0], false);
    assert_eq!(path.status, Status::Unreachable);
}

#[test]
fn crawler_climbs_from_the_ground_onto_a_trunk_through_their_contact() {
    let scene = Arc::new(scenes::trunk(1));
    let m = model(&scene, &crawler(), &[]);
    assert!(m.stats.contacts > 0);
    let path = plan(&m, &scene, [-3.0, 0.0, 0.0], [-0.5, 2.0, 0.0], false);
    assert_eq!(path.status, Status::Found, "{path:?}");
    assert_on_surface(&scene, &path, &[]);
    within(path.length.unwrap(), 2.5 + 2.0, 1.0);
    let trunk = scene.object_by_name("trunk").unwrap();
    let on_trunk = |f: u32| scene.triangle_objects()[f as usize] == trunk;
    // The path leaves the ground where the trunk meets it (each waypoint
    // carries the face of the move into it).
    let first = path.faces.iter().position(|&f| on_trunk(f)).unwrap();
    let w = scene.to_world(path.waypoints[first - 1]);
    assert!(w.y.abs() < 1e-3 && (w.x + 0.5).abs() < 1e-3, "{w}");
    for p in &path.waypoints {
        assert!(scene.to_world(*p).y > -1e-4, "underground: {p}");
    }
    // Round the trunk to its far side, never down its buried part.
    let path = plan(&m, &scene, [-3.0, 0.0, 0.0], [0.5, 0.5, 0.0], false);
    assert_eq!(path.status, Status::Found);
    for p in &path.waypoints {
        assert!(scene.to_world(*p).y > -1e-4, "underground: {p}");
    }
    // The paper's octree traversal of the marker segments finds the same
    // path as the BVH.
    let octree = model(&scene, &crawler(), &[]).with_marker_search(MarkerSearch::Octree);
    let again = plan(&octree, &scene, [-3.0, 0.0, 0.0], [0.5, 0.5, 0.0], false);
    assert_eq!(again.waypoints, path.waypoints);
}

#[test]
fn forbidden_objects_are_never_touched() {
    let mut b = SceneBuilder::new("river", UpAxis::Y);
    floor(&mut b, "bank-a", [-10.0, -1.0], 0.0, [-10.0, 10.0]);
    floor(&mut b, "river", [-1.0, 1.0], 0.0, [-10.0, 10.0]);
    floor(&mut b, "bank-b", [1.0, 10.0], 0.0, [-10.0, 10.0]);
    b.add_box(
        "bridge",
        DVec3::new(-1.5, 0.0, 4.0),
        DVec3::new(1.5, 0.3, 5.0),
    )
    .unwrap();
    let scene = Arc::new(b.build().unwrap());
    let (s, g) = ([-5.0, 0.0, 0.0], [5.0, 0.0, 0.0]);
    let m = model(&scene, &crawler(), &[]);
    let straight = plan(&m, &scene, s, g, false);
    assert_eq!(straight.status, Status::Found);
    // Straight lines: the optimum itself.
    within(straight.length.unwrap(), 10.0, 1.0);
    let m = model(&scene, &crawler(), &["river"]);
    let path = plan(&m, &scene, s, g, false);
    assert_eq!(path.status, Status::Found);
    assert_on_surface(&scene, &path, &["river"]);
    let bridge = scene.object_by_name("bridge").unwrap();
    assert!(
        path.faces
            .iter()
            .any(|&f| scene.triangle_objects()[f as usize] == bridge)
    );
    assert!(path.length.unwrap() > 10.0 + 2.0);
    // A start on the river itself is refused, with the reason.
    let on_river = plan(&m, &scene, [0.0, 0.0, 0.0], g, false);
    assert_eq!(on_river.status, Status::StartBlocked);
    assert_eq!(
        on_river.reason.map(planner::Reason::as_str),
        Some("forbidden")
    );
    let m = model(&scene, &crawler(), &["river", "bridge"]);
    let path = plan(&m, &scene, s, g, false);
    assert_eq!(path.status, Status::Unreachable);
    let partial = plan(&m, &scene, s, g, true);
    assert_eq!(partial.status, Status::Partial);
    assert_on_surface(&scene, &partial, &["river", "bridge"]);
    assert!(
        partial
            .waypoints
            .iter()
            .all(|p| scene.to_world(*p).x < -1.0 + 1e-3)
    );
}

#[test]
fn a_tunnel_lower_than_the_walker_blocks_it() {
    for (clearance, passes) in [(0.2, false), (0.5, true)] {
        let mut b = SceneBuilder::new("tunnel", UpAxis::Y);
        floor(&mut b, "floor", [-6.0, 6.0], 0.0, [-1.0, 1.0]);
        // Walls along the corridor's sides would only narrow it: a slab
        // across the whole width, `clearance` above the floor.
        b.add_box(
            "slab",
            DVec3::new(-1.0, clearance, -1.5),
            DVec3::new(1.0, clearance + 1.0, 1.5),
        )
        .unwrap();
        let scene = Arc::new(b.build().unwrap());
        let m = model(&scene, &walker(0.15, 0.3, 0.1, 30.0), &[]);
        let path = plan(&m, &scene, [-4.0, 0.0, 0.0], [4.0, 0.0, 0.0], false);
        if passes {
            assert_eq!(path.status, Status::Found);
            within(path.length.unwrap(), 8.0, 1.0);
        } else {
            assert_eq!(path.status, Status::Unreachable, "clearance {clearance}");
        }
    }
}

#[test]
fn starts_off_the_surface_are_snapped_or_refused() {
    let mut b = SceneBuilder::new("floor", UpAxis::Y);
    floor(&mut b, "floor", [-5.0, 5.0], 0.0, [-5.0, 5.0]);
    let scene = Arc::new(b.build().unwrap());
    let m = model(&scene, &walker(0.2, 0.5, 0.1, 30.0), &[]);
    let path = plan(&m, &scene, [-3.0, 0.3, 0.0], [3.0, 0.0, 0.0], false);
    assert_eq!(path.status, Status::Found);
    assert!((path.start_snap - 0.3).abs() < 1e-4);
    within(path.length.unwrap(), 6.0, 1.0);
    let path = plan(&m, &scene, [-3.0, 2.0, 0.0], [3.0, 0.0, 0.0], false);
    assert_eq!(path.status, Status::StartBlocked);
    assert_eq!(
        path.reason.map(planner::Reason::as_str),
        Some("off_surface")
    );
    let path = plan(&m, &scene, [-3.0, 0.0, 0.0], [30.0, 0.0, 0.0], false);
    assert_eq!(path.status, Status::GoalBlocked);
    assert_eq!(
        path.reason.map(planner::Reason::as_str),
        Some("outside_scene")
    );
}

/// What a path is, without its time.
type Summary = (
    Status,
    Option<planner::Reason>,
    Vec<Vec3>,
    Vec<u32>,
    Vec<bool>,
    Option<f64>,
    usize,
    usize,
);

fn answer(p: &Answer) -> Summary {
    (
        p.status,
        p.reason,
        p.waypoints.clone(),
        p.faces.clone(),
        p.links.clone(),
        p.length,
        p.expanded,
        p.tests,
    )
}

#[test]
fn answers_do_not_depend_on_query_order_or_threads() {
    // Moves tested by one query are cached for the next: the same queries
    // in another order, twice, or on two threads give the same answers.
    let mut b = SceneBuilder::new("floor-boxes", UpAxis::Y);
    floor(&mut b, "floor", [-10.0, 10.0], 0.0, [-10.0, 10.0]);
    for (name, x, z) in [("a", -3.0, 0.0), ("b", 2.0, -4.0), ("c", 3.0, 4.0)] {
        b.add_box(
            name,
            DVec3::new(x - 1.0, 0.0, z - 1.5),
            DVec3::new(x + 1.0, 0.4 + x.abs() / 4.0, z + 1.5),
        )
        .unwrap();
    }
    let scene = Arc::new(b.build().unwrap());
    let queries: Vec<([f64; 3], [f64; 3])> = vec![
        ([-8.0, 0.0, 0.0], [8.0, 0.0, 0.0]),
        ([-8.0, 0.0, -6.0], [8.0, 0.0, 6.0]),
        ([0.0, 0.0, -8.0], [0.0, 0.0, 8.0]),
        ([6.0, 0.0, 0.0], [-6.0, 0.0, 1.0]),
        ([-2.0, 0.0, 6.0], [5.0, 0.0, -7.0]),
        ([9.0, 0.0, 9.0], [-9.0, 0.0, -9.0]),
    ];
    for character in [walker(0.3, 1.0, 0.25, 30.0), crawler()] {
        let fresh = model(&scene, &character, &[]);
        let first: Vec<Summary> = queries
            .iter()
            .map(|&(s, g)| answer(&plan(&fresh, &scene, s, g, true)))
            .collect();
        // The same model again (every move now cached), in reverse order.
        for (i, &(s, g)) in queries.iter().enumerate().rev() {
            assert_eq!(answer(&plan(&fresh, &scene, s, g, true)), first[i], "{i}");
        }
        // Forgotten moves are tested again, to the same answers.
        fresh.forget_moves();
        for (i, &(s, g)) in queries.iter().enumerate() {
            assert_eq!(answer(&plan(&fresh, &scene, s, g, true)), first[i], "{i}");
        }
        // A new model, queries on two threads.
        let other = model(&scene, &character, &[]);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let parallel: Vec<Summary> = pool.install(|| {
            use rayon::prelude::*;
            queries
                .par_iter()
                .map(|&(s, g)| answer(&plan(&other, &scene, s, g, true)))
                .collect()
        });
        assert_eq!(parallel, first);
        assert!(first.iter().filter(|a| a.0 == Status::Found).count() >= 4);
    }
}

#[test]
fn ends_on_surfaces_the_graph_cannot_join_answer_without_a_search() {
    // Two floors 1 m apart across a gap (no step link reaches across) and
    // a third floor 0.6 m higher, beside the first.
    let mut b = SceneBuilder::new("islands", UpAxis::Y);
    floor(&mut b, "left", [0.0, 4.0], 0.0, [0.0, 4.0]);
    floor(&mut b, "right", [5.0, 9.0], 0.0, [0.0, 4.0]);
    floor(&mut b, "shelf", [0.0, 4.0], 0.6, [5.0, 9.0]);
    let scene = Arc::new(b.build().unwrap());
    let m = model(&scene, &walker(0.15, 0.3, 0.1, 30.0), &[]);
    assert_eq!(m.stats.components, 3);
    let (s, g) = ([1.0, 0.0, 2.0], [8.0, 0.0, 2.0]);
    let apart = plan(&m, &scene, s, g, false);
    assert_eq!(apart.status, Status::Unreachable);
    assert_eq!(apart.expanded, 0);
    assert!(apart.waypoints.is_empty());
    // The partial path ends at the left floor's point nearest the goal:
    // its edge at x = 4, less the foot's clearance from the edge at most.
    let partial = plan(&m, &scene, s, g, true);
    assert_eq!(partial.status, Status::Partial);
    let end = scene.to_world(*partial.waypoints.last().unwrap());
    assert!(
        end.x > 3.5 && end.x <= 4.0 + 1e-4 && (end.z - 2.0).abs() < 0.3,
        "{end}"
    );
    assert!(m.check_path(&partial).is_ok());
    assert_on_surface(&scene, &partial, &[]);
    // On one floor: found as before.
    let found = plan(&m, &scene, s, [3.0, 0.0, 3.0], false);
    assert_eq!(found.status, Status::Found);
}
