//! The `planner` command line (see the workspace README and DESIGN section 5).
#![allow(clippy::print_stdout, reason = "a command line prints its results")]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use octree_core::octree::Adjacency;
use octree_core::{LoadOptions, Marking, OccupancyParams, Resolution, TriangleParams, UpAxis};
use planner::build::BuildRequest;
use planner::movingai::{self, VoxelMap};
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

#[derive(Clone, Copy, ValueEnum)]
enum Mode {
    /// Occupancy octree for flying characters.
    Sampled,
    /// Triangle octree for walking and crawling characters.
    Triangles,
}

#[derive(Clone, Copy, ValueEnum)]
enum MarkingArg {
    /// Exact triangle voxelisation (collision-safe).
    Voxel,
    /// The paper's surface samples.
    Samples,
}

#[derive(Clone, Copy, ValueEnum)]
enum SearchMode {
    /// A* on the voxels under the benchmark's move model.
    Grid,
    /// The octree flight planner, any-angle, for a point character.
    Octree,
}

#[derive(Clone, Copy, ValueEnum)]
enum AdjacencyArg {
    /// Leaves joined across faces.
    Face,
    /// Across faces and edges.
    Edge,
    /// Across faces, edges and corners.
    All,
}

impl From<AdjacencyArg> for Adjacency {
    fn from(a: AdjacencyArg) -> Self {
        match a {
            AdjacencyArg::Face => Self::Face,
            AdjacencyArg::Edge => Self::FaceEdge,
            AdjacencyArg::All => Self::All,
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
    /// Solve Moving AI 3D benchmark problems and compare with their optimal lengths.
    Movingai {
        /// A .3dmap file.
        map: PathBuf,
        /// Its .3dscen file.
        scen: PathBuf,
        /// Search to run.
        #[arg(long, value_enum, default_value = "grid")]
        mode: SearchMode,
        /// Take N problems spread evenly over the file (every floor(P/N)-th).
        #[arg(long)]
        limit: Option<usize>,
        /// Which octree leaves are joined (octree mode).
        #[arg(long, value_enum, default_value = "face")]
        adjacency: AdjacencyArg,
        /// Print one JSON object on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Build an octree of a scene and report its size and build time.
    #[command(allow_negative_numbers = true)]
    Build {
        /// A .gltf, .glb or .obj file.
        scene: PathBuf,
        /// Which octree to build.
        #[arg(long, value_enum)]
        mode: Mode,
        /// Largest box edge of the character (sampled mode: the paper's 2/3 rule).
        #[arg(long, conflicts_with = "cell_size")]
        agent_size: Option<f32>,
        /// Finest cell side in metres, grid anchored at the bounds' centre (sampled mode).
        #[arg(long)]
        cell_size: Option<f32>,
        /// How sampled mode finds gray cells.
        #[arg(long, value_enum, default_value = "voxel")]
        marking: MarkingArg,
        /// Triangles a leaf may hold before it splits (triangle mode).
        #[arg(long, default_value_t = 8)]
        max_per_leaf: usize,
        /// Deepest level (triangle mode).
        #[arg(long, default_value_t = 21)]
        max_depth: u8,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Which axis of the file points up.
        #[arg(long, value_enum, default_value = "y")]
        up: Up,
        /// Print one JSON object on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Movingai {
            map,
            scen,
            mode,
            limit,
            adjacency,
            json,
        } => {
            let start = Instant::now();
            let voxels = VoxelMap::load(&map).map_err(|e| e.to_string())?;
            let problems = movingai::load_scenarios(&scen).map_err(|e| e.to_string())?;
            let load_ms = start.elapsed().as_secs_f64() * 1e3;
            let problems = movingai::spread(&problems, limit);
            let report = match mode {
                SearchMode::Grid => movingai::run_grid(&voxels, &problems, load_ms),
                SearchMode::Octree => {
                    movingai::run_octree(&voxels, &problems, load_ms, adjacency.into())
                }
            };
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&report).map_err(|e| e.to_string())?
                );
            } else {
                println!("{}", report.to_text());
            }
            Ok(())
        }
        Command::Build {
            scene,
            mode,
            agent_size,
            cell_size,
            marking,
            max_per_leaf,
            max_depth,
            threads,
            up,
            json,
        } => {
            let options = LoadOptions { up: up.into() };
            let loaded = octree_core::load(&scene, &options).map_err(|e| e.to_string())?;
            let request = match mode {
                Mode::Sampled => {
                    let resolution = match (agent_size, cell_size) {
                        (_, Some(c)) => Resolution::CellSize(c),
                        (Some(l), None) => Resolution::AgentSize(l),
                        (None, None) => {
                            return Err("sampled mode needs --agent-size or --cell-size".to_owned());
                        }
                    };
                    let marking = match marking {
                        MarkingArg::Voxel => Marking::Voxelize,
                        MarkingArg::Samples => Marking::PaperSamples { spacing: None },
                    };
                    BuildRequest::Occupancy(OccupancyParams {
                        resolution,
                        marking,
                        ..OccupancyParams::cell(1.0)
                    })
                }
                Mode::Triangles => BuildRequest::Triangles(TriangleParams {
                    max_per_leaf,
                    max_depth,
                    ..TriangleParams::default()
                }),
            };
            let report =
                planner::build::run(&loaded, &request, threads).map_err(|e| e.to_string())?;
            if json {
                let text = serde_json::to_string(&report).map_err(|e| e.to_string())?;
                println!("{text}");
            } else {
                println!("{}", report.to_text());
            }
            Ok(())
        }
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
