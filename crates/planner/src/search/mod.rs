//! One best-first search (A*) for every role: flight over free octree
//! leaves, walking and crawling over the surface graph, and the Moving AI
//! voxel grid.
//!
//! A [`Space`] says what the search explores: a node's successors with
//! their step costs, the heuristic, and the goal. Two hooks change the
//! search without copying it:
//! * [`Space::straight`] makes it any-angle (Theta*): a successor is
//!   reached straight from the current node's parent when that move is
//!   free and cheaper; in the lazy variant ([`AnyAngle::Lazy`], Lazy
//!   Theta*) the straight move is assumed free and tested with
//!   [`Space::sight`] once, when the node is expanded, falling back to
//!   the best plain move from a closed neighbour ([`Space::step_into`]);
//! * lazy items ([`Arrival`]) make it lazy: a move is tested with
//!   [`Space::move_free`] only when it pops, and a node whose move fails
//!   is reopened from its closed neighbours.
//!
//! The open list ([`open`]) and the per-node records ([`table`]) are
//! chosen per space: a binary heap or a monotone radix heap, a hash map,
//! a reusable dense array or pages allocated on first touch. [`run`]
//! holds what every search shares: the budget, the best-so-far node for
//! partial answers, and the statuses; [`walk_back`] the path.

pub mod open;
pub mod table;

use std::cmp::Ordering;
use std::hash::Hash;
use std::ops::Add;

use rustc_hash::FxHashSet;

pub use open::{Arrival, BinaryOpen, Item, Open, RadixOpen, Settled};
pub use table::{DenseTable, HashTable, PagedTable, Record, Table};

use crate::outcome::Status;

/// One query's search records and open list.
pub(crate) type Records = (DenseTable<glam::Vec3, f64>, BinaryOpen<f64, Settled<u32>>);

/// Search records kept between queries over a polygon or cell mesh (the
/// walker's and the crawler's navigation meshes: nodes are `u32`, labels
/// the points they are entered at), one set per query running at once (a
/// clone starts with none).
#[derive(Default)]
pub(crate) struct Scratch(std::sync::Mutex<Vec<Records>>);

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}

impl Scratch {
    /// A set of records (a new one when none is free).
    fn take(&self) -> Records {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .pop()
            .unwrap_or_default()
    }

    /// A* over `space` (nodes `0..nodes`, eager) from `start` within
    /// `budget` expansions, on a pooled set of records: how it ended, and
    /// the path's nodes with the points they were entered at when it
    /// found one.
    pub(crate) fn search<S>(
        &self,
        space: &mut S,
        nodes: usize,
        start: (u32, glam::Vec3),
        budget: usize,
    ) -> (Outcome<u32>, Option<Vec<(u32, glam::Vec3)>>)
    where
        S: Space<Node = u32, Label = glam::Vec3, Cost = f64>,
    {
        let (mut table, mut open) = self.take();
        table.reset(nodes);
        open.clear();
        let limits = Limits {
            budget,
            partial: false,
        };
        let outcome = run::<_, _, _, Settled<u32>>(space, &mut table, &mut open, start, &limits);
        let chain = outcome
            .end
            .filter(|_| outcome.status == Status::Found)
            .map(|end| walk_back(&mut table, end));
        self.give((table, open));
        (outcome, chain)
    }

    /// Gives a set back for the next query.
    fn give(&self, parts: Records) {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(parts);
    }
}

/// A path cost: `f32` (the surface graph) or `f64`.
pub trait Cost: Copy + PartialOrd + Add<Output = Self> {
    /// No cost.
    const ZERO: Self;
    /// Not reached.
    const INFINITY: Self;
    /// An integer that orders like the cost (costs are never negative).
    type Key: Copy + Ord;
    /// A total order (costs are never NaN; ties of equal costs compare
    /// equal).
    fn total_cmp(&self, other: &Self) -> Ordering;
    /// The cost's key: the bit pattern of a float `>= 0`, which orders
    /// like the numbers (`-0.0` becomes `+0.0` first).
    fn key(self) -> Self::Key;
}

impl Cost for f32 {
    const ZERO: Self = 0.0;
    const INFINITY: Self = Self::INFINITY;
    type Key = u32;
    fn total_cmp(&self, other: &Self) -> Ordering {
        Self::total_cmp(self, other)
    }
    fn key(self) -> u32 {
        (self + 0.0).to_bits()
    }
}

impl Cost for f64 {
    const ZERO: Self = 0.0;
    const INFINITY: Self = Self::INFINITY;
    type Key = u64;
    fn total_cmp(&self, other: &Self) -> Ordering {
        Self::total_cmp(self, other)
    }
    fn key(self) -> u64 {
        (self + 0.0).to_bits()
    }
}

