//! A path written as a file: the eagle's flight through scene 1 as an
//! animated glTF (the path as a line and a box of the eagle's size flying
//! along it at its speed), a CSV of `x,y,z,t` and the JSON answer
//! (`cargo run --release -p planner --example export [FOLDER]`; the
//! files go to the system's temporary folder unless a folder is given).

#![expect(clippy::print_stdout, reason = "an example prints its answer")]

use std::error::Error;
use std::path::PathBuf;

use planner::{Endpoint, LoadOptions, PlanOptions, Planner, Profiles, export_path};

fn main() -> Result<(), Box<dyn Error>> {
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let folder = std::env::args()
        .nth(1)
        .map_or_else(std::env::temp_dir, PathBuf::from);
    let profiles = Profiles::load(format!("{assets}/characters.toml"))?;
    let eagle = profiles.get("eagle").ok_or("no eagle in characters.toml")?;
    let scene = planner::load(
        format!("{assets}/scenes/paper_scene1.glb"),
        &LoadOptions::default(),
    )?;

    let planner = Planner::builder(scene, eagle).build()?;
    let (from, to) = (Endpoint::Marker("S".into()), Endpoint::Marker("T".into()));
    let path = planner.plan_between(&from, &to, &PlanOptions::default())?;

    for name in ["eagle.glb", "eagle.csv", "eagle.json"] {
        let file = folder.join(name);
        // The `.json` file holds the answer given as the last argument.
        export_path(&file, &path, eagle, &path)?;
        println!(
            "{}: {} bytes",
            file.display(),
            std::fs::metadata(&file)?.len()
        );
    }
    Ok(())
}
