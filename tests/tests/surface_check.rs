//! The independent surface checker (`tests::surface_check`): every walker
//! and crawler path the planner returns on paper scene 2 and on generated
//! scenes passes it, and mutated paths or profiles fail it with the exact
//! failure: a slope limit below the path's faces, an object of the path
//! forbidden, a body taller than the clearance, a waypoint 10 cm off its
//! face, a link higher than the step, a crawler down the buried part of a
//! wall, a wrong length. The generated scenes with one defect each are in
//! `surface_check/failures.rs`.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

#[path = "surface_check/failures.rs"]
mod failures;

use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::{LoadOptions, Scene, SceneBuilder, UpAxis, load};
use planner::Answer as SurfacePath;
use planner::Planner;
use planner::Status;
use planner::surface::SurfaceOptions;
use planner::{Character, Profiles, Role};
use tests::planner;
use tests::surface_check::{
    Checker, PathError, glob, point_triangle_distance, segment_triangle_distance,
    triangle_intersection,
};

fn profiles() -> Profiles {
    tests::profiles()
}

/// The path of `p`'s character from `s` to `g` (local frame).
fn plan(p: &Planner, s: Vec3, g: Vec3, partial: bool) -> SurfacePath {
    let options = SurfaceOptions {
        partial,
        ..SurfaceOptions::default()
    };
    p.surface_model()
        .expect("a surface character")
        .plan(s, g, &options)
}

/// A quad `a b c d`, counter-clockwise seen from its front.
fn quad(b: &mut SceneBuilder, name: &str, corners: [[f64; 3]; 4]) {
    let o = b.add_object(name);
    let base = b.add_vertices(corners.map(DVec3::from)).unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 2, base + 3]);
}

/// A horizontal quad over `x`, `z` at height `y`, facing up.
fn floor(b: &mut SceneBuilder, name: &str, x: [f64; 2], y: f64, z: [f64; 2]) {
    quad(
        b,
        name,
        [
            [x[0], y, z[0]],
            [x[0], y, z[1]],
            [x[1], y, z[1]],
            [x[1], y, z[0]],
        ],
    );
}

fn walker(foot: f32, height: f32, step: f32, slope_deg: f32) -> Character {
    let mut c = Character::new(
        "walker",
        Role::Walk,
        Vec3::new(2.0 * foot, height, 2.0 * foot),
    );
    c.max_step = step;
    c.max_slope_rad = slope_deg.to_radians();
    c
}

fn crawler(size: f32) -> Character {
    Character::new("crawler", Role::Crawl, Vec3::splat(size))
}

/// A found path from `s` to `g` (world frame) that passes the checker.
fn found(scene: &Arc<Scene>, p: &Planner, s: [f64; 3], g: [f64; 3]) -> SurfacePath {
    let path = plan(
        p,
        scene.to_local(DVec3::from(s)),
        scene.to_local(DVec3::from(g)),
        false,
    );
    assert_eq!(path.status, Status::Found, "{s:?} -> {g:?}: {path:?}");
    let checker = Checker::new(scene, p.character());
    checker
        .check(&path)
        .unwrap_or_else(|e| panic!("{s:?} -> {g:?}: {e:?}"));
    path
}

/// A 20-degree ramp between two floors.
fn ramp_scene() -> (Arc<Scene>, f64) {
    let h = 4.0 * 20f64.to_radians().tan();
    let mut b = SceneBuilder::new("ramp", UpAxis::Y);
    floor(&mut b, "low", [-5.0, 0.0], 0.0, [-3.0, 3.0]);
    quad(
        &mut b,
        "ramp",
        [
            [0.0, 0.0, -3.0],
            [0.0, 0.0, 3.0],
            [4.0, h, 3.0],
            [4.0, h, -3.0],
        ],
    );
    floor(&mut b, "high", [4.0, 9.0], h, [-3.0, 3.0]);
    (Arc::new(b.build().unwrap()), h)
}

