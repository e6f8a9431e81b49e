//! `planner plan` and `planner batch` for walking and crawling characters:
//! the same answers as the library, forbidden objects from the profile,
//! saved octrees, start and goal reasons.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3;
use octree_core::{BuildLimits, LoadOptions, UpAxis};
use planner::{PlanOptions, Planner};
use serde_json::Value;

use common::{ok_json, planner};

/// An axis-aligned box as OBJ faces, counter-clockwise seen from outside.
fn obj_box(out: &mut String, base: &mut usize, name: &str, min: [f64; 3], max: [f64; 3]) {
    let _ = writeln!(out, "o {name}");
    for i in 0..8 {
        let x = if i & 1 == 0 { min[0] } else { max[0] };
        let y = if i & 2 == 0 { min[1] } else { max[1] };
        let z = if i & 4 == 0 { min[2] } else { max[2] };
        let _ = writeln!(out, "v {x} {y} {z}");
    }
    for [a, b, c, d] in [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ] {
        let v = |k: usize| *base + k + 1;
        let _ = writeln!(out, "f {} {} {} {}", v(a), v(b), v(c), v(d));
    }
    *base += 8;
}

/// A 20 x 40 floor, a rock 3 m high across most of it (x 8..12, z -20..14),
/// and characters that walk and crawl.
fn setup(dir: &Path) -> (PathBuf, PathBuf) {
    let mut obj = String::from("o floor\nv 0 0 -20\nv 0 0 20\nv 20 0 20\nv 20 0 -20\nf 1 2 3 4\n");
    let mut base = 4;
    obj_box(
        &mut obj,
        &mut base,
        "rock",
        [8.0, 0.0, -20.0],
        [12.0, 3.0, 14.0],
    );
    let scene = dir.join("rock.obj");
    std::fs::write(&scene, obj).unwrap();
    let profiles = dir.join("characters.toml");
    std::fs::write(
        &profiles,
        "[characters.hare]\nrole = \"walk\"\nsize = [0.4, 0.5, 0.4]\nmax_step = 0.1\nmax_slope_deg = 30\n\n\
         [characters.gecko]\nrole = \"crawl\"\nsize = [0.2, 0.2, 0.2]\n\n\
         [characters.shy-gecko]\nrole = \"crawl\"\nsize = [0.2, 0.2, 0.2]\nforbidden = [\"ro?k\"]\n",
    )
    .unwrap();
    (scene, profiles)
}

/// Length of the shortest path on the floor from (4, 5) to (16, 5) round the
/// rock's open end (x 8..12, z up to 14) for a body whose centre keeps
/// `clearance` off the rock's faces: the polyline through the corners of the
/// rock grown by it, (8 - c, 14 + c) and (12 + c, 14 + c).
fn round_the_rock(clearance: f64) -> f64 {
    let (x0, x1, z) = (8.0 - clearance, 12.0 + clearance, 14.0 + clearance);
    (x0 - 4.0).hypot(z - 5.0) + (x1 - x0) + (16.0 - x1).hypot(z - 5.0)
}

/// Asserts that `length` is no shorter than the analytic optimum `expected`
/// less 1e-4 of it (waypoints are `f32` and may sit within the scene's eps
/// off their faces; ignoring the hare's footprint is 2.5 % shorter) and
/// at most `measured` + 5e-4 times it (`measured`: the ratio measured, to
/// four decimals; the margin is for float-level changes in node placement).
fn near_optimal(who: &str, length: f64, expected: f64, measured: f64) {
    let ratio = length / expected;
    eprintln!("{who}: length {length:.5}, analytic {expected:.5}, ratio {ratio:.6}");
    assert!(
        ratio >= 1.0 - 1e-4 && ratio <= measured + 5e-4,
        "{who}: length {length}, analytic {expected} (ratio {ratio})"
    );
}

