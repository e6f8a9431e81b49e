//! The `planner` command line (see the workspace README and DESIGN section 5).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand, ValueEnum};
use octree_core::octree::Adjacency;
use octree_core::{
    BuildLimits, LoadOptions, Marking, OccupancyParams, Resolution, Scene, TriangleParams, UpAxis,
};
use planner::build::{BuildRequest, SavedReport};
use planner::character::{Character, Profiles, Role};
use planner::flight::{DEFAULT_REFINE, FlightOptions};
use planner::movingai::{self, VoxelMap};
use planner::plan::{
    BatchResult, BatchSummary, Endpoint, PlanOptions, PlanOutput, Planner, Setup, parse_queries,
};
use planner::summary::SceneSummary;
use planner::surface::SurfaceOptions;
use serde::Serialize;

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

/// The character and how to search for it (`plan` and `batch`).
#[derive(Args)]
#[allow(clippy::struct_excessive_bools, reason = "command-line switches")]
struct PlanArgs {
    /// A .gltf, .glb or .obj file.
    scene: PathBuf,
    /// The character's profile name.
    #[arg(long)]
    character: String,
    /// Character profiles (TOML).
    #[arg(long, default_value = "assets/characters.toml")]
    profiles: PathBuf,
    /// Which axis of the file points up.
    #[arg(long, value_enum, default_value = "y")]
    up: Up,
    /// Snap distance for a start or goal in geometry or off the surface
    /// (default: flyers and crawlers the character's largest edge,
    /// walkers 0.5 m).
    #[arg(long)]
    snap: Option<f32>,
    /// Answer `unreachable` instead of a partial path.
    #[arg(long)]
    no_partial: bool,
    /// Expanded nodes after which a search gives up.
    #[arg(long, default_value_t = 1_000_000)]
    budget: usize,
    /// Which octree leaves are joined.
    #[arg(long, value_enum, default_value = "face")]
    adjacency: AdjacencyArg,
    /// Leaf-to-leaf A* instead of any-angle paths.
    #[arg(long)]
    grid_paths: bool,
    /// Levels below the 2/3 rule near geometry (flyers).
    #[arg(long, default_value_t = DEFAULT_REFINE)]
    refine: u8,
    /// A saved octree (`planner build --character ... --out FILE`): used
    /// when it matches, rebuilt and rewritten when it does not, written
    /// when missing.
    #[arg(long)]
    octree: Option<PathBuf>,
    /// Worker threads for the build (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Show build progress on stderr even with --json.
    #[arg(long)]
    progress: bool,
    /// Memory a build may use, in GiB; a build estimated above it is refused.
    #[arg(long, default_value_t = 8.0)]
    memory_budget: f64,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    json: bool,
}

/// What `planner build` takes.
#[derive(Args)]
struct BuildArgs {
    /// A .gltf, .glb or .obj file.
    scene: PathBuf,
    /// Which octree to build (not with --character).
    #[arg(long, value_enum, required_unless_present = "character")]
    mode: Option<Mode>,
    /// Build what `plan` builds for this character (its
    /// configuration-space octree), to save with --out.
    #[arg(long, conflicts_with_all = ["mode", "agent_size", "cell_size"])]
    character: Option<String>,
    /// Character profiles (TOML), with --character.
    #[arg(long, default_value = "assets/characters.toml")]
    profiles: PathBuf,
    /// Levels below the 2/3 rule near geometry, with --character.
    #[arg(long, default_value_t = DEFAULT_REFINE)]
    refine: u8,
    /// Save the built structure here (reused by `plan --octree`).
    #[arg(long)]
    out: Option<PathBuf>,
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
    /// Memory the build may use, in GiB; a build estimated above it is refused.
    #[arg(long, default_value_t = 8.0)]
    memory_budget: f64,
    /// Which axis of the file points up.
    #[arg(long, value_enum, default_value = "y")]
    up: Up,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    json: bool,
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
    /// Plan one path for a character.
    #[command(allow_negative_numbers = true)]
    Plan {
        #[command(flatten)]
        args: PlanArgs,
        /// Start: X,Y,Z in the scene's frame, or a marker name.
        #[arg(long, allow_hyphen_values = true)]
        from: String,
        /// Goal: X,Y,Z or a marker name.
        #[arg(long, allow_hyphen_values = true)]
        to: String,
        /// Write the path: .json, .csv, .gltf or .glb.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Plan every query line (sx,sy,sz,gx,gy,gz) of a file.
    #[command(allow_negative_numbers = true)]
    Batch {
        #[command(flatten)]
        args: PlanArgs,
        /// The query file (CSV; `#` lines are comments).
        #[arg(long)]
        queries: PathBuf,
    },
    /// Build an octree of a scene and report its size and build time.
    #[command(allow_negative_numbers = true)]
    Build(BuildArgs),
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
                emit(&serde_json::to_string(&report).map_err(|e| e.to_string())?);
            } else {
                emit(&report.to_text());
            }
            Ok(())
        }
        Command::Build(args) => build_command(args),
        Command::Plan {
            args,
            from,
            to,
            out,
        } => plan_command(&args, &from, &to, out.as_deref()),
        Command::Batch { args, queries } => batch_command(&args, &queries),
        Command::Info { scene, up, json } => {
            let options = LoadOptions::up(up.into());
            let start = Instant::now();
            let loaded = octree_core::load(&scene, &options).map_err(|e| e.to_string())?;
            let load_ms = start.elapsed().as_secs_f64() * 1e3;
            let summary =
                SceneSummary::new(&loaded, &scene.display().to_string(), options.up, load_ms);
            if json {
                let text = serde_json::to_string(&summary).map_err(|e| e.to_string())?;
                emit(&text);
            } else {
                emit(&summary.to_text());
            }
            Ok(())
        }
    }
}

