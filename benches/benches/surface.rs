//! Surface planning: the contact pass and the surface graph on dungeon.obj
//! (Recast's agent) and munich.glb (the rabbit), and walk and crawl
//! queries on dungeon between points of Detour's query file; for the
//! crawler also its navigation mesh (the build, the same queries on it).
#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented items"
)]

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use octree_core::contacts::contacts_between_groups;
use octree_core::{BuildLimits, LinearOctree, Scene, TriangleParams};
use planner::forbidden::ForbiddenSet;
use planner::surface::SurfaceMesh;
use planner::surface::{DEFAULT_MAX_NODES, SurfaceModel, SurfaceOptions};
use planner::{Character, Profiles, Role};

fn profiles() -> Profiles {
    Profiles::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/characters.toml"
    ))
    .expect("profiles load")
}

fn graph(scene: &Arc<Scene>, tree: &LinearOctree, who: &Character) -> SurfaceModel {
    SurfaceModel::build(
        scene,
        // The model owns its octree: the clone is part of every build.
        tree.clone(),
        who,
        &ForbiddenSet::resolve(scene, &[]),
        DEFAULT_MAX_NODES,
        &BuildLimits::default(),
    )
    .expect("graph builds")
}

fn build(c: &mut Criterion) {
    let all = profiles();
    let mut group = c.benchmark_group("surface");
    group.sample_size(10);
    for (file, who) in [
        ("recast/dungeon.obj", "recast-agent"),
        ("cities/munich.glb", "rabbit"),
    ] {
        let Some(scene) = benches::scene(file) else {
            continue;
        };
        let tree = LinearOctree::build_triangles(&scene, &TriangleParams::default())
            .expect("triangle octree builds");
        let mesh = SurfaceMesh::new(&scene);
        let groups = mesh.contact_groups(&scene);
        group.bench_function(format!("contacts/{file}"), |b| {
            b.iter(|| contacts_between_groups(&scene, &tree, &groups, scene.eps()));
        });
        let who = all.get(who).expect("profile");
        group.bench_function(format!("graph/{file}/{}", who.name), |b| {
            b.iter(|| graph(&scene, &tree, who));
        });
    }
    group.finish();
}

fn queries(c: &mut Criterion) {
    let Some(scene) = benches::scene("recast/dungeon.obj") else {
        return;
    };
    let pairs = benches::detour_pairs(&scene, 200);
    let tree = LinearOctree::build_triangles(&scene, &TriangleParams::default())
        .expect("triangle octree builds");
    let all = profiles();
    let mut gecko = Character::new("gecko", Role::Crawl, Vec3::splat(0.5));
    gecko.max_step = 0.1;
    let options = SurfaceOptions {
        snap: Some(1.0),
        ..SurfaceOptions::default()
    };
    let mut group = c.benchmark_group("surface-query");
    group.sample_size(10);
    for who in [all.get("recast-agent").expect("profile").clone(), gecko] {
        let model = graph(&scene, &tree, &who);
        // A crawler's navigation mesh: its build, and the same queries
        // on it (no move tests; the pairs it cannot answer return early).
        if let Some(mesh) = model.build_crawl_mesh() {
            group.bench_function(format!("dungeon/{}/crawl-mesh-build", who.name), |b| {
                b.iter(|| model.build_crawl_mesh().map(|m| m.stats.cells));
            });
            group.bench_function(
                format!("dungeon/{}/{}-queries-crawl-mesh", who.name, pairs.len()),
                |b| {
                    b.iter(|| {
                        pairs
                            .iter()
                            .filter_map(|&(s, g)| model.plan_on_crawl_mesh(&mesh, s, g, &options))
                            .map(|p| p.expanded)
                            .sum::<usize>()
                    });
                },
            );
        }
        // Cold: every move tested again (as the first queries on a new
        // model); warm: the moves earlier iterations tested are reused.
        for (kind, forget) in [("cold", true), ("warm", false)] {
            group.bench_function(
                format!("dungeon/{}/{}-queries-{kind}", who.name, pairs.len()),
                |b| {
                    b.iter(|| {
                        if forget {
                            model.forget_moves();
                        }
                        pairs
                            .iter()
                            .map(|&(s, g)| model.plan(s, g, &options).expanded)
                            .sum::<usize>()
                    });
                },
            );
        }
    }
    group.finish();
}

criterion_group!(benches, build, queries);
criterion_main!(benches);
