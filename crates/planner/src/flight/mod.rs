//! Flight planning for flying characters over the free leaves of a
//! configuration-space octree.
//!
//! The occupancy octree is built with every cell grown by the character's
//! half extents, so a cell is gray exactly when the character's box, centred
//! anywhere in it, could meet a triangle; every empty leaf is then free for
//! the character's centre. The paper's 2/3 rule sets the resolution and
//! `refine` levels below it keep narrow passages open (empty space stays
//! coarse). The search moves the centre from leaf to face-adjacent leaf;
//! each step goes from the point where the path entered a leaf to a point
//! of the shared face (where the line to the goal meets it, clamped onto
//! it), so every segment lies inside one free (convex) leaf and costs its
//! Euclidean length. The any-angle mode
//! (Lazy Theta*) reaches a leaf straight from its parent's parent, and
//! tests that the segment crosses only free leaves once, when the leaf is
//! expanded (a failing one falls back to the best plain step from a
//! closed neighbour). Before any search, a
//! start in sight of its goal is answered with the straight segment
//! between them, the shortest path there is.
//!
//! The free leaves' connected components (face adjacency) are labelled
//! with the model: a query whose ends lie in different components is
//! answered before any search. An end in a sealed pocket (a component that
//! does not reach the root cube's boundary, such as the inside of a closed
//! mesh) or inside geometry moves, within the snap distance, into the other
//! end's component; beyond it the end is blocked with the reason `sealed`.
//!
//! The module's parts: `ends` (putting a start or goal in free space, and
//! the components' shortcuts), `sight` (line of sight through free
//! leaves), `leaves` (the leaves as a space of the search core) and
//! `shorten` (straightening the found path).

mod ends;
mod landmarks;
mod leaves;
mod shorten;
mod sight;

use std::time::Instant;

use glam::{DVec3, Vec3};
use octree_core::octree::{Adjacency, FreeComponents, FreeGraph};
use octree_core::{BuildLimits, LinearOctree, MortonKey, OctreeError, Scene};

use crate::character::Character;
use crate::outcome::{Answer, Reason, Status};

use ends::Ends;
pub use landmarks::Landmarks;

/// Search options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightOptions {
    /// Any-angle paths (Lazy Theta*) instead of leaf-to-leaf A*.
    pub any_angle: bool,
    /// The factor on A*'s heuristic (the distance to the goal), at least
    /// 1: 1 is the plain search, which expands every leaf that a shorter
    /// path could pass through; a little above 1 it heads for the goal and
    /// expands several times fewer leaves, for paths that the shortening
    /// afterwards brings within a fraction of a percent of the plain
    /// search's ([`DEFAULT_HEURISTIC_WEIGHT`]).
    pub heuristic_weight: f64,
    /// Nodes expanded at most: the search is `budget_exhausted` when it
    /// would expand one more.
    pub node_budget: usize,
    /// Distance within which a blocked start or goal moves to free space;
    /// `None` is the character's largest edge.
    pub snap: Option<f32>,
    /// Report `partial` (the path to the reached point nearest the goal)
    /// when the goal is unreachable, instead of `unreachable`.
    pub partial: bool,
    /// Which leaves are joined: across faces (the default), or also across
    /// edges and corners. A step across an edge or corner goes through the
    /// shared edge or corner point, which lies in both free (closed) leaves.
    pub adjacency: Adjacency,
}

impl Default for FlightOptions {
    fn default() -> Self {
        Self {
            any_angle: true,
            heuristic_weight: DEFAULT_HEURISTIC_WEIGHT,
            node_budget: 1_000_000,
            snap: None,
            partial: true,
            adjacency: Adjacency::Face,
        }
    }
}

/// The largest free-leaf graph a flight model builds, in bytes (about
/// ten million free leaves): a larger octree is searched through look-ups
/// in its gray leaves instead.
pub const GRAPH_MAX_BYTES: u64 = 512 << 20;

