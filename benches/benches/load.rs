//! Scene import: dungeon.obj (10k triangles, OBJ) and munich.glb (39k
//! triangles, 2,367 objects, GLB).
#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented items"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use octree_core::LoadOptions;

fn load(c: &mut Criterion) {
    let assets = benches::shared_assets();
    let mut group = c.benchmark_group("load");
    for file in ["recast/dungeon.obj", "cities/munich.glb"] {
        let path = assets.join(file);
        if !path.exists() {
            eprintln!("skipping {file}: {} not found", path.display());
            continue;
        }
        let bytes = std::fs::read(&path).expect("readable asset");
        let folder = path.parent().map(std::path::Path::to_path_buf);
        group.bench_function(file, |b| {
            b.iter(|| {
                octree_core::load_slice(&bytes, &path, folder.as_deref(), &LoadOptions::default())
                    .expect("asset loads")
            });
        });
    }
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
