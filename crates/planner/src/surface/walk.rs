//! One query's search: the graph with the start and goal joined in, as a
//! lazy space of the search core.

use glam::Vec3;

use super::shorten::Way;
use super::{NONE, SurfaceModel, SurfaceOptions};
use crate::outcome::Status;
use crate::search::{self, Arrival, BinaryOpen, Limits, Space, Step};

impl SurfaceModel {
    /// Lazy A* over the graph from `s` on face `sf` to `g` on `gf` (the
    /// search core with arrivals: a move is tested when it pops, and a
    /// failed move reopens its target from its closed neighbours).
    pub(super) fn search(
        &self,
        s: Vec3,
        sf: u32,
        g: Vec3,
        gf: u32,
        options: &SurfaceOptions,
    ) -> Searched {
        let n = self.pos.len();
        let mut table = self
            .scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .pop()
            .unwrap_or_default();
        table.reset(n + 2);
        let mut walk = Walk::new(self, s, sf, g, gf);
        let start = walk.start;
        let limits = Limits {
            budget: options.node_budget,
            partial: options.partial,
        };
        let outcome = search::run::<_, _, _, Arrival<u32, u32, f32>>(
            &mut walk,
            &mut table,
            &mut BinaryOpen::default(),
            (start, sf),
            &limits,
        );
        let ways = outcome.end.map(|end| {
            search::walk_back(&mut table, end)
                .into_iter()
                .map(|(v, face)| Way {
                    pos: walk.position(v),
                    node: if v >= walk.start { NONE } else { v },
                    face,
                })
                .collect()
        });
        self.scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(table);
        Searched {
            ways,
            status: outcome.status,
            expanded: outcome.expanded,
            tests: walk.tests,
        }
    }
}

/// What a surface search found.
pub(super) struct Searched {
    /// The waypoints, for `found` and `partial`.
    pub(super) ways: Option<Vec<Way>>,
    /// `found`, `partial`, `unreachable` or `budget_exhausted`.
    pub(super) status: Status,
    /// Nodes expanded.
    pub(super) expanded: usize,
    /// Move tests run.
    pub(super) tests: usize,
}

/// One query's graph: the model's nodes, and the start (node `n`) and
/// goal (`n + 1`) joined to the nodes of their face within three spacings
/// (the nearest eight when none is that near; shortening straightens what
/// this costs). A node's label is the face of the move into it (`NONE`
/// for a link).
pub(super) struct Walk<'m> {
    pub(super) model: &'m SurfaceModel,
    pub(super) s: Vec3,
    pub(super) sf: u32,
    pub(super) g: Vec3,
    pub(super) gf: u32,
    pub(super) start: u32,
    pub(super) goal: u32,
    /// The nodes the start and goal join, sorted.
    pub(super) start_near: Vec<u32>,
    pub(super) goal_near: Vec<u32>,
    /// Start and goal on one face: the move between them is tried too.
    pub(super) direct: bool,
    /// Move tests run.
    pub(super) tests: usize,
}

impl<'m> Walk<'m> {
    pub(super) fn new(model: &'m SurfaceModel, s: Vec3, sf: u32, g: Vec3, gf: u32) -> Self {
        let near = |p: Vec3, f: u32| -> Vec<u32> {
            let nodes = model.face_nodes.get(f as usize);
            let r = 3.0 * model.stats.spacing;
            let mut within: Vec<u32> = nodes
                .iter()
                .copied()
                .filter(|&w| model.pos[w as usize].distance(p) <= r)
                .collect();
            if within.is_empty() {
                within = nodes.to_vec();
                within.sort_by(|&a, &b| {
                    model.pos[a as usize]
                        .distance(p)
                        .total_cmp(&model.pos[b as usize].distance(p))
                        .then(a.cmp(&b))
                });
                within.truncate(8);
            }
            within.sort_unstable();
            within
        };
        let n = model.pos.len() as u32;
        Self {
            model,
            s,
            sf,
            g,
            gf,
            start: n,
            goal: n + 1,
            start_near: near(s, sf),
            goal_near: near(g, gf),
            direct: gf == sf,
            tests: 0,
        }
    }

    pub(super) fn position(&self, v: u32) -> Vec3 {
        match v {
            _ if v == self.start => self.s,
            _ if v == self.goal => self.g,
            _ => self.model.pos[v as usize],
        }
    }

    /// The graph node `v` is, `NONE` for the start and goal.
    pub(super) fn node_id(&self, v: u32) -> u32 {
        if v >= self.start { NONE } else { v }
    }
}

impl Space for Walk<'_> {
    type Node = u32;
    type Label = u32;
    type Cost = f32;

    fn heuristic(&self, v: u32, _: &u32) -> f32 {
        self.position(v).distance(self.g)
    }

    fn is_goal(&self, v: u32) -> bool {
        v == self.goal
    }

    fn successors(
        &mut self,
        v: u32,
        _: &u32,
        mut skip: impl FnMut(u32) -> bool,
        out: &mut Vec<Step<u32, u32, f32>>,
    ) {
        out.clear();
        let pv = self.position(v);
        if v == self.start || v == self.goal {
            let (list, f, other) = if v == self.start {
                (&self.start_near, self.sf, self.goal)
            } else {
                (&self.goal_near, self.gf, self.start)
            };
            let direct = self.direct.then_some(other);
            for w in list.iter().copied().chain(direct) {
                if !skip(w) {
                    out.push(Step {
                        to: w,
                        label: f,
                        cost: pv.distance(self.position(w)),
                    });
                }
            }
            return;
        }
        // The graph's arcs (the hot loop: written out, not a closure).
        let m = self.model;
        let row = m.arcs.start[v as usize] as usize..m.arcs.start[v as usize + 1] as usize;
        for (&w, &f) in m.arcs.items[row.clone()].iter().zip(&m.arc_face[row]) {
            if m.valid[w as usize] && !skip(w) {
                out.push(Step {
                    to: w,
                    label: f,
                    cost: pv.distance(m.pos[w as usize]),
                });
            }
        }
        for (near, end, face) in [
            (&self.goal_near, self.goal, self.gf),
            (&self.start_near, self.start, self.sf),
        ] {
            if near.binary_search(&v).is_ok() && !skip(end) {
                out.push(Step {
                    to: end,
                    label: face,
                    cost: pv.distance(self.position(end)),
                });
            }
        }
    }

    fn move_free(&mut self, from: u32, to: u32, face: &u32) -> bool {
        self.tests += 1;
        let m = self.model;
        m.arc_ok(from, to, *face, || {
            m.move_ok(
                self.position(from),
                self.position(to),
                *face,
                self.node_id(from),
                self.node_id(to),
            )
        })
    }
}
