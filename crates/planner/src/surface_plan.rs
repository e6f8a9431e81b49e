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
//! touch the obstacle.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU8, Ordering};
use std::time::Instant;

use glam::{DVec3, I64Vec3, Vec3};
use octree_core::contacts::{Contact, contacts_between_groups};
use octree_core::predicates::TriangleContact;
use octree_core::union_find;
use octree_core::{BuildLimits, LinearOctree, OctreeError, Scene};
use rayon::prelude::*;

use crate::character::{Character, Role};
use crate::flight::{Reason, Status};
use crate::forbidden::ForbiddenSet;
use crate::surface::SurfaceMesh;
use crate::validate::TriangleBvh;

/// Marks a step link in a face slot, and "none" in index slots.
const NONE: u32 = u32::MAX;

/// Default cap on graph nodes; the lattice coarsens to stay under it.
pub const DEFAULT_MAX_NODES: usize = 4_000_000;

/// Search options for walkers and crawlers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceOptions {
    /// Expanded nodes after which the search gives up.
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

/// A planned surface path.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfacePath {
    /// What happened.
    pub status: Status,
    /// Why the start or goal is blocked.
    pub reason: Option<Reason>,
    /// Points on the surface (local frame), from the (snapped) start.
    pub waypoints: Vec<Vec3>,
    /// The face each waypoint lies on (the face of the move into it; the
    /// start's own face for the first).
    pub faces: Vec<u32>,
    /// Whether each waypoint was reached by a step or gap link (not a
    /// move on a face).
    pub links: Vec<bool>,
    /// Metres, `None` without a path.
    pub length: Option<f64>,
    /// How far the start moved onto the surface.
    pub start_snap: f32,
    /// How far the goal moved onto the surface.
    pub goal_snap: f32,
    /// Nodes expanded.
    pub expanded: usize,
    /// Move (collision) tests run.
    pub move_tests: usize,
    /// Planning time, milliseconds.
    pub plan_ms: f64,
}

/// Why a walker's or crawler's path fails [`SurfaceModel::check_path`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PathFault {
    /// A waypoint's face is one the character may not use.
    #[error("waypoint {waypoint} is on face {face}, which the character may not use")]
    NotAllowed {
        /// Waypoint index.
        waypoint: usize,
        /// Triangle index.
        face: u32,
    },
    /// A waypoint (or a segment's start) is not on the face it names.
    #[error("waypoint {waypoint} is off its face {face}")]
    OffFace {
        /// Waypoint index.
        waypoint: usize,
        /// Triangle index.
        face: u32,
    },
    /// A link between faces is longer than the step or reach allows.
    #[error("segment {segment} is a link longer than the step or reach")]
    LinkTooLong {
        /// Segment index.
        segment: usize,
    },
    /// The body swept along a segment meets a triangle.
    #[error("segment {segment} meets triangle {triangle}")]
    Collision {
        /// Segment index.
        segment: usize,
        /// Triangle index.
        triangle: u32,
    },
}

/// What the graph holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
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

/// The character's body as moves are tested.
#[derive(Clone, Copy, Debug)]
struct Body {
    crawl: bool,
    /// Walkers: half the footprint (x and z).
    foot: f32,
    /// Walkers: the swept box's centre above the foot point and its half
    /// extents.
    lift_centre: f32,
    half: Vec3,
    /// Crawlers: marker heights along the normal.
    heights: [f32; 3],
    cos_slope: f32,
    max_step: f32,
    /// Walkers: horizontal reach of a step link; crawlers: the largest gap
    /// bridged.
    reach: f32,
}

impl Body {
    fn new(character: &Character, eps: f32) -> Self {
        let s = character.size;
        let crawl = character.role == Role::Crawl;
        let foot = character.radius.unwrap_or(0.5 * s.x.max(s.z));
        let cos_slope = character.max_slope_rad.cos();
        let tan = character.max_slope_rad.tan().min(1e3);
        // The box must clear the face it stands on at the footprint's far
        // corner, and a step.
        let lift = character
            .max_step
            .max(tan * foot * std::f32::consts::SQRT_2)
            + 4.0 * eps;
        let top = s.y.max(lift + 8.0 * eps);
        let crawl_lift = 8.0 * eps;
        Self {
            crawl,
            foot,
            lift_centre: 0.5 * (lift + top),
            half: Vec3::new(foot, 0.5 * (top - lift), foot),
            heights: [
                crawl_lift,
                0.5 * s.y.max(2.0 * crawl_lift),
                s.y.max(2.0 * crawl_lift),
            ],
            cos_slope,
            max_step: character.max_step,
            reach: if crawl {
                (0.05 * s.y).max(4.0 * eps)
            } else {
                foot
            },
        }
    }
}

