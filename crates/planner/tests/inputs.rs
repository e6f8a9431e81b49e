//! The inputs a user may throw at the library (issue: reliability), each
//! with the answer the project gives: a result or a typed error, never a
//! panic. Also: paths are identical with 1 and 2 threads and across runs
//! (on a scene above the parallel thresholds: `parallel.rs`).

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::{
    BuildLimits, LinearOctree, OccupancyParams, Scene, SceneBuilder, SceneError, TriangleParams,
    UpAxis,
};
use planner::collide::first_collision;
use planner::flight::{FlightError, FlightModel, FlightOptions};
use planner::{Character, Role};
use planner::{PlanOptions, Planner};
use planner::{Reason, Status};

/// Adds an axis-aligned box as its own object.
fn add_box(b: &mut SceneBuilder, name: &str, min: DVec3, max: DVec3) {
    b.add_box(name, min, max).unwrap();
}

/// A floor of `side` with a post in the middle, offset by `at`.
fn floor_and_post(at: DVec3, side: f64) -> Scene {
    let mut b = SceneBuilder::new("floor", UpAxis::Y);
    add_box(
        &mut b,
        "floor",
        at + DVec3::new(0.0, -0.05, 0.0) * side,
        at + DVec3::new(1.0, 0.0, 1.0) * side,
    );
    add_box(
        &mut b,
        "post",
        at + DVec3::new(0.45, 0.0, 0.45) * side,
        at + DVec3::new(0.55, 0.6, 0.55) * side,
    );
    b.build().unwrap()
}

fn fly(scene: &Scene, size: f32, from: DVec3, to: DVec3) -> planner::Answer {
    let character = Character::new("c", Role::Fly, Vec3::splat(size));
    let model = FlightModel::build(scene, &character, 2).unwrap();
    let path = model
        .plan(
            scene.to_local(from),
            scene.to_local(to),
            &FlightOptions::default(),
        )
        .unwrap();
    if matches!(path.status, Status::Found | Status::Partial) {
        assert_eq!(
            first_collision(scene, &path.waypoints, character.half_extents()),
            None
        );
    }
    path
}

#[test]
fn empty_and_all_degenerate_scenes_are_errors() {
    let b = SceneBuilder::new("empty.obj", UpAxis::Y);
    let e = b.build().unwrap_err();
    assert!(matches!(e, SceneError::Empty { .. }), "{e}");
    let mut b = SceneBuilder::new("flat.obj", UpAxis::Y);
    let o = b.add_object("flat");
    let base = b
        .add_vertices([DVec3::ZERO, DVec3::X, DVec3::X * 2.0, DVec3::NAN, DVec3::Y])
        .unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base, base + 4]);
    b.add_triangle(o, [base, base + 3, base + 4]);
    let e = b.build().unwrap_err().to_string();
    assert!(
        e.contains("flat.obj") && e.contains("2 of zero area") && e.contains("1 with non-finite"),
        "{e}"
    );
}

#[test]
fn one_triangle_builds_and_flies() {
    let mut b = SceneBuilder::new("one", UpAxis::Y);
    let o = b.add_object("t");
    let base = b
        .add_vertices([
            DVec3::ZERO,
            DVec3::new(10.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 10.0),
        ])
        .unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    let scene = b.build().unwrap();
    LinearOctree::build_triangles(&scene, &TriangleParams::default())
        .unwrap()
        .validate()
        .unwrap();
    LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.5))
        .unwrap()
        .validate()
        .unwrap();
    // A flat scene: the root cube still has room above the triangle.
    let path = fly(
        &scene,
        0.5,
        DVec3::new(1.0, 2.0, 1.0),
        DVec3::new(5.0, 2.0, 3.0),
    );
    assert_eq!(path.status, Status::Found);
    assert!((path.length.unwrap() - (16.0f64 + 4.0).sqrt()).abs() < 1e-3);
}

