//! Many queries at once: one planner answers from every core (a
//! `Planner` is `Sync`), here 200 random flights of the eagle through scene
//! 1 (`cargo run --release -p planner --example batch`).

#![expect(clippy::print_stdout, reason = "an example prints its answer")]

use std::error::Error;
use std::time::Instant;

use planner::glam::DVec3;
use planner::{LoadOptions, PlanOptions, Planner, Profiles, Status};
use rayon::prelude::*;

fn main() -> Result<(), Box<dyn Error>> {
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let profiles = Profiles::load(format!("{assets}/characters.toml"))?;
    let eagle = profiles.get("eagle").ok_or("no eagle in characters.toml")?;
    let scene = planner::load(
        format!("{assets}/scenes/paper_scene1.glb"),
        &LoadOptions::default(),
    )?;
    let planner = Planner::builder(scene, eagle).build()?;

    // Starts and goals spread over the scene's box (a fixed sequence, so
    // every run asks the same questions).
    let bounds = planner.scene().world_bounds();
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut point = || bounds.min + (bounds.max - bounds.min) * DVec3::new(next(), next(), next());
    let queries: Vec<(DVec3, DVec3)> = (0..200).map(|_| (point(), point())).collect();

    let clock = Instant::now();
    let answers = queries
        .par_iter()
        .map(|&(s, g)| planner.plan(s, g, &PlanOptions::default()))
        .collect::<Result<Vec<_>, _>>()?;
    let wall_ms = clock.elapsed().as_secs_f64() * 1e3;

    let count = |s: Status| answers.iter().filter(|a| a.status == s).count();
    let mut times: Vec<f64> = answers.iter().map(|a| a.plan_ms).collect();
    times.sort_by(f64::total_cmp);
    println!(
        "{} queries on {} threads in {wall_ms:.0} ms: {} found, {} partial, {} blocked or unreachable; search p50 {:.2} ms, max {:.2} ms",
        answers.len(),
        rayon::current_num_threads(),
        count(Status::Found),
        count(Status::Partial),
        answers.len() - count(Status::Found) - count(Status::Partial),
        times[times.len() / 2],
        times[times.len() - 1],
    );
    if count(Status::Found) == 0 {
        return Err("expected some flights to be found".into());
    }
    Ok(())
}
