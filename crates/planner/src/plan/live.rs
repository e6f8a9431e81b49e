//! A planner whose scene changes while queries run: every query plans on
//! one [`Version`] (a scene and the planner built over it), and an edit
//! builds the next version apart and then swaps it in, so queries never
//! wait for an update and never see half of one.

use std::ops::Deref;
use std::sync::{Arc, Mutex, PoisonError, RwLock};
use std::time::Instant;

use octree_core::{EditError, SceneEdit};

use super::{PlanError, Planner, PlannerBuilder};

/// Why an update could not be made; the current version stays.
#[derive(Debug, thiserror::Error)]
pub enum UpdateError {
    /// An edit does not apply to the current scene.
    #[error(transparent)]
    Edit(#[from] EditError),
    /// The edited scene's planner could not be built (over the memory
    /// budget, cancelled, ...).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// [`LivePlanner::publish`]: another update was published after this
    /// one was prepared, so its edits were not applied to that one.
    #[error("the update was prepared on version {base}, but version {current} is current now")]
    Stale {
        /// The version it was prepared on.
        base: u64,
        /// The current version.
        current: u64,
    },
}

/// One version of a [`LivePlanner`]'s scene and the planner over it; it
/// derefs to its [`Planner`]. A query that holds a version plans on it to
/// the end, whatever updates happen meanwhile.
pub struct Version {
    number: u64,
    edits: usize,
    planner: Planner,
}

impl Version {
    /// The version's number: 0 for the first scene, one more each update.
    #[must_use]
    pub fn number(&self) -> u64 {
        self.number
    }

    /// How many edits made this version's scene from the first one.
    #[must_use]
    pub fn edits(&self) -> usize {
        self.edits
    }

    /// The planner over this version's scene.
    #[must_use]
    pub fn planner(&self) -> &Planner {
        &self.planner
    }
}

impl Deref for Version {
    type Target = Planner;

    fn deref(&self) -> &Planner {
        &self.planner
    }
}

/// A version built by [`LivePlanner::prepare`], not yet in use.
pub struct Prepared {
    base: u64,
    version: Version,
}

impl Prepared {
    /// The version it will be once published.
    #[must_use]
    pub fn version(&self) -> &Version {
        &self.version
    }
}

/// A planner over a scene that edits change while queries run (`Sync`:
/// share it between the threads that plan and the one that edits).
///
/// Queries take the [`current`](LivePlanner::current) version and plan on
/// it; [`update`](LivePlanner::update) applies edits to the current scene,
/// builds the edited scene's planner with the same settings (the
/// builder's threads, memory budget and cancel flag) while queries go on,
/// and then makes it current. Only that last step, swapping one pointer,
/// takes the lock that [`current`](LivePlanner::current) takes.
///
/// A flyer's configuration-space octree and free-leaf graph are updated
/// from the current version's where the edited objects reach
/// ([`LinearOctree::update_occupancy`](octree_core::LinearOctree::update_occupancy),
/// [`FreeGraph::update`](octree_core::octree::FreeGraph::update): the
/// same as fresh builds, [`CacheUse::Updated`](crate::CacheUse::Updated)
/// in the version's [`Setup`](crate::Setup)); the rest of the version (a
/// flyer's components and landmarks, a walker's or crawler's triangle
/// octree and surface graph) is built afresh for now.
///
/// ```
/// use planner::glam::{DVec3, Vec3};
/// use planner::{Character, LivePlanner, Planner, Role, SceneBuilder, SceneEdit, UpAxis};
///
/// let mut scene = SceneBuilder::new("yard", UpAxis::Y);
/// scene.add_box("floor", DVec3::new(-5.0, -0.1, -5.0), DVec3::new(5.0, 0.0, 5.0))?;
/// scene.add_box("crate", DVec3::new(-1.0, 0.0, -1.0), DVec3::new(1.0, 1.0, 1.0))?;
/// let bird = Character::new("bird", Role::Fly, Vec3::splat(0.4));
/// let live = LivePlanner::new(Planner::builder(scene.build()?, &bird).threads(1))?;
///
/// let before = live.current(); // version 0: queries on it see the crate
/// let after = live.update(&[SceneEdit::Remove("crate".into())])?;
/// assert_eq!((before.number(), after.number()), (0, 1));
/// assert_eq!(before.scene().objects().len(), 2);
/// assert_eq!(live.current().scene().objects().len(), 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct LivePlanner {
    current: RwLock<Arc<Version>>,
    /// How each version is built.
    settings: PlannerBuilder,
    /// Held by one [`LivePlanner::update`] at a time.
    updating: Mutex<()>,
}

