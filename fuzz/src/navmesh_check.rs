//! The `navmesh_api` target's check (apart from `checks.rs`, which holds
//! the others): the walker's navigation mesh on arbitrary small triangle
//! sets. `tests/tests/fuzz_inputs.rs` includes this file as it includes
//! `checks.rs`.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::{BuildLimits, LinearOctree, SceneBuilder, TriangleParams, UpAxis};
use planner::Status;
use planner::forbidden::ForbiddenSet;
use planner::surface::SurfaceModel;
use planner::{Character, Role};

/// The walker's and the crawler's navigation meshes on arbitrary small
/// triangle sets. The walker's: Recast's pipeline (through `rerecast`) must return a mesh or a typed error, the
/// mesh's polygons must be convex with symmetric links, a found path must
/// be finite with its length the sum of its legs, and the path laid on
/// the faces (`SurfaceModel::drape`, by the edge walk and by the BVH
/// alone) may fail the body check only by a collision (every waypoint on
/// an allowed face, every link within the step), and laid with its
/// corners moved (`SurfaceModel::lay_checked`) it passes the check; an
/// input of odd length
/// turns the walker's `recast_filters` on (for the graph the drape lays
/// on). The crawler's: see [`crawler_mesh`].
///
/// Input layout: bytes 1-3 the size (0.1 m + b / 64 m each), 4 the step
/// (b / 255 m), 5 the slope (b / 255 * 1.5 rad), 6-17 six little-endian
/// `u16` for start and goal (each coordinate -1 m + 12 m * u / 65535),
/// 18 the snap distance (b / 64 m), byte 0 the number of extra triangles
/// (mod 25) that follow from byte 19, nine `u16` each (x and z over
/// -1..11 m, y over -1..5 m), on a 10 m floor.
pub fn navmesh_api(data: &[u8]) {
    let Some(scene) = navmesh_scene(data) else {
        return;
    };
    walker_mesh(&scene, data);
    crawler_mesh(&scene, data);
}

/// The size, start and goal of `navmesh_api`'s input.
fn character_and_ends(
    scene: &octree_core::Scene,
    data: &[u8],
    role: Role,
) -> (Character, Vec3, Vec3) {
    let byte = |i: usize| f32::from(data.get(i).copied().unwrap_or(0));
    let size = Vec3::new(byte(1), byte(2), byte(3)) / 64.0 + 0.1;
    let local = |i: usize| {
        scene.to_local(DVec3::new(
            -1.0 + 12.0 * word_at(data, i),
            -1.0 + 6.0 * word_at(data, i + 2),
            -1.0 + 12.0 * word_at(data, i + 4),
        ))
    };
    (Character::new("c", role, size), local(6), local(12))
}

/// The crawler's navigation mesh on the same scene (the input's size): a
/// path it gives is finite, its length the sum of its legs, one face per
/// waypoint, and it may fail the body check only by a collision (the
/// planner then answers with the graph).
fn crawler_mesh(scene: &Arc<octree_core::Scene>, data: &[u8]) {
    let (crawler, start, goal) = character_and_ends(scene, data, Role::Crawl);
    let Ok(tree) = LinearOctree::build_triangles(scene, &TriangleParams::default()) else {
        return;
    };
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let forbidden = ForbiddenSet::resolve(scene, &[]);
    let Ok(model) = SurfaceModel::build(scene, tree, &crawler, &forbidden, 50_000, &limits) else {
        return;
    };
    let mesh = model.build_crawl_mesh().expect("a crawler has a mesh");
    let options = planner::surface::SurfaceOptions {
        node_budget: 10_000,
        ..planner::surface::SurfaceOptions::default()
    };
    let Some(found) = model.plan_on_crawl_mesh(&mesh, start, goal, &options) else {
        return;
    };
    assert_eq!(found.status, Status::Found);
    assert_eq!(found.waypoints.len(), found.faces.len());
    assert!(found.waypoints.iter().all(|p| p.is_finite()));
    assert_length_is_its_legs(&found);
    match model.check_path(&found) {
        Ok(()) | Err(planner::surface::PathFault::Collision { .. }) => {}
        Err(fault) => panic!("a crawler's mesh path fails its check: {fault}"),
    }
}