/// Compressed rows: `items[start[i]..start[i + 1]]`.
#[derive(Clone, Debug, Default)]
struct Rows {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Rows {
    /// From `(row, item)` pairs; items keep their order within a row.
    fn from_pairs(rows: usize, pairs: &[(u32, u32)]) -> Self {
        let mut count = vec![0u32; rows + 1];
        for &(r, _) in pairs {
            count[r as usize + 1] += 1;
        }
        for i in 0..rows {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut items = vec![0; pairs.len()];
        for &(r, x) in pairs {
            items[fill[r as usize] as usize] = x;
            fill[r as usize] += 1;
        }
        Self {
            start: count,
            items,
        }
    }

    fn get(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    fn bytes(&self) -> usize {
        4 * (self.start.len() + self.items.len())
    }
}

/// The closest point of triangle `t` to `p` (Ericson, Real-Time Collision
/// Detection 5.1.5).
#[must_use]
pub fn closest_on_triangle(p: DVec3, t: [DVec3; 3]) -> DVec3 {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Whether segment `a..b` crosses triangle `tri`: one end lies behind the
/// plane (against the winding normal) by more than `eps` and the other does
/// not, and the crossing point (or the end within `eps` of the plane) is
/// inside the triangle grown by `grow` (shrunk when negative). Touching the
/// plane from the front, or running within `eps` of it, is no crossing;
/// going from touching it to behind it is (into a solid from its surface).
#[must_use]
pub fn segment_crosses(a: DVec3, b: DVec3, tri: [DVec3; 3], eps: f64, grow: f64) -> bool {
    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    let len = n.length();
    if len < 1e-300 {
        return false;
    }
    let n = n / len;
    let (da, db) = (n.dot(a - tri[0]), n.dot(b - tri[0]));
    if (da < -eps) == (db < -eps) {
        return false;
    }
    let x = a + (b - a) * (da / (da - db)).clamp(0.0, 1.0);
    (0..3).all(|k| {
        let e = tri[(k + 1) % 3] - tri[k];
        n.dot(e.cross(x - tri[k])) >= -grow * e.length()
    })
}

/// Search state reused between queries.
#[derive(Default)]
struct Scratch {
    stamp: Vec<u32>,
    generation: u32,
    g: Vec<f32>,
    parent: Vec<u32>,
    face: Vec<u32>,
    closed: Vec<bool>,
}

impl Scratch {
    fn reset(&mut self, n: usize) {
        if self.stamp.len() != n {
            *self = Self {
                stamp: vec![0; n],
                generation: 0,
                g: vec![f32::INFINITY; n],
                parent: vec![NONE; n],
                face: vec![NONE; n],
                closed: vec![false; n],
            };
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.fill(0);
            self.generation = 1;
        }
    }

    fn touch(&mut self, i: usize) {
        if self.stamp[i] != self.generation {
            self.stamp[i] = self.generation;
            self.g[i] = f32::INFINITY;
            self.parent[i] = NONE;
            self.face[i] = NONE;
            self.closed[i] = false;
        }
    }
}

/// [`SurfaceModel::move_cache`]: not tested yet.
const MOVE_UNKNOWN: u8 = 0;
/// The move is free.
const MOVE_FREE: u8 = 1;
/// The move is blocked.
const MOVE_BLOCKED: u8 = 2;

/// A search entry: (f bits, node, parent, face, g bits).
type Entry = (u32, u32, u32, u32, u32);

/// A waypoint being refined.
#[derive(Clone, Copy, Debug)]
struct Way {
    pos: Vec3,
    /// Graph node, or `NONE` for the start and goal.
    node: u32,
    /// Face of the move into it (`NONE` for a step link; the start's face
    /// for the first).
    face: u32,
}

/// A character's surface graph over a scene.
pub struct SurfaceModel<'s> {
    scene: &'s Scene,
    /// The triangle octree: crawlers' marker segments walk its gray leaves.
    tree: LinearOctree,
    /// Candidates for walkers' swept boxes, snapping, links and (by
    /// default) crawlers' marker segments.
    bvh: TriangleBvh<'s>,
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
    scratch: Mutex<Vec<Scratch>>,
    /// Per node: its connected component of the graph (arcs between
    /// nodes where the body fits, whatever their move tests give): nodes
    /// of different components never reach each other.
    component: Vec<u32>,
    /// What the graph holds and how long it took.
    pub stats: SurfaceStats,
}

/// The parameter `t` in `[0, 1]` of the point `x = p + t (q - p)` with the
/// least `|a - x| + |x - b|`: unfolding `b` about the line `pq` into the
/// plane of `a`, on the other side, the straight line from `a` crosses it
/// at `t_a + (t_b - t_a) r_a / (r_a + r_b)` (the `t` of each point's foot
/// and its distance from the line); the sum is convex in `t`, so the
/// clamped value is the minimum on the segment.
#[must_use]
pub fn shortest_via_segment(p: Vec3, q: Vec3, a: Vec3, b: Vec3) -> f32 {
    let (p, d) = (p.as_dvec3(), (q - p).as_dvec3());
    let len2 = d.length_squared();
    if len2 <= 0.0 {
        return 0.0;
    }
    let foot = |x: Vec3| {
        let v = x.as_dvec3() - p;
        let t = v.dot(d) / len2;
        (t, (v - d * t).length())
    };
    let ((ta, ra), (tb, rb)) = (foot(a), foot(b));
    let t = if ra + rb > 0.0 {
        ta + (tb - ta) * ra / (ra + rb)
    } else {
        // Both on the line: any point between them; the nearer end of
        // that stretch to `p`'s side is as good as another.
        ta.min(tb).max(0.0).min(ta.max(tb))
    };
    t.clamp(0.0, 1.0) as f32
}

/// Whether face normal `n` is walkable for slope cosine `cos_slope`.
fn walkable(n: Vec3, cos_slope: f32) -> bool {
    n.y >= cos_slope - 1e-6
}

impl<'s> SurfaceModel<'s> {
    /// Builds the graph of `scene` for a walking or crawling `character`,
    /// with the contacts found through `tree` (a triangle octree of the
    /// scene) and the objects of `forbidden` closed to it.
    ///
    /// # Errors
    /// A flying character, bad sizes, a graph over the memory budget, or a
    /// cancelled build.
    #[allow(clippy::too_many_lines)]
    pub fn build(
        scene: &'s Scene,
        tree: &LinearOctree,
        character: &Character,
        forbidden: &ForbiddenSet,
        max_nodes: usize,
        limits: &BuildLimits,
    ) -> Result<Self, OctreeError> {
        let clock = Instant::now();
        let invalid = |message: String| OctreeError::InvalidParameter {
            name: format!("character {:?}", character.name),
            message,
        };
        if character.role == Role::Fly {
            return Err(invalid(
                "flies: surface planning is for walkers and crawlers".into(),
            ));
        }
        let s = character.size;
        if !(s.is_finite() && s.min_element() > 0.0) {
            return Err(invalid(format!(
                "size must be finite and positive on every axis, not {s}"
            )));
        }
        let eps = scene.eps();
        let body = Body::new(character, eps);
        let n_tri = scene.triangles().len();
        let mesh = SurfaceMesh::new(scene);
        let forbidden_face: Vec<bool> = scene
            .triangle_objects()
            .iter()
            .map(|o| forbidden.contains(o.index()))
            .collect();
        let normal: Vec<Vec3> = (0..n_tri)
            .map(|t| {
                let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
                (b - a).cross(c - a).normalize_or_zero().as_vec3()
            })
            .collect();
        let allowed: Vec<bool> = (0..n_tri)
            .map(|t| {
                !forbidden_face[t]
                    && normal[t] != Vec3::ZERO
                    && (body.crawl || walkable(normal[t], body.cos_slope))
            })
            .collect();
        let mut stats = SurfaceStats {
            allowed_faces: allowed.iter().filter(|&&a| a).count(),
            forbidden_faces: forbidden_face.iter().filter(|&&f| f).count(),
            ..SurfaceStats::default()
        };
        let base = if body.crawl {
            0.5 * s.x.min(s.z)
        } else {
            body.foot
        };
        let spacing = choose_spacing(scene, &allowed, base.max(eps * 16.0), max_nodes, limits)?;
        stats.spacing = spacing;

        let mut nodes = NodeSet::default();
        let (vnode, edge_nodes) = nodes.add_vertices_and_edges(scene, &mesh, &allowed, spacing);
        limits.check_cancel()?;
        nodes.add_lattices(scene, &allowed, &normal, spacing);
        limits.check_cancel()?;
        let clock_contacts = Instant::now();
        let contacts = contacts_between_groups(scene, tree, &mesh.contact_groups(scene), eps);
        stats.contacts_ms = clock_contacts.elapsed().as_secs_f64() * 1e3;
        stats.contacts = nodes.add_contacts(&contacts, &allowed, spacing);
        let clock_bvh = Instant::now();
        let bvh = TriangleBvh::new(scene);
        stats.bvh_ms = clock_bvh.elapsed().as_secs_f64() * 1e3;
        let links = nodes.add_links(&LinkInput {
            scene,
            mesh: &mesh,
            bvh: &bvh,
            allowed: &allowed,
            body: &body,
            vnode: &vnode,
            edge_nodes: &edge_nodes,
        });
        limits.check_cancel()?;
        let n_nodes = nodes.pos.len();
        let mut membership = std::mem::take(&mut nodes.membership);
        membership.sort_unstable();
        membership.dedup();
        let node_faces = Rows::from_pairs(n_nodes, &membership);
        let by_face: Vec<(u32, u32)> = membership.iter().map(|&(n, f)| (f, n)).collect();
        drop(membership);
        let face_nodes = Rows::from_pairs(n_tri, &by_face);
        drop(by_face);
        let mut arc_list = face_arcs(&nodes.pos, &face_nodes, 1.5 * spacing);
        stats.arcs = arc_list.len();
        stats.links = links.len();
        arc_list.extend(links.iter().map(|&(a, b)| (a, b, NONE)));
        arc_list.sort_unstable();
        arc_list.dedup();
        let pairs: Vec<(u32, u32)> = arc_list.iter().map(|&(a, b, _)| (a, b)).collect();
        let arcs = Rows::from_pairs(n_nodes, &pairs);
        let arc_face: Vec<u32> = arc_list.iter().map(|&(_, _, f)| f).collect();
        let arc_count = arc_face.len();
        drop(arc_list);
        let mut model = Self {
            scene,
            tree: tree.clone(),
            bvh,
            markers: MarkerSearch::default(),
            body,
            eps,
            normal,
            allowed,
            forbidden_face,
            pos: nodes.pos,
            seg: nodes.seg,
            segs: nodes.segs,
            contact: nodes.contact,
            contact_faces: nodes.contact_faces,
            node_faces,
            face_nodes,
            arcs,
            arc_face,
            valid: Vec::new(),
            move_cache: (0..arc_count)
                .map(|_| AtomicU8::new(MOVE_UNKNOWN))
                .collect(),
            scratch: Mutex::new(Vec::new()),
            component: Vec::new(),
            stats,
        };
        // Where the body fits (walkers: the lifted box; crawlers: the
        // column along each lattice node's face normal).
        let valid: Vec<bool> = (0..n_nodes)
            .into_par_iter()
            .map(|n| {
                let faces = model.node_faces.get(n);
                match faces {
                    [f] => model.fits(model.pos[n], *f),
                    _ if !model.body.crawl => model.fits(model.pos[n], faces[0]),
                    _ => true,
                }
            })
            .collect();
        model.stats.blocked_nodes = valid.iter().filter(|&&v| !v).count();
        model.valid = valid;
        model.component = model.graph_components();
        model.stats.components = model.component.iter().max().map_or(0, |&c| c as usize + 1);
        model.stats.nodes = n_nodes;
        model.stats.bytes = model.heap_bytes();
        model.stats.build_ms = clock.elapsed().as_secs_f64() * 1e3;
        Ok(model)
    }

    /// The connected components of the graph over the nodes where the
    /// body fits (a union-find over the arcs), ranked by their first node.
    fn graph_components(&self) -> Vec<u32> {
        let n = self.pos.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for a in 0..n {
            if !self.valid[a] {
                continue;
            }
            for &b in self.arcs.get(a) {
                if self.valid[b as usize] {
                    union_find::union(&mut parent, a as u32, b);
                }
            }
        }
        union_find::dense_labels(&mut parent).0
    }

    /// The components of the nodes where the body fits on face `f`.
    fn face_components(&self, f: u32) -> Vec<u32> {
        let mut c: Vec<u32> = self
            .face_nodes
            .get(f as usize)
            .iter()
            .filter(|&&v| self.valid[v as usize])
            .map(|&v| self.component[v as usize])
            .collect();
        c.sort_unstable();
        c.dedup();
        c
    }

    /// Whether a path from a point on face `sf` to one on `gf` may exist:
    /// the faces are the same, or some node of one shares a component with
    /// some node of the other.
    fn may_join(&self, sf: u32, gf: u32) -> bool {
        if sf == gf {
            return true;
        }
        let b = self.face_components(gf);
        self.face_components(sf)
            .iter()
            .any(|c| b.binary_search(c).is_ok())
    }

    /// The node where the body fits, of a component of face `f`'s nodes,
    /// nearest `p`.
    fn nearest_node_joined_to(&self, f: u32, p: Vec3) -> Option<u32> {
        let comps = self.face_components(f);
        (0..self.pos.len() as u32)
            .filter(|&v| {
                self.valid[v as usize] && comps.binary_search(&self.component[v as usize]).is_ok()
            })
            .min_by(|&a, &b| {
                self.pos[a as usize]
                    .distance(p)
                    .total_cmp(&self.pos[b as usize].distance(p))
                    .then(a.cmp(&b))
            })
    }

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
    pub fn bvh(&self) -> &TriangleBvh<'s> {
        &self.bvh
    }

    /// Whether the character may stand on face `t`.
    #[must_use]
    pub fn allowed(&self, t: usize) -> bool {
        self.allowed[t]
    }

    /// Whether a crawler's marker segment `a..b` crosses a triangle.
    fn crosses(&self, a: Vec3, b: Vec3) -> bool {
        let (da, db) = (a.as_dvec3(), b.as_dvec3());
        let e = f64::from(self.eps);
        self.segment_any(a, b, |t| {
            segment_crosses(
                da,
                db,
                self.scene.triangle(t as usize).map(Vec3::as_dvec3),
                e,
                e,
            )
        })
    }

    /// Whether `test` holds for a triangle near segment `a..b`: one whose
    /// BVH box meets the segment's box, or (the paper's way) one of a gray
    /// leaf the segment passes through. Stops at the first.
    fn segment_any(&self, a: Vec3, b: Vec3, mut test: impl FnMut(u32) -> bool) -> bool {
        if self.markers == MarkerSearch::Bvh {
            return self
                .bvh
                .any_in_box(a.min(b) - self.eps, a.max(b) + self.eps, test);
        }
        let mut found = false;
        self.tree.walk_segment(a, b, |c| {
            if let Some(g) = c.leaf.gray
                && self.tree.payload(g).iter().any(|&t| test(t))
            {
                found = true;
                return false;
            }
            true
        });
        found
    }

    /// Whether a crawler's column at `p` on a face of normal `n` (from
    /// just behind the surface to its head) crosses a triangle other than
    /// those of the surface it stands on (coplanar, facing the same way):
    /// then the spot is inside something or covered by a face pressed
    /// against it (a box's bottom on the ground).
    fn column_blocked(&self, p: Vec3, n: Vec3) -> bool {
        let behind = 2.0 * self.body.heights[0];
        let (a, b) = (p - n * behind, p + n * self.body.heights[2]);
        let (da, db) = (a.as_dvec3(), b.as_dvec3());
        let e = f64::from(self.eps);
        self.segment_any(a, b, |t| {
            let t = t as usize;
            let tri = self.scene.triangle(t);
            if self.normal[t].dot(n) > 0.99 && self.normal[t].dot(p - tri[0]).abs() <= behind {
                return false;
            }
            segment_crosses(da, db, tri.map(Vec3::as_dvec3), e, e)
        })
    }

    /// Columns along a crawler's move on a face of normal `n`: near both
    /// ends and in the middle. The ends themselves are not tested: a move
    /// to the rim of a face pressed against the surface (a box's foot) is
    /// free, one that goes on under it is not.
    fn columns_free(&self, p: Vec3, q: Vec3, n: Vec3) -> bool {
        let len = p.distance(q);
        let t = if len > 0.0 {
            (4.0 * self.body.heights[0] / len).min(0.5)
        } else {
            0.5
        };
        [t, 0.5, 1.0 - t]
            .iter()
            .all(|&t| !self.column_blocked(p.lerp(q, t), n))
    }

    /// Whether the body fits standing at `p` on face `f`.
    fn fits(&self, p: Vec3, f: u32) -> bool {
        if self.body.crawl {
            !self.column_blocked(p, self.normal[f as usize])
        } else {
            let c = p + Vec3::Y * self.body.lift_centre;
            !self.bvh.sweep_hits(c, c, self.body.half)
        }
    }

    /// Whether the move from `p` (node `pn`) to `q` (node `qn`) on face
    /// `face` (`NONE`: a link) is free.
    fn move_ok(&self, p: Vec3, q: Vec3, face: u32, pn: u32, qn: u32) -> bool {
        if face != NONE {
            for (x, y, n) in [(p, q, pn), (q, p, qn)] {
                if n == NONE || self.contact[n as usize] == NONE {
                    continue;
                }
                let [a, b] = self.contact_faces[self.contact[n as usize] as usize];
                let partner = if a == face {
                    b
                } else if b == face {
                    a
                } else {
                    continue;
                };
                if (y - x).dot(self.normal[partner as usize]) < -self.eps {
                    return false;
                }
            }
        }
        if self.body.crawl {
            if face == NONE {
                return true;
            }
            let n = self.normal[face as usize];
            self.body
                .heights
                .iter()
                .all(|&h| !self.crosses(p + n * h, q + n * h))
                && self.columns_free(p, q, n)
        } else {
            let up = Vec3::Y * self.body.lift_centre;
            !self.bvh.sweep_hits(p + up, q + up, self.body.half)
        }
    }

    /// The faces node `n` lies on.
    fn faces_of(&self, n: u32) -> &[u32] {
        self.node_faces.get(n as usize)
    }

    /// Moves `p` onto the surface: the nearest allowed point within `snap`
    /// where the body fits, with its face and the distance moved.
    fn attach(&self, p: Vec3, snap: f32) -> Result<(Vec3, u32, f32), Reason> {
        // Outside the cube round the scene's bounds (as the octree's root).
        let b = self.scene.bounds();
        let half = 0.5 * b.extent().max_element() + snap;
        if (p - b.center()).abs().cmpgt(Vec3::splat(half)).any() {
            return Err(Reason::OutsideScene);
        }
        let mut near: Vec<(f32, u32, Vec3)> = Vec::new();
        self.bvh.any_in_box(p - snap, p + snap, |t| {
            let q = closest_on_triangle(
                p.as_dvec3(),
                self.scene.triangle(t as usize).map(Vec3::as_dvec3),
            )
            .as_vec3();
            let d = q.distance(p);
            if d <= snap {
                near.push((d, t, q));
            }
            false
        });
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut reason = Reason::OffSurface;
        // The nearest fitting point: each nearby allowed face's closest
        // point, else points round it on the face (rings out to the snap
        // distance), since the closest point may be against a wall.
        let mut best: Option<(f32, u32, Vec3)> = None;
        for &(d, t, q) in &near {
            if best.is_some_and(|b| b.0 <= d) {
                break;
            }
            if self.forbidden_face[t as usize] {
                if reason == Reason::OffSurface {
                    reason = Reason::Forbidden;
                }
                continue;
            }
            let n = self.normal[t as usize];
            // A walker stands on a floor's front, above it.
            if !self.allowed[t as usize] || (!self.body.crawl && (p - q).dot(n) < -self.eps) {
                continue;
            }
            if self.fits(q, t) {
                best = Some((d, t, q));
                continue;
            }
            reason = Reason::InsideGeometry;
            let tri = self.scene.triangle(t as usize).map(Vec3::as_dvec3);
            let u = n.any_orthonormal_vector();
            let v = n.cross(u);
            for ring in 1..=8 {
                let r = snap * ring as f32 / 8.0;
                for k in 0..16 {
                    let a = std::f32::consts::TAU * k as f32 / 16.0;
                    let c = q + (u * a.cos() + v * a.sin()) * r;
                    let c = closest_on_triangle(c.as_dvec3(), tri).as_vec3();
                    let dc = c.distance(p);
                    if dc <= snap && best.is_none_or(|b| dc < b.0) && self.fits(c, t) {
                        best = Some((dc, t, c));
                    }
                }
            }
        }
        best.map(|(d, t, q)| (q, t, d)).ok_or(reason)
    }

    /// Plans a path on the surface from `start` to `goal` (local frame).
    #[must_use]
    pub fn plan(&self, start: Vec3, goal: Vec3, options: &SurfaceOptions) -> SurfacePath {
        let clock = Instant::now();
        let snap = options
            .snap
            .unwrap_or(if self.body.crawl {
                self.body.heights[2].max(2.0 * self.body.foot)
            } else {
                0.5
            })
            .max(0.0);
        let mut out = SurfacePath {
            status: Status::StartBlocked,
            reason: None,
            waypoints: Vec::new(),
            faces: Vec::new(),
            links: Vec::new(),
            length: None,
            start_snap: 0.0,
            goal_snap: 0.0,
            expanded: 0,
            move_tests: 0,
            plan_ms: 0.0,
        };
        let finish = |mut out: SurfacePath| {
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
        let (ways, mut status, expanded, tests) = self.search(s, sf, g, gf, options);
        if apart && status == Status::Found {
            status = Status::Partial;
        }
        out.expanded = expanded;
        out.move_tests = tests;
        out.status = status;
        if let Some(mut ways) = ways {
            out.move_tests += self.refine(&mut ways);
            let length: f64 = ways
                .windows(2)
                .map(|w| f64::from(w[0].pos.distance(w[1].pos)))
                .sum();
            out.length = Some(length);
            out.faces = ways
                .iter()
                .map(|w| if w.face == NONE { NONE } else { w.face })
                .collect();
            out.links = ways
                .iter()
                .enumerate()
                .map(|(i, w)| i > 0 && w.face == NONE)
                .collect();
            // A waypoint reached by a link lies on its node's face.
            for (i, w) in ways.iter().enumerate() {
                if w.face == NONE && w.node != NONE {
                    out.faces[i] = self.faces_of(w.node)[0];
                }
            }
            out.waypoints = ways.iter().map(|w| w.pos).collect();
        }
        finish(out)
    }

    /// Checks a planned path without the search's structures: every
    /// waypoint on an allowed face (within 1e-4 of the scene's size); each
    /// move between two points of one face, or a link within the step (or
    /// gap) reach; a walker's lifted box swept along the path meets no
    /// triangle (the same test as [`TriangleBvh::first_collision`]); a
    /// crawler's feet, just above each face, cross no triangle.
    ///
    /// # Errors
    /// The first failure, as a [`PathFault`] naming the waypoint or
    /// segment and the face or triangle.
    pub fn check_path(&self, path: &SurfacePath) -> Result<(), PathFault> {
        let scene = self.scene;
        let tol = 1e-4 * f64::from(scene.bounds().diagonal());
        let on = |p: Vec3, f: u32| {
            let tri = scene.triangle(f as usize).map(Vec3::as_dvec3);
            closest_on_triangle(p.as_dvec3(), tri).distance(p.as_dvec3()) <= tol
        };
        let w = &path.waypoints;
        for (i, (&p, &f)) in w.iter().zip(&path.faces).enumerate() {
            if !self.allowed[f as usize] {
                return Err(PathFault::NotAllowed {
                    waypoint: i,
                    face: f,
                });
            }
            if !on(p, f) {
                return Err(PathFault::OffFace {
                    waypoint: i,
                    face: f,
                });
            }
        }
        for i in 1..w.len() {
            let (a, b, f) = (w[i - 1], w[i], path.faces[i]);
            if path.links.get(i).copied().unwrap_or(false) {
                let d = b - a;
                let reach = f64::from(self.body.reach) + tol;
                let ok = if self.body.crawl {
                    f64::from(d.length()) <= reach
                } else {
                    f64::from(d.y.abs()) <= f64::from(self.body.max_step) + tol
                        && f64::from(d.x.hypot(d.z)) <= reach
                };
                if !ok {
                    return Err(PathFault::LinkTooLong { segment: i - 1 });
                }
                continue;
            }
            if !on(a, f) {
                return Err(PathFault::OffFace {
                    waypoint: i - 1,
                    face: f,
                });
            }
            if self.body.crawl {
                let n = self.normal[f as usize] * self.body.heights[0];
                let (pa, pb) = ((a + n).as_dvec3(), (b + n).as_dvec3());
                let e = f64::from(self.eps);
                let mut hit = None;
                self.bvh.any_in_box(
                    (a + n).min(b + n) - self.eps,
                    (a + n).max(b + n) + self.eps,
                    |t| {
                        let crosses = segment_crosses(
                            pa,
                            pb,
                            scene.triangle(t as usize).map(Vec3::as_dvec3),
                            e,
                            e,
                        );
                        if crosses {
                            hit = Some(t);
                        }
                        crosses
                    },
                );
                if let Some(triangle) = hit {
                    return Err(PathFault::Collision {
                        segment: i - 1,
                        triangle,
                    });
                }
            }
        }
        if !self.body.crawl {
            let up = Vec3::Y * self.body.lift_centre;
            let lifted: Vec<Vec3> = w.iter().map(|&p| p + up).collect();
            if let Some((segment, triangle)) = self.bvh.first_collision(&lifted, self.body.half) {
                return Err(PathFault::Collision { segment, triangle });
            }
        }
        Ok(())
    }

    /// Lazy A* over the graph from `s` on face `sf` to `g` on `gf`: a move
    /// is tested when the search pops it; a failed move reopens its target
    /// from its closed neighbours.
    fn search(
        &self,
        s: Vec3,
        sf: u32,
        g: Vec3,
        gf: u32,
        options: &SurfaceOptions,
    ) -> (Option<Vec<Way>>, Status, usize, usize) {
        let n = self.pos.len();
        let mut st = self
            .scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .pop()
            .unwrap_or_default();
        st.reset(n + 2);
        let answer = self.search_in(&mut st, s, sf, g, gf, options);
        self.scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(st);
        answer
    }

    /// Whether the move from `from` to `to` on `face` is free: from the
    /// cache for graph arcs, else tested (and cached).
    fn arc_ok(&self, from: u32, to: u32, face: u32, test: impl FnOnce() -> bool) -> bool {
        let n = self.pos.len() as u32;
        let arc = (from < n && to < n)
            .then(|| {
                let row = self.arcs.start[from as usize] as usize
                    ..self.arcs.start[from as usize + 1] as usize;
                row.into_iter()
                    .find(|&k| self.arcs.items[k] == to && self.arc_face[k] == face)
            })
            .flatten();
        let Some(k) = arc else {
            return test();
        };
        match self.move_cache[k].load(Ordering::Relaxed) {
            MOVE_FREE => true,
            MOVE_BLOCKED => false,
            _ => {
                let ok = test();
                let state = if ok { MOVE_FREE } else { MOVE_BLOCKED };
                self.move_cache[k].store(state, Ordering::Relaxed);
                ok
            }
        }
    }

    #[allow(
        clippy::too_many_lines,
        reason = "one A* loop with its lazy move tests"
    )]
    fn search_in(
        &self,
        st: &mut Scratch,
        s: Vec3,
        sf: u32,
        g: Vec3,
        gf: u32,
        options: &SurfaceOptions,
    ) -> (Option<Vec<Way>>, Status, usize, usize) {
        let n = self.pos.len();
        let (start, goal) = (n as u32, n as u32 + 1);
        let position = |v: u32| match v {
            _ if v == start => s,
            _ if v == goal => g,
            _ => self.pos[v as usize],
        };
        let faces = |v: u32| -> &[u32] {
            if v == start {
                std::slice::from_ref(&sf)
            } else if v == goal {
                std::slice::from_ref(&gf)
            } else {
                self.faces_of(v)
            }
        };
        let node_id = |v: u32| if v >= start { NONE } else { v };
        // Moves out of `v`: (target, face).
        // The start and goal join the nodes of their face within three
        // spacings (the nearest eight when none is that near); shortening
        // straightens what this costs.
        let near = |p: Vec3, f: u32| -> Vec<u32> {
            let nodes = self.face_nodes.get(f as usize);
            let r = 3.0 * self.stats.spacing;
            let mut within: Vec<u32> = nodes
                .iter()
                .copied()
                .filter(|&w| self.pos[w as usize].distance(p) <= r)
                .collect();
            if within.is_empty() {
                within = nodes.to_vec();
                within.sort_by(|&a, &b| {
                    self.pos[a as usize]
                        .distance(p)
                        .total_cmp(&self.pos[b as usize].distance(p))
                        .then(a.cmp(&b))
                });
                within.truncate(8);
            }
            within.sort_unstable();
            within
        };
        let (start_near, goal_near) = (near(s, sf), near(g, gf));
        let direct = gf == sf;
        // Moves out of `v`: (target, face).
        let moves = |v: u32, out: &mut Vec<(u32, u32)>| {
            out.clear();
            if v == start || v == goal {
                let (list, f, other) = if v == start {
                    (&start_near, sf, goal)
                } else {
                    (&goal_near, gf, start)
                };
                out.extend(list.iter().map(|&w| (w, f)));
                if direct {
                    out.push((other, f));
                }
                return;
            }
            let row =
                self.arcs.start[v as usize] as usize..self.arcs.start[v as usize + 1] as usize;
            out.extend(
                self.arcs.items[row.clone()]
                    .iter()
                    .copied()
                    .zip(self.arc_face[row].iter().copied()),
            );
            if goal_near.binary_search(&v).is_ok() {
                out.push((goal, gf));
            }
            if start_near.binary_search(&v).is_ok() {
                out.push((start, sf));
            }
        };
        let h = |v: u32| position(v).distance(g);
        // Heap entries: (f bits, node, parent, face, g bits).
        let mut heap: BinaryHeap<Reverse<Entry>> = BinaryHeap::new();
        // Failed moves of this query (graph arcs are in the move cache too;
        // moves from and to the start and goal only here). Fx: a hash of
        // two integers, not keys from outside.
        let mut failed: rustc_hash::FxHashSet<(u32, u32)> = rustc_hash::FxHashSet::default();
        let mut buf = Vec::new();
        let mut expanded = 0;
        let mut tests = 0;
        let mut best = (h(start), start);
        st.touch(start as usize);
        st.g[start as usize] = 0.0;
        heap.push(Reverse((h(start).to_bits(), start, NONE, sf, 0)));
        let mut status = Status::Unreachable;
        let mut reached = None;
        while let Some(Reverse((_, v, parent, face, gbits))) = heap.pop() {
            let vi = v as usize;
            st.touch(vi);
            if st.closed[vi] {
                continue;
            }
            let gv = f32::from_bits(gbits);
            if parent != NONE {
                if failed.contains(&(parent, v)) {
                    continue;
                }
                tests += 1;
                let free = self.arc_ok(parent, v, face, || {
                    self.move_ok(
                        position(parent),
                        position(v),
                        face,
                        node_id(parent),
                        node_id(v),
                    )
                });
                if !free {
                    failed.insert((parent, v));
                    if v == goal {
                        continue;
                    }
                    // Reopen `v` from its closed neighbours.
                    st.g[vi] = f32::INFINITY;
                    moves(v, &mut buf);
                    for &(w, f) in &buf {
                        let wi = w as usize;
                        st.touch(wi);
                        if !st.closed[wi] || failed.contains(&(w, v)) {
                            continue;
                        }
                        let ng = st.g[wi] + position(w).distance(position(v));
                        if ng < st.g[vi] {
                            st.g[vi] = ng;
                        }
                        heap.push(Reverse(((ng + h(v)).to_bits(), v, w, f, ng.to_bits())));
                    }
                    continue;
                }
            }
            st.closed[vi] = true;
            st.g[vi] = gv;
            st.parent[vi] = parent;
            st.face[vi] = face;
            if v == goal {
                status = Status::Found;
                reached = Some(goal);
                break;
            }
            let hv = h(v);
            if hv < best.0 {
                best = (hv, v);
            }
            expanded += 1;
            if expanded >= options.node_budget {
                status = Status::BudgetExhausted;
                break;
            }
            moves(v, &mut buf);
            let pv = position(v);
            for &(w, f) in &buf {
                let wi = w as usize;
                if w < start && !self.valid[wi] {
                    continue;
                }
                st.touch(wi);
                if st.closed[wi] || failed.contains(&(v, w)) {
                    continue;
                }
                let ng = gv + pv.distance(position(w));
                // The goal takes an entry from every node of its face (it
                // is never reopened: that would cost its whole face).
                if ng < st.g[wi] || w == goal {
                    st.g[wi] = st.g[wi].min(ng);
                    heap.push(Reverse(((ng + h(w)).to_bits(), w, v, f, ng.to_bits())));
                }
            }
        }
        if reached.is_none() && status == Status::Unreachable && options.partial {
            status = Status::Partial;
            reached = Some(best.1);
        }
        let Some(end) = reached else {
            return (None, status, expanded, tests);
        };
        let mut ways = Vec::new();
        let mut v = end;
        loop {
            let vi = v as usize;
            ways.push(Way {
                pos: position(v),
                node: node_id(v),
                face: if v == start { sf } else { st.face[vi] },
            });
            if v == start {
                break;
            }
            v = st.parent[vi];
        }
        ways.reverse();
        let _ = faces;
        (Some(ways), status, expanded, tests)
    }

