//! Scene edits on munich for a flyer with a 4 m box: a seeded sequence of
//! edits (buildings moved and turned, removed, a block added) applied
//! through a `LivePlanner`; after each, the version's configuration-space
//! octree and free-leaf graph (updated where the edits reach) are those
//! of a planner built from scratch over the edited scene, and so are its
//! answers to seeded random flights (1,000 after the last edit, 100 after
//! the others; `EDIT_QUERIES=N` sets the last count).

use std::sync::Arc;

use glam::{DQuat, DVec3, Vec3};
use octree_core::{LoadOptions, Placement, Scene, SceneBuilder, SceneEdit, UpAxis, load};
use planner::{CacheUse, Character, LivePlanner, PlanOptions, Planner, Role};
use tests::SplitMix64;

fn uniform(rng: &mut SplitMix64) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A random object of `scene` that is part of a building (its name has
/// the `-itu_` material suffix munich's objects carry) and both its
/// objects (marble and metal).
fn building(rng: &mut SplitMix64, scene: &Scene) -> Vec<String> {
    let names: Vec<&str> = scene
        .objects()
        .iter()
        .map(|o| o.name.as_str())
        .filter(|n| n.ends_with("-itu_marble"))
        .collect();
    let marble = names[rng.below(names.len())];
    let stem = marble.trim_end_matches("marble");
    [marble.to_owned(), format!("{stem}metal")]
        .into_iter()
        .filter(|n| scene.object_by_name(n).is_some())
        .collect()
}

/// The next edits: a building moved up to 20 m (sometimes turned), a
/// building removed, or a 20 x 30 x 20 m block added near the centre.
fn next_edits(rng: &mut SplitMix64, scene: &Scene, step: usize) -> Vec<SceneEdit> {
    match step % 3 {
        0 => {
            let shift = DVec3::new(40.0 * uniform(rng) - 20.0, 0.0, 40.0 * uniform(rng) - 20.0);
            let rotation = DQuat::from_rotation_y(uniform(rng) - 0.5);
            building(rng, scene)
                .into_iter()
                .map(|name| SceneEdit::Move {
                    name,
                    placement: Placement {
                        translation: shift,
                        rotation,
                        scale: DVec3::ONE,
                    },
                })
                .collect()
        }
        1 => building(rng, scene)
            .into_iter()
            .map(SceneEdit::Remove)
            .collect(),
        _ => {
            let mut b = SceneBuilder::new("block", UpAxis::Y);
            b.add_box("block", DVec3::ZERO, DVec3::new(20.0, 30.0, 20.0))
                .expect("a box");
            let centre = scene.world_bounds().center();
            vec![SceneEdit::Add {
                scene: Box::new(b.build().expect("the block")),
                name: Some(format!("block-{step}")),
                placement: Placement {
                    translation: DVec3::new(
                        centre.x + 300.0 * uniform(rng) - 150.0,
                        0.0,
                        centre.z + 300.0 * uniform(rng) - 150.0,
                    ),
                    rotation: DQuat::IDENTITY,
                    scale: DVec3::ONE,
                },
            }]
        }
    }
}

/// Seeded flights between points of the scene's box.
fn answers(planner: &Planner, seed: u64, count: usize) -> Vec<(planner::Status, Option<f64>)> {
    let b = planner.scene().world_bounds();
    let mut rng = SplitMix64(seed);
    let mut point = || {
        DVec3::new(
            b.min.x + (b.max.x - b.min.x) * uniform(&mut rng),
            b.min.y + (b.max.y - b.min.y) * uniform(&mut rng),
            b.min.z + (b.max.z - b.min.z) * uniform(&mut rng),
        )
    };
    (0..count)
        .map(|_| {
            let (s, g) = (point(), point());
            let out = planner
                .plan(s, g, &PlanOptions::default())
                .unwrap_or_else(|e| panic!("{s} -> {g}: {e}"));
            (out.status, out.length)
        })
        .collect()
}

/// Edits applied, one batch a step.
const STEPS: usize = 3;

#[test]
fn munich_flyer_updates_are_fresh_builds() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let scene = load(assets.join("cities/munich.glb"), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let flyer = Character::new("fly4", Role::Fly, Vec3::splat(4.0));
    let builder = |scene: Arc<Scene>| Planner::builder(scene, &flyer).threads(2);
    let live = LivePlanner::new(builder(Arc::new(scene))).unwrap_or_else(|e| panic!("{e}"));
    let last: usize = std::env::var("EDIT_QUERIES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let mut rng = SplitMix64(0xED17);
    for step in 0..STEPS {
        let edits = next_edits(&mut rng, live.current().scene(), step);
        let version = live
            .update(&edits)
            .unwrap_or_else(|e| panic!("step {step}: {e}"));
        assert_eq!(
            version.setup.cache,
            CacheUse::Updated,
            "step {step}: {edits:?}"
        );
        let fresh = builder(Arc::clone(version.scene()))
            .build()
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            version.tree() == fresh.tree(),
            "step {step}: the octrees differ"
        );
        let graph = |p: &Planner| p.flight_model().and_then(|m| m.graph().cloned());
        assert!(
            graph(&version) == graph(&fresh),
            "step {step}: the graphs differ"
        );
        assert!(graph(&fresh).is_some(), "munich's 4 m flyer has a graph");
        let count = if step + 1 == STEPS { last } else { 100 };
        let seed = 0xF1 + step as u64;
        let got = answers(&version, seed, count);
        assert_eq!(
            got,
            answers(&fresh, seed, count),
            "step {step}: the answers differ"
        );
        let found = got.iter().filter(|a| a.0 == planner::Status::Found).count();
        assert!(4 * found > count, "step {step}: {found} of {count} found");
        eprintln!(
            "step {step}: {} edits, octree updated in {:.1} ms ({} buckets) against {:.1} ms",
            edits.len(),
            version.setup.build_ms,
            version.setup.updated_buckets.unwrap_or(0),
            fresh.setup.build_ms
        );
    }
}
