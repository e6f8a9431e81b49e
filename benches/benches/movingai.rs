//! Moving AI 3D benchmark: grid A* over a fixed spread of problems.
#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented items"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use planner::movingai::{VoxelMap, grid_astar, load_scenarios, spread};

fn grid(c: &mut Criterion) {
    let dir = benches::shared_assets().join("movingai");
    let mut group = c.benchmark_group("movingai/grid");
    group.sample_size(10);
    for map in ["Simple.3dmap", "Complex.3dmap"] {
        let map_path = dir.join("maps").join(map);
        if !map_path.exists() {
            eprintln!("skipping {map}: not found");
            continue;
        }
        let voxels = VoxelMap::load(&map_path).expect("map loads");
        let problems = load_scenarios(dir.join("scenarios").join(format!("{map}.3dscen")))
            .expect("scenarios load");
        let sample = spread(&problems, Some(50));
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

criterion_group!(benches, grid);
criterion_main!(benches);