    /// The faces a waypoint lies on.
    fn way_faces<'a>(&'a self, w: &'a Way) -> &'a [u32] {
        if w.node == NONE {
            std::slice::from_ref(&w.face)
        } else {
            self.faces_of(w.node)
        }
    }

    /// Shortens `ways` in place; returns the move tests run.
    fn refine(&self, ways: &mut Vec<Way>) -> usize {
        let mut tests = 0;
        let length = |w: &[Way]| -> f64 {
            w.windows(2)
                .map(|p| f64::from(p[0].pos.distance(p[1].pos)))
                .sum()
        };
        let mut previous = length(ways);
        for _pass in 0..200 {
            tests += self.shortcut(ways);
            tests += self.slide(ways);
            let now = length(ways);
            if previous - now <= 1e-7 * previous.max(1e-9) {
                break;
            }
            previous = now;
        }
        tests
    }

    /// Greedy shortcuts: from each waypoint, the farthest later one on a
    /// common face that a free move reaches.
    fn shortcut(&self, ways: &mut Vec<Way>) -> usize {
        let mut tests = 0;
        let mut out: Vec<Way> = Vec::with_capacity(ways.len());
        let mut i = 0;
        out.push(ways[0]);
        while i + 1 < ways.len() {
            let mut next = i + 1;
            let mut j = i + 2;
            while j < ways.len() {
                let common = self
                    .way_faces(&ways[i])
                    .iter()
                    .copied()
                    .find(|f| self.way_faces(&ways[j]).contains(f));
                let Some(f) = common else { break };
                tests += 1;
                if !self.move_ok(ways[i].pos, ways[j].pos, f, ways[i].node, ways[j].node) {
                    break;
                }
                next = j;
                j += 1;
            }
            let mut w = ways[next];
            if next > i + 1 {
                w.face = self
                    .way_faces(&ways[i])
                    .iter()
                    .copied()
                    .find(|f| self.way_faces(&ways[next]).contains(f))
                    .unwrap_or(w.face);
            }
            out.push(w);
            i = next;
        }
        *ways = out;
        tests
    }

