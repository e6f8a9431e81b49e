//! Flight planning for flying characters over the free leaves of a
//! configuration-space octree.
//!
//! The occupancy octree is built with every cell grown by the character's
//! half extents, so a cell is gray exactly when the character's box, centred
//! anywhere in it, could meet a triangle; every empty leaf is then free for
//! the character's centre. The paper's 2/3 rule sets the resolution and
//! `refine` levels below it keep narrow passages open (empty space stays
//! coarse). The search moves the centre from leaf to face-adjacent leaf;
//! each step goes from the point where the path entered a leaf to the point
//! of the shared face nearest to it, so every segment lies inside one free
//! (convex) leaf and costs its Euclidean length. The any-angle mode
//! (Theta*) replaces a parent by its own parent whenever the straight
//! segment between them crosses only free leaves.
//!
//! The free leaves' connected components (face adjacency) are labelled
//! with the model: a query whose ends lie in different components is
//! answered before any search. An end in a sealed pocket (a component that
//! does not reach the root cube's boundary, such as the inside of a closed
//! mesh) or inside geometry moves, within the snap distance, into the other
//! end's component; beyond it the end is blocked with the reason `sealed`.

use std::time::Instant;

use glam::{DVec3, Vec3};
use octree_core::octree::{Adjacency, FreeComponents};
use octree_core::{Aabb, BuildLimits, Leaf, LinearOctree, MortonKey, OctreeError, Scene};

use crate::character::Character;
use crate::outcome::{Reason, Status};
use crate::search::{self, BinaryOpen, HashTable, Limits, Settled, Space, Step, Table};

/// Search options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightOptions {
    /// Any-angle paths (Theta*) instead of leaf-to-leaf A*.
    pub any_angle: bool,
    /// Expanded nodes after which the search gives up.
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
            node_budget: 1_000_000,
            snap: None,
            partial: true,
            adjacency: Adjacency::Face,
        }
    }
}

/// A planned flight.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightPath {
    /// What happened.
    pub status: Status,
    /// Why the start or goal is blocked, for those statuses.
    pub reason: Option<Reason>,
    /// Waypoints of the character's centre, local frame, from the (snapped)
    /// start; empty when there is no path.
    pub waypoints: Vec<Vec3>,
    /// Length of the path in metres, `None` when there is no path.
    pub length: Option<f64>,
    /// How far the start was moved into free space.
    pub start_snap: f32,
    /// How far the goal was moved into free space.
    pub goal_snap: f32,
    /// Nodes expanded.
    pub expanded: usize,
    /// Line-of-sight tests run.
    pub los_tests: usize,
    /// Planning time in milliseconds.
    pub plan_ms: f64,
}

/// A character's flight model: its configuration-space octree.
#[derive(Clone, Debug)]
pub struct FlightModel {
    tree: LinearOctree,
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
    /// A start or goal coordinate is not finite.
    #[error("{what} {value:?} is not a finite point")]
    NotFinite {
        /// `start` or `goal`.
        what: &'static str,
        /// The value.
        value: [f32; 3],
    },
}

/// A character's box must be finite and positive on every axis.
///
/// # Errors
/// [`FlightError::Octree`] with the character's name and size.
pub fn check_character_size(character: &Character) -> Result<(), FlightError> {
    let s = character.size;
    if s.is_finite() && s.min_element() > 0.0 {
        return Ok(());
    }
    Err(OctreeError::InvalidParameter {
        name: format!("size of character {:?}", character.name),
        message: format!("must be finite and positive on every axis, not {s}"),
    }
    .into())
}

/// How far inside a leaf, as a share of its size, a point is placed so that
/// it locates there: the first that does in `f32`.
const INSETS: [f64; 4] = [1e-6, 1e-4, 1e-2, 0.25];

/// Which free leaves a snap may end in.
#[derive(Clone, Copy)]
enum Want {
    Any,
    Component(u32),
    /// A component that reaches the root cube's boundary.
    Open,
}

/// How the two ends of a query relate, after [`FlightModel::join_ends`].
enum Ends {
    /// In one component (or not known to be apart): search.
    Joined,
    /// This end is sealed off from the other (`start_blocked` or
    /// `goal_blocked` with the reason `sealed`).
    Blocked(Status),
    /// In different components that both reach the outside: no path; the
    /// start's component is given.
    Apart(u32),
}

/// Levels below the 2/3 rule that the configuration-space octree refines to
/// near geometry by default.
pub const DEFAULT_REFINE: u8 = 2;

