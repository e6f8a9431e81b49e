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

use super::{CURVE_END, InvariantError, LinearOctree, RootCube, fill_gap};
use crate::morton::{MAX_LEVEL, MortonKey, decode};
use crate::union_find::{dense_labels, union};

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

/// Two levels of a local Morton code (6 bits: x, y, z, x, y, z) to x in
/// bits 0-1, y in bits 8-9 and z in bits 16-17.
const LOCAL_DECODE: [u32; 64] = {
    let mut table = [0u32; 64];
    let mut c = 0;
    while c < 64 {
        let (x, y, z) = (
            (c & 1) | ((c >> 2) & 2),
            ((c >> 1) & 1) | ((c >> 3) & 2),
            ((c >> 2) & 1) | ((c >> 4) & 2),
        );
        table[c] = (x | (y << 8) | (z << 16)) as u32;
        c += 1;
    }
    table
};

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

/// A free run of one face of a bucket: face cells `start..end` (index
/// `v * side + u`, `u` and `v` the other two axes in order) with their
/// local label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct FaceRun {
    start: u32,
    end: u32,
    label: u32,
}

/// One bucket labelled on its own.
struct BucketLabels {
    side: u32,
    /// Per row (`z * side + y`), where its runs start; one more than rows.
    row_start: Vec<u32>,
    /// Free runs `[start, end)` along x.
    runs: Vec<(u8, u8)>,
    /// Local component of each run.
    run_label: Vec<u32>,
    count: u32,
    /// Gray bits per row (scratch, kept for reuse).
    rows: Vec<u64>,
}

/// What the upper level keeps of a bucket while joining.
struct BucketSummary {
    count: u32,
    faces: [Vec<FaceRun>; 6],
}

/// Sets the gray bits of the deepest cells `octants` (bit `i` for octant
/// `i`) of the 2^3 block with local Morton code `block`.
fn flush_block(rows: &mut [u64], side: u32, block: u64, octants: u32) {
    if octants == 0 {
        return;
    }
    // A power of two: masking the row index proves it in range.
    let row_mask = rows.len() - 1;
    let code = block as usize;
    let v = LOCAL_DECODE[code & 63]
        | (LOCAL_DECODE[(code >> 6) & 63] << 2)
        | (LOCAL_DECODE[(code >> 12) & 63] << 4);
    let (x, y, z) = (2 * (v & 63), 2 * ((v >> 8) & 63), 2 * (v >> 16));
    for (dz, dy) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        let bits = u64::from((octants >> (2 * dy + 4 * dz)) & 3);
        if bits != 0 {
            rows[((z + dz) * side + y + dy) as usize & row_mask] |= bits << x;
        }
    }
}

impl BucketLabels {
    fn empty() -> Self {
        Self {
            side: 0,
            row_start: Vec::new(),
            runs: Vec::new(),
            run_label: Vec::new(),
            count: 0,
            rows: Vec::new(),
        }
    }

    /// Labels the free cells of `bucket`, whose gray leaves are `gray`
    /// (all inside it and deeper), at level `depth`.
    fn new(bucket: MortonKey, gray: &[MortonKey], depth: u8) -> Self {
        let mut labels = Self::empty();
        labels.fill(bucket, gray, depth);
        labels
    }

