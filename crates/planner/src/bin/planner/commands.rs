//! What each command does: load, build or plan with the library, and
//! print the answer as JSON or text.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use octree_core::{BuildLimits, LoadOptions, Marking, OccupancyParams, Resolution, Scene};
use octree_core::{TriangleParams, UpAxis};
use planner::Role;
use planner::movingai::{self, VoxelMap};
use planner::navmesh::{WalkMesh, WalkerMeshes};
use planner::octree_build::{BuildRequest, NavmeshReport, SavedReport};
use planner::summary::SceneSummary;
use planner::{Character, Profiles};
use planner::{Endpoint, PlanOptions, PlanOutput, Planner, Search, Setup};
use serde::Serialize;

use crate::args::{BuildArgs, MarkingArg, Mode, PlanArgs, SearchMode, Up};
use crate::batch::{BatchResult, BatchSummary, parse_queries};
use crate::error::CliError;
use crate::{emit, text, with_progress};

/// Prints `report` as one JSON object, or as `text`.
fn print<T: Serialize>(
    json: bool,
    report: &T,
    text: impl FnOnce(&T) -> String,
) -> Result<(), CliError> {
    if json {
        emit(&serde_json::to_string(report)?);
    } else {
        emit(&text(report));
    }
    Ok(())
}

/// `planner info`.
pub(crate) fn info(scene: &Path, up: Up, json: bool) -> Result<(), CliError> {
    let options = LoadOptions::up(up.into());
    let start = Instant::now();
    let loaded = octree_core::load(scene, &options)?;
    let load_ms = start.elapsed().as_secs_f64() * 1e3;
    let summary = SceneSummary::new(&loaded, &scene.display().to_string(), options.up, load_ms);
    print(json, &summary, text::scene_summary)
}

/// `planner movingai`.
pub(crate) fn movingai(
    map: &Path,
    scen: &Path,
    mode: SearchMode,
    limit: Option<usize>,
    run: &movingai::OctreeRun,
    json: bool,
) -> Result<(), CliError> {
    let start = Instant::now();
    let voxels = VoxelMap::load(map)?;
    let problems = movingai::load_scenarios(scen)?;
    let load_ms = start.elapsed().as_secs_f64() * 1e3;
    let problems = movingai::spread(&problems, limit);
    let report = match mode {
        SearchMode::Grid => movingai::run_grid(&voxels, &problems, load_ms),
        SearchMode::Octree => movingai::run_octree(&voxels, &problems, load_ms, run)?,
    };
    print(json, &report, text::movingai_report)
}

/// What `build` builds: a character's structure, or the octree the mode
/// flags describe.
fn build_request(args: &BuildArgs) -> Result<BuildRequest, CliError> {
    Ok(match (&args.character, args.mode) {
        (Some(name), _) => {
            // Walkers and crawlers plan over the triangle octree (the
            // surface graph is rebuilt from it, with their forbidden
            // objects).
            BuildRequest::for_character(&character_named(&args.profiles, name)?, args.refine)
        }
        (None, Some(Mode::Sampled) | None) => {
            let resolution = match (args.agent_size, args.cell_size) {
                (_, Some(c)) => Resolution::CellSize(c),
                (Some(l), None) => Resolution::AgentSize(l),
                (None, None) => {
                    return Err(CliError::Argument(
                        "sampled mode needs --agent-size or --cell-size".to_owned(),
                    ));
                }
            };
            let marking = match args.marking {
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
            max_per_leaf: args.max_per_leaf,
            max_depth: args.max_depth,
            ..TriangleParams::default()
        }),
    })
}

