//! The `planner` binary: JSON keys, exit codes, one-line errors.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use std::path::Path;
use std::process::Command;

use common::{assert_one_error_line, planner};

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn info_json_has_the_contract_keys() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write(
        dir.path(),
        "room.obj",
        "v 0 0 0\nv 4 0 0\nv 4 0 3\nv 0 0 3\nv 9 9 9\no floor\nf 1 4 3 2\no bad\nf 1 1 2\n",
    );
    let out = planner(&["info", &obj, "--json"]);
    assert!(out.status.success(), "{out:?}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["triangles"], 2);
    assert_eq!(v["dropped_triangles"]["zero_area"], 1);
    assert_eq!(v["dropped_triangles"]["non_finite_vertex"], 0);
    assert_eq!(v["objects"], 2);
    assert_eq!(v["object_names"], serde_json::json!(["floor", "bad"]));
    assert_eq!(v["bounds"]["min"], serde_json::json!([0.0, 0.0, 0.0]));
    assert_eq!(v["bounds"]["max"], serde_json::json!([4.0, 0.0, 3.0]));
    // --up z maps (x, y, z) to (x, z, -y).
    let out = planner(&["info", &obj, "--json", "--up", "z"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["bounds"]["min"], serde_json::json!([0.0, 0.0, -0.0]));
    assert_eq!(v["bounds"]["max"], serde_json::json!([4.0, 3.0, -0.0]));
    assert_eq!(v["up"], "z");
    // Text output without --json.
    let out = planner(&["info", &obj]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("triangles  2 kept, 1 dropped"), "{text}");
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write(dir.path(), "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    let line = assert_one_error_line(&planner(&["info", &bad]));
    assert!(line.contains("bad.obj:3:"), "{line}");
    let line = assert_one_error_line(&planner(&["info", "/no/such/file.glb", "--json"]));
    assert!(line.contains("cannot read the scene file"), "{line}");
    let glb = dir.path().join("broken.glb");
    std::fs::write(&glb, b"glTF\x02\0\0\0\xff\xff\0\0").unwrap();
    let line = assert_one_error_line(&planner(&["info", &glb.display().to_string()]));
    assert!(line.contains("GLB container"), "{line}");
    // Usage errors are one line too.
    assert_one_error_line(&planner(&["info"]));
    assert_one_error_line(&planner(&["info", &bad, "--up", "x"]));
    assert_one_error_line(&planner(&["frobnicate"]));
}

#[test]
fn help_exits_0() {
    let out = planner(&["--help"]);
    assert!(out.status.success());
    assert!(String::from_utf8(out.stdout).unwrap().contains("info"));
}

#[test]
fn build_json_has_the_contract_keys() {
    let dir = tempfile::tempdir().unwrap();
    // A 4 m floor, a crossing wall of another object.
    let obj = write(
        dir.path(),
        "walls.obj",
        "v 0 0 0\nv 4 0 0\nv 4 0 4\nv 0 0 4\nv 2 -1 0\nv 2 2 0\nv 2 2 4\nv 2 -1 4\no floor\nf 1 4 3 2\no wall\nf 5 6 7 8\n",
    );
    let out = planner(&[
        "build",
        &obj,
        "--mode",
        "triangles",
        "--max-per-leaf",
        "1",
        "--json",
        "--threads",
        "2",
    ]);
    assert!(out.status.success(), "{out:?}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "build_ms",
        "leaves",
        "empty_leaves",
        "gray_leaves",
        "max_depth",
        "bytes",
        "contacts",
        "threads",
    ] {
        assert!(!v[key].is_null(), "{key} missing in {v}");
    }
    assert_eq!(v["threads"], 2);
    assert_eq!(
        v["leaves"],
        v["gray_leaves"].as_u64().unwrap() + v["empty_leaves"].as_u64().unwrap()
    );
    // The wall's two triangles cross the floor's two along x = 2: the
    // floor triangle with z > x meets only the wall triangle reaching z > 4/3
    // at y = 0, the other meets both.
    assert_eq!(v["contacts"], 3);
    let out = planner(&[
        "build",
        &obj,
        "--mode",
        "sampled",
        "--cell-size",
        "0.5",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // 4 m across at 0.5 m cells: a root of 8 cells a side, 3 levels.
    assert_eq!(v["max_depth"], 3);
    assert!((v["cell_size"].as_f64().unwrap() - 0.5).abs() < 1e-6);
    assert!(v["contacts"].is_null());
    let line = assert_one_error_line(&planner(&["build", &obj, "--mode", "sampled"]));
    assert!(line.contains("--agent-size or --cell-size"), "{line}");
    let line = assert_one_error_line(&planner(&[
        "build",
        &obj,
        "--mode",
        "sampled",
        "--cell-size",
        "-1",
    ]));
    assert!(line.contains("cell size"), "{line}");
    let line = assert_one_error_line(&planner(&[
        "build",
        &obj,
        "--mode",
        "sampled",
        "--cell-size",
        "1e-12",
    ]));
    assert!(line.contains("21 octree levels"), "{line}");
    assert_one_error_line(&planner(&[
        "build",
        &obj,
        "--mode",
        "triangles",
        "--max-per-leaf",
        "0",
    ]));
}

#[test]
fn movingai_grid_reports_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    // A 3x3x1 map with the centre blocked: opposite corners are 4 apart
    // (no corner cutting past the centre).
    let map = write(dir.path(), "m.3dmap", "voxel 3 3 1\n1 1 0\n");
    let scen = write(
        dir.path(),
        "m.3dmap.3dscen",
        "version 1\nm.3dmap\n0 0 0 2 2 0 4.00000000 1.414\n0 0 0 2 0 0 2.00000000 1.000\n0 0 0 1 1 0 1.41421356 1.000\n",
    );
    let out = planner(&["movingai", &map, &scen, "--json"]);
    assert!(out.status.success(), "{out:?}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["problems"], 3);
    // The third goal is the blocked voxel: not solved, a mismatch.
    assert_eq!(v["solved"], 2);
    assert_eq!(v["mismatches"], 1);
    assert!((v["max_ratio"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    // The worst problem: the first of the two exact ones.
    assert_eq!(
        (&v["worst"]["start"], &v["worst"]["goal"]),
        (&serde_json::json!([0, 0, 0]), &serde_json::json!([2, 2, 0])),
        "{v}"
    );
    assert_eq!(v["worst"]["ratio"], v["max_ratio"]);
    for key in ["mean_ratio", "p50_ms", "p95_ms", "max_ms"] {
        assert!(v[key].is_number(), "{key}");
    }
    let out = planner(&["movingai", &map, &scen, "--limit", "1", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["problems"], 1);
    let bad = write(dir.path(), "bad.3dmap", "voxel 3 3 1\n5 5 5\n");
    let line = assert_one_error_line(&planner(&["movingai", &bad, &scen]));
    assert!(line.contains("bad.3dmap:2:"), "{line}");
    // The octree planner on the same map: the two reachable goals are
    // found, and any-angle lengths are no longer than the grid's.
    let out = planner(&["movingai", &map, &scen, "--mode", "octree", "--json"]);
    assert!(out.status.success(), "{out:?}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["mode"], "octree");
    assert_eq!(v["solved"], 2);
    assert!(v["max_ratio"].as_f64().unwrap() <= 1.0 + 1e-9, "{v}");
    // A map with a side too long for the octree: one error line, not a
    // panic (found in the redesign's review of `unreachable!`).
    let long = write(dir.path(), "long.3dmap", "voxel 3000000 1 1\n");
    let line = assert_one_error_line(&planner(&["movingai", &long, &scen, "--mode", "octree"]));
    assert!(line.contains("does not fit the octree"), "{line}");
}

#[test]
fn a_closed_stdout_is_not_a_panic() {
    // Found by hand (`planner info scene | head -2`): printing into a closed
    // pipe panicked. Now the program ends quietly with status 0.
    let dir = tempfile::tempdir().unwrap();
    let obj = write(dir.path(), "t.obj", "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n");
    let mut child = Command::new(env!("CARGO_BIN_EXE_planner"))
        .args(["info", &obj])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}
