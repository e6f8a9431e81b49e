//! Surface planning for walking and crawling characters (the paper's
//! precise model).
//!
//! The graph's nodes lie on the faces a character may stand on: welded
//! vertices, points along every edge, a lattice inside each face, points
//! along the contacts where objects or pieces meet (the triangle
//! intersection pass), and, for walkers, the far ends of step links (a
//! border edge joined to walkable faces within `max_step` up or down and
//! the body's radius across). Nodes of one face are joined when they lie
//! within 1.5 lattice spacings; a move is a straight segment on one face,
//! so it never leaves the surface.
//!
//! Before a move is taken it is tested for collision, lazily when the
//! search pops it: a walker's upright box, lifted by its step height (so a
//! step or the slope it stands on is no wall), swept along the move
//! against the triangles; a crawler's marker segments at its feet, middle
//! and head along the face normal, each tested for a strict crossing of a
//! triangle (touching is allowed). At a contact a move must leave into the
//! front side of the face met, so a crawler climbs out of the ground onto
//! a trunk and not down its buried part. The found path is shortened:
//! shortcuts within one face, then waypoints on edges and contacts slide
//! along them to the shortest position the moves allow (the length is a
//! convex function of those positions: this converges to the geodesic of
//! the face strip), and corners slide towards the straight line until they
//! would meet an obstacle.
//!
//! The module's parts: `mesh` (welding, adjacency and pieces of the
//! scene's triangles), `body` (the character's collision body), `graph`
//! and `nodes` (the graph build), `moves` (the collision tests of a move
//! and their cache), `snap` (putting a start or goal on the surface),
//! `walk` (the query's search space over the search core), `shorten`
//! (shortening the found path), `check` (the independent check of a
//! path), and `drape` and `ground` (laying a polyline found elsewhere, a
//! navigation mesh's, onto the faces).

mod body;
mod check;
mod crawl;
mod drape;
mod graph;
mod ground;
mod mesh;
mod moves;
mod nearest;
mod nodes;
mod shorten;
mod snap;
mod walk;

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::Vec3;
use octree_core::LinearOctree;
use octree_core::Scene;

use crate::collide::TriangleBvh;
use crate::outcome::{Answer, Status};
use crate::search::DenseTable;

pub use check::PathFault;
pub use crawl::{CrawlMesh, CrawlMeshStats, RawCrawlMesh};
pub use mesh::SurfaceMesh;

use body::Body;
use graph::Rows;
use moves::MOVE_UNKNOWN;

/// Marks a step link in a face slot, and "none" in index slots.
const NONE: u32 = u32::MAX;

/// How far a walker's start or goal off the surface moves onto it unless
/// the options say otherwise, metres.
pub const DEFAULT_WALK_SNAP: f32 = 0.5;

/// Default cap on graph nodes; the lattice coarsens to stay under it.
pub const DEFAULT_MAX_NODES: usize = 4_000_000;

/// Search options for walkers and crawlers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceOptions {
    /// Nodes expanded at most: the search is `budget_exhausted` when it
    /// would expand one more.
    pub node_budget: usize,
    /// Distance within which a start or goal off the surface is moved onto
    /// it; `None`: 0.5 m for walkers, the largest edge for crawlers.
    pub snap: Option<f32>,
    /// Report `partial` instead of `unreachable`.
    pub partial: bool,
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        Self {
            node_budget: 2_000_000,
            snap: None,
            partial: true,
        }
    }
}

/// What the graph holds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SurfaceStats {
    /// Faces the character may stand on.
    pub allowed_faces: usize,
    /// Faces of forbidden objects.
    pub forbidden_faces: usize,
    /// Graph nodes.
    pub nodes: usize,
    /// Directed moves within faces.
    pub arcs: usize,
    /// Step (walkers) or gap (crawlers) links, each direction counted.
    pub links: usize,
    /// Contacts between objects and pieces used as doorways.
    pub contacts: usize,
    /// Nodes whose body does not fit (never entered).
    pub blocked_nodes: usize,
    /// Lattice spacing, metres.
    pub spacing: f32,
    /// Heap bytes of the graph's arrays.
    pub bytes: usize,
    /// Connected components of the graph (nodes where the body fits).
    pub components: usize,
    /// Contact pass, milliseconds.
    pub contacts_ms: f64,
    /// The triangle BVH (step links, the crawlers' marker tests and the
    /// path check), milliseconds.
    pub bvh_ms: f64,
    /// Everything, milliseconds.
    pub build_ms: f64,
}

