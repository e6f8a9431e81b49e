//! Planning as `planner plan`, `planner batch` and the viewer run it: the
//! character's structure built or read from a saved octree, start and goal
//! as coordinates or marker names, and every returned path checked by
//! sweeping the character's box against a BVH of the scene's triangles
//! before it is handed out.

use std::path::Path;
use std::time::Instant;

use glam::DVec3;
use octree_core::{BuildLimits, Scene, UpAxis};
use serde::Serialize;

use crate::build::{BuildError, BuildRequest, build_tree};
use crate::character::{Character, Role};
use crate::collide::TriangleBvh;
use crate::flight::{FlightError, FlightModel, FlightOptions};
use crate::forbidden::ForbiddenSet;
use crate::outcome::{Reason, Status};
use crate::store::{self, StoreError, StoreHeader};
use crate::surface::{DEFAULT_MAX_NODES, PathFault, SurfaceModel, SurfaceOptions, SurfaceStats};
use octree_core::octree::FreeComponents;
use octree_core::{LinearOctree, OctreeError, TriangleParams};

/// Why planning could not run (answers such as `start_blocked` are not
/// errors; these are).
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The structure could not be built.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// A saved octree could not be read or written.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// Bad start or goal.
    #[error(transparent)]
    Flight(#[from] FlightError),
    /// A start or goal that is neither `X,Y,Z` nor a marker of the scene.
    #[error("{what}: {message}")]
    Endpoint {
        /// `--from` or `--to`.
        what: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The surface graph could not be built.
    #[error("surface graph: {0}")]
    Surface(OctreeError),
    /// The independent check found a collision: a bug in the planner,
    /// reported instead of handing out the path.
    #[error(
        "internal error: the planned path's segment {segment} meets triangle {triangle} (please report this)"
    )]
    Collision {
        /// Segment index.
        segment: usize,
        /// Triangle index.
        triangle: u32,
    },
    /// A walker's or crawler's path failed its independent check (a bug).
    #[error("internal error: the planned path fails its check: {0} (please report this)")]
    SurfaceCheck(PathFault),
}

/// A start or goal as the command line takes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Endpoint {
    /// A point in the scene's frame (after `--up`).
    Point(DVec3),
    /// The name of a marker node of the scene.
    Marker(String),
}

impl Endpoint {
    /// `X,Y,Z` (three numbers) or a marker name (anything without a comma).
    ///
    /// # Errors
    /// [`PlanError::Endpoint`] for a comma-separated text that is not three
    /// finite numbers.
    pub fn parse(what: &'static str, text: &str) -> Result<Self, PlanError> {
        if !text.contains(',') {
            return Ok(Self::Marker(text.to_owned()));
        }
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let numbers: Option<Vec<f64>> = parts.iter().map(|p| p.parse().ok()).collect();
        match numbers.as_deref() {
            Some(&[x, y, z]) if [x, y, z].iter().all(|c| c.is_finite()) => {
                Ok(Self::Point(DVec3::new(x, y, z)))
            }
            Some(&[_, _, _]) => Err(PlanError::Endpoint {
                what,
                message: format!("{text:?} is not a finite point"),
            }),
            _ => Err(PlanError::Endpoint {
                what,
                message: format!("{text:?} is not X,Y,Z (three numbers) or a marker name"),
            }),
        }
    }

    /// The point in the scene's frame.
    ///
    /// # Errors
    /// [`PlanError::Endpoint`] for an unknown marker, listing the markers.
    pub fn resolve(&self, what: &'static str, scene: &Scene) -> Result<DVec3, PlanError> {
        match self {
            Self::Point(p) => Ok(*p),
            Self::Marker(name) => scene
                .marker(name)
                .map(|m| scene.to_world(m.position))
                .ok_or_else(|| {
                    let names: Vec<&str> =
                        scene.markers().iter().map(|m| m.name.as_str()).collect();
                    PlanError::Endpoint {
                        what,
                        message: if names.is_empty() {
                            format!("no marker {name:?}: the scene has no markers (give X,Y,Z)")
                        } else {
                            format!("no marker {name:?}; markers: {}", names.join(", "))
                        },
                    }
                }),
        }
    }
}

