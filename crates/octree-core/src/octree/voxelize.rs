//! Exact triangle voxelisation into 4x4x4 block masks.
//!
//! The cells of the finest level are grouped in *buckets* of 64^3 cells
//! (the cells of one ancestor six levels up). Triangles are listed per
//! bucket they may reach; each bucket is voxelised into a 32 KiB bitmap
//! indexed by the local Morton code, whose 64-bit words are the bucket's
//! 4x4x4 blocks: they come out sorted with no global sort, and only the
//! non-empty words are kept (never a key per cell). Buckets are
//! independent (parallel) and are concatenated in Morton order, so the
//! result does not depend on the thread count.

use glam::{DVec2, DVec3, UVec3};
use rayon::prelude::*;

use super::{BuildLimits, RootCube};
use crate::error::OctreeError;
use crate::morton::{MortonKey, encode};
use crate::scene::Scene;

/// Relative growth of cells in the voxeliser: rounding never loses a cell
/// that the triangle touches.
pub(super) const CELL_SLACK: f64 = 1e-6;

/// Levels between a bucket and its cells (64^3 cells a bucket).
const BUCKET_DEPTH: u8 = 6;

/// `dilate` of the 64 local coordinates of a bucket, as a table.
const DILATED_6: [usize; 64] = {
    let mut table = [0usize; 64];
    let mut i = 0;
    while i < 64 {
        let mut bit = 0;
        while bit < 6 {
            table[i] |= ((i >> bit) & 1) << (3 * bit);
            bit += 1;
        }
        i += 1;
    }
    table
};

/// Floor of an `f64` as an integer, without a libm call (`floor` is not
/// inlined without SSE4.1); saturating at the ends of `i64` (huge
/// characters or cells give huge column bounds, clamped by the caller).
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// Words of 64 cells along the curve: their indices and masks.
pub(super) type Words = (Vec<u64>, Vec<u64>);

/// The voxeliser's grid: the cells of level `depth` of `root`, in buckets
/// of `sub` levels, each cell grown by `grow` (cell units).
struct Grid {
    sub: u8,
    scale: f64,
    origin: DVec3,
    grow: DVec3,
    max_cell: f64,
}

impl Grid {
    fn new(root: RootCube, depth: u8, inflate: glam::Vec3) -> Self {
        let scale = f64::from(1u32 << depth) / f64::from(root.size);
        // Every cell is grown by the inflation (configuration space) and
        // the rounding slack, in cell units. Growth past the root's side
        // changes no answer (every triangle lies inside the root) but would
        // drown a cell's position in rounding (a 1e20 m character lost
        // every cell): capped.
        let side = f64::from(1u32 << depth);
        let grow = (inflate.as_dvec3().max(DVec3::ZERO) * scale).min(DVec3::splat(side + 2.0))
            + CELL_SLACK;
        Self {
            sub: depth.min(BUCKET_DEPTH),
            scale,
            origin: root.min.as_dvec3(),
            grow,
            max_cell: f64::from((1u32 << depth) - 1),
        }
    }

    /// Triangle `t`'s vertices in cell units.
    fn to_cells(&self, scene: &Scene, t: usize) -> [DVec3; 3] {
        scene
            .triangle(t)
            .map(|p| (p.as_dvec3() - self.origin) * self.scale)
    }

    /// The Morton codes of the buckets triangle `t`'s grown bounds reach.
    fn buckets(&self, scene: &Scene, t: usize) -> impl Iterator<Item = u64> {
        let v = self.to_cells(scene, t);
        let max = DVec3::splat(self.max_cell);
        let lo = (v[0].min(v[1]).min(v[2]) - self.grow)
            .floor()
            .clamp(DVec3::ZERO, max);
        let hi = (v[0].max(v[1]).max(v[2]) + self.grow)
            .floor()
            .clamp(DVec3::ZERO, max);
        let sub = u32::from(self.sub);
        let (lo, hi) = (lo.as_uvec3() >> sub, hi.as_uvec3() >> sub);
        (lo.x..=hi.x).flat_map(move |x| {
            (lo.y..=hi.y).flat_map(move |y| (lo.z..=hi.z).map(move |z| encode(UVec3::new(x, y, z))))
        })
    }

