//! Walkers' navigation meshes through the command line: `build
//! --navmesh --out` saves them with the octree, `plan --octree --navmesh`
//! reads them back (the same answer as a fresh build), rebuilds them for
//! another walker and writes them where the file has none; bad requests
//! and a damaged saved mesh are one-line errors naming the file.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use std::fmt::Write as _;
use std::path::Path;

use common::{ok_json, one_error};
use serde_json::Value;

/// An OBJ quad with corners `c` (any order round it), wound so that its
/// normal points along `out`.
fn quad(obj: &mut String, v: &mut usize, c: [[f64; 3]; 4], out: [f64; 3]) {
    let d = |a: [f64; 3], b: [f64; 3]| [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let (e1, e2) = (d(c[0], c[1]), d(c[0], c[2]));
    let n = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    let along = n[0] * out[0] + n[1] * out[1] + n[2] * out[2];
    for p in c {
        writeln!(obj, "v {} {} {}", p[0], p[1], p[2]).unwrap();
    }
    let i = *v;
    *v += 4;
    if along >= 0.0 {
        writeln!(obj, "f {} {} {} {}", i + 1, i + 2, i + 3, i + 4).unwrap();
    } else {
        writeln!(obj, "f {} {} {} {}", i + 4, i + 3, i + 2, i + 1).unwrap();
    }
}

/// A 20 m square floor at y = 0 with a 4 m block 2 m high in its middle.
fn scene(dir: &Path) -> String {
    let mut obj = String::from("o floor\n");
    let mut v = 0;
    let (f, b, h) = (10.0, 2.0, 2.0);
    quad(
        &mut obj,
        &mut v,
        [[-f, 0.0, -f], [-f, 0.0, f], [f, 0.0, f], [f, 0.0, -f]],
        [0.0, 1.0, 0.0],
    );
    obj.push_str("o block\n");
    let sides = [
        (
            [[-b, 0.0, -b], [-b, h, -b], [-b, h, b], [-b, 0.0, b]],
            [-1.0, 0.0, 0.0],
        ),
        (
            [[b, 0.0, -b], [b, h, -b], [b, h, b], [b, 0.0, b]],
            [1.0, 0.0, 0.0],
        ),
        (
            [[-b, 0.0, -b], [-b, h, -b], [b, h, -b], [b, 0.0, -b]],
            [0.0, 0.0, -1.0],
        ),
        (
            [[-b, 0.0, b], [-b, h, b], [b, h, b], [b, 0.0, b]],
            [0.0, 0.0, 1.0],
        ),
        (
            [[-b, h, -b], [-b, h, b], [b, h, b], [b, h, -b]],
            [0.0, 1.0, 0.0],
        ),
    ];
    for (corners, out) in sides {
        quad(&mut obj, &mut v, corners, out);
    }
    let path = dir.join("room.obj");
    std::fs::write(&path, obj).unwrap();
    path.display().to_string()
}

/// Two walkers of different widths, a flyer and a crawler.
fn profiles(dir: &Path) -> String {
    let text = "[characters.walker]\nrole = \"walk\"\nsize = [0.6, 1.8, 0.6]\nmax_step = 0.3\n\
                [characters.wide]\nrole = \"walk\"\nsize = [1.0, 1.8, 1.0]\nmax_step = 0.3\n\
                [characters.bird]\nrole = \"fly\"\nsize = [0.5, 0.5, 0.5]\n\
                [characters.gecko]\nrole = \"crawl\"\nsize = [0.25, 0.25, 0.25]\n\
                [characters.beetle]\nrole = \"crawl\"\nsize = [0.4, 0.4, 0.4]\n";
    let path = dir.join("characters.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// `plan` round the block for `character` with `--navmesh`.
fn plan_args<'a>(scene: &'a str, profiles: &'a str, character: &'a str) -> Vec<&'a str> {
    vec![
        "plan",
        scene,
        "--profiles",
        profiles,
        "--character",
        character,
        "--from=-8,0,0",
        "--to=8,0,0.5",
        "--navmesh",
    ]
}

/// `plan` round the block for `character`, with `extra` arguments.
fn plan(scene: &str, profiles: &str, character: &str, extra: &[&str]) -> Value {
    let mut args = plan_args(scene, profiles, character);
    args.push("--json");
    args.extend_from_slice(extra);
    ok_json(&args)
}

/// The one error line of `plan` round the block for `character` with
/// the saved octree `file`.
fn plan_error(scene: &str, profiles: &str, character: &str, file: &str) -> String {
    let mut args = plan_args(scene, profiles, character);
    args.extend(["--octree", file]);
    one_error(&args)
}

/// `build --character CHARACTER --navmesh --out file --json`.
fn build_with(scene: &str, profiles: &str, character: &str, file: &str) -> Value {
    ok_json(&[
        "build",
        scene,
        "--profiles",
        profiles,
        "--character",
        character,
        "--navmesh",
        "--out",
        file,
        "--json",
    ])
}

#[test]
fn a_crawler_plans_on_its_mesh_over_the_block() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = (scene(dir.path()), profiles(dir.path()));
    let meshed = plan(&scene, &profiles, "gecko", &[]);
    assert_eq!(meshed["status"], "found", "{meshed}");
    assert_eq!(meshed["navmesh"], true, "{meshed}");
    assert_eq!(meshed["validated"], "surface_body");
    assert_eq!(meshed["setup"]["navmesh_cache"], "built");
    assert!(meshed["setup"]["navmesh_polygons"].as_u64().unwrap() > 0);
    // Over the 2 m block (the way round is longer): up 2, across 4, down
    // 2 and 4 + 4 on the floor, the ends 0.5 m apart across; the graph
    // finds the same within 0.5 %.
    let graph = ok_json(&[
        "plan",
        &scene,
        "--profiles",
        &profiles,
        "--character",
        "gecko",
        "--from=-8,0,0",
        "--to=8,0,0.5",
        "--json",
    ]);
    assert!(graph.get("navmesh").is_none());
    let (a, b) = (
        meshed["length"].as_f64().unwrap(),
        graph["length"].as_f64().unwrap(),
    );
    let unfolded = 16f64.hypot(0.5);
    assert!(
        a >= unfolded * (1.0 - 1e-4) && a <= b * 1.005,
        "{a} {b} {unfolded}"
    );
}

