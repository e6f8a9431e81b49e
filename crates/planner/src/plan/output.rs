//! What a plan answers (`planner plan --json`, the exporters, the viewer)
//! and how the planner was set up.

use crate::character::Role;
use crate::flight::FlightModel;
use crate::outcome::{Reason, Status};
use crate::surface::SurfaceStats;

/// How the structure was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "snake_case")
)]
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
    /// Updated from the octree of the scene before an edit, where the
    /// edited objects reach ([`LivePlanner`](crate::LivePlanner)).
    Updated,
}

impl CacheUse {
    /// The name the JSON output uses (`built`, `hit`, `rebuilt`,
    /// `written`, `updated`).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Built => "built",
            Self::Hit => "hit",
            Self::Rebuilt => "rebuilt",
            Self::Written => "written",
            Self::Updated => "updated",
        }
    }
}

/// How a planner was set up.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
    /// Flyers: building the free-leaf graph the search reads,
    /// milliseconds; `None` without one (an octree over
    /// [`GRAPH_MAX_BYTES`](crate::flight::GRAPH_MAX_BYTES), searched
    /// through look-ups).
    pub graph_ms: Option<f64>,
    /// Flyers: the graph's heap bytes.
    pub graph_bytes: Option<usize>,
    /// Flyers: computing the landmarks' distances, milliseconds (`None`
    /// without landmarks).
    pub landmarks_ms: Option<f64>,
    /// Flyers: the landmarks' heap bytes.
    pub landmarks_bytes: Option<usize>,
    /// Walkers and crawlers: building the navigation meshes, or reading
    /// them from the saved octree (walkers), milliseconds (`None` without
    /// them).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub navmesh_ms: Option<f64>,
    /// How the navigation meshes were obtained (`hit`: read from the
    /// saved octree; `written`, `rebuilt`: built and saved with it;
    /// `built`: no saved octree, or a crawler's, which is not saved).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub navmesh_cache: Option<CacheUse>,
    /// The navigation mesh's polygons (a crawler's: its cells).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub navmesh_polygons: Option<usize>,
    /// The navigation meshes' heap bytes (walkers': with the faces' edge
    /// walk that lays their paths).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub navmesh_bytes: Option<usize>,
    /// Applying scene edits (`planner plan|batch --edits`), milliseconds:
    /// the edited scene made from the loaded one (`None` without edits).
    /// Its structures are then built afresh, in the fields above.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub update_ms: Option<f64>,
    /// An octree updated after an edit ([`CacheUse::Updated`]): the
    /// buckets of 64^3 finest cells voxelised again (its time is
    /// `build_ms`).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub updated_buckets: Option<usize>,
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
    /// Nothing built or read yet, on `threads` worker threads.
    pub(super) fn new(threads: usize) -> Self {
        Self {
            build_ms: 0.0,
            store_read_ms: None,
            store_write_ms: None,
            bvh_ms: 0.0,
            components_ms: None,
            graph_ms: None,
            graph_bytes: None,
            landmarks_ms: None,
            landmarks_bytes: None,
            navmesh_ms: None,
            navmesh_cache: None,
            navmesh_polygons: None,
            navmesh_bytes: None,
            update_ms: None,
            updated_buckets: None,
            components: None,
            sealed_components: None,
            cache: CacheUse::Built,
            threads,
            surface: None,
            warnings: Vec::new(),
        }
    }

    /// Records a flight model's component figures.
    pub(super) fn note_components(&mut self, model: &FlightModel) {
        let c = model.components();
        self.components_ms = Some(model.components_ms());
        self.components = Some(c.count());
        self.sealed_components = Some((0..c.count() as u32).filter(|&i| !c.is_open(i)).count());
        if let Some(g) = model.graph() {
            self.graph_ms = Some(model.graph_ms());
            self.graph_bytes = Some(g.heap_bytes());
        }
    }
}

/// [`PlanOutput::validated`] for flyers: the character's box, shrunk by the
/// scene's tolerance, swept along every segment of the path against the
/// scene's triangles (exact separating axes; candidates from a BVH).
pub const CHECK_SWEPT_BOX: &str = "swept_box";

/// [`PlanOutput::validated`] for walkers and crawlers
/// ([`SurfaceModel::check_path`](crate::surface::SurfaceModel::check_path)): every waypoint on an allowed face, links
/// within the step or reach, and the body clear of the triangles (a
/// walker's lifted box swept along the path; a crawler's marker segment
/// above each face).
pub const CHECK_SURFACE_BODY: &str = "surface_body";

/// One planned path, as `planner plan --json` prints it (DESIGN section 5)
/// and the exporters write it. Points are in the scene's frame.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
    /// fails it is never returned: [`PlanError::Collision`](super::PlanError::Collision)), `None` when
    /// there was no path to check. [`CHECK_SWEPT_BOX`] for flyers;
    /// [`CHECK_SURFACE_BODY`] for walkers and crawlers.
    pub validated: Option<&'static str>,
    /// Walkers and crawlers with a navigation mesh ([`Planner::attach_navmesh`](super::Planner::attach_navmesh)):
    /// whether the answer is the mesh's path on the faces (`true`)
    /// or, where the mesh had no path or its path failed the check, the
    /// surface graph's (`false`); `None` without a mesh.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub navmesh: Option<bool>,
}

#[cfg(all(test, feature = "serde"))]
mod tests {
    use super::CacheUse;

    #[test]
    fn cache_names_match_their_json() {
        for c in [
            CacheUse::Built,
            CacheUse::Hit,
            CacheUse::Rebuilt,
            CacheUse::Written,
        ] {
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{}\"", c.as_str()));
        }
    }
}