    /// The bucket of word `index` (a word is 64 cells along the curve).
    fn bucket_of_word(&self, index: u64) -> u64 {
        index >> (3 * u32::from(self.sub)).saturating_sub(6)
    }
}

/// The cells (level `depth`) a triangle of `scene` overlaps, as words of
/// 64 cells along the curve: the indices of the non-empty words,
/// ascending, and their masks (cell `64 * index + bit` for each set bit;
/// for `depth >= 2` the words are the blocks of [`super::blocks::Blocks`]).
/// The memory it needs is estimated first and checked against `limits`;
/// the cancel flag is polled between buckets.
pub(super) fn voxel_words(
    scene: &Scene,
    root: RootCube,
    depth: u8,
    inflate: glam::Vec3,
    parallel: bool,
    limits: &BuildLimits,
) -> Result<(Vec<u64>, Vec<u64>), OctreeError> {
    let grid = Grid::new(root, depth, inflate);
    limits.check_memory(
        "the occupancy build",
        estimate_bytes(scene, root, depth, grid.grow, grid.sub),
    )?;
    limits.check_cancel()?;
    let pairs = bucket_pairs(scene, &grid, parallel, |_| true);
    voxelize_buckets(scene, &grid, pairs, parallel, limits)
}

/// [`voxel_words`] of `new`, made from `words` (the words of a scene that
/// differs from `new` only in the triangles `changed_old` of its own and
/// `changed_new` of `new`, over the same root cube, depth and inflation):
/// only the buckets that those triangles reach are voxelised again, from
/// every triangle of `new` that reaches them. Returns the words and the
/// buckets voxelised again (cells of level `depth - 6`, or the root).
pub(super) fn update_voxel_words(
    (index, mask): (&[u64], &[u64]),
    (old, changed_old): (&Scene, &[u32]),
    (new, changed_new): (&Scene, &[u32]),
    (root, depth, inflate): (RootCube, u8, glam::Vec3),
    parallel: bool,
    limits: &BuildLimits,
) -> Result<(Words, Vec<MortonKey>), OctreeError> {
    let grid = Grid::new(root, depth, inflate);
    let mut dirty: Vec<u64> = changed_old
        .iter()
        .flat_map(|&t| grid.buckets(old, t as usize))
        .chain(
            changed_new
                .iter()
                .flat_map(|&t| grid.buckets(new, t as usize)),
        )
        .collect();
    dirty.sort_unstable();
    dirty.dedup();
    let is_dirty = |bucket: u64| dirty.binary_search(&bucket).is_ok();
    let words_per_bucket = (1u64 << (3 * u32::from(grid.sub))).div_ceil(64);
    limits.check_memory(
        "the occupancy update",
        (dirty.len() as u64).saturating_mul(words_per_bucket * 16 + (1 << 12))
            + (index.len() as u64) * 16,
    )?;
    limits.check_cancel()?;
    let pairs = bucket_pairs(new, &grid, parallel, is_dirty);
    let (fresh_index, fresh_mask) = voxelize_buckets(new, &grid, pairs, parallel, limits)?;
    // The kept words and the fresh ones, merged along the curve (a dirty
    // bucket's words are all fresh).
    let n = index.len() + fresh_index.len();
    let (mut out_index, mut out_mask) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut fresh = fresh_index.iter().zip(&fresh_mask).peekable();
    for (&i, &m) in index.iter().zip(mask) {
        while let Some((&fi, &fm)) = fresh.next_if(|&(&fi, _)| fi < i) {
            out_index.push(fi);
            out_mask.push(fm);
        }
        if !is_dirty(grid.bucket_of_word(i)) {
            out_index.push(i);
            out_mask.push(m);
        }
    }
    for (&fi, &fm) in fresh {
        out_index.push(fi);
        out_mask.push(fm);
    }
    let level = depth - grid.sub;
    let sentinel = 1u64 << (3 * u32::from(level));
    let buckets = dirty
        .iter()
        .filter_map(|&code| MortonKey::from_raw(sentinel | code))
        .collect();
    Ok(((out_index, out_mask), buckets))
}

