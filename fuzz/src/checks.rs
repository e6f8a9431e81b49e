//! The fuzz targets' checks as plain functions of the input bytes: each
//! `fuzz_targets/NAME.rs` is `fuzz_target!(|data: &[u8]| checks::NAME(data))`,
//! and `tests/tests/fuzz_inputs.rs` includes this file to run the same
//! checks on stable over seed inputs, seeded mutations of them and
//! `fuzz/regressions/NAME/`. A check returns normally for any input and
//! panics (an assertion) only on a bug; nothing here depends on `libFuzzer`.

use std::path::Path;

use glam::{DVec3, Vec3};
use octree_core::{
    BuildLimits, LinearOctree, LoadOptions, OccupancyParams, SceneBuilder, TriangleParams, UpAxis,
    load_slice,
};
use planner::character::{Character, Profiles, Role};
use planner::flight::{FlightModel, FlightOptions};
use planner::forbidden::{ForbiddenSet, glob_match, parse_forbidden};
use planner::store::decode;
use planner::surface_plan::{SurfaceModel, SurfaceOptions};

/// The `i`-th little-endian `f32` of `data`, missing bytes read as zero.
fn f32_at(data: &[u8], i: usize) -> f32 {
    let mut b = [0u8; 4];
    for (k, v) in b.iter_mut().enumerate() {
        *v = data.get(4 * i + k).copied().unwrap_or(0);
    }
    f32::from_le_bytes(b)
}

/// GLB and glTF bytes through the importer (no folder: external buffers
/// are refused); a loaded scene is also built into both octrees.
pub fn scene_gltf(data: &[u8]) {
    let name = if data.starts_with(b"glTF") {
        "f.glb"
    } else {
        "f.gltf"
    };
    if let Ok(scene) = load_slice(data, Path::new(name), None, &LoadOptions::default()) {
        let cell = scene.bounds().extent().max_element().max(1e-3) / 16.0;
        if let Ok(tree) = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(cell)) {
            assert!(tree.validate().is_ok());
        }
        if let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default()) {
            assert!(tree.validate().is_ok());
        }
    }
}

/// OBJ text through the importer (no folder: no .mtl files are read).
pub fn scene_obj(data: &[u8]) {
    if let Ok(scene) = load_slice(data, Path::new("f.obj"), None, &LoadOptions::default())
        && let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default())
    {
        assert!(tree.validate().is_ok());
    }
}

/// The paper's forbidden-objects text format, and its glob matching.
pub fn forbidden(data: &[u8]) {
    if let Ok(names) = parse_forbidden(data, Path::new("f.txt")) {
        for n in &names {
            assert!(!n.is_empty());
            // Every pattern matches itself once its globs are taken literally
            // or not: never a panic either way.
            let _ = glob_match(n, n);
            let _ = glob_match(n, "tree-01");
        }
    }
}

/// TOML character profiles (no folder: `forbidden_file` is refused).
pub fn profiles(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(p) = Profiles::from_toml(text, Path::new("f.toml"), None)
    {
        for name in p.names() {
            let c = p.get(name).expect("listed");
            assert!(c.size.is_finite() && c.size.min_element() > 0.0);
            assert!(c.speed.is_finite() && c.speed > 0.0);
        }
    }
}

/// Saved octree files: checks, decoding, and queries on what decodes.
pub fn saved_octree(data: &[u8]) {
    // Most inputs stop at the checksum; the fuzzer also reaches past it
    // because the checksum is of the input itself when it ends with one.
    if let Ok(stored) = decode(Path::new("f.octree"), data.to_vec())
        && let Ok((tree, components)) = stored.octree_and_components(100)
    {
        let root = tree.root();
        let c = root.min + Vec3::splat(root.size * 0.5);
        let _ = tree.locate(c);
        let _ = tree.segment_leaves(root.min, root.min + Vec3::splat(root.size));
        let _ = tree.leaf_stats();
        // Components read back are those the octree gives (what decodes
        // has been checked against it), and their look-ups stay in range.
        if let Some(components) = components {
            let mut lookup = components.lookup(&tree);
            if let Some(label) = lookup.at_point(c) {
                assert!((label as usize) < components.count());
                let _ = components.nearest_box(&tree, label, root.min);
            }
        }
    }
}

