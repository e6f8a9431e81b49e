//! Seeded random flight queries on shared scenes; every returned path is
//! validated by sweeping the character's box against the triangles (an
//! `obvhs` BVH finds the candidates, no octree involved; every 10th path is
//! also checked against every triangle), and every blocked end is
//! confirmed against the triangles: an end `inside_geometry` has its box
//! meeting a triangle, and an end `sealed` is boxed in (the box swept from
//! it along each of the six axes out of the scene meets a triangle).
//! `scripts/test.sh` runs 200 queries a scene optimised (the `ci`
//! profile), `scripts/full-tests.sh` 1,000; an unoptimised build runs 10
//! with a smaller node budget and checks no shares. `FLIGHT_QUERIES=N`
//! sets the count.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::octree::Adjacency;
use octree_core::{LoadOptions, Scene, load};
use planner::collide::{TriangleBvh, first_collision};
use planner::flight::{FlightModel, FlightOptions};
use planner::{Character, Role};
use planner::{Reason, Status};
use tests::SplitMix64;

fn uniform(rng: &mut SplitMix64) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// What a run must find, as shares of its queries (optimised builds).
struct Expect {
    /// The least share found (the README's 1,000-query figures, less a
    /// margin for the smaller seeded samples).
    found: f64,
    /// The most share partial.
    partial: f64,
}

/// Confirms a blocked end against the triangles, without the octree.
fn confirm_blocked(bvh: &TriangleBvh, scene: &Scene, half: Vec3, end: Vec3, reason: Reason) {
    match reason {
        Reason::InsideGeometry => {
            assert!(
                bvh.sweep_hits(end, end, half),
                "{end}: {reason:?} but its box is free"
            );
        }
        Reason::Sealed => {
            let b = scene.bounds();
            let far = b.diagonal() + half.max_element() * 4.0;
            for axis in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
                assert!(
                    bvh.sweep_hits(end, end + axis * far, half),
                    "{end}: sealed, but the box leaves the scene along {axis} untouched"
                );
            }
        }
        _ => panic!("{end}: a flyer blocked for {reason:?}"),
    }
}

fn run(file: &str, size: f32, refine: u8, queries: usize, adjacency: Adjacency, expect: &Expect) {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let scene: Arc<Scene> = Arc::new(
        load(assets.join(file), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}")),
    );
    let character = Character::new("flier", Role::Fly, Vec3::splat(size));
    let clock = std::time::Instant::now();
    let model = FlightModel::build(&scene, &character, refine).unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{file}: built in {:.0} ms, {} gray leaves",
        clock.elapsed().as_secs_f64() * 1e3,
        model.tree().gray_count()
    );
    let bvh = TriangleBvh::new(&scene);
    let b = scene.world_bounds();
    let mut rng = SplitMix64(0x5EED ^ queries as u64);
    let mut counts = std::collections::BTreeMap::new();
    let mut validated = 0;
    for q in 0..queries {
        let mut point = || {
            let t = DVec3::new(uniform(&mut rng), uniform(&mut rng), uniform(&mut rng));
            scene.to_local(b.min + (b.max - b.min) * t)
        };
        let (start, goal) = (point(), point());
        let options = FlightOptions {
            node_budget: if cfg!(optimized) { 1_000_000 } else { 20_000 },
            adjacency,
            ..FlightOptions::default()
        };
        let path = model
            .plan(start, goal, &options)
            .unwrap_or_else(|e| panic!("query {q}: {e}"));
        *counts.entry(path.status.as_str()).or_insert(0) += 1;
        if std::env::var_os("FLIGHT_VERBOSE").is_some() {
            eprintln!(
                "{q}: {} {:.1} ms, {} expanded, {} los",
                path.status.as_str(),
                path.plan_ms,
                path.expanded,
                path.tests
            );
        }
        if matches!(path.status, Status::Found | Status::Partial) {
            assert!(!path.waypoints.is_empty(), "query {q}");
            let hit = bvh.first_collision(&path.waypoints, character.half_extents());
            assert_eq!(hit, None, "{file} query {q} {start} -> {goal}: {path:?}");
            if validated % 10 == 0 {
                let brute = first_collision(&scene, &path.waypoints, character.half_extents());
                assert_eq!(brute, None, "{file} query {q}: the BVH missed {brute:?}");
            }
            assert!((path.waypoints[0].distance(start) - path.start_snap).abs() < 1e-3);
            if path.status == Status::Found {
                let end = path.waypoints[path.waypoints.len() - 1];
                assert!(end.distance(goal) <= path.goal_snap + 1e-3);
            }
            validated += 1;
        }
        let half = character.half_extents();
        match (path.status, path.reason) {
            (Status::StartBlocked, Some(r)) => confirm_blocked(&bvh, &scene, half, start, r),
            (Status::GoalBlocked, Some(r)) => confirm_blocked(&bvh, &scene, half, goal, r),
            (Status::StartBlocked | Status::GoalBlocked, None) => panic!("query {q}: no reason"),
            _ => {}
        }
    }
    eprintln!("{file}: {counts:?}, {validated} paths validated");
    if cfg!(optimized) {
        let share = |s: &str| f64::from(counts.get(s).copied().unwrap_or(0)) / queries as f64;
        assert!(share("found") >= expect.found, "{file}: {counts:?}");
        assert!(share("partial") <= expect.partial, "{file}: {counts:?}");
        // A million leaves suffice for every query of these scenes, and
        // the ends are in one open component whenever both are free.
        assert_eq!(share("budget_exhausted"), 0.0, "{file}: {counts:?}");
        assert_eq!(share("unreachable"), 0.0, "{file}: {counts:?}");
    }
}

fn queries() -> usize {
    std::env::var("FLIGHT_QUERIES")
        .ok()
        .and_then(|q| q.parse().ok())
        .unwrap_or(if cfg!(optimized) { 200 } else { 10 })
}

#[test]
fn dungeon_random_flights_are_collision_free() {
    // README: 993 of 1,000 found, none partial.
    let expect = Expect {
        found: 0.97,
        partial: 0.01,
    };
    run(
        "recast/dungeon.obj",
        1.0,
        2,
        queries(),
        Adjacency::Face,
        &expect,
    );
}

#[test]
fn dungeon_flights_across_edges_and_corners_are_collision_free() {
    // README: 198 of 200 found, one partial.
    let expect = Expect {
        found: 0.95,
        partial: 0.03,
    };
    run(
        "recast/dungeon.obj",
        1.0,
        2,
        queries() / 5,
        Adjacency::All,
        &expect,
    );
}

#[test]
fn munich_random_flights_are_collision_free() {
    // README: 892 of 1,000 found, none partial, the rest blocked (inside
    // or sealed in buildings).
    let expect = Expect {
        found: 0.85,
        partial: 0.01,
    };
    run(
        "cities/munich.glb",
        4.0,
        1,
        queries(),
        Adjacency::Face,
        &expect,
    );
}
