//! Queries on a [`LinearOctree`]: neighbours of any size across levels,
//! the ordered leaves a segment passes through, leaves overlapping a box,
//! and the first triangle a ray hits.

use glam::{DVec3, U64Vec3, Vec3};

use std::ops::Range;

use super::graph::{FreeGraph, GraphCursor};
use super::leaves::coarsest_in_gap;
use super::{Leaf, LinearOctree, PayloadKind};
use crate::geometry::Aabb;
use crate::morton::{MAX_LEVEL, MortonKey, encode};
use crate::predicates::ray_triangle;
use crate::scene::Scene;

/// Deepest-level integer range `[lo, hi)` of a cell on each axis.
fn deep_range(key: MortonKey) -> (U64Vec3, U64Vec3) {
    let shift = u32::from(MAX_LEVEL - key.level());
    let lo = key.cell().as_u64vec3() << shift;
    (lo, lo + U64Vec3::splat(1 << shift))
}

/// Whether `sub`, a cell inside the neighbour of `cell` in direction
/// `delta`, touches `cell`: on every axis where `delta` is non-zero it
/// starts (or ends) at `cell`'s boundary; on the others the two overlap.
fn touches(cell: (U64Vec3, U64Vec3), sub: (U64Vec3, U64Vec3), delta: [i8; 3]) -> bool {
    (0..3).all(|a| match delta[a] {
        1 => sub.0[a] == cell.1[a],
        -1 => sub.1[a] == cell.0[a],
        _ => sub.0[a] < cell.1[a] && sub.1[a] > cell.0[a],
    })
}

/// Which neighbours [`LinearOctree::all_neighbors`] returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Adjacency {
    /// Across the 6 faces.
    Face,
    /// Across faces and the 12 edges.
    FaceEdge,
    /// Across faces, edges and the 8 corners.
    All,
}

/// A leaf a segment passes through, with the segment parameters (0 at the
/// start, 1 at the end) where it enters and leaves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The leaf.
    pub leaf: Leaf,
    /// Parameter where the segment enters the leaf.
    pub t_enter: f64,
    /// Parameter where it leaves (or ends).
    pub t_exit: f64,
}

/// A ray's first hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Triangle index in the scene.
    pub triangle: u32,
    /// Distance along the ray, in units of the direction's length.
    pub t: f64,
}

/// The slab interval `[enter, exit]` of the segment `a + t d` in a box.
fn slab(a: DVec3, d: DVec3, min: DVec3, max: DVec3) -> (f64, f64) {
    let mut enter = f64::NEG_INFINITY;
    let mut exit = f64::INFINITY;
    for i in 0..3 {
        if d[i] == 0.0 {
            if a[i] < min[i] || a[i] > max[i] {
                return (1.0, 0.0);
            }
        } else {
            let t0 = (min[i] - a[i]) / d[i];
            let t1 = (max[i] - a[i]) / d[i];
            enter = enter.max(t0.min(t1));
            exit = exit.min(t0.max(t1));
        }
    }
    (enter, exit)
}

/// How a segment walk finds the leaf holding each deepest-level cell it
/// steps into.
struct Locator<'a> {
    /// The free-leaf graph's cursor, tried first when there is a graph.
    graph: Option<GraphCursor<'a>>,
    /// The empty gap of the curve the last empty leaf came from: a walk
    /// through open space often stays in one, and needs no search there.
    gap: Range<u64>,
    /// Where the last look-up landed: the next cell is a neighbour,
    /// usually in the same block or a few keys away.
    hint: usize,
}

impl Default for Locator<'_> {
    fn default() -> Self {
        Self {
            graph: None,
            gap: 0..0,
            hint: usize::MAX,
        }
    }
}

impl Locator<'_> {
    fn leaf_at(&mut self, tree: &LinearOctree, cell: U64Vec3) -> Leaf {
        if let Some(leaf) = self.graph.as_mut().and_then(|g| g.step(cell)) {
            return leaf;
        }
        let position = encode(cell.as_uvec3());
        let leaf = if self.gap.contains(&position) {
            Leaf {
                key: coarsest_in_gap(position, &self.gap),
                gray: None,
            }
        } else {
            let (leaf, gap) = tree.leaf_and_gap_near(position, &mut self.hint);
            self.gap = gap;
            leaf
        };
        if let Some(g) = &mut self.graph {
            g.moved_to(leaf);
        }
        leaf
    }
}