/// How the structure was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CacheUse {
    /// Built; no saved octree asked for.
    Built,
    /// Read from the saved octree, which matched.
    Hit,
    /// The saved octree was for another scene or parameters: rebuilt and
    /// written over it.
    Rebuilt,
    /// No saved octree yet: built and written.
    Written,
}

/// How a planner was set up.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Setup {
    /// Building the structure, milliseconds (0 on a cache hit).
    pub build_ms: f64,
    /// Reading and checking the saved octree, milliseconds.
    pub store_read_ms: Option<f64>,
    /// Writing it, milliseconds.
    pub store_write_ms: Option<f64>,
    /// Building the validation BVH, milliseconds (walkers and crawlers:
    /// the surface model's, which checks their paths).
    pub bvh_ms: f64,
    /// Flyers: labelling the free leaves' connected components,
    /// milliseconds (0 when read from a saved octree).
    pub components_ms: Option<f64>,
    /// Flyers: the free leaves' connected components, and how many of
    /// them are sealed (do not reach the root cube's boundary).
    pub components: Option<usize>,
    /// Flyers: how many components are sealed pockets.
    pub sealed_components: Option<usize>,
    /// How the structure was obtained.
    pub cache: CacheUse,
    /// Worker threads of the build.
    pub threads: usize,
    /// Walkers and crawlers: the surface graph.
    pub surface: Option<SurfaceStats>,
    /// Forbidden patterns that match no object, with the closest names; for
    /// flyers, a forbidden list that is ignored.
    pub warnings: Vec<String>,
}

impl Setup {
    /// Records a flight model's component figures.
    fn note_components(&mut self, model: &FlightModel) {
        let c = model.components();
        self.components_ms = Some(model.components_ms());
        self.components = Some(c.count());
        self.sealed_components = Some((0..c.count() as u32).filter(|&i| !c.is_open(i)).count());
    }
}

/// Search settings for one plan.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanOptions {
    /// The flight search's options (flyers).
    pub flight: FlightOptions,
    /// The surface search's options (walkers and crawlers).
    pub surface: SurfaceOptions,
}

/// [`PlanOutput::validated`] for flyers: the character's box, shrunk by the
/// scene's tolerance, swept along every segment of the path against the
/// scene's triangles (exact separating axes; candidates from a BVH).
pub const CHECK_SWEPT_BOX: &str = "swept_box";

/// [`PlanOutput::validated`] for walkers and crawlers
/// ([`SurfaceModel::check_path`]): every waypoint on an allowed face, links
/// within the step or reach, and the body clear of the triangles (a
/// walker's lifted box swept along the path; a crawler's marker segment
/// above each face).
pub const CHECK_SURFACE_BODY: &str = "surface_body";

/// One planned path, as `planner plan --json` prints it (DESIGN section 5)
/// and the exporters write it. Points are in the scene's frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanOutput {
    /// The character's profile name.
    pub character: String,
    /// Its role.
    pub role: Role,
    /// What happened: `found`, `partial`, `start_blocked`, `goal_blocked`,
    /// `unreachable`, `budget_exhausted` in JSON.
    pub status: Status,
    /// Why a start or goal is blocked.
    pub reason: Option<Reason>,
    /// Metres from the (snapped) start, `null` without a path.
    pub length: Option<f64>,
    /// Search time, milliseconds.
    pub plan_ms: f64,
    /// Time of the independent collision check, milliseconds.
    pub validate_ms: f64,
    /// Nodes expanded.
    pub expanded: usize,
    /// Line-of-sight tests (flyers) or move tests (walkers, crawlers).
    pub los_tests: usize,
    /// The start as asked.
    pub start: [f64; 3],
    /// The goal as asked.
    pub goal: [f64; 3],
    /// Whether the start was moved to free space.
    pub start_snapped: bool,
    /// Whether the goal was moved to free space.
    pub goal_snapped: bool,
    /// The larger of the two moves, metres.
    pub snap_distance: f64,
    /// The path's points, from the (snapped) start.
    pub waypoints: Vec<[f64; 3]>,
    /// The object each waypoint lies on (`null` in free space: always for
    /// flyers).
    pub waypoint_objects: Vec<Option<String>>,
    /// The octree leaf (octal Morton code) holding each waypoint.
    pub waypoint_leaves: Vec<String>,
    /// The independent check that ran on the path and passed (a path that
    /// fails it is never returned: [`PlanError::Collision`]), `None` when
    /// there was no path to check. [`CHECK_SWEPT_BOX`] for flyers;
    /// [`CHECK_SURFACE_BODY`] for walkers and crawlers.
    pub validated: Option<&'static str>,
}

