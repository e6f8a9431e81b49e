//! Per-node records of a search: the best cost found, the parent, the
//! label and whether the node is closed.
//!
//! [`HashTable`] suits sparse keys (octree leaves); [`DenseTable`] a graph
//! of known size searched again and again (its arrays are kept between
//! searches and reset by a generation stamp, not cleared); [`PagedTable`]
//! a huge index space of which a search touches a small part (a voxel
//! grid: pages of 1,024 compact records allocated on first write).

use std::hash::Hash;

use rustc_hash::FxHashMap;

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
    /// The record of `node`, fresh when the search has not written it.
    fn get(&mut self, node: N) -> Record<N, L, C>;
    /// Writes the record of `node`.
    fn set(&mut self, node: N, record: Record<N, L, C>);
    /// Whether `node` is closed.
    fn closed(&mut self, node: N) -> bool {
        self.get(node).closed
    }
    /// Lowers the cost of `node` to `g` (a node that is not closed),
    /// keeping the rest of its record.
    fn set_g(&mut self, node: N, g: C)
    where
        N: Copy,
    {
        let record = Record {
            g,
            ..self.get(node)
        };
        self.set(node, record);
    }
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

impl<N: Copy + Eq + Hash, L: Copy + Default, C: Cost> Table<N, L, C> for HashTable<N, L, C> {
    fn get(&mut self, node: N) -> Record<N, L, C> {
        self.map.get(&node).copied().unwrap_or_else(Record::fresh)
    }
    fn set(&mut self, node: N, record: Record<N, L, C>) {
        self.map.insert(node, record);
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

impl<L: Copy + Default, C: Cost> Table<u32, L, C> for DenseTable<L, C> {
    fn get(&mut self, node: u32) -> Record<u32, L, C> {
        let i = node as usize;
        if self.stamp[i] == self.generation {
            self.records[i]
        } else {
            Record::fresh()
        }
    }
    fn set(&mut self, node: u32, record: Record<u32, L, C>) {
        let i = node as usize;
        self.stamp[i] = self.generation;
        self.records[i] = record;
    }
    fn closed(&mut self, node: u32) -> bool {
        let i = node as usize;
        self.stamp[i] == self.generation && self.records[i].closed
    }
    fn set_g(&mut self, node: u32, g: C) {
        let i = node as usize;
        if self.stamp[i] != self.generation {
            self.stamp[i] = self.generation;
            self.records[i] = Record::fresh();
        }
        self.records[i].g = g;
    }
}

/// Records a page (measured: 1,024 records keep a short search's pages
/// few and cheap to fill; 4,096 made short grid searches 1.2-1.8x slower).
const PAGE_BITS: u32 = 10;

/// A [`PagedTable`] record: the parent as an index, `u32::MAX` for none
/// (16 bytes with an `f64` cost, where a [`Record`] takes 24).
#[derive(Clone, Copy)]
struct Slot<C> {
    g: C,
    parent: u32,
    closed: bool,
}

/// One page of a [`PagedTable`].
type Page<C> = Box<[Slot<C>]>;

/// Records of nodes `0..n` (below `u32::MAX`) without labels, in pages of
/// 1,024 compact records allocated on first write: direct indexing like
/// an array, memory like a hash map. Only the page pointers (one per
/// 1,024 nodes) are allocated per search; nothing of size `n` is cleared.
pub struct PagedTable<C> {
    pages: Vec<Option<Page<C>>>,
}

impl<C> PagedTable<C> {
    /// A table for nodes `0..n`.
    ///
    /// # Panics
    /// When `n` exceeds `u32::MAX` (the index `u32::MAX` marks "no parent").
    #[must_use]
    pub fn new(n: usize) -> Self {
        assert!(
            u32::try_from(n).is_ok(),
            "{n} nodes: a paged table holds fewer than 2^32"
        );
        Self {
            pages: std::iter::repeat_with(|| None)
                .take(n.div_ceil(1 << PAGE_BITS))
                .collect(),
        }
    }
}

impl<C: Cost> Table<u32, (), C> for PagedTable<C> {
    fn get(&mut self, node: u32) -> Record<u32, (), C> {
        let Some(page) = &self.pages[(node >> PAGE_BITS) as usize] else {
            return Record::fresh();
        };
        let slot = page[(node & ((1 << PAGE_BITS) - 1)) as usize];
        Record {
            g: slot.g,
            parent: (slot.parent != u32::MAX).then_some(slot.parent),
            label: (),
            closed: slot.closed,
        }
    }
    fn set(&mut self, node: u32, record: Record<u32, (), C>) {
        let fresh = Slot {
            g: C::INFINITY,
            parent: u32::MAX,
            closed: false,
        };
        let page = self.pages[(node >> PAGE_BITS) as usize]
            .get_or_insert_with(|| vec![fresh; 1 << PAGE_BITS].into_boxed_slice());
        page[(node & ((1 << PAGE_BITS) - 1)) as usize] = Slot {
            g: record.g,
            parent: record.parent.unwrap_or(u32::MAX),
            closed: record.closed,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every table answers like a map of records: fresh until written,
    /// then what was written.
    #[test]
    fn tables_keep_what_was_written() {
        let fresh = Record::<u32, (), f64>::fresh();
        let mut paged = PagedTable::<f64>::new(5000);
        let mut dense = DenseTable::<(), f64>::default();
        dense.reset(5000);
        let mut hash = HashTable::<u32, (), f64>::default();
        for t in [
            &mut paged as &mut dyn Table<u32, (), f64>,
            &mut dense,
            &mut hash,
        ] {
            assert_eq!(t.get(4999), fresh);
            let r = Record {
                g: 2.5,
                parent: Some(7),
                label: (),
                closed: true,
            };
            t.set(4999, r);
            t.set(3, Record { parent: None, ..r });
            assert_eq!(t.get(4999), r);
            assert_eq!(t.get(3).parent, None);
            assert_eq!(t.get(1024), fresh);
        }
        // A reset forgets the search before it.
        dense.reset(5000);
        assert_eq!(dense.get(4999), fresh);
    }
}
