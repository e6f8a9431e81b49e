//! Small scenes the surface tests build: flat ground, and a trunk that
//! stands in it. Each test file uses a part of them.

#![allow(dead_code, reason = "each test file uses a part of the helpers")]
#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::{DVec3, Vec3};
use octree_core::{Scene, SceneBuilder, UpAxis};
use planner::{Character, PlanOptions, Role};

/// A horizontal quad over `x0..x1`, `z0..z1` at height `y`, facing up,
/// split into `n` by `n` squares (two triangles each).
pub fn floor(b: &mut SceneBuilder, name: &str, x: [f64; 2], y: f64, z: [f64; 2], n: usize) {
    let o = b.add_object(name);
    let at = |i: usize, j: usize| {
        DVec3::new(
            x[0] + (x[1] - x[0]) * i as f64 / n as f64,
            y,
            z[0] + (z[1] - z[0]) * j as f64 / n as f64,
        )
    };
    for i in 0..n {
        for j in 0..n {
            let c = [at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)];
            let base = b.add_vertices(c).unwrap();
            b.add_triangle(o, [base, base + 1, base + 2]);
            b.add_triangle(o, [base, base + 2, base + 3]);
        }
    }
}

/// A 20 m square of ground (`n` by `n` squares) with a 1 m trunk 3 m
/// tall standing in it, its lower metre buried.
pub fn trunk(n: usize) -> Scene {
    let mut b = SceneBuilder::new("trunk", UpAxis::Y);
    floor(&mut b, "ground", [-10.0, 10.0], 0.0, [-10.0, 10.0], n);
    b.add_box(
        "trunk",
        DVec3::new(-0.5, -1.0, -0.5),
        DVec3::new(0.5, 3.0, 0.5),
    )
    .unwrap();
    b.build().unwrap()
}

/// Two floors (x < 0 and x > 0) cut apart by a 3 m wall along x = 0 whose
/// 2 m doorway at z = 0 a door fills, and a crate in a far corner.
pub fn door_room() -> Scene {
    let mut b = SceneBuilder::new("room", UpAxis::Y);
    let boxes = [
        ("floor-west", [-10.0, -0.2, -5.0], [0.0, 0.0, 5.0]),
        ("floor-east", [0.0, -0.2, -5.0], [10.0, 0.0, 5.0]),
        ("wall-south", [-0.1, 0.0, -5.0], [0.1, 3.0, -1.0]),
        ("wall-north", [-0.1, 0.0, 1.0], [0.1, 3.0, 5.0]),
        ("door", [-0.1, 0.0, -1.0], [0.1, 3.0, 1.0]),
        ("crate", [7.0, 0.0, 3.0], [8.0, 1.0, 4.0]),
    ];
    for (name, lo, hi) in boxes {
        b.add_box(name, DVec3::from(lo), DVec3::from(hi)).unwrap();
    }
    b.build().unwrap()
}

/// A walker that fits the door room's doorway.
pub fn room_walker() -> Character {
    let mut c = Character::new("walker", Role::Walk, Vec3::new(0.5, 1.6, 0.5));
    c.max_step = 0.3;
    c.max_slope_rad = 30f32.to_radians();
    c
}

/// A flyer that fits the door room's doorway.
pub fn room_flyer() -> Character {
    Character::new("flyer", Role::Fly, Vec3::splat(0.5))
}

/// Options that answer `unreachable` instead of a partial path.
pub fn no_partial() -> PlanOptions {
    let mut options = PlanOptions::default();
    options.surface.partial = false;
    options.flight.partial = false;
    options
}