    /// [`BucketLabels::new`] into this one's buffers.
    fn fill(&mut self, bucket: MortonKey, gray: &[MortonKey], depth: u8) {
        let levels = u32::from(depth - bucket.level());
        let side = 1u32 << levels;
        self.side = side;
        let full = if side == 64 {
            u64::MAX
        } else {
            (1u64 << side) - 1
        };
        self.rows.clear();
        self.rows.resize((side * side) as usize, 0);
        let rows = self.rows.as_mut_slice();
        let base = bucket.cell();
        let local_mask = (1u64 << (3 * levels)) - 1;
        let deepest = 3 * u32::from(depth);
        // Deepest cells (nearly all of them) are gathered per 2^3 block
        // (the octants of one parent, neighbours on the curve), so a row
        // is written once a block, not once a cell.
        let mut block = u64::MAX;
        let mut octants = 0u32;
        for key in gray {
            let raw = key.raw();
            if raw >> deepest == 1 {
                let code = raw & local_mask;
                if code >> 3 != block {
                    flush_block(rows, side, block, octants);
                    block = code >> 3;
                    octants = 0;
                }
                octants |= 1 << (code & 7);
                continue;
            }
            let l = u32::from(key.level() - bucket.level());
            let span = 1u32 << (levels - l);
            let local = (key.cell() - (base << l)) * span;
            let bits = if span == 64 {
                u64::MAX
            } else {
                ((1u64 << span) - 1) << local.x
            };
            for z in local.z..local.z + span {
                for y in local.y..local.y + span {
                    rows[(z * side + y) as usize] |= bits;
                }
            }
        }
        flush_block(rows, side, block, octants);
        self.label_runs(full);
    }

    /// The free runs of every row and their local labels.
    fn label_runs(&mut self, full: u64) {
        let Self {
            side,
            row_start,
            runs,
            run_label,
            count: self_count,
            rows,
        } = self;
        let side = *side;
        row_start.clear();
        runs.clear();
        for &row in rows.iter() {
            row_start.push(runs.len() as u32);
            if row == 0 {
                runs.push((0, side as u8));
                continue;
            }
            let mut free = !row & full;
            while free != 0 {
                let s = free.trailing_zeros();
                let len = (!(free >> s)).trailing_zeros();
                runs.push((s as u8, (s + len) as u8));
                free &= if s + len >= 64 { 0 } else { !0u64 << (s + len) };
            }
        }
        row_start.push(runs.len() as u32);
        // The union-find lives in `run_label` until the labels replace it.
        let parent = run_label;
        parent.clear();
        parent.extend(0..runs.len() as u32);
        let join = |parent: &mut [u32], r: usize, q: usize| {
            let (mut i, end_i) = (row_start[r], row_start[r + 1]);
            let (mut j, end_j) = (row_start[q], row_start[q + 1]);
            if rows[r] == 0 && rows[q] == 0 {
                union(parent, i, j);
                return;
            }
            while i < end_i && j < end_j {
                let (a, b) = (runs[i as usize], runs[j as usize]);
                if a.0 < b.1 && b.0 < a.1 {
                    union(parent, i, j);
                }
                if a.1 < b.1 {
                    i += 1;
                } else {
                    j += 1;
                }
            }
        };
        for z in 0..side {
            for y in 0..side {
                let r = (z * side + y) as usize;
                if y > 0 {
                    join(parent, r, r - 1);
                }
                if z > 0 {
                    join(parent, r, r - side as usize);
                }
            }
        }
        // Every parent is an earlier run (or the run itself, for a root),
        // so one pass in order turns parents into dense labels.
        let mut count = 0u32;
        for i in 0..parent.len() {
            let up = parent[i] as usize;
            parent[i] = if up == i {
                count += 1;
                count - 1
            } else {
                // `up` is earlier: already its set's label.
                parent[up]
            };
        }
        *self_count = count;
    }

    fn row(&self, r: u32) -> std::ops::Range<usize> {
        self.row_start[r as usize] as usize..self.row_start[r as usize + 1] as usize
    }

    /// The local label of local cell `c`, `None` for a gray cell.
    fn label_at(&self, c: UVec3) -> Option<u32> {
        let x = c.x as u8;
        self.row(c.z * self.side + c.y)
            .find(|&i| self.runs[i].0 <= x && x < self.runs[i].1)
            .map(|i| self.run_label[i])
    }