impl FlightModel {
    /// Builds the configuration-space octree of `scene` for `character`:
    /// the paper's rule on its largest edge, `refine` levels finer near
    /// geometry.
    ///
    /// # Errors
    /// Bad sizes (see [`Resolution::root_and_depth`]).
    pub fn build(scene: &Scene, character: &Character, refine: u8) -> Result<Self, FlightError> {
        Self::build_limited(scene, character, refine, &BuildLimits::default())
    }

    /// [`FlightModel::build`] under `limits` (memory budget, cancel flag).
    ///
    /// # Errors
    /// Bad sizes, or a build over the budget or cancelled.
    pub fn build_limited(
        scene: &Scene,
        character: &Character,
        refine: u8,
        limits: &BuildLimits,
    ) -> Result<Self, FlightError> {
        check_character_size(character)?;
        let params = crate::build::BuildRequest::flight_params(character.size, refine);
        let tree = LinearOctree::build_occupancy_limited(scene, &params, limits)?;
        limits.check_cancel()?;
        Ok(Self::from_tree(
            tree,
            character.half_extents(),
            character.largest_edge(),
        ))
    }

    /// A model over a configuration-space octree built elsewhere (its gray
    /// leaves already grown by the character), such as the blocked voxels
    /// of a voxel map for a point character. Labels its components.
    #[must_use]
    pub fn from_tree(tree: LinearOctree, half_extents: Vec3, largest_edge: f32) -> Self {
        let clock = Instant::now();
        let components = tree.free_components();
        let components_ms = clock.elapsed().as_secs_f64() * 1e3;
        Self {
            tree,
            components,
            components_ms,
            half: half_extents,
            largest_edge,
        }
    }