fn build_command(args: BuildArgs) -> Result<(), String> {
    let BuildArgs {
        scene,
        mode,
        character,
        profiles,
        refine,
        out,
        agent_size,
        cell_size,
        marking,
        max_per_leaf,
        max_depth,
        threads,
        memory_budget,
        up,
        json,
    } = args;
    let limits = limits(memory_budget)?;
    let options = LoadOptions::up(up.into());
    let loaded = octree_core::load(&scene, &options).map_err(|e| e.to_string())?;
    let request = match (character, mode) {
        (Some(name), _) => {
            let c = character_named(&profiles, &name)?;
            if c.role == Role::Fly {
                BuildRequest::Flight {
                    size: c.size,
                    refine,
                }
            } else {
                // Walkers and crawlers plan over the triangle octree (the
                // surface graph is rebuilt from it, with their forbidden
                // objects).
                BuildRequest::Triangles(TriangleParams::default())
            }
        }
        (None, Some(Mode::Sampled) | None) => {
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
        (None, Some(Mode::Triangles)) => BuildRequest::Triangles(TriangleParams {
            max_per_leaf,
            max_depth,
            ..TriangleParams::default()
        }),
    };
    let show = !json;
    let (mut report, tree, components) = with_progress(show, "building the octree", || {
        planner::build::run(&loaded, &request, threads, &limits)
    })
    .map_err(|e| e.to_string())?;
    if let Some(path) = out {
        let clock = Instant::now();
        let header = planner::store::StoreHeader::new(&loaded, up.into(), request.key());
        planner::store::save(&path, &header, &tree, components.as_ref())
            .map_err(|e| e.to_string())?;
        report.saved = Some(SavedReport {
            path: path.display().to_string(),
            file_bytes: std::fs::metadata(&path).map_or(0, |m| m.len()),
            save_ms: clock.elapsed().as_secs_f64() * 1e3,
        });
    }
    if json {
        let text = serde_json::to_string(&report).map_err(|e| e.to_string())?;
        emit(&text);
    } else {
        emit(&report.to_text());
    }
    Ok(())
}

fn plan_command(args: &PlanArgs, from: &str, to: &str, out: Option<&Path>) -> Result<(), String> {
    let from = Endpoint::parse("--from", from).map_err(|e| e.to_string())?;
    let to = Endpoint::parse("--to", to).map_err(|e| e.to_string())?;
    if let Some(out) = out {
        planner::export::Format::of(out).map_err(|e| e.to_string())?;
    }
    let session = Session::open(args)?;
    let planner = session.planner(args)?;
    let start = from
        .resolve("--from", &session.scene)
        .map_err(|e| e.to_string())?;
    let goal = to
        .resolve("--to", &session.scene)
        .map_err(|e| e.to_string())?;
    let plan = planner
        .plan(start, goal, &plan_options(args))
        .map_err(|e| e.to_string())?;
    let report = PlanReport {
        plan,
        scene: args.scene.display().to_string(),
        load_ms: session.load_ms,
        setup: planner.setup.clone(),
    };
    if let Some(out) = out {
        planner::export::write(out, &report.plan, planner.character(), &report)
            .map_err(|e| e.to_string())?;
    }
    if args.json {
        emit(&serde_json::to_string(&report).map_err(|e| e.to_string())?);
    } else {
        emit(&report.to_text());
    }
    Ok(())
}

fn batch_command(args: &PlanArgs, queries: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(queries)
        .map_err(|e| format!("{}: cannot read: {e}", queries.display()))?;
    let queries = parse_queries(&text, queries).map_err(|e| e.to_string())?;
    let session = Session::open(args)?;
    let planner = session.planner(args)?;
    let options = plan_options(args);
    let mut results = Vec::with_capacity(queries.len());
    for (start, goal) in queries {
        let plan = planner
            .plan(start, goal, &options)
            .map_err(|e| e.to_string())?;
        results.push(BatchResult {
            status: plan.status,
            length: plan.length,
            plan_ms: plan.plan_ms,
        });
    }
    let summary = BatchSummary::new(&results);
    let report = BatchReport {
        scene: args.scene.display().to_string(),
        character: planner.character().name.clone(),
        load_ms: session.load_ms,
        setup: planner.setup.clone(),
        summary,
        results,
    };
    if args.json {
        emit(&serde_json::to_string(&report).map_err(|e| e.to_string())?);
    } else {
        let s = &report.summary;
        emit(&format!(
            "{} queries: {} found, {} partial, {} failed; plan p50 {:.3} ms, p95 {:.3} ms, max {:.3} ms\nsetup: {}",
            s.queries,
            s.found,
            s.partial,
            s.failed,
            s.p50_ms,
            s.p95_ms,
            s.max_ms,
            setup_text(&report.setup)
        ));
    }
    Ok(())
}

/// Prints a line on stdout; a closed pipe (`planner ... | head`) ends the
/// program quietly instead of panicking.
fn emit(text: &str) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{text}").and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write the output: {e}");
        std::process::exit(2);
    }
}