/// A move out of a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<N, L, C> {
    /// The node it reaches.
    pub to: N,
    /// What the move carries into that node (see [`Space::Label`]).
    pub label: L,
    /// Its cost.
    pub cost: C,
}

/// Whether a search is any-angle, and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnyAngle {
    /// Moves only along the space's steps.
    No,
    /// Theta*: a successor is reached straight from the expanded node's
    /// parent when [`Space::straight`] says that move is free and it is
    /// cheaper. No space of the crate's uses it; the search's tests hold
    /// Lazy Theta* to its answers.
    #[cfg_attr(
        not(test),
        expect(
            dead_code,
            reason = "the oracle of the lazy variant in the search's tests"
        )
    )]
    Eager,
    /// Lazy Theta*: the straight move from the parent is taken untested
    /// ([`Space::straight`] gives its cost) and tested with
    /// [`Space::sight`] when the node is expanded; a failing one is
    /// replaced by the cheapest plain move from a closed neighbour
    /// ([`Space::step_into`]).
    /// One test per expanded node instead of one per successor. For
    /// eager items ([`Settled`]) only.
    Lazy,
}

/// What a search explores.
pub trait Space {
    /// A node: an index or a key.
    type Node: Copy + Eq + Ord + Hash;
    /// What the move into a node carries and the node keeps once it is
    /// reached: the point where a flight enters a leaf, the face a surface
    /// move runs on, or nothing.
    type Label: Copy + Default;
    /// The cost type.
    type Cost: Cost;

    /// A lower bound of the cost from `node` (reached with `label`) to
    /// the goal; consistent, so that nodes close with their best cost.
    fn heuristic(&self, node: Self::Node, label: &Self::Label) -> Self::Cost;

    /// Whether `node` is the goal.
    fn is_goal(&self, node: Self::Node) -> bool;

    /// The moves out of `node`, reached with `label`, into `out` (cleared
    /// first). A lazy space's moves are symmetric: `a` lists `b` with the
    /// same label and cost as `b` lists `a`.
    ///
    /// `skip(w)` is true for a node the search has no use for (closed, or
    /// when reopening, not closed): the space may leave its move out, and
    /// save computing its cost, or list it anyway.
    fn successors(
        &mut self,
        node: Self::Node,
        label: &Self::Label,
        skip: impl FnMut(Self::Node) -> bool,
        out: &mut Vec<Step<Self::Node, Self::Label, Self::Cost>>,
    );

    /// Whether [`Space::straight`] is asked (any-angle search), and how;
    /// the default is no.
    fn any_angle(&self) -> AnyAngle {
        AnyAngle::No
    }

    /// Any-angle hook: the cost of the straight move from `from` (a closed
    /// node, the parent of the one being expanded) to `to` with its
    /// label, when that move is free (for [`AnyAngle::Lazy`]: without a
    /// test, `None` when it cannot be taken at all); `None` (the default)
    /// when it is not.
    fn straight(
        &mut self,
        from: (Self::Node, &Self::Label),
        to: (Self::Node, &Self::Label),
    ) -> Option<Self::Cost> {
        let _ = (from, to);
        None
    }

    /// Lazy any-angle hook: whether the straight move from `from` (closed)
    /// to `to` is free, asked when `to` is expanded; the default is free.
    fn sight(&mut self, from: (Self::Node, &Self::Label), to: (Self::Node, &Self::Label)) -> bool {
        let _ = (from, to);
        true
    }

    /// Lazy any-angle hook: the plain move from `from` (with its label)
    /// into its neighbour `to`, as [`Space::successors`] of `from` would
    /// list it: the label it gives `to` and its cost; `None` (the
    /// default) when there is none.
    fn step_into(
        &mut self,
        from: (Self::Node, &Self::Label),
        to: Self::Node,
    ) -> Option<(Self::Label, Self::Cost)> {
        let _ = (from, to);
        None
    }

    /// Lazy hook: whether the move `from -> to` on `label` is free, asked
    /// when it pops (for [`Arrival`] items only; the default is free).
    fn move_free(&mut self, from: Self::Node, to: Self::Node, label: &Self::Label) -> bool {
        let _ = (from, to, label);
        true
    }
}

/// When a search stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Nodes expanded at most; the search is `budget_exhausted` when it
    /// would expand one more.
    pub budget: usize,
    /// Whether an unreachable goal gives a partial answer (the closed
    /// node nearest the goal by the heuristic) instead of `unreachable`.
    pub partial: bool,
}

impl Limits {
    /// No budget, no partial answers.
    pub const EXACT: Self = Self {
        budget: usize::MAX,
        partial: false,
    };
}