#[test]
fn far_from_the_origin_and_tiny_scenes_keep_their_precision() {
    // Near 1e7 m: the local frame keeps centimetres.
    let at = DVec3::new(1e7, 3.0, -1e7);
    let scene = floor_and_post(at, 10.0);
    let from = at + DVec3::new(2.0, 3.0, 5.0);
    let to = at + DVec3::new(8.0, 3.0, 5.0);
    let path = fly(&scene, 0.5, from, to);
    assert_eq!(path.status, Status::Found);
    let start = scene.to_world(path.waypoints[0]);
    assert!(start.distance(from) < 1e-3, "{start} vs {from}");
    // Round the post (0.5 + 0.5 m wide with the box): just over 6 m.
    assert!(path.length.unwrap() > 6.0 && path.length.unwrap() < 6.5);
    // A scene 1e-4 m across with a character of 1e-5 m: the same path as
    // the scene 1e5 times larger with a 1 m character, scaled.
    let tiny = floor_and_post(DVec3::ZERO, 1e-4);
    let small = fly(
        &tiny,
        1e-5,
        DVec3::new(2e-5, 3e-5, 5e-5),
        DVec3::new(8e-5, 3e-5, 5e-5),
    );
    assert_eq!(small.status, Status::Found, "{small:?}");
    let large = floor_and_post(DVec3::ZERO, 10.0);
    let big = fly(
        &large,
        1.0,
        DVec3::new(2.0, 3.0, 5.0),
        DVec3::new(8.0, 3.0, 5.0),
    );
    let (a, b) = (small.length.unwrap() * 1e5, big.length.unwrap());
    assert!((a - b).abs() < 1e-3 * b, "{a} vs {b}");
}

#[test]
fn duplicate_and_coplanar_triangles_are_fine() {
    let mut b = SceneBuilder::new("dup", UpAxis::Y);
    for i in 0..12 {
        // The same floor twelve times, and overlapping coplanar slabs.
        add_box(
            &mut b,
            &format!("floor-{i}"),
            DVec3::new(0.0, -0.1, 0.0),
            DVec3::new(10.0, 0.0, 10.0),
        );
        let s = f64::from(i) * 0.5;
        add_box(
            &mut b,
            &format!("slab-{i}"),
            DVec3::new(s, 0.0, s),
            DVec3::new(s + 3.0, 0.0 + 1e-3, s + 3.0),
        );
    }
    let scene = b.build().unwrap();
    let tree = LinearOctree::build_triangles(&scene, &TriangleParams::default()).unwrap();
    tree.validate().unwrap();
    let contacts = octree_core::object_contacts(&scene, &tree, scene.eps());
    assert!(!contacts.is_empty());
    let path = fly(
        &scene,
        0.5,
        DVec3::new(1.0, 3.0, 9.0),
        DVec3::new(9.0, 3.0, 1.0),
    );
    assert_eq!(path.status, Status::Found);
}

