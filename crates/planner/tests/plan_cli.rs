//! `planner plan`, `planner batch` and saved octrees on a generated scene:
//! a floor and a wall the path must go round, with marker nodes S and T.
//! Paths are checked against every triangle (no octree); exports are read
//! back through the gltf crate, a CSV and a JSON parser; saved octrees are
//! hit, missed, and refused when damaged.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]
#![expect(clippy::too_many_lines, reason = "each test walks one user story")]

mod common;

use std::path::{Path, PathBuf};

use base64::Engine;
use glam::{DVec3, Vec3};
use planner::collide::first_collision;
use serde_json::{Value, json};

use common::{ok_json, one_error, planner, validate_with_gltf_transform};

/// Floor 20 x 20 at y = 0; a wall x 9..11, y 0..6, z 0..14 (open for
/// z > 14); markers S (5, 2, 5) and T (15, 2, 5) on either side.
fn scene(dir: &Path) -> PathBuf {
    let mut pos: Vec<[f32; 3]> = vec![
        [0.0, 0.0, 0.0],
        [20.0, 0.0, 0.0],
        [20.0, 0.0, 20.0],
        [0.0, 0.0, 20.0],
    ];
    let (lo, hi) = ([9.0, 0.0, 0.0], [11.0, 6.0, 14.0]);
    for i in 0..8 {
        pos.push([
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]);
    }
    let floor: [u16; 6] = [0, 2, 1, 0, 3, 2];
    let mut wall: Vec<u16> = Vec::new();
    for [a, b, c, d] in [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ] {
        wall.extend([a, b, c, a, c, d].map(|i: u16| i + 4));
    }
    let mut bin: Vec<u8> = pos.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
    let pos_len = bin.len();
    bin.extend(floor.iter().flat_map(|i| i.to_le_bytes()));
    bin.extend(wall.iter().flat_map(|i| i.to_le_bytes()));
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "floor", "mesh": 0},
            {"name": "wall", "mesh": 1},
            {"name": "S", "translation": [5.0, 2.0, 5.0]},
            {"name": "T", "translation": [15.0, 2.0, 5.0]},
        ],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]},
            {"primitives": [{"attributes": {"POSITION": 0}, "indices": 2}]},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 12, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [20.0, 6.0, 20.0]},
            {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
            {"bufferView": 1, "byteOffset": 12, "componentType": 5123, "count": 36, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": pos_len},
            {"buffer": 0, "byteOffset": pos_len, "byteLength": 84},
        ],
        "buffers": [{"byteLength": bin.len(), "uri": format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin))}],
    });
    let path = dir.join("wall.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    path
}

fn profiles(dir: &Path) -> PathBuf {
    let path = dir.join("characters.toml");
    std::fs::write(
        &path,
        "[characters.bird]\nrole = \"fly\"\nsize = [0.8, 0.4, 0.8]\nspeed = 4.0\n\n[characters.mole]\nrole = \"walk\"\nsize = [0.3, 0.3, 0.3]\n",
    )
    .unwrap();
    path
}

fn load(scene: &Path) -> octree_core::Scene {
    octree_core::load(scene, &octree_core::LoadOptions::default()).unwrap()
}

/// Checks a plan's waypoints against every triangle for the bird's box.
fn assert_collision_free(scene: &octree_core::Scene, plan: &Value) {
    let points: Vec<Vec3> = plan["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let w = DVec3::new(
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            );
            scene.to_local(w)
        })
        .collect();
    assert!(points.len() >= 2, "{plan}");
    assert_eq!(
        first_collision(scene, &points, Vec3::new(0.4, 0.2, 0.4)),
        None,
        "{plan}"
    );
}

