//! The free leaves of an octree as an explicit graph: each empty leaf gets
//! an index, its cell, and the indices of the empty leaves that share a
//! face with it, in compressed rows (CSR). A search over the free space
//! then reads a leaf's neighbours instead of looking them up in the gray
//! leaves, and a segment walk steps from leaf to leaf through them.
//!
//! The empty leaves are implicit in [`LinearOctree`] (the gaps between gray
//! leaves); the graph makes them explicit at about 50 bytes a leaf, so it
//! suits octrees of a few million free leaves (a Moving AI map, a building
//! for a 1 m flyer), not a city at a bird's resolution: the build refuses
//! a graph whose [`FreeGraph::estimate_bytes`] exceeds its budget.

use std::ops::Range;

use glam::{U64Vec3, UVec3};
use rayon::prelude::*;

use super::leaves::{fill_gap, partition_from};
use super::{BuildLimits, FreeComponents, Leaf, LinearOctree, RootCube};
use crate::error::OctreeError;
use crate::geometry::Aabb;
use crate::morton::{MAX_LEVEL, MortonKey};
use crate::union_find::{find, union};

/// Leaves per parallel task of the build.
const CHUNK: usize = 4096;

/// Bytes a leaf takes: its key, cell, row start and about six neighbours.
const BYTES_PER_LEAF: u64 = 8 + 16 + 4 + 6 * 4;

/// An empty leaf's cell: its smallest corner in deepest-level units and
/// its level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Cell {
    corner: [u32; 3],
    level: u8,
}

impl Cell {
    fn of(key: MortonKey) -> Self {
        let shift = u32::from(MAX_LEVEL - key.level());
        Self {
            corner: (key.cell() << shift).to_array(),
            level: key.level(),
        }
    }

    /// Whether the deepest-level cell `deep` lies inside.
    fn holds(self, deep: U64Vec3) -> bool {
        let side = 1u64 << (MAX_LEVEL - self.level);
        (0..3).all(|i| {
            let lo = u64::from(self.corner[i]);
            deep[i] >= lo && deep[i] < lo + side
        })
    }
}

/// The empty leaves of one [`LinearOctree`] and their face adjacency. See
/// the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeGraph {
    /// The empty leaves, by ascending raw key ([`MortonKey::raw`]: by
    /// level, then along the curve), which is the order of the indices.
    keys: Vec<MortonKey>,
    cells: Vec<Cell>,
    /// Leaf `i`'s neighbours are `targets[rows[i]..rows[i + 1]]`.
    rows: Vec<u32>,
    targets: Vec<u32>,
    /// The octree it was built from, by its gray leaf count and depth: a
    /// cheap check that a walk is given the right one.
    gray_count: usize,
    depth: u8,
}

impl FreeGraph {
    /// An estimate of the bytes the graph of an octree with `empty_leaves`
    /// free leaves takes (what [`FreeGraph::build`] checks against the
    /// budget).
    #[must_use]
    pub fn estimate_bytes(empty_leaves: usize) -> u64 {
        empty_leaves as u64 * BYTES_PER_LEAF
    }