impl LinearOctree {
    /// Leaves inside `cell` (or the leaf holding it) that satisfy `keep`,
    /// descending only into sub-cells that `keep` accepts. `hint` is where
    /// the last look-up landed (see [`LinearOctree::leaf_and_gap_near`]),
    /// and is updated.
    fn descend(
        &self,
        cell: MortonKey,
        keep: &impl Fn(MortonKey) -> bool,
        free_only: bool,
        out: &mut Vec<Leaf>,
        hint: &mut usize,
    ) {
        if !keep(cell) || (free_only && self.gray.all_gray(cell, hint)) {
            return;
        }
        let leaf = self.leaf_and_gap_near(cell.curve_start(), hint).0;
        if leaf.key.contains(cell) {
            if !free_only || leaf.is_empty() {
                out.push(leaf);
            }
            return;
        }
        for octant in 0..8 {
            if let Some(child) = cell.child(octant) {
                self.descend(child, keep, free_only, out, hint);
            }
        }
    }

    /// The leaves that touch cell `key` across the face, edge or corner
    /// `delta` points to (components in `-1..=1`, not all zero): the leaves
    /// overlapping the same-size neighbour cell that share that feature with
    /// `key`, whatever their size. Empty outside the root cube.
    #[must_use]
    pub fn neighbors(&self, key: MortonKey, delta: [i8; 3]) -> Vec<Leaf> {
        let mut out = Vec::new();
        let mut hint = usize::MAX;
        self.neighbors_into(key, deep_range(key), delta, false, &mut out, &mut hint);
        out
    }

    /// [`LinearOctree::neighbors`] appended to `out`, with `key`'s corners
    /// at the deepest level (`cell`) and a look-up hint.
    fn neighbors_into(
        &self,
        key: MortonKey,
        cell: (U64Vec3, U64Vec3),
        delta: [i8; 3],
        free_only: bool,
        out: &mut Vec<Leaf>,
        hint: &mut usize,
    ) {
        // The same-size neighbour touches `key`, so the descent starts there.
        if let Some(next) = key.neighbor(delta) {
            let keep = |c| touches(cell, deep_range(c), delta);
            self.descend(next, &keep, free_only, out, hint);
        }
    }

    /// The distinct leaves adjacent to `key` by `adjacency`, in Morton order.
    #[must_use]
    pub fn all_neighbors(&self, key: MortonKey, adjacency: Adjacency) -> Vec<Leaf> {
        let mut out = Vec::new();
        self.all_neighbors_into(key, adjacency, &mut out);
        out
    }

    /// [`LinearOctree::all_neighbors`] into `out` (cleared first), which a
    /// search reuses from leaf to leaf.
    pub fn all_neighbors_into(&self, key: MortonKey, adjacency: Adjacency, out: &mut Vec<Leaf>) {
        self.neighbors_by(key, adjacency, false, out);
    }

    /// The empty leaves of [`LinearOctree::all_neighbors_into`] (a flight
    /// search's moves): cells that one 4x4x4 block's mask shows gray all
    /// through are skipped without visiting their leaves.
    pub fn free_neighbors_into(&self, key: MortonKey, adjacency: Adjacency, out: &mut Vec<Leaf>) {
        self.neighbors_by(key, adjacency, true, out);
    }

    /// The empty leaves across `key`'s three faces on the positive side
    /// (`+x`, `+y`, `+z`), appended to `out`: each face-adjacent pair of
    /// leaves is found once, from the leaf on the negative side.
    pub(crate) fn free_neighbors_ahead(&self, key: MortonKey, out: &mut Vec<Leaf>) {
        let cell = deep_range(key);
        let mut hint = usize::MAX;
        for d in [[1, 0, 0], [0, 1, 0], [0, 0, 1]] {
            self.neighbors_into(key, cell, d, true, out, &mut hint);
        }
    }