/// `planner build`.
pub(crate) fn build(args: &BuildArgs) -> Result<(), CliError> {
    let limits = limits(args.memory_budget)?;
    let up: UpAxis = args.up.into();
    let loaded = Arc::new(octree_core::load(&args.scene, &LoadOptions::up(up))?);
    let request = build_request(args)?;
    // A walker's or a crawler's navigation mesh, checked before the
    // octree's build.
    let mesh_for = match (&args.character, args.navmesh) {
        (_, false) => None,
        (Some(name), true) => {
            let character = character_named(&args.profiles, name)?;
            if character.role == Role::Fly {
                return Err(CliError::Argument(format!(
                    "--navmesh: {name:?} flies (navigation meshes are for walkers and crawlers)"
                )));
            }
            if character.role == Role::Crawl && args.out.is_none() {
                return Err(CliError::Argument(
                    "--navmesh for a crawler needs --out (its mesh is saved with the octree)"
                        .to_owned(),
                ));
            }
            Some(character)
        }
        (None, true) => {
            return Err(CliError::Argument(
                "--navmesh needs --character (a walker or a crawler)".to_owned(),
            ));
        }
    };
    let walker = mesh_for.as_ref().filter(|c| c.role == Role::Walk);
    let crawler = mesh_for.as_ref().filter(|c| c.role == Role::Crawl);
    let (mut report, tree, components) = with_progress(!args.json, "building the octree", || {
        planner::octree_build::run(&loaded, &request, args.threads, &limits)
    })?;
    let meshes = match walker {
        Some(character) => {
            let clock = Instant::now();
            let pool = planner::octree_build::pool(args.threads)?;
            let built = with_progress(!args.json, "building the navigation meshes", || {
                pool.install(|| WalkerMeshes::build(&loaded, character))
            })
            .map_err(|source| CliError::Navmesh {
                scene: args.scene.clone(),
                source,
            })?;
            report.navmesh = Some(NavmeshReport {
                build_ms: clock.elapsed().as_secs_f64() * 1e3,
                polygons: built.meshes.iter().map(WalkMesh::polygon_count).sum(),
                bytes: built.meshes.iter().map(WalkMesh::heap_bytes).sum(),
            });
            Some(built.to_saved())
        }
        None => None,
    };
    if let Some(path) = &args.out {
        let clock = Instant::now();
        let header = planner::store::StoreHeader::new(&loaded, up, request.key());
        planner::store::save(path, &header, &tree, components.as_ref(), meshes.as_ref())?;
        let save_ms = clock.elapsed().as_secs_f64() * 1e3;
        if let Some(character) = crawler {
            // The crawler's mesh is cut from its surface model: a planner
            // over the file just saved builds it and writes it in.
            report.navmesh = Some(crawl_mesh_into(&loaded, character, args, path, &limits)?);
        }
        report.saved = Some(SavedReport {
            path: path.display().to_string(),
            file_bytes: std::fs::metadata(path).map_or(0, |m| m.len()),
            save_ms,
        });
    }
    print(args.json, &report, text::build_report)
}

/// `build --navmesh` for a crawler: its mesh built over the octree saved
/// at `path` and written into that file.
fn crawl_mesh_into(
    loaded: &Arc<Scene>,
    character: &Character,
    args: &BuildArgs,
    path: &Path,
    limits: &BuildLimits,
) -> Result<NavmeshReport, CliError> {
    let pool = planner::octree_build::pool(args.threads)?;
    let mut planner = Planner::new(
        Arc::clone(loaded),
        args.up.into(),
        character,
        args.refine,
        Some(path),
        &pool,
        limits,
    )?;
    with_progress(!args.json, "building the navigation mesh", || {
        pool.install(|| planner.attach_navmesh())
    })?;
    Ok(NavmeshReport {
        build_ms: planner.setup.navmesh_ms.unwrap_or(0.0),
        polygons: planner.setup.navmesh_polygons.unwrap_or(0),
        bytes: planner.setup.navmesh_bytes.unwrap_or(0),
    })
}

/// What `plan --json` prints (and a `.json` export holds).
#[derive(Serialize)]
pub(crate) struct PlanReport {
    #[serde(flatten)]
    pub(crate) plan: PlanOutput,
    pub(crate) scene: String,
    pub(crate) load_ms: f64,
    /// Scene edits applied (`--edits`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) edits: Option<usize>,
    pub(crate) setup: Setup,
}

/// `planner plan`.
pub(crate) fn plan(
    args: &PlanArgs,
    from: &str,
    to: &str,
    out: Option<&Path>,
) -> Result<(), CliError> {
    let endpoint = |flag, text: &str| {
        text.parse::<Endpoint>()
            .map_err(|source| CliError::Endpoint { flag, source })
    };
    let (from, to) = (endpoint("--from", from)?, endpoint("--to", to)?);
    if let Some(out) = out {
        planner::export::Format::of(out)?;
    }
    let session = Session::open(args)?;
    let planner = session.planner(args)?;
    let resolve = |flag, e: &Endpoint| {
        e.resolve(&session.scene)
            .map_err(|source| CliError::Endpoint { flag, source })
    };
    let (start, goal) = (resolve("--from", &from)?, resolve("--to", &to)?);
    let plan = planner.plan(start, goal, &plan_options(args))?;
    let report = PlanReport {
        plan,
        scene: args.scene.display().to_string(),
        load_ms: session.load_ms,
        edits: session.edits,
        setup: planner.setup.clone(),
    };
    if let Some(out) = out {
        planner::export::write(out, &report.plan, planner.character(), &report)?;
    }
    print(args.json, &report, text::plan_report)
}

/// What `batch --json` prints.
#[derive(Serialize)]
pub(crate) struct BatchReport {
    pub(crate) scene: String,
    pub(crate) character: String,
    pub(crate) load_ms: f64,
    /// Scene edits applied (`--edits`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) edits: Option<usize>,
    pub(crate) setup: Setup,
    pub(crate) summary: BatchSummary,
    pub(crate) results: Vec<BatchResult>,
}