/// `(bucket, triangle)` for every bucket that a triangle of `scene`
/// reaches and `keep` keeps, sorted.
fn bucket_pairs(
    scene: &Scene,
    grid: &Grid,
    parallel: bool,
    keep: impl Fn(u64) -> bool + Sync,
) -> Vec<(u64, u32)> {
    let reach = |t: usize| {
        grid.buckets(scene, t)
            .filter(|&b| keep(b))
            .map(move |b| (b, t as u32))
    };
    let triangles = 0..scene.triangles().len();
    let mut pairs: Vec<(u64, u32)> = if parallel {
        triangles.into_par_iter().flat_map_iter(reach).collect()
    } else {
        triangles.flat_map(reach).collect()
    };
    if parallel {
        pairs.par_sort_unstable();
    } else {
        pairs.sort_unstable();
    }
    pairs
}

/// The words of the buckets of `pairs` (sorted `(bucket, triangle)`),
/// each bucket voxelised from its triangles, in curve order.
fn voxelize_buckets(
    scene: &Scene,
    grid: &Grid,
    pairs: Vec<(u64, u32)>,
    parallel: bool,
    limits: &BuildLimits,
) -> Result<(Vec<u64>, Vec<u64>), OctreeError> {
    let sub = grid.sub;
    let grow = grid.grow;
    // Bucket groups as ranges of `pairs`.
    let mut groups = Vec::new();
    let mut start = 0;
    for i in 1..=pairs.len() {
        if i == pairs.len() || pairs[i].0 != pairs[start].0 {
            groups.push(start..i);
            start = i;
        }
    }
    let words = (1usize << (3 * u32::from(sub))).div_ceil(64);
    let bucket = |bitmap: &mut Vec<u64>, range: std::ops::Range<usize>| {
        if limits.cancelled() {
            return Vec::new();
        }
        let code = pairs[range.start].0;
        let cell_lo = crate::morton::decode(code) << u32::from(sub);
        let side = (1u32 << sub) - 1;
        let lo = cell_lo.as_dvec3();
        let hi = (cell_lo + UVec3::splat(side)).as_dvec3();
        for &(_, t) in &pairs[range] {
            voxelize(grid.to_cells(scene, t as usize), lo, hi, grow, |cell| {
                let l = (cell - cell_lo).as_usizevec3();
                let local = DILATED_6[l.x] | (DILATED_6[l.y] << 1) | (DILATED_6[l.z] << 2);
                bitmap[local / 64] |= 1 << (local % 64);
            });
        }
        // The bucket's first word along the curve (one word a bucket below
        // two levels, where the tree has one bucket).
        let base = (code << (3 * u32::from(sub))) >> 6;
        let mut out = Vec::new();
        for (w, word) in bitmap.iter_mut().enumerate() {
            let bits = std::mem::take(word);
            if bits != 0 {
                out.push((base | w as u64, bits));
            }
        }
        out
    };
    let per_bucket: Vec<Vec<(u64, u64)>> = if parallel {
        groups
            .into_par_iter()
            .map_init(|| vec![0u64; words], bucket)
            .collect()
    } else {
        let mut bitmap = vec![0u64; words];
        groups.into_iter().map(|g| bucket(&mut bitmap, g)).collect()
    };
    limits.check_cancel()?;
    drop(pairs);
    let n = per_bucket.iter().map(Vec::len).sum();
    let (mut index, mut mask) = (Vec::with_capacity(n), Vec::with_capacity(n));
    // Each bucket's words are freed once copied.
    for words in per_bucket {
        for (i, m) in words {
            index.push(i);
            mask.push(m);
        }
    }
    Ok((index, mask))
}

