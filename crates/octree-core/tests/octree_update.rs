//! Local updates of the configuration-space octree
//! (`LinearOctree::update_occupancy`): after every step of seeded random
//! edit sequences (objects moved, turned, removed and added) on a yard of
//! boxes and loose triangles, the updated octree is the octree built from
//! scratch over the edited scene, on one thread and on two, and so is the
//! free-leaf graph updated with it; an edit that moves the scene's bounds
//! is built afresh.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::{DQuat, DVec3, Vec3};
use octree_core::octree::FreeGraph;
use octree_core::{
    BuildLimits, LinearOctree, Marking, OccupancyParams, Placement, Resolution, Scene,
    SceneBuilder, SceneEdit, UpAxis,
};

mod common;
use common::Rng;

/// A 40 m floor with a 10 m pole in one corner (the bounds never change
/// while the pole stays), `boxes` crates and an object of loose triangles.
fn yard(rng: &mut Rng, boxes: usize) -> Scene {
    let mut b = SceneBuilder::new("yard", UpAxis::Y);
    b.add_box(
        "floor",
        DVec3::new(-20.0, -0.2, -20.0),
        DVec3::new(20.0, 0.0, 20.0),
    )
    .unwrap();
    b.add_box(
        "pole",
        DVec3::new(19.0, 0.0, 19.0),
        DVec3::new(20.0, 10.0, 20.0),
    )
    .unwrap();
    for i in 0..boxes {
        let at = DVec3::new(30.0 * rng.f() - 15.0, 0.0, 30.0 * rng.f() - 15.0);
        let size = DVec3::new(0.3, 0.3, 0.3) + 2.0 * rng.v();
        b.add_box(&format!("crate{i}"), at, at + size).unwrap();
    }
    let loose = b.add_object("loose");
    for _ in 0..40 {
        let c = DVec3::new(30.0 * rng.f() - 15.0, 4.0 * rng.f(), 30.0 * rng.f() - 15.0);
        let v = b
            .add_vertices([c, c + 1.5 * rng.v(), c + 1.5 * rng.v()])
            .unwrap();
        b.add_triangle(loose, [v, v + 1, v + 2]);
    }
    b.build().unwrap()
}

/// One random edit of `scene`: a crate or the loose triangles moved
/// (shifted, sometimes turned), a crate removed, or a crate added; every
/// place stays over the floor and under the pole's top.
fn random_edit(rng: &mut Rng, scene: &Scene, added: &mut usize) -> SceneEdit {
    let movable: Vec<&str> = scene
        .objects()
        .iter()
        .map(|o| o.name.as_str())
        .filter(|n| *n != "floor" && *n != "pole")
        .collect();
    let pick = movable[(rng.f() * movable.len() as f64) as usize % movable.len()].to_owned();
    let choice = rng.f();
    if choice < 0.6 || movable.len() < 3 && choice < 0.8 {
        let id = scene.object_by_name(&pick).unwrap();
        let bounds = scene.objects()[id.index()].bounds.unwrap();
        let centre = scene.to_world(bounds.center());
        // A target centre over the floor, then the shift to it; the loose
        // triangles spread over the yard and only shift a little.
        let target = if pick == "loose" {
            centre + DVec3::new(2.0 * rng.f() - 1.0, 0.0, 2.0 * rng.f() - 1.0)
        } else {
            DVec3::new(30.0 * rng.f() - 15.0, centre.y, 30.0 * rng.f() - 15.0)
        };
        let rotation = if rng.f() < 0.4 && pick != "loose" {
            DQuat::from_rotation_y(std::f64::consts::TAU * rng.f())
        } else {
            DQuat::IDENTITY
        };
        SceneEdit::Move {
            name: pick,
            placement: Placement {
                translation: target - centre,
                rotation,
                scale: DVec3::ONE,
            },
        }
    } else if choice < 0.8 {
        SceneEdit::Remove(pick)
    } else {
        let mut b = SceneBuilder::new("crate", UpAxis::Y);
        b.add_box("box", DVec3::ZERO, DVec3::new(1.0, 1.5, 0.7))
            .unwrap();
        *added += 1;
        SceneEdit::Add {
            scene: Box::new(b.build().unwrap()),
            name: Some(format!("added{added}")),
            placement: Placement {
                translation: DVec3::new(30.0 * rng.f() - 15.0, 0.0, 30.0 * rng.f() - 15.0),
                rotation: DQuat::from_rotation_y(rng.f()),
                scale: DVec3::ONE,
            },
        }
    }
}

