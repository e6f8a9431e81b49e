//! Laying walkers' polylines onto the faces: the edge walk that
//! [`SurfaceModel::prepare_drape`] enables against the BVH drape it
//! replaces, on rolling ground of many small faces, a second object's
//! floor meeting it at an unwelded seam, a low platform (ground over
//! ground, which the walker climbs onto) and a block a step high.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod rng;

use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::{LinearOctree, Scene, SceneBuilder, TriangleParams, UpAxis};
use planner::forbidden::ForbiddenSet;
use planner::surface::{DEFAULT_MAX_NODES, SurfaceModel};
use planner::{Character, Role};
use rng::Rng;

/// The rolling ground's height at `(x, z)`: gentle bumps (under 10°).
fn bump(x: f64, z: f64) -> f64 {
    0.1 * (0.9 * x).sin() * (0.7 * z).cos()
}

/// Rolling ground over `x0..x0 + 8`, `z 0..8` in cells of 0.5 m (two
/// triangles each), as its own object.
fn ground(b: &mut SceneBuilder, name: &str, x0: f64) {
    let o = b.add_object(name);
    let n = 16u32;
    let at = |i: u32, j: u32| {
        let (x, z) = (x0 + 0.5 * f64::from(i), 0.5 * f64::from(j));
        DVec3::new(x, bump(x, z), z)
    };
    let base = b
        .add_vertices((0..=n).flat_map(|j| (0..=n).map(move |i| at(i, j))))
        .unwrap();
    let v = |i: u32, j: u32| base + j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            // Counter-clockwise seen from above (+y).
            b.add_triangle(o, [v(i, j), v(i, j + 1), v(i + 1, j + 1)]);
            b.add_triangle(o, [v(i, j), v(i + 1, j + 1), v(i + 1, j)]);
        }
    }
}

/// Two grounds meeting at x = 8 (the same heights, separate vertices), a
/// platform 0.15 m high and a block 0.28 m high (under the step, below
/// the lifted box) on the first.
fn scene() -> Scene {
    let mut b = SceneBuilder::new("drape", UpAxis::Y);
    ground(&mut b, "west", 0.0);
    ground(&mut b, "east", 8.0);
    b.add_box(
        "platform",
        DVec3::new(2.0, -0.5, 2.0),
        DVec3::new(3.5, 0.15, 3.0),
    )
    .unwrap();
    b.add_box(
        "block",
        DVec3::new(5.0, -0.5, 5.0),
        DVec3::new(6.0, 0.28, 6.5),
    )
    .unwrap();
    b.build().unwrap()
}

fn walker() -> Character {
    let mut c = Character::new("walker", Role::Walk, Vec3::new(0.4, 1.6, 0.4));
    c.max_step = 0.45;
    c.max_slope_rad = 40f32.to_radians();
    c
}

fn model(scene: &Arc<Scene>) -> SurfaceModel {
    let tree = LinearOctree::build_triangles(scene, &TriangleParams::default()).unwrap();
    SurfaceModel::build(
        scene,
        tree,
        &walker(),
        &ForbiddenSet::resolve(scene, &[]),
        DEFAULT_MAX_NODES,
        &octree_core::BuildLimits::default(),
    )
    .unwrap()
}

/// A random polyline of two to five points over both grounds (local
/// frame), 0.3 m above the ground as a navigation mesh's may be.
fn polyline(scene: &Scene, rng: &mut Rng) -> Vec<Vec3> {
    let n = 2 + (rng.next_u64() % 4) as usize;
    (0..n)
        .map(|_| {
            let (x, z) = (rng.range(0.2, 15.8), rng.range(0.2, 7.8));
            scene.to_local(DVec3::new(x, bump(x, z) + 0.3, z))
        })
        .collect()
}

#[test]
fn the_edge_walk_lays_what_the_bvh_drape_lays() {
    let scene = Arc::new(scene());
    let mut walked = model(&scene);
    assert!(walked.prepare_drape() > 0);
    let plain = model(&scene);
    let mut rng = Rng(16);
    let (mut both, mut over_platform) = (0, 0);
    for case in 0..400 {
        let points = polyline(&scene, &mut rng);
        let by_walk = walked.drape(&points);
        let by_boxes = plain.drape(&points);
        // Without the walk, `drape` is the BVH drape.
        let oracle = walked.drape_with(&points, false);
        assert_eq!(
            by_boxes.as_ref().map(|a| &a.waypoints),
            oracle.as_ref().map(|a| &a.waypoints),
            "case {case}"
        );
        let Some(oracle) = oracle else {
            continue;
        };
        let laid = by_walk.unwrap_or_else(|| panic!("case {case}: the walk lays nothing"));
        let (l, m) = (laid.length.unwrap(), oracle.length.unwrap());
        assert!((l - m).abs() <= 1e-4 * m + 1e-4, "case {case}: {l} vs {m}");
        walked
            .check_path(&laid)
            .unwrap_or_else(|e| panic!("case {case}: {e}"));
        // The same faces where the ground is one sheet; on the platform
        // or the block both climb (links where the ground breaks).
        assert_eq!(laid.links, oracle.links, "case {case}");
        assert_eq!(laid.faces, oracle.faces, "case {case}");
        let objects = scene.triangle_objects();
        if laid
            .faces
            .iter()
            .any(|&f| scene.objects()[objects[f as usize].index()].name == "platform")
        {
            over_platform += 1;
        }
        both += 1;
    }
    assert!(both > 300, "{both} polylines laid");
    assert!(over_platform > 20, "{over_platform} over the platform");
}

