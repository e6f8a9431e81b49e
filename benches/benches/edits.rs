//! Scene edits on munich for a flyer with a 4 m box, one thread: the
//! configuration-space octree updated where an edit reaches against the
//! octree built afresh, and a `LivePlanner`'s next version against a
//! planner built afresh.
//!
//! * `edits/munich-fly4/octree/build`: the octree of the edited scene
//!   (the building moved), from scratch.
//! * `edits/munich-fly4/octree/update/{move,remove,add}`: the same
//!   octree from the loaded scene's, after one building (its two
//!   objects) moved 10 m, was removed, or a 20 x 30 x 20 m block was
//!   added in a square.
//! * `edits/munich-fly4/planner/{build,update}`: the whole flyer (octree,
//!   components, free-leaf graph, landmarks, BVH) of the moved building's
//!   scene from scratch, and as the live planner's next version
//!   (`LivePlanner::prepare`).
//! * `edits/munich-fly4/planner-no-landmarks/{build,update}`: the same
//!   without landmarks (`PlannerBuilder::landmarks(0)`), which every
//!   version computes afresh.
#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented items"
)]

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DQuat, DVec3, Vec3};
use octree_core::{LinearOctree, Placement, Scene, SceneBuilder, SceneEdit, UpAxis};
use planner::octree_build::BuildRequest;
use planner::{Character, LivePlanner, Planner, Role};

/// The building moved, removed and added to.
const BUILDING: [&str; 2] = [
    "mesh-Altes_Rathaus-itu_marble",
    "mesh-Altes_Rathaus-itu_metal",
];

fn shift(dx: f64) -> Placement {
    Placement {
        translation: DVec3::new(dx, 0.0, 0.0),
        rotation: DQuat::IDENTITY,
        scale: DVec3::ONE,
    }
}

fn moved() -> Vec<SceneEdit> {
    BUILDING
        .map(|name| SceneEdit::Move {
            name: name.into(),
            placement: shift(10.0),
        })
        .to_vec()
}

fn removed() -> Vec<SceneEdit> {
    BUILDING.map(|name| SceneEdit::Remove(name.into())).to_vec()
}

/// A 20 x 30 x 20 m block on the ground, 100 m east of the bounds'
/// centre.
fn added(scene: &Scene) -> Vec<SceneEdit> {
    let mut b = SceneBuilder::new("block", UpAxis::Y);
    b.add_box("block", DVec3::ZERO, DVec3::new(20.0, 30.0, 20.0))
        .expect("a box");
    let centre = scene.world_bounds().center();
    vec![SceneEdit::Add {
        scene: Box::new(b.build().expect("the block")),
        name: Some("new-block".into()),
        placement: shift(centre.x + 100.0),
    }]
}

fn edits(c: &mut Criterion) {
    let Some(scene) = benches::scene("cities/munich.glb") else {
        return;
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    let flyer = Character::new("fly4", Role::Fly, Vec3::splat(4.0));
    let params = BuildRequest::flight_params(flyer.size, planner::flight::DEFAULT_REFINE);
    let base = pool.install(|| LinearOctree::build_occupancy(&scene, &params).expect("builds"));
    let mut group = c.benchmark_group("edits/munich-fly4");
    group.sample_size(10);
    let move_scene = scene.edited(&moved()).expect("moved");
    group.bench_function("octree/build", |b| {
        b.iter(|| pool.install(|| LinearOctree::build_occupancy(&move_scene, &params)));
    });
    let limits = octree_core::BuildLimits::default();
    for (name, edits) in [
        ("move", moved()),
        ("remove", removed()),
        ("add", added(&scene)),
    ] {
        let edited = scene.edited(&edits).expect("edits apply");
        group.bench_function(format!("octree/update/{name}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    let (tree, update) = base
                        .update_occupancy((&scene, &edited), &params, &limits)
                        .expect("updates");
                    assert!(update.is_some(), "{name}: the update fell back to a build");
                    tree
                })
            });
        });
    }
    let move_scene = Arc::new(move_scene);
    group.bench_function("planner/build", |b| {
        b.iter(|| {
            Planner::builder(Arc::clone(&move_scene), &flyer)
                .threads(1)
                .build()
                .expect("builds")
        });
    });
    let live =
        LivePlanner::new(Planner::builder(Arc::clone(&scene), &flyer).threads(1)).expect("builds");
    group.bench_function("planner/update", |b| {
        b.iter(|| live.prepare(&moved()).expect("updates"));
    });
    // Without landmarks, which are computed afresh for every version.
    group.bench_function("planner-no-landmarks/build", |b| {
        b.iter(|| {
            Planner::builder(Arc::clone(&move_scene), &flyer)
                .threads(1)
                .landmarks(0)
                .build()
                .expect("builds")
        });
    });
    let live = LivePlanner::new(
        Planner::builder(Arc::clone(&scene), &flyer)
            .threads(1)
            .landmarks(0),
    )
    .expect("builds");
    group.bench_function("planner-no-landmarks/update", |b| {
        b.iter(|| live.prepare(&moved()).expect("updates"));
    });
    group.finish();
}

criterion_group!(benches, edits);
criterion_main!(benches);