/// How a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome<N> {
    /// `Found`, `Partial`, `Unreachable` or `BudgetExhausted`.
    pub status: Status,
    /// The node the path ends at: the goal, or for a partial answer the
    /// closed node nearest it; `None` without a path.
    pub end: Option<N>,
    /// Nodes expanded.
    pub expanded: usize,
}

/// Runs A* over `space` from `start` (reached with its label), with the
/// records in `table` (reset by the caller) and the open list `open`
/// (empty). The item type `I` of the open list makes the search eager
/// ([`Settled`]: a node's record is updated when a cheaper move into it
/// is found) or lazy ([`Arrival`]: the open list carries each move, tested
/// when it pops).
pub fn run<S, T, O, I>(
    space: &mut S,
    table: &mut T,
    open: &mut O,
    start: (S::Node, S::Label),
    limits: &Limits,
) -> Outcome<S::Node>
where
    S: Space,
    T: Table<S::Node, S::Label, S::Cost>,
    O: Open<S::Cost, I>,
    I: Item<S>,
{
    let (s, start_label) = start;
    table.set(
        s,
        Record {
            g: S::Cost::ZERO,
            parent: None,
            label: start_label,
            closed: false,
        },
    );
    let h0 = space.heuristic(s, &start_label);
    open.push(h0, I::new(s, None, start_label, S::Cost::ZERO));
    let any_angle = space.any_angle();
    // A lazy item's move is tested when it pops, not its straight move.
    assert!(
        !(I::LAZY && any_angle == AnyAngle::Lazy),
        "Lazy Theta* needs eager items"
    );
    let mut search = Search {
        space,
        table,
        open,
        failed: FxHashSet::default(),
        steps: Vec::new(),
        any_angle,
        _item: std::marker::PhantomData,
    };
    let mut best = (h0, s);
    let mut expanded = 0;
    let status = loop {
        let Some(item) = search.open.pop() else {
            break Status::Unreachable;
        };
        let v = item.node();
        let Some(here) = search.settle(item) else {
            continue;
        };
        if search.space.is_goal(v) {
            return Outcome {
                status: Status::Found,
                end: Some(v),
                expanded,
            };
        }
        if limits.partial {
            let h = search.space.heuristic(v, &here.label);
            if h < best.0 {
                best = (h, v);
            }
        }
        if expanded >= limits.budget {
            break Status::BudgetExhausted;
        }
        expanded += 1;
        search.expand(v, &here);
    };
    let partial = status == Status::Unreachable && limits.partial;
    Outcome {
        status: if partial { Status::Partial } else { status },
        end: partial.then_some(best.1),
        expanded,
    }
}

/// One search's state besides its records and open list.
struct Search<'a, S: Space, T, O, I> {
    space: &'a mut S,
    table: &'a mut T,
    open: &'a mut O,
    /// Lazy searches: the moves that failed their test in this search.
    failed: FxHashSet<(S::Node, S::Node)>,
    /// Scratch for successors.
    steps: Vec<Step<S::Node, S::Label, S::Cost>>,
    any_angle: AnyAngle,
    _item: std::marker::PhantomData<I>,
}

