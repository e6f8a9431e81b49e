//! The viewer's work on a scene, as plain functions that the window's
//! worker thread and the headless screenshot both call: load, build a
//! character's structure, plan, and turn the results into draw arrays.
//! The algorithms are the planner's and octree-core's; this module only
//! strings them together.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use glam::{DVec3, Vec3};
use octree_core::octree::LinearOctree;
use octree_core::{BuildLimits, LoadOptions, Marking, OccupancyParams, Scene, UpAxis};
use planner::octree_build::{BuildRequest, build_tree};
use planner::{Character, Profiles};
use planner::{PlanOptions, PlanOutput, Planner};

use crate::draw_data::PathDraw;
use crate::palette::Rgba;

/// Loads a scene file; setting `cancel` stops it.
///
/// # Errors
/// The importer's error, naming the file.
pub fn load_scene(
    path: &Path,
    up: UpAxis,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<Scene, String> {
    octree_core::load(path, &LoadOptions { up, cancel }).map_err(|e| e.to_string())
}

/// The profile file the viewer reads when none is named:
/// `assets/characters.toml` under the current folder, else the one of the
/// workspace the viewer was built from.
#[must_use]
pub fn default_profiles_path() -> std::path::PathBuf {
    let here = Path::new("assets/characters.toml");
    if here.exists() {
        here.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/characters.toml")
    }
}

/// Reads character profiles.
///
/// # Errors
/// The profile error, naming the file and key.
pub fn load_profiles(path: &Path) -> Result<Profiles, String> {
    Profiles::load(path).map_err(|e| e.to_string())
}

/// Where a character's path is drawn in: its place among the profile names.
#[must_use]
pub fn path_color_of(profiles: &Profiles, name: &str) -> Rgba {
    let index = profiles.names().position(|n| n == name).unwrap_or(0);
    crate::palette::path_color(index)
}

/// A character's structures over one scene: the planner (a flyer's
/// configuration-space octree, or a walker's or crawler's triangle octree
/// and surface graph).
pub struct CharacterModel {
    /// The planner.
    pub planner: Planner,
    /// Notes for the status line (forbidden patterns that match nothing).
    pub note: Option<String>,
    /// Build time, milliseconds.
    pub build_ms: f64,
}

impl CharacterModel {
    /// The octree to draw.
    #[must_use]
    pub fn tree(&self) -> &LinearOctree {
        self.planner.tree()
    }

    /// Plans from `start` to `goal` (scene frame).
    ///
    /// # Errors
    /// The planner's error.
    pub fn plan(
        &self,
        start: DVec3,
        goal: DVec3,
        options: &PlanOptions,
    ) -> Result<PlanOutput, String> {
        self.planner
            .plan(start, goal, options)
            .map_err(|e| e.to_string())
    }
}

/// Builds what `character` needs over `scene` on `pool` under `limits`;
/// `refine` is the flyers' levels below the 2/3 rule near geometry
/// ([`planner::flight::DEFAULT_REFINE`] as `planner plan`). Flyers get
/// the command line's default landmarks too; their time is in the build
/// time.
///
/// # Errors
/// A failed or cancelled build, or a character the planner refuses.
pub fn build_character(
    scene: &Arc<Scene>,
    up: UpAxis,
    character: &Character,
    refine: u8,
    pool: &rayon::ThreadPool,
    limits: &BuildLimits,
) -> Result<CharacterModel, String> {
    let mut planner = Planner::new(Arc::clone(scene), up, character, refine, None, pool, limits)
        .map_err(|e| e.to_string())?;
    Ok(with_landmarks(planner_ready(&mut planner), planner))
}

/// Attaches the landmarks that `planner plan` uses: flyers' long indoor
/// flights are guided by them.
fn planner_ready(planner: &mut Planner) -> Option<String> {
    planner.attach_landmarks(planner::flight::DEFAULT_LANDMARKS);
    (!planner.setup.warnings.is_empty()).then(|| planner.setup.warnings.join("; "))
}

/// The character model of `planner`, with its note.
fn with_landmarks(note: Option<String>, planner: Planner) -> CharacterModel {
    CharacterModel {
        build_ms: planner.setup.build_ms + planner.setup.landmarks_ms.unwrap_or(0.0),
        note,
        planner,
    }
}

/// `before`'s character over `scene`, an edited version of `before`'s
/// scene: a flyer's octree and free-leaf graph are updated where the
/// edits reach ([`Planner::edited`]), the rest built as
/// [`build_character`] builds it (landmarks too).
///
/// # Errors
/// As [`build_character`].
pub fn update_character(
    before: &CharacterModel,
    scene: &Arc<Scene>,
    pool: &rayon::ThreadPool,
    limits: &BuildLimits,
) -> Result<CharacterModel, String> {
    let mut planner = before
        .planner
        .edited(Arc::clone(scene), pool, limits)
        .map_err(|e| e.to_string())?;
    Ok(with_landmarks(planner_ready(&mut planner), planner))
}

/// The paper's surface samples of `scene` for a character whose largest
/// box edge is `agent_size` metres (the sampled occupancy build: spacing
/// half the finest cell), local frame.
///
/// # Errors
/// A failed or cancelled build.
pub fn paper_samples(
    scene: &Scene,
    agent_size: f32,
    pool: &rayon::ThreadPool,
    limits: &BuildLimits,
) -> Result<Vec<Vec3>, String> {
    let params = OccupancyParams {
        marking: Marking::PaperSamples { spacing: None },
        ..OccupancyParams::agent(agent_size)
    };
    let (tree, _) = build_tree(scene, &BuildRequest::Occupancy(params), pool, limits)
        .map_err(|e| e.to_string())?;
    Ok(tree.samples().to_vec())
}

/// A plan's path and endpoints in the scene's local frame, to draw.
#[must_use]
pub fn path_draw(scene: &Scene, plan: &PlanOutput, color: Rgba) -> PathDraw {
    let local = |p: [f64; 3]| scene.to_local(DVec3::from(p));
    PathDraw {
        waypoints: plan.waypoints.iter().map(|&p| local(p)).collect(),
        start: Some(local(plan.start)),
        goal: Some(local(plan.goal)),
        color,
    }
}

/// The markers of an asked start and goal without a path (scene frame in,
/// local frame out).
#[must_use]
pub fn endpoints_draw(
    scene: &Scene,
    start: Option<DVec3>,
    goal: Option<DVec3>,
    color: Rgba,
) -> PathDraw {
    PathDraw {
        waypoints: Vec::new(),
        start: start.map(|p| scene.to_local(p)),
        goal: goal.map(|p| scene.to_local(p)),
        color,
    }
}
