//! The navigation mesh on generated rooms against analytic answers: paths
//! round a block and through a bent corridor, clearance from walls, the
//! mesh's own invariants, and ends off the mesh.

use glam::{DVec3, Vec2, Vec3};
use octree_core::{Scene, SceneBuilder, UpAxis};

use super::*;
use crate::character::Role;
use crate::outcome::{Reason, Status};

/// A walker 0.6 m across and 1.8 m tall that steps 0.3 m.
fn walker() -> Character {
    let mut c = Character::new("w", Role::Walk, Vec3::new(0.6, 1.8, 0.6));
    c.radius = Some(0.3);
    c.max_step = 0.3;
    c.max_slope_rad = 45f32.to_radians();
    c
}

/// A 20 m square floor, 0.2 m thick with its top at y = 0, and `boxes`.
fn room(boxes: &[(DVec3, DVec3)]) -> Scene {
    let mut b = SceneBuilder::new("room", UpAxis::Y);
    b.add_box(
        "floor",
        DVec3::new(-10.0, -0.2, -10.0),
        DVec3::new(10.0, 0.0, 10.0),
    )
    .unwrap();
    for (i, &(lo, hi)) in boxes.iter().enumerate() {
        b.add_box(&format!("box{i}"), lo, hi).unwrap();
    }
    b.build().unwrap()
}

/// Where the scene frame's origin lies in the local frame (the frame of
/// the mesh and its queries).
fn origin(scene: &Scene) -> Vec3 {
    scene.to_local(DVec3::ZERO)
}

fn mesh(scene: &Scene) -> WalkMesh {
    WalkMesh::build(scene, &walker(), &ForbiddenSet::resolve(scene, &[])).unwrap()
}

/// Whether a mesh height `h` above the ground's is the ground's: Recast's
/// heights lie up to two cells (0.1 m each here) above it.
fn on_ground(h: f32) -> bool {
    (-1e-4..=0.2 + 1e-4).contains(&h)
}

/// The least clearance from a wall a path keeps: the radius (0.3 m) less
/// Recast's contour simplification (1.3 cells of 0.15 m), which cuts the
/// eroded corners.
const CLEAR: f32 = 0.3 - 1.3 * 0.15;

/// The xz distance from `q` to the box `lo..hi` (0 inside).
fn distance_to_box(q: Vec2, lo: Vec2, hi: Vec2) -> f32 {
    (lo - q).max(q - hi).max(Vec2::ZERO).length()
}

/// The least xz distance from the polyline to the box, sampled every
/// centimetre.
fn clearance(points: &[Vec3], lo: Vec2, hi: Vec2) -> f32 {
    let mut least = f32::INFINITY;
    for w in points.windows(2) {
        let steps = (w[0].distance(w[1]) / 0.01).ceil().max(1.0) as usize;
        for i in 0..=steps {
            let q = w[0].lerp(w[1], i as f32 / steps as f32);
            least = least.min(distance_to_box(xz(q), lo, hi));
        }
    }
    least
}

#[test]
fn polygons_are_convex_and_links_are_symmetric() {
    let scene = room(&[(DVec3::new(-2.0, 0.0, -2.0), DVec3::new(2.0, 3.0, 2.0))]);
    let m = mesh(&scene);
    assert!(m.polygon_count() > 1, "{:?}", m.stats());
    assert_eq!(m.stats().polygons, m.polygon_count());
    for p in 0..m.polygon_count() {
        let ring: Vec<Vec2> = m.polygon(p).map(xz).collect();
        let n = ring.len();
        assert!((3..=6).contains(&n));
        for k in 0..n {
            let (a, b, c) = (ring[k], ring[(k + 1) % n], ring[(k + 2) % n]);
            assert!(
                (b - a).perp_dot(c - b) >= -1e-4,
                "polygon {p} is not convex"
            );
        }
        let corners: Vec<Vec3> = m.polygon(p).collect();
        for (k, q) in m.neighbours(p).enumerate() {
            let Some(q) = q else { continue };
            // The neighbour lists this polygon across the same edge,
            // walked the other way.
            let back = m.slot_to(q as usize, p as u32).unwrap();
            let (a, b) = m.edge(q as usize, back);
            assert_eq!((a, b), (corners[(k + 1) % n], corners[k]), "{p} - {q}");
        }
        // The ground is the floor's top or the block's.
        let o = origin(&scene);
        for t in m.detail_triangles(p) {
            for v in t {
                let h = v.y - o.y;
                assert!(on_ground(h) || on_ground(h - 3.0), "{v}");
            }
        }
    }
}

