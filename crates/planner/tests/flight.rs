//! Flight planning: paths are found, collision-free for the character's box
//! (checked without the octree), any-angle paths are no longer than
//! leaf-to-leaf ones, and the statuses follow the design.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::{DVec3, Vec3};
use octree_core::{Scene, SceneBuilder, UpAxis};
use planner::collide::first_collision;
use planner::flight::{DEFAULT_REFINE, FlightModel, FlightOptions};
use planner::{Character, Role};
use planner::{Reason, Status};

/// Adds an axis-aligned box as its own object.
fn add_box(b: &mut SceneBuilder, name: &str, min: DVec3, max: DVec3) {
    b.add_box(name, min, max).unwrap();
}

/// A 20 m square floor and, at `height` when given, a ceiling.
fn add_room(b: &mut SceneBuilder, height: Option<f64>) {
    add_box(
        b,
        "floor",
        DVec3::new(-10.0, -0.2, -10.0),
        DVec3::new(10.0, 0.0, 10.0),
    );
    if let Some(h) = height {
        add_box(
            b,
            "ceiling",
            DVec3::new(-10.0, h, -10.0),
            DVec3::new(10.0, h + 0.2, 10.0),
        );
    }
}

/// A 20 m room: floor, and a wall across x = 0 with a 2 m window.
fn wall_scene() -> Scene {
    let mut b = SceneBuilder::new("wall", UpAxis::Y);
    add_room(&mut b, Some(8.0));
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
    // Both halves reach the root cube's boundary, so neither is sealed:
    // the answer comes from the components, without a search of the
    // start's half.
    // The end is the start side's point nearest the goal: against the
    // wall (x = -0.2) grown by half the box, 1.25 m, at the goal's y and
    // z (the grown wall is flat there), within a finest cell.
    let end = scene.to_world(*path.waypoints.last().unwrap());
    let cell = f64::from(model.tree().root().cell_size(model.tree().depth()) as f32);
    assert!((end.x - (-1.45)).abs() <= cell, "{end}");
    assert!(
        (end.y - 4.0).abs() < 1e-3 && (end.z + 5.0).abs() < 1e-3,
        "{end}"
    );
    // Every free leaf of the start's side is at least as far from the
    // goal (brute force over the leaves of the octree, by geometry).
    let tree = model.tree();
    let goal_d = goal.as_dvec3();
    let d_end = end.distance(scene.to_world(goal));
    for leaf in tree.leaves().filter(octree_core::Leaf::is_empty) {
        let b = tree.root().cell_bounds(leaf.key);
        let (lo, hi) = (
            b.min.as_dvec3() + scene.origin(),
            b.max.as_dvec3() + scene.origin(),
        );
        // The start's half of the room, between floor and ceiling.
        if hi.x <= -0.2 && lo.y >= 0.0 && hi.y <= 8.0 {
            let q = goal_d.clamp(b.min.as_dvec3(), b.max.as_dvec3());
            assert!(q.distance(goal_d) >= d_end - 1e-3, "{leaf:?}");
        }
    }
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

/// A closed hollow box (walls 0.2 m thick, inside 5.6 m across) on a
/// 30 m floor plate: the free space inside is a sealed pocket.
fn closed_box_scene() -> Scene {
    let mut b = SceneBuilder::new("closed-box", UpAxis::Y);
    add_box(
        &mut b,
        "floor",
        DVec3::new(-15.0, -4.2, -15.0),
        DVec3::new(15.0, -4.0, 15.0),
    );
    let (o, i) = (3.0, 2.8);
    for axis in 0..3 {
        for side in [-1.0, 1.0] {
            let mut lo = DVec3::splat(-o);
            let mut hi = DVec3::splat(o);
            lo[axis] = if side < 0.0 { -o } else { i };
            hi[axis] = if side < 0.0 { -i } else { o };
            add_box(&mut b, &format!("wall{axis}{side}"), lo, hi);
        }
    }
    b.build().unwrap()
}

#[test]
fn a_sealed_pocket_is_answered_without_a_search() {
    let scene = closed_box_scene();
    let bird = eagle(0.5);
    let model = FlightModel::build(&scene, &bird, DEFAULT_REFINE).unwrap();
    let c = model.components();
    // Above the floor plate, below it (it spans the root cube), and the
    // box's inside, the one sealed.
    assert_eq!(c.count(), 3);
    assert_eq!((0..3).filter(|&i| !c.is_open(i)).count(), 1);
    let outside = local(&scene, [10.0, 2.0, 10.0]);
    let centre = local(&scene, [0.0, 0.0, 0.0]);
    let options = FlightOptions::default();
    // Into the box, or out of it: blocked at once, with the reason.
    for (s, g, status) in [
        (outside, centre, Status::GoalBlocked),
        (centre, outside, Status::StartBlocked),
    ] {
        let path = model.plan(s, g, &options).unwrap();
        assert_eq!((path.status, path.reason), (status, Some(Reason::Sealed)));
        assert_eq!(path.expanded, 0);
        assert!(path.waypoints.is_empty());
    }
    // Inside to inside: one component, found.
    let inside = local(&scene, [-2.0, 1.0, 2.0]);
    let path = model.plan(centre, inside, &options).unwrap();
    assert_eq!(path.status, Status::Found);
    // A goal 0.2 m inside the inner face at x = 2.8 lies in the grown wall
    // (a 0.5 m box keeps its centre 0.25 m off). The nearest free point
    // is inside the box, sealed from the start; the nearest point
    // connected to the start is past the outer face grown by 0.25 m,
    // x >= 3.25: 0.65 m away. Within a 1 m snap it moves there.
    let near_wall = local(&scene, [2.6, 0.0, 0.0]);
    let wide = FlightOptions {
        snap: Some(1.0),
        ..options
    };
    let path = model.plan(outside, near_wall, &wide).unwrap();
    assert_eq!(path.status, Status::Found, "{path:?}");
    let end = scene.to_world(*path.waypoints.last().unwrap());
    assert!(end.x >= 3.25 - 1e-4, "{end}");
    assert!(
        (0.65 - 1e-4..=0.65 + 0.2).contains(&path.goal_snap),
        "{}",
        path.goal_snap
    );
    assert_eq!(
        first_collision(&scene, &path.waypoints, bird.half_extents()),
        None
    );
    // With the default snap (the box's 0.5 m) it cannot: sealed.
    let path = model.plan(outside, near_wall, &options).unwrap();
    assert_eq!(
        (path.status, path.reason),
        (Status::GoalBlocked, Some(Reason::Sealed))
    );
    // The centre is 3.25 m from free space outside: no snap reaches it.
    let path = model.plan(outside, centre, &wide).unwrap();
    assert_eq!(path.reason, Some(Reason::Sealed));
}

/// Uniform in `[0, 1)` to four digits, from a xorshift state.
fn unit(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state % 10_000) as f64 / 10_000.0
}