/// The flight planner's API with arbitrary numbers: character sizes,
/// refinement, start, goal, snap distance and budget, on a small scene.
///
/// Input layout: `f32`s 0-2 size, 3-5 start, 6-8 goal, 9 snap; byte 40
/// refinement (mod 4), byte 41 node budget / 100, byte 42 bit 0 set for
/// grid (not any-angle) search.
pub fn flight_api(data: &[u8]) {
    let mut b = SceneBuilder::new("fuzz", UpAxis::Y);
    let o = b.add_object("floor");
    let Ok(base) = b.add_vertices([
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(10.0, 0.0, 0.0),
        DVec3::new(0.0, 3.0, 10.0),
        DVec3::new(5.0, 5.0, 5.0),
    ]) else {
        return;
    };
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 1, base + 3]);
    let Ok(scene) = b.build() else { return };
    let size = Vec3::new(f32_at(data, 0), f32_at(data, 1), f32_at(data, 2));
    let refine = data.get(40).copied().unwrap_or(0) % 4;
    let character = Character::new("c", Role::Fly, size);
    // A small memory budget: tiny characters in this 10 m scene are legal
    // but slow to build; the fuzzer exercises the refusal instead.
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let Ok(model) = FlightModel::build_limited(&scene, &character, refine, &limits) else {
        return;
    };
    let start = Vec3::new(f32_at(data, 3), f32_at(data, 4), f32_at(data, 5));
    let goal = Vec3::new(f32_at(data, 6), f32_at(data, 7), f32_at(data, 8));
    let options = FlightOptions {
        snap: Some(f32_at(data, 9)),
        node_budget: usize::from(data.get(41).copied().unwrap_or(0)) * 100,
        any_angle: data.get(42).is_none_or(|b| b & 1 == 0),
        ..FlightOptions::default()
    };
    if let Ok(path) = model.plan(start, goal, &options) {
        assert!(path.waypoints.iter().all(|p| p.is_finite()));
        assert!(path.length.is_none_or(f64::is_finite));
    }
}

/// The surface planner's API with arbitrary numbers: role, body size,
/// step, slope, start, goal, snap distance and budget, on a floor with a
/// box and a ramp. Every returned path must pass `check_path`.
///
/// Input layout: byte 0 bit 0 set for a crawler (else a walker); `f32`s
/// 1-3 size, 4 step, 5 slope (radians), 6-8 start, 9-11 goal, 12 snap;
/// byte 60 node budget / 100, byte 61 bit 0 set for no partial paths.
pub fn surface_api(data: &[u8]) {
    let mut b = SceneBuilder::new("fuzz", UpAxis::Y);
    let o = b.add_object("floor");
    let Ok(base) = b.add_vertices([
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::new(10.0, 0.0, 10.0),
        DVec3::new(10.0, 0.0, 0.0),
        DVec3::new(10.0, 2.0, 10.0),
        DVec3::new(10.0, 2.0, 0.0),
    ]) else {
        return;
    };
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 2, base + 3]);
    b.add_triangle(o, [base + 3, base + 2, base + 4]);
    b.add_triangle(o, [base + 3, base + 4, base + 5]);
    if b.add_box("box", DVec3::new(4.0, 0.0, 4.0), DVec3::new(6.0, 1.0, 6.0))
        .is_err()
    {
        return;
    }
    let Ok(scene) = b.build() else { return };
    let role = if data.first().is_some_and(|b| b & 1 == 1) {
        Role::Crawl
    } else {
        Role::Walk
    };
    let size = Vec3::new(f32_at(data, 1), f32_at(data, 2), f32_at(data, 3));
    let mut character = Character::new("c", role, size);
    character.max_step = f32_at(data, 4);
    character.max_slope_rad = f32_at(data, 5);
    let allowed = character.max_step.is_finite()
        && character.max_step >= 0.0
        && (0.0..1.57).contains(&character.max_slope_rad);
    if !allowed {
        // Profiles refuse these; the API takes what profiles allow.
        return;
    }
    let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default()) else {
        return;
    };
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let forbidden = ForbiddenSet::resolve(&scene, &[]);
    let Ok(model) = SurfaceModel::build(&scene, &tree, &character, &forbidden, 50_000, &limits)
    else {
        return;
    };
    let start = Vec3::new(f32_at(data, 6), f32_at(data, 7), f32_at(data, 8));
    let goal = Vec3::new(f32_at(data, 9), f32_at(data, 10), f32_at(data, 11));
    let options = SurfaceOptions {
        snap: Some(f32_at(data, 12)),
        node_budget: usize::from(data.get(60).copied().unwrap_or(0)) * 100,
        partial: data.get(61).is_none_or(|b| b & 1 == 0),
    };
    let path = model.plan(start, goal, &options);
    assert!(path.waypoints.iter().all(|p| p.is_finite()));
    assert!(path.length.is_none_or(f64::is_finite));
    if !path.waypoints.is_empty() {
        assert_eq!(model.check_path(&path), Ok(()));
    }
}
