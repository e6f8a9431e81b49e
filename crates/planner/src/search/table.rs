//! Per-node records of a search: the best cost found, the parent, the
//! label and whether the node is closed.
//!
//! [`HashTable`] suits sparse keys (octree leaves); [`DenseTable`] a graph
//! of known size searched again and again (its arrays are kept between
//! searches and reset by a generation stamp, not cleared); [`PagedTable`]
//! a huge index space of which a search touches a small part (a voxel
//! grid: pages of 4,096 records allocated on first touch).

use rustc_hash::FxHashMap;

use std::hash::Hash;

use super::Cost;

/// A node's record (node `N`, label `L`, cost `C`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record<N, L, C> {
    /// The best cost from the start found so far.
    pub g: C,
    /// The node it was reached from; `None` for the start and for nodes
    /// not reached yet.
    pub parent: Option<N>,
    /// What the move into it carried.
    pub label: L,
    /// Whether the node was expanded (its cost is final).
    pub closed: bool,
}

impl<N, L: Default, C: Cost> Record<N, L, C> {
    /// A node not reached yet.
    #[must_use]
    pub fn fresh() -> Self {
        Self {
            g: C::INFINITY,
            parent: None,
            label: L::default(),
            closed: false,
        }
    }
}

/// Where a search keeps its records.
pub trait Table<N, L, C> {
    /// The record of `node`, fresh when the search has not touched it.
    fn record(&mut self, node: N) -> &mut Record<N, L, C>;
}

/// Records in a hash map: memory follows the nodes touched.
pub struct HashTable<N, L, C> {
    map: FxHashMap<N, Record<N, L, C>>,
}

impl<N, L, C> Default for HashTable<N, L, C> {
    fn default() -> Self {
        Self {
            map: FxHashMap::default(),
        }
    }
}

impl<N: Eq + Hash, L: Default, C: Cost> Table<N, L, C> for HashTable<N, L, C> {
    fn record(&mut self, node: N) -> &mut Record<N, L, C> {
        self.map.entry(node).or_insert_with(Record::fresh)
    }
}

/// Records of nodes `0..n` in arrays kept between searches: a search
/// starts with [`DenseTable::reset`], which costs nothing per node (a
/// record whose stamp is not this search's is fresh).
pub struct DenseTable<L, C> {
    records: Vec<Record<u32, L, C>>,
    stamp: Vec<u32>,
    generation: u32,
}

impl<L, C> Default for DenseTable<L, C> {
    fn default() -> Self {
        Self {
            records: Vec::new(),
            stamp: Vec::new(),
            generation: 0,
        }
    }
}

impl<L: Copy + Default, C: Cost> DenseTable<L, C> {
    /// Makes every record of nodes `0..n` fresh for a new search.
    pub fn reset(&mut self, n: usize) {
        if self.stamp.len() != n {
            self.records = vec![Record::fresh(); n];
            self.stamp = vec![0; n];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.fill(0);
            self.generation = 1;
        }
    }
}

impl<L: Default, C: Cost> Table<u32, L, C> for DenseTable<L, C> {
    fn record(&mut self, node: u32) -> &mut Record<u32, L, C> {
        let i = node as usize;
        if self.stamp[i] != self.generation {
            self.stamp[i] = self.generation;
            self.records[i] = Record::fresh();
        }
        &mut self.records[i]
    }
}

/// Records a page.
const PAGE_BITS: u32 = 12;

/// One page of a [`PagedTable`].
type Page<L, C> = Box<[Record<u32, L, C>]>;

/// Records of nodes `0..n` in pages of 4,096 allocated on first touch:
/// direct indexing like an array, memory like a hash map. Only the page
/// pointers (one per 4,096 nodes) are allocated per search; nothing of
/// size `n` is cleared.
pub struct PagedTable<L, C> {
    pages: Vec<Option<Page<L, C>>>,
}

impl<L, C> PagedTable<L, C> {
    /// A table for nodes `0..n`.
    #[must_use]
    pub fn new(n: usize) -> Self {
        Self {
            pages: std::iter::repeat_with(|| None)
                .take(n.div_ceil(1 << PAGE_BITS))
                .collect(),
        }
    }
}

impl<L: Copy + Default, C: Cost> Table<u32, L, C> for PagedTable<L, C> {
    fn record(&mut self, node: u32) -> &mut Record<u32, L, C> {
        let page = self.pages[(node >> PAGE_BITS) as usize]
            .get_or_insert_with(|| vec![Record::fresh(); 1 << PAGE_BITS].into_boxed_slice());
        &mut page[(node & ((1 << PAGE_BITS) - 1)) as usize]
    }
}