    /// One pass of sliding: waypoints on edges and contacts move along
    /// them, waypoints inside one face towards the chord of their
    /// neighbours, as far as the moves stay free.
    fn slide(&self, ways: &mut [Way]) -> usize {
        let mut tests = 0;
        for i in 1..ways.len().saturating_sub(1) {
            let (a, b) = (ways[i - 1], ways[i + 1]);
            let w = ways[i];
            let (fin, fout) = (w.face, b.face);
            if fin == NONE || fout == NONE || w.node == NONE {
                continue;
            }
            let s = self.seg[w.node as usize];
            let target = if s != NONE {
                // The shortest point of the segment for the two legs: the
                // sum of distances is convex along it.
                let [p, q] = self.segs[s as usize];
                p.lerp(q, shortest_via_segment(p, q, a.pos, b.pos))
            } else if fin == fout && self.faces_of(w.node).len() == 1 {
                // Inside one face: towards the chord.
                let d = b.pos - a.pos;
                let t = ((w.pos - a.pos).dot(d) / d.length_squared().max(1e-30)).clamp(0.0, 1.0);
                a.pos + d * t
            } else {
                continue;
            };
            if target.distance(w.pos) <= self.eps {
                continue;
            }
            let ok = |x: Vec3, tests: &mut usize| {
                *tests += 2;
                self.move_ok(a.pos, x, fin, a.node, w.node)
                    && self.move_ok(x, b.pos, fout, w.node, b.node)
            };
            let cost = |x: Vec3| a.pos.distance(x) + x.distance(b.pos);
            let before = cost(w.pos);
            if ok(target, &mut tests) {
                if cost(target) < before {
                    ways[i].pos = target;
                }
                continue;
            }
            // The farthest free point on the way there.
            let (mut lo, mut hi) = (0.0f32, 1.0f32);
            for _ in 0..10 {
                let m = 0.5 * (lo + hi);
                if ok(w.pos.lerp(target, m), &mut tests) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let x = w.pos.lerp(target, lo);
            if lo > 0.0 && cost(x) < before {
                ways[i].pos = x;
            }
        }
        tests
    }
}

/// The lattice spacing: `base`, coarsened until the estimated node count
/// is under `max_nodes`; an error when even that is over the memory budget.
fn choose_spacing(
    scene: &Scene,
    allowed: &[bool],
    base: f32,
    max_nodes: usize,
    limits: &BuildLimits,
) -> Result<f32, OctreeError> {
    let mut area = 0.0f64;
    let mut edge_length = 0.0f64;
    for t in (0..allowed.len()).filter(|&t| allowed[t]) {
        let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
        area += 0.5 * (b - a).cross(c - a).length();
        edge_length += (b - a).length() + (c - b).length() + (a - c).length();
    }
    let faces = allowed.len() as f64;
    let estimate = |d: f64| area / (d * d) + edge_length / (2.0 * d) + 3.0 * faces;
    let max_nodes = max_nodes.max(1024) as f64;
    let mut spacing = base;
    while estimate(f64::from(spacing)) > max_nodes
        && estimate(f64::from(spacing) * 1.25) < estimate(f64::from(spacing))
    {
        spacing *= 1.25;
    }
    // Positions, indices, memberships and about ten moves a node.
    let per_node = 4 * 4 + 12 * 12;
    let bytes = (estimate(f64::from(spacing)) as u64).saturating_mul(per_node);
    if bytes > limits.memory_budget {
        return Err(OctreeError::OverBudget {
            what: "surface graph".into(),
            estimate: bytes,
            limit: limits.memory_budget,
        });
    }
    Ok(spacing)
}

/// Nodes as they are gathered.
#[derive(Default)]
struct NodeSet {
    pos: Vec<Vec3>,
    seg: Vec<u32>,
    segs: Vec<[Vec3; 2]>,
    contact: Vec<u32>,
    contact_faces: Vec<[u32; 2]>,
    /// (node, face) pairs.
    membership: Vec<(u32, u32)>,
}

/// Nodes of each welded edge: (first, count) of its inner points.
type EdgeNodes = HashMap<(u32, u32), (u32, u32)>;

/// What the step and gap links need.
struct LinkInput<'a> {
    scene: &'a Scene,
    mesh: &'a SurfaceMesh,
    bvh: &'a TriangleBvh<'a>,
    allowed: &'a [bool],
    body: &'a Body,
    vnode: &'a [u32],
    edge_nodes: &'a EdgeNodes,
}

impl NodeSet {
    fn push(&mut self, p: Vec3, seg: u32, contact: u32) -> u32 {
        self.pos.push(p);
        self.seg.push(seg);
        self.contact.push(contact);
        (self.pos.len() - 1) as u32
    }