/// Runs `work`, showing a spinner on stderr when `show` and it takes over
/// a second.
fn with_progress<T: Send>(show: bool, label: &'static str, work: impl FnOnce() -> T + Send) -> T {
    if !show {
        return work();
    }
    let (done, wait) = std::sync::mpsc::channel::<()>();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            if wait.recv_timeout(Duration::from_secs(1)).is_ok() {
                return;
            }
            let bar = indicatif::ProgressBar::new_spinner().with_message(label);
            bar.enable_steady_tick(Duration::from_millis(100));
            let _ = wait.recv();
            bar.finish_and_clear();
        });
        let out = work();
        let _ = done.send(());
        out
    })
}

fn limits(gib: f64) -> Result<BuildLimits, String> {
    if !(gib.is_finite() && gib > 0.0) {
        return Err(format!(
            "--memory-budget: {gib} is not a positive number of GiB"
        ));
    }
    Ok(BuildLimits {
        memory_budget: (gib * (1u64 << 30) as f64).min(u64::MAX as f64) as u64,
        cancel: None,
    })
}

fn character_named(profiles: &Path, name: &str) -> Result<Character, String> {
    if !profiles.exists() {
        return Err(format!(
            "{}: no such profiles file (give --profiles FILE.toml)",
            profiles.display()
        ));
    }
    let all = Profiles::load(profiles).map_err(|e| e.to_string())?;
    all.get(name).cloned().ok_or_else(|| {
        format!(
            "{}: no character {name:?}; characters: {}",
            profiles.display(),
            all.names().collect::<Vec<_>>().join(", ")
        )
    })
}

fn plan_options(args: &PlanArgs) -> PlanOptions {
    PlanOptions {
        flight: FlightOptions {
            any_angle: !args.grid_paths,
            node_budget: args.budget,
            snap: args.snap,
            partial: !args.no_partial,
            adjacency: args.adjacency.into(),
        },
        surface: SurfaceOptions {
            node_budget: args.budget,
            snap: args.snap,
            partial: !args.no_partial,
        },
    }
}