/// The room in tiles of 32 cells (5 x 5 tiles of 4.8 m): polygons
/// convex (with corners added where the tile edges were split), links
/// both ways over the same edge in the ground plane, and the way round
/// the block as the one tile's.
#[test]
fn tiles_join_into_one_mesh() {
    let (lo, hi) = (DVec3::new(-2.0, 0.0, -2.0), DVec3::new(2.0, 3.0, 2.0));
    let scene = room(&[(lo, hi)]);
    let params = NavmeshParams::for_character(&walker()).unwrap();
    let none = ForbiddenSet::resolve(&scene, &[]);
    let m = WalkMesh::build_tiled(&scene, &params, &none, 32).unwrap();
    let solo = mesh(&scene);
    assert!(m.polygon_count() > solo.polygon_count(), "{:?}", m.stats());
    for p in 0..m.polygon_count() {
        let ring: Vec<Vec2> = m.polygon(p).map(xz).collect();
        let n = ring.len();
        for k in 0..n {
            let (a, b, c) = (ring[k], ring[(k + 1) % n], ring[(k + 2) % n]);
            assert!(
                (b - a).perp_dot(c - b) >= -1e-4,
                "polygon {p} is not convex"
            );
        }
        for (k, q) in m.neighbours(p).enumerate() {
            let Some(q) = q else { continue };
            let back = m.slot_to(q as usize, p as u32).unwrap();
            let (a, b) = m.edge(q as usize, back);
            assert_eq!((xz(a), xz(b)), (ring[(k + 1) % n], ring[k]), "{p} - {q}");
        }
    }
    let o = origin(&scene);
    let (start, goal) = (o + Vec3::new(-8.0, 0.0, 0.0), o + Vec3::new(8.0, 0.0, 0.0));
    let path = m.find_path(start, goal, 0.5, 10_000);
    let one = solo.find_path(start, goal, 0.5, 10_000);
    assert_eq!(path.status, Status::Found, "{path:?}");
    // Round the block grown by `r`, corner to corner; the path keeps at
    // least `CLEAR` and is near the one tile's.
    let taut = |r: f64| 2.0 * (6.0 - r).hypot(2.0 + r) + 4.0 + 2.0 * r;
    let len = path.length.unwrap();
    assert!(
        len >= taut(f64::from(CLEAR)) && len <= taut(0.3) * 1.04,
        "{len} against {}",
        taut(0.3)
    );
    assert!((len - one.length.unwrap()).abs() < 0.1, "{path:?} {one:?}");
    let (blo, bhi) = (xz(o) + Vec2::new(-2.0, -2.0), xz(o) + Vec2::new(2.0, 2.0));
    assert!(clearance(&path.waypoints, blo, bhi) >= CLEAR, "{path:?}");
}

/// A tile wider than the scene is cut to the scene (a heightfield holds a
/// column a cell: 65,535 cells a side would ask for tens of gigabytes);
/// tiles of no cells are refused.
#[test]
fn a_tile_wider_than_the_scene_is_the_scene() {
    let scene = room(&[]);
    let params = NavmeshParams::for_character(&walker()).unwrap();
    let none = ForbiddenSet::resolve(&scene, &[]);
    let wide = WalkMesh::build_tiled(&scene, &params, &none, u16::MAX).unwrap();
    assert!(wide.polygon_count() > 0);
    let err = WalkMesh::build_tiled(&scene, &params, &none, 0).unwrap_err();
    assert!(matches!(err, NavmeshError::BadParams(_)), "{err}");
}