/// A 20 m room with seeded random boxes: leaves of many sizes.
fn cluttered_scene(seed: u64) -> Scene {
    let mut b = SceneBuilder::new("clutter", UpAxis::Y);
    add_room(&mut b, None);
    let mut state = seed;
    let mut unit = move || unit(&mut state);
    for i in 0..25 {
        let centre = DVec3::new(unit() * 18.0 - 9.0, unit() * 6.0, unit() * 18.0 - 9.0);
        let half = DVec3::new(0.2 + unit() * 2.0, 0.2 + unit() * 2.0, 0.2 + unit() * 2.0);
        add_box(&mut b, &format!("box{i}"), centre - half, centre + half);
    }
    b.build().unwrap()
}

#[test]
fn the_free_leaf_graph_gives_the_answers_of_look_ups() {
    let scene = cluttered_scene(0x5eed);
    let bird = eagle(0.7);
    let model = FlightModel::build(&scene, &bird, DEFAULT_REFINE).unwrap();
    assert!(model.graph().is_some(), "a small octree gets its graph");
    let plain = FlightModel::from_parts(
        model.tree().clone(),
        model.components().clone(),
        bird.half_extents(),
        bird.largest_edge(),
    );
    assert!(plain.graph().is_none());
    let mut state = 0x9e37_79b9_u64;
    let mut point = move || {
        let c = [(); 3].map(|()| unit(&mut state));
        DVec3::new(c[0] * 19.0 - 9.5, c[1] * 7.0 + 0.2, c[2] * 19.0 - 9.5)
    };
    let mut found = 0;
    for _ in 0..60 {
        let (a, b) = (point(), point());
        let (start, goal) = (local(&scene, a.to_array()), local(&scene, b.to_array()));
        for (any_angle, heuristic_weight) in [(true, 1.0), (true, 1.1), (false, 1.0)] {
            let options = FlightOptions {
                any_angle,
                heuristic_weight,
                ..FlightOptions::default()
            };
            let with = model.plan(start, goal, &options).unwrap();
            let without = plain.plan(start, goal, &options).unwrap();
            let what = format!("{a} -> {b}, any angle {any_angle}, weight {heuristic_weight}");
            assert_eq!(with.status, without.status, "{what}");
            assert_eq!(with.waypoints, without.waypoints, "{what}");
            assert_eq!(with.length, without.length, "{what}");
            assert_eq!(with.expanded, without.expanded, "{what}");
            assert_eq!(with.tests, without.tests, "{what}");
            found += usize::from(with.status == Status::Found && with.expanded > 0);
        }
    }
    // Most of them search (not only straight segments or blocked ends).
    assert!(found > 60, "{found} searched paths");
}

