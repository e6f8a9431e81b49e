//! The free leaves as a space of the search core, and the search that
//! walks back and shortens its path.

use glam::{DVec3, Vec3};
use octree_core::{Leaf, MortonKey};

use super::{FlightModel, FlightOptions};
use crate::outcome::{Answer, Status};
use crate::search::{self, AnyAngle, BinaryOpen, HashTable, Limits, Settled, Space, Step, Table};

impl FlightModel {
    /// The search from `start` in `start_leaf` to `goal` in `goal_leaf`,
    /// the path shortened; fills `path`'s status, waypoints, length and
    /// counts.
    pub(super) fn search(
        &self,
        start: Vec3,
        start_leaf: Leaf,
        goal: Vec3,
        goal_leaf: Leaf,
        options: &FlightOptions,
        path: &mut Answer,
    ) {
        let goal_d = goal.as_dvec3();
        // An end in sight of the other is the shortest path: no search.
        if options.any_angle {
            path.tests += 1;
            if self.line_of_sight(start, goal) {
                path.status = Status::Found;
                path.length = Some(start.as_dvec3().distance(goal_d));
                path.waypoints = if start == goal {
                    vec![start]
                } else {
                    vec![start, goal]
                };
                return;
            }
        }
        let mut leaves = Leaves {
            model: self,
            options,
            goal: goal_d,
            goal_key: goal_leaf.key.raw(),
            los_tests: 0,
            near: Vec::new(),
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
        path.tests += leaves.los_tests;
        path.status = outcome.status;
        let Some(end) = outcome.end else {
            return;
        };
        let chain = search::walk_back(&mut table, end);
        // The goal, or the entry point of the leaf nearest it.
        let end_point = if outcome.status == Status::Found {
            goal_d
        } else {
            table.get(end).label
        };
        // Walk back; the last leg goes from the end leaf's entry point to
        // the end point (inside one free leaf), or straight from its
        // parent when that is in sight.
        // (A walk back holds at least its end.)
        let Some((&(_, entry), before)) = chain.split_last() else {
            return;
        };
        let from_parent = options.any_angle
            && before.last().is_some_and(|&(_, p)| {
                path.tests += 1;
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
            points = self.shortcut(&points, &mut path.tests);
            self.tighten(&mut points, &mut path.tests);
            points = self.shortcut(&points, &mut path.tests);
        }
        let length = points.windows(2).map(|w| w[0].distance(w[1])).sum();
        path.length = Some(length);
        path.waypoints = points.into_iter().map(DVec3::as_vec3).collect();
    }
}

/// The free leaves of a flight model as a search space: a node is a leaf
/// (its raw Morton key), its label the point where the path enters it.
/// Each step goes from that point to a point of the shared face (edge,
/// corner), [`Leaves::crossing`], so it stays inside one free leaf. The any-angle
/// mode is Lazy Theta*: straight moves are tested once, when their leaf
/// is expanded.
pub(super) struct Leaves<'a> {
    model: &'a FlightModel,
    options: &'a FlightOptions,
    goal: DVec3,
    goal_key: u64,
    los_tests: usize,
    /// Scratch for a leaf's neighbours.
    near: Vec<Leaf>,
}

impl Leaves<'_> {
    /// Where a step from `point` crosses the shared face (edge, corner)
    /// `lo..hi` of two leaves, chosen to keep `|point - x| + |x - goal|`
    /// small: on a face, where the straight line to the goal meets its
    /// plane, clamped onto it (`point`'s nearest face point when the goal
    /// lies behind it); on an edge, the edge's point nearest the line once
    /// the two sides are unfolded into one plane, clamped; a corner is
    /// itself. Any such point keeps the step inside the leaf; this one
    /// keeps the search's costs near the taut path's, so that it goes
    /// round an obstacle on the side the shortened path is shortest.
    fn crossing(&self, point: DVec3, lo: DVec3, hi: DVec3) -> DVec3 {
        // The axes the face (edge, corner) is flat along.
        let mut axes = [0; 3];
        let mut flat = 0;
        for i in 0..3 {
            if lo[i] == hi[i] {
                axes[flat] = i;
                flat += 1;
            }
        }
        let to_goal = self.goal - point;
        let target = match axes[..flat] {
            [i] if to_goal[i] != 0.0 => {
                let t = ((lo[i] - point[i]) / to_goal[i]).clamp(0.0, 1.0);
                point + to_goal * t
            }
            [i, k] => {
                // Along the edge's own axis `j`: split the run between the
                // two ends in the ratio of their distances from the edge.
                let j = 3 - i - k;
                let off = |q: DVec3| (q[i] - lo[i]).hypot(q[k] - lo[k]);
                let (a, b) = (off(point), off(self.goal));
                let mut x = lo;
                x[j] = if a + b > 0.0 {
                    point[j] + (self.goal[j] - point[j]) * (a / (a + b))
                } else {
                    point[j]
                };
                x
            }
            _ => point,
        };
        target.clamp(lo, hi)
    }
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

    fn successors(
        &mut self,
        key: u64,
        point: &DVec3,
        mut skip: impl FnMut(u64) -> bool,
        out: &mut Vec<Step<u64, DVec3, f64>>,
    ) {
        out.clear();
        let Some(here) = MortonKey::from_raw(key) else {
            return;
        };
        let (lo_a, hi_a) = self.model.bounds(here);
        let mut near = std::mem::take(&mut self.near);
        self.model
            .tree
            .free_neighbors_into(here, self.options.adjacency, &mut near);
        for &next in &near {
            if !next.is_empty() || skip(next.key.raw()) {
                continue;
            }
            let (lo_b, hi_b) = self.model.bounds(next.key);
            let cross = self.crossing(*point, lo_a.max(lo_b), hi_a.min(hi_b));
            out.push(Step {
                to: next.key.raw(),
                label: cross,
                cost: point.distance(cross),
            });
        }
        self.near = near;
    }

    fn any_angle(&self) -> AnyAngle {
        if self.options.any_angle {
            AnyAngle::Lazy
        } else {
            AnyAngle::No
        }
    }

    fn straight(&mut self, (_, from): (u64, &DVec3), (_, to): (u64, &DVec3)) -> Option<f64> {
        Some(from.distance(*to))
    }

    fn sight(&mut self, (leaf, from): (u64, &DVec3), (_, to): (u64, &DVec3)) -> bool {
        // A plain move stays in its (closed, convex, free) leaf.
        if let Some(key) = MortonKey::from_raw(leaf) {
            let (lo, hi) = self.model.bounds(key);
            if to.cmpge(lo).all() && to.cmple(hi).all() {
                return true;
            }
        }
        self.los_tests += 1;
        self.model.line_of_sight(from.as_vec3(), to.as_vec3())
    }

    fn step_into(&mut self, (from, point): (u64, &DVec3), to: u64) -> Option<(DVec3, f64)> {
        let (a, b) = (MortonKey::from_raw(from)?, MortonKey::from_raw(to)?);
        let ((lo_a, hi_a), (lo_b, hi_b)) = (self.model.bounds(a), self.model.bounds(b));
        let cross = self.crossing(*point, lo_a.max(lo_b), hi_a.min(hi_b));
        Some((cross, point.distance(cross)))
    }
}