    /// Builds the graph of `tree`'s empty leaves, in parallel above a few
    /// thousand leaves (the same graph for any thread count).
    ///
    /// # Errors
    /// [`OctreeError::OverBudget`] when the estimate exceeds the budget of
    /// `limits` or the leaves or links outnumber `u32::MAX`;
    /// [`OctreeError::Cancelled`] when the flag of `limits` is set.
    pub fn build(tree: &LinearOctree, limits: &BuildLimits) -> Result<Self, OctreeError> {
        let empty = tree.empty_count();
        let estimate = Self::estimate_bytes(empty);
        limits.check_memory("free-leaf graph", estimate)?;
        let too_many = || OctreeError::OverBudget {
            what: "free-leaf graph (more than 2^32 leaves or links)".to_owned(),
            estimate,
            limit: limits.memory_budget,
        };
        u32::try_from(empty).map_err(|_| too_many())?;
        // The leaves in curve order, where a neighbour is found from a
        // nearby position, and each one's rank in key order.
        let mut curve = Vec::with_capacity(empty);
        tree.for_each_gap(|a, b| fill_gap(a, b, |k| curve.push(k)));
        let n = curve.len();
        let mut order: Vec<u32> = (0..n as u32).collect();
        order.par_sort_unstable_by_key(|&c| curve[c as usize].raw());
        let keys: Vec<MortonKey> = order.iter().map(|&c| curve[c as usize]).collect();
        let mut rank = vec![0u32; n];
        for (r, &c) in order.iter().enumerate() {
            rank[c as usize] = r as u32;
        }
        drop(order);
        let cells: Vec<Cell> = keys.par_iter().map(|&k| Cell::of(k)).collect();
        let parallel = crate::parallel::take(n > CHUNK);
        let pairs = adjacent_pairs(tree, &curve, &rank, limits, parallel)?;
        drop((curve, rank));
        u32::try_from(2 * pairs.len()).map_err(|_| too_many())?;
        let (rows, targets) = rows_of(&pairs, &keys, parallel);
        Ok(Self {
            keys,
            cells,
            rows,
            targets,
            gray_count: tree.gray_count(),
            depth: tree.depth(),
        })
    }

    /// The graph of `new`, made from this one (the graph of `old`), where
    /// `new` and `old` have the same root and depth and differ only inside
    /// the cells `dirty` (the buckets that
    /// [`LinearOctree::update_occupancy`] voxelised again): the free
    /// leaves of either tree that overlap those cells are dropped and
    /// added again, the rows of the leaves next to them are found again
    /// in `new`, and every other row is kept with its leaves renumbered.
    /// The same graph as [`FreeGraph::build`] over `new`.
    ///
    /// # Errors
    /// As [`FreeGraph::build`].
    pub fn update(
        &self,
        (old, new): (&LinearOctree, &LinearOctree),
        dirty: &[MortonKey],
        limits: &BuildLimits,
    ) -> Result<Self, OctreeError> {
        let region = region_of(old, new, dirty);
        let mut removed = vec![false; self.keys.len()];
        for range in &region {
            for key in free_leaves_between(old, range.clone()) {
                if let Some(i) = self.index_of(key) {
                    removed[i as usize] = true;
                }
            }
        }
        let mut added: Vec<MortonKey> = region
            .iter()
            .flat_map(|r| free_leaves_between(new, r.clone()))
            .collect();
        added.sort_unstable_by_key(|k| k.raw());
        let n = self.keys.len() - removed.iter().filter(|&&r| r).count() + added.len();
        let estimate = Self::estimate_bytes(n);
        limits.check_memory("free-leaf graph", estimate)?;
        let too_many = || OctreeError::OverBudget {
            what: "free-leaf graph (more than 2^32 leaves or links)".to_owned(),
            estimate,
            limit: limits.memory_budget,
        };
        u32::try_from(n).map_err(|_| too_many())?;
        limits.check_cancel()?;
        let merged = self.merged_keys(&removed, &added, n);
        let fresh = self.fresh_rows(new, &merged, &removed, &added);
        limits.check_cancel()?;
        let (rows, targets) = self.rows_after(new, &merged, &fresh);
        u32::try_from(targets.len()).map_err(|_| too_many())?;
        let cells = merged.keys.iter().map(|&k| Cell::of(k)).collect();
        Ok(Self {
            keys: merged.keys,
            cells,
            rows,
            targets,
            gray_count: new.gray_count(),
            depth: new.depth(),
        })
    }

    /// The `n` leaves after an update by raw key: the kept ones (not
    /// `removed`) and the `added` ones (sorted by raw key) merged.
    fn merged_keys(&self, removed: &[bool], added: &[MortonKey], n: usize) -> Merged {
        let mut keys = Vec::with_capacity(n);
        let mut is_added = Vec::with_capacity(n);
        let mut old_to_new = vec![u32::MAX; self.keys.len()];
        let mut next_added = added.iter().peekable();
        for (i, key) in self.keys.iter().enumerate() {
            while let Some(a) = next_added.next_if(|a| a.raw() < key.raw()) {
                keys.push(*a);
                is_added.push(true);
            }
            if !removed[i] {
                old_to_new[i] = keys.len() as u32;
                keys.push(*key);
                is_added.push(false);
            }
        }
        for a in next_added {
            keys.push(*a);
            is_added.push(true);
        }
        Merged {
            keys,
            is_added,
            old_to_new,
        }
    }