#[test]
fn saved_meshes_are_read_back_rebuilt_and_written() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = (scene(dir.path()), profiles(dir.path()));
    let fresh = plan(&scene, &profiles, "walker", &[]);
    assert_eq!(fresh["status"], "found");
    assert_eq!(fresh["navmesh"], true, "{fresh}");
    assert_eq!(fresh["setup"]["navmesh_cache"], "built");
    // Round the block: longer than the straight 16 m.
    let length = fresh["length"].as_f64().unwrap();
    assert!(length > 16.3 && length < 20.0, "{length}");

    let file = dir.path().join("walker.oct").display().to_string();
    let built = build_with(&scene, &profiles, "walker", &file);
    assert_eq!(
        built["navmesh"]["polygons"].as_u64(),
        fresh["setup"]["navmesh_polygons"].as_u64()
    );
    assert!(built["saved"]["file_bytes"].as_u64().unwrap() > 0);

    let read = plan(&scene, &profiles, "walker", &["--octree", &file]);
    assert_eq!(read["setup"]["cache"], "hit");
    assert_eq!(read["setup"]["navmesh_cache"], "hit");
    assert_eq!(read["waypoints"], fresh["waypoints"]);
    assert_eq!(
        read["setup"]["navmesh_bytes"],
        fresh["setup"]["navmesh_bytes"]
    );

    // Another walker shares the triangle octree but not the meshes: they
    // are rebuilt and saved in its place, then read.
    let wide = plan(&scene, &profiles, "wide", &["--octree", &file]);
    assert_eq!(wide["setup"]["cache"], "hit");
    assert_eq!(wide["setup"]["navmesh_cache"], "rebuilt");
    let again = plan(&scene, &profiles, "wide", &["--octree", &file]);
    assert_eq!(again["setup"]["navmesh_cache"], "hit");
    assert_eq!(again["waypoints"], wide["waypoints"]);
    assert_ne!(
        wide["setup"]["navmesh_polygons"],
        fresh["setup"]["navmesh_polygons"]
    );

    // A new file gets the octree and the meshes.
    let other = dir.path().join("new.oct").display().to_string();
    let first = plan(&scene, &profiles, "walker", &["--octree", &other]);
    assert_eq!(first["setup"]["cache"], "written");
    assert_eq!(first["setup"]["navmesh_cache"], "written");
    let second = plan(&scene, &profiles, "walker", &["--octree", &other]);
    assert_eq!(second["setup"]["navmesh_cache"], "hit");
    assert_eq!(second["waypoints"], fresh["waypoints"]);
}