    /// The free runs of face `face` with their labels, neighbours of the
    /// same label merged.
    fn face(&self, face: usize) -> Vec<FaceRun> {
        let side = self.side;
        let high = face % 2 == 1;
        let at = if high { side - 1 } else { 0 };
        let mut out: Vec<FaceRun> = Vec::new();
        let mut push = |start: u32, end: u32, label: u32| {
            if let Some(last) = out.last_mut()
                && last.end == start
                && last.label == label
            {
                last.end = end;
                return;
            }
            out.push(FaceRun { start, end, label });
        };
        match face / 2 {
            0 => {
                // Face cell (y, z) is row z * side + y: index = row.
                for r in 0..side * side {
                    let range = self.row(r);
                    let hit = if high {
                        range.last().filter(|&i| u32::from(self.runs[i].1) == side)
                    } else {
                        range.clone().next().filter(|&i| self.runs[i].0 == 0)
                    };
                    if let Some(i) = hit {
                        push(r, r + 1, self.run_label[i]);
                    }
                }
            }
            1 => {
                // Face cell (x, z): index z * side + x.
                for z in 0..side {
                    for i in self.row(z * side + at) {
                        let (s, e) = self.runs[i];
                        push(
                            z * side + u32::from(s),
                            z * side + u32::from(e),
                            self.run_label[i],
                        );
                    }
                }
            }
            _ => {
                // Face cell (x, y): index y * side + x.
                for y in 0..side {
                    for i in self.row(at * side + y) {
                        let (s, e) = self.runs[i];
                        push(
                            y * side + u32::from(s),
                            y * side + u32::from(e),
                            self.run_label[i],
                        );
                    }
                }
            }
        }
        out
    }

    fn summary(&self) -> BucketSummary {
        BucketSummary {
            count: self.count,
            faces: std::array::from_fn(|f| self.face(f)),
        }
    }
}

/// One upper leaf while labelling.
enum Upper {
    Empty,
    Gray,
    /// A bucket with the range of its gray leaves.
    Bucket(std::ops::Range<usize>),
}