#[test]
fn bad_starts_goals_and_characters_get_answers_or_errors() {
    let scene = floor_and_post(DVec3::ZERO, 10.0);
    let c = Character::new("c", Role::Fly, Vec3::splat(0.5));
    let model = FlightModel::build(&scene, &c, 2).unwrap();
    let o = FlightOptions::default();
    let local = |p: DVec3| scene.to_local(p);
    // NaN: an error naming the point.
    let e = model.plan(Vec3::NAN, local(DVec3::ONE), &o).unwrap_err();
    assert!(
        matches!(e, FlightError::NotFinite { what: "start", .. }),
        "{e}"
    );
    let e = model
        .plan(local(DVec3::ONE), Vec3::new(0.0, f32::INFINITY, 0.0), &o)
        .unwrap_err();
    assert!(
        matches!(e, FlightError::NotFinite { what: "goal", .. }),
        "{e}"
    );
    // Outside the scene's cube.
    let p = model
        .plan(
            local(DVec3::new(-100.0, 1.0, 1.0)),
            local(DVec3::new(5.0, 3.0, 5.0)),
            &o,
        )
        .unwrap();
    assert_eq!(
        (p.status, p.reason),
        (Status::StartBlocked, Some(Reason::OutsideScene))
    );
    // Inside the post's wall band beyond the snap distance.
    let tight = FlightOptions {
        snap: Some(0.01),
        ..o
    };
    let p = model
        .plan(
            local(DVec3::new(2.0, 3.0, 5.0)),
            local(DVec3::new(5.0, 3.0, 4.5)),
            &tight,
        )
        .unwrap();
    assert_eq!(
        (p.status, p.reason),
        (Status::GoalBlocked, Some(Reason::InsideGeometry))
    );
    // Character larger than the scene: every leaf is blocked for it.
    let giant = Character::new("giant", Role::Fly, Vec3::splat(50.0));
    let model = FlightModel::build(&scene, &giant, 2).unwrap();
    let p = model
        .plan(
            local(DVec3::new(2.0, 3.0, 5.0)),
            local(DVec3::new(8.0, 3.0, 5.0)),
            &o,
        )
        .unwrap();
    assert!(
        matches!(p.status, Status::StartBlocked | Status::GoalBlocked),
        "{p:?}"
    );
    assert!(p.waypoints.is_empty() && p.length.is_none());
    // Zero, negative and non-finite sizes: typed errors.
    for size in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let bad = Character::new("bad", Role::Fly, Vec3::new(1.0, size, 1.0));
        let e = FlightModel::build(&scene, &bad, 2).unwrap_err().to_string();
        assert!(e.contains("must be"), "{size}: {e}");
    }
}

#[test]
fn an_unreachable_goal_is_partial_or_unreachable() {
    // A sealed room (a hollow box with walls thicker than the cells) and a
    // goal inside it.
    let mut b = SceneBuilder::new("room", UpAxis::Y);
    add_box(
        &mut b,
        "floor",
        DVec3::new(-10.0, -0.5, -10.0),
        DVec3::new(20.0, 0.0, 20.0),
    );
    for (name, lo, hi) in [
        ("w1", DVec3::new(0.0, 0.0, 0.0), DVec3::new(6.0, 6.0, 0.5)),
        ("w2", DVec3::new(0.0, 0.0, 5.5), DVec3::new(6.0, 6.0, 6.0)),
        ("w3", DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.5, 6.0, 6.0)),
        ("w4", DVec3::new(5.5, 0.0, 0.0), DVec3::new(6.0, 6.0, 6.0)),
        ("roof", DVec3::new(0.0, 5.5, 0.0), DVec3::new(6.0, 6.0, 6.0)),
    ] {
        add_box(&mut b, name, lo, hi);
    }
    let scene = b.build().unwrap();
    let c = Character::new("c", Role::Fly, Vec3::splat(0.5));
    let model = FlightModel::build(&scene, &c, 2).unwrap();
    let (s, g) = (
        scene.to_local(DVec3::new(-5.0, 2.0, -5.0)),
        scene.to_local(DVec3::new(3.0, 2.0, 3.0)),
    );
    // Across faces (the default), the room's inside is a sealed component
    // of the free leaves: the goal is blocked at once, with or without
    // partial paths.
    for partial in [false, true] {
        let options = FlightOptions {
            partial,
            ..FlightOptions::default()
        };
        let p = model.plan(s, g, &options).unwrap();
        assert_eq!(
            (p.status, p.reason),
            (Status::GoalBlocked, Some(Reason::Sealed))
        );
        assert_eq!(p.expanded, 0);
        assert!(p.length.is_none());
    }
    // Across edges and corners too, components do not decide: the search
    // runs out of leaves.
    let all = FlightOptions {
        adjacency: octree_core::octree::Adjacency::All,
        ..FlightOptions::default()
    };
    let p = model
        .plan(
            s,
            g,
            &FlightOptions {
                partial: false,
                ..all
            },
        )
        .unwrap();
    assert_eq!(p.status, Status::Unreachable);
    assert!(p.length.is_none());
    let p = model.plan(s, g, &all).unwrap();
    assert_eq!(p.status, Status::Partial);
    let end = scene.to_world(*p.waypoints.last().unwrap());
    // The nearest reachable point is outside the room, next to it.
    assert!(end.distance(DVec3::new(3.0, 2.0, 3.0)) > 2.5, "{end}");
    assert_eq!(
        first_collision(&scene, &p.waypoints, c.half_extents()),
        None
    );
    // A budget that runs out.
    let p = model
        .plan(
            s,
            g,
            &FlightOptions {
                node_budget: 5,
                ..all
            },
        )
        .unwrap();
    assert_eq!(p.status, Status::BudgetExhausted);
}

