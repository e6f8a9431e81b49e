//! Moving AI 3D benchmark: grid A* and the octree flight planner over a
//! fixed spread of problems (50 a map, every floor(P/50)-th).
#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented items"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{UVec3, Vec3};
use planner::flight::{FlightModel, FlightOptions};
use planner::movingai::{Problem, VoxelMap, grid_astar, load_scenarios, spread, voxel_octree};

/// A map and its fixed sample of 50 problems, `None` (with a note) when
/// the shared data is missing.
fn fixed_sample(map: &str) -> Option<(VoxelMap, Vec<Problem>)> {
    let dir = benches::shared_assets().join("movingai");
    let map_path = dir.join("maps").join(map);
    if !map_path.exists() {
        eprintln!("skipping {map}: not found");
        return None;
    }
    let voxels = VoxelMap::load(&map_path).expect("map loads");
    let problems = load_scenarios(dir.join("scenarios").join(format!("{map}.3dscen")))
        .expect("scenarios load");
    Some((voxels, spread(&problems, Some(50))))
}

fn grid(c: &mut Criterion) {
    let mut group = c.benchmark_group("movingai/grid");
    group.sample_size(10);
    for map in ["Simple.3dmap", "Complex.3dmap"] {
        let Some((voxels, sample)) = fixed_sample(map) else {
            continue;
        };
        group.bench_function(format!("{map}/50-problems"), |b| {
            b.iter(|| {
                sample
                    .iter()
                    .map(|p| grid_astar(&voxels, p.start, p.goal).length)
                    .collect::<Vec<_>>()
            });
        });
    }
    group.finish();
}

/// The octree planner (any-angle, point character, between voxel centres)
/// on the same problems of every shared map (grid A* takes seconds a
/// problem on the four big ones); the octree is built once, outside the
/// timing.
fn octree(c: &mut Criterion) {
    let mut group = c.benchmark_group("movingai/octree");
    group.sample_size(10);
    for map in [
        "Simple.3dmap",
        "Complex.3dmap",
        "A1.3dmap",
        "BC1.3dmap",
        "DA1.3dmap",
        "EB1.3dmap",
    ] {
        let Some((voxels, sample)) = fixed_sample(map) else {
            continue;
        };
        let model = FlightModel::from_tree(
            voxel_octree(&voxels).expect("the map fits"),
            Vec3::ZERO,
            1.0,
        );
        let options = FlightOptions {
            snap: Some(0.0),
            partial: false,
            ..FlightOptions::default()
        };
        let centre = |v: [u32; 3]| UVec3::from(v).as_vec3() + 0.5;
        group.bench_function(format!("{map}/50-problems"), |b| {
            b.iter(|| {
                sample
                    .iter()
                    .map(|p| {
                        model
                            .plan(centre(p.start), centre(p.goal), &options)
                            .map(|path| path.length)
                    })
                    .collect::<Vec<_>>()
            });
        });
    }
    group.finish();
}

criterion_group!(benches, grid, octree);
criterion_main!(benches);
