//! Seeded random scenes shared by the octree tests.

#![allow(dead_code, reason = "each test file uses part of this")]

use glam::DVec3;
use octree_core::{Scene, SceneBuilder, UpAxis};

/// `SplitMix64` with uniform `f64` output.
pub struct Rng(pub u64);

impl Rng {
    pub fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn v(&mut self) -> DVec3 {
        DVec3::new(self.f(), self.f(), self.f())
    }
}

/// Random triangles in a 10 m box: some large, many small, a few slivers
/// and some axis-aligned, from `objects` objects.
pub fn random_scene(seed: u64, triangles: usize, objects: u32) -> Scene {
    let mut rng = Rng(seed);
    let mut b = SceneBuilder::new("random", UpAxis::Y);
    let ids: Vec<_> = (0..objects)
        .map(|i| b.add_object(&format!("o{i}")))
        .collect();
    for t in 0..triangles {
        let c = rng.v() * 10.0;
        let size = match t % 4 {
            0 => 4.0,
            1 => 0.3,
            _ => 1.0,
        };
        let mut p = [c, c + (rng.v() - 0.5) * size, c + (rng.v() - 0.5) * size];
        if t % 7 == 0 {
            // Axis-aligned (floor-like) triangle.
            p[1].y = c.y;
            p[2].y = c.y;
        }
        let base = b.add_vertices(p).unwrap();
        b.add_triangle(ids[t % ids.len()], [base, base + 1, base + 2]);
    }
    b.build().unwrap()
}