impl<S, T, O, I> Search<'_, S, T, O, I>
where
    S: Space,
    T: Table<S::Node, S::Label, S::Cost>,
    O: Open<S::Cost, I>,
    I: Item<S>,
{
    /// Closes the popped item's node and returns its record; `None` when
    /// it was closed already, or (lazy) its move failed its test.
    fn settle(&mut self, item: I) -> Option<Record<S::Node, S::Label, S::Cost>> {
        let v = item.node();
        let Some((from, label, g)) = item.arrival() else {
            // Eager: the record holds how the node was reached.
            let mut here = self.table.get(v);
            if here.closed {
                return None;
            }
            if self.any_angle == AnyAngle::Lazy && !self.check_straight(v, &mut here) {
                return None;
            }
            here.closed = true;
            self.table.set(v, here);
            return Some(here);
        };
        if self.table.get(v).closed {
            return None;
        }
        // Lazy: the move is tested now, and written once it passes.
        if let Some(p) = from {
            if self.failed.contains(&(p, v)) {
                return None;
            }
            if !self.space.move_free(p, v, &label) {
                self.failed.insert((p, v));
                // The goal keeps every arrival it was given instead.
                if !self.space.is_goal(v) {
                    self.reopen(v, &label);
                }
                return None;
            }
        }
        let here = Record {
            g,
            parent: from,
            label,
            closed: true,
        };
        self.table.set(v, here);
        Some(here)
    }

    /// Lazy Theta*: tests the move from `v`'s parent into `v` (record
    /// `here`), and replaces a failing one by the cheapest plain move
    /// from a closed neighbour (there is one, the node that queued `v`,
    /// when the space's moves are symmetric). Returns whether `v` has a
    /// move that holds; a node without one is left unexpanded.
    fn check_straight(
        &mut self,
        v: S::Node,
        here: &mut Record<S::Node, S::Label, S::Cost>,
    ) -> bool {
        let Some(p) = here.parent else {
            return true;
        };
        let up = self.table.get(p);
        if self.space.sight((p, &up.label), (v, &here.label)) {
            return true;
        }
        let mut steps = std::mem::take(&mut self.steps);
        let table = &mut *self.table;
        self.space
            .successors(v, &here.label, |w| !table.closed(w), &mut steps);
        let mut best: Option<(S::Cost, S::Node, S::Label)> = None;
        for step in &steps {
            let u = self.table.get(step.to);
            if !u.closed {
                continue;
            }
            if let Some((label, cost)) = self.space.step_into((step.to, &u.label), v) {
                let g = u.g + cost;
                if best.is_none_or(|(b, _, _)| g < b) {
                    best = Some((g, step.to, label));
                }
            }
        }
        self.steps = steps;
        debug_assert!(best.is_some(), "the node that queued it is closed");
        let Some((g, u, label)) = best else {
            return false;
        };
        (here.g, here.parent, here.label) = (g, Some(u), label);
        true
    }

    /// Queues the successors of `v` (closed, with record `here`) that this
    /// search reaches more cheaply, straight from `v`'s parent when the
    /// space is any-angle and that is cheaper still.
    fn expand(&mut self, v: S::Node, here: &Record<S::Node, S::Label, S::Cost>) {
        let table = &mut *self.table;
        self.space
            .successors(v, &here.label, |w| table.closed(w), &mut self.steps);
        // The parent, for straight moves: one look-up for every successor.
        let parent = here
            .parent
            .filter(|_| self.any_angle != AnyAngle::No)
            .map(|p| (p, self.table.get(p)));
        for step in &self.steps {
            let w = step.to;
            let there = self.table.get(w);
            if there.closed || (I::LAZY && self.failed.contains(&(v, w))) {
                continue;
            }
            let (mut g, mut from) = (here.g + step.cost, v);
            if let Some((p, up)) = &parent {
                let p = *p;
                if let Some(c) = self.space.straight((p, &up.label), (w, &step.label)) {
                    let via = up.g + c;
                    if via < g {
                        (g, from) = (via, p);
                    }
                }
            }
            if I::LAZY {
                // Every arrival at the goal is kept (it is never reopened).
                if !(g < there.g || self.space.is_goal(w)) {
                    continue;
                }
                if g < there.g {
                    self.table.set_g(w, g);
                }
            } else if g < there.g {
                self.table.set(
                    w,
                    Record {
                        g,
                        parent: Some(from),
                        label: step.label,
                        closed: false,
                    },
                );
            } else {
                continue;
            }
            let f = g + self.space.heuristic(w, &step.label);
            self.open.push(f, I::new(w, Some(from), step.label, g));
        }
    }

    /// A lazy search's node `v` whose move failed: its cost is forgotten
    /// and it is queued again from every closed neighbour whose move into
    /// it has not failed.
    fn reopen(&mut self, v: S::Node, label: &S::Label) {
        let forgotten = Record {
            g: S::Cost::INFINITY,
            ..self.table.get(v)
        };
        self.table.set(v, forgotten);
        let mut steps = std::mem::take(&mut self.steps);
        let table = &mut *self.table;
        self.space
            .successors(v, label, |w| !table.closed(w), &mut steps);
        for step in &steps {
            let w = step.to;
            let there = self.table.get(w);
            if !there.closed || self.failed.contains(&(w, v)) {
                continue;
            }
            let g = there.g + step.cost;
            if g < self.table.get(v).g {
                self.table.set_g(v, g);
            }
            let f = g + self.space.heuristic(v, &step.label);
            self.open.push(f, I::new(v, Some(w), step.label, g));
        }
        self.steps = steps;
    }
}

/// The nodes from the start to `end` with the labels they were reached
/// with, following the parents in `table`.
pub fn walk_back<N: Copy, L: Copy, C: Copy>(
    table: &mut impl Table<N, L, C>,
    end: N,
) -> Vec<(N, L)> {
    let mut out = Vec::new();
    let mut at = Some(end);
    while let Some(v) = at {
        let r = table.get(v);
        out.push((v, r.label));
        at = r.parent;
    }
    out.reverse();
    out
}

#[cfg(test)]
mod tests;