/// How a crawler's marker segments find the triangles they may cross.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MarkerSearch {
    /// The triangles whose BVH boxes meet the segment's box (the default:
    /// about twice as fast on the dungeon and paper scene 2, same paths).
    #[default]
    Bvh,
    /// The triangles of the gray leaves of the triangle octree that the
    /// segment passes through, as the paper describes.
    Octree,
}

/// A character's surface graph over a scene.
pub struct SurfaceModel {
    scene: Arc<Scene>,
    /// The triangle octree: crawlers' marker segments walk its gray leaves.
    tree: LinearOctree,
    /// Candidates for walkers' swept boxes, snapping, links and (by
    /// default) crawlers' marker segments.
    bvh: TriangleBvh,
    markers: MarkerSearch,
    body: Body,
    eps: f32,
    normal: Vec<Vec3>,
    allowed: Vec<bool>,
    forbidden_face: Vec<bool>,
    pos: Vec<Vec3>,
    /// Per node: the segment it may slide along (edges, contacts), or NONE.
    seg: Vec<u32>,
    segs: Vec<[Vec3; 2]>,
    /// Per node: its contact's two faces, or NONE.
    contact: Vec<u32>,
    contact_faces: Vec<[u32; 2]>,
    node_faces: Rows,
    face_nodes: Rows,
    /// Moves: target node and face (NONE: a link).
    arcs: Rows,
    arc_face: Vec<u32>,
    valid: Vec<bool>,
    /// Per arc: whether its move was tested and what it gave
    /// (`MOVE_UNKNOWN`, `MOVE_FREE`, `MOVE_BLOCKED`). A move's test
    /// depends on the arc alone, so later queries reuse it and the answers
    /// stay the same in any order and on any number of threads.
    move_cache: Vec<AtomicU8>,
    /// Search states, one per query running at once.
    scratch: Mutex<Vec<DenseTable<u32, f32>>>,
    /// Per node: its connected component of the graph (arcs between
    /// nodes where the body fits, whatever their move tests give): nodes
    /// of different components never reach each other.
    component: Vec<u32>,
    /// The valid nodes by component, for the node nearest a point (built
    /// by the first partial query that needs it).
    nearest: std::sync::OnceLock<nearest::NodeTree>,
    /// The walkable faces' edge walk for laying paths found elsewhere
    /// ([`SurfaceModel::prepare_drape`]).
    ground: Option<ground::Ground>,
    /// What the graph holds and how long it took.
    pub stats: SurfaceStats,
}

impl SurfaceModel {
    /// Heap bytes of the graph's arrays (not the BVH's).
    fn heap_bytes(&self) -> usize {
        self.pos.len() * 12
            + self.seg.len() * 4
            + self.segs.len() * 24
            + self.contact.len() * 4
            + self.contact_faces.len() * 8
            + self.node_faces.bytes()
            + self.face_nodes.bytes()
            + self.arcs.bytes()
            + self.arc_face.len() * 5
            + self.valid.len()
            + self.normal.len() * 12
            + self.allowed.len() * 2
    }

    /// Prepares [`SurfaceModel::drape`] for many paths: joins the walkable
    /// faces across their shared edges and marks those with ground over
    /// them, so a segment over one sheet of ground is laid by walking its
    /// edges. Returns the heap bytes that holds (none for crawlers).
    pub fn prepare_drape(&mut self) -> usize {
        if self.ground.is_none() && !self.body.crawl {
            let mesh = SurfaceMesh::new(&self.scene);
            self.ground = Some(ground::Ground::new(self, &mesh));
        }
        self.ground.as_ref().map_or(0, ground::Ground::heap_bytes)
    }

