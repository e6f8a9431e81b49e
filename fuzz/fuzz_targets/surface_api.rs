//! The surface planner's API with arbitrary numbers: role, body size,
//! step, slope, start, goal, snap distance and budget, on a floor with a
//! box and a ramp. Every returned path must pass `check_path`.
#![no_main]

use glam::{DVec3, Vec3};
use libfuzzer_sys::fuzz_target;
use octree_core::{BuildLimits, LinearOctree, SceneBuilder, TriangleParams, UpAxis};
use planner::character::{Character, Role};
use planner::forbidden::ForbiddenSet;
use planner::surface_plan::{SurfaceModel, SurfaceOptions};

fn f32_at(data: &[u8], i: usize) -> f32 {
    let mut b = [0u8; 4];
    for (k, v) in b.iter_mut().enumerate() {
        *v = data.get(4 * i + k).copied().unwrap_or(0);
    }
    f32::from_le_bytes(b)
}

fuzz_target!(|data: &[u8]| {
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
    if b
        .add_box("box", DVec3::new(4.0, 0.0, 4.0), DVec3::new(6.0, 1.0, 6.0))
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
    if !(character.max_step.is_finite() && character.max_step >= 0.0)
        || !(0.0..1.57).contains(&character.max_slope_rad)
    {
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
});