/// A role's search structure.
enum Model<'s> {
    /// Flyers: the configuration-space octree, and the BVH their paths are
    /// checked with (walkers and crawlers check with their model's).
    Flight(Box<FlightModel>, TriangleBvh<'s>),
    /// Walkers and crawlers: the surface graph (with its triangle octree).
    Surface(Box<SurfaceModel<'s>>),
}

/// A character's planner over one scene.
pub struct Planner<'s> {
    scene: &'s Scene,
    character: Character,
    model: Model<'s>,
    /// How it was set up.
    pub setup: Setup,
}

impl<'s> Planner<'s> {
    /// Builds the character's structure on `pool` under `limits`, or reads it from
    /// `saved` when that file exists and matches (scene, up axis, mode,
    /// parameters); a stale file is rebuilt and overwritten, a missing one
    /// written, a damaged one refused.
    ///
    /// Walkers and crawlers get the triangle octree (the one saved) and the
    /// surface graph built over it, with the character's forbidden objects
    /// closed.
    ///
    /// # Errors
    /// Bad sizes, a damaged saved octree, one that cannot be written, or a
    /// build over the memory budget.
    pub fn new(
        scene: &'s Scene,
        up: UpAxis,
        character: &Character,
        refine: u8,
        saved: Option<&Path>,
        pool: &rayon::ThreadPool,
        limits: &BuildLimits,
    ) -> Result<Self, PlanError> {
        crate::flight::check_character_size(character)?;
        let request = if character.role == Role::Fly {
            BuildRequest::Flight {
                size: character.size,
                refine,
            }
        } else {
            BuildRequest::Triangles(TriangleParams::default())
        };
        let header = StoreHeader::new(scene, up, request.key());
        let mut setup = Setup {
            build_ms: 0.0,
            store_read_ms: None,
            store_write_ms: None,
            bvh_ms: 0.0,
            components_ms: None,
            components: None,
            sealed_components: None,
            cache: CacheUse::Built,
            threads: pool.current_num_threads(),
            surface: None,
            warnings: Vec::new(),
        };
        let mut tree = None;
        let mut components = None;
        if let Some(path) = saved
            && path.exists()
        {
            let clock = Instant::now();
            let stored = store::read(path)?;
            if stored.header == header {
                let (t, c) = stored.octree_and_components(scene.triangles().len())?;
                tree = Some(t);
                components = c;
                setup.cache = CacheUse::Hit;
            } else {
                setup.cache = CacheUse::Rebuilt;
            }
            setup.store_read_ms = Some(clock.elapsed().as_secs_f64() * 1e3);
        } else if saved.is_some() {
            setup.cache = CacheUse::Written;
        }
        let write = tree.is_none();
        let tree = if let Some(t) = tree {
            t
        } else {
            let (t, ms) = build_tree(scene, &request, pool, limits)?;
            setup.build_ms = ms;
            t
        };
        let save = |setup: &mut Setup, tree: &LinearOctree, c: Option<&FreeComponents>| {
            if let Some(path) = saved.filter(|_| write) {
                let clock = Instant::now();
                store::save(path, &header, tree, c)?;
                setup.store_write_ms = Some(clock.elapsed().as_secs_f64() * 1e3);
            }
            Ok::<(), PlanError>(())
        };
        let model = if character.role == Role::Fly {
            let clock = Instant::now();
            let bvh = TriangleBvh::new(scene);
            setup.bvh_ms = clock.elapsed().as_secs_f64() * 1e3;
            let (half, edge) = (character.half_extents(), character.largest_edge());
            let model = match components {
                Some(c) => FlightModel::from_parts(tree, c, half, edge),
                None => pool.install(|| FlightModel::from_tree(tree, half, edge)),
            };
            setup.note_components(&model);
            setup.warnings.extend(ignored_forbidden_list(character));
            save(&mut setup, model.tree(), Some(model.components()))?;
            Model::Flight(Box::new(model), bvh)
        } else {
            save(&mut setup, &tree, None)?;
            let forbidden = ForbiddenSet::resolve(scene, &character.forbidden);
            setup.warnings.clone_from(&forbidden.warnings);
            let surface = pool
                .install(|| {
                    SurfaceModel::build(
                        scene,
                        &tree,
                        character,
                        &forbidden,
                        DEFAULT_MAX_NODES,
                        limits,
                    )
                })
                .map_err(PlanError::Surface)?;
            setup.build_ms += surface.stats.build_ms;
            setup.bvh_ms = surface.stats.bvh_ms;
            setup.surface = Some(surface.stats);
            Model::Surface(Box::new(surface))
        };
        Ok(Self {
            scene,
            character: character.clone(),
            model,
            setup,
        })
    }