    /// Which leaves' rows are found again in `new`: the added ones, and
    /// the kept ones next to a removed or an added one.
    fn fresh_rows(
        &self,
        new: &LinearOctree,
        merged: &Merged,
        removed: &[bool],
        added: &[MortonKey],
    ) -> Vec<bool> {
        let mut fresh = merged.is_added.clone();
        for (i, _) in removed.iter().enumerate().filter(|(_, r)| **r) {
            for &j in self.neighbors(i as u32) {
                if let Some(&to) = merged
                    .old_to_new
                    .get(j as usize)
                    .filter(|&&t| t != u32::MAX)
                {
                    fresh[to as usize] = true;
                }
            }
        }
        let mut near = Vec::new();
        for &a in added {
            new.free_neighbors_into(a, super::Adjacency::Face, &mut near);
            for leaf in &near {
                if let Some(j) = merged.index_of(leaf.key) {
                    fresh[j as usize] = true;
                }
            }
        }
        fresh
    }

    /// The rows after an update: the `fresh` ones found in `new`, the
    /// others this graph's, renumbered (the same keys, so the same order).
    fn rows_after(
        &self,
        new: &LinearOctree,
        merged: &Merged,
        fresh: &[bool],
    ) -> (Vec<u32>, Vec<u32>) {
        let mut rows = Vec::with_capacity(merged.keys.len() + 1);
        let mut targets = Vec::with_capacity(self.targets.len());
        let mut near = Vec::new();
        let mut old = 0usize;
        for (i, key) in merged.keys.iter().enumerate() {
            rows.push(targets.len() as u32);
            if fresh[i] {
                new.free_neighbors_into(*key, super::Adjacency::Face, &mut near);
                targets.extend(near.iter().filter_map(|l| merged.index_of(l.key)));
            } else {
                while merged.old_to_new[old] != i as u32 {
                    old += 1;
                }
                let row = self.neighbors(old as u32);
                targets.extend(row.iter().map(|&j| merged.old_to_new[j as usize]));
            }
        }
        rows.push(targets.len() as u32);
        (rows, targets)
    }

    /// Number of free leaves.
    #[must_use]
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Whether there is no free leaf.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// The index of the free leaf `key`, `None` when it is not one.
    #[must_use]
    pub fn index_of(&self, key: MortonKey) -> Option<u32> {
        self.keys
            .binary_search_by_key(&key.raw(), |k| k.raw())
            .ok()
            .map(|i| i as u32)
    }

    /// The key of free leaf `i`.
    ///
    /// # Panics
    /// When `i` is not below [`FreeGraph::len`].
    #[must_use]
    pub fn key(&self, i: u32) -> MortonKey {
        self.keys[i as usize]
    }

    /// The free leaves that share a face with leaf `i`, in curve order
    /// (that of [`LinearOctree::free_neighbors_into`]).
    ///
    /// # Panics
    /// When `i` is not below [`FreeGraph::len`].
    #[must_use]
    pub fn neighbors(&self, i: u32) -> &[u32] {
        let i = i as usize;
        &self.targets[self.rows[i] as usize..self.rows[i + 1] as usize]
    }

    /// The bounds of free leaf `i` in `root` (the octree's root cube):
    /// [`RootCube::cell_bounds`] of its key, without decoding it.
    ///
    /// # Panics
    /// When `i` is not below [`FreeGraph::len`].
    #[must_use]
    pub fn bounds(&self, i: u32, root: &RootCube) -> Aabb {
        let cell = self.cells[i as usize];
        let shift = u32::from(MAX_LEVEL - cell.level);
        root.bounds_at(cell.level, UVec3::from_array(cell.corner) >> shift)
    }

