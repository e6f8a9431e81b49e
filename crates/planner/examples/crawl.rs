//! The paper's crawling run: the squirrel crawls from `S2` to `T2` in
//! scene 2, over the bridge and never on the river its forbidden list
//! names (`cargo run --release -p planner --example crawl`).

#![expect(clippy::print_stdout, reason = "an example prints its answer")]

use std::collections::BTreeSet;
use std::error::Error;

use planner::{Endpoint, LoadOptions, PlanOptions, Planner, Profiles, Status};

fn main() -> Result<(), Box<dyn Error>> {
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let profiles = Profiles::load(format!("{assets}/characters.toml"))?;
    let squirrel = profiles
        .get("squirrel")
        .ok_or("no squirrel in characters.toml")?;
    println!("{} may not touch: {:?}", squirrel.name, squirrel.forbidden);
    let scene = planner::load(
        format!("{assets}/scenes/paper_scene2.glb"),
        &LoadOptions::default(),
    )?;

    let planner = Planner::builder(scene, squirrel).build()?;
    let (from, to) = (Endpoint::Marker("S2".into()), Endpoint::Marker("T2".into()));
    let path = planner.plan_between(&from, &to, &PlanOptions::default())?;

    // The objects the path's waypoints lie on, in the scene's names.
    let on: BTreeSet<&str> = path
        .waypoint_objects
        .iter()
        .flatten()
        .map(String::as_str)
        .collect();
    println!(
        "squirrel: {} S2 -> T2, {:.2} m, planned in {:.1} ms over {on:?}",
        path.status.as_str(),
        path.length.unwrap_or(0.0),
        path.plan_ms,
    );
    if path.status != Status::Found || !on.contains("bridge") || on.contains("river") {
        return Err("expected a path over the bridge, off the river".into());
    }
    Ok(())
}
