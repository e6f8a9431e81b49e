//! Open lists and what they hold.
//!
//! An open list pops the item of least `f`; how it breaks ties is part of
//! a search's answer, so each space keeps the one it was measured with.
//! [`BinaryOpen`] breaks ties by the item's order (the smaller node
//! first); [`RadixOpen`], for the monotone `f64` keys of a consistent
//! heuristic, pops equal keys last in, first out.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use super::{Cost, Space};

/// A min-priority queue of items keyed by cost.
pub trait Open<C, I> {
    /// Queues `item` at `f`.
    fn push(&mut self, f: C, item: I);
    /// The item of least `f`.
    fn pop(&mut self) -> Option<I>;
}

/// A move as a lazy item carries it: where from (`None` for the start),
/// its label and the cost at the node it reaches.
pub type Move<S> = (
    Option<<S as Space>::Node>,
    <S as Space>::Label,
    <S as Space>::Cost,
);

/// What an open list holds for a node: the node alone ([`Settled`], an
/// eager search: its record holds how it was reached), or the move into
/// it ([`Arrival`], a lazy search: the record is written when the move
/// pops and passes its test).
pub trait Item<S: Space>: Copy {
    /// Whether items carry their moves (a lazy search).
    const LAZY: bool;
    /// The item for a move into `node` from `from` with `label`, at cost
    /// `g` from the start.
    fn new(node: S::Node, from: Option<S::Node>, label: S::Label, g: S::Cost) -> Self;
    /// Its node.
    fn node(&self) -> S::Node;
    /// The move it carries: where from, its label and the cost at the
    /// node (lazy items only).
    fn arrival(&self) -> Option<Move<S>>;
}

/// An eager search's item: a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Settled<N>(pub N);

impl<S: Space> Item<S> for Settled<S::Node> {
    const LAZY: bool = false;
    fn new(node: S::Node, _: Option<S::Node>, _: S::Label, _: S::Cost) -> Self {
        Self(node)
    }
    fn node(&self) -> S::Node {
        self.0
    }
    fn arrival(&self) -> Option<Move<S>> {
        None
    }
}

/// A lazy search's item: the move into a node. Items order by node, then
/// by where they come from, label and cost.
#[derive(Clone, Copy, Debug)]
pub struct Arrival<N, L, C> {
    /// The node reached.
    node: N,
    /// The node the move starts at; the node itself for the start (a node
    /// is never its own parent: the item stays as small as the move).
    from: N,
    /// The move's label.
    label: L,
    /// The cost at `node`.
    g: C,
}

impl<S> Item<S> for Arrival<S::Node, S::Label, S::Cost>
where
    S: Space,
    S::Label: Ord,
{
    const LAZY: bool = true;
    fn new(node: S::Node, from: Option<S::Node>, label: S::Label, g: S::Cost) -> Self {
        Self {
            node,
            from: from.unwrap_or(node),
            label,
            g,
        }
    }
    fn node(&self) -> S::Node {
        self.node
    }
    fn arrival(&self) -> Option<Move<S>> {
        Some((
            (self.from != self.node).then_some(self.from),
            self.label,
            self.g,
        ))
    }
}

impl<N: Ord, L: Ord, C: Cost> Ord for Arrival<N, L, C> {
    fn cmp(&self, other: &Self) -> Ordering {
        self.node
            .cmp(&other.node)
            .then_with(|| self.from.cmp(&other.from))
            .then_with(|| self.label.cmp(&other.label))
            .then_with(|| self.g.total_cmp(&other.g))
    }
}

impl<N: Ord, L: Ord, C: Cost> PartialOrd for Arrival<N, L, C> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl<N: Ord, L: Ord, C: Cost> PartialEq for Arrival<N, L, C> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl<N: Ord, L: Ord, C: Cost> Eq for Arrival<N, L, C> {}

/// A binary heap: pops the least key, ties the least item.
#[derive(Clone, Debug)]
pub struct BinaryOpen<C: Cost, I> {
    heap: BinaryHeap<Reverse<(C::Key, I)>>,
}

impl<C: Cost, I: Ord> Default for BinaryOpen<C, I> {
    fn default() -> Self {
        Self {
            heap: BinaryHeap::new(),
        }
    }
}

impl<C: Cost, I: Ord> BinaryOpen<C, I> {
    /// Empties the heap, keeping its memory for the next search.
    pub fn clear(&mut self) {
        self.heap.clear();
    }
}

impl<C: Cost, I: Ord> Open<C, I> for BinaryOpen<C, I> {
    fn push(&mut self, f: C, item: I) {
        self.heap.push(Reverse((f.key(), item)));
    }
    fn pop(&mut self) -> Option<I> {
        self.heap.pop().map(|Reverse((_, item))| item)
    }
}

