//! Octrees of the shared scenes: the occupancy octree of dungeon.obj at the
//! resolution `OctoMap` was measured at, exact voxelisation against the
//! paper's sampling, and thread-count determinism on real data.

use std::collections::HashSet;

use octree_core::{
    LinearOctree, LoadOptions, Marking, OccupancyParams, Scene, TriangleParams, load,
    object_contacts,
};

fn load_asset(relative: &str) -> Option<Scene> {
    let assets = tests::shared_assets()?;
    Some(load(assets.join(relative), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}")))
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn dungeon_voxels_cover_the_paper_samples() {
    let Some(scene) = load_asset("recast/dungeon.obj") else {
        return;
    };
    let b = scene.world_bounds();
    // OctoMap's resolution: the diagonal / 1024 = 0.12705 m.
    let cell = ((b.max - b.min).length() / 1024.0) as f32;
    let voxel = OccupancyParams::cell(cell);
    let sampled = OccupancyParams {
        marking: Marking::PaperSamples { spacing: None },
        ..voxel
    };
    let v = LinearOctree::build_occupancy(&scene, &voxel).unwrap_or_else(|e| panic!("{e}"));
    let s = LinearOctree::build_occupancy(&scene, &sampled).unwrap_or_else(|e| panic!("{e}"));
    v.validate().unwrap_or_else(|e| panic!("{e}"));
    s.validate().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(v.depth(), 10);
    let voxels: HashSet<u64> = v.gray_keys().map(octree_core::MortonKey::raw).collect();
    let missing = s.gray_keys().filter(|k| !voxels.contains(&k.raw())).count();
    assert_eq!(missing, 0, "sampled cells the voxeliser missed");
    eprintln!(
        "dungeon at {cell:.5} m: voxelised {} gray cells, res/2 samples mark {} ({} samples), {:+.1}%",
        v.gray_count(),
        s.gray_count(),
        s.samples().len(),
        100.0 * (v.gray_count() as f64 / s.gray_count() as f64 - 1.0)
    );
    // OctoMap marks 714,338 cells from its own res/2 samples; the exact set
    // is larger, and no sampling can exceed it.
    assert!(
        v.gray_count() > 714_338 && v.gray_count() < 900_000,
        "{}",
        v.gray_count()
    );
}

#[test]
fn real_scenes_build_the_same_with_one_and_two_threads() {
    let Some(scene) = load_asset("cities/munich.glb") else {
        return;
    };
    let triangles = TriangleParams::default();
    let occupancy = OccupancyParams::agent(2.0);
    let (t1, o1, c1) = pool(1).install(|| {
        let t = LinearOctree::build_triangles(&scene, &triangles).unwrap_or_else(|e| panic!("{e}"));
        let c = object_contacts(&scene, &t, scene.eps());
        (
            t,
            LinearOctree::build_occupancy(&scene, &occupancy).unwrap_or_else(|e| panic!("{e}")),
            c,
        )
    });
    let (t2, o2, c2) = pool(2).install(|| {
        let t = LinearOctree::build_triangles(&scene, &triangles).unwrap_or_else(|e| panic!("{e}"));
        let c = object_contacts(&scene, &t, scene.eps());
        (
            t,
            LinearOctree::build_occupancy(&scene, &occupancy).unwrap_or_else(|e| panic!("{e}")),
            c,
        )
    });
    t1.validate().unwrap_or_else(|e| panic!("{e}"));
    o1.validate().unwrap_or_else(|e| panic!("{e}"));
    assert!(t1 == t2, "triangle octrees differ");
    assert!(o1 == o2, "occupancy octrees differ");
    assert!(c1 == c2, "contacts differ");
    assert!(c1.len() > 10_000, "{}", c1.len());
}
