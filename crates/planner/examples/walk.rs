//! The paper's walking run: the rabbit walks from `S1` to `T1` in scene 2,
//! round the two 45-degree ridges it cannot climb (at most 30 degrees), on
//! a navigation mesh (`cargo run --release -p planner --example walk`).

#![expect(clippy::print_stdout, reason = "an example prints its answer")]

use std::error::Error;

use planner::glam::DVec3;
use planner::{Endpoint, LoadOptions, PlanOptions, Planner, Profiles, Status};

fn main() -> Result<(), Box<dyn Error>> {
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let profiles = Profiles::load(format!("{assets}/characters.toml"))?;
    let rabbit = profiles
        .get("rabbit")
        .ok_or("no rabbit in characters.toml")?;
    let scene = planner::load(
        format!("{assets}/scenes/paper_scene2.glb"),
        &LoadOptions::default(),
    )?;

    // The navigation mesh answers first; where it has no path that passes
    // the check, the surface graph does (`navmesh` in the output says which).
    let planner = Planner::builder(scene, rabbit).navmesh(true).build()?;
    for warning in &planner.setup.warnings {
        println!("warning: {warning}");
    }
    let (from, to) = (Endpoint::Marker("S1".into()), Endpoint::Marker("T1".into()));
    let path = planner.plan_between(&from, &to, &PlanOptions::default())?;
    let straight = DVec3::from(path.start).distance(path.goal.into());
    println!(
        "rabbit: {} S1 -> T1, {:.2} m ({:.2} m straight), planned in {:.1} ms, from the mesh: {:?}",
        path.status.as_str(),
        path.length.unwrap_or(0.0),
        straight,
        path.plan_ms,
        path.navmesh,
    );
    if path.status != Status::Found || path.length.unwrap_or(0.0) <= straight {
        return Err("expected a path round the ridges".into());
    }
    Ok(())
}