#[test]
fn a_path_goes_round_a_block_with_the_radius_clear() {
    let (lo, hi) = (DVec3::new(-2.0, 0.0, -2.0), DVec3::new(2.0, 3.0, 2.0));
    let scene = room(&[(lo, hi)]);
    let m = mesh(&scene);
    let o = origin(&scene);
    let (start, goal) = (o + Vec3::new(-8.0, 0.0, 0.0), o + Vec3::new(8.0, 0.0, 0.0));
    let path = m.find_path(start, goal, 0.5, 10_000);
    assert_eq!(path.status, Status::Found, "{path:?}");
    let len = path.length.unwrap();
    // Round the block grown by the radius (0.3), corner to corner:
    // 2 sqrt(5.7^2 + 2.3^2) + 4.6. Recast's voxels keep a little more
    // clearance than the radius.
    let taut = 2.0 * (5.7f64.hypot(2.3)) + 4.6;
    assert!(
        len >= taut - 0.05 && len <= taut * 1.04,
        "{len} against {taut}"
    );
    let (blo, bhi) = (xz(o) + Vec2::new(-2.0, -2.0), xz(o) + Vec2::new(2.0, 2.0));
    assert!(clearance(&path.waypoints, blo, bhi) >= CLEAR, "{path:?}");
    for p in &path.waypoints {
        assert!(on_ground(p.y - o.y), "{p} off the floor");
    }
    assert_eq!(path.waypoints.first().map(|p| xz(*p)), Some(xz(start)));
    assert_eq!(path.waypoints.last().map(|p| xz(*p)), Some(xz(goal)));
    let sum: f64 = path
        .waypoints
        .windows(2)
        .map(|w| w[0].as_dvec3().distance(w[1].as_dvec3()))
        .sum();
    assert!((sum - len).abs() < 1e-9);
    // In the open, a straight line: two waypoints.
    let (a, b) = (
        o + Vec3::new(-8.0, 0.0, -6.0),
        o + Vec3::new(8.0, 0.0, -6.0),
    );
    let straight = m.find_path(a, b, 0.5, 10_000);
    assert_eq!(straight.status, Status::Found);
    assert_eq!(straight.waypoints.len(), 2, "{straight:?}");
    assert!((straight.length.unwrap() - 16.0).abs() < 1e-3);
}

#[test]
fn a_bent_corridor_bends_at_its_inner_corner() {
    // Walls leave an L: along z at x in [-9, -6], then along x at z in
    // [6, 9]; the inner corner's wall block is [-6, 6] x [-10, 6].
    let wall =
        |x0: f64, z0: f64, x1: f64, z1: f64| (DVec3::new(x0, 0.0, z0), DVec3::new(x1, 2.5, z1));
    let scene = room(&[wall(-6.0, -10.0, 10.0, 6.0)]);
    let m = mesh(&scene);
    let o = origin(&scene);
    let (start, goal) = (o + Vec3::new(-7.5, 0.0, -8.0), o + Vec3::new(8.0, 0.0, 7.5));
    let path = m.find_path(start, goal, 0.5, 10_000);
    assert_eq!(path.status, Status::Found, "{path:?}");
    // It bends at the corner (-6, 6) grown by the radius, (-6.3, 6.3):
    // once, or twice where the contour's simplification cut it off.
    let n = path.waypoints.len();
    assert!((3..=4).contains(&n), "{path:?}");
    for p in &path.waypoints[1..n - 1] {
        let bend = xz(*p - o);
        assert!(bend.distance(Vec2::new(-6.3, 6.3)) < 1.0, "{bend}");
    }
    let corner = Vec2::new(-6.3, 6.3);
    let taut = f64::from(Vec2::new(-7.5, -8.0).distance(corner))
        + f64::from(corner.distance(Vec2::new(8.0, 7.5)));
    let len = path.length.unwrap();
    assert!(
        len >= taut - 0.05 && len <= taut * 1.02,
        "{len} against {taut}"
    );
    let (blo, bhi) = (xz(o) + Vec2::new(-6.0, -10.0), xz(o) + Vec2::new(10.0, 6.0));
    assert!(clearance(&path.waypoints, blo, bhi) >= CLEAR, "{path:?}");
}

#[test]
fn ends_off_the_mesh_are_blocked_and_near_ones_snap() {
    let scene = room(&[(DVec3::new(-2.0, 0.0, -2.0), DVec3::new(2.0, 3.0, 2.0))]);
    let m = mesh(&scene);
    let o = origin(&scene);
    // Above the floor by 0.5 m: on it, moved down to the mesh.
    let at = m.locate(o + Vec3::new(5.0, 0.5, 5.0), 1.0).unwrap();
    assert!(on_ground(at.point.y - o.y), "{at:?}");
    assert!(
        (at.distance - (0.5 - (at.point.y - o.y))).abs() < 1e-4,
        "{at:?}"
    );
    // Outside the room, or far below it.
    assert_eq!(m.locate(o + Vec3::new(30.0, 0.0, 0.0), 1.0), None);
    assert_eq!(m.locate(o + Vec3::new(5.0, -20.0, 5.0), 1.0), None);
    let blocked = m.find_path(o + Vec3::new(30.0, 0.0, 0.0), o, 1.0, 100);
    assert_eq!(
        (blocked.status, blocked.reason),
        (Status::StartBlocked, Some(Reason::OffSurface))
    );
    let nan = Vec3::new(5.0, f32::NAN, 5.0);
    let blocked = m.find_path(o + Vec3::new(5.0, 0.0, 5.0), nan, 1.0, 100);
    assert_eq!(blocked.status, Status::GoalBlocked);
    // The block's top (4 m across) is a separate island: no path to it.
    let top = o + Vec3::new(0.0, 3.0, 0.0);
    let on_top = m.locate(top, 0.5).unwrap();
    assert!(on_ground(on_top.point.y - top.y), "{on_top:?}");
    let apart = m.find_path(o + Vec3::new(5.0, 0.0, 5.0), top, 0.5, 10_000);
    assert_eq!(apart.status, Status::Unreachable);
}