/// A loaded scene and character for `plan` and `batch`.
struct Session {
    scene: Scene,
    character: Character,
    load_ms: f64,
    pool: rayon::ThreadPool,
    limits: BuildLimits,
}

impl Session {
    fn open(args: &PlanArgs) -> Result<Self, String> {
        let character = character_named(&args.profiles, &args.character)?;
        if let Some(snap) = args.snap
            && !(snap.is_finite() && snap >= 0.0)
        {
            return Err(format!(
                "--snap: {snap} is not a distance (finite, at least 0)"
            ));
        }
        let clock = Instant::now();
        let options = LoadOptions::up(args.up.into());
        let scene = octree_core::load(&args.scene, &options).map_err(|e| e.to_string())?;
        let load_ms = clock.elapsed().as_secs_f64() * 1e3;
        let pool = planner::build::pool(args.threads).map_err(|e| e.to_string())?;
        Ok(Self {
            scene,
            character,
            load_ms,
            pool,
            limits: limits(args.memory_budget)?,
        })
    }

    fn planner(&self, args: &PlanArgs) -> Result<Planner<'_>, String> {
        let show = !args.json || args.progress;
        with_progress(show, "building the octree", || {
            Planner::new(
                &self.scene,
                args.up.into(),
                &self.character,
                args.refine,
                args.octree.as_deref(),
                &self.pool,
                &self.limits,
            )
        })
        .map_err(|e| e.to_string())
        .inspect(|p| {
            for w in &p.setup.warnings {
                eprintln!("warning: {w}");
            }
        })
    }
}

/// What `plan --json` prints (and a `.json` export holds).
#[derive(Serialize)]
struct PlanReport {
    #[serde(flatten)]
    plan: PlanOutput,
    scene: String,
    load_ms: f64,
    setup: Setup,
}

impl PlanReport {
    fn to_text(&self) -> String {
        let p = &self.plan;
        let mut out = format!("{} ({}): {}", p.character, p.role, p.status);
        if let Some(r) = p.reason {
            let _ = write!(out, " ({r})");
        }
        if let Some(len) = p.length {
            let _ = write!(out, ", {len:.3} m, {} waypoints", p.waypoints.len());
        }
        if let Some(check) = p.validated {
            let _ = write!(out, ", validated ({})", check.replace('_', " "));
        }
        let _ = write!(
            out,
            "\nsearch {:.2} ms, {} expanded, {} line-of-sight or move tests; check {:.2} ms",
            p.plan_ms, p.expanded, p.los_tests, p.validate_ms
        );
        if p.start_snapped || p.goal_snapped {
            let _ = write!(
                out,
                "\nsnapped: start {}, goal {} (up to {:.3} m)",
                p.start_snapped, p.goal_snapped, p.snap_distance
            );
        }
        let _ = write!(
            out,
            "\nload {:.1} ms; {}",
            self.load_ms,
            setup_text(&self.setup)
        );
        out
    }
}

fn setup_text(s: &Setup) -> String {
    let mut out = format!(
        "octree {:?}: build {:.1} ms on {} threads",
        s.cache, s.build_ms, s.threads
    );
    if let Some(ms) = s.store_read_ms {
        let _ = write!(out, ", read {ms:.1} ms");
    }
    if let Some(ms) = s.store_write_ms {
        let _ = write!(out, ", write {ms:.1} ms");
    }
    let _ = write!(out, ", check BVH {:.1} ms", s.bvh_ms);
    if let Some(g) = &s.surface {
        let _ = write!(
            out,
            "\nsurface graph: {} faces allowed ({} forbidden), {} nodes ({} blocked), {} moves, {} links, {} contacts, spacing {:.3} m, {:.1} MB, {:.1} ms",
            g.allowed_faces,
            g.forbidden_faces,
            g.nodes,
            g.blocked_nodes,
            g.arcs,
            g.links,
            g.contacts,
            g.spacing,
            g.bytes as f64 / 1e6,
            g.build_ms
        );
    }
    out
}

/// What `batch --json` prints.
#[derive(Serialize)]
struct BatchReport {
    scene: String,
    character: String,
    load_ms: f64,
    setup: Setup,
    summary: BatchSummary,
    results: Vec<BatchResult>,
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