/// A flyer's configuration-space octree: 0.1 m cells (512 a side, 512
/// buckets), grown by a 0.6 x 1 x 0.6 m box's half extents.
fn params() -> OccupancyParams {
    OccupancyParams {
        inflate: Vec3::new(0.3, 0.5, 0.3),
        ..OccupancyParams::cell(0.1)
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn updated_octrees_are_the_octrees_built_from_scratch() {
    let limits = BuildLimits::default();
    let (one, two) = (pool(1), pool(2));
    let mut local = 0;
    for seed in 1..=3u64 {
        let mut rng = Rng(seed);
        let mut scene = yard(&mut rng, 10);
        let mut tree = LinearOctree::build_occupancy(&scene, &params()).unwrap();
        let mut graph = FreeGraph::build(&tree, &limits).unwrap();
        let mut added = 0;
        for step in 0..8 {
            let edits: Vec<SceneEdit> = (0..=(rng.f() * 2.0) as usize)
                .map(|_| random_edit(&mut rng, &scene, &mut added))
                .collect();
            let Ok(edited) = scene.edited(&edits) else {
                // Two edits of one object, the first a removal.
                continue;
            };
            let full = LinearOctree::build_occupancy(&edited, &params()).unwrap();
            let (on_one, update) = one.install(|| {
                tree.update_occupancy((&scene, &edited), &params(), &limits)
                    .unwrap()
            });
            let (on_two, again) = two.install(|| {
                tree.update_occupancy((&scene, &edited), &params(), &limits)
                    .unwrap()
            });
            assert!(on_one == full, "seed {seed} step {step}: {edits:?}");
            assert!(on_two == full, "seed {seed} step {step}, two threads");
            assert_eq!(update, again);
            let update = update.unwrap_or_else(|| panic!("seed {seed} step {step}: rebuilt"));
            assert!(
                !update.buckets.is_empty() && update.triangles > 0,
                "{update:?}"
            );
            local += usize::from(update.buckets.len() < 512);
            // The free-leaf graph follows: the graph built afresh.
            let updated = graph
                .update((&tree, &on_one), &update.buckets, &limits)
                .unwrap();
            let fresh = FreeGraph::build(&full, &limits).unwrap();
            assert!(
                updated == fresh,
                "seed {seed} step {step}: the graph differs"
            );
            (scene, tree, graph) = (edited, on_one, updated);
        }
    }
    // Most edits touch a few of the 512 buckets.
    assert!(local > 12, "{local} of 24 updates local");
}

#[test]
fn an_edit_that_moves_the_bounds_is_built_afresh() {
    let mut rng = Rng(7);
    let scene = yard(&mut rng, 4);
    let tree = LinearOctree::build_occupancy(&scene, &params()).unwrap();
    let limits = BuildLimits::default();
    let small = scene.edited(&[SceneEdit::Remove("pole".into())]).unwrap();
    let (updated, update) = tree
        .update_occupancy((&scene, &small), &params(), &limits)
        .unwrap();
    assert_eq!(update, None);
    assert!(updated == LinearOctree::build_occupancy(&small, &params()).unwrap());
    // The same scene: nothing to voxelise again.
    let (same, update) = tree
        .update_occupancy((&scene, &scene), &params(), &limits)
        .unwrap();
    assert!(same == tree);
    assert_eq!(update.map(|u| u.buckets.len()), Some(0));
    // The paper's sampling is built afresh.
    let sampled = OccupancyParams {
        marking: Marking::PaperSamples { spacing: None },
        resolution: Resolution::AgentSize(1.0),
        ..params()
    };
    let tree = LinearOctree::build_occupancy(&scene, &sampled).unwrap();
    let moved = scene.edited(&[SceneEdit::Remove("crate0".into())]).unwrap();
    let (updated, update) = tree
        .update_occupancy((&scene, &moved), &sampled, &limits)
        .unwrap();
    assert_eq!(update, None);
    assert!(updated == LinearOctree::build_occupancy(&moved, &sampled).unwrap());
}

#[test]
fn an_update_keeps_to_the_memory_budget_and_stops_when_cancelled() {
    let mut rng = Rng(11);
    let scene = yard(&mut rng, 4);
    let tree = LinearOctree::build_occupancy(&scene, &params()).unwrap();
    let moved = scene.edited(&[SceneEdit::Remove("crate0".into())]).unwrap();
    let tight = BuildLimits {
        memory_budget: 1 << 10,
        cancel: None,
    };
    let over = tree.update_occupancy((&scene, &moved), &params(), &tight);
    assert!(
        matches!(over, Err(octree_core::OctreeError::OverBudget { .. })),
        "{:?}",
        over.map(|r| r.1)
    );
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let cancelled = BuildLimits {
        cancel: Some(flag),
        ..BuildLimits::default()
    };
    let stopped = tree.update_occupancy((&scene, &moved), &params(), &cancelled);
    assert!(
        matches!(stopped, Err(octree_core::OctreeError::Cancelled)),
        "{:?}",
        stopped.map(|r| r.1)
    );
}
