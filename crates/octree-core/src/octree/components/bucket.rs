//! One bucket of up to 64^3 deepest cells labelled on its own: a bitmap
//! of its gray cells with one `u64` row along x per (y, z), the free runs
//! of each row joined to the overlapping runs of the rows below in y and
//! z by a union-find, and the runs of its six faces for the upper level.

use glam::UVec3;

use crate::morton::MortonKey;
use crate::union_find::union;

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

/// A free run of one face of a bucket: face cells `start..end` (index
/// `v * side + u`, `u` and `v` the other two axes in order) with their
/// local label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct FaceRun {
    pub(super) start: u32,
    pub(super) end: u32,
    pub(super) label: u32,
}

/// One bucket labelled on its own.
pub(super) struct BucketLabels {
    pub(super) side: u32,
    /// Per row (`z * side + y`), where its runs start; one more than rows.
    pub(super) row_start: Vec<u32>,
    /// Free runs `[start, end)` along x.
    pub(super) runs: Vec<(u8, u8)>,
    /// Local component of each run.
    pub(super) run_label: Vec<u32>,
    pub(super) count: u32,
    /// Gray bits per row (scratch, kept for reuse).
    pub(super) rows: Vec<u64>,
}

/// What the upper level keeps of a bucket while joining.
pub(super) struct BucketSummary {
    pub(super) count: u32,
    pub(super) faces: [Vec<FaceRun>; 6],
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
    pub(super) fn empty() -> Self {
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
    pub(super) fn new(
        bucket: MortonKey,
        gray: impl IntoIterator<Item = MortonKey>,
        depth: u8,
    ) -> Self {
        let mut labels = Self::empty();
        labels.fill(bucket, gray, depth);
        labels
    }

    /// [`BucketLabels::new`] into this one's buffers.
    pub(super) fn fill(
        &mut self,
        bucket: MortonKey,
        gray: impl IntoIterator<Item = MortonKey>,
        depth: u8,
    ) {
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

    pub(super) fn row(&self, r: u32) -> std::ops::Range<usize> {
        self.row_start[r as usize] as usize..self.row_start[r as usize + 1] as usize
    }

    /// The local label of local cell `c`, `None` for a gray cell.
    pub(super) fn label_at(&self, c: UVec3) -> Option<u32> {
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

    pub(super) fn summary(&self) -> BucketSummary {
        BucketSummary {
            count: self.count,
            faces: std::array::from_fn(|f| self.face(f)),
        }
    }
}

/// Joins the labels of two buckets' touching faces where their free runs
/// overlap; each side is (its first node, its face runs).
pub(super) fn join_faces(
    parent: &mut [u32],
    (na, a): (u32, &[FaceRun]),
    (nb, b): (u32, &[FaceRun]),
) {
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
