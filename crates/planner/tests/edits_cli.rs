//! Scene edits through the command line (`planner plan|batch --edits
//! FILE.toml`): a door closing the only way between two halves of a room
//! makes a walk `unreachable`; removing it makes it `found`; adding it
//! back, from its own file, makes it `unreachable` again. Bad edits are
//! one-line errors naming the file, the entry and the key. A saved octree
//! of the loaded scene is read and updated to the edited one: the same
//! answers as a fresh build.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use std::fmt::Write as _;
use std::path::Path;

use common::{ok_json, one_error};
use serde_json::Value;

/// An axis-aligned box as an OBJ object (12 triangles, outward).
fn obj_box(obj: &mut String, v: &mut usize, name: &str, lo: [f64; 3], hi: [f64; 3]) {
    writeln!(obj, "o {name}").unwrap();
    for i in 0..8 {
        let c = |k: usize, bit: usize| if i & bit == 0 { lo[k] } else { hi[k] };
        writeln!(obj, "v {} {} {}", c(0, 1), c(1, 2), c(2, 4)).unwrap();
    }
    for [a, b, c, d] in [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ] {
        let f = |k: usize| *v + k + 1;
        writeln!(obj, "f {} {} {}", f(a), f(c), f(b)).unwrap();
        writeln!(obj, "f {} {} {}", f(a), f(d), f(c)).unwrap();
    }
    *v += 8;
}

/// A 20 x 10 m floor cut in two by a 3 m wall along x = 0 whose only
/// opening, 2 m wide at z = 0, a door fills; the door alone as
/// `door.obj` (at the origin, 0.2 x 3 x 2 m); a walker's profile.
fn files(dir: &Path) -> (String, String) {
    let (mut obj, mut v) = (String::new(), 0);
    obj_box(
        &mut obj,
        &mut v,
        "floor",
        [-10.0, -0.2, -5.0],
        [10.0, 0.0, 5.0],
    );
    obj_box(
        &mut obj,
        &mut v,
        "wall_south",
        [-0.1, 0.0, -5.0],
        [0.1, 3.0, -1.0],
    );
    obj_box(
        &mut obj,
        &mut v,
        "wall_north",
        [-0.1, 0.0, 1.0],
        [0.1, 3.0, 5.0],
    );
    obj_box(&mut obj, &mut v, "door", [-0.1, 0.0, -1.0], [0.1, 3.0, 1.0]);
    std::fs::write(dir.join("room.obj"), obj).unwrap();
    let (mut door, mut v) = (String::new(), 0);
    obj_box(&mut door, &mut v, "door", [0.0, 0.0, 0.0], [0.2, 3.0, 2.0]);
    std::fs::write(dir.join("door.obj"), door).unwrap();
    let profiles = dir.join("characters.toml");
    std::fs::write(
        &profiles,
        "[characters.walker]\nrole = \"walk\"\nsize = [0.5, 1.6, 0.5]\nmax_slope_deg = 30\nmax_step = 0.3\n\
         [characters.flyer]\nrole = \"fly\"\nsize = [0.5, 0.5, 0.5]\n",
    )
    .unwrap();
    (
        dir.join("room.obj").display().to_string(),
        profiles.display().to_string(),
    )
}

/// The walker's `plan` across the wall with `extra` arguments.
fn walk(scene: &str, profiles: &str, extra: &[&str]) -> Value {
    plan("walker", scene, profiles, extra)
}

/// `who`'s `plan` across the wall with `extra` arguments.
fn plan(who: &str, scene: &str, profiles: &str, extra: &[&str]) -> Value {
    let mut args = vec![
        "plan",
        scene,
        "--character",
        who,
        "--profiles",
        profiles,
        "--from",
        "-5,0,0",
        "--to",
        "5,0,0",
        "--no-partial",
        "--json",
    ];
    args.extend_from_slice(extra);
    ok_json(&args)
}