#[test]
fn forbidden_ground_gives_no_polygons() {
    let scene = room(&[]);
    let mut forbidden = ForbiddenSet::resolve(&scene, &["floor".to_owned()]);
    assert!(forbidden.warnings.is_empty());
    let m = WalkMesh::build(&scene, &walker(), &forbidden).unwrap();
    assert_eq!(m.polygon_count(), 0);
    assert_eq!(m.locate(origin(&scene), 1.0), None);
    forbidden.objects.fill(false);
    let m = WalkMesh::build(&scene, &walker(), &forbidden).unwrap();
    assert!(m.polygon_count() > 0);
}

/// A change that breaks a saved mesh (given its polygon count).
type Damage = fn(&mut RawWalkMesh, u32);

#[test]
fn a_saved_mesh_answers_as_built_and_broken_ones_are_refused() {
    let scene = room(&[(DVec3::new(-2.0, 0.0, -2.0), DVec3::new(2.0, 3.0, 2.0))]);
    let m = mesh(&scene);
    let raw = m.to_raw();
    let back = WalkMesh::from_raw(raw.clone()).unwrap();
    assert_eq!(back.to_raw(), raw);
    assert_eq!(back.stats(), m.stats());
    let o = origin(&scene);
    let (s, g) = (o + Vec3::new(-6.0, 0.0, 0.5), o + Vec3::new(6.0, 0.0, -0.5));
    let (a, b) = (
        m.find_path(s, g, 0.5, 1000),
        back.find_path(s, g, 0.5, 1000),
    );
    assert_eq!(a.status, Status::Found);
    assert_eq!(a.waypoints, b.waypoints);
    // Each kind of damage, named.
    let p = raw.start.len() as u32 - 1;
    let broken: [(&str, Damage); 7] = [
        ("polygon rows", |r, _| r.start[1] = r.start[0] + 2),
        ("not finite", |r, _| r.vertices[0][1] = f32::NAN),
        ("corner that does not exist", |r, _| {
            r.corners[0] = u32::MAX - 1;
        }),
        ("links do not match", |r, _| {
            r.links.pop();
        }),
        ("does not link back", |r, p| r.links[0] = p),
        ("detail rows", |r, _| r.detail_start.push(0)),
        ("not finite and positive", |r, _| r.params.cell_size = 0.0),
    ];
    for (what, damage) in broken {
        let mut bad = raw.clone();
        damage(&mut bad, p);
        let e = WalkMesh::from_raw(bad).err().unwrap().to_string();
        assert!(e.contains(what), "{what}: {e}");
    }
}

#[test]
fn ends_on_two_islands_are_unreachable_without_a_search() {
    // A wall across the whole room, 3 m high: two islands.
    let scene = room(&[(DVec3::new(-10.0, 0.0, -0.5), DVec3::new(10.0, 3.0, 0.5))]);
    let m = mesh(&scene);
    let o = origin(&scene);
    let (north, north2, south) = (
        o + Vec3::new(-5.0, 0.0, 5.0),
        o + Vec3::new(5.0, 0.0, 5.0),
        o + Vec3::new(0.0, 0.0, -5.0),
    );
    let across = m.find_path(north, south, 1.0, 100_000);
    assert_eq!(across.status, Status::Unreachable);
    assert_eq!(across.expanded, 0, "no polygon expanded");
    // On one island the search runs as before.
    let along = m.find_path(north, north2, 1.0, 100_000);
    assert_eq!(along.status, Status::Found);
    assert!(along.expanded > 0);
    assert!(
        (along.length.unwrap() - 10.0).abs() < 0.05,
        "{:?}",
        along.length
    );
}