    /// The character.
    #[must_use]
    pub fn character(&self) -> &Character {
        &self.character
    }

    /// The flight model (flyers only).
    #[must_use]
    pub fn flight_model(&self) -> Option<&FlightModel> {
        match &self.model {
            Model::Flight(m, _) => Some(m),
            Model::Surface(_) => None,
        }
    }

    /// The surface graph (walkers and crawlers only).
    #[must_use]
    pub fn surface_model(&self) -> Option<&SurfaceModel<'s>> {
        match &self.model {
            Model::Flight(..) => None,
            Model::Surface(m) => Some(m),
        }
    }

    /// The octree: a flyer's configuration-space octree, or the triangle
    /// octree of walkers and crawlers.
    #[must_use]
    pub fn tree(&self) -> &LinearOctree {
        match &self.model {
            Model::Flight(m, _) => m.tree(),
            Model::Surface(m) => m.tree(),
        }
    }

    /// Plans from `start` to `goal` (scene frame) and checks the path.
    ///
    /// # Errors
    /// Non-finite points, or [`PlanError::Collision`] when the check finds
    /// the path unsafe (a bug).
    pub fn plan(
        &self,
        start: DVec3,
        goal: DVec3,
        options: &PlanOptions,
    ) -> Result<PlanOutput, PlanError> {
        for (what, p) in [("start", start), ("goal", goal)] {
            if !p.is_finite() {
                return Err(FlightError::NotFinite {
                    what,
                    value: p.as_vec3().to_array(),
                }
                .into());
            }
        }
        let scene = self.scene;
        let (model, bvh) = match &self.model {
            Model::Flight(m, bvh) => (m, bvh),
            Model::Surface(m) => {
                return self.plan_surface(m, start, goal, &options.surface);
            }
        };
        let path = model.plan(scene.to_local(start), scene.to_local(goal), &options.flight)?;
        let clock = Instant::now();
        let mut validated = None;
        if path.status.has_path() {
            let half = self.character.half_extents();
            if let Some((segment, triangle)) = bvh.first_collision(&path.waypoints, half) {
                return Err(PlanError::Collision { segment, triangle });
            }
            validated = Some(CHECK_SWEPT_BOX);
        }
        let validate_ms = clock.elapsed().as_secs_f64() * 1e3;
        let answer = Answer {
            role: Role::Fly,
            status: path.status,
            reason: path.reason,
            length: path.length,
            plan_ms: path.plan_ms,
            validate_ms,
            expanded: path.expanded,
            tests: path.los_tests,
            snaps: (path.start_snap, path.goal_snap),
            validated,
        };
        let objects = vec![None; path.waypoints.len()];
        Ok(self.output(model.tree(), answer, start, goal, &path.waypoints, objects))
    }

    /// A walker's or crawler's plan, checked independently of the search.
    fn plan_surface(
        &self,
        model: &SurfaceModel<'s>,
        start: DVec3,
        goal: DVec3,
        options: &SurfaceOptions,
    ) -> Result<PlanOutput, PlanError> {
        let scene = self.scene;
        let path = model.plan(scene.to_local(start), scene.to_local(goal), options);
        let clock = Instant::now();
        let mut validated = None;
        if path.status.has_path() {
            model.check_path(&path).map_err(PlanError::SurfaceCheck)?;
            validated = Some(CHECK_SURFACE_BODY);
        }
        let validate_ms = clock.elapsed().as_secs_f64() * 1e3;
        let answer = Answer {
            role: self.character.role,
            status: path.status,
            reason: path.reason,
            length: path.length,
            plan_ms: path.plan_ms,
            validate_ms,
            expanded: path.expanded,
            tests: path.move_tests,
            snaps: (path.start_snap, path.goal_snap),
            validated,
        };
        let objects = scene.triangle_objects();
        let names = path
            .faces
            .iter()
            .map(|&f| Some(scene.objects()[objects[f as usize].index()].name.clone()))
            .collect();
        Ok(self.output(model.tree(), answer, start, goal, &path.waypoints, names))
    }

    /// The `plan --json` object of either search (points to the world
    /// frame, each waypoint's leaf in `tree`).
    fn output(
        &self,
        tree: &LinearOctree,
        answer: Answer,
        start: DVec3,
        goal: DVec3,
        waypoints: &[glam::Vec3],
        waypoint_objects: Vec<Option<String>>,
    ) -> PlanOutput {
        let scene = self.scene;
        let (start_snap, goal_snap) = answer.snaps;
        PlanOutput {
            character: self.character.name.clone(),
            role: answer.role,
            status: answer.status,
            reason: answer.reason,
            length: answer.length,
            plan_ms: answer.plan_ms,
            validate_ms: answer.validate_ms,
            expanded: answer.expanded,
            los_tests: answer.tests,
            start: start.to_array(),
            goal: goal.to_array(),
            start_snapped: start_snap > 0.0,
            goal_snapped: goal_snap > 0.0,
            snap_distance: f64::from(start_snap.max(goal_snap)),
            waypoints: waypoints
                .iter()
                .map(|&p| scene.to_world(p).to_array())
                .collect(),
            waypoint_objects,
            waypoint_leaves: waypoints
                .iter()
                .map(|&p| tree.locate(p).key.octal_code())
                .collect(),
            validated: answer.validated,
        }
    }
}

