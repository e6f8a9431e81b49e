//! Connected components of the empty leaves: which free regions reach
//! which across shared faces, and which touch the root cube's boundary
//! (the scene's outside).
//!
//! Two empty leaves are joined when they share a face of positive area,
//! the adjacency a flight search moves across by default; a query whose
//! ends lie in different components has no path, and can be answered
//! before any search.
//!
//! Labelling works on two levels. The cells [`BUCKET_LEVELS`] levels above
//! the deepest (*buckets* of up to 64^3 deepest cells, as in the
//! voxeliser) that hold gray leaves are labelled on their own: a bitmap of
//! their gray cells with one `u64` row along x per (y, z), the free runs of
//! each row joined to the overlapping runs of the rows below in y and z by
//! a union-find. Above them the *upper leaves* (coarse empty leaves, gray
//! leaves and buckets) are joined by same-size neighbour look-ups, a
//! bucket's face described by the runs of its free face cells with their
//! local labels. Buckets are labelled in parallel and collected in Morton
//! order, and every label is the rank of its component's first cell along
//! the curve, so the labels do not depend on the thread count.
//!
//! Only the labels of the upper leaves are kept (a bucket's local labels
//! mapped to components); a look-up inside a bucket with more than one
//! free component labels that bucket again (tens of microseconds).

use glam::{DVec3, UVec3, Vec3};
use rayon::prelude::*;

use super::gray::Gray;
use super::leaves::{CURVE_END, fill_gap};
use super::{InvariantError, LinearOctree, RootCube};
use crate::morton::{MAX_LEVEL, MortonKey, decode};
use crate::union_find::{dense_labels, union};

mod bucket;
use bucket::{BucketLabels, BucketSummary, FaceRun, join_faces};

/// Levels between a bucket and the deepest cells (64 cells a side).
pub const BUCKET_LEVELS: u8 = 6;

/// Buckets below which labelling runs on one thread.
const PARALLEL_BUCKETS: usize = 16;

/// The six face directions: -x, +x, -y, +y, -z, +z (face `2 * axis + side`).
const FACES: [[i8; 3]; 6] = [
    [-1, 0, 0],
    [1, 0, 0],
    [0, -1, 0],
    [0, 1, 0],
    [0, 0, -1],
    [0, 0, 1],
];

/// The connected components of a [`LinearOctree`]'s empty leaves under
/// face adjacency. Built by [`LinearOctree::free_components`]; the look-ups
/// take the same octree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FreeComponents {
    depth: u8,
    bucket_level: u8,
    /// Upper leaves (coarse empty leaves, gray leaves at or above the
    /// bucket level, buckets holding gray leaves), in Morton order.
    keys: Vec<MortonKey>,
    /// Per upper leaf, where its labels start in `labels`; one more entry
    /// than `keys`. A coarse empty leaf has one label, a gray leaf none, a
    /// bucket one per free component of its own.
    first: Vec<u32>,
    /// Component of each (upper leaf, local component).
    labels: Vec<u32>,
    /// Per component, whether it touches the root cube's boundary.
    open: Vec<bool>,
}

/// The arrays of [`FreeComponents`] as plain numbers, for saved octrees;
/// [`FreeComponents::from_raw`] checks them against the octree.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RawComponents {
    /// Raw Morton keys of the upper leaves.
    pub keys: Vec<u64>,
    /// Label offsets, one more than `keys`.
    pub first: Vec<u32>,
    /// Components.
    pub labels: Vec<u32>,
    /// Per component, 1 when it touches the root cube's boundary.
    pub open: Vec<u8>,
}

impl LinearOctree {
    /// Labels the connected components of the empty leaves (face
    /// adjacency). Deterministic: the same labels for any number of
    /// threads.
    #[must_use]
    pub fn free_components(&self) -> FreeComponents {
        FreeComponents::label(self, true)
    }

    /// [`LinearOctree::free_components`] on the calling thread only.
    #[must_use]
    pub fn free_components_serial(&self) -> FreeComponents {
        FreeComponents::label(self, false)
    }
}

/// One upper leaf while labelling.
enum Upper {
    Empty,
    Gray,
    /// A bucket that holds deeper gray leaves.
    Bucket,
}

/// Components ranked by their first node along the curve: each node's
/// component, and per component whether one of its nodes is open.
fn ranked(parent: &mut [u32], node_open: &[bool]) -> (Vec<u32>, Vec<bool>) {
    let (labels, count) = dense_labels(parent);
    let mut open = vec![false; count];
    for (n, &o) in node_open.iter().enumerate() {
        open[labels[n] as usize] |= o;
    }
    (labels, open)
}

