//! [`PlannerBuilder`]: a [`Planner`] with defaults for everything but the
//! scene and the character.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use octree_core::{BuildLimits, Scene, UpAxis};

use super::{PlanError, Planner};
use crate::character::Character;
use crate::flight::{DEFAULT_LANDMARKS, DEFAULT_REFINE};
use crate::octree_build::pool;

/// Settings of a [`Planner`] build; [`Planner::builder`] starts one.
///
/// ```no_run
/// # use planner::{Character, Planner, Role, glam::Vec3};
/// # let scene = planner::load("scene.glb", &Default::default())?;
/// let rabbit = Character::new("rabbit", Role::Walk, Vec3::new(0.3, 0.3, 0.4));
/// let planner = Planner::builder(scene, &rabbit)
///     .saved("scene.rabbit.octree") // read when it matches, else built and written
///     .navmesh(true)                // walkers and crawlers: query a navigation mesh first
///     .threads(2)
///     .build()?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct PlannerBuilder {
    scene: Arc<Scene>,
    character: Character,
    up: UpAxis,
    refine: u8,
    saved: Option<PathBuf>,
    threads: Option<usize>,
    limits: BuildLimits,
    navmesh: bool,
    landmarks: usize,
}

impl Planner {
    /// A builder for `character`'s planner over `scene` with the command
    /// line's defaults: all cores, no saved octree, no navigation mesh,
    /// [`DEFAULT_LANDMARKS`](crate::flight::DEFAULT_LANDMARKS) landmarks for
    /// flyers, the default refinement and memory budget.
    pub fn builder(scene: impl Into<Arc<Scene>>, character: &Character) -> PlannerBuilder {
        PlannerBuilder {
            scene: scene.into(),
            character: character.clone(),
            up: UpAxis::Y,
            refine: DEFAULT_REFINE,
            saved: None,
            threads: None,
            limits: BuildLimits::default(),
            navmesh: false,
            landmarks: DEFAULT_LANDMARKS,
        }
    }
}

impl PlannerBuilder {
    /// The up axis the scene was loaded with (default Y); a saved octree
    /// records it, so a file read with the other axis is rebuilt.
    pub fn up(mut self, up: UpAxis) -> Self {
        self.up = up;
        self
    }

    /// Flyers: how many levels the configuration-space octree refines
    /// below the character's size (default
    /// [`DEFAULT_REFINE`](crate::flight::DEFAULT_REFINE)).
    pub fn refine(mut self, refine: u8) -> Self {
        self.refine = refine;
        self
    }

    /// A saved octree: read when it exists and was built for this scene
    /// and character, otherwise built and written there.
    pub fn saved(mut self, path: impl AsRef<Path>) -> Self {
        self.saved = Some(path.as_ref().to_path_buf());
        self
    }

    /// The same settings for another scene (a [`LivePlanner`](super::LivePlanner)'s
    /// next version).
    pub(crate) fn scene(mut self, scene: impl Into<Arc<Scene>>) -> Self {
        self.scene = scene.into();
        self
    }

    /// The same settings without a saved octree.
    pub(crate) fn without_saved(mut self) -> Self {
        self.saved = None;
        self
    }

    /// Worker threads of the build (default: all cores). Answers are the
    /// same for any count.
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }

    /// The build's memory budget and cancel flag.
    pub fn limits(mut self, limits: BuildLimits) -> Self {
        self.limits = limits;
        self
    }

    /// Walkers and crawlers: build (or read) a navigation mesh and answer
    /// from it first, falling back to the surface graph; a mesh that
    /// cannot be built leaves the graph answering, with a warning in
    /// [`Setup::warnings`](crate::Setup::warnings)
    /// ([`Planner::attach_navmesh_or_warn`]). Nothing for flyers.
    pub fn navmesh(mut self, navmesh: bool) -> Self {
        self.navmesh = navmesh;
        self
    }

    /// Flyers: landmarks that guide long searches round walls
    /// ([`Planner::attach_landmarks`]; default
    /// [`DEFAULT_LANDMARKS`](crate::flight::DEFAULT_LANDMARKS), 0 for
    /// none).
    pub fn landmarks(mut self, count: usize) -> Self {
        self.landmarks = count;
        self
    }

    /// Builds the planner (or reads it from the saved octree).
    ///
    /// # Errors
    /// [`PlanError::Flight`] for character sizes that are not positive
    /// and finite; [`PlanError::Build`] for a build over the memory
    /// budget, a cancelled build or a thread pool that cannot start; [`PlanError::Store`] for a damaged saved octree or one that
    /// cannot be written; [`PlanError::Surface`] when a walker's or
    /// crawler's surface graph cannot be built.
    pub fn build(self) -> Result<Planner, PlanError> {
        self.build_from(None)
    }

    /// [`PlannerBuilder::build`] over an edited version of `base`'s scene,
    /// its octree updated from `base`'s where the edits reach (a
    /// [`LivePlanner`](super::LivePlanner)'s next version).
    pub(crate) fn build_after(self, base: &Planner) -> Result<Planner, PlanError> {
        self.build_from(Some(base))
    }

    fn build_from(self, base: Option<&Planner>) -> Result<Planner, PlanError> {
        let pool = pool(self.threads)?;
        let settings = (self.up, &self.character, self.refine);
        let mut planner = match base {
            Some(base) => Planner::after_edit(base, self.scene, settings, &pool, &self.limits)?,
            None => Planner::new(
                self.scene,
                self.up,
                &self.character,
                self.refine,
                self.saved.as_deref(),
                &pool,
                &self.limits,
            )?,
        };
        if self.navmesh {
            pool.install(|| planner.attach_navmesh_or_warn())?;
        }
        if self.landmarks > 0 {
            pool.install(|| planner.attach_landmarks(self.landmarks));
        }
        Ok(planner)
    }
}
