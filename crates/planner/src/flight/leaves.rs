//! The free leaves as a space of the search core, and the search that
//! walks back and shortens its path.

use glam::{DVec3, Vec3};
use octree_core::{Leaf, MortonKey};

use super::{FlightModel, FlightOptions};
use crate::outcome::{Answer, Status};
use crate::search::{self, BinaryOpen, HashTable, Limits, Settled, Space, Step, Table};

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
        path.tests = leaves.los_tests;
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
/// Each step goes from that point to the point of the shared face (edge,
/// corner) nearest it, so it stays inside one free leaf.
pub(super) struct Leaves<'a> {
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
        for next in self.model.tree.all_neighbors(here, self.options.adjacency) {
            if !next.is_empty() || skip(next.key.raw()) {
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
