//! Resource limits and inputs found by fuzzing: memory budgets refuse
//! before allocating, builds can be cancelled from another thread, the
//! leaf bound keeps inseparable triangle stacks small, and a far degenerate
//! triangle does not move the local frame.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use octree_core::{
    BuildLimits, LinearOctree, OccupancyParams, OctreeError, SceneBuilder, TriangleParams, UpAxis,
};

mod common;
use common::random_scene;

#[test]
fn a_build_over_the_budget_is_refused_with_both_numbers() {
    let scene = random_scene(3, 200, 2);
    let limits = BuildLimits {
        memory_budget: 1 << 20,
        cancel: None,
    };
    let fine = OccupancyParams::cell(scene.bounds().extent().max_element() / 4096.0);
    let e = LinearOctree::build_occupancy_limited(&scene, &fine, &limits).unwrap_err();
    let OctreeError::OverBudget {
        estimate, limit, ..
    } = e
    else {
        panic!("{e}")
    };
    assert_eq!(limit, 1 << 20);
    assert!(estimate > limit);
    let text = e.to_string();
    assert!(
        text.contains(&estimate.to_string()) && text.contains("1048576"),
        "{text}"
    );
    // The same build under the default budget runs, and a coarse one fits
    // the small budget; the estimate is not below what the build keeps.
    let coarse = OccupancyParams::cell(scene.bounds().extent().max_element() / 64.0);
    let tree = LinearOctree::build_occupancy_limited(&scene, &coarse, &limits).unwrap();
    assert!(tree.heap_bytes() < 1 << 20);
    let tiny = BuildLimits {
        memory_budget: tree.heap_bytes() as u64,
        cancel: None,
    };
    assert!(LinearOctree::build_occupancy_limited(&scene, &coarse, &tiny).is_err());
    // Triangle octrees count their lists.
    let e = LinearOctree::build_triangles_limited(
        &scene,
        &TriangleParams::default(),
        &BuildLimits {
            memory_budget: 4096,
            cancel: None,
        },
    )
    .unwrap_err();
    assert!(matches!(e, OctreeError::OverBudget { .. }), "{e}");
}

#[test]
fn a_cancelled_build_stops() {
    let scene = random_scene(4, 2_000, 2);
    let flag = Arc::new(AtomicBool::new(true));
    let limits = BuildLimits {
        cancel: Some(flag.clone()),
        ..BuildLimits::default()
    };
    let params = OccupancyParams::cell(scene.bounds().extent().max_element() / 256.0);
    let e = LinearOctree::build_occupancy_limited(&scene, &params, &limits).unwrap_err();
    assert!(matches!(e, OctreeError::Cancelled), "{e}");
    let e = LinearOctree::build_triangles_limited(&scene, &TriangleParams::default(), &limits)
        .unwrap_err();
    assert!(matches!(e, OctreeError::Cancelled), "{e}");
    // From another thread, during a build that would take long: a
    // 1/4096-of-the-scene grid over 2,000 triangles.
    flag.store(false, Ordering::Relaxed);
    let fine = OccupancyParams::cell(scene.bounds().extent().max_element() / 4096.0);
    let setter = {
        let flag = flag.clone();
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(20));
            flag.store(true, Ordering::Relaxed);
        })
    };
    let result = LinearOctree::build_occupancy_limited(&scene, &fine, &limits);
    setter.join().unwrap();
    assert!(matches!(result, Err(OctreeError::Cancelled)), "{result:?}");
}

/// Forty triangles in one plane, all overlapping near the middle: no split
/// separates them, so every cell near the middle stays over the limit.
fn coplanar_stack() -> octree_core::Scene {
    let mut b = SceneBuilder::new("stack", UpAxis::Y);
    let o = b.add_object("stack");
    let mut state = 11u64;
    let mut r = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..40 {
        let p = (0..3)
            .map(|_| DVec3::new(r() * 10.0 - 5.0, 0.0, r() * 10.0 - 5.0))
            .collect::<Vec<_>>();
        let base = b.add_vertices(p).unwrap();
        b.add_triangle(o, [base, base + 1, base + 2]);
    }
    let base = b
        .add_vertices([
            DVec3::new(-5.0, -1.0, -5.0),
            DVec3::new(5.0, 1.0, -5.0),
            DVec3::new(0.0, 1.0, 5.0),
        ])
        .unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.build().unwrap()
}

#[test]
fn the_leaf_bound_keeps_inseparable_stacks_small_and_correct() {
    let scene = coplanar_stack();
    let free = LinearOctree::build_triangles(&scene, &TriangleParams::default()).unwrap();
    let bounded = LinearOctree::build_triangles(
        &scene,
        &TriangleParams {
            max_leaves: Some(500),
            ..TriangleParams::default()
        },
    )
    .unwrap();
    bounded.validate().unwrap();
    // The bound is on the stored (gray) leaves.
    assert!(bounded.gray_count() <= 500, "{}", bounded.gray_count());
    assert!(bounded.gray_count() < free.gray_count());
    // Still a correct triangle octree: every leaf lists exactly the
    // triangles that meet it (the brute-force oracle).
    for leaf in bounded.leaves() {
        let b = bounded.root().cell_bounds(leaf.key);
        let center = (b.min.as_dvec3() + b.max.as_dvec3()) / 2.0;
        let half = (b.max.as_dvec3() - b.min.as_dvec3()) / 2.0 + f64::from(scene.eps());
        let expected: Vec<u32> = (0..scene.triangles().len() as u32)
            .filter(|&t| {
                octree_core::predicates::triangle_box_overlap(
                    scene.triangle(t as usize).map(glam::Vec3::as_dvec3),
                    center,
                    half,
                )
            })
            .collect();
        let got = leaf.gray.map_or(&[][..], |g| bounded.payload(g));
        assert_eq!(got, &expected[..], "{:?}", leaf.key);
    }
    // Threads do not change it.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let again = one.install(|| {
        LinearOctree::build_triangles(
            &scene,
            &TriangleParams {
                max_leaves: Some(500),
                parallel_threshold: 0,
                ..TriangleParams::default()
            },
        )
        .unwrap()
    });
    assert_eq!(again, bounded);
}

#[test]
fn a_far_triangle_that_rounds_away_does_not_move_the_frame() {
    // Found by fuzzing (a navmesh with one vertex moved 2.2e8 m away): the
    // origin was the centre of every finite triangle, the far one was then
    // dropped as zero-area in f32, and the kept navmesh sat 1.1e8 m from
    // the origin, flattened to f32 steps of 8 m.
    let mut b = SceneBuilder::new("far", UpAxis::Y);
    let o = b.add_object("floor");
    let near = [
        DVec3::new(0.0, 0.25, 0.0),
        DVec3::new(3.0, 0.5, 0.0),
        DVec3::new(0.0, 0.75, 3.0),
    ];
    let base = b.add_vertices(near).unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    let far = b
        .add_vertices([
            DVec3::new(0.0, 2.2e8, 0.0),
            DVec3::new(0.0, 2.2e8, 1e-9),
            DVec3::new(1e-9, 2.2e8, 0.0),
        ])
        .unwrap();
    b.add_triangle(o, [far, far + 1, far + 2]);
    let scene = b.build().unwrap();
    assert_eq!(scene.triangles().len(), 1);
    assert_eq!(scene.dropped().zero_area, 1);
    for (i, p) in scene.triangle(0).iter().enumerate() {
        assert!(scene.to_world(*p).distance(near[i]) < 1e-6, "{p}");
    }
    assert!(scene.origin().length() < 10.0, "{}", scene.origin());
}
