//! A walker's `recast_filters` option (Recast's walkability filters and
//! erosion in the surface graph): off, the lifted box alone decides, so a
//! walker crosses a beam narrower than itself and walks a valley between
//! slopes too steep to stand on; on, neither (a ledge and a steep face lie
//! within reach of the feet), while open ground answers as before. The
//! profile key parses.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::{LinearOctree, Scene, SceneBuilder, TriangleParams, UpAxis};
use planner::forbidden::ForbiddenSet;
use planner::surface::{DEFAULT_MAX_NODES, SurfaceModel, SurfaceOptions};
use planner::{Answer, Status};
use planner::{Character, Profiles, Role};

fn walker(filters: bool) -> Character {
    let mut c = Character::new("walker", Role::Walk, Vec3::new(0.6, 1.8, 0.6));
    c.max_step = 0.3;
    c.max_slope_rad = 45f32.to_radians();
    c.recast_filters = filters;
    c
}

fn plan(scene: &Arc<Scene>, filters: bool, s: [f64; 3], g: [f64; 3]) -> Answer {
    let tree = LinearOctree::build_triangles(scene, &TriangleParams::default()).unwrap();
    let model = SurfaceModel::build(
        scene,
        tree,
        &walker(filters),
        &ForbiddenSet::resolve(scene, &[]),
        DEFAULT_MAX_NODES,
        &octree_core::BuildLimits::default(),
    )
    .unwrap();
    let answer = model.plan(
        scene.to_local(DVec3::from(s)),
        scene.to_local(DVec3::from(g)),
        &SurfaceOptions::default(),
    );
    if answer.status == Status::Found {
        model.check_path(&answer).unwrap();
    }
    answer
}

/// A quad with corners `c` in order, wound to face up.
fn quad(b: &mut SceneBuilder, name: &str, c: [[f64; 3]; 4]) {
    let o = b.add_object(name);
    let base = b.add_vertices(c.map(DVec3::from)).unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 2, base + 3]);
}

/// Two platforms 2 m up joined by a beam 0.2 m wide (the walker is 0.6 m
/// across), over a floor.
fn beam() -> Scene {
    let mut b = SceneBuilder::new("beam", UpAxis::Y);
    let boxes = [
        ("floor", [-8.0, -0.2, -4.0], [8.0, 0.0, 4.0]),
        ("west", [-6.0, 0.0, -3.0], [-2.0, 2.0, 3.0]),
        ("east", [2.0, 0.0, -3.0], [6.0, 2.0, 3.0]),
        ("beam", [-2.0, 1.8, -0.1], [2.0, 2.0, 0.1]),
    ];
    for (name, lo, hi) in boxes {
        b.add_box(name, DVec3::from(lo), DVec3::from(hi)).unwrap();
    }
    b.build().unwrap()
}

/// A floor strip 0.2 m wide between two slopes of 55 degrees (steeper
/// than the walker's 45), which rise under the box's edges less than its
/// lift.
fn valley() -> Scene {
    let mut b = SceneBuilder::new("valley", UpAxis::Y);
    let (w, run) = (0.1, 1.5);
    let rise = run * 55f64.to_radians().tan();
    quad(
        &mut b,
        "floor",
        [
            [-6.0, 0.0, -w],
            [-6.0, 0.0, w],
            [6.0, 0.0, w],
            [6.0, 0.0, -w],
        ],
    );
    quad(
        &mut b,
        "north",
        [
            [-6.0, 0.0, w],
            [-6.0, rise, w + run],
            [6.0, rise, w + run],
            [6.0, 0.0, w],
        ],
    );
    quad(
        &mut b,
        "south",
        [
            [-6.0, rise, -w - run],
            [-6.0, 0.0, -w],
            [6.0, 0.0, -w],
            [6.0, rise, -w - run],
        ],
    );
    b.build().unwrap()
}

#[test]
fn the_filters_keep_walkers_off_ledges_and_steep_feet() {
    for (name, scene, s, g) in [
        ("beam", Arc::new(beam()), [-4.0, 2.0, 0.0], [4.0, 2.0, 0.0]),
        (
            "valley",
            Arc::new(valley()),
            [-5.0, 0.0, 0.0],
            [5.0, 0.0, 0.0],
        ),
    ] {
        let plain = plan(&scene, false, s, g);
        assert_eq!(plain.status, Status::Found, "{name} without filters");
        let filtered = plan(&scene, true, s, g);
        assert_ne!(filtered.status, Status::Found, "{name} with filters");
    }
    // Open ground: the same answer either way.
    let mut b = SceneBuilder::new("open", UpAxis::Y);
    b.add_box(
        "floor",
        DVec3::new(-6.0, -0.2, -6.0),
        DVec3::new(6.0, 0.0, 6.0),
    )
    .unwrap();
    b.add_box(
        "block",
        DVec3::new(-1.0, 0.0, -1.0),
        DVec3::new(1.0, 2.0, 1.0),
    )
    .unwrap();
    let open = Arc::new(b.build().unwrap());
    let (s, g) = ([-4.0, 0.0, 0.3], [4.0, 0.0, -0.3]);
    let (plain, filtered) = (plan(&open, false, s, g), plan(&open, true, s, g));
    assert_eq!(filtered.status, Status::Found);
    assert_eq!(filtered.waypoints, plain.waypoints);
}

#[test]
fn the_profile_key_turns_the_filters_on() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.toml");
    std::fs::write(
        &path,
        "[characters.a]\nrole = \"walk\"\nsize = [1, 2, 1]\nrecast_filters = true\n\
         [characters.b]\nrole = \"walk\"\nsize = [1, 2, 1]\n",
    )
    .unwrap();
    let profiles = Profiles::load(&path).unwrap();
    assert!(profiles.get("a").unwrap().recast_filters);
    assert!(!profiles.get("b").unwrap().recast_filters);
    std::fs::write(
        &path,
        "[characters.a]\nrole = \"walk\"\nsize = [1, 2, 1]\nrecast_filters = 1\n",
    )
    .unwrap();
    let e = Profiles::load(&path).unwrap_err().to_string();
    assert!(e.contains("p.toml") && e.contains("recast_filters"), "{e}");
}