    /// A model over an octree and its components, both read back (a saved
    /// octree).
    #[must_use]
    pub fn from_parts(
        tree: LinearOctree,
        components: FreeComponents,
        half_extents: Vec3,
        largest_edge: f32,
    ) -> Self {
        Self {
            tree,
            components,
            components_ms: 0.0,
            half: half_extents,
            largest_edge,
        }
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

    /// Whether the straight segment stays in the closure of the free
    /// leaves: it may touch a blocked leaf at a point, or run along one of
    /// its faces or edges where the leaf across is free, but never enter
    /// its interior.
    #[must_use]
    pub fn line_of_sight(&self, a: Vec3, b: Vec3) -> bool {
        let (ad, bd) = (a.as_dvec3(), b.as_dvec3());
        let root = self.tree.root();
        let finest = root.cell_size(self.tree.depth());
        // Stretches shorter than this (a length, not a parameter: a long
        // segment's 1e-9 of its length can clip a corner) only touch.
        let tol = finest * 1e-9;
        let length = ad.distance(bd);
        self.tree.walk_segment(a, b, |c| {
            if c.leaf.is_empty() || (c.t_exit - c.t_enter) * length <= tol {
                return true;
            }
            // A stretch inside a blocked leaf's closed cube: allowed only
            // when it lies on the cube's boundary (its midpoint does, so by
            // convexity all of it does) and the leaves just outside, along
            // the same stretch, are free.
            let (p, q) = (ad.lerp(bd, c.t_enter), ad.lerp(bd, c.t_exit));
            let m = 0.5 * (p + q);
            let (lo, hi) = self.bounds(c.leaf.key);
            let mut out = DVec3::ZERO;
            for i in 0..3 {
                if (m[i] - lo[i]).abs() <= tol {
                    out[i] = -1.0;
                } else if (hi[i] - m[i]).abs() <= tol {
                    out[i] = 1.0;
                }
            }
            if out == DVec3::ZERO {
                return false;
            }
            let nudge = out * (finest * 1e-3);
            let stretch = p.distance(q);
            let (p, q) = ((p + nudge).as_vec3(), (q + nudge).as_vec3());
            root.contains(p)
                && root.contains(q)
                && self.tree.walk_segment(p, q, |d| {
                    d.leaf.is_empty() || (d.t_exit - d.t_enter) * stretch <= tol
                })
        })
    }

    /// The free point nearest `p` within `snap` metres, with its leaf,
    /// among the free leaves `want` accepts.
    fn snap(&self, p: Vec3, snap: f32, want: Want) -> Option<(Vec3, Leaf, f32)> {
        let mut lookup = self.components.lookup(&self.tree);
        let mut wanted = |leaf: &Leaf| {
            leaf.is_empty()
                && match want {
                    Want::Any => true,
                    Want::Component(c) => lookup.of(leaf.key) == Some(c),
                    Want::Open => lookup
                        .of(leaf.key)
                        .is_some_and(|c| self.components.is_open(c)),
                }
        };
        let leaf = self.tree.locate(p);
        if wanted(&leaf) {
            return Some((p, leaf, 0.0));
        }
        let query = Aabb::from_corners(p - snap, p + snap);
        let mut best: Option<(Vec3, Leaf, f32)> = None;
        for candidate in self.tree.leaves_in_box(&query) {
            if !wanted(&candidate) {
                continue;
            }
            let Some(q) = self.point_in(p, candidate.key) else {
                continue;
            };
            let d = q.distance(p);
            if d <= snap && best.is_none_or(|b| d < b.2) {
                best = Some((q, candidate, d));
            }
        }
        best
    }

    /// The free point of component `c` nearest `p`, with its leaf.
    fn nearest_in(&self, c: u32, p: Vec3) -> Option<(Vec3, Leaf)> {
        let (lo, hi, _) = self.components.nearest_box(&self.tree, c, p)?;
        let q = p.as_dvec3().clamp(lo, hi).as_vec3();
        // The box's cells are free; the leaf holding a point a hair inside
        // is one of them, and then the point nearest `p` in that leaf.
        let mid = ((lo + hi) * 0.5).as_vec3();
        let leaf = INSETS
            .into_iter()
            .map(|f| {
                let inset = (hi - lo) * f;
                self.tree
                    .locate(p.as_dvec3().clamp(lo + inset, hi - inset).as_vec3())
            })
            .find(Leaf::is_empty)
            .unwrap_or_else(|| self.tree.locate(mid));
        let point = self.point_in(q, leaf.key)?;
        Some((point, leaf))
    }

    /// The point of leaf `key` nearest `p`, a hair inside it so that it
    /// locates there in `f32` (far from the origin a millionth of a small
    /// leaf is below the precision, so the hair grows until it does).
    fn point_in(&self, p: Vec3, key: MortonKey) -> Option<Vec3> {
        let (lo, hi) = self.bounds(key);
        INSETS.into_iter().find_map(|f| {
            let inset = (hi - lo) * f;
            let q = p.as_dvec3().clamp(lo + inset, hi - inset).as_vec3();
            (self.tree.locate(q).key == key).then_some(q)
        })
    }

    /// Plans a flight from `start` to `goal` (local frame).
    ///
    /// # Errors
    /// [`FlightError::NotFinite`] for a non-finite start or goal.
    pub fn plan(
        &self,
        start: Vec3,
        goal: Vec3,
        options: &FlightOptions,
    ) -> Result<FlightPath, FlightError> {
        for (what, p) in [("start", start), ("goal", goal)] {
            if !p.is_finite() {
                return Err(FlightError::NotFinite {
                    what,
                    value: p.to_array(),
                });
            }
        }
        let clock = Instant::now();
        let mut path = FlightPath {
            status: Status::Unreachable,
            reason: None,
            waypoints: Vec::new(),
            length: None,
            start_snap: 0.0,
            goal_snap: 0.0,
            expanded: 0,
            los_tests: 0,
            plan_ms: 0.0,
        };
        let snap = options.snap.unwrap_or(self.largest_edge).max(0.0);
        let root = self.tree.root();
        let ends =
            [(start, Status::StartBlocked), (goal, Status::GoalBlocked)].map(|(p, status)| {
                if !root.contains(p) {
                    return Err((status, Reason::OutsideScene));
                }
                // Out of geometry, free space that reaches the outside
                // comes first: the nearest free point may be the inside
                // of a closed mesh (under a terrain's surface).
                let open = if options.adjacency == Adjacency::Face {
                    self.snap(p, snap, Want::Open)
                } else {
                    None
                };
                open.or_else(|| self.snap(p, snap, Want::Any))
                    .ok_or((status, Reason::InsideGeometry))
            });
        let finish = |mut path: FlightPath| {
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

    /// Brings free ends `s` and `g` (snapped from `start` and `goal`) into
    /// one component when they lie in two: an end inside geometry or in a
    /// sealed pocket moves, within `snap` of where it was asked, to the
    /// nearest free point of the other end's component when that one
    /// reaches the outside (the goal first).
    fn join_ends(
        &self,
        start: Vec3,
        goal: Vec3,
        snap: f32,
        s: &mut (Vec3, Leaf, f32),
        g: &mut (Vec3, Leaf, f32),
    ) -> Ends {
        let mut lookup = self.components.lookup(&self.tree);
        let (Some(cs), Some(cg)) = (lookup.of(s.1.key), lookup.of(g.1.key)) else {
            return Ends::Joined;
        };
        if cs == cg {
            return Ends::Joined;
        }
        // An end moves only out of a sealed pocket or out of geometry, and
        // only into a component that reaches the outside: never into a
        // pocket (the inside of a closed mesh is no place to fly to).
        let sealed = |c| !self.components.is_open(c);
        if (g.2 > 0.0 || sealed(cg))
            && !sealed(cs)
            && let Some(moved) = self.snap(goal, snap, Want::Component(cs))
        {
            *g = moved;
            return Ends::Joined;
        }
        if (s.2 > 0.0 || sealed(cs))
            && !sealed(cg)
            && let Some(moved) = self.snap(start, snap, Want::Component(cg))
        {
            *s = moved;
            return Ends::Joined;
        }
        if sealed(cs) {
            Ends::Blocked(Status::StartBlocked)
        } else if sealed(cg) {
            Ends::Blocked(Status::GoalBlocked)
        } else {
            Ends::Apart(cs)
        }
    }

    /// Greedy shortcuts: from each kept point, jump to the farthest later
    /// point in sight.
    fn shortcut(&self, points: Vec<DVec3>, los_tests: &mut usize) -> Vec<DVec3> {
        if points.len() <= 2 {
            return points;
        }
        let mut out = vec![points[0]];
        let mut i = 0;
        while i + 1 < points.len() {
            let mut j = points.len() - 1;
            while j > i + 1 {
                *los_tests += 1;
                if self.line_of_sight(points[i].as_vec3(), points[j].as_vec3()) {
                    break;
                }
                j -= 1;
            }
            out.push(points[j]);
            i = j;
        }
        out
    }

    /// Local improvement of the waypoints, each accepted move tested:
    /// for `a, b, c`, `b` first slides towards `c` as far as `a` still sees
    /// it (and towards `a` as far as `c` does; the leg it slid along is
    /// tested again, as the f32 waypoint may round off it); then a pattern search moves `b` along the axes
    /// (obstacles in configuration space are unions of axis-aligned cubes,
    /// so a taut path bends round axis-aligned edges, and `b` must be able
    /// to slide along them), with steps halving down to a fraction of the
    /// finest leaf, keeping a move only when both legs stay in sight and
    /// the path gets shorter.
    fn tighten(&self, points: &mut [DVec3], los_tests: &mut usize) {
        const PASSES: usize = 3;
        const HALVINGS: usize = 10;
        const STEPS: usize = 48;
        let finest = self.tree.root().cell_size(self.tree.depth());
        let legs = |a: DVec3, b: DVec3, c: DVec3| a.distance(b) + b.distance(c);
        for _ in 0..PASSES {
            let mut moved = false;
            for i in 1..points.len().saturating_sub(1) {
                for (from, to) in [(i - 1, i + 1), (i + 1, i - 1)] {
                    let (a, b, c) = (points[from], points[i], points[to]);
                    let (mut lo, mut hi) = (0.0, 1.0);
                    for _ in 0..HALVINGS {
                        let t = 0.5 * (lo + hi);
                        *los_tests += 1;
                        if self.line_of_sight(a.as_vec3(), b.lerp(c, t).as_vec3()) {
                            lo = t;
                        } else {
                            hi = t;
                        }
                    }
                    // The waypoint is stored in f32: rounded, it may leave
                    // the leg it slid along, so that leg is tested too.
                    let q = b.lerp(c, lo).as_vec3().as_dvec3();
                    if lo > 0.0 && legs(a, q, c) < legs(a, b, c) && {
                        *los_tests += 1;
                        self.line_of_sight(q.as_vec3(), c.as_vec3())
                    } {
                        points[i] = q;
                        moved = true;
                    }
                }
                let (a, c) = (points[i - 1], points[i + 1]);
                let mut step = 0.25 * a.distance(points[i]).min(points[i].distance(c));
                let mut tries = 0;
                while step > finest * 1e-3 && tries < STEPS {
                    let b = points[i];
                    let better = [
                        DVec3::X,
                        DVec3::NEG_X,
                        DVec3::Y,
                        DVec3::NEG_Y,
                        DVec3::Z,
                        DVec3::NEG_Z,
                    ]
                    .into_iter()
                    .map(|d| (b + d * step).as_vec3().as_dvec3())
                    .filter(|&q| legs(a, q, c) < legs(a, b, c) - 1e-12)
                    .find(|&q| {
                        tries += 1;
                        *los_tests += 2;
                        self.tree.root().contains(q.as_vec3())
                            && self.line_of_sight(a.as_vec3(), q.as_vec3())
                            && self.line_of_sight(q.as_vec3(), c.as_vec3())
                    });
                    match better {
                        Some(q) => {
                            points[i] = q;
                            moved = true;
                        }
                        None => step *= 0.5,
                    }
                }
            }
            if !moved {
                break;
            }
        }
    }

    /// The search from `start` in `start_leaf` to `goal` in `goal_leaf`,
    /// the path shortened; fills `path`'s status, waypoints, length and
    /// counts.
    fn search(
        &self,
        start: Vec3,
        start_leaf: Leaf,
        goal: Vec3,
        goal_leaf: Leaf,
        options: &FlightOptions,
        path: &mut FlightPath,
    ) {
        let goal_d = goal.as_dvec3();
        let mut leaves = Leaves {
            model: self,
            options,
            goal: goal_d,
            goal_key: goal_leaf.key.raw(),
            los_tests: 0,
        };
        let mut table = HashTable::default();
        let mut open = BinaryOpen::default();
        let limits = Limits {
            budget: options.node_budget,
            partial: options.partial,
        };
        let outcome = search::run::<_, _, _, Settled<u64>>(
            &mut leaves,
            &mut table,
            &mut open,
            (start_leaf.key.raw(), start.as_dvec3()),
            &limits,
        );
        path.expanded = outcome.expanded;
        path.los_tests = leaves.los_tests;
        path.status = outcome.status;
        let Some(end) = outcome.end else {
            return;
        };
        let chain = search::walk_back(&mut table, end);
        // The goal, or the entry point of the leaf nearest it.
        let end_point = if outcome.status == Status::Found {
            goal_d
        } else {
            table.record(end).label
        };
        // Walk back; the last leg goes from the end leaf's entry point to
        // the end point (inside one free leaf), or straight from its
        // parent when that is in sight.
        let (&(_, entry), before) = chain
            .split_last()
            .unwrap_or_else(|| unreachable!("a walk back holds its end"));
        let from_parent = options.any_angle
            && before.last().is_some_and(|&(_, p)| {
                path.los_tests += 1;
                self.line_of_sight(p.as_vec3(), end_point.as_vec3())
            });
        let mut points = vec![end_point];
        if !from_parent && entry != end_point {
            points.push(entry);
        }
        points.extend(before.iter().rev().map(|&(_, p)| p));
        points.reverse();
        points.dedup();
        if options.any_angle {
            points = self.shortcut(points, &mut path.los_tests);
            self.tighten(&mut points, &mut path.los_tests);
            points = self.shortcut(points, &mut path.los_tests);
        }
        let length = points.windows(2).map(|w| w[0].distance(w[1])).sum();
        path.length = Some(length);
        path.waypoints = points.into_iter().map(DVec3::as_vec3).collect();
    }
}

/// The free leaves of a flight model as a search space: a node is a leaf
/// (its raw Morton key), its label the point where the path enters it.
/// Each step goes from that point to the point of the shared face (edge,
/// corner) nearest it, so it stays inside one free leaf.
struct Leaves<'a> {
    model: &'a FlightModel,
    options: &'a FlightOptions,
    goal: DVec3,
    goal_key: u64,
    los_tests: usize,
}

impl Space for Leaves<'_> {
    type Node = u64;
    type Label = DVec3;
    type Cost = f64;

    fn heuristic(&self, _: u64, point: &DVec3) -> f64 {
        point.distance(self.goal)
    }

    fn is_goal(&self, key: u64) -> bool {
        key == self.goal_key
    }

    fn successors(&mut self, key: u64, point: &DVec3, out: &mut Vec<Step<u64, DVec3, f64>>) {
        out.clear();
        let Some(here) = MortonKey::from_raw(key) else {
            return;
        };
        let (lo_a, hi_a) = self.model.bounds(here);
        for next in self.model.tree.all_neighbors(here, self.options.adjacency) {
            if !next.is_empty() {
                continue;
            }
            let (lo_b, hi_b) = self.model.bounds(next.key);
            let cross = point.clamp(lo_a.max(lo_b), hi_a.min(hi_b));
            out.push(Step {
                to: next.key.raw(),
                label: cross,
                cost: point.distance(cross),
            });
        }
    }

    fn any_angle(&self) -> bool {
        self.options.any_angle
    }

    fn straight(&mut self, (_, from): (u64, &DVec3), (_, to): (u64, &DVec3)) -> Option<f64> {
        self.los_tests += 1;
        self.model
            .line_of_sight(from.as_vec3(), to.as_vec3())
            .then(|| from.distance(*to))
    }
}
