//! How a [`Planner`] is made: its octree read from a saved file, updated
//! from the planner of the scene before an edit, or built, then the
//! role's structures over it.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use octree_core::octree::FreeComponents;
use octree_core::{BuildLimits, LinearOctree, OctreeUpdate, Scene, UpAxis};

use super::{CacheUse, Model, PlanError, Planner, Setup};
use crate::character::{Character, Role};
use crate::collide::TriangleBvh;
use crate::flight::{FlightError, FlightModel};
use crate::forbidden::ForbiddenSet;
use crate::octree_build::{BuildRequest, build_tree, update_tree};
use crate::store::{self, StoreHeader, StoredParts};
use crate::surface::{DEFAULT_MAX_NODES, SurfaceModel};

/// Where [`Planner::assemble`] takes the octree from when it does not
/// build it.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// A saved octree, read when it matches and written when it does not.
    Saved(Option<&'a Path>),
    /// The planner of the scene before an edit.
    Base(&'a Planner),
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
    /// meshes are not attached (see [`LivePlanner`](super::LivePlanner), which keeps a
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