/// The warning for a flyer with a forbidden list: flyers avoid every
/// object, so the list has nothing to forbid.
fn ignored_forbidden_list(character: &Character) -> Option<String> {
    (character.role == Role::Fly && !character.forbidden.is_empty()).then(|| {
        format!(
            "{}: flyers avoid every object, so the forbidden list ({} patterns) is not used",
            character.name,
            character.forbidden.len()
        )
    })
}

/// What either search answered, before it becomes a [`PlanOutput`].
#[derive(Clone, Copy)]
struct Answer {
    role: Role,
    status: Status,
    reason: Option<Reason>,
    length: Option<f64>,
    plan_ms: f64,
    validate_ms: f64,
    expanded: usize,
    tests: usize,
    snaps: (f32, f32),
    validated: Option<&'static str>,
}

/// One line of a `batch` answer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BatchResult {
    /// As in [`PlanOutput::status`].
    pub status: Status,
    /// As in [`PlanOutput::length`].
    pub length: Option<f64>,
    /// As in [`PlanOutput::plan_ms`].
    pub plan_ms: f64,
}

/// The `summary` of a `batch` answer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BatchSummary {
    /// Query lines.
    pub queries: usize,
    /// `found` answers.
    pub found: usize,
    /// `partial` answers.
    pub partial: usize,
    /// Every other answer.
    pub failed: usize,
    /// Median search time, milliseconds.
    pub p50_ms: f64,
    /// 95th percentile.
    pub p95_ms: f64,
    /// Slowest.
    pub max_ms: f64,
}

