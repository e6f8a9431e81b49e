//! Octree builds and the intersection pass.
//!
//! * `occupancy/dungeon/diag1024/{1,2}t`: the occupied-cell octree of
//!   dungeon.obj at the scene diagonal / 1024 (0.127 m), grid anchored at
//!   the bounds' centre: the figure to compare with `OctoMap`'s 346 ms.
//! * `occupancy/dungeon/diag256`, `occupancy/dungeon/paper-samples`.
//! * `triangles/{dungeon,munich}`, `contacts/munich`.
//! * `scaling/{10k,100k,1M}`: synthetic terrains from
//!   `../shared/peers/tools/gen_scene.py`, generated at bench time into a
//!   temporary folder, at diagonal / 1024.
#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented items"
)]

use std::path::{Path, PathBuf};
use std::process::Command;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use octree_core::{
    LinearOctree, LoadOptions, Marking, OccupancyParams, Scene, TriangleParams, object_contacts,
};

fn load(path: &Path) -> Option<Scene> {
    if !path.exists() {
        eprintln!("skipping: {} not found", path.display());
        return None;
    }
    Some(octree_core::load(path, &LoadOptions::default()).expect("scene loads"))
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

fn diagonal_cell(scene: &Scene, divisions: f64) -> f32 {
    let b = scene.world_bounds();
    ((b.max - b.min).length() / divisions) as f32
}

fn occupancy(c: &mut Criterion) {
    let assets = benches::shared_assets();
    let Some(dungeon) = load(&assets.join("recast/dungeon.obj")) else {
        return;
    };
    let mut group = c.benchmark_group("occupancy/dungeon");
    group.sample_size(30);
    let fine = OccupancyParams::cell(diagonal_cell(&dungeon, 1024.0));
    for threads in [1, 2] {
        let pool = pool(threads);
        group.bench_function(BenchmarkId::new("diag1024", format!("{threads}t")), |b| {
            b.iter(|| {
                pool.install(|| LinearOctree::build_occupancy(&dungeon, &fine).expect("builds"))
            });
        });
    }
    let coarse = OccupancyParams::cell(diagonal_cell(&dungeon, 256.0));
    group.bench_function("diag256", |b| {
        b.iter(|| LinearOctree::build_occupancy(&dungeon, &coarse).expect("builds"));
    });
    let samples = OccupancyParams {
        marking: Marking::PaperSamples { spacing: None },
        ..fine
    };
    group.sample_size(10);
    group.bench_function("paper-samples-diag1024", |b| {
        b.iter(|| LinearOctree::build_occupancy(&dungeon, &samples).expect("builds"));
    });
    group.finish();
}

fn triangles(c: &mut Criterion) {
    let assets = benches::shared_assets();
    let mut group = c.benchmark_group("triangles");
    group.sample_size(20);
    for file in ["recast/dungeon.obj", "cities/munich.glb"] {
        let Some(scene) = load(&assets.join(file)) else {
            continue;
        };
        for threads in [1, 2] {
            let pool = pool(threads);
            group.bench_function(BenchmarkId::new(file, format!("{threads}t")), |b| {
                b.iter(|| {
                    pool.install(|| {
                        LinearOctree::build_triangles(&scene, &TriangleParams::default())
                            .expect("builds")
                    })
                });
            });
        }
        if file.ends_with("munich.glb") {
            let tree =
                LinearOctree::build_triangles(&scene, &TriangleParams::default()).expect("builds");
            for threads in [1, 2] {
                let pool = pool(threads);
                group.bench_function(
                    BenchmarkId::new("contacts/munich", format!("{threads}t")),
                    |b| {
                        b.iter(|| pool.install(|| object_contacts(&scene, &tree, scene.eps())));
                    },
                );
            }
        }
    }
    group.finish();
}

/// A synthetic scene of `n` triangles from the peers' generator, made once
/// per run in the temporary folder.
fn synthetic(n: usize) -> Option<PathBuf> {
    let script =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/peers/tools/gen_scene.py");
    if !script.exists() {
        eprintln!("skipping scaling: {} not found", script.display());
        return None;
    }
    let out = std::env::temp_dir().join(format!("octree-paths-synth-{n}.obj"));
    if !out.exists() {
        let status = Command::new("python3")
            .arg(&script)
            .args(["--tris", &n.to_string(), "-o"])
            .arg(&out)
            .status()
            .ok()?;
        if !status.success() {
            return None;
        }
    }
    Some(out)
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling");
    group.sample_size(10);
    for (label, n) in [("10k", 10_000), ("100k", 100_000), ("1M", 1_000_000)] {
        let Some(path) = synthetic(n) else { return };
        let Some(scene) = load(&path) else { continue };
        let params = OccupancyParams::cell(diagonal_cell(&scene, 1024.0));
        for threads in [1, 2] {
            let pool = pool(threads);
            group.bench_function(
                BenchmarkId::new(format!("occupancy/{label}"), format!("{threads}t")),
                |b| {
                    b.iter(|| {
                        pool.install(|| {
                            LinearOctree::build_occupancy(&scene, &params).expect("builds")
                        })
                    });
                },
            );
            group.bench_function(
                BenchmarkId::new(format!("triangles/{label}"), format!("{threads}t")),
                |b| {
                    b.iter(|| {
                        pool.install(|| {
                            LinearOctree::build_triangles(&scene, &TriangleParams::default())
                                .expect("builds")
                        })
                    });
                },
            );
        }
    }
    group.finish();
}

/// Sequential against parallel (2 threads) on small scenes: where the
/// `parallel_threshold` defaults come from.
fn threshold(c: &mut Criterion) {
    let mut group = c.benchmark_group("threshold");
    group.sample_size(20);
    let pool = pool(2);
    for n in [50, 200, 500, 2_000] {
        let Some(path) = synthetic(n) else { return };
        let Some(scene) = load(&path) else { continue };
        // Coarse cells keep the work per triangle small, as in a small scene.
        let cell = diagonal_cell(&scene, 256.0);
        for (label, threshold) in [("sequential", usize::MAX), ("parallel", 0)] {
            let occupancy = OccupancyParams {
                parallel_threshold: threshold,
                ..OccupancyParams::cell(cell)
            };
            let triangles = TriangleParams {
                parallel_threshold: threshold,
                ..TriangleParams::default()
            };
            group.bench_function(BenchmarkId::new(format!("occupancy/{n}"), label), |b| {
                b.iter(|| {
                    pool.install(|| {
                        LinearOctree::build_occupancy(&scene, &occupancy).expect("builds")
                    })
                });
            });
            group.bench_function(BenchmarkId::new(format!("triangles/{n}"), label), |b| {
                b.iter(|| {
                    pool.install(|| {
                        LinearOctree::build_triangles(&scene, &triangles).expect("builds")
                    })
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, occupancy, triangles, scaling, threshold);
criterion_main!(benches);