    /// A node per welded vertex of an allowed face (on every allowed face
    /// round it), and points along each welded edge (on every allowed face
    /// of it). Returns the vertex nodes and the edges' node ranges.
    fn add_vertices_and_edges(
        &mut self,
        scene: &Scene,
        mesh: &SurfaceMesh,
        allowed: &[bool],
        spacing: f32,
    ) -> (Vec<u32>, EdgeNodes) {
        let n_tri = allowed.len();
        let mut vpos = vec![Vec3::ZERO; mesh.vertex_count()];
        for t in 0..n_tri {
            let (c, p) = (mesh.corners(t), scene.triangle(t));
            for k in 0..3 {
                vpos[c[k] as usize] = p[k];
            }
        }
        let mut vnode = vec![NONE; mesh.vertex_count()];
        for t in (0..n_tri).filter(|&t| allowed[t]) {
            for v in mesh.corners(t) {
                if vnode[v as usize] == NONE {
                    vnode[v as usize] = self.push(vpos[v as usize], NONE, NONE);
                }
                self.membership.push((vnode[v as usize], t as u32));
            }
        }
        let mut edge_nodes = EdgeNodes::new();
        for t in (0..n_tri).filter(|&t| allowed[t]) {
            let c = mesh.corners(t);
            for k in 0..3 {
                let (va, vb) = (c[k], c[(k + 1) % 3]);
                let key = (va.min(vb), va.max(vb));
                if edge_nodes.contains_key(&key) {
                    continue;
                }
                let (a, b) = (vpos[key.0 as usize], vpos[key.1 as usize]);
                let n = ((a.distance(b) / spacing).ceil() as u32).max(1);
                let first = self.pos.len() as u32;
                let s = self.segs.len() as u32;
                self.segs.push([a, b]);
                let faces: Vec<u32> = std::iter::once(t as u32)
                    .chain(
                        mesh.across(t, k)
                            .iter()
                            .copied()
                            .filter(|&u| allowed[u as usize]),
                    )
                    .collect();
                for i in 1..n {
                    let node = self.push(a.lerp(b, i as f32 / n as f32), s, NONE);
                    for &f in &faces {
                        self.membership.push((node, f));
                    }
                }
                edge_nodes.insert(key, (first, n - 1));
            }
        }
        (vnode, edge_nodes)
    }

