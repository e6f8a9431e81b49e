//! Flight planning: paths are found, collision-free for the character's box
//! (checked without the octree), any-angle paths are no longer than
//! leaf-to-leaf ones, and the statuses follow the design.

#![allow(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::{DVec3, Vec3};
use octree_core::{Scene, SceneBuilder, UpAxis};
use planner::character::{Character, Role};
use planner::flight::{DEFAULT_REFINE, FlightModel, FlightOptions, Reason, Status};
use planner::validate::first_collision;

/// Adds an axis-aligned box as its own object.
fn add_box(b: &mut SceneBuilder, name: &str, min: DVec3, max: DVec3) {
    b.add_box(name, min, max).unwrap();
}

/// A 20 m room: floor, and a wall across x = 0 with a 2 m window.
fn wall_scene() -> Scene {
    let mut b = SceneBuilder::new("wall", UpAxis::Y);
    add_box(
        &mut b,
        "floor",
        DVec3::new(-10.0, -0.2, -10.0),
        DVec3::new(10.0, 0.0, 10.0),
    );
    add_box(
        &mut b,
        "ceiling",
        DVec3::new(-10.0, 8.0, -10.0),
        DVec3::new(10.0, 8.2, 10.0),
    );
    // The wall: everything but 3 < y < 5, -1 < z < 1.
    add_box(
        &mut b,
        "wall-low",
        DVec3::new(-0.2, 0.0, -10.0),
        DVec3::new(0.2, 3.0, 10.0),
    );
    add_box(
        &mut b,
        "wall-high",
        DVec3::new(-0.2, 5.0, -10.0),
        DVec3::new(0.2, 8.0, 10.0),
    );
    add_box(
        &mut b,
        "wall-left",
        DVec3::new(-0.2, 3.0, -10.0),
        DVec3::new(0.2, 5.0, -1.0),
    );
    add_box(
        &mut b,
        "wall-right",
        DVec3::new(-0.2, 3.0, 1.0),
        DVec3::new(0.2, 5.0, 10.0),
    );
    b.build().unwrap()
}

fn eagle(size: f32) -> Character {
    Character::new("eagle", Role::Fly, Vec3::splat(size))
}

fn local(scene: &Scene, p: [f64; 3]) -> Vec3 {
    scene.to_local(DVec3::from(p))
}

#[test]
fn flies_through_the_window() {
    let scene = wall_scene();
    let bird = eagle(1.0);
    let model = FlightModel::build(&scene, &bird, DEFAULT_REFINE).unwrap();
    let (start, goal) = (
        local(&scene, [-6.0, 2.0, 5.0]),
        local(&scene, [6.0, 2.0, -5.0]),
    );
    let mut lengths = Vec::new();
    for any_angle in [false, true] {
        let options = FlightOptions {
            any_angle,
            ..FlightOptions::default()
        };
        let path = model.plan(start, goal, &options).unwrap();
        assert_eq!(path.status, Status::Found, "any_angle {any_angle}");
        assert_eq!(path.waypoints.first(), Some(&start));
        assert_eq!(path.waypoints.last(), Some(&goal));
        assert_eq!(
            first_collision(&scene, &path.waypoints, bird.half_extents()),
            None
        );
        // It must pass the wall inside the window.
        let crossing = path.waypoints.windows(2).find_map(|w| {
            let (a, b) = (scene.to_world(w[0]), scene.to_world(w[1]));
            ((a.x < 0.0) != (b.x < 0.0)).then(|| a + (b - a) * (-a.x / (b.x - a.x)))
        });
        let c = crossing.unwrap();
        assert!(c.y > 3.0 && c.y < 5.0 && c.z.abs() < 1.0, "{c}");
        let length = path.length.unwrap();
        let polyline: f64 = path
            .waypoints
            .windows(2)
            .map(|w| f64::from(w[0].distance(w[1])))
            .sum();
        assert!((length - polyline).abs() < 1e-3);
        lengths.push(length);
    }
    assert!(lengths[1] <= lengths[0] + 1e-6, "{lengths:?}");
    // No path is shorter than the straight line, and the any-angle one is
    // within 10% of the best path through the window (a 1 m box's centre
    // passes at y in [3.5, 4.5], |z| <= 0.5): at least the detour to
    // (0, 3.5, 0.5).
    let (a, b) = (DVec3::new(-6.0, 2.0, 5.0), DVec3::new(6.0, 2.0, -5.0));
    let best = a.distance(DVec3::new(0.0, 3.5, 0.5)) + DVec3::new(0.0, 3.5, -0.5).distance(b);
    assert!(lengths[1] >= a.distance(b) - 1e-6);
    assert!(lengths[1] <= best * 1.10, "{} vs {best}", lengths[1]);
}

#[test]
fn too_big_for_the_window() {
    let scene = wall_scene();
    let big = eagle(2.5);
    let model = FlightModel::build(&scene, &big, DEFAULT_REFINE).unwrap();
    let (start, goal) = (
        local(&scene, [-6.0, 4.0, 5.0]),
        local(&scene, [6.0, 4.0, -5.0]),
    );
    let path = model.plan(start, goal, &FlightOptions::default()).unwrap();
    assert_eq!(path.status, Status::Partial);
    assert_eq!(
        first_collision(&scene, &path.waypoints, big.half_extents()),
        None
    );
    // Every point of the partial path stays on the start side.
    assert!(path.waypoints.iter().all(|p| scene.to_world(*p).x < 0.0));
    let no_partial = FlightOptions {
        partial: false,
        ..FlightOptions::default()
    };
    let path = model.plan(start, goal, &no_partial).unwrap();
    assert_eq!(path.status, Status::Unreachable);
    assert!(path.waypoints.is_empty() && path.length.is_none());
}

#[test]
fn blocked_ends_snap_or_report_a_reason() {
    let scene = wall_scene();
    let bird = eagle(1.0);
    let model = FlightModel::build(&scene, &bird, DEFAULT_REFINE).unwrap();
    let free = local(&scene, [6.0, 2.0, -5.0]);
    // 0.3 m from the wall's face: inside it for a 1 m box, snapped out.
    let near_wall = local(&scene, [-0.5, 2.0, 5.0]);
    let path = model
        .plan(near_wall, free, &FlightOptions::default())
        .unwrap();
    assert_eq!(path.status, Status::Found);
    assert!(
        path.start_snap > 0.0 && path.start_snap <= 1.0,
        "{}",
        path.start_snap
    );
    assert_eq!(
        first_collision(&scene, &path.waypoints, bird.half_extents()),
        None
    );
    // Deep inside the wall: too far to snap.
    let in_wall = local(&scene, [0.0, 1.0, 5.0]);
    let tight = FlightOptions {
        snap: Some(0.3),
        ..FlightOptions::default()
    };
    let path = model.plan(in_wall, free, &tight).unwrap();
    assert_eq!(
        (path.status, path.reason),
        (Status::StartBlocked, Some(Reason::InsideGeometry))
    );
    let path = model
        .plan(
            free,
            local(&scene, [100.0, 0.0, 0.0]),
            &FlightOptions::default(),
        )
        .unwrap();
    assert_eq!(
        (path.status, path.reason),
        (Status::GoalBlocked, Some(Reason::OutsideScene))
    );
    assert!(
        model
            .plan(Vec3::NAN, free, &FlightOptions::default())
            .is_err()
    );
    let tiny = FlightOptions {
        node_budget: 3,
        ..FlightOptions::default()
    };
    let path = model
        .plan(local(&scene, [-6.0, 2.0, 5.0]), free, &tiny)
        .unwrap();
    assert_eq!(path.status, Status::BudgetExhausted);
}