    /// The component of every free leaf (by index), numbered as
    /// `components` (labelled from the same `tree`) numbers them: the
    /// graph's connected components, each named by a look-up of one of its
    /// leaves. A search's ends then find their components without
    /// labelling the buckets they lie in.
    #[must_use]
    pub fn component_labels(&self, tree: &LinearOctree, components: &FreeComponents) -> Vec<u32> {
        let n = self.keys.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for i in 0..n as u32 {
            for &j in self.neighbors(i) {
                if j > i {
                    union(&mut parent, i, j);
                }
            }
        }
        let mut named = vec![u32::MAX; n];
        let mut lookup = components.lookup(tree);
        (0..n as u32)
            .map(|i| {
                let root = find(&mut parent, i) as usize;
                if named[root] == u32::MAX {
                    // Every free leaf has a component.
                    named[root] = lookup.of(self.keys[i as usize]).unwrap_or(u32::MAX);
                }
                named[root]
            })
            .collect()
    }

    /// Heap bytes of the graph (every array, by capacity).
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.keys.capacity() * size_of::<MortonKey>()
            + self.cells.capacity() * size_of::<Cell>()
            + (self.rows.capacity() + self.targets.capacity()) * size_of::<u32>()
    }

    /// Whether this graph was built from `tree` (by a cheap check of its
    /// gray leaf count and depth).
    #[must_use]
    pub fn fits(&self, tree: &LinearOctree) -> bool {
        self.gray_count == tree.gray_count() && self.depth == tree.depth()
    }

    /// Whether free leaf `i` holds the deepest-level cell `deep`.
    pub(crate) fn holds(&self, i: u32, deep: U64Vec3) -> bool {
        self.cells[i as usize].holds(deep)
    }
}

/// The leaves of an updated graph ([`FreeGraph::update`]).
struct Merged {
    /// By raw key.
    keys: Vec<MortonKey>,
    /// Whether each was added (else kept).
    is_added: Vec<bool>,
    /// The new index of each old leaf, `u32::MAX` for one removed.
    old_to_new: Vec<u32>,
}

impl Merged {
    fn index_of(&self, key: MortonKey) -> Option<u32> {
        self.keys
            .binary_search_by_key(&key.raw(), |k| k.raw())
            .ok()
            .map(|i| i as u32)
    }
}

/// The deepest-level curve ranges, ascending and disjoint, that hold the
/// cells `dirty` and every free leaf of `old` or `new` that overlaps one
/// of them: every leaf of either tree lies inside them or outside.
fn region_of(old: &LinearOctree, new: &LinearOctree, dirty: &[MortonKey]) -> Vec<Range<u64>> {
    let mut ranges: Vec<Range<u64>> = Vec::with_capacity(dirty.len());
    for &d in dirty {
        let mut range = d.curve_range();
        for tree in [old, new] {
            let outer = tree.leaf_at_curve(range.start).key;
            if outer.contains(d) {
                let r = outer.curve_range();
                range = range.start.min(r.start)..range.end.max(r.end);
            }
        }
        ranges.push(range);
    }
    ranges.sort_unstable_by_key(|r| r.start);
    let mut merged: Vec<Range<u64>> = Vec::with_capacity(ranges.len());
    for r in ranges {
        match merged.last_mut() {
            Some(last) if r.start <= last.end => last.end = last.end.max(r.end),
            _ => merged.push(r),
        }
    }
    merged
}

/// The free leaves of `tree` inside `range` (whose ends no leaf of
/// `tree` straddles), in curve order.
fn free_leaves_between(tree: &LinearOctree, range: Range<u64>) -> Vec<MortonKey> {
    let mut out = Vec::new();
    let mut at = range.start;
    for key in tree.gray.keys_from(range.start).1 {
        let r = key.curve_range();
        if r.start >= range.end {
            break;
        }
        if r.start > at {
            fill_gap(at, r.start, |k| out.push(k));
        }
        at = at.max(r.end);
    }
    if at < range.end {
        fill_gap(at, range.end, |k| out.push(k));
    }
    out
}

