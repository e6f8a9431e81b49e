//! Planning as `planner plan`, `planner batch` and the viewer run it: the
//! character's structure built or read from a saved octree, start and goal
//! as coordinates or marker names, and every returned path checked by
//! sweeping the character's box against a BVH of the scene's triangles
//! before it is handed out.
//!
//! The module's parts: the [`Planner`] facade (here), which dispatches on
//! the role once; `builder` (the [`PlannerBuilder`] and its defaults);
//! `output` (what a plan answers, and how the planner was set up);
//! `assemble` (the octree read, updated after an edit, or built, then the
//! role's structures); `endpoint` (starts and goals as points or marker
//! names); `meshes` (navigation meshes tried before the surface graph);
//! `repair` (earlier
//! paths rechecked after an edit); `live` (a planner whose scene edits
//! change while queries run).

mod assemble;
mod builder;
mod endpoint;
mod live;
mod meshes;
mod output;
mod repair;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::DVec3;
use octree_core::{LinearOctree, OctreeError, Scene, UpAxis};

use crate::character::Character;
use crate::collide::TriangleBvh;
use crate::flight::{FlightError, FlightModel, FlightOptions, Landmarks};
use crate::navmesh::{NavmeshError, SavedNavmesh, WalkMesh};
use crate::octree_build::{BuildError, BuildRequest};
use crate::outcome::Answer;
use crate::store::{StoreError, StoreHeader};
use crate::surface::{CrawlMesh, PathFault, SurfaceModel, SurfaceOptions};

pub use builder::PlannerBuilder;
pub use endpoint::{Endpoint, EndpointError};
pub use live::{LivePlanner, Prepared, UpdateError, Version};
pub use output::{CHECK_SURFACE_BODY, CHECK_SWEPT_BOX, CacheUse, PlanOutput, Setup};
pub use repair::{PathInvalid, Repair};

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
    /// A walker's navigation mesh could not be built.
    #[error(transparent)]
    Navmesh(#[from] NavmeshError),
    /// A marker the scene does not have ([`Planner::plan_between`]).
    #[error(transparent)]
    Endpoint(#[from] EndpointError),
}

/// Search settings for one plan.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanOptions {
    /// The flight search's options (flyers).
    pub flight: FlightOptions,
    /// The surface search's options (walkers and crawlers).
    pub surface: SurfaceOptions,
}

/// The search settings a user picks once for every role (the command
/// line's flags, the viewer's search panel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// Flyers: any-angle paths (Lazy Theta*) instead of leaf-to-leaf A*.
    pub any_angle: bool,
    /// Flyers: the factor on the search's heuristic
    /// ([`FlightOptions::heuristic_weight`]).
    pub heuristic_weight: f64,
    /// Nodes a search expands at most.
    pub node_budget: usize,
    /// Distance within which a blocked start or goal moves to free space
    /// or onto the surface; `None`: the role's default.
    pub snap: Option<f32>,
    /// Report `partial` instead of `unreachable`.
    pub partial: bool,
    /// Flyers: which free leaves are joined.
    pub adjacency: octree_core::octree::Adjacency,
}

impl From<Search> for PlanOptions {
    /// The same budget, snap distance and partial answers for every role.
    fn from(s: Search) -> Self {
        Self {
            flight: FlightOptions {
                any_angle: s.any_angle,
                heuristic_weight: s.heuristic_weight,
                node_budget: s.node_budget,
                snap: s.snap,
                partial: s.partial,
                adjacency: s.adjacency,
            },
            surface: SurfaceOptions {
                node_budget: s.node_budget,
                snap: s.snap,
                partial: s.partial,
            },
        }
    }
}

/// How far, in metres, a navigation mesh path's corners move out of their
/// bend each time the walker's box meets a wall there
/// ([`Planner::attach_navmesh`]).
pub(crate) const NAVMESH_PUSH: f32 = 0.05;

/// How many times a navigation mesh path's corners move before the next
/// mesh (or the surface graph) is tried.
pub(crate) const NAVMESH_ROUNDS: usize = 10;

/// A role's search structure.
enum Model {
    /// Flyers: the configuration-space octree, and the BVH their paths are
    /// checked with (walkers and crawlers check with their model's).
    Flight(Box<FlightModel>, TriangleBvh),
    /// Walkers and crawlers: the surface graph (with its triangle octree).
    Surface(Box<SurfaceModel>),
}

/// A character's planner over one scene.
pub struct Planner {
    scene: Arc<Scene>,
    /// The octree it was built with, and the scene's up axis.
    request: BuildRequest,
    up: UpAxis,
    character: Character,
    model: Model,
    /// Walkers: the navigation meshes tried, in order, before the surface
    /// graph (empty without).
    navmesh: Vec<WalkMesh>,
    /// Crawlers: the navigation mesh tried before the surface graph.
    crawl_mesh: Option<CrawlMesh>,
    /// The saved octree asked for, and what it was built for: walkers'
    /// navigation meshes are saved with it when they are built.
    saved_at: Option<PathBuf>,
    header: StoreHeader,
    /// The meshes the saved octree held, until they are attached.
    stored_navmesh: Option<SavedNavmesh>,
    /// How it was set up.
    pub setup: Setup,
}

impl Planner {
    /// Flyers: computes up to `count` landmarks' distances
    /// ([`FlightModel::attach_landmarks`]) and notes their time and bytes
    /// in [`Planner::setup`]; nothing for walkers and crawlers or without
    /// a free-leaf graph.
    pub fn attach_landmarks(&mut self, count: usize) {
        if let Model::Flight(model, _) = &mut self.model {
            let clock = Instant::now();
            if model.attach_landmarks(count) {
                self.setup.landmarks_ms = Some(clock.elapsed().as_secs_f64() * 1e3);
                self.setup.landmarks_bytes = model.landmarks().map(Landmarks::heap_bytes);
            }
        }
    }