/// Writes the edits `text` to `name` in `dir`; its path.
fn edits(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn removing_the_door_opens_the_way_and_adding_it_back_closes_it() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = files(dir.path());
    let closed = walk(&scene, &profiles, &[]);
    assert_eq!(closed["status"], "unreachable", "{closed}");
    assert!(closed.get("edits").is_none());
    assert!(closed["setup"].get("update_ms").is_none());

    let open = edits(dir.path(), "open.toml", "[[edit]]\nremove = \"door\"\n");
    let opened = walk(&scene, &profiles, &["--edits", &open]);
    assert_eq!(opened["status"], "found", "{opened}");
    assert_eq!(opened["edits"], 1);
    assert!(opened["setup"]["update_ms"].as_f64().unwrap() >= 0.0);
    // Through the doorway: the path crosses x = 0 within it.
    let points = opened["waypoints"].as_array().unwrap();
    let crossing = points.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        let (ax, bx) = (a[0].as_f64().unwrap(), b[0].as_f64().unwrap());
        (ax <= 0.0 && bx >= 0.0).then(|| {
            let t = if bx > ax { -ax / (bx - ax) } else { 0.0 };
            let (az, bz) = (a[2].as_f64().unwrap(), b[2].as_f64().unwrap());
            az + (bz - az) * t
        })
    });
    let z = crossing.expect("the path crosses the wall's line");
    assert!(z.abs() < 1.0, "crosses x = 0 at z = {z}");

    // The door from its own file, 0.1 m back along x and 1 m along z:
    // where it was.
    let shut = edits(
        dir.path(),
        "shut.toml",
        "[[edit]]\nremove = \"door\"\n\n[[edit]]\nadd = \"door.obj\"\nname = \"new door\"\n\
         translation = [-0.1, 0.0, -1.0]\n",
    );
    let shut = walk(&scene, &profiles, &["--edits", &shut]);
    assert_eq!(shut["status"], "unreachable", "{shut}");
    assert_eq!(shut["edits"], 2);

    // Turned a quarter about y, the door stands across the doorway's
    // axis, 2 m along x and 0.2 m across: the way is open again.
    let turned = edits(
        dir.path(),
        "turned.toml",
        "[[edit]]\nmove = \"door\"\nrotation = [0.0, 0.7071067811865476, 0.0, 0.7071067811865476]\n",
    );
    let turned = walk(&scene, &profiles, &["--edits", &turned]);
    assert_eq!(turned["status"], "found", "{turned}");

    // A batch takes the same edits.
    let queries = dir.path().join("q.csv");
    std::fs::write(&queries, "-5,0,0,5,0,0\n-5,0,-3,-5,0,3\n").unwrap();
    let batch = ok_json(&[
        "batch",
        &scene,
        "--character",
        "walker",
        "--profiles",
        &profiles,
        "--queries",
        &queries.display().to_string(),
        "--edits",
        &open,
        "--json",
    ]);
    assert_eq!(batch["edits"], 1);
    assert_eq!(batch["results"][0]["status"], "found", "{batch}");
    assert_eq!(batch["results"][1]["status"], "found", "{batch}");
}

#[test]
fn bad_edits_are_one_error_line_naming_the_entry_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = files(dir.path());
    let run = |file: &str, extra: &[&str]| {
        let mut args = vec![
            "plan",
            &scene,
            "--character",
            "walker",
            "--profiles",
            &profiles,
            "--from",
            "-5,0,0",
            "--to",
            "5,0,0",
            "--edits",
            file,
        ];
        args.extend_from_slice(extra);
        one_error(&args)
    };
    let unknown = edits(dir.path(), "unknown.toml", "[[edit]]\nremove = \"gate\"\n");
    let line = run(&unknown, &[]);
    assert!(
        line.contains("unknown.toml") && line.contains("edit 1: remove: no object \"gate\""),
        "{line}"
    );
    let taken = edits(dir.path(), "taken.toml", "[[edit]]\nadd = \"door.obj\"\n");
    let line = run(&taken, &[]);
    assert!(
        line.contains("edit 1: add: an object named \"door\""),
        "{line}"
    );
    let zero = edits(
        dir.path(),
        "zero.toml",
        "[[edit]]\nmove = \"door\"\nscale = [1.0, 0.0, 1.0]\n",
    );
    assert!(run(&zero, &[]).contains("zero.toml: edit 1: scale:"));
    let typo = edits(
        dir.path(),
        "typo.toml",
        "[[edit]]\nremove = \"door\"\nrotate = 1\n",
    );
    assert!(run(&typo, &[]).contains("rotate"));
    let missing = dir.path().join("none.toml").display().to_string();
    assert!(run(&missing, &[]).contains("none.toml: cannot read"));
}

#[test]
fn a_saved_octree_of_the_loaded_scene_is_updated_to_the_edited_one() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = files(dir.path());
    // The door slides into the wall beside it: the bounds stay.
    let slide = edits(
        dir.path(),
        "slide.toml",
        "[[edit]]\nmove = \"door\"\ntranslation = [0.0, 0.0, 3.0]\n",
    );
    let octree = dir.path().join("room.oct").display().to_string();
    let answer = |v: &Value| {
        (
            v["status"].clone(),
            v["length"].clone(),
            v["waypoints"].clone(),
        )
    };
    for who in ["flyer", "walker"] {
        let fresh = plan(who, &scene, &profiles, &["--edits", &slide]);
        assert_eq!(fresh["status"], "found", "{who}: {fresh}");
        assert_eq!(fresh["setup"]["cache"], "built");
        // Written for the loaded scene, then read back: either way the
        // answer is the fresh build's.
        for (run, read) in [("first", false), ("second", true)] {
            let saved = plan(
                who,
                &scene,
                &profiles,
                &["--edits", &slide, "--octree", &octree],
            );
            assert_eq!(answer(&saved), answer(&fresh), "{who}, {run} run");
            assert_eq!(saved["edits"], 1);
            assert_eq!(
                saved["setup"]["store_read_ms"].is_number(),
                read,
                "{who}: {saved}"
            );
            if who == "flyer" {
                assert_eq!(saved["setup"]["cache"], "updated", "{saved}");
                assert!(saved["setup"]["updated_buckets"].as_u64().unwrap() >= 1);
            } else {
                // Walkers' structures are built afresh for the edited scene.
                assert_eq!(saved["setup"]["cache"], "built", "{saved}");
            }
        }
        std::fs::remove_file(&octree).unwrap();
    }
}