/// A crawler's mesh saved by `build --navmesh` answers as the one built
/// in place; another crawler's size rebuilds it; one with a portal to no
/// cell is refused naming the file.
#[test]
fn a_crawlers_saved_mesh_is_read_back_and_checked() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = (scene(dir.path()), profiles(dir.path()));
    let fresh = plan(&scene, &profiles, "gecko", &[]);
    assert_eq!(fresh["navmesh"], true, "{fresh}");
    let file = dir.path().join("gecko.oct");
    let name = file.display().to_string();
    let built = build_with(&scene, &profiles, "gecko", &name);
    assert_eq!(
        built["navmesh"]["polygons"],
        fresh["setup"]["navmesh_polygons"]
    );
    let read = plan(&scene, &profiles, "gecko", &["--octree", &name]);
    assert_eq!(read["setup"]["navmesh_cache"], "hit", "{read}");
    assert_eq!(read["waypoints"], fresh["waypoints"]);
    assert_eq!(
        read["setup"]["navmesh_bytes"],
        fresh["setup"]["navmesh_bytes"]
    );
    let beetle = plan(&scene, &profiles, "beetle", &["--octree", &name]);
    assert_eq!(beetle["setup"]["navmesh_cache"], "rebuilt", "{beetle}");
    let again = plan(&scene, &profiles, "beetle", &["--octree", &name]);
    assert_eq!(again["setup"]["navmesh_cache"], "hit");
    assert_eq!(again["waypoints"], beetle["waypoints"]);
    let gecko = plan(&scene, &profiles, "gecko", &["--octree", &name]);
    assert_eq!(gecko["setup"]["navmesh_cache"], "rebuilt");

    // A portal to a cell that does not exist, checksum right.
    let stored = planner::store::read(&file).unwrap();
    let parts = stored.parts(12).unwrap();
    let mut navmesh = parts.navmesh.unwrap();
    let crawl = navmesh.crawl.as_mut().unwrap();
    crawl.portal_to[0] = u32::MAX;
    let bytes = planner::store::encode(&stored.header, &parts.tree, None, Some(&navmesh)).unwrap();
    std::fs::write(&file, bytes).unwrap();
    let e = plan_error(&scene, &profiles, "gecko", &name);
    assert!(e.contains(&name) && e.contains("portal"), "{e}");
}

#[test]
fn bad_requests_and_damaged_meshes_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, profiles) = (scene(dir.path()), profiles(dir.path()));
    let e = one_error(&["build", &scene, "--mode", "triangles", "--navmesh"]);
    assert!(e.contains("--navmesh needs --character"), "{e}");
    // A flyer has no mesh; a crawler's is saved with the octree.
    for (who, says) in [("bird", "\"bird\" flies"), ("gecko", "needs --out")] {
        let e = one_error(&[
            "build",
            &scene,
            "--profiles",
            &profiles,
            "--character",
            who,
            "--navmesh",
        ]);
        assert!(e.contains(says), "{e}");
    }

    // A mesh whose link names a polygon that does not exist, in a file
    // whose checksum is right: refused when it is read, naming the file.
    let file = dir.path().join("walker.oct");
    let name = file.display().to_string();
    build_with(&scene, &profiles, "walker", &name);
    let stored = planner::store::read(&file).unwrap();
    let parts = stored.parts(12).unwrap();
    let mut navmesh = parts.navmesh.unwrap();
    navmesh.meshes[0].links[0] = 9_999;
    let bytes = planner::store::encode(&stored.header, &parts.tree, None, Some(&navmesh)).unwrap();
    std::fs::write(&file, bytes).unwrap();
    let e = plan_error(&scene, &profiles, "walker", &name);
    assert!(e.contains(&name) && e.contains("link"), "{e}");
}
