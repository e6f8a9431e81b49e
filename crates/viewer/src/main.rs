//! The viewer. The egui + wgpu window is the subject of its own issue; until
//! it lands, this binary loads the scene it is given and prints the same
//! summary as `planner info`, so the README's first command already does the
//! main job of reading a user's scene and reporting on it.
#![allow(clippy::print_stdout, reason = "prints the scene summary")]

use std::process::ExitCode;
use std::time::Instant;

use octree_core::{LoadOptions, UpAxis};
use planner::summary::SceneSummary;

fn main() -> ExitCode {
    let mut up = UpAxis::Y;
    let mut scene = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--up" => match args.next().as_deref() {
                Some("y") => up = UpAxis::Y,
                Some("z") => up = UpAxis::Z,
                other => {
                    eprintln!("error: --up takes y or z, not {other:?}");
                    return ExitCode::from(2);
                }
            },
            "-h" | "--help" => {
                println!("usage: viewer SCENE [--up y|z]");
                return ExitCode::SUCCESS;
            }
            _ if scene.is_none() => scene = Some(arg),
            _ => {
                eprintln!("error: unexpected argument {arg:?} (usage: viewer SCENE [--up y|z])");
                return ExitCode::from(2);
            }
        }
    }
    let Some(scene) = scene else {
        eprintln!(
            "error: no scene given (usage: viewer SCENE [--up y|z]); the window and the bundled scene are not built yet"
        );
        return ExitCode::from(2);
    };
    let start = Instant::now();
    match octree_core::load(&scene, &LoadOptions { up }) {
        Ok(loaded) => {
            let ms = start.elapsed().as_secs_f64() * 1e3;
            println!("{}", SceneSummary::new(&loaded, &scene, up, ms).to_text());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