    fn neighbors_by(
        &self,
        key: MortonKey,
        adjacency: Adjacency,
        free_only: bool,
        out: &mut Vec<Leaf>,
    ) {
        out.clear();
        let cell = deep_range(key);
        // The neighbours lie near each other on the curve, mostly.
        let mut hint = usize::MAX;
        for d in crate::morton::neighbor_offsets().filter(|d| {
            let nonzero = d.iter().filter(|&&c| c != 0).count();
            match adjacency {
                Adjacency::Face => nonzero == 1,
                Adjacency::FaceEdge => nonzero <= 2,
                Adjacency::All => true,
            }
        }) {
            self.neighbors_into(key, cell, d, free_only, out, &mut hint);
        }
        out.sort_by_key(|l| l.key);
        out.dedup();
    }

    /// The leaves whose closed cells overlap the closed box `query`.
    #[must_use]
    pub fn leaves_in_box(&self, query: &Aabb) -> Vec<Leaf> {
        let root = self.root;
        let (qmin, qmax) = (query.min.as_dvec3(), query.max.as_dvec3());
        let mut out = Vec::new();
        let mut hint = usize::MAX;
        self.descend(
            MortonKey::ROOT,
            &|c| {
                let h = root.cell_size(c.level());
                let min = root.min.as_dvec3() + c.cell().as_dvec3() * h;
                let max = min + DVec3::splat(h);
                min.cmple(qmax).all() && max.cmpge(qmin).all()
            },
            false,
            &mut out,
            &mut hint,
        );
        out
    }

    /// The deepest-level cell holding `p`, with points on a cell boundary
    /// given to the cell the direction `d` moves into.
    fn directed_cell(&self, p: DVec3, d: DVec3) -> U64Vec3 {
        let n = (1u64 << MAX_LEVEL) as f64;
        let u = (p - self.root.min.as_dvec3()) / f64::from(self.root.size) * n;
        let mut c = U64Vec3::ZERO;
        for i in 0..3 {
            // `floor` without a call: truncation, for the positive side
            // (NaN and the negative side clamp to 0 as before).
            let v = if u[i] > 0.0 {
                let f = u[i] as u64;
                if d[i] < 0.0 && f as f64 == u[i] {
                    f - 1
                } else {
                    f
                }
            } else {
                0
            };
            c[i] = v.min(n as u64 - 1);
        }
        c
    }

    /// The leaves the segment `a..b` (local frame) passes through, in order
    /// from `a`, with the parameters where it enters and leaves each. The
    /// part outside the root cube is ignored. A segment through an edge or
    /// corner may list a leaf it only touches, with `t_enter == t_exit`.
    #[must_use]
    pub fn segment_leaves(&self, a: Vec3, b: Vec3) -> Vec<Crossing> {
        let mut out = Vec::new();
        self.walk_segment(a, b, |c| {
            out.push(c);
            true
        });
        out
    }

    /// Visits the leaves of [`LinearOctree::segment_leaves`] in order
    /// without collecting them, until `visit` returns `false`. Returns
    /// whether the walk reached the end of the segment.
    pub fn walk_segment(&self, a: Vec3, b: Vec3, visit: impl FnMut(Crossing) -> bool) -> bool {
        self.walk(a, b, Locator::default(), visit)
    }

    /// [`LinearOctree::walk_segment`] stepping through the free leaves of
    /// `graph` (built from this octree) from leaf to face neighbour instead
    /// of looking each up; `from` is the free leaf the walk starts in, if
    /// known. The same leaves, in the same order.
    pub fn walk_segment_in(
        &self,
        graph: &FreeGraph,
        from: Option<u32>,
        a: Vec3,
        b: Vec3,
        visit: impl FnMut(Crossing) -> bool,
    ) -> bool {
        debug_assert!(graph.fits(self), "a graph of another octree");
        let locator = Locator {
            graph: Some(GraphCursor { graph, at: from }),
            ..Locator::default()
        };
        self.walk(a, b, locator, visit)
    }