/// `planner batch`.
pub(crate) fn batch(args: &PlanArgs, queries: &Path) -> Result<(), CliError> {
    let text = std::fs::read_to_string(queries).map_err(|source| CliError::Read {
        path: queries.to_path_buf(),
        source,
    })?;
    let queries = parse_queries(&text, queries)?;
    let session = Session::open(args)?;
    let planner = session.planner(args)?;
    let options = plan_options(args);
    let mut results = Vec::with_capacity(queries.len());
    for (start, goal) in queries {
        let plan = planner.plan(start, goal, &options)?;
        results.push(BatchResult {
            status: plan.status,
            length: plan.length,
            plan_ms: plan.plan_ms,
            navmesh: plan.navmesh,
        });
    }
    let report = BatchReport {
        scene: args.scene.display().to_string(),
        character: planner.character().name.clone(),
        load_ms: session.load_ms,
        edits: session.edits,
        setup: planner.setup.clone(),
        summary: BatchSummary::new(&results),
        results,
    };
    print(args.json, &report, text::batch_report)
}

/// The search settings of the flags, for every role.
fn plan_options(args: &PlanArgs) -> PlanOptions {
    PlanOptions::from(Search {
        any_angle: !args.grid_paths,
        heuristic_weight: args.weight,
        node_budget: args.budget,
        snap: args.snap,
        partial: !args.no_partial,
        adjacency: args.adjacency.into(),
    })
}

/// `--memory-budget` in GiB as build limits.
fn limits(gib: f64) -> Result<BuildLimits, CliError> {
    if !(gib.is_finite() && gib > 0.0) {
        return Err(CliError::Argument(format!(
            "--memory-budget: {gib} is not a positive number of GiB"
        )));
    }
    Ok(BuildLimits {
        memory_budget: (gib * (1u64 << 30) as f64).min(u64::MAX as f64) as u64,
        cancel: None,
    })
}

/// The profile `name` of the file `profiles`.
fn character_named(profiles: &Path, name: &str) -> Result<Character, CliError> {
    if !profiles.exists() {
        return Err(CliError::Argument(format!(
            "{}: no such profiles file (give --profiles FILE.toml)",
            profiles.display()
        )));
    }
    let all = Profiles::load(profiles)?;
    all.get(name).cloned().ok_or_else(|| {
        CliError::Argument(format!(
            "{}: no character {name:?}; characters: {}",
            profiles.display(),
            all.names().collect::<Vec<_>>().join(", ")
        ))
    })
}

/// A loaded (and edited) scene and character for `plan` and `batch`.
struct Session {
    /// The scene as loaded, and as edited when there are edits.
    loaded: Arc<Scene>,
    scene: Arc<Scene>,
    character: Character,
    load_ms: f64,
    /// Edits applied, and the milliseconds they took.
    edits: Option<usize>,
    update_ms: Option<f64>,
    pool: rayon::ThreadPool,
    limits: BuildLimits,
}

impl Session {
    fn open(args: &PlanArgs) -> Result<Self, CliError> {
        let character = character_named(&args.profiles, &args.character)?;
        if let Some(snap) = args.snap
            && !(snap.is_finite() && snap >= 0.0)
        {
            return Err(CliError::Argument(format!(
                "--snap: {snap} is not a distance (finite, at least 0)"
            )));
        }
        let clock = Instant::now();
        let options = LoadOptions::up(args.up.into());
        let loaded = Arc::new(octree_core::load(&args.scene, &options)?);
        let load_ms = clock.elapsed().as_secs_f64() * 1e3;
        let (mut scene, mut edits, mut update_ms) = (Arc::clone(&loaded), None, None);
        if let Some(path) = &args.edits {
            let clock = Instant::now();
            let (edited, count) = planner::edits::apply_edits(&loaded, path, &options)?;
            scene = Arc::new(edited);
            edits = Some(count);
            update_ms = Some(clock.elapsed().as_secs_f64() * 1e3);
        }
        let pool = planner::octree_build::pool(args.threads)?;
        Ok(Self {
            loaded,
            scene,
            character,
            load_ms,
            edits,
            update_ms,
            pool,
            limits: limits(args.memory_budget)?,
        })
    }

    fn planner(&self, args: &PlanArgs) -> Result<Planner, CliError> {
        let show = !args.json || args.progress;
        // A saved octree is the loaded scene's: read (or built and
        // written) for it, then updated to the edited scene.
        let first = if args.octree.is_some() {
            &self.loaded
        } else {
            &self.scene
        };
        let mut planner = with_progress(show, "building the octree", || {
            let planner = Planner::new(
                Arc::clone(first),
                args.up.into(),
                &self.character,
                args.refine,
                args.octree.as_deref(),
                &self.pool,
                &self.limits,
            )?;
            if Arc::ptr_eq(first, &self.scene) {
                return Ok(planner);
            }
            planner.edited(Arc::clone(&self.scene), &self.pool, &self.limits)
        })?;
        planner.setup.update_ms = self.update_ms;
        if args.landmarks > 0 {
            planner.attach_landmarks(args.landmarks);
        }
        // A saved mesh that is damaged is an error, as a damaged octree is.
        if args.navmesh {
            self.pool.install(|| planner.attach_navmesh_or_warn())?;
        }
        for w in &planner.setup.warnings {
            eprintln!("warning: {w}");
        }
        Ok(planner)
    }
}