#[test]
fn a_bad_heuristic_weight_is_refused() {
    let scene = wall_scene();
    let model = FlightModel::build(&scene, &eagle(1.0), DEFAULT_REFINE).unwrap();
    for w in [0.5, f64::NAN, f64::INFINITY, -1.0] {
        let options = FlightOptions {
            heuristic_weight: w,
            ..FlightOptions::default()
        };
        let e = model.plan(Vec3::ZERO, Vec3::ONE, &options).unwrap_err();
        assert!(e.to_string().contains("heuristic weight"), "{e}");
    }
}

/// A 20 m room cut by four walls, each open at alternate ends: a
/// serpentine corridor.
fn serpentine_scene() -> Scene {
    let mut b = SceneBuilder::new("serpentine", UpAxis::Y);
    add_room(&mut b, Some(3.0));
    for (i, x) in [-6.0, -2.0, 2.0, 6.0].into_iter().enumerate() {
        let (z0, z1) = if i % 2 == 0 {
            (-10.0, 7.5)
        } else {
            (-7.5, 10.0)
        };
        add_box(
            &mut b,
            &format!("wall{i}"),
            DVec3::new(x - 0.2, 0.0, z0),
            DVec3::new(x + 0.2, 3.0, z1),
        );
    }
    b.build().unwrap()
}

#[test]
fn landmarks_guide_a_long_flight_round_the_walls() {
    let scene = serpentine_scene();
    let bird = eagle(0.6);
    let plain = FlightModel::build(&scene, &bird, DEFAULT_REFINE).unwrap();
    let mut guided = plain.clone();
    assert!(guided.attach_landmarks(4));
    let (start, goal) = (
        local(&scene, [-8.0, 1.5, -8.0]),
        local(&scene, [8.0, 1.5, -8.0]),
    );
    let options = FlightOptions::default();
    let a = plain.plan(start, goal, &options).unwrap();
    let b = guided.plan(start, goal, &options).unwrap();
    for path in [&a, &b] {
        assert_eq!(path.status, Status::Found);
        assert_eq!(path.waypoints.last(), Some(&goal));
        assert_eq!(
            first_collision(&scene, &path.waypoints, bird.half_extents()),
            None
        );
    }
    // Round all four walls: far longer than the 16 m between the ends.
    let (la, lb) = (a.length.unwrap(), b.length.unwrap());
    assert!(la > 50.0, "{la}");
    assert!(lb < la * 1.05, "{lb} against {la}");
    assert!(
        b.expanded * 2 < a.expanded,
        "{} against {}",
        b.expanded,
        a.expanded
    );
}