#[test]
fn paths_are_identical_with_one_and_two_threads_and_across_runs() {
    let scene = Arc::new(floor_and_post(DVec3::new(3.0, 0.0, -2.0), 20.0));
    let c = Character::new("c", Role::Fly, Vec3::new(0.8, 0.4, 0.8));
    let pools = [1, 2].map(|n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    });
    let planners: Vec<Planner> = pools
        .iter()
        .map(|pool| {
            Planner::new(
                Arc::clone(&scene),
                UpAxis::Y,
                &c,
                2,
                None,
                pool,
                &BuildLimits::default(),
            )
            .unwrap()
        })
        .collect();
    assert_eq!(planners[0].tree(), planners[1].tree());
    let mut state = 5u64;
    let mut r = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let b = scene.world_bounds();
    for _ in 0..30 {
        let mut point =
            || b.min + (b.max - b.min + DVec3::new(0.0, 8.0, 0.0)) * DVec3::new(r(), r(), r());
        let (s, g) = (point(), point());
        let runs: Vec<_> = [0, 1, 0]
            .iter()
            .map(|&i| {
                let mut out = planners[i].plan(s, g, &PlanOptions::default()).unwrap();
                out.plan_ms = 0.0;
                out.validate_ms = 0.0;
                out
            })
            .collect();
        assert_eq!(runs[0], runs[1]);
        assert_eq!(runs[0], runs[2]);
    }
}

#[test]
fn a_tiny_character_in_a_big_scene_meets_the_memory_budget() {
    // Found by fuzzing the flight API: a 1 mm character in a 10 m scene is
    // a legal request whose build takes long; under a budget it is refused
    // at once with the estimate.
    let scene = floor_and_post(DVec3::ZERO, 10.0);
    let c = Character::new("mite", Role::Fly, Vec3::new(0.000_93, 1e-19, 2e-43));
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let e = FlightModel::build_limited(&scene, &c, 0, &limits)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("needs about") && e.contains("memory budget of 67108864 bytes"),
        "{e}"
    );
}

#[test]
fn a_flyers_forbidden_list_is_ignored_with_a_warning() {
    let scene = Arc::new(floor_and_post(DVec3::ZERO, 10.0));
    let mut c = Character::new("kite", Role::Fly, Vec3::splat(0.5));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let plain = Planner::new(
        Arc::clone(&scene),
        UpAxis::Y,
        &c,
        0,
        None,
        &pool,
        &BuildLimits::default(),
    )
    .unwrap();
    assert!(
        plain.setup.warnings.is_empty(),
        "{:?}",
        plain.setup.warnings
    );
    c.forbidden = vec!["post".to_owned(), "floor*".to_owned()];
    let p = Planner::new(
        Arc::clone(&scene),
        UpAxis::Y,
        &c,
        0,
        None,
        &pool,
        &BuildLimits::default(),
    )
    .unwrap();
    assert_eq!(p.setup.warnings.len(), 1, "{:?}", p.setup.warnings);
    assert!(
        p.setup.warnings[0].contains("kite") && p.setup.warnings[0].contains("2 patterns"),
        "{:?}",
        p.setup.warnings
    );
    assert_eq!(p.tree(), plain.tree());
}