/// The free-leaf graph a flight model over `tree` has: built (on the
/// current rayon pool) unless it would take more than [`GRAPH_MAX_BYTES`]
/// or the budget of `limits`, which gives `None`.
///
/// # Errors
/// [`OctreeError::Cancelled`] when the cancel flag of `limits` is set.
pub fn flight_graph(
    tree: &LinearOctree,
    limits: &BuildLimits,
) -> Result<Option<FreeGraph>, OctreeError> {
    let capped = BuildLimits {
        memory_budget: GRAPH_MAX_BYTES.min(limits.memory_budget),
        cancel: limits.cancel.clone(),
    };
    match FreeGraph::build(tree, &capped) {
        Ok(graph) => Ok(Some(graph)),
        Err(OctreeError::OverBudget { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// A character's flight model: its configuration-space octree, the free
/// leaves' graph when it fits [`GRAPH_MAX_BYTES`], and their components.
#[derive(Clone, Debug)]
pub struct FlightModel {
    tree: LinearOctree,
    /// The free leaves and their face neighbours, read by searches and
    /// line-of-sight walks instead of looking leaves up; `None` for an
    /// octree too large for one (same answers, slower).
    graph: Option<FreeGraph>,
    /// The component of each of the graph's leaves (empty without one).
    leaf_components: Vec<u32>,
    /// Landmark distances over the graph's leaves, when attached.
    landmarks: Option<Landmarks>,
    /// Milliseconds the graph took to build.
    graph_ms: f64,
    components: FreeComponents,
    /// Milliseconds the component labelling took (0 when read back).
    components_ms: f64,
    half: Vec3,
    largest_edge: f32,
}

/// Why flight planning could not run.
#[derive(Debug, thiserror::Error)]
pub enum FlightError {
    /// The octree could not be built.
    #[error(transparent)]
    Octree(#[from] OctreeError),
    /// The heuristic weight is below 1 or not finite.
    #[error("heuristic weight {0} is not a finite number of at least 1")]
    BadWeight(f64),
    /// A start or goal coordinate is not finite.
    #[error("{what} {value:?} is not a finite point")]
    NotFinite {
        /// `start` or `goal`.
        what: &'static str,
        /// The value.
        value: [f32; 3],
    },
}

/// The default [`FlightOptions::heuristic_weight`]. On the six Moving AI
/// maps (1,000 problems each) it expands 1.2 (the small Simple map) to 9
/// times fewer leaves than the plain search, and the mean length over the
/// grid optimum grows by 0.0003 to 0.0021. In a maze (long indoor flights)
/// it saves little: the search still fills the dead ends.
pub const DEFAULT_HEURISTIC_WEIGHT: f64 = 1.1;

/// Landmarks the command line and [`crate::plan::Planner`]'s users
/// attach by default ([`FlightModel::attach_landmarks`]).
pub const DEFAULT_LANDMARKS: usize = 4;

/// Levels below the 2/3 rule that the configuration-space octree refines to
/// near geometry by default.
pub const DEFAULT_REFINE: u8 = 2;

impl FlightModel {
    /// Builds the configuration-space octree of `scene` for `character`:
    /// the paper's rule on its largest edge, `refine` levels finer near
    /// geometry.
    ///
    /// # Errors
    /// [`FlightError::Octree`] for a size that is not positive and finite,
    /// or one so small against the scene that the octree would need more
    /// levels than it has (see
    /// [`Resolution::root_and_depth`](octree_core::octree::Resolution::root_and_depth)).
    pub fn build(scene: &Scene, character: &Character, refine: u8) -> Result<Self, FlightError> {
        Self::build_limited(scene, character, refine, &BuildLimits::default())
    }

    /// [`FlightModel::build`] under `limits` (memory budget, cancel flag).
    ///
    /// # Errors
    /// As [`FlightModel::build`], and [`FlightError::Octree`] for a build
    /// over the memory budget of `limits` or cancelled by its flag.
    pub fn build_limited(
        scene: &Scene,
        character: &Character,
        refine: u8,
        limits: &BuildLimits,
    ) -> Result<Self, FlightError> {
        character.check_size()?;
        let params = crate::octree_build::BuildRequest::flight_params(character.size, refine);
        let tree = LinearOctree::build_occupancy_limited(scene, &params, limits)?;
        limits.check_cancel()?;
        let mut model = Self::labelled(tree, character.half_extents(), character.largest_edge());
        model.attach_graph(limits)?;
        Ok(model)
    }

    /// A model over a configuration-space octree built elsewhere (its gray
    /// leaves already grown by the character), such as the blocked voxels
    /// of a voxel map for a point character. Labels its components and
    /// builds the free-leaf graph when it fits [`GRAPH_MAX_BYTES`].
    #[must_use]
    pub fn from_tree(tree: LinearOctree, half_extents: Vec3, largest_edge: f32) -> Self {
        let mut model = Self::labelled(tree, half_extents, largest_edge);
        // Without a budget or a cancel flag, only a graph of more than
        // 2^32 leaves is refused, and the model then does without.
        let _ = model.attach_graph(&BuildLimits::default());
        model
    }

    /// A model over `tree` with its components labelled, without a graph.
    pub(crate) fn labelled(tree: LinearOctree, half_extents: Vec3, largest_edge: f32) -> Self {
        let clock = Instant::now();
        let components = tree.free_components();
        let components_ms = clock.elapsed().as_secs_f64() * 1e3;
        let mut model = Self::from_parts(tree, components, half_extents, largest_edge);
        model.components_ms = components_ms;
        model
    }

    /// A model over an octree and its components, both read back (a saved
    /// octree), without the free-leaf graph: add it with
    /// [`FlightModel::attach_graph`].
    #[must_use]
    pub fn from_parts(
        tree: LinearOctree,
        components: FreeComponents,
        half_extents: Vec3,
        largest_edge: f32,
    ) -> Self {
        Self {
            tree,
            graph: None,
            leaf_components: Vec::new(),
            landmarks: None,
            graph_ms: 0.0,
            components,
            components_ms: 0.0,
            half: half_extents,
            largest_edge,
        }
    }

    /// Builds the free-leaf graph that searches and line-of-sight tests
    /// read (in parallel on the current rayon pool), unless its estimate
    /// exceeds [`GRAPH_MAX_BYTES`] or the budget of `limits`: the model
    /// then answers the same through look-ups. Returns whether the model
    /// has a graph.
    ///
    /// # Errors
    /// [`OctreeError::Cancelled`] (as [`FlightError::Octree`]) when the
    /// cancel flag of `limits` is set during the build.
    pub fn attach_graph(&mut self, limits: &BuildLimits) -> Result<bool, FlightError> {
        if self.graph.is_some() {
            return Ok(true);
        }
        let clock = Instant::now();
        let Some(graph) = flight_graph(&self.tree, limits)? else {
            return Ok(false);
        };
        self.leaf_components = graph.component_labels(&self.tree, &self.components);
        self.graph = Some(graph);
        self.graph_ms = clock.elapsed().as_secs_f64() * 1e3;
        Ok(true)
    }

    /// [`FlightModel::attach_graph`] after an edit: the graph of `before`
    /// (the model of the scene before it), updated where this model's
    /// octree differs from its octree, inside the cells `buckets`
    /// ([`FreeGraph::update`]); the same graph as a build. Without a
    /// graph in `before`, as [`FlightModel::attach_graph`].
    ///
    /// # Errors
    /// As [`FlightModel::attach_graph`].
    pub fn attach_graph_after(
        &mut self,
        before: &Self,
        buckets: &[MortonKey],
        limits: &BuildLimits,
    ) -> Result<bool, FlightError> {
        let Some(graph) = before.graph.as_ref().filter(|_| self.graph.is_none()) else {
            return self.attach_graph(limits);
        };
        let clock = Instant::now();
        let capped = BuildLimits {
            memory_budget: GRAPH_MAX_BYTES.min(limits.memory_budget),
            cancel: limits.cancel.clone(),
        };
        let graph = match graph.update((&before.tree, &self.tree), buckets, &capped) {
            Ok(graph) => graph,
            Err(OctreeError::OverBudget { .. }) => return Ok(false),
            Err(e) => return Err(e.into()),
        };
        self.leaf_components = graph.component_labels(&self.tree, &self.components);
        self.graph = Some(graph);
        self.graph_ms = clock.elapsed().as_secs_f64() * 1e3;
        Ok(true)
    }

    /// Computes up to `count` landmarks' distances over the free-leaf
    /// graph ([`Landmarks`]), which the search then adds to its
    /// straight-line heuristic. Returns whether the model has them (not
    /// without a graph).
    pub fn attach_landmarks(&mut self, count: usize) -> bool {
        if let Some(graph) = &self.graph {
            let root = self.tree.root();
            self.landmarks = Some(Landmarks::build(graph, &root, &self.leaf_components, count));
        }
        self.landmarks.is_some()
    }

    /// The landmarks, when attached.
    #[must_use]
    pub fn landmarks(&self) -> Option<&Landmarks> {
        self.landmarks.as_ref()
    }

    /// The free-leaf graph, when the model has one.
    #[must_use]
    pub fn graph(&self) -> Option<&FreeGraph> {
        self.graph.as_ref()
    }

    /// Milliseconds the free-leaf graph took to build (0 without one).
    #[must_use]
    pub fn graph_ms(&self) -> f64 {
        self.graph_ms
    }

    /// The free leaves' connected components.
    #[must_use]
    pub fn components(&self) -> &FreeComponents {
        &self.components
    }

    /// Milliseconds the component labelling took when the model was made
    /// (0 for components read back).
    #[must_use]
    pub fn components_ms(&self) -> f64 {
        self.components_ms
    }

    /// The configuration-space octree.
    #[must_use]
    pub fn tree(&self) -> &LinearOctree {
        &self.tree
    }

    /// Half extents of the character's box.
    #[must_use]
    pub fn half_extents(&self) -> Vec3 {
        self.half
    }

    fn bounds(&self, key: MortonKey) -> (DVec3, DVec3) {
        let b = self.tree.root().cell_bounds(key);
        (b.min.as_dvec3(), b.max.as_dvec3())
    }

    /// Plans a flight from `start` to `goal` (local frame).
    ///
    /// # Errors
    /// [`FlightError::NotFinite`] for a non-finite start or goal,
    /// [`FlightError::BadWeight`] for a heuristic weight below 1 or not
    /// finite.
    pub fn plan(
        &self,
        start: Vec3,
        goal: Vec3,
        options: &FlightOptions,
    ) -> Result<Answer, FlightError> {
        for (what, p) in [("start", start), ("goal", goal)] {
            if !p.is_finite() {
                return Err(FlightError::NotFinite {
                    what,
                    value: p.to_array(),
                });
            }
        }
        let weight = options.heuristic_weight;
        if !(weight.is_finite() && weight >= 1.0) {
            return Err(FlightError::BadWeight(weight));
        }
        let clock = Instant::now();
        let mut path = Answer::new(Status::Unreachable);
        let snap = options.snap.unwrap_or(self.largest_edge).max(0.0);
        let ends =
            [(start, Status::StartBlocked), (goal, Status::GoalBlocked)].map(|(p, status)| {
                self.free_end(p, snap, options.adjacency)
                    .map_err(|reason| (status, reason))
            });
        let finish = |mut path: Answer| {
            path.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
            Ok(path)
        };
        let (mut s, mut g) = match ends {
            [Ok(s), Ok(g)] => (s, g),
            [Err((status, reason)), _] | [_, Err((status, reason))] => {
                path.status = status;
                path.reason = Some(reason);
                return finish(path);
            }
        };
        // Components are those of face adjacency; with edges and corners
        // too, different components may still join, so the search decides.
        let mut partial_end = None;
        if options.adjacency == Adjacency::Face {
            match self.join_ends(start, goal, snap, &mut s, &mut g) {
                Ends::Joined => {}
                Ends::Blocked(status) => {
                    path.status = status;
                    path.reason = Some(Reason::Sealed);
                    return finish(path);
                }
                // No path (`unreachable`); a partial path ends at the point
                // of the start's component nearest the goal, found without
                // a search.
                Ends::Apart(cs) => match options.partial.then(|| self.nearest_in(cs, g.0)) {
                    Some(Some(end)) => partial_end = Some(end),
                    _ => return finish(path),
                },
            }
        }
        path.start_snap = s.2;
        path.goal_snap = g.2;
        if let Some((q, leaf)) = partial_end {
            path.goal_snap = 0.0;
            self.search(s.0, s.1, q, leaf, options, &mut path);
            if path.status == Status::Found {
                path.status = Status::Partial;
            }
        } else {
            self.search(s.0, s.1, g.0, g.1, options, &mut path);
        }
        finish(path)
    }
}