    fn walk(
        &self,
        a: Vec3,
        b: Vec3,
        mut locator: Locator<'_>,
        mut visit: impl FnMut(Crossing) -> bool,
    ) -> bool {
        let (a, b) = (a.as_dvec3(), b.as_dvec3());
        let d = b - a;
        let rmin = self.root.min.as_dvec3();
        let rmax = rmin + f64::from(self.root.size);
        let (enter, exit) = slab(a, d, rmin, rmax);
        let (mut t, end) = (enter.max(0.0), exit.min(1.0));
        if t.is_nan() || end.is_nan() || t > end {
            return true;
        }
        let scale = f64::from(self.root.size) / (1u64 << MAX_LEVEL) as f64;
        let mut cell = self.directed_cell(a + d * t, d);
        // A segment crosses at most 3 * 2^depth cells of the finest level,
        // and fewer of coarser leaves: a bound that never stops a walk.
        let limit = 3 * (1usize << self.depth) + 8;
        for _ in 0..limit {
            let leaf = locator.leaf_at(self, cell);
            // The leaf holds `cell`: its corners are `cell` rounded down
            // to the leaf's size, and one size on.
            let shift = u32::from(MAX_LEVEL - leaf.key.level());
            let lo = (cell >> shift) << shift;
            let hi = lo + U64Vec3::splat(1 << shift);
            let (bmin, bmax) = (rmin + lo.as_dvec3() * scale, rmin + hi.as_dvec3() * scale);
            // Exit parameter and axis.
            let mut t_exit = f64::INFINITY;
            let mut axis = 0;
            for i in 0..3 {
                let ti = if d[i] > 0.0 {
                    (bmax[i] - a[i]) / d[i]
                } else if d[i] < 0.0 {
                    (bmin[i] - a[i]) / d[i]
                } else {
                    f64::INFINITY
                };
                if ti < t_exit {
                    t_exit = ti;
                    axis = i;
                }
            }
            let t_exit = t_exit.max(t);
            let crossing = Crossing {
                leaf,
                t_enter: t,
                t_exit: t_exit.min(end),
            };
            if !visit(crossing) {
                return false;
            }
            if t_exit >= end {
                return true;
            }
            // Step across the exit face: the exit axis moves to the next
            // cell exactly; the others follow the exit point, which lies
            // on the leaf's closed face, so they stay in the leaf's range,
            // and never step back against the direction. Rounded, the
            // point of an edge or corner crossing can lie just past the
            // face's edge, and the walk then went back and forth between
            // two leaves at the same parameter, never reaching the end.
            let exit_cell = self.directed_cell(a + d * t_exit, d);
            let mut next = cell;
            for i in (0..3).filter(|&i| i != axis) {
                next[i] = if d[i] > 0.0 {
                    exit_cell[i].clamp(cell[i], hi[i] - 1)
                } else if d[i] < 0.0 {
                    exit_cell[i].clamp(lo[i], cell[i])
                } else {
                    cell[i]
                };
            }
            if d[axis] > 0.0 {
                if hi[axis] >= 1u64 << MAX_LEVEL {
                    return true;
                }
                next[axis] = hi[axis];
            } else {
                if lo[axis] == 0 {
                    return true;
                }
                next[axis] = lo[axis] - 1;
            }
            cell = next;
            t = t_exit;
        }
        // Each step moves one axis into the next cell of the finest level
        // and none back, so a walk ends within the limit.
        debug_assert!(false, "a segment walk from {a} to {b} ran past its limit");
        false
    }

    /// The first triangle the ray `origin + t dir`, `0 <= t <= max_t`,
    /// hits, walking the leaves along it (a triangle octree of `scene`).
    /// `None` when it hits nothing or the octree keeps no triangles.
    #[must_use]
    pub fn first_hit(&self, scene: &Scene, origin: Vec3, dir: Vec3, max_t: f32) -> Option<Hit> {
        if self.payload_kind != PayloadKind::Triangles || max_t.is_nan() || max_t < 0.0 {
            return None;
        }
        let (o, d) = (origin.as_dvec3(), dir.as_dvec3());
        let max_t = f64::from(max_t);
        let end = origin + dir * max_t as f32;
        let mut best: Option<Hit> = None;
        for crossing in self.segment_leaves(origin, end) {
            // Leaf parameters are fractions of the segment; hits are in t.
            if let Some(hit) = best
                && hit.t <= crossing.t_enter * max_t
            {
                break;
            }
            let Some(g) = crossing.leaf.gray else {
                continue;
            };
            for &tri in self.payload(g) {
                let corners = scene.triangle(tri as usize).map(Vec3::as_dvec3);
                if let Some(t) = ray_triangle(o, d, corners)
                    && t <= max_t
                    && best.is_none_or(|b| t < b.t || (t == b.t && tri < b.triangle))
                {
                    best = Some(Hit { triangle: tri, t });
                }
            }
        }
        best
    }
}
