//! Small scenes the surface tests build: flat ground, and a trunk that
//! stands in it. Each test file uses a part of them.

#![allow(dead_code, reason = "each test file uses a part of the helpers")]
#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::DVec3;
use octree_core::{Scene, SceneBuilder, UpAxis};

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
