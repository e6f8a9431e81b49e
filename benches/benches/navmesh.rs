//! The walker's navigation mesh (Recast's pipeline through `rerecast`):
//! its build on dungeon.obj and munich.glb for Recast's agent, and queries
//! on dungeon between the 50 point pairs of Detour's query file that the
//! surface benchmark uses (every 200th row): the mesh's own search, and
//! the planner's walks with `--navmesh` (the search, the path laid on the
//! faces and checked; the surface graph where no mesh answers, its move
//! cache warm after the first pass).
#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented items"
)]

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use planner::Profiles;
use planner::forbidden::ForbiddenSet;
use planner::navmesh::WalkMesh;

fn navmesh(c: &mut Criterion) {
    let profiles = Profiles::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/characters.toml"
    ))
    .expect("profiles load");
    let agent = profiles.get("recast-agent").expect("profile");
    let mut group = c.benchmark_group("navmesh");
    group.sample_size(10);
    for file in ["recast/dungeon.obj", "cities/munich.glb"] {
        let Some(scene) = benches::scene(file) else {
            continue;
        };
        let none = ForbiddenSet::resolve(&scene, &[]);
        group.bench_function(format!("build/{file}/{}", agent.name), |b| {
            b.iter(|| WalkMesh::build(&scene, agent, &none).expect("builds"));
        });
    }
    if let Some(scene) = benches::scene("recast/dungeon.obj") {
        let mesh =
            WalkMesh::build(&scene, agent, &ForbiddenSet::resolve(&scene, &[])).expect("builds");
        let pairs = benches::detour_pairs(&scene, 200);
        group.bench_function(format!("queries/dungeon/{}-pairs", pairs.len()), |b| {
            b.iter(|| {
                pairs
                    .iter()
                    .map(|&(s, g)| mesh.find_path(s, g, 1.0, 4096).waypoints.len())
                    .sum::<usize>()
            });
        });
        let pool = planner::octree_build::pool(Some(1)).expect("a pool");
        let mut walker = planner::Planner::new(
            Arc::clone(&scene),
            octree_core::UpAxis::Y,
            agent,
            planner::flight::DEFAULT_REFINE,
            None,
            &pool,
            &octree_core::BuildLimits::default(),
        )
        .expect("the planner builds");
        pool.install(|| walker.attach_navmesh())
            .expect("the meshes build");
        let options = planner::PlanOptions {
            surface: planner::surface::SurfaceOptions {
                snap: Some(1.0),
                ..planner::surface::SurfaceOptions::default()
            },
            ..planner::PlanOptions::default()
        };
        let world: Vec<_> = pairs
            .iter()
            .map(|&(s, g)| (scene.to_world(s), scene.to_world(g)))
            .collect();
        group.bench_function(format!("walks/dungeon/{}-pairs", world.len()), |b| {
            b.iter(|| {
                world
                    .iter()
                    .map(|&(s, g)| walker.plan(s, g, &options).expect("plans").waypoints.len())
                    .sum::<usize>()
            });
        });
    }
    group.finish();
}

criterion_group!(benches, navmesh);
criterion_main!(benches);