/// Ten separate steps 0.08 high and 0.4 deep with risers.
fn stairs_scene() -> (Arc<Scene>, f64) {
    let mut b = SceneBuilder::new("stairs", UpAxis::Y);
    floor(&mut b, "bottom", [-3.0, 0.0], 0.0, [-2.0, 2.0]);
    let (rise, run) = (0.08, 0.4);
    for i in 0..10 {
        let x0 = f64::from(i) * run;
        let y = f64::from(i + 1) * rise;
        floor(&mut b, &format!("step-{i}"), [x0, x0 + run], y, [-2.0, 2.0]);
        quad(
            &mut b,
            &format!("riser-{i}"),
            [
                [x0, y - rise, -2.0],
                [x0, y, -2.0],
                [x0, y, 2.0],
                [x0, y - rise, 2.0],
            ],
        );
    }
    floor(&mut b, "top", [4.0, 7.0], 10.0 * rise, [-2.0, 2.0]);
    (Arc::new(b.build().unwrap()), 10.0 * rise)
}

/// A corridor floor under a slab `clearance` above it.
fn slab_scene(clearance: f64) -> Scene {
    let mut b = SceneBuilder::new("slab", UpAxis::Y);
    floor(&mut b, "floor", [-6.0, 6.0], 0.0, [-1.0, 1.0]);
    b.add_box(
        "slab",
        DVec3::new(-1.0, clearance, -1.5),
        DVec3::new(1.0, clearance + 1.0, 1.5),
    )
    .unwrap();
    b.build().unwrap()
}

/// Ground with a box trunk standing in it (its lower metre buried).
fn trunk_scene() -> Scene {
    let mut b = SceneBuilder::new("trunk", UpAxis::Y);
    floor(&mut b, "ground", [-10.0, 10.0], 0.0, [-10.0, 10.0]);
    b.add_box(
        "trunk",
        DVec3::new(-0.5, -1.0, -0.5),
        DVec3::new(0.5, 3.0, 0.5),
    )
    .unwrap();
    b.build().unwrap()
}

/// Two banks, a river between them and a bridge box over it.
fn river_scene() -> Scene {
    let mut b = SceneBuilder::new("river", UpAxis::Y);
    floor(&mut b, "bank-a", [-10.0, -1.0], 0.0, [-10.0, 10.0]);
    floor(&mut b, "river", [-1.0, 1.0], 0.0, [-10.0, 10.0]);
    floor(&mut b, "bank-b", [1.0, 10.0], 0.0, [-10.0, 10.0]);
    b.add_box(
        "bridge",
        DVec3::new(-1.5, 0.0, 4.0),
        DVec3::new(1.5, 0.3, 5.0),
    )
    .unwrap();
    b.build().unwrap()
}

#[test]
fn the_glob_matcher_agrees_with_the_planners() {
    for (p, n, m) in [
        ("river*", "river-north", true),
        ("river*", "the river", false),
        ("*tree?", "oak-tree3", true),
        ("*tree?", "oak-tree", false),
        ("a*b*c", "aXXbYYc", true),
        ("*", "", true),
        ("?", "", false),
        ("é?", "éa", true),
    ] {
        assert_eq!(glob(p, n), m, "{p} {n}");
    }
    let mut r = tests::SplitMix64(11);
    let alphabet = ['a', 'b', '*', '?'];
    for _ in 0..5_000 {
        let word = |r: &mut tests::SplitMix64, stars: bool| -> String {
            (0..r.below(6))
                .map(|_| alphabet[r.below(if stars { 4 } else { 2 })])
                .collect()
        };
        let (p, n) = (word(&mut r, true), word(&mut r, false));
        assert_eq!(
            glob(&p, &n),
            planner::forbidden::glob_match(&p, &n),
            "{p:?} {n:?}"
        );
    }
}