/// Bytes [`voxel_words`] will hold at its peak, estimated from each
/// triangle's bounds: 16 a (bucket, triangle) pair, and 32 a block of
/// 4x4x4 cells it marks (the per-bucket words and the final arrays). A
/// triangle's blocks are taken as the volume of the triangle grown by the
/// cell, the inflation and a block (area times thickness, plus the rims
/// and corners), in blocks, at most its cells and its grown bounds.
fn estimate_bytes(scene: &Scene, root: RootCube, depth: u8, grow: DVec3, sub: u8) -> u64 {
    let scale = f64::from(1u32 << depth) / f64::from(root.size);
    let origin = root.min.as_dvec3();
    let cells_per_axis = f64::from(1u32 << depth);
    let bucket_side = f64::from(1u32 << sub);
    let w = 2.0 * grow.max_element() + 2.0;
    let (mut pairs, mut blocks) = (0f64, 0f64);
    for t in 0..scene.triangles().len() {
        let v = scene.triangle(t).map(|p| (p.as_dvec3() - origin) * scale);
        let lo = (v[0].min(v[1]).min(v[2]) - grow).floor().max(DVec3::ZERO);
        let hi = (v[0].max(v[1]).max(v[2]) + grow)
            .floor()
            .min(DVec3::splat(cells_per_axis - 1.0));
        let extent = (hi - lo + 1.0).max(DVec3::ZERO);
        let buckets =
            ((hi / bucket_side).floor() - (lo / bucket_side).floor() + 1.0).max(DVec3::ZERO);
        pairs += buckets.x * buckets.y * buckets.z;
        let area = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length();
        let rim = (v[1] - v[0]).length() + (v[2] - v[1]).length() + (v[0] - v[2]).length();
        let volume = |w: f64, unit: f64| {
            let (area, rim) = (area / (unit * unit), rim / unit);
            area * w + rim * w * w + w * w * w
        };
        let in_cells = volume(w, 1.0).min(extent.x * extent.y * extent.z);
        blocks += volume(w / 4.0 + 2.0, 4.0).min(in_cells);
    }
    let threads = rayon::current_num_threads() as f64;
    let bitmaps = threads * bucket_side.powi(3) / 8.0;
    (16.0 * pairs + 32.0 * blocks + bitmaps).min(u64::MAX as f64) as u64
}

/// Calls `emit` with every cell in `lo..=hi` (cell units) that the
/// triangle `v` (vertices in cell units) overlaps.
///
/// Schwarz and Seidel's test, walked column by column along the triangle's
/// dominant normal axis: each row's columns come from the edge functions of
/// that projection, each column's cells from the plane, and the edge
/// functions of the two other projections reject the rest (together they
/// are the separating-axis test, on cells grown by `CELL_SLACK`).
fn voxelize(v: [DVec3; 3], lo: DVec3, hi: DVec3, g: DVec3, mut emit: impl FnMut(UVec3)) {
    let cell_lo = (v[0].min(v[1]).min(v[2]) - g).floor().max(lo);
    let cell_hi = (v[0].max(v[1]).max(v[2]) + g).floor().min(hi);
    if cell_lo.cmpgt(cell_hi).any() {
        return;
    }
    if cell_lo == cell_hi {
        emit(cell_lo.as_uvec3());
        return;
    }
    let normal = (v[1] - v[0]).cross(v[2] - v[0]);
    let c = normal.abs().max_position();
    let (a, b) = ((c + 1) % 3, (c + 2) % 3);
    let edges = [
        EdgeTests::new(&v, normal, [a, b], g),
        EdgeTests::new(&v, normal, [b, c], g),
        EdgeTests::new(&v, normal, [c, a], g),
    ];
    // Box sides per axis, in cells.
    let size = DVec3::ONE + 2.0 * g;
    let plane_d = normal.dot(v[0]);
    let (na, nb) = (normal[a], normal[b]);
    let inv_nc = 1.0 / normal[c];
    // The plane's c over a column square spans its value at the square's
    // low corner plus these offsets.
    let (da, db) = (-na * size[a] * inv_nc, -nb * size[b] * inv_nc);
    let (low_offset, high_offset) = (da.min(0.0) + db.min(0.0), da.max(0.0) + db.max(0.0));
    let (b_lo, b_hi) = (cell_lo[b] as i64, cell_hi[b] as i64);
    for ia in cell_lo[a] as u32..=cell_hi[a] as u32 {
        let pa = f64::from(ia) - g[a];
        // The columns this row can hold, widened by one so rounding here
        // never loses a column; the exact test below decides.
        let Some((first_b, last_b)) = edges[0].range_w(pa) else {
            continue;
        };
        let first_b = floor_i64(first_b + g[b]).saturating_sub(1).max(b_lo);
        let last_b = floor_i64(last_b + g[b]).saturating_add(1).min(b_hi);
        for ib in first_b..=last_b {
            let ib = ib as u32;
            let pb = f64::from(ib) - g[b];
            if !edges[0].pass(pa, pb) {
                continue;
            }
            let ca = (plane_d - na * pa - nb * pb) * inv_nc;
            let first = floor_i64(-(ca + low_offset - size[c] + g[c]))
                .saturating_neg()
                .max(cell_lo[c] as i64);
            let last = floor_i64(ca + high_offset + g[c]).min(cell_hi[c] as i64);
            for ic in first..=last {
                let ic = ic as u32;
                let pc = f64::from(ic) - g[c];
                if edges[1].pass(pb, pc) && edges[2].pass(pc, pa) {
                    let mut cell = UVec3::ZERO;
                    cell[a] = ia;
                    cell[b] = ib;
                    cell[c] = ic;
                    emit(cell);
                }
            }
        }
    }
}