    /// The scene it plans in (shared: clone the `Arc` to keep it past the
    /// planner).
    #[must_use]
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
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
            Model::Flight(m, _) => Some(&**m),
            Model::Surface(_) => None,
        }
    }

    /// The surface graph (walkers and crawlers only).
    #[must_use]
    pub fn surface_model(&self) -> Option<&SurfaceModel> {
        match &self.model {
            Model::Flight(..) => None,
            Model::Surface(m) => Some(&**m),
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

    /// Plans from `start` to `goal` (world frame: the scene file's
    /// coordinates after its up axis) and checks the path before it is
    /// returned. That a path could not be found is no error: it is the
    /// output's [`PlanOutput::status`] (`start_blocked`, `unreachable`,
    /// ...).
    ///
    /// # Errors
    /// [`PlanError::Flight`] for a non-finite point;
    /// [`PlanError::Collision`] or [`PlanError::SurfaceCheck`] when the
    /// independent check finds the path unsafe (a bug, reported instead of
    /// the path).
    pub fn plan(
        &self,
        start: impl Into<DVec3>,
        goal: impl Into<DVec3>,
        options: &PlanOptions,
    ) -> Result<PlanOutput, PlanError> {
        let (start, goal) = (start.into(), goal.into());
        let out = self.plan_checked(start, goal, options);
        if let Ok(o) = &out {
            log::debug!(
                "{} ({}): {} in {:.3} ms, {} expanded, length {}",
                self.character.name,
                self.character.role.as_str(),
                o.status.as_str(),
                o.plan_ms,
                o.expanded,
                o.length
                    .map_or_else(|| "-".to_owned(), |l| format!("{l:.3} m")),
            );
        }
        out
    }

    /// Plans between two endpoints as a user names them: points, or
    /// markers of the scene (`"S1"`; see [`Endpoint`]'s `FromStr`).
    ///
    /// # Errors
    /// [`PlanError::Endpoint`] for a marker the scene does not have, else
    /// as [`Planner::plan`].
    pub fn plan_between(
        &self,
        start: &Endpoint,
        goal: &Endpoint,
        options: &PlanOptions,
    ) -> Result<PlanOutput, PlanError> {
        let (s, g) = (start.resolve(&self.scene)?, goal.resolve(&self.scene)?);
        self.plan(s, g, options)
    }

    /// [`Planner::plan`] on world-frame points.
    fn plan_checked(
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
        let scene = &*self.scene;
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
        let check = Check {
            validated,
            validate_ms: clock.elapsed().as_secs_f64() * 1e3,
        };
        let objects = vec![None; path.waypoints.len()];
        Ok(self.output(model.tree(), &path, check, (start, goal), objects))
    }

    /// A walker's or crawler's plan, checked independently of the search.
    fn plan_surface(
        &self,
        model: &SurfaceModel,
        start: DVec3,
        goal: DVec3,
        options: &SurfaceOptions,
    ) -> Result<PlanOutput, PlanError> {
        let scene = &*self.scene;
        let (s, g) = (scene.to_local(start), scene.to_local(goal));
        let clock = Instant::now();
        // The mesh's path on the faces, when it passes the check (its time
        // apart, as validate_ms).
        let (from_mesh, validate_ms) = match self.plan_on_meshes(model, (s, g), options, clock) {
            Some((path, ms)) => (Some(path), ms),
            None => (None, 0.0),
        };
        let has_mesh = !self.navmesh.is_empty() || self.crawl_mesh.is_some();
        let navmesh = has_mesh.then_some(from_mesh.is_some());
        let (path, check) = if let Some(path) = from_mesh {
            let check = Check {
                validated: Some(CHECK_SURFACE_BODY),
                validate_ms,
            };
            (path, check)
        } else {
            let mut path = model.plan(s, g, options);
            // A mesh tried first counts in the time.
            path.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
            let clock = Instant::now();
            let mut validated = None;
            if path.status.has_path() {
                model.check_path(&path).map_err(PlanError::SurfaceCheck)?;
                validated = Some(CHECK_SURFACE_BODY);
            }
            let check = Check {
                validated,
                validate_ms: clock.elapsed().as_secs_f64() * 1e3,
            };
            (path, check)
        };
        let objects = scene.triangle_objects();
        let names = path
            .faces
            .iter()
            .map(|&f| Some(scene.objects()[objects[f as usize].index()].name.clone()))
            .collect();
        let mut out = self.output(model.tree(), &path, check, (start, goal), names);
        out.navmesh = navmesh;
        Ok(out)
    }

    /// The `plan --json` object of either search's answer to `(start,
    /// goal)` (points to the world frame, each waypoint's leaf in `tree`).
    fn output(
        &self,
        tree: &LinearOctree,
        answer: &Answer,
        check: Check,
        (start, goal): (DVec3, DVec3),
        waypoint_objects: Vec<Option<String>>,
    ) -> PlanOutput {
        let scene = &*self.scene;
        let (start_snap, goal_snap) = (answer.start_snap, answer.goal_snap);
        let waypoints = &answer.waypoints;
        PlanOutput {
            character: self.character.name.clone(),
            role: self.character.role,
            status: answer.status,
            reason: answer.reason,
            length: answer.length,
            plan_ms: answer.plan_ms,
            validate_ms: check.validate_ms,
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
            validated: check.validated,
            navmesh: None,
        }
    }
}

/// The independent check a path passed, and how long it took.
#[derive(Clone, Copy)]
struct Check {
    validated: Option<&'static str>,
    validate_ms: f64,
}