#[test]
fn the_checkers_distances_agree_with_dense_sampling() {
    let mut r = tests::SplitMix64(5);
    let mut unit = move || (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut point = || DVec3::new(unit(), unit(), unit()) * 4.0 - 2.0;
    for _ in 0..200 {
        let t = [point(), point(), point()];
        let (a, b) = (point(), point());
        // The triangle and the segment densely sampled.
        let on_tri = |u: usize, v: usize| {
            let (u, v) = (u as f64 / 60.0, v as f64 / 60.0);
            t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v
        };
        let mut to_a = f64::INFINITY;
        let mut to_seg = f64::INFINITY;
        for u in 0..=60 {
            for v in 0..=60 - u {
                let q = on_tri(u, v);
                to_a = to_a.min(q.distance(a));
                for k in 0..=60 {
                    let s = a.lerp(b, f64::from(k) / 60.0);
                    to_seg = to_seg.min(q.distance(s));
                }
            }
        }
        let d = point_triangle_distance(a, t);
        assert!(d <= to_a + 1e-9 && d >= to_a - 0.1, "{d} vs {to_a}");
        let d = segment_triangle_distance(a, b, t);
        assert!(d <= to_seg + 1e-9 && d >= to_seg - 0.15, "{d} vs {to_seg}");
        let other = [point(), point(), point()];
        if let Some([p, q]) = triangle_intersection(t, other) {
            for x in [p, q, p.lerp(q, 0.5)] {
                assert!(point_triangle_distance(x, t) < 1e-9);
                assert!(point_triangle_distance(x, other) < 1e-9);
            }
        }
    }
    // Two squares crossing at right angles meet along x = 0.5 .. 1.
    let floor = [
        DVec3::ZERO,
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(1.0, 0.0, 0.0),
    ];
    let wall = [
        DVec3::new(0.5, -1.0, -1.0),
        DVec3::new(0.5, -1.0, 2.0),
        DVec3::new(0.5, 2.0, 0.5),
    ];
    let [p, q] = triangle_intersection(floor, wall).unwrap();
    assert!((p.x - 0.5).abs() < 1e-12 && (q.x - 0.5).abs() < 1e-12);
    assert!((p.z - q.z).abs() > 0.4, "{p} {q}");
}

/// Every walker and crawler of `assets/characters.toml` on paper scene 2:
/// the paper's queries and seeded random ones between terrain faces, each
/// path the planner returns passes the checker; the rabbit's and the
/// squirrel's paths fail it once mutated.
#[test]
#[expect(
    clippy::too_many_lines,
    reason = "one sweep over the profiles, read top to bottom"
)]
fn paper_scene2_paths_pass_the_checker_and_mutants_fail() {
    let scene = Arc::new(
        load(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../assets/scenes/paper_scene2.glb"
            ),
            &LoadOptions::up(UpAxis::Y),
        )
        .unwrap_or_else(|e| panic!("{e}")),
    );
    let profiles = profiles();
    let pool = planner::octree_build::pool(None).unwrap();
    let marker = |name: &str| scene.marker(name).unwrap().position;
    let terrain = scene.object_by_name("terrain").unwrap();
    let gentle: Vec<usize> = (0..scene.triangles().len())
        .filter(|&t| {
            let [a, b, c] = scene.triangle(t);
            scene.triangle_objects()[t] == terrain && (b - a).cross(c - a).normalize().y > 0.95
        })
        .collect();
    let mut checked = 0;
    let mut worst_off = 0.0f64;
    let mut failures = Vec::new();
    let (mut grazing, mut touching) = (Vec::new(), Vec::new());
    for name in profiles.names() {
        let who = profiles.get(name).unwrap();
        if who.role == Role::Fly {
            continue;
        }
        let p = planner(&scene, who, &pool);
        let checker = Checker::new(&scene, who);
        let strict = Checker::new(&scene, who).with_lift_slack(0.0);
        let mut queries = vec![(marker("S1"), marker("T1")), (marker("S2"), marker("T2"))];
        let mut r = tests::SplitMix64(0x5eed ^ name.len() as u64);
        // Ends on the terrain outside closed objects (the terrain runs on
        // under the hills and ridges).
        let mut at = || {
            loop {
                let [a, b, c] = scene.triangle(gentle[r.below(gentle.len())]);
                let p = (a + b + c) / 3.0;
                if checker
                    .inside_solid(p.as_dvec3() + DVec3::Y * 0.01)
                    .is_none()
                {
                    return p + Vec3::Y * 0.05;
                }
            }
        };
        for _ in 0..12 {
            queries.push((at(), at()));
        }
        let mut found = 0;
        for (k, &(s, g)) in queries.iter().enumerate() {
            let path = plan(&p, s, g, true);
            if path.waypoints.is_empty() {
                continue;
            }
            found += usize::from(path.status == Status::Found);
            if let Err(e) = checker.check(&path) {
                failures.push(format!(
                    "{name} query {k} {} -> {} ({:?}): {e:?}",
                    scene.to_world(s),
                    scene.to_world(g),
                    path.status
                ));
            }
            for (w, &f) in path.waypoints.iter().zip(&path.faces) {
                worst_off = worst_off.max(checker.distance_to_face(*w, f));
            }
            // Reported, not asserted (see the checker's notes).
            if let Err(e) = strict.check(&path) {
                grazing.push(format!("{name} query {k}: {e:?}"));
            }
            if let Some(e) = checker.touching_forbidden(&path) {
                touching.push(format!("{name} query {k}: {e:?}"));
            }
            checked += 1;
        }
        eprintln!(
            "{name}: {found} of {} queries found; {:?}",
            queries.len(),
            checker.derived()
        );
        assert!(found >= queries.len() / 3, "{name}: {found} found");
        if name == "rabbit" || name == "squirrel" {
            let (from, to) = if name == "rabbit" {
                ("S1", "T1")
            } else {
                ("S2", "T2")
            };
            let path = plan(&p, marker(from), marker(to), false);
            assert_eq!(path.status, Status::Found);
            mutants_fail(&scene, who, &path);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!(
        "scene 2: {checked} paths checked, farthest waypoint {worst_off:.2e} m off its face \
         (tolerance {:.2e} m); {} fail with the walker's box at the bare lift (no 4 eps), \
         {} touch a forbidden object:\n  {}\n  {}",
        2.0 * scene.eps(),
        grazing.len(),
        touching.len(),
        grazing.join("\n  "),
        touching.join("\n  ")
    );
}

/// The mutations of a path that passes: each fails with its own error.
fn mutants_fail(scene: &Arc<Scene>, who: &Character, path: &SurfacePath) {
    let checker = Checker::new(scene, who);
    checker.check(path).unwrap();
    let n = path.waypoints.len();
    // A slope limit just below the path's steepest face (walkers on a
    // slope).
    let steepest = path
        .faces
        .iter()
        .map(|&f| checker.slope(f))
        .fold(0.0, f64::max);
    if who.role == Role::Walk && steepest > 1f64.to_radians() {
        let mut flat = who.clone();
        flat.max_slope_rad = (steepest - 0.5f64.to_radians()) as f32;
        let e = Checker::new(scene, &flat).check(path).unwrap_err();
        let PathError::TooSteep {
            face, slope_deg, ..
        } = e
        else {
            panic!("{e:?}")
        };
        assert!(slope_deg > f64::from(flat.max_slope_rad).to_degrees());
        assert!(path.faces.contains(&face));
        eprintln!(
            "{}: steepest face {:.2} degrees",
            who.name,
            steepest.to_degrees()
        );
    }
    // An object of the path's middle forbidden, by a glob.
    let middle = path.faces[n / 2];
    let object = checker.object(middle).to_owned();
    let mut strict = who.clone();
    let mut pattern: String = object.chars().take(object.chars().count() - 1).collect();
    pattern.push('*');
    strict.forbidden.push(pattern.clone());
    let first = path
        .faces
        .iter()
        .position(|&f| planner::forbidden::glob_match(&pattern, checker.object(f)))
        .unwrap();
    let e = Checker::new(scene, &strict).check(path).unwrap_err();
    assert_eq!(
        e,
        PathError::Forbidden {
            waypoint: first,
            face: path.faces[first],
            object: checker.object(path.faces[first]).to_owned(),
            pattern
        }
    );
    // A middle waypoint 10 cm off its face, along the normal.
    let mut off = path.clone();
    off.waypoints[n / 2] += checker.normal(middle).as_vec3() * 0.1;
    let e = checker.check(&off).unwrap_err();
    let PathError::OffFace {
        waypoint, distance, ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!(waypoint, n / 2);
    assert!((distance - 0.1).abs() < 1e-3, "{distance}");
    // A length that is not the segments' sum.
    let mut long = path.clone();
    long.length = long.length.map(|l| l + 0.01);
    assert!(matches!(
        checker.check(&long),
        Err(PathError::LengthMismatch { .. })
    ));
}

#[test]
fn generated_scene_paths_pass_the_checker() {
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let (ramp, h) = ramp_scene();
    let p = planner(&ramp, &walker(0.2, 0.5, 0.1, 30.0), &pool);
    let path = found(&ramp, &p, [-3.0, 0.0, -1.0], [7.0, h, 1.0]);
    assert!(
        path.faces
            .iter()
            .any(|&f| Checker::new(&ramp, p.character()).object(f) == "ramp")
    );
    let (stairs, top) = stairs_scene();
    let p = planner(&stairs, &walker(0.15, 0.3, 0.1, 30.0), &pool);
    let path = found(&stairs, &p, [-2.0, 0.0, 0.0], [6.0, top, 0.0]);
    assert!(path.links.iter().filter(|&&l| l).count() >= 10, "{path:?}");
    let slab = Arc::new(slab_scene(0.5));
    let p = planner(&slab, &walker(0.15, 0.3, 0.1, 30.0), &pool);
    found(&slab, &p, [-4.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
    let p = planner(&slab, &crawler(0.25), &pool);
    found(&slab, &p, [-4.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
    let trunk = Arc::new(trunk_scene());
    let p = planner(&trunk, &crawler(0.25), &pool);
    for goal in [[-0.5, 2.0, 0.0], [0.0, 3.0, 0.0]] {
        found(&trunk, &p, [-3.0, 0.0, 0.0], goal);
    }
    let river = Arc::new(river_scene());
    let mut squirrel = crawler(0.25);
    squirrel.forbidden = vec!["river".into()];
    let p = planner(&river, &squirrel, &pool);
    let path = found(&river, &p, [-5.0, 0.0, 0.0], [5.0, 0.0, 0.0]);
    assert!(
        path.faces
            .iter()
            .any(|&f| Checker::new(&river, &squirrel).object(f) == "bridge")
    );
}

/// Partial answers towards a goal across a forbidden river: the walker
/// (no step onto the bridge) and the crawler (bridge forbidden too) stop
/// on their bank (at its edge: touching the river, reported).
#[test]
fn partial_paths_stop_short_of_a_forbidden_river() {
    let river = Arc::new(river_scene());
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let mut rabbit = walker(0.15, 0.3, 0.1, 30.0);
    rabbit.forbidden = vec!["river".into()];
    let mut squirrel = crawler(0.25);
    squirrel.forbidden = vec!["river".into(), "bridge".into()];
    for who in [rabbit, squirrel] {
        let p = planner(&river, &who, &pool);
        let path = plan(
            &p,
            river.to_local(DVec3::new(-5.0, 0.0, 0.0)),
            river.to_local(DVec3::new(5.0, 0.0, 0.0)),
            true,
        );
        assert_eq!(path.status, Status::Partial);
        let checker = Checker::new(&river, &who);
        checker
            .check(&path)
            .unwrap_or_else(|e| panic!("{}: {e:?}", who.name));
        let last = *path.waypoints.last().unwrap();
        assert!(river.to_world(last).x <= -1.0 + 1e-4, "{last}");
        eprintln!(
            "{} partial path ends at {}: {:?}",
            who.name,
            river.to_world(last),
            checker.touching_forbidden(&path)
        );
    }
}