impl BatchSummary {
    /// Sums `results`.
    #[must_use]
    pub fn new(results: &[BatchResult]) -> Self {
        let mut times: Vec<f64> = results.iter().map(|r| r.plan_ms).collect();
        times.sort_by(f64::total_cmp);
        let at = |p: f64| {
            if times.is_empty() {
                0.0
            } else {
                times[((times.len() - 1) as f64 * p).round() as usize]
            }
        };
        let count = |s| results.iter().filter(|r| r.status == s).count();
        Self {
            queries: results.len(),
            found: count(Status::Found),
            partial: count(Status::Partial),
            failed: results.len() - count(Status::Found) - count(Status::Partial),
            p50_ms: at(0.5),
            p95_ms: at(0.95),
            max_ms: times.last().copied().unwrap_or(0.0),
        }
    }
}

/// A bad line of a batch query file.
#[derive(Debug, thiserror::Error)]
#[error("{path}:{line}: {message}", path = path.display())]
pub struct QueryError {
    /// The file.
    pub path: std::path::PathBuf,
    /// Line number, from 1.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Reads query lines `sx,sy,sz,gx,gy,gz` (more fields are ignored; `#`
/// lines and blank lines are skipped).
///
/// # Errors
/// [`QueryError`] naming the first bad line.
pub fn parse_queries(text: &str, path: &Path) -> Result<Vec<(DVec3, DVec3)>, QueryError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let error = |message: String| QueryError {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() < 6 {
            return Err(error(format!(
                "{} fields, a query needs sx,sy,sz,gx,gy,gz",
                fields.len()
            )));
        }
        let mut v = [0.0; 6];
        for (k, f) in fields[..6].iter().enumerate() {
            v[k] = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| error(format!("field {}: {f:?} is not a finite number", k + 1)))?;
        }
        out.push((DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5])));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_parse_points_and_markers() {
        assert_eq!(
            Endpoint::parse("--from", "1, 2.5,-3").unwrap(),
            Endpoint::Point(DVec3::new(1.0, 2.5, -3.0))
        );
        assert_eq!(
            Endpoint::parse("--from", "S1").unwrap(),
            Endpoint::Marker("S1".into())
        );
        for bad in ["1,2", "1,2,x", "1,2,3,4", "nan,0,0", "inf,1,1"] {
            let e = Endpoint::parse("--to", bad).unwrap_err().to_string();
            assert!(e.starts_with("--to: "), "{e}");
        }
    }

    #[test]
    fn query_files_name_their_bad_lines() {
        let p = Path::new("q.csv");
        let q = parse_queries("# s, g\n0,0,0,1,1,1\n\n1,2,3,4,5,6,extra,7\n", p).unwrap();
        assert_eq!(q.len(), 2);
        assert_eq!(q[1].1, DVec3::new(4.0, 5.0, 6.0));
        let e = parse_queries("0,0,0,1,1,1\n0,0,0\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("q.csv:2: 3 fields"), "{e}");
        let e = parse_queries("0,0,0,1,NaN,1\n", p).unwrap_err().to_string();
        assert!(e.starts_with("q.csv:1: field 5"), "{e}");
    }

    #[test]
    fn batch_summary_counts_and_ranks() {
        let r = |status, ms| BatchResult {
            status,
            length: None,
            plan_ms: ms,
        };
        let s = BatchSummary::new(&[
            r(Status::Found, 3.0),
            r(Status::Partial, 1.0),
            r(Status::GoalBlocked, 2.0),
        ]);
        assert_eq!((s.queries, s.found, s.partial, s.failed), (3, 1, 1, 1));
        assert_eq!((s.p50_ms, s.max_ms), (2.0, 3.0));
    }
}