/// The three edge functions of a triangle projected on the plane of axes
/// `(u, w)`, oriented by the normal's component on the third axis, for a
/// box grown by `g` (cell units) at `(pu, pw)`.
struct EdgeTests {
    n: [DVec2; 3],
    d: [f64; 3],
}

impl EdgeTests {
    fn new(v: &[DVec3; 3], normal: DVec3, [u, w]: [usize; 2], g: DVec3) -> Self {
        let third = 3 - u - w;
        let sign = if normal[third] >= 0.0 { 1.0 } else { -1.0 };
        let (size_u, size_w) = (1.0 + 2.0 * g[u], 1.0 + 2.0 * g[w]);
        let mut n = [DVec2::ZERO; 3];
        let mut d = [0.0; 3];
        for i in 0..3 {
            let p = DVec2::new(v[i][u], v[i][w]);
            let q = DVec2::new(v[(i + 1) % 3][u], v[(i + 1) % 3][w]);
            let e = q - p;
            let ni = DVec2::new(-e.y, e.x) * sign;
            n[i] = ni;
            d[i] = -ni.dot(p) + (size_u * ni.x).max(0.0) + (size_w * ni.y).max(0.0);
        }
        Self { n, d }
    }

    /// The interval of `pw` where all three edge functions pass at `pu`
    /// (`None` when empty), before rounding.
    fn range_w(&self, pu: f64) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..3 {
            let (nu, nw) = (self.n[i].x, self.n[i].y);
            let rest = nu * pu + self.d[i];
            if nw > 0.0 {
                lo = lo.max(-rest / nw);
            } else if nw < 0.0 {
                hi = hi.min(-rest / nw);
            } else if rest < 0.0 {
                return None;
            }
        }
        // Keep infinite ends finite for the integer conversion.
        (lo <= hi + 2.0).then_some((lo.max(-1e18), hi.min(1e18)))
    }

    #[inline]
    fn pass(&self, pu: f64, pw: f64) -> bool {
        (0..3).all(|i| self.n[i].x * pu + self.n[i].y * pw + self.d[i] >= 0.0)
    }
}

#[cfg(test)]
mod tests {
    use crate::morton::dilate;

    #[test]
    fn dilation_table_matches_dilate() {
        for i in 0..64u32 {
            assert_eq!(super::DILATED_6[i as usize] as u64, dilate(i));
        }
    }

    #[test]
    fn local_codes_fit_a_bucket() {
        // 6 levels: 18 bits of local Morton code, 4096 words of 64 bits.
        assert_eq!(dilate(63) * 7, (1 << 18) - 1);
    }
}