    /// A lattice inside each allowed face.
    fn add_lattices(&mut self, scene: &Scene, allowed: &[bool], normal: &[Vec3], spacing: f32) {
        let lattice: Vec<Vec<Vec3>> = (0..allowed.len())
            .into_par_iter()
            .map(|t| {
                if allowed[t] {
                    lattice_points(scene.triangle(t), normal[t], spacing)
                } else {
                    Vec::new()
                }
            })
            .collect();
        for (t, points) in lattice.into_iter().enumerate() {
            for p in points {
                let node = self.push(p, NONE, NONE);
                self.membership.push((node, t as u32));
            }
        }
    }

    /// Points along each contact between two allowed faces, on both.
    /// Returns the contacts used.
    fn add_contacts(&mut self, contacts: &[Contact], allowed: &[bool], spacing: f32) -> usize {
        let mut used = 0;
        for c in contacts {
            if !(allowed[c.a as usize] && allowed[c.b as usize]) {
                continue;
            }
            used += 1;
            let pieces: Vec<[Vec3; 2]> = match &c.shape {
                TriangleContact::Segment([p, q]) => vec![[p.as_vec3(), q.as_vec3()]],
                TriangleContact::Coplanar(poly) => (0..poly.len())
                    .map(|i| [poly[i].as_vec3(), poly[(i + 1) % poly.len()].as_vec3()])
                    .collect(),
            };
            let id = self.contact_faces.len() as u32;
            self.contact_faces.push([c.a, c.b]);
            for [p, q] in pieces {
                let s = self.segs.len() as u32;
                self.segs.push([p, q]);
                let n = ((p.distance(q) / spacing).ceil() as u32).max(1);
                for i in 0..=n {
                    let node = self.push(p.lerp(q, i as f32 / n as f32), s, id);
                    self.membership.push((node, c.a));
                    self.membership.push((node, c.b));
                }
            }
        }
        used
    }