/// Joins the labels of two buckets' touching faces where their free runs
/// overlap; each side is (its first node, its face runs).
fn join_faces(parent: &mut [u32], (na, a): (u32, &[FaceRun]), (nb, b): (u32, &[FaceRun])) {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i].start < b[j].end && b[j].start < a[i].end {
            union(parent, na + a[i].label, nb + b[j].label);
        }
        if a[i].end < b[j].end {
            i += 1;
        } else {
            j += 1;
        }
    }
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
/// hold deeper gray leaves (with their range in `gray`), and the empty
/// cells of the gaps between them.
fn upper_leaves(gray: &[MortonKey], bucket_level: u8) -> (Vec<MortonKey>, Vec<Upper>) {
    let mut keys: Vec<MortonKey> = Vec::new();
    let mut kinds: Vec<Upper> = Vec::new();
    let mut at = 0u64;
    let mut i = 0;
    while i < gray.len() {
        let key = gray[i];
        let (upper, kind) = if key.level() <= bucket_level {
            i += 1;
            (key, Upper::Gray)
        } else {
            let bucket = key.ancestor(bucket_level).unwrap_or(key);
            let end = bucket.curve_range().end;
            let start = i;
            i += gray[i..].partition_point(|k| k.curve_start() < end);
            (bucket, Upper::Bucket(start..i))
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
    fn label(tree: &LinearOctree, parallel: bool) -> Self {
        let depth = tree.depth;
        let bucket_level = depth.saturating_sub(BUCKET_LEVELS);
        let gray = &tree.gray;
        let (keys, kinds) = upper_leaves(gray, bucket_level);
        // Buckets, each on its own.
        let bucket_ids: Vec<usize> = (0..kinds.len())
            .filter(|&u| matches!(kinds[u], Upper::Bucket(_)))
            .collect();
        let summarise = |scratch: &mut BucketLabels, &u: &usize| {
            let Upper::Bucket(range) = &kinds[u] else {
                unreachable!("only buckets are listed")
            };
            scratch.fill(keys[u], &gray[range.clone()], depth);
            scratch.summary()
        };
        let summaries: Vec<BucketSummary> = if parallel && bucket_ids.len() >= PARALLEL_BUCKETS {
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
                Upper::Bucket(_) => summaries[summary_of[u] as usize].count,
            };
        }
        first.push(nodes);
        let mut parent: Vec<u32> = (0..nodes).collect();
        let mut node_open = vec![false; nodes as usize];
        let face_of = |u: usize, f: usize| -> Option<&[FaceRun]> {
            match kinds[u] {
                Upper::Bucket(_) => Some(&summaries[summary_of[u] as usize].faces[f]),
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
                    if self.labels[(self.first[u] + local.run_label[i]) as usize] != c {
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
        let range = key.curve_range();
        let lo = tree.gray.partition_point(|k| k.curve_start() < range.start);
        let hi = tree.gray.partition_point(|k| k.curve_start() < range.end);
        BucketLabels::new(key, &tree.gray[lo..hi], self.depth)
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
                    .map(|l| fc.labels[(fc.first[u] + l) as usize])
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
mod tests {
    use super::*;
    use crate::octree::{Adjacency, Leaf, PayloadKind};
    use std::collections::HashMap;

    /// A tree with gray cells at `depth` from a deterministic pattern.
    fn tree_from(depth: u8, cells: &[UVec3]) -> LinearOctree {
        let mut gray: Vec<MortonKey> = cells
            .iter()
            .filter_map(|&c| MortonKey::from_cell(depth, c))
            .collect();
        gray.sort();
        gray.dedup();
        LinearOctree::from_parts(
            RootCube {
                min: Vec3::ZERO,
                size: 1.0,
            },
            depth,
            gray,
            PayloadKind::None,
            vec![],
            vec![],
            vec![],
        )
    }

    /// Brute force: flood fill over the empty leaves through
    /// `all_neighbors` (face adjacency); open when a leaf touches the
    /// root's boundary.
    fn oracle(tree: &LinearOctree) -> (HashMap<MortonKey, usize>, Vec<bool>) {
        let empty: Vec<Leaf> = tree.leaves().filter(Leaf::is_empty).collect();
        let mut comp: HashMap<MortonKey, usize> = HashMap::new();
        let mut open = Vec::new();
        for leaf in &empty {
            if comp.contains_key(&leaf.key) {
                continue;
            }
            let c = open.len();
            open.push(false);
            let mut stack = vec![leaf.key];
            comp.insert(leaf.key, c);
            while let Some(k) = stack.pop() {
                if FACES.iter().any(|d| k.neighbor(*d).is_none()) {
                    open[c] = true;
                }
                for n in tree.all_neighbors(k, Adjacency::Face) {
                    if n.is_empty() && !comp.contains_key(&n.key) {
                        comp.insert(n.key, c);
                        stack.push(n.key);
                    }
                }
            }
        }
        (comp, open)
    }

    fn check(tree: &LinearOctree) {
        let fc = tree.free_components();
        assert_eq!(fc, tree.free_components_serial());
        let (comp, open) = oracle(tree);
        assert_eq!(fc.count(), open.len(), "component count");
        let mut map: HashMap<usize, u32> = HashMap::new();
        let mut lookup = fc.lookup(tree);
        for leaf in tree.leaves() {
            let got = lookup.of(leaf.key);
            let Some(&want) = comp.get(&leaf.key) else {
                assert_eq!(got, None, "gray leaf {:?}", leaf.key);
                continue;
            };
            let got = got.expect("an empty leaf has a component");
            // The same partition: a bijection between labels.
            assert_eq!(*map.entry(want).or_insert(got), got, "leaf {:?}", leaf.key);
            assert_eq!(fc.is_open(got), open[want], "open flag of {:?}", leaf.key);
        }
        let raw = fc.to_raw();
        assert_eq!(FreeComponents::from_raw(raw, tree).unwrap(), fc);
    }

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    #[test]
    fn labels_match_a_flood_fill_on_random_trees() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for depth in [0u8, 1, 2, 3, 4, 7] {
            for density in [0u64, 5, 30, 60, 100] {
                let n = 1u32 << depth;
                let cells: Vec<UVec3> = (0..n * n * n)
                    .map(|i| UVec3::new(i % n, (i / n) % n, i / (n * n)))
                    .filter(|_| rng.next() % 100 < density)
                    .collect();
                if depth == 7 && cells.len() > 40_000 {
                    continue;
                }
                check(&tree_from(depth, &cells));
            }
        }
        // Deeper trees (several buckets and coarse leaves between them):
        // walls across the root with a few holes, and scattered cells.
        for (depth, round) in [(7u8, 0), (7, 1), (8, 2), (9, 3)] {
            let n = 1u32 << depth;
            let mut cells = Vec::new();
            for wall in 0..3 + round {
                let axis = (wall + round) % 3;
                let at = (rng.next() % u64::from(n)) as u32;
                let holes: Vec<(u32, u32)> = (0..wall % 3)
                    .map(|_| {
                        (
                            (rng.next() % u64::from(n)) as u32,
                            (rng.next() % u64::from(n)) as u32,
                        )
                    })
                    .collect();
                for u in 0..n {
                    for v in 0..n {
                        if holes.contains(&(u, v)) {
                            continue;
                        }
                        let mut c = [u, v, u];
                        c[axis] = at;
                        c[(axis + 1) % 3] = u;
                        c[(axis + 2) % 3] = v;
                        cells.push(UVec3::from_array(c));
                    }
                }
            }
            for _ in 0..3000 {
                let r = rng.next();
                cells.push(UVec3::new(
                    (r % u64::from(n)) as u32,
                    ((r >> 20) % u64::from(n)) as u32,
                    ((r >> 40) % u64::from(n)) as u32,
                ));
            }
            check(&tree_from(depth, &cells));
        }
    }

    #[test]
    fn a_closed_shell_seals_its_inside() {
        // A hollow cube of gray cells at depth 8 (so buckets and coarse
        // leaves both appear): the inside is one sealed component, the
        // outside one open component.
        let mut cells = Vec::new();
        let (lo, hi) = (40u32, 180u32);
        for x in lo..=hi {
            for y in lo..=hi {
                for z in lo..=hi {
                    let on = [x, y, z].iter().any(|&v| v == lo || v == hi);
                    if on {
                        cells.push(UVec3::new(x, y, z));
                    }
                }
            }
        }
        let tree = tree_from(8, &cells);
        let fc = tree.free_components();
        assert_eq!(fc.count(), 2);
        let mut lookup = fc.lookup(&tree);
        let inside = lookup.at_point(Vec3::splat(0.5)).unwrap();
        let outside = lookup.at_point(Vec3::splat(0.05)).unwrap();
        assert_ne!(inside, outside);
        assert!(!fc.is_open(inside) && fc.is_open(outside));
        assert_eq!(lookup.at_point(Vec3::splat(40.5 / 256.0)), None);
        // The nearest point of the outside to the centre lies just past the
        // shell's nearest face, cell 181 of 256 (the centre is cell 128).
        let (bmin, bmax, d) = fc.nearest_box(&tree, outside, Vec3::splat(0.5)).unwrap();
        let want = 181.0 / 256.0 - 0.5;
        assert!((d - want).abs() < 1e-6, "{d} vs {want}");
        let q = DVec3::splat(0.5).clamp(bmin + 1e-4, bmax - 1e-4).as_vec3();
        assert_eq!(lookup.at_point(q), Some(outside));
        // Punch a hole: one component, open.
        cells.retain(|c| *c != UVec3::new(lo, 100, 100));
        let tree = tree_from(8, &cells);
        let fc = tree.free_components();
        assert_eq!(fc.count(), 1);
        assert!(fc.is_open(0));
    }

    #[test]
    fn saved_arrays_are_checked() {
        let tree = tree_from(8, &[UVec3::new(1, 1, 1), UVec3::new(200, 5, 7)]);
        let raw = tree.free_components().to_raw();
        let mut bad = raw.clone();
        bad.keys.pop();
        assert!(FreeComponents::from_raw(bad, &tree).is_err());
        let mut bad = raw.clone();
        bad.labels[0] = 99;
        assert!(FreeComponents::from_raw(bad, &tree).is_err());
        let other = tree_from(8, &[UVec3::new(1, 1, 1)]);
        assert!(FreeComponents::from_raw(raw, &other).is_err());
    }
}