impl LivePlanner {
    /// Builds version 0 with `builder`. Later versions are built with the
    /// same settings over their edited scenes; a saved octree (see
    /// [`PlannerBuilder::saved`]) is read or written for version 0 only,
    /// since it holds the first scene.
    ///
    /// # Errors
    /// As [`PlannerBuilder::build`].
    pub fn new(builder: PlannerBuilder) -> Result<Self, PlanError> {
        let planner = builder.clone().build()?;
        Ok(Self {
            current: RwLock::new(Arc::new(Version {
                number: 0,
                edits: 0,
                planner,
            })),
            settings: builder.without_saved(),
            updating: Mutex::new(()),
        })
    }

    /// The current version: plan on it as on a [`Planner`]. It never waits
    /// for an update being built.
    #[must_use]
    pub fn current(&self) -> Arc<Version> {
        Arc::clone(&self.current.read().unwrap_or_else(PoisonError::into_inner))
    }

    /// Applies `edits` to the current scene, builds its planner and makes
    /// it current; returns the new version. Updates from several threads
    /// run one after the other, each on the version the one before made.
    /// The time taken to make the edited scene is in the new planner's
    /// [`Setup::update_ms`](crate::Setup::update_ms).
    ///
    /// # Errors
    /// [`UpdateError::Edit`] for an edit that does not apply,
    /// [`UpdateError::Plan`] for a build that fails; the current version
    /// stays.
    pub fn update(&self, edits: &[SceneEdit]) -> Result<Arc<Version>, UpdateError> {
        let _one_at_a_time = self.updating.lock().unwrap_or_else(PoisonError::into_inner);
        let prepared = prepare_with(&self.settings, &self.current(), edits)?;
        self.publish(prepared)
    }

    /// [`LivePlanner::update`]'s build alone: the next version, made
    /// current by [`LivePlanner::publish`] (for instance at a frame's
    /// end). It does not wait for other updates.
    ///
    /// # Errors
    /// As [`LivePlanner::update`].
    pub fn prepare(&self, edits: &[SceneEdit]) -> Result<Prepared, UpdateError> {
        prepare_with(&self.settings, &self.current(), edits)
    }

    /// Makes a prepared version current and returns it.
    ///
    /// # Errors
    /// [`UpdateError::Stale`] when another version was made current after
    /// it was prepared (its edits were made to the one before).
    pub fn publish(&self, prepared: Prepared) -> Result<Arc<Version>, UpdateError> {
        let mut current = self.current.write().unwrap_or_else(PoisonError::into_inner);
        if current.number != prepared.base {
            return Err(UpdateError::Stale {
                base: prepared.base,
                current: current.number,
            });
        }
        let next = Arc::new(prepared.version);
        *current = Arc::clone(&next);
        Ok(next)
    }
}

/// The version after `base` with `edits`, built with `settings`.
fn prepare_with(
    settings: &PlannerBuilder,
    base: &Version,
    edits: &[SceneEdit],
) -> Result<Prepared, UpdateError> {
    let clock = Instant::now();
    let scene = base.scene().edited(edits)?;
    let update_ms = clock.elapsed().as_secs_f64() * 1e3;
    let mut planner = settings.clone().scene(scene).build_after(base)?;
    planner.setup.update_ms = Some(update_ms);
    Ok(Prepared {
        base: base.number,
        version: Version {
            number: base.number + 1,
            edits: base.edits + edits.len(),
            planner,
        },
    })
}