/// A monotone min-priority queue on `f64 >= 0` keys (a radix heap over
/// their bit patterns, which order like the numbers): A* with a consistent
/// heuristic pops keys in non-decreasing order, so each key moves down
/// the 65 buckets at most a few times instead of sifting through a binary
/// heap of millions. Equal keys pop last in, first out (the deepest node
/// first, which breaks A*'s many ties in open space well).
#[derive(Clone, Debug)]
pub struct RadixOpen<I> {
    last: u64,
    len: usize,
    buckets: [Vec<(u64, I)>; 65],
}

impl<I> Default for RadixOpen<I> {
    fn default() -> Self {
        Self {
            last: 0,
            len: 0,
            buckets: std::array::from_fn(|_| Vec::new()),
        }
    }
}

impl<I> RadixOpen<I> {
    fn bucket(&self, key: u64) -> usize {
        (64 - (key ^ self.last).leading_zeros()) as usize
    }
}

impl<I: Copy> Open<f64, I> for RadixOpen<I> {
    /// Pushes `item` at `f`; a key below the last popped one (only by
    /// rounding in a consistent search) is raised to it.
    fn push(&mut self, f: f64, item: I) {
        let key = f.to_bits().max(self.last);
        let b = self.bucket(key);
        self.buckets[b].push((key, item));
        self.len += 1;
    }

    fn pop(&mut self) -> Option<I> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = self.buckets.iter().position(|b| !b.is_empty())?;
            let mut moved = std::mem::take(&mut self.buckets[i]);
            self.last = moved.iter().map(|&(k, _)| k).min()?;
            for &(k, v) in &moved {
                let b = self.bucket(k);
                self.buckets[b].push((k, v));
            }
            // Keep the allocation of the emptied bucket.
            moved.clear();
            self.buckets[i] = moved;
        }
        self.len -= 1;
        self.buckets[0].pop().map(|(_, v)| v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded generator for the workloads.
    fn generator(mut state: u64) -> impl FnMut() -> u32 {
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 33) as u32
        }
    }

    #[test]
    fn radix_open_pops_like_a_sorted_list() {
        // A monotone workload: each push is at least the last popped key.
        let mut heap = RadixOpen::default();
        let mut oracle: Vec<(f64, u32)> = Vec::new();
        let mut rand = generator(7);
        let mut last = 0.0;
        for round in 0..20_000u32 {
            if !rand().is_multiple_of(3) || oracle.is_empty() {
                let key = last + f64::from(rand() % 50) * 0.25;
                heap.push(key, round);
                oracle.push((key, round));
            } else {
                let v = heap.pop().unwrap();
                let min = oracle.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
                let at = oracle.iter().position(|e| e.1 == v).unwrap();
                assert_eq!(oracle[at].0, min, "popped a key above the minimum");
                last = min;
                oracle.swap_remove(at);
            }
        }
        while let Some(v) = heap.pop() {
            let at = oracle.iter().position(|e| e.1 == v).unwrap();
            oracle.swap_remove(at);
        }
        assert!(oracle.is_empty());
    }

    #[test]
    fn binary_open_pops_by_key_then_item() {
        let mut heap = BinaryOpen::default();
        let mut oracle: Vec<(f32, u32)> = Vec::new();
        let mut rand = generator(11);
        for _ in 0..5_000 {
            let (f, item) = ((rand() % 20) as f32 * 0.5, rand() % 100);
            heap.push(f, item);
            oracle.push((f, item));
        }
        oracle.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let popped: Vec<u32> = std::iter::from_fn(|| heap.pop()).collect();
        let expected: Vec<u32> = oracle.iter().map(|e| e.1).collect();
        assert_eq!(popped, expected);
    }

    /// A space of one kind, for the item tests.
    struct Line;
    impl Space for Line {
        type Node = u32;
        type Label = u32;
        type Cost = f32;
        fn heuristic(&self, _: u32, _: &u32) -> f32 {
            0.0
        }
        fn is_goal(&self, _: u32) -> bool {
            false
        }
        fn successors(
            &mut self,
            _: u32,
            _: &u32,
            _: impl FnMut(u32) -> bool,
            _: &mut Vec<crate::search::Step<u32, u32, f32>>,
        ) {
        }
    }

    #[test]
    fn arrivals_keep_where_they_come_from() {
        let start = <Arrival<u32, u32, f32> as Item<Line>>::new(3, None, 7, 0.0);
        assert_eq!(Item::<Line>::arrival(&start), Some((None, 7, 0.0)));
        let step = <Arrival<u32, u32, f32> as Item<Line>>::new(3, Some(5), 7, 1.5);
        assert_eq!(Item::<Line>::arrival(&step), Some((Some(5), 7, 1.5)));
        let other = <Arrival<u32, u32, f32> as Item<Line>>::new(3, Some(6), 7, 1.5);
        assert!(step < other);
    }
}