    /// Step links (walkers) and gap links (crawlers) from the nodes of
    /// border edges (no allowed face across) to the nearest points of up to
    /// four allowed faces within reach that share no vertex with the edge's
    /// face. Returns the links, both directions.
    fn add_links(&mut self, input: &LinkInput) -> Vec<(u32, u32)> {
        let LinkInput {
            scene,
            mesh,
            bvh,
            allowed,
            body,
            vnode,
            edge_nodes,
        } = *input;
        let mut links = Vec::new();
        let shares_vertex = |t: usize, u: usize| {
            let (a, b) = (mesh.corners(t), mesh.corners(u));
            a.iter().any(|v| b.contains(v))
        };
        let reach = if body.crawl {
            Vec3::splat(body.reach)
        } else {
            Vec3::new(body.reach, body.max_step.max(body.reach), body.reach)
        };
        let mut seen: HashSet<(u32, u32)> = HashSet::new();
        for t in (0..allowed.len()).filter(|&t| allowed[t]) {
            let c = mesh.corners(t);
            for k in 0..3 {
                if mesh.across(t, k).iter().any(|&u| allowed[u as usize]) {
                    continue;
                }
                let (va, vb) = (c[k], c[(k + 1) % 3]);
                let key = (va.min(vb), va.max(vb));
                if !seen.insert(key) {
                    continue;
                }
                let (first, count) = edge_nodes[&key];
                let sources = [vnode[va as usize], vnode[vb as usize]]
                    .into_iter()
                    .chain(first..first + count);
                for s in sources {
                    let p = self.pos[s as usize];
                    let mut found: Vec<(f32, u32, Vec3)> = Vec::new();
                    bvh.any_in_box(p - reach, p + reach, |g| {
                        let g = g as usize;
                        if !allowed[g] || g == t || shares_vertex(t, g) {
                            return false;
                        }
                        let q = closest_on_triangle(
                            p.as_dvec3(),
                            scene.triangle(g).map(Vec3::as_dvec3),
                        )
                        .as_vec3();
                        let d = q - p;
                        let within = if body.crawl {
                            d.length() <= body.reach
                        } else {
                            d.y.abs() <= body.max_step && d.x.hypot(d.z) <= body.reach
                        };
                        if within {
                            found.push((d.length(), g as u32, q));
                        }
                        false
                    });
                    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    for &(_, g, q) in found.iter().take(4) {
                        let node = self.push(q, NONE, NONE);
                        self.membership.push((node, g));
                        links.push((s, node));
                        links.push((node, s));
                    }
                }
            }
        }
        links
    }
}

/// Moves within each face between its nodes within `radius` (every pair
/// on faces of at most 16 nodes), as (from, to, face).
fn face_arcs(pos: &[Vec3], face_nodes: &Rows, radius: f32) -> Vec<(u32, u32, u32)> {
    let faces = face_nodes.start.len() - 1;
    let per_face: Vec<Vec<(u32, u32, u32)>> = (0..faces)
        .into_par_iter()
        .map(|f| {
            let nodes = face_nodes.get(f);
            let mut out = Vec::new();
            if nodes.len() <= 16 {
                for &a in nodes {
                    for &b in nodes {
                        if a != b {
                            out.push((a, b, f as u32));
                        }
                    }
                }
                return out;
            }
            let cell = |p: Vec3| (p / radius).floor().as_i64vec3();
            let mut grid: HashMap<I64Vec3, Vec<u32>> = HashMap::new();
            for &a in nodes {
                grid.entry(cell(pos[a as usize])).or_default().push(a);
            }
            for &a in nodes {
                let pa = pos[a as usize];
                let c = cell(pa);
                for dz in -1..=1 {
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            let Some(list) = grid.get(&(c + I64Vec3::new(dx, dy, dz))) else {
                                continue;
                            };
                            for &b in list {
                                if b != a && pa.distance(pos[b as usize]) <= radius {
                                    out.push((a, b, f as u32));
                                }
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    per_face.into_iter().flatten().collect()
}

/// Lattice points of the global grid (spacing `d`) over the two axes
/// farthest from normal `n`, lifted onto triangle `t`, at least `d / 4`
/// inside its edges.
fn lattice_points(t: [Vec3; 3], n: Vec3, d: f32) -> Vec<Vec3> {
    let axis = n.abs().max_position();
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let lo = t[0].min(t[1]).min(t[2]);
    let hi = t[0].max(t[1]).max(t[2]);
    let margin = 0.25 * d;
    let mut out = Vec::new();
    let (i0, i1) = ((lo[i] / d).ceil() as i64, (hi[i] / d).floor() as i64);
    let (j0, j1) = ((lo[j] / d).ceil() as i64, (hi[j] / d).floor() as i64);
    if i1 < i0 || j1 < j0 {
        return out;
    }
    for gi in i0..=i1 {
        for gj in j0..=j1 {
            let mut p = Vec3::ZERO;
            p[i] = gi as f32 * d;
            p[j] = gj as f32 * d;
            // On the plane: n . (p - t0) = 0, solved for the axis.
            let rest = n[i] * (p[i] - t[0][i]) + n[j] * (p[j] - t[0][j]);
            p[axis] = t[0][axis] - rest / n[axis];
            let inside = (0..3).all(|k| {
                let e = t[(k + 1) % 3] - t[k];
                let len = e.length();
                len > 0.0 && n.dot(e.cross(p - t[k])) / len >= margin
            });
            if inside {
                out.push(p);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_matches_dense_sampling() {
        let t = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.5, 1.5, 0.3),
        ];
        let mut state = 7u64;
        let mut r = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
        };
        for _ in 0..200 {
            let p = DVec3::new(r(), r(), r());
            let c = closest_on_triangle(p, t);
            let mut best = f64::INFINITY;
            for u in 0..=200 {
                for v in 0..=(200 - u) {
                    let (u, v) = (f64::from(u) / 200.0, f64::from(v) / 200.0);
                    let q = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                    best = best.min(q.distance(p));
                }
            }
            assert!(c.distance(p) <= best + 1e-9, "{p}");
            assert!(c.distance(p) >= best - 0.02, "{p}");
        }
    }

    #[test]
    fn the_shortest_point_via_a_segment_matches_dense_sampling() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            ((seed >> 33) as f32 / (1u64 << 31) as f32) * 4.0 - 2.0
        };
        for _ in 0..500 {
            let mut v = || Vec3::new(next(), next(), next());
            let (p, q, a, b) = (v(), v(), v(), v());
            let cost = |t: f32| {
                let x = p.lerp(q, t);
                a.distance(x) + x.distance(b)
            };
            let best = (0..=20_000)
                .map(|i| cost(i as f32 / 20_000.0))
                .fold(f32::INFINITY, f32::min);
            let t = shortest_via_segment(p, q, a, b);
            assert!((0.0..=1.0).contains(&t));
            assert!(cost(t) <= best + 1e-4, "{} vs {best}", cost(t));
        }
        // Both points on the line, and a zero-length segment.
        let (p, q) = (Vec3::ZERO, Vec3::X);
        let t = shortest_via_segment(p, q, Vec3::new(0.25, 0.0, 0.0), Vec3::new(0.75, 0.0, 0.0));
        assert!((0.25..=0.75).contains(&t));
        assert_eq!(shortest_via_segment(p, p, Vec3::Y, Vec3::Z), 0.0);
    }

    #[test]
    fn touching_is_no_crossing() {
        let t = [DVec3::ZERO, DVec3::X * 2.0, DVec3::Z * 2.0];
        let e = 1e-6;
        assert!(segment_crosses(
            DVec3::new(0.5, 1.0, 0.5),
            DVec3::new(0.5, -1.0, 0.5),
            t,
            e,
            e
        ));
        // Through a corner: inside when grown, outside when shrunk.
        assert!(segment_crosses(
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, -1.0, 0.0),
            t,
            e,
            e
        ));
        assert!(!segment_crosses(
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, -1.0, 0.0),
            t,
            e,
            -e
        ));
        // An end on the plane and the other in front (the normal is -y),
        // or beside the triangle: no crossing.
        assert!(!segment_crosses(
            DVec3::new(0.5, 0.0, 0.5),
            DVec3::new(0.5, -1.0, 0.5),
            t,
            e,
            e
        ));
        // From on the plane (within eps) to behind it, either way: into
        // the solid the triangle bounds.
        for start in [0.0, 0.5 * e, -0.5 * e] {
            let on = DVec3::new(0.5, start, 0.5);
            let behind = DVec3::new(0.5, 1.0, 0.5);
            assert!(segment_crosses(on, behind, t, e, e), "{start}");
            assert!(segment_crosses(behind, on, t, e, e), "{start}");
        }
        assert!(!segment_crosses(
            DVec3::new(3.0, 1.0, 3.0),
            DVec3::new(3.0, -1.0, 3.0),
            t,
            e,
            e
        ));
        // In the plane.
        assert!(!segment_crosses(
            DVec3::new(-1.0, 0.0, 0.5),
            DVec3::new(3.0, 0.0, 0.5),
            t,
            e,
            e
        ));
    }

    #[test]
    fn lattice_points_lie_inside_on_the_plane() {
        let t = [
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(4.0, 2.0, 0.0),
            Vec3::new(0.0, 1.5, 3.0),
        ];
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        let points = lattice_points(t, n, 0.25);
        // Area 6.2 m^2 (roughly), a point per 1/16 m^2, less the margin.
        assert!(points.len() > 40, "{}", points.len());
        for p in points {
            assert!(n.dot(p - t[0]).abs() < 1e-5);
            let c = closest_on_triangle(p.as_dvec3(), t.map(Vec3::as_dvec3));
            assert!(c.distance(p.as_dvec3()) < 1e-5);
        }
    }
}
