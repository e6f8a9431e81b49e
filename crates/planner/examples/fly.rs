//! The paper's first run: the eagle flies from `S` to `T` through the
//! trees of scene 1 (`cargo run --release -p planner --example fly`).
//!
//! Give another scene, character and markers as arguments:
//! `fly SCENE CHARACTER FROM TO` (the character from
//! `assets/characters.toml`).

#![expect(clippy::print_stdout, reason = "an example prints its answer")]

use std::error::Error;

use planner::{Endpoint, LoadOptions, PlanOptions, Planner, Profiles, Status};

fn main() -> Result<(), Box<dyn Error>> {
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or_else(|| default.to_owned());
    let scene_path = arg(0, &format!("{assets}/scenes/paper_scene1.glb"));
    let profiles = Profiles::load(format!("{assets}/characters.toml"))?;
    let name = arg(1, "eagle");
    let eagle = profiles
        .get(&name)
        .ok_or(format!("no character {name:?}"))?;

    let scene = planner::load(&scene_path, &LoadOptions::default())?;
    let planner = Planner::builder(scene, eagle).build()?;
    let (from, to): (Endpoint, Endpoint) = (arg(2, "S").parse()?, arg(3, "T").parse()?);
    let path = planner.plan_between(&from, &to, &PlanOptions::default())?;

    println!(
        "{}: {} from {from:?} to {to:?}, {:.2} m in {} waypoints, planned in {:.1} ms (octree built in {:.0} ms)",
        eagle.name,
        path.status.as_str(),
        path.length.unwrap_or(0.0),
        path.waypoints.len(),
        path.plan_ms,
        planner.setup.build_ms,
    );
    if path.status != Status::Found {
        return Err(format!("expected a path, got {}", path.status.as_str()).into());
    }
    Ok(())
}
