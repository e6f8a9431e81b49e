//! The `planner` command line (see the workspace README and DESIGN section 5).
#![allow(clippy::print_stdout, reason = "a command line prints its results")]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use octree_core::{LoadOptions, UpAxis};
use planner::summary::SceneSummary;

#[derive(Parser)]
#[command(
    name = "planner",
    version,
    about = "Octree scene models and per-role 3D path planning"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum Up {
    Y,
    Z,
}

impl From<Up> for UpAxis {
    fn from(up: Up) -> Self {
        match up {
            Up::Y => Self::Y,
            Up::Z => Self::Z,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Load a scene and report triangles, objects, markers and bounds.
    Info {
        /// A .gltf, .glb or .obj file.
        scene: PathBuf,
        /// Which axis of the file points up (`z` maps (x, y, z) to (x, z, -y)).
        #[arg(long, value_enum, default_value = "y")]
        up: Up,
        /// Print one JSON object on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Info { scene, up, json } => {
            let options = LoadOptions { up: up.into() };
            let start = Instant::now();
            let loaded = octree_core::load(&scene, &options).map_err(|e| e.to_string())?;
            let load_ms = start.elapsed().as_secs_f64() * 1e3;
            let summary =
                SceneSummary::new(&loaded, &scene.display().to_string(), options.up, load_ms);
            if json {
                let text = serde_json::to_string(&summary).map_err(|e| e.to_string())?;
                println!("{text}");
            } else {
                println!("{}", summary.to_text());
            }
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let rendered = e.render().to_string();
            let first = rendered
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("bad arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("error: {first} (see `planner --help`)");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            // One line: messages never contain newlines, but a path could.
            eprintln!("error: {}", message.replace('\n', " "));
            ExitCode::from(2)
        }
    }
}