/// The upper leaves of an octree with gray leaves `gray`, in Morton order:
/// gray leaves at or above `bucket_level`, the buckets at that level that
/// hold deeper gray leaves, and the empty cells of the gaps between them.
fn upper_leaves(gray: &Gray, bucket_level: u8) -> (Vec<MortonKey>, Vec<Upper>) {
    let mut keys: Vec<MortonKey> = Vec::new();
    let mut kinds: Vec<Upper> = Vec::new();
    let mut at = 0u64;
    let mut rest = gray.keys();
    while let Some(key) = rest.next() {
        let (upper, kind) = if key.level() <= bucket_level {
            (key, Upper::Gray)
        } else {
            let bucket = key.ancestor(bucket_level).unwrap_or(key);
            // On past the bucket's gray leaves.
            rest = gray.keys_from(bucket.curve_range().end).1;
            (bucket, Upper::Bucket)
        };
        let range = upper.curve_range();
        fill_gap(at, range.start, |k| {
            keys.push(k);
            kinds.push(Upper::Empty);
        });
        at = range.end;
        keys.push(upper);
        kinds.push(kind);
    }
    fill_gap(at, CURVE_END, |k| {
        keys.push(k);
        kinds.push(Upper::Empty);
    });
    (keys, kinds)
}

impl FreeComponents {
    #[expect(
        clippy::too_many_lines,
        reason = "the labelling's three phases share their buffers; apart they would pass them all"
    )]
    fn label(tree: &LinearOctree, parallel: bool) -> Self {
        let depth = tree.depth;
        let bucket_level = depth.saturating_sub(BUCKET_LEVELS);
        let (keys, kinds) = upper_leaves(&tree.gray, bucket_level);
        // Buckets, each on its own.
        let bucket_ids: Vec<usize> = (0..kinds.len())
            .filter(|&u| matches!(kinds[u], Upper::Bucket))
            .collect();
        let summarise = |scratch: &mut BucketLabels, &u: &usize| {
            scratch.fill(keys[u], tree.gray_keys_in(keys[u]), depth);
            scratch.summary()
        };
        let summaries: Vec<BucketSummary> =
            if crate::parallel::take(parallel && bucket_ids.len() >= PARALLEL_BUCKETS) {
                bucket_ids
                    .par_iter()
                    .map_init(BucketLabels::empty, summarise)
                    .collect()
            } else {
                let mut scratch = BucketLabels::empty();
                bucket_ids
                    .iter()
                    .map(|u| summarise(&mut scratch, u))
                    .collect()
            };
        let mut summary_of = vec![u32::MAX; kinds.len()];
        for (s, &u) in bucket_ids.iter().enumerate() {
            summary_of[u] = s as u32;
        }
        let mut first = Vec::with_capacity(keys.len() + 1);
        let mut nodes = 0u32;
        for (u, kind) in kinds.iter().enumerate() {
            first.push(nodes);
            nodes += match kind {
                Upper::Empty => 1,
                Upper::Gray => 0,
                Upper::Bucket => summaries[summary_of[u] as usize].count,
            };
        }
        first.push(nodes);
        let mut parent: Vec<u32> = (0..nodes).collect();
        let mut node_open = vec![false; nodes as usize];
        let face_of = |u: usize, f: usize| -> Option<&[FaceRun]> {
            match kinds[u] {
                Upper::Bucket => Some(&summaries[summary_of[u] as usize].faces[f]),
                _ => None,
            }
        };
        for u in 0..keys.len() {
            if first[u] == first[u + 1] {
                continue;
            }
            for (f, delta) in FACES.iter().enumerate() {
                let Some(next) = keys[u].neighbor(*delta) else {
                    match face_of(u, f) {
                        Some(runs) => {
                            for run in runs {
                                node_open[(first[u] + run.label) as usize] = true;
                            }
                        }
                        None => node_open[first[u] as usize] = true,
                    }
                    continue;
                };
                let v = keys.partition_point(|k| k.curve_start() <= next.curve_start()) - 1;
                if keys[v].level() > next.level() || first[v] == first[v + 1] {
                    // Smaller leaves there find this one themselves; gray
                    // leaves join nothing.
                    continue;
                }
                match (face_of(u, f), face_of(v, f ^ 1)) {
                    (None, None) => union(&mut parent, first[u], first[v]),
                    (Some(runs), None) => {
                        for run in runs {
                            union(&mut parent, first[u] + run.label, first[v]);
                        }
                    }
                    (None, Some(runs)) => {
                        for run in runs {
                            union(&mut parent, first[u], first[v] + run.label);
                        }
                    }
                    (Some(a), Some(b)) => join_faces(&mut parent, (first[u], a), (first[v], b)),
                }
            }
        }
        let (labels, open) = ranked(&mut parent, &node_open);
        Self {
            depth,
            bucket_level,
            keys,
            first,
            labels,
            open,
        }
    }

    /// Number of components.
    #[must_use]
    pub fn count(&self) -> usize {
        self.open.len()
    }

    /// Whether component `c` touches the root cube's boundary (free space
    /// that reaches the scene's outside); a component that does not is a
    /// sealed pocket.
    #[must_use]
    pub fn is_open(&self, c: u32) -> bool {
        self.open.get(c as usize).copied().unwrap_or(false)
    }

    /// Bytes of heap the arrays use.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.keys.capacity() * 8
            + (self.first.capacity() + self.labels.capacity()) * 4
            + self.open.capacity()
    }

    /// The upper leaf holding deepest-level curve position `position`.
    fn upper_at(&self, position: u64) -> usize {
        self.keys
            .partition_point(|k| k.curve_start() <= position)
            .saturating_sub(1)
    }

    /// A look-up that remembers the last bucket it labelled again.
    #[must_use]
    pub fn lookup<'a>(&'a self, tree: &'a LinearOctree) -> ComponentLookup<'a> {
        ComponentLookup {
            components: self,
            tree,
            cached: None,
        }
    }

    /// The arrays as plain numbers.
    #[must_use]
    pub fn to_raw(&self) -> RawComponents {
        RawComponents {
            keys: self.keys.iter().map(|k| k.raw()).collect(),
            first: self.first.clone(),
            labels: self.labels.clone(),
            open: self.open.iter().map(|&o| u8::from(o)).collect(),
        }
    }

    /// Components read back for `tree`. The upper leaves must be those
    /// `tree` gives (checked), every offset and label in range; the
    /// labels themselves are trusted (saved files carry a checksum).
    ///
    /// # Errors
    /// The first array that does not fit.
    pub fn from_raw(raw: RawComponents, tree: &LinearOctree) -> Result<Self, InvariantError> {
        let bad = |what: &str| Err(InvariantError(format!("components: {what}")));
        let depth = tree.depth;
        let bucket_level = depth.saturating_sub(BUCKET_LEVELS);
        let mut keys = Vec::with_capacity(raw.keys.len());
        let mut at = 0u64;
        for &k in &raw.keys {
            let Some(key) = MortonKey::from_raw(k) else {
                return bad("an upper leaf is not a Morton key");
            };
            let range = key.curve_range();
            if range.start != at || key.level() > bucket_level {
                return bad("the upper leaves do not tile the root cube in order");
            }
            at = range.end;
            keys.push(key);
        }
        if at != CURVE_END {
            return bad("the upper leaves do not cover the root cube");
        }
        if raw.first.len() != keys.len() + 1
            || raw.first.first() != Some(&0)
            || raw.first.windows(2).any(|w| w[0] > w[1])
            || raw.first.last().map(|&n| n as usize) != Some(raw.labels.len())
        {
            return bad("label offsets out of order or range");
        }
        if raw.labels.iter().any(|&l| l as usize >= raw.open.len())
            || raw.open.iter().any(|&o| o > 1)
        {
            return bad("a label or open flag out of range");
        }
        // Every upper leaf must match the tree: a gray leaf, a bucket with
        // gray leaves (at the bucket level), or an empty cell of a gap.
        for (u, key) in keys.iter().enumerate() {
            let n = raw.first[u + 1] - raw.first[u];
            let inside = tree.leaf_at_curve(key.curve_start());
            let ok = if inside.key == *key {
                // A leaf of the tree itself: gray (no label) or empty (one).
                n == u32::from(inside.is_empty())
            } else {
                // A bucket holding deeper gray leaves.
                key.level() == bucket_level && inside.key.level() > key.level()
            };
            if !ok {
                return bad("an upper leaf does not match the octree");
            }
        }
        Ok(Self {
            depth,
            bucket_level,
            keys,
            first: raw.first,
            labels: raw.labels,
            open: raw.open.into_iter().map(|o| o == 1).collect(),
        })
    }

    /// The box of free cells of component `c` that holds the point of the
    /// component nearest `p` (local frame), and that point's distance:
    /// `(min, max, distance)`, local frame in `f64`. The nearest point is
    /// `p` clamped to the box; a point a hair inside it lies in `c`.
    #[must_use]
    pub fn nearest_box(&self, tree: &LinearOctree, c: u32, p: Vec3) -> Option<(DVec3, DVec3, f64)> {
        let root = tree.root();
        let pd = p.as_dvec3();
        let mut candidates: Vec<(f64, usize)> = (0..self.keys.len())
            .filter(|&u| self.upper_labels(u).contains(&c))
            .map(|u| {
                let (lo, hi) = cell_box(root, self.keys[u]);
                (pd.clamp(lo, hi).distance(pd), u)
            })
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut best: Option<(f64, DVec3, DVec3)> = None;
        for (d, u) in candidates {
            if best.is_some_and(|b| b.0 <= d) {
                break;
            }
            let key = self.keys[u];
            if self.is_empty_leaf(tree, u) {
                let (lo, hi) = cell_box(root, key);
                best = Some((d, lo, hi));
                continue;
            }
            let local = self.bucket(tree, u);
            let base = key.cell() << (self.depth - key.level());
            let cell = root.cell_size(self.depth);
            for r in 0..local.side * local.side {
                let (z, y) = (r / local.side, r % local.side);
                for i in local.row(r) {
                    if self.upper_labels(u).get(local.run_label[i] as usize) != Some(&c) {
                        continue;
                    }
                    let (s, e) = local.runs[i];
                    let lo_c = base + UVec3::new(u32::from(s), y, z);
                    let lo = root.min.as_dvec3() + lo_c.as_dvec3() * cell;
                    let hi = lo + DVec3::new(f64::from(e - s), 1.0, 1.0) * cell;
                    let dist = pd.clamp(lo, hi).distance(pd);
                    if best.is_none_or(|b| dist < b.0) {
                        best = Some((dist, lo, hi));
                    }
                }
            }
        }
        best.map(|(d, lo, hi)| (lo, hi, d))
    }

    fn upper_labels(&self, u: usize) -> &[u32] {
        &self.labels[self.first[u] as usize..self.first[u + 1] as usize]
    }

    /// Whether upper leaf `u` is an empty leaf of `tree` (free all
    /// through), not a bucket or a gray leaf.
    fn is_empty_leaf(&self, tree: &LinearOctree, u: usize) -> bool {
        tree.leaf_at_curve(self.keys[u].curve_start()).key == self.keys[u]
    }

    fn bucket(&self, tree: &LinearOctree, u: usize) -> BucketLabels {
        let key = self.keys[u];
        BucketLabels::new(key, tree.gray_keys_in(key), self.depth)
    }
}

