//! Planning as `planner plan`, `planner batch` and the viewer run it: the
//! character's structure built or read from a saved octree, start and goal
//! as coordinates or marker names, and every returned path checked by
//! sweeping the character's box against a BVH of the scene's triangles
//! before it is handed out.
//!
//! The module's parts: the [`Planner`] facade (here), which dispatches on
//! the role once; `builder` (the [`PlannerBuilder`] and its defaults);
//! `output` (what a plan answers, and how the planner was set up);
//! `endpoint` (starts and goals as points or marker names); `meshes`
//! (navigation meshes tried before the surface graph); `repair` (earlier
//! paths rechecked after an edit); `live` (a planner whose scene edits
//! change while queries run).

mod builder;
mod endpoint;
mod live;
mod meshes;
mod output;
mod repair;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use glam::DVec3;
use octree_core::octree::FreeComponents;
use octree_core::{BuildLimits, LinearOctree, OctreeError, OctreeUpdate, Scene, UpAxis};

use crate::character::{Character, Role};
use crate::collide::TriangleBvh;
use crate::flight::{FlightError, FlightModel, FlightOptions, Landmarks};
use crate::forbidden::ForbiddenSet;
use crate::navmesh::{NavmeshError, SavedNavmesh, WalkMesh};
use crate::octree_build::{BuildError, BuildRequest, build_tree, update_tree};
use crate::outcome::Answer;
use crate::store::{self, StoreError, StoreHeader, StoredParts};
use crate::surface::{CrawlMesh, DEFAULT_MAX_NODES, PathFault, SurfaceModel, SurfaceOptions};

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

