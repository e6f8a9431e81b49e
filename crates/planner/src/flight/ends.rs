//! Putting a flight's start and goal in free space: the nearest free
//! point within the snap distance, and moving an end out of a sealed
//! pocket into the other end's component.

use glam::Vec3;
use octree_core::octree::{Adjacency, ComponentLookup};
use octree_core::{Aabb, Leaf, MortonKey};

use super::FlightModel;
use crate::outcome::{Reason, Status};

/// How far inside a leaf, as a share of its size, a point is placed so that
/// it locates there: the first that does in `f32`.
pub(super) const INSETS: [f64; 4] = [1e-6, 1e-4, 1e-2, 0.25];

/// Which free leaves a snap may end in.
#[derive(Clone, Copy)]
pub(super) enum Want {
    Any,
    Component(u32),
    /// A component that reaches the root cube's boundary.
    Open,
}

/// How the two ends of a query relate, after [`FlightModel::join_ends`].
pub(super) enum Ends {
    /// In one component (or not known to be apart): search.
    Joined,
    /// This end is sealed off from the other (`start_blocked` or
    /// `goal_blocked` with the reason `sealed`).
    Blocked(Status),
    /// In different components that both reach the outside: no path; the
    /// start's component is given.
    Apart(u32),
}

impl FlightModel {
    /// The free point nearest `p` within `snap` metres, with its leaf and
    /// the distance moved; the reason when there is none.
    pub(super) fn free_end(
        &self,
        p: Vec3,
        snap: f32,
        adjacency: Adjacency,
    ) -> Result<(Vec3, Leaf, f32), Reason> {
        if !self.tree.root().contains(p) {
            return Err(Reason::OutsideScene);
        }
        // Out of geometry, free space that reaches the outside comes
        // first: the nearest free point may be the inside of a closed mesh
        // (under a terrain's surface).
        let open = if adjacency == Adjacency::Face {
            self.snap(p, snap, Want::Open)
        } else {
            None
        };
        open.or_else(|| self.snap(p, snap, Want::Any))
            .ok_or(Reason::InsideGeometry)
    }

    /// The component of the free leaf `key`: read from the graph's labels
    /// when the model has them, else looked up (labelling its bucket).
    fn component(&self, lookup: &mut ComponentLookup<'_>, key: MortonKey) -> Option<u32> {
        match self.graph.as_ref().and_then(|g| g.index_of(key)) {
            Some(i) => self.leaf_components.get(i as usize).copied(),
            None => lookup.of(key),
        }
    }

    /// The free point nearest `p` within `snap` metres, with its leaf,
    /// among the free leaves `want` accepts.
    pub(super) fn snap(&self, p: Vec3, snap: f32, want: Want) -> Option<(Vec3, Leaf, f32)> {
        let mut lookup = self.components.lookup(&self.tree);
        let mut wanted = |leaf: &Leaf| {
            leaf.is_empty()
                && match want {
                    Want::Any => true,
                    Want::Component(c) => self.component(&mut lookup, leaf.key) == Some(c),
                    Want::Open => self
                        .component(&mut lookup, leaf.key)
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
    pub(super) fn nearest_in(&self, c: u32, p: Vec3) -> Option<(Vec3, Leaf)> {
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
    pub(super) fn point_in(&self, p: Vec3, key: MortonKey) -> Option<Vec3> {
        let (lo, hi) = self.bounds(key);
        INSETS.into_iter().find_map(|f| {
            let inset = (hi - lo) * f;
            let q = p.as_dvec3().clamp(lo + inset, hi - inset).as_vec3();
            (self.tree.locate(q).key == key).then_some(q)
        })
    }

    /// Brings free ends `s` and `g` (snapped from `start` and `goal`) into
    /// one component when they lie in two: an end inside geometry or in a
    /// sealed pocket moves, within `snap` of where it was asked, to the
    /// nearest free point of the other end's component when that one
    /// reaches the outside (the goal first).
    pub(super) fn join_ends(
        &self,
        start: Vec3,
        goal: Vec3,
        snap: f32,
        s: &mut (Vec3, Leaf, f32),
        g: &mut (Vec3, Leaf, f32),
    ) -> Ends {
        let mut lookup = self.components.lookup(&self.tree);
        let (Some(cs), Some(cg)) = (
            self.component(&mut lookup, s.1.key),
            self.component(&mut lookup, g.1.key),
        ) else {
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
}