/// A ridge across the floor at `x`, `width` wide and `height` high, its
/// two faces too steep to stand on, as its own object.
fn ridge(b: &mut SceneBuilder, name: &str, x: f64, (width, height): (f64, f64)) {
    let o = b.add_object(name);
    let base = b
        .add_vertices([
            DVec3::new(x - 0.5 * width, 0.0, -2.0),
            DVec3::new(x - 0.5 * width, 0.0, 2.0),
            DVec3::new(x, height, -2.0),
            DVec3::new(x, height, 2.0),
            DVec3::new(x + 0.5 * width, 0.0, -2.0),
            DVec3::new(x + 0.5 * width, 0.0, 2.0),
        ])
        .unwrap();
    for t in [[0, 1, 3], [0, 3, 2], [2, 3, 5], [2, 5, 4]] {
        b.add_triangle(o, t.map(|i| base + i));
    }
}

#[test]
fn a_step_link_crosses_ground_too_steep_to_stand_on_within_reach() {
    // The walker reaches 0.2 m and stands on slopes up to 40°; a ridge
    // 0.16 m wide and 0.12 m high slopes 56°. Recast's voxels walk over
    // it (under a step); the laid path steps over it by one link. Three
    // such ridges side by side (0.48 m) are past the reach: not laid.
    // The floor stops at the ridges' feet, as rubble is the ground.
    let mut b = SceneBuilder::new("ridges", UpAxis::Y);
    for (k, (x0, x1)) in [(0.0, 1.92), (2.08, 4.76), (5.24, 8.0)]
        .into_iter()
        .enumerate()
    {
        b.add_box(
            &format!("floor{k}"),
            DVec3::new(x0, -0.2, -2.0),
            DVec3::new(x1, 0.0, 2.0),
        )
        .unwrap();
    }
    ridge(&mut b, "ridge", 2.0, (0.16, 0.12));
    for k in 0..3 {
        ridge(
            &mut b,
            &format!("tooth{k}"),
            4.84 + 0.16 * f64::from(k),
            (0.16, 0.12),
        );
    }
    let scene = Arc::new(b.build().unwrap());
    let mut model = model(&scene);
    model.prepare_drape();
    let at = |x: f64| scene.to_local(DVec3::new(x, 0.1, 0.0));
    let laid = model
        .drape(&[at(0.5), at(3.5)])
        .expect("laid over the ridge");
    model.check_path(&laid).unwrap();
    assert_eq!(laid.links.iter().filter(|&&l| l).count(), 1, "{laid:?}");
    // Over the floor, 3 m, and a link across the ridge's 0.16 m.
    let length = laid.length.unwrap();
    assert!((3.0..3.0 + 1e-3).contains(&length), "{length}");
    assert!(
        model.drape(&[at(3.5), at(6.5)]).is_none(),
        "three ridges are past the reach"
    );
}

#[test]
fn corners_against_a_slanting_wall_move_off_it_as_far_as_the_box_needs() {
    // A wall along x + z = 10 (45 degrees to the box's axes) on a floor;
    // a polyline comes up to it, runs along it 0.25 m off and leaves. The
    // walker's box (0.2 m half width) reaches 0.2 * 2^0.5 = 0.28 m along
    // the wall's normal, so its corners cut the wall along the middle
    // leg; moving each corner out of its bend would move the first
    // towards the wall.
    let mut b = SceneBuilder::new("slant", UpAxis::Y);
    b.add_box(
        "floor",
        DVec3::new(0.0, -0.2, 0.0),
        DVec3::new(10.0, 0.0, 10.0),
    )
    .unwrap();
    let o = b.add_object("wall");
    let base = b
        .add_vertices([
            DVec3::new(3.0, 0.0, 7.0),
            DVec3::new(7.0, 0.0, 3.0),
            DVec3::new(7.0, 3.0, 3.0),
            DVec3::new(3.0, 3.0, 7.0),
        ])
        .unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 2, base + 3]);
    let scene = Arc::new(b.build().unwrap());
    let mut model = model(&scene);
    model.prepare_drape();
    let off = 0.25 * std::f64::consts::SQRT_2;
    let at = |x: f64, z: f64| scene.to_local(DVec3::new(x, 0.1, z));
    let points = [
        at(2.0, 2.0),
        at(4.3, 10.0 - off - 4.3),
        at(5.7, 10.0 - off - 5.7),
        at(7.5, 1.0),
    ];
    let first = model.drape(&points).unwrap();
    assert!(model.check_path(&first).is_err(), "the box meets the wall");
    let (laid, _) = model
        .lay_checked(&points, 0.05, 10)
        .expect("laid clear of the wall");
    model.check_path(&laid).unwrap();
    // The corners moved a few centimetres: hardly longer.
    let (l, m) = (laid.length.unwrap(), first.length.unwrap());
    assert!(l < m * 1.01, "{l} against {m}");
}