/// Each pair of face-adjacent free leaves once, found from the leaf on
/// the negative side, as their ranks; `curve` holds the free leaves in
/// curve order, `rank` their indices. Chunks of leaves run in parallel and
/// are joined in order.
fn adjacent_pairs(
    tree: &LinearOctree,
    curve: &[MortonKey],
    rank: &[u32],
    limits: &BuildLimits,
    parallel: bool,
) -> Result<Vec<(u32, u32)>, OctreeError> {
    let n = curve.len();
    let chunk = |(c, part): (usize, &[MortonKey])| {
        if limits.cancelled() {
            return None;
        }
        let mut near = Vec::new();
        let mut pairs = Vec::with_capacity(part.len() * 3);
        for (i, &key) in (c * CHUNK..).zip(part) {
            near.clear();
            tree.free_neighbors_ahead(key, &mut near);
            for leaf in &near {
                // A neighbour lies near on the curve, mostly.
                let start = leaf.key.curve_start();
                let j = partition_from(n, i, |x| curve[x].curve_start() < start);
                // Every empty leaf is in `curve`.
                if curve.get(j) == Some(&leaf.key) {
                    pairs.push((rank[i], rank[j]));
                }
            }
        }
        Some(pairs)
    };
    let parts: Vec<Option<Vec<(u32, u32)>>> = if parallel {
        curve.par_chunks(CHUNK).enumerate().map(chunk).collect()
    } else {
        curve.chunks(CHUNK).enumerate().map(chunk).collect()
    };
    limits.check_cancel()?;
    Ok(parts.into_iter().flatten().flatten().collect())
}

/// The compressed rows of `pairs` over the leaves `keys`: each pair in
/// both rows, each row in curve order.
fn rows_of(pairs: &[(u32, u32)], keys: &[MortonKey], parallel: bool) -> (Vec<u32>, Vec<u32>) {
    // The degrees, their running sums, then the pairs' ends.
    let mut rows = vec![0u32; keys.len() + 1];
    for &(i, j) in pairs {
        rows[i as usize + 1] += 1;
        rows[j as usize + 1] += 1;
    }
    for i in 1..rows.len() {
        rows[i] += rows[i - 1];
    }
    let mut fill = rows.clone();
    let mut targets = vec![0u32; 2 * pairs.len()];
    for &(i, j) in pairs {
        for (from, to) in [(i, j), (j, i)] {
            let at = &mut fill[from as usize];
            targets[*at as usize] = to;
            *at += 1;
        }
    }
    let mut rest = targets.as_mut_slice();
    let mut slices = Vec::with_capacity(keys.len());
    for w in rows.windows(2) {
        let (row, tail) = rest.split_at_mut((w[1] - w[0]) as usize);
        slices.push(row);
        rest = tail;
    }
    let by_curve = |row: &mut [u32]| row.sort_unstable_by_key(|&t| keys[t as usize]);
    if parallel {
        slices.into_par_iter().for_each(by_curve);
    } else {
        slices.into_iter().for_each(by_curve);
    }
    (rows, targets)
}

/// Where a segment walk over a graph stands: the free leaf it is in, if
/// any, found from the last one's neighbours.
pub(crate) struct GraphCursor<'a> {
    pub(crate) graph: &'a FreeGraph,
    pub(crate) at: Option<u32>,
}

impl GraphCursor<'_> {
    /// The free leaf holding `deep` among the current leaf and its
    /// neighbours (moving there), or `None` when none of them does.
    pub(crate) fn step(&mut self, deep: U64Vec3) -> Option<Leaf> {
        let i = self.at?;
        let graph = self.graph;
        let found = if graph.holds(i, deep) {
            Some(i)
        } else {
            graph
                .neighbors(i)
                .iter()
                .copied()
                .find(|&j| graph.holds(j, deep))
        };
        found.map(|j| {
            self.at = Some(j);
            Leaf {
                key: graph.key(j),
                gray: None,
            }
        })
    }

    /// After a leaf was found another way: the cursor moves to it when it
    /// is free.
    pub(crate) fn moved_to(&mut self, leaf: Leaf) {
        self.at = if leaf.is_empty() {
            self.graph.index_of(leaf.key)
        } else {
            None
        };
    }
}

#[cfg(test)]
mod tests;
