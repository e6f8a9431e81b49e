//! The paper's three runs on the shipped scenes from the command line give
//! the lengths the library gives (`planner plan SCENE --character NAME
//! --from MARKER --to MARKER --json`).

#![allow(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod common;

use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;

use octree_core::{BuildLimits, LoadOptions, UpAxis};
use planner::Profiles;
use planner::{PlanOptions, Planner};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_paper_runs_agree_with_the_library() {
    let profiles = Profiles::load(root().join("assets/characters.toml")).unwrap();
    let pool = planner::octree_build::pool(None).unwrap();
    for (scene, who, from, to) in [
        ("paper_scene1.glb", "eagle", "S", "T"),
        ("paper_scene2.glb", "rabbit", "S1", "T1"),
        ("paper_scene2.glb", "squirrel", "S2", "T2"),
    ] {
        let path = root().join("assets/scenes").join(scene);
        let out = Command::new(env!("CARGO_BIN_EXE_planner"))
            .args(["plan", path.to_str().unwrap(), "--character", who])
            .args(["--from", from, "--to", to, "--json"])
            .current_dir(root())
            .output()
            .unwrap();
        assert!(out.status.success(), "{who}: {out:?}");
        let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(cli["status"], "found", "{who}");
        let loaded = Arc::new(octree_core::load(&path, &LoadOptions::up(UpAxis::Y)).unwrap());
        let character = profiles.get(who).unwrap();
        let planner = Planner::new(
            Arc::clone(&loaded),
            UpAxis::Y,
            character,
            planner::flight::DEFAULT_REFINE,
            None,
            &pool,
            &BuildLimits::default(),
        )
        .unwrap();
        let marker = |name: &str| loaded.to_world(loaded.marker(name).unwrap().position);
        let api = planner
            .plan(marker(from), marker(to), &PlanOptions::default())
            .unwrap();
        let (a, c) = (api.length.unwrap(), cli["length"].as_f64().unwrap());
        assert!(
            (a - c).abs() <= 1e-9 * a,
            "{who}: library {a}, command line {c}"
        );
        assert_eq!(
            api.waypoints.len(),
            cli["waypoints"].as_array().unwrap().len()
        );
    }
}

/// The squirrel's path over the bridge exported as an animated GLB: it
/// parses with the `gltf` crate, and the Khronos validator (when
/// `GLTF_TRANSFORM` names `gltf-transform`; `.ci/run` requires it) finds
/// no error or warning.
#[test]
fn a_crawl_on_the_shipped_scene_exports_to_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("squirrel.glb");
    let scene = root().join("assets/scenes/paper_scene2.glb");
    let out = Command::new(env!("CARGO_BIN_EXE_planner"))
        .args(["plan", scene.to_str().unwrap(), "--character", "squirrel"])
        .args([
            "--from",
            "S2",
            "--to",
            "T2",
            "--out",
            out_path.to_str().unwrap(),
        ])
        .current_dir(root())
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let doc = gltf::Gltf::open(&out_path).unwrap();
    assert_eq!(doc.animations().count(), 1);
    assert!(doc.nodes().any(|n| n.name() == Some("squirrel")));
    common::validate_with_gltf_transform(&out_path);
}

/// Issue 20's query: a drone between two points 0.5 m under scene 2's
/// ground (the viewer used to plan from clicks at the scene's floor plus
/// the fly height). The start lies inside the ground's grown cells, the
/// goal in the free space under the terrain, which reaches the root
/// cube's bottom. Before the free-space components, the start snapped
/// up into the air and the search exhausted the air above the ground
/// (260,854 leaves, 21 s) for a `partial` answer; now the start moves
/// into the goal's component (0.24 m down), found in 275 leaves (1,320
/// before the crossing points toward the goal). Across edges and corners
/// (no components) the old search runs.
#[test]
fn a_drone_between_two_points_under_the_ground_is_answered_quickly() {
    let scene = root().join("assets/scenes/paper_scene2.glb");
    let profiles = root().join("assets/characters.toml");
    let out = common::ok_json(&[
        "plan",
        scene.to_str().unwrap(),
        "--profiles",
        profiles.to_str().unwrap(),
        "--character",
        "drone",
        "--from",
        "17.5,-0.5,33.5",
        "--to",
        "25.29,-0.5,-21.84",
        "--json",
    ]);
    assert_eq!(out["status"], "found", "{out}");
    assert_eq!(out["validated"], "swept_box");
    assert!(out["expanded"].as_u64().unwrap() <= 1_000, "{out}");
    // Both ends stay within the drone's snap distance (its 0.6 m edge).
    assert!(out["snap_distance"].as_f64().unwrap() <= 0.6, "{out}");
    // No shorter than the straight line between the asked points, and
    // within a percent of it (the ground is nearly flat there).
    let straight = ((25.29f64 - 17.5).powi(2) + (-21.84f64 - 33.5).powi(2)).sqrt();
    let length = out["length"].as_f64().unwrap();
    assert!(
        length >= straight - 0.6 && length <= straight * 1.01,
        "{length} vs {straight}"
    );
    assert_eq!(out["setup"]["components"], 28);
    assert_eq!(out["setup"]["sealed_components"], 26);
}