fn objects(plan: &Value) -> Vec<String> {
    plan["waypoint_objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o.as_str().unwrap().to_owned())
        .collect()
}

#[test]
fn walkers_and_crawlers_plan_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = setup(dir.path());
    let (s, p) = (scene.to_str().unwrap(), profiles.to_str().unwrap());
    let plan = |who: &str| {
        ok_json(&[
            "plan",
            s,
            "--profiles",
            p,
            "--character",
            who,
            "--from",
            "4,0,5",
            "--to",
            "16,0,5",
            "--json",
        ])
    };
    let hare = plan("hare");
    assert_eq!(hare["status"], "found");
    assert_eq!(hare["role"], "walk");
    assert_eq!(hare["validated"], "surface_body");
    // Round the rock's open end: longer than over it, on the floor only.
    let walked = hare["length"].as_f64().unwrap();
    assert!(walked > 2.0 * 4.0f64.hypot(9.0), "{walked}");
    // The hare's 0.4 m square footprint keeps its centre 0.2 m off the
    // rock's faces: the optimum runs by the corners of the rock grown by
    // 0.2 (measured: 1.000000 x).
    near_optimal("hare", walked, round_the_rock(0.2), 1.0);
    assert!(objects(&hare).iter().all(|o| o == "floor"));
    let gecko = plan("gecko");
    assert_eq!(gecko["role"], "crawl");
    // Over the rock: 4 + 3 + 4 + 3 + 4 m.
    let crawled = gecko["length"].as_f64().unwrap();
    assert!((crawled - 18.0).abs() < 0.05, "{crawled}");
    assert!(objects(&gecko).iter().any(|o| o == "rock"));
    let shy = plan("shy-gecko");
    // A crawler's body is its marker segments and columns along the face
    // normal, with no width: it may brush the rock's sides, so the optimum
    // runs by the rock's own corners (measured: 1.0047 x; the path's corner
    // waypoints sit 0.08 and 0.1 m off the rock's corners).
    near_optimal(
        "shy-gecko",
        shy["length"].as_f64().unwrap(),
        round_the_rock(0.0),
        1.0047,
    );
    assert!(objects(&shy).iter().all(|o| o == "floor"), "{shy}");
    assert!(shy["length"].as_f64().unwrap() > crawled + 1.0);

    // The library gives the same lengths.
    let loaded = Arc::new(octree_core::load(&scene, &LoadOptions::up(UpAxis::Y)).unwrap());
    let all = planner::Profiles::load(&profiles).unwrap();
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    for (who, cli) in [("hare", walked), ("gecko", crawled)] {
        let character = all.get(who).unwrap();
        let planner = Planner::new(
            Arc::clone(&loaded),
            UpAxis::Y,
            character,
            0,
            None,
            &pool,
            &BuildLimits::default(),
        )
        .unwrap();
        let out = planner
            .plan(
                DVec3::new(4.0, 0.0, 5.0),
                DVec3::new(16.0, 0.0, 5.0),
                &PlanOptions::default(),
            )
            .unwrap();
        assert!((out.length.unwrap() - cli).abs() < 1e-9, "{who}");
    }
}

#[test]
#[expect(
    clippy::too_many_lines,
    reason = "one CLI scenario: build, save, batch and read back, in order"
)]
fn walker_batches_saved_octrees_and_reasons() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = setup(dir.path());
    let (s, p) = (scene.to_str().unwrap(), profiles.to_str().unwrap());
    let queries = dir.path().join("q.csv");
    std::fs::write(
        &queries,
        "# sx,sy,sz,gx,gy,gz\n4,0,5,16,0,5\n4,2,5,16,0,5\n4,0,5,10,3,7\n4,0,5,60,0,5\n",
    )
    .unwrap();
    let out = ok_json(&[
        "batch",
        s,
        "--profiles",
        p,
        "--character",
        "hare",
        "--queries",
        queries.to_str().unwrap(),
        "--no-partial",
        "--json",
    ]);
    let statuses: Vec<&str> = out["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["status"].as_str().unwrap())
        .collect();
    // Found; a start 2 m up (off the surface); the rock's top, which a
    // walker cannot reach; a goal outside the scene.
    assert_eq!(
        statuses,
        ["found", "start_blocked", "unreachable", "goal_blocked"]
    );
    // A saved triangle octree for walkers, read back by `plan`.
    let saved = dir.path().join("rock.octree");
    let built = planner(&[
        "build",
        s,
        "--profiles",
        p,
        "--character",
        "hare",
        "--out",
        saved.to_str().unwrap(),
    ]);
    assert!(built.status.success(), "{built:?}");
    let args = |who: &'static str| {
        vec![
            "plan",
            s,
            "--profiles",
            p,
            "--character",
            who,
            "--from",
            "4,0,5",
            "--to",
            "16,0,5",
            "--octree",
            saved.to_str().unwrap(),
            "--json",
        ]
    };
    for who in ["hare", "gecko"] {
        let plan = ok_json(&args(who));
        assert_eq!(plan["setup"]["cache"], "hit", "{who}");
        assert_eq!(plan["status"], "found");
        assert!(plan["setup"]["surface"]["nodes"].as_u64().unwrap() > 0);
    }
    let off = ok_json(&[
        "plan",
        s,
        "--profiles",
        p,
        "--character",
        "gecko",
        "--from",
        "4,5,5",
        "--to",
        "16,0,5",
        "--json",
    ]);
    assert_eq!(off["status"], "start_blocked");
    assert_eq!(off["reason"], "off_surface");
    assert!(off["length"].is_null());
    assert!(off["validated"].is_null(), "{off}");
}
