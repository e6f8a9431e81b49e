//! The flight planner's API with arbitrary numbers: character sizes,
//! refinement, start, goal, snap distance and budget, on a small scene.
#![no_main]

use glam::{DVec3, Vec3};
use libfuzzer_sys::fuzz_target;
use octree_core::{BuildLimits, SceneBuilder, UpAxis};
use planner::character::{Character, Role};
use planner::flight::{FlightModel, FlightOptions};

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
});