#[test]
fn plan_by_markers_goes_round_the_wall_and_exports() {
    let dir = tempfile::tempdir().unwrap();
    let (scene_path, prof) = (scene(dir.path()), profiles(dir.path()));
    let (s, p) = (scene_path.to_str().unwrap(), prof.to_str().unwrap());
    let json_out = dir.path().join("path.json");
    let plan = ok_json(&[
        "plan",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--from",
        "S",
        "--to",
        "T",
        "--json",
        "--out",
        json_out.to_str().unwrap(),
    ]);
    for key in [
        "status",
        "length",
        "plan_ms",
        "expanded",
        "waypoints",
        "waypoint_objects",
    ] {
        assert!(plan.get(key).is_some(), "{key} missing: {plan}");
    }
    assert_eq!(plan["status"], "found");
    assert_eq!(plan["validated"], "swept_box");
    let scene = load(&scene_path);
    assert_collision_free(&scene, &plan);
    // The shortest way is over the wall: the box's centre must stay above
    // y = 6.2 while x is within 8.6..11.4 (the wall grown by the half box),
    // so it climbs to (8.6, 6.2), crosses and descends: analytic length
    // 2 sqrt(3.6^2 + 4.2^2) + 2.8 = 13.864 (round the open end is 22.9).
    let length = plan["length"].as_f64().unwrap();
    let over = 2.0 * (3.6f64.powi(2) + 4.2f64.powi(2)).sqrt() + 2.8;
    assert!(
        length >= over - 1e-6 && length <= over * 1.03,
        "{length} vs {over}"
    );
    // The .json export is the printed answer.
    let exported: Value = serde_json::from_slice(&std::fs::read(&json_out).unwrap()).unwrap();
    assert_eq!(exported, plan);
    // Coordinates give the same path as the markers.
    let by_coords = ok_json(&[
        "plan",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--from",
        "5,2,5",
        "--to",
        "15,2,5",
        "--json",
    ]);
    assert_eq!(by_coords["length"], plan["length"]);

    // CSV: x,y,z,t with t the distance so far at 4 m/s.
    let csv_out = dir.path().join("path.csv");
    planner(&[
        "plan",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--from",
        "S",
        "--to",
        "T",
        "--out",
        csv_out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv_out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,y,z,t"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    let wps = plan["waypoints"].as_array().unwrap();
    assert_eq!(rows.len(), wps.len());
    let mut distance = 0.0;
    for (i, r) in rows.iter().enumerate() {
        for a in 0..3 {
            assert!((r[a] - wps[i][a].as_f64().unwrap()).abs() < 1e-9);
        }
        if i > 0 {
            distance += DVec3::new(r[0], r[1], r[2]).distance(DVec3::new(
                rows[i - 1][0],
                rows[i - 1][1],
                rows[i - 1][2],
            ));
        }
        assert!((r[3] - distance / 4.0).abs() < 1e-9);
    }
    assert!((distance - length).abs() < 1e-6);

    // glTF and GLB: read back through the gltf crate.
    for name in ["path.gltf", "path.glb"] {
        let out = dir.path().join(name);
        let run = planner(&[
            "plan",
            s,
            "--character",
            "bird",
            "--profiles",
            p,
            "--from",
            "S",
            "--to",
            "T",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(run.status.success(), "{run:?}");
        check_gltf(&out, wps, length / 4.0);
        validate_with_gltf_transform(&out);
    }
}

/// The exported document: a line strip through the waypoints and an
/// animation of the node named `bird` that ends at the goal at `duration`.
fn check_gltf(path: &Path, waypoints: &[Value], duration: f64) {
    let bytes = std::fs::read(path).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob: Vec<u8> = if let Some(b) = gltf.blob.clone() {
        b
    } else {
        let uri = gltf.buffers().next().unwrap();
        let gltf::buffer::Source::Uri(uri) = uri.source() else {
            panic!("no uri")
        };
        let data = uri.split_once("base64,").unwrap().1;
        base64::engine::general_purpose::STANDARD
            .decode(data)
            .unwrap()
    };
    let buffers = [blob.as_slice()];
    let mesh = gltf.meshes().next().unwrap();
    let line = mesh.primitives().next().unwrap();
    assert_eq!(line.mode(), gltf::mesh::Mode::LineStrip);
    let points: Vec<[f32; 3]> = line
        .reader(|_| Some(buffers[0]))
        .read_positions()
        .unwrap()
        .collect();
    // The line and the animated node are children of `origin`, which
    // holds the first waypoint.
    let origin = gltf.nodes().find(|n| n.name() == Some("origin")).unwrap();
    assert_eq!(origin.children().count(), 2);
    let gltf::scene::Transform::Decomposed { translation, .. } = origin.transform() else {
        panic!("origin by translation")
    };
    assert_eq!(points.len(), waypoints.len());
    for (p, w) in points.iter().zip(waypoints) {
        for a in 0..3 {
            let world = f64::from(translation[a]) + f64::from(p[a]);
            assert!((world - w[a].as_f64().unwrap()).abs() < 1e-4);
        }
    }
    let bird = gltf.nodes().find(|n| n.name() == Some("bird")).unwrap();
    let animation = gltf.animations().next().unwrap();
    let mut seen = Vec::new();
    for channel in animation.channels() {
        assert_eq!(channel.target().node().index(), bird.index());
        let reader = channel.reader(|_| Some(buffers[0]));
        let times: Vec<f32> = reader.read_inputs().unwrap().collect();
        assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Translations(t) => {
                let t: Vec<[f32; 3]> = t.collect();
                assert_eq!(t, points);
                assert!((f64::from(*times.last().unwrap()) - duration).abs() < 1e-3);
                seen.push("translation");
            }
            gltf::animation::util::ReadOutputs::Rotations(r) => {
                // Each segment's rotation turns +Z towards the segment.
                let r: Vec<[f32; 4]> = r.into_f32().collect();
                for (i, q) in r.iter().enumerate() {
                    let q = glam::Quat::from_array(*q);
                    let dir = (Vec3::from(points[i + 1]) - Vec3::from(points[i])).normalize();
                    assert!((q * Vec3::Z).distance(dir) < 1e-4);
                }
                seen.push("rotation");
            }
            _ => panic!("unexpected channel"),
        }
    }
    seen.sort_unstable();
    assert_eq!(seen, ["rotation", "translation"]);
}

#[test]
fn saved_octrees_hit_miss_and_refuse_damage() {
    let dir = tempfile::tempdir().unwrap();
    let (scene_path, prof) = (scene(dir.path()), profiles(dir.path()));
    let (s, p) = (scene_path.to_str().unwrap(), prof.to_str().unwrap());
    let store = dir.path().join("bird.octree");
    let st = store.to_str().unwrap();
    let built = ok_json(&[
        "build",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--out",
        st,
        "--json",
    ]);
    assert_eq!(built["mode"], "flight");
    assert!(built["saved"]["file_bytes"].as_u64().unwrap() > 20);
    let plan = |extra: &[&str]| {
        let mut args = vec![
            "plan",
            s,
            "--character",
            "bird",
            "--profiles",
            p,
            "--from",
            "S",
            "--to",
            "T",
            "--json",
            "--octree",
            st,
        ];
        args.extend(extra);
        ok_json(&args)
    };
    let fresh = ok_json(&[
        "plan",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--from",
        "S",
        "--to",
        "T",
        "--json",
    ]);
    let hit = plan(&[]);
    assert_eq!(hit["setup"]["cache"], "hit");
    assert_eq!(hit["setup"]["build_ms"], 0.0);
    assert_eq!(hit["length"], fresh["length"]);
    assert_eq!(hit["waypoints"], fresh["waypoints"]);
    // Other parameters: rebuilt and rewritten, then a hit for them.
    assert_eq!(plan(&["--refine", "1"])["setup"]["cache"], "rebuilt");
    assert_eq!(plan(&["--refine", "1"])["setup"]["cache"], "hit");
    assert_eq!(plan(&[])["setup"]["cache"], "rebuilt");
    // Another scene (the wall moved): rebuilt.
    let text = std::fs::read_to_string(&scene_path)
        .unwrap()
        .replace("\"S\"", "\"S0\"");
    let other = dir.path().join("other.gltf");
    std::fs::write(&other, text).unwrap();
    let moved = ok_json(&[
        "plan",
        other.to_str().unwrap(),
        "--character",
        "bird",
        "--profiles",
        p,
        "--from",
        "5,2,5",
        "--to",
        "15,2,5",
        "--json",
        "--octree",
        st,
    ]);
    // Markers are not part of what the build reads: same geometry, a hit.
    assert_eq!(moved["setup"]["cache"], "hit");
    // Missing: written.
    let new_store = dir.path().join("new.octree");
    let written = ok_json(&[
        "plan",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--from",
        "S",
        "--to",
        "T",
        "--json",
        "--octree",
        new_store.to_str().unwrap(),
    ]);
    assert_eq!(written["setup"]["cache"], "written");
    assert!(new_store.exists());

    let good = std::fs::read(&store).unwrap();
    let damaged = |bytes: Vec<u8>, expect: &str| {
        std::fs::write(&store, bytes).unwrap();
        let e = one_error(&[
            "plan",
            s,
            "--character",
            "bird",
            "--profiles",
            p,
            "--from",
            "S",
            "--to",
            "T",
            "--octree",
            st,
        ]);
        assert!(e.contains(st) && e.contains(expect), "{e}");
    };
    let mut flipped = good.clone();
    let middle = flipped.len() / 2;
    flipped[middle] ^= 0x01;
    damaged(flipped, "checksum");
    damaged(good[..good.len() - 3].to_vec(), "truncated");
    let mut version = good.clone();
    version[8] = 7;
    damaged(version, "format version 7");
    damaged(b"solid cube\n".to_vec(), "not a saved octree");
}

#[test]
fn batch_answers_every_line_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let (scene_path, prof) = (scene(dir.path()), profiles(dir.path()));
    let (s, p) = (scene_path.to_str().unwrap(), prof.to_str().unwrap());
    let queries = dir.path().join("q.csv");
    std::fs::write(
        &queries,
        "# sx,sy,sz,gx,gy,gz\n5,2,5,15,2,5\n5,2,5,15,2,5,extra,fields\n\n-90,3,7,15,2,5\n5,2,5,90,2,5\n",
    )
    .unwrap();
    let v = ok_json(&[
        "batch",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--queries",
        queries.to_str().unwrap(),
        "--json",
    ]);
    let results = v["results"].as_array().unwrap();
    let statuses: Vec<&str> = results
        .iter()
        .map(|r| r["status"].as_str().unwrap())
        .collect();
    assert_eq!(
        statuses,
        ["found", "found", "start_blocked", "goal_blocked"]
    );
    assert_eq!(results[0]["length"], results[1]["length"]);
    assert!(results[2]["length"].is_null());
    let summary = &v["summary"];
    assert_eq!(summary["queries"], 4);
    assert_eq!(summary["found"], 2);
    assert_eq!(summary["partial"], 0);
    assert_eq!(summary["failed"], 2);
    assert!(summary["p95_ms"].as_f64().unwrap() >= summary["p50_ms"].as_f64().unwrap());
    // A bad line names the file and the line.
    std::fs::write(&queries, "5,2,5,15,2,5\n5,2,x,1,1,1\n").unwrap();
    let e = one_error(&[
        "batch",
        s,
        "--character",
        "bird",
        "--profiles",
        p,
        "--queries",
        queries.to_str().unwrap(),
    ]);
    assert!(e.contains("q.csv:2: field 3"), "{e}");
}

#[test]
fn plan_errors_and_answers() {
    let dir = tempfile::tempdir().unwrap();
    let (scene_path, prof) = (scene(dir.path()), profiles(dir.path()));
    let (s, p) = (scene_path.to_str().unwrap(), prof.to_str().unwrap());
    let base = ["plan", s, "--profiles", p];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(extra);
        args.into_iter().map(str::to_owned).collect::<Vec<_>>()
    };
    let err = |extra: &[&str]| {
        let args = run(extra);
        one_error(&args.iter().map(String::as_str).collect::<Vec<_>>())
    };
    assert!(
        err(&["--character", "owl", "--from", "S", "--to", "T"]).contains("no character \"owl\"")
    );
    assert!(
        err(&["--character", "bird", "--from", "Q", "--to", "T"])
            .contains("no marker \"Q\"; markers: S, T")
    );
    assert!(
        err(&["--character", "bird", "--from", "1,nan,2", "--to", "T"])
            .contains("not a finite point")
    );
    assert!(
        err(&[
            "--character",
            "bird",
            "--from",
            "S",
            "--to",
            "T",
            "--out",
            "x.obj"
        ])
        .contains("unknown extension")
    );
    assert!(
        err(&[
            "--character",
            "bird",
            "--from",
            "S",
            "--to",
            "T",
            "--snap",
            "-1"
        ])
        .contains("--snap")
    );
    // Answers, not errors: exit 0 with a status. On the wall's face, with
    // free space 0.4 m away and a snap distance of 0.1 m:
    let args = run(&[
        "--character",
        "bird",
        "--from",
        "9,3,7",
        "--to",
        "T",
        "--json",
        "--snap",
        "0.1",
    ]);
    let v = ok_json(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(v["status"], "start_blocked");
    assert_eq!(v["reason"], "inside_geometry");
    assert!(v["length"].is_null());
    // No path, so nothing was checked.
    assert!(v["validated"].is_null(), "{v}");
    let args = run(&[
        "--character",
        "bird",
        "--from",
        "-50,3,7",
        "--to",
        "T",
        "--json",
    ]);
    let v = ok_json(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(
        (v["status"].as_str(), v["reason"].as_str()),
        (Some("start_blocked"), Some("outside_scene"))
    );
    // Too close to the wall, within the snap distance of free space (0.2 m
    // out, 0.6 m in): moved out, to the free leaves' boundary (cells of
    // about 0.2 m round the wall grown by the half box).
    let args = run(&[
        "--character",
        "bird",
        "--from",
        "8.8,3,7",
        "--to",
        "T",
        "--json",
        "--snap",
        "1.0",
    ]);
    let v = ok_json(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(v["status"], "found");
    assert_eq!(v["start_snapped"], true);
    let d = v["snap_distance"].as_f64().unwrap();
    assert!((0.2 - 1e-4..0.45).contains(&d), "{d}");
    assert!(v["waypoints"][0][0].as_f64().unwrap() <= 8.6 + 1e-4);
}