/// Component look-ups over one octree; see [`FreeComponents::lookup`].
pub struct ComponentLookup<'a> {
    components: &'a FreeComponents,
    tree: &'a LinearOctree,
    cached: Option<(usize, BucketLabels)>,
}

impl ComponentLookup<'_> {
    /// The component of the free cell at deepest-level curve position
    /// `position`, `None` in a gray leaf.
    pub fn at_curve(&mut self, position: u64) -> Option<u32> {
        let fc = self.components;
        if !self.tree.leaf_at_curve(position).is_empty() {
            return None;
        }
        let u = fc.upper_at(position);
        let labels = fc.upper_labels(u);
        match labels.len() {
            0 => None,
            1 => Some(labels[0]),
            _ => {
                if self.cached.as_ref().is_none_or(|c| c.0 != u) {
                    self.cached = Some((u, fc.bucket(self.tree, u)));
                }
                let local = &self.cached.as_ref()?.1;
                let key = fc.keys[u];
                let deep = decode(position) >> u32::from(MAX_LEVEL - fc.depth);
                let cell = deep - (key.cell() << (fc.depth - key.level()));
                local
                    .label_at(cell)
                    // `get`: a saved file whose bucket holds fewer labels
                    // than its labelling has components (it passed the
                    // checksum, not a relabelling) answers `None`.
                    .and_then(|l| labels.get(l as usize).copied())
            }
        }
    }

    /// The component of the empty leaf `key` (or of any cell inside one).
    pub fn of(&mut self, key: MortonKey) -> Option<u32> {
        self.at_curve(key.curve_start())
    }

    /// The component at point `p` (local frame), `None` in a gray leaf.
    pub fn at_point(&mut self, p: Vec3) -> Option<u32> {
        let cell = self.tree.root().cell_of(p, MAX_LEVEL);
        self.at_curve(crate::morton::encode(cell))
    }
}

fn cell_box(root: RootCube, key: MortonKey) -> (DVec3, DVec3) {
    let h = root.cell_size(key.level());
    let lo = root.min.as_dvec3() + key.cell().as_dvec3() * h;
    (lo, lo + DVec3::splat(h))
}

#[cfg(test)]
mod tests;
