//! Seeded random flight queries on shared scenes; every returned path is
//! validated by sweeping the character's box against the triangles (an
//! `obvhs` BVH finds the candidates, no octree involved; every 10th path is
//! also checked against every triangle). `scripts/test.sh` runs 200
//! queries a scene optimised (the `ci` profile), `scripts/full-tests.sh`
//! 1,000; an unoptimised build runs 10 with a smaller node
//! budget. `FLIGHT_QUERIES=N` sets the count.

use glam::{DVec3, Vec3};
use octree_core::octree::Adjacency;
use octree_core::{LoadOptions, Scene, load};
use planner::character::{Character, Role};
use planner::flight::{FlightModel, FlightOptions, Status};
use planner::validate::{TriangleBvh, first_collision};
use tests::SplitMix64;

fn uniform(rng: &mut SplitMix64) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn run(file: &str, size: f32, refine: u8, queries: usize, adjacency: Adjacency) {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let scene: Scene =
        load(assets.join(file), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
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
                path.los_tests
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
    }
    eprintln!("{file}: {counts:?}, {validated} paths validated");
    assert!(
        counts.get("found").copied().unwrap_or(0) >= queries / 4,
        "{counts:?}"
    );
}

fn queries() -> usize {
    std::env::var("FLIGHT_QUERIES")
        .ok()
        .and_then(|q| q.parse().ok())
        .unwrap_or(if cfg!(optimized) { 200 } else { 10 })
}

#[test]
fn dungeon_random_flights_are_collision_free() {
    run("recast/dungeon.obj", 1.0, 2, queries(), Adjacency::Face);
}

#[test]
fn dungeon_flights_across_edges_and_corners_are_collision_free() {
    run("recast/dungeon.obj", 1.0, 2, queries() / 5, Adjacency::All);
}

#[test]
fn munich_random_flights_are_collision_free() {
    run("cities/munich.glb", 4.0, 1, queries(), Adjacency::Face);
}
