//! The free leaves as a space of the search core, and the search that
//! walks back and shortens its path.

use glam::{DVec3, Vec3};
use octree_core::octree::{Adjacency, FreeGraph};
use octree_core::{Leaf, MortonKey};

use super::{FlightModel, FlightOptions, Landmarks};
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
        // The graph joins leaves across faces only.
        let graph = self
            .graph
            .as_ref()
            .filter(|_| options.adjacency == Adjacency::Face);
        let (Some(start_node), Some(goal_node)) =
            (node_of(graph, start_leaf), node_of(graph, goal_leaf))
        else {
            // Free leaves of the model's own octree are in its graph.
            path.status = Status::Unreachable;
            return;
        };
        let landmarks = graph.and(self.landmarks.as_ref()).map(|l| {
            let (lo, hi) = self.bounds(goal_leaf.key);
            (l, 0.5 * lo.distance(hi))
        });
        let mut leaves = Leaves {
            model: self,
            graph,
            options,
            goal: goal_d,
            goal_node,
            landmarks,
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
            (start_node, start.as_dvec3()),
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
        self.finish(&chain, end_point, graph, options, path);
    }

    /// The path through the leaves of `chain` (nodes and the points they
    /// were entered at) to `end_point`, shortened, into `path`: the last
    /// leg goes from the end leaf's entry point to the end point (inside
    /// one free leaf), or straight from its parent when that is in sight.
    fn finish(
        &self,
        chain: &[(u64, DVec3)],
        end_point: DVec3,
        graph: Option<&FreeGraph>,
        options: &FlightOptions,
        path: &mut Answer,
    ) {
        // (A walk back holds at least its end.)
        let Some((&(_, entry), before)) = chain.split_last() else {
            return;
        };
        let from_parent = options.any_angle
            && before.last().is_some_and(|&(node, p)| {
                path.tests += 1;
                let leaf = graph.map(|_| node as u32);
                self.sight_from(leaf, p.as_vec3(), end_point.as_vec3())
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
        // Points a hair apart (entry points at one corner) round to one.
        path.waypoints.dedup();
    }
}

/// A free leaf as a search node: its index in the model's graph when it
/// has one (index order is raw key order, so ties break alike), else its
/// raw Morton key.
fn node_of(graph: Option<&FreeGraph>, leaf: Leaf) -> Option<u64> {
    match graph {
        Some(g) => g.index_of(leaf.key).map(u64::from),
        None => Some(leaf.key.raw()),
    }
}

/// The free leaves of a flight model as a search space: a node is a leaf
/// (see [`node_of`]), its label the point where the path enters it.
/// Each step goes from that point to a point of the shared face (edge,
/// corner), [`Leaves::crossing`], so it stays inside one free leaf. The any-angle
/// mode is Lazy Theta*: straight moves are tested once, when their leaf
/// is expanded.
pub(super) struct Leaves<'a> {
    model: &'a FlightModel,
    graph: Option<&'a FreeGraph>,
    options: &'a FlightOptions,
    goal: DVec3,
    goal_node: u64,
    /// The landmarks and the goal leaf's half diagonal, with a graph.
    landmarks: Option<(&'a Landmarks, f64)>,
    los_tests: usize,
    /// Scratch for a leaf's neighbours (without a graph).
    near: Vec<Leaf>,
}

impl Leaves<'_> {
    /// The graph index of `node`, when the model has a graph.
    fn index(&self, node: u64) -> Option<u32> {
        self.graph.map(|_| node as u32)
    }

    /// The bounds of the leaf `node`.
    fn bounds(&self, node: u64) -> Option<(DVec3, DVec3)> {
        let b = match self.graph {
            Some(g) => g.bounds(node as u32, &self.model.tree.root()),
            None => self
                .model
                .tree
                .root()
                .cell_bounds(MortonKey::from_raw(node)?),
        };
        Some((b.min.as_dvec3(), b.max.as_dvec3()))
    }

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

    fn heuristic(&self, node: u64, point: &DVec3) -> f64 {
        let mut h = point.distance(self.goal);
        if let Some((landmarks, goal_half)) = self.landmarks
            && let Some((lo, hi)) = self.bounds(node)
        {
            // Centre to centre, less both leaves' half diagonals.
            let estimate = landmarks.estimate(node as u32, self.goal_node as u32);
            h = h.max(estimate - 0.5 * lo.distance(hi) - goal_half);
        }
        h * self.options.heuristic_weight
    }

    fn is_goal(&self, node: u64) -> bool {
        node == self.goal_node
    }

    fn successors(
        &mut self,
        node: u64,
        point: &DVec3,
        mut skip: impl FnMut(u64) -> bool,
        out: &mut Vec<Step<u64, DVec3, f64>>,
    ) {
        out.clear();
        let Some((lo_a, hi_a)) = self.bounds(node) else {
            return;
        };
        let mut near = std::mem::take(&mut self.near);
        let mut step = |to: u64, (lo_b, hi_b): (DVec3, DVec3)| {
            let cross = self.crossing(*point, lo_a.max(lo_b), hi_a.min(hi_b));
            out.push(Step {
                to,
                label: cross,
                cost: point.distance(cross),
            });
        };
        if let Some(graph) = self.graph {
            let root = self.model.tree.root();
            for &next in graph.neighbors(node as u32) {
                if !skip(u64::from(next)) {
                    let b = graph.bounds(next, &root);
                    step(u64::from(next), (b.min.as_dvec3(), b.max.as_dvec3()));
                }
            }
        } else if let Some(here) = MortonKey::from_raw(node) {
            self.model
                .tree
                .free_neighbors_into(here, self.options.adjacency, &mut near);
            for &next in &near {
                if next.is_empty() && !skip(next.key.raw()) {
                    step(next.key.raw(), self.model.bounds(next.key));
                }
            }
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
        if let Some((lo, hi)) = self.bounds(leaf)
            && to.cmpge(lo).all()
            && to.cmple(hi).all()
        {
            return true;
        }
        self.los_tests += 1;
        self.model
            .sight_from(self.index(leaf), from.as_vec3(), to.as_vec3())
    }

    fn step_into(&mut self, (from, point): (u64, &DVec3), to: u64) -> Option<(DVec3, f64)> {
        let ((lo_a, hi_a), (lo_b, hi_b)) = (self.bounds(from)?, self.bounds(to)?);
        let cross = self.crossing(*point, lo_a.max(lo_b), hi_a.min(hi_b));
        Some((cross, point.distance(cross)))
    }
}