    /// Chooses how crawlers' marker segments find their triangles.
    #[must_use]
    pub fn with_marker_search(mut self, markers: MarkerSearch) -> Self {
        self.markers = markers;
        self
    }

    /// Forgets the moves earlier queries tested (see the move cache): the
    /// next queries test them again, as on a new model. Answers do not
    /// change; benchmarks use it to time queries without the reuse.
    pub fn forget_moves(&self) {
        for m in &self.move_cache {
            m.store(MOVE_UNKNOWN, Ordering::Relaxed);
        }
    }

    /// The triangle octree the graph was built over.
    #[must_use]
    pub fn tree(&self) -> &LinearOctree {
        &self.tree
    }

    /// The BVH of the scene's triangles the moves are tested against.
    #[must_use]
    pub fn bvh(&self) -> &TriangleBvh {
        &self.bvh
    }

    /// Whether the character may stand on face `t`.
    #[must_use]
    pub fn allowed(&self, t: usize) -> bool {
        self.allowed[t]
    }

    /// The faces node `n` lies on.
    fn faces_of(&self, n: u32) -> &[u32] {
        self.node_faces.get(n as usize)
    }

    /// Plans a path on the surface from `start` to `goal` (local frame).
    #[must_use]
    pub fn plan(&self, start: Vec3, goal: Vec3, options: &SurfaceOptions) -> Answer {
        let clock = Instant::now();
        let snap = self.snap(options);
        let mut out = Answer::new(Status::StartBlocked);
        let finish = |mut out: Answer| {
            out.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
            out
        };
        let (s, sf, sd) = match self.attach(start, snap) {
            Ok(a) => a,
            Err(r) => {
                out.reason = Some(r);
                return finish(out);
            }
        };
        let (g, gf, gd) = match self.attach(goal, snap) {
            Ok(a) => a,
            Err(r) => {
                out.status = Status::GoalBlocked;
                out.reason = Some(r);
                return finish(out);
            }
        };
        out.start_snap = sd;
        out.goal_snap = gd;
        // Ends in different components of the graph: no path, known
        // without a search; a partial path goes to the node of the start's
        // components nearest the goal.
        let (mut g, mut gf, mut apart) = (g, gf, false);
        if !self.may_join(sf, gf) {
            out.status = Status::Unreachable;
            if !options.partial {
                return finish(out);
            }
            let Some(v) = self.nearest_node_joined_to(sf, g) else {
                return finish(out);
            };
            (g, gf, apart) = (self.pos[v as usize], self.faces_of(v)[0], true);
            out.goal_snap = 0.0;
        }
        let found = self.search(s, sf, g, gf, options);
        out.expanded = found.expanded;
        out.tests = found.tests;
        out.status = match found.status {
            Status::Found if apart => Status::Partial,
            status => status,
        };
        if let Some(ways) = found.ways {
            self.shorten_into(ways, &mut out);
        }
        finish(out)
    }

    /// How far [`SurfaceModel::plan`] moves an end onto the surface.
    fn snap(&self, options: &SurfaceOptions) -> f32 {
        options
            .snap
            .unwrap_or(if self.body.crawl {
                self.body.heights[2].max(2.0 * self.body.foot)
            } else {
                DEFAULT_WALK_SNAP
            })
            .max(0.0)
    }

    /// The scene's tolerance: points within it are the same point.
    pub(crate) fn eps(&self) -> f32 {
        self.eps
    }

    /// Where [`SurfaceModel::plan`]'s partial path from `start` to `goal`
    /// ends: the node of the start's components nearest the goal, when
    /// both ends attach, their faces share no component and `options`
    /// ask for partial paths; else `None` (the search decides).
    pub(crate) fn partial_end(
        &self,
        start: Vec3,
        goal: Vec3,
        options: &SurfaceOptions,
    ) -> Option<Vec3> {
        if !options.partial {
            return None;
        }
        let snap = self.snap(options);
        let (_, sf, _) = self.attach(start, snap).ok()?;
        let (g, gf, _) = self.attach(goal, snap).ok()?;
        if self.may_join(sf, gf) {
            return None;
        }
        let v = self.nearest_node_joined_to(sf, g)?;
        Some(self.pos[v as usize])
    }
}
