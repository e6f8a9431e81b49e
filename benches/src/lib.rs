//! Helpers shared by the benchmarks: where the shared assets are, and
//! the query pairs of Detour's file on dungeon.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::Scene;

/// The shared asset folder: `SHARED_ASSETS`, else `<workspace>/../shared/assets`.
#[must_use]
pub fn shared_assets() -> PathBuf {
    std::env::var_os("SHARED_ASSETS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/assets"),
        PathBuf::from,
    )
}

/// The shared scene `file` (a path under the shared assets), or `None`
/// with a note when it is missing.
///
/// # Panics
/// When the file is there but does not load.
#[must_use]
pub fn scene(file: &str) -> Option<Arc<Scene>> {
    let path = shared_assets().join(file);
    if !path.exists() {
        eprintln!("skipping {file}: {} not found", path.display());
        return None;
    }
    let scene =
        octree_core::load(&path, &octree_core::LoadOptions::default()).expect("asset loads");
    Some(Arc::new(scene))
}

/// Every `every`-th row of Detour's query file on dungeon
/// (`recast/detour_dungeon.csv`) as start and goal in `scene`'s local
/// frame.
///
/// # Panics
/// When the file is missing or a row is not numbers.
#[must_use]
pub fn detour_pairs(scene: &Scene, every: usize) -> Vec<(Vec3, Vec3)> {
    let csv = shared_assets().join("recast/detour_dungeon.csv");
    let text = std::fs::read_to_string(csv).expect("Detour's query file");
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .step_by(every)
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .take(6)
                .map(|x| x.parse().expect("number"))
                .collect();
            (
                scene.to_local(DVec3::new(f[0], f[1], f[2])),
                scene.to_local(DVec3::new(f[3], f[4], f[5])),
            )
        })
        .collect()
}