/// Where [`Planner::assemble`] takes the octree from when it does not
/// build it.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// A saved octree, read when it matches and written when it does not.
    Saved(Option<&'a Path>),
    /// The planner of the scene before an edit.
    Base(&'a Planner),
}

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
    /// [`PlanError::Flight`] for character sizes that are not positive and
    /// finite; [`PlanError::Store`] for a damaged saved octree or one that
    /// cannot be written; [`PlanError::Build`] for a build over the memory
    /// budget or cancelled; [`PlanError::Surface`] when a walker's or
    /// crawler's surface graph cannot be built (the same limits).
    pub fn new(
        scene: impl Into<Arc<Scene>>,
        up: UpAxis,
        character: &Character,
        refine: u8,
        saved: Option<&Path>,
        pool: &rayon::ThreadPool,
        limits: &BuildLimits,
    ) -> Result<Self, PlanError> {
        let source = Source::Saved(saved);
        Self::assemble(scene.into(), (up, character, refine), source, pool, limits)
    }

    /// The same character's planner over `scene`, an edited version of
    /// this planner's scene ([`Scene::edited`]), built on `pool` under
    /// `limits`: a flyer's configuration-space octree and free-leaf graph
    /// are updated from this one's where the edited objects reach
    /// ([`LinearOctree::update_occupancy`],
    /// [`FreeGraph::update`](octree_core::octree::FreeGraph::update): the
    /// same as fresh builds; [`CacheUse::Updated`] in its [`Setup`]), and
    /// the rest is
    /// built as [`Planner::new`] builds it. Landmarks and navigation
    /// meshes are not attached (see [`LivePlanner`], which keeps a
    /// builder's settings from version to version).
    ///
    /// # Errors
    /// As [`Planner::new`].
    pub fn edited(
        &self,
        scene: impl Into<Arc<Scene>>,
        pool: &rayon::ThreadPool,
        limits: &BuildLimits,
    ) -> Result<Self, PlanError> {
        let refine = match self.request {
            BuildRequest::Flight { refine, .. } => refine,
            _ => crate::flight::DEFAULT_REFINE,
        };
        let settings = (self.up, &self.character, refine);
        let mut planner = Self::after_edit(self, scene.into(), settings, pool, limits)?;
        planner.setup.store_read_ms = self.setup.store_read_ms;
        Ok(planner)
    }

    /// [`Planner::new`] over `scene`, an edited version of `base`'s scene:
    /// the octree is updated from `base`'s where only the edited objects
    /// reach ([`update_tree`]) when it is the same character's, else built.
    pub(crate) fn after_edit(
        base: &Self,
        scene: Arc<Scene>,
        (up, character, refine): (UpAxis, &Character, u8),
        pool: &rayon::ThreadPool,
        limits: &BuildLimits,
    ) -> Result<Self, PlanError> {
        let source = Source::Base(base);
        Self::assemble(scene, (up, character, refine), source, pool, limits)
    }

    /// [`Planner::new`] and [`Planner::after_edit`]: the octree read,
    /// updated or built, then the role's structures over it.
    fn assemble(
        shared: Arc<Scene>,
        (up, character, refine): (UpAxis, &Character, u8),
        source: Source<'_>,
        pool: &rayon::ThreadPool,
        limits: &BuildLimits,
    ) -> Result<Self, PlanError> {
        let scene = &*shared;
        character.check_size().map_err(FlightError::from)?;
        let request = BuildRequest::for_character(character, refine);
        let header = StoreHeader::new(scene, up, request.key());
        let mut setup = Setup::new(pool.current_num_threads());
        let (saved, base) = match source {
            Source::Saved(saved) => (saved, None),
            Source::Base(base) => (None, Some(base)),
        };
        let stored = read_saved(saved, &header, scene, &mut setup)?;
        // Written when it was not read: missing or stale.
        let write_to = saved.filter(|_| stored.is_none());
        let base = base.filter(|b| b.request == request && b.up == up);
        let (tree, components, stored_navmesh, update) = if let Some(parts) = stored {
            (parts.tree, parts.components, parts.navmesh, None)
        } else {
            let (tree, update) =
                updated_or_built(scene, base, &request, (pool, limits), &mut setup)?;
            (tree, None, None, update)
        };
        let save = |setup: &mut Setup, tree: &LinearOctree, c: Option<&FreeComponents>| {
            if let Some(path) = write_to {
                let clock = Instant::now();
                store::save(path, &header, tree, c, None)?;
                setup.store_write_ms = Some(clock.elapsed().as_secs_f64() * 1e3);
            }
            Ok::<(), PlanError>(())
        };
        let model = if character.role == Role::Fly {
            let clock = Instant::now();
            let bvh = TriangleBvh::new(&shared);
            setup.bvh_ms = clock.elapsed().as_secs_f64() * 1e3;
            let before = base.and_then(Planner::flight_model);
            let parts = (tree, components, update.as_ref());
            let model = flight_model(character, parts, before, (pool, limits))?;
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
                        &shared,
                        tree,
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
        log_setup(character, &setup);
        Ok(Self {
            scene: shared,
            request,
            up,
            character: character.clone(),
            model,
            navmesh: Vec::new(),
            crawl_mesh: None,
            saved_at: saved.map(Path::to_path_buf),
            header,
            stored_navmesh,
            setup,
        })
    }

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

/// A flyer's model over `tree`, with the components read back (or
/// labelled) and its free-leaf graph built, or updated from `before`'s
/// (the model of the scene before an edit) where `update` says the octree
/// changed.
fn flight_model(
    character: &Character,
    (tree, components, update): (LinearOctree, Option<FreeComponents>, Option<&OctreeUpdate>),
    before: Option<&FlightModel>,
    (pool, limits): (&rayon::ThreadPool, &BuildLimits),
) -> Result<FlightModel, PlanError> {
    let (half, edge) = (character.half_extents(), character.largest_edge());
    let mut model = match components {
        Some(c) => FlightModel::from_parts(tree, c, half, edge),
        None => pool.install(|| FlightModel::labelled(tree, half, edge)),
    };
    match (before, update) {
        (Some(before), Some(update)) => {
            pool.install(|| model.attach_graph_after(before, &update.buckets, limits))?
        }
        _ => pool.install(|| model.attach_graph(limits))?,
    };
    Ok(model)
}

/// The octree of `request` over `scene`: updated from `base`'s (the same
/// request's, over the scene before an edit) where it has one, else built;
/// its time and how it was made go into `setup`, and the update (`None`:
/// built) comes back.
fn updated_or_built(
    scene: &Scene,
    base: Option<&Planner>,
    request: &BuildRequest,
    (pool, limits): (&rayon::ThreadPool, &BuildLimits),
    setup: &mut Setup,
) -> Result<(LinearOctree, Option<OctreeUpdate>), PlanError> {
    let Some(base) = base else {
        let (tree, ms) = build_tree(scene, request, pool, limits)?;
        setup.build_ms = ms;
        return Ok((tree, None));
    };
    let (tree, ms, update) = update_tree(base.tree(), (&base.scene, scene), request, pool, limits)?;
    setup.build_ms = ms;
    if let Some(update) = &update {
        setup.cache = CacheUse::Updated;
        setup.updated_buckets = Some(update.buckets.len());
    }
    Ok((tree, update))
}

/// Logs how `character`'s structure was set up (debug level).
fn log_setup(character: &Character, setup: &Setup) {
    log::debug!(
        "{} ({}): structure {} in {:.1} ms (read {:.1} ms, BVH {:.1} ms) on {} threads",
        character.name,
        character.role.as_str(),
        setup.cache.as_str(),
        setup.build_ms,
        setup.store_read_ms.unwrap_or(0.0),
        setup.bvh_ms,
        setup.threads,
    );
    for w in &setup.warnings {
        log::debug!("{}: {w}", character.name);
    }
}

/// The octree (and a flyer's components) of the saved file at `saved`
/// when it exists and matches `header`; records the read and whether the
/// cache was used in `setup`.
fn read_saved(
    saved: Option<&Path>,
    header: &StoreHeader,
    scene: &Scene,
    setup: &mut Setup,
) -> Result<Option<StoredParts>, PlanError> {
    let Some(path) = saved else {
        return Ok(None);
    };
    if !path.exists() {
        setup.cache = CacheUse::Written;
        return Ok(None);
    }
    let clock = Instant::now();
    let stored = store::read(path)?;
    let parts = if stored.header == *header {
        setup.cache = CacheUse::Hit;
        Some(stored.parts(scene.triangles().len())?)
    } else {
        setup.cache = CacheUse::Rebuilt;
        None
    };
    setup.store_read_ms = Some(clock.elapsed().as_secs_f64() * 1e3);
    Ok(parts)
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

/// The independent check a path passed, and how long it took.
#[derive(Clone, Copy)]
struct Check {
    validated: Option<&'static str>,
    validate_ms: f64,
}