/// The walker's part of `navmesh_api`.
fn walker_mesh(scene: &Arc<octree_core::Scene>, data: &[u8]) {
    use planner::navmesh::WalkMesh;
    let byte = |i: usize| f32::from(data.get(i).copied().unwrap_or(0));
    let size = Vec3::new(byte(1), byte(2), byte(3)) / 64.0 + 0.1;
    let mut walker = Character::new("w", Role::Walk, size);
    walker.max_step = byte(4) / 255.0;
    walker.max_slope_rad = byte(5) / 255.0 * 1.5;
    walker.recast_filters = data.len() % 2 == 1;
    let forbidden = ForbiddenSet::resolve(scene, &[]);
    let Ok(mesh) = WalkMesh::build(scene, &walker, &forbidden) else {
        return;
    };
    check_polygons(&mesh, false);
    let (_, start, goal) = character_and_ends(scene, data, Role::Walk);
    // The same in tiles of 4 to 51 cells, joined across their edges
    // (where the tiles split an edge, its two sides' corners meet in the
    // ground plane, at heights of their own).
    if let Ok(params) = planner::navmesh::NavmeshParams::for_character(&walker) {
        let tile = 4 + (data.len() % 48) as u16;
        if let Ok(tiled) = WalkMesh::build_tiled(scene, &params, &forbidden, tile) {
            check_polygons(&tiled, true);
            let found = tiled.find_path(start, goal, byte(18) / 64.0, 10_000);
            assert!(found.waypoints.iter().all(|p| p.is_finite()));
            if found.status == Status::Found {
                assert_length_is_its_legs(&found);
            }
        }
    }
    let found = mesh.find_path(start, goal, byte(18) / 64.0, 10_000);
    assert!(found.waypoints.iter().all(|p| p.is_finite()));
    if found.status != Status::Found {
        return;
    }
    assert_length_is_its_legs(&found);
    let Ok(tree) = LinearOctree::build_triangles(scene, &TriangleParams::default()) else {
        return;
    };
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let Ok(mut model) = SurfaceModel::build(scene, tree, &walker, &forbidden, 50_000, &limits)
    else {
        return;
    };
    model.prepare_drape();
    for walk in [true, false] {
        if let Some(laid) = model.drape_with(&found.waypoints, walk) {
            assert!(laid.waypoints.iter().all(|p| p.is_finite()));
            match model.check_path(&laid) {
                Ok(()) | Err(planner::surface::PathFault::Collision { .. }) => {}
                Err(fault) => panic!(
                    "a laid path (walk {walk}) fails its check: {fault}\n{:?}\n{:?}\n{:?}\nfrom {:?}\nwalker {:?}",
                    laid.waypoints, laid.links, laid.faces, found.waypoints, walker
                ),
            }
        }
    }
    // Laid with its corners moved where the box meets a triangle (out of
    // their bends, then off walls): what comes back is finite, its length
    // its legs', and passes the check.
    if let Some((laid, _)) = model.lay_checked(&found.waypoints, 0.05, 10) {
        assert!(laid.waypoints.iter().all(|p| p.is_finite()));
        assert_length_is_its_legs(&laid);
        if let Err(fault) = model.check_path(&laid) {
            panic!("lay_checked returned a path failing its check: {fault}");
        }
    }
}

/// A found path's length is the sum of its legs.
fn assert_length_is_its_legs(found: &planner::Answer) {
    let sum: f64 = found
        .waypoints
        .windows(2)
        .map(|w| w[0].as_dvec3().distance(w[1].as_dvec3()))
        .sum();
    let length = found.length.expect("a found path has a length");
    assert!(
        (sum - length).abs() <= 1e-9 * length.max(1.0),
        "{sum} {length}"
    );
}

/// The `i`-th and next byte of `data` as a little-endian `u16` over
/// 65,535 (missing bytes read as zero).
fn word_at(data: &[u8], i: usize) -> f64 {
    let lo = data.get(i).copied().unwrap_or(0);
    let hi = data.get(i + 1).copied().unwrap_or(0);
    f64::from(u16::from_le_bytes([lo, hi])) / 65535.0
}

/// `navmesh_api`'s scene: a 10 m floor and the input's extra triangles.
fn navmesh_scene(data: &[u8]) -> Option<Arc<octree_core::Scene>> {
    let mut b = SceneBuilder::new("fuzz", UpAxis::Y);
    b.add_box(
        "floor",
        DVec3::new(0.0, -0.2, 0.0),
        DVec3::new(10.0, 0.0, 10.0),
    )
    .ok()?;
    let extra = b.add_object("extra");
    let count = usize::from(data.first().copied().unwrap_or(0)) % 25;
    for t in 0..count {
        let at = 19 + 18 * t;
        let corner = |k: usize| {
            let p = at + 6 * k;
            DVec3::new(
                -1.0 + 12.0 * word_at(data, p),
                -1.0 + 6.0 * word_at(data, p + 2),
                -1.0 + 12.0 * word_at(data, p + 4),
            )
        };
        let base = b.add_vertices([corner(0), corner(1), corner(2)]).ok()?;
        b.add_triangle(extra, [base, base + 1, base + 2]);
    }
    b.build().ok().map(Arc::new)
}

/// Every polygon of `mesh` has 3 or more corners and shares the edge it
/// links across with the polygon there: the same corners, or with
/// `ground_plane` the same corners' x and z.
fn check_polygons(mesh: &planner::navmesh::WalkMesh, ground_plane: bool) {
    let flat = |v: Vec3| {
        if ground_plane {
            Vec3::new(v.x, 0.0, v.z)
        } else {
            v
        }
    };
    for p in 0..mesh.polygon_count() {
        let ring: Vec<Vec3> = mesh.polygon(p).map(flat).collect();
        let n = ring.len();
        assert!(n >= 3, "polygon {p} has {n} corners");
        for (k, q) in mesh.neighbours(p).enumerate() {
            let Some(q) = q else { continue };
            let back: Vec<Vec3> = mesh.polygon(q as usize).map(flat).collect();
            let (a, c) = (ring[k], ring[(k + 1) % n]);
            assert!(
                back.contains(&a) && back.contains(&c),
                "polygons {p} and {q} do not share the edge {a} {c}"
            );
        }
    }
}
