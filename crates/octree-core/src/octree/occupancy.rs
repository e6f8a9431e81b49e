//! The occupancy ("sampled") build for flying characters: gray cells at one
//! finest level, marked by exact triangle voxelisation (the default) or by
//! the paper's surface samples.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::{LinearOctree, PayloadKind, RootCube};
use crate::error::OctreeError;
use crate::morton::{MAX_LEVEL, MortonKey, dilate, encode};
use crate::scene::Scene;

/// How fine the octree is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Resolution {
    /// The paper's rule for a character whose largest box edge is `L`
    /// metres: split while 2/3 of a cell's edge is at least `L`, so the
    /// finest cells have side `s` with `0.75 L <= s < 1.5 L`. The root cube
    /// is centred on the scene's bounds.
    AgentSize(f32),
    /// Finest cells of exactly this side in metres, on a grid anchored at
    /// the centre of the scene's bounds (as `OctoMap`'s grid is anchored at
    /// its origin): the root's side is the cell times a power of two.
    CellSize(f32),
}

impl Resolution {
    /// The root cube and depth for `scene`.
    ///
    /// # Errors
    /// [`OctreeError::InvalidParameter`] for a size that is not finite and
    /// positive, [`OctreeError::TooDeep`] when more than
    /// [`MAX_LEVEL`] levels would be needed.
    pub fn root_and_depth(self, scene: &Scene) -> Result<(RootCube, u8), OctreeError> {
        let bounds = scene.bounds();
        let extent = f64::from(bounds.extent().max_element()).max(f64::from(scene.eps()));
        let center = bounds.center().as_dvec3();
        let (size, depth) = match self {
            Self::AgentSize(l) => {
                check_size("agent size", l)?;
                let l = f64::from(l);
                let mut depth = 0u8;
                while (2.0 / 3.0) * extent / f64::from(1u32 << depth) >= l {
                    if depth == MAX_LEVEL {
                        return Err(OctreeError::TooDeep {
                            what: format!("agent size {l} m in a scene {extent:.3} m across"),
                        });
                    }
                    depth += 1;
                }
                (extent, depth)
            }
            Self::CellSize(c) => {
                check_size("cell size", c)?;
                let c = f64::from(c);
                let mut depth = 0u8;
                while c * f64::from(1u32 << depth) < extent {
                    if depth == MAX_LEVEL {
                        return Err(OctreeError::TooDeep {
                            what: format!("cell size {c} m in a scene {extent:.3} m across"),
                        });
                    }
                    depth += 1;
                }
                (c * f64::from(1u32 << depth), depth)
            }
        };
        let root = RootCube {
            min: (center - DVec3::splat(size / 2.0)).as_vec3(),
            size: size as f32,
        };
        Ok((root, depth))
    }
}

fn check_size(what: &str, value: f32) -> Result<(), OctreeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(OctreeError::InvalidParameter {
            name: what.to_owned(),
            message: format!("must be a finite positive length, not {value}"),
        })
    }
}

/// How gray cells are found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Marking {
    /// Every cell a triangle overlaps (exact closed triangle-box test, with
    /// the cells grown by a millionth of their side so that rounding never
    /// loses a touching cell). A superset of what any surface sampling
    /// marks, and collision-safe.
    Voxelize,
    /// The paper's surface sampling: a triangle whose edges are all shorter
    /// than the spacing keeps its three vertices; otherwise a uniform
    /// barycentric grid with spacing below it covers edges and interior.
    /// Gray leaves keep their samples. Not collision-safe on its own: thin
    /// geometry can fall between samples of a coarser spacing.
    PaperSamples {
        /// Sample spacing in metres; `None` is half the finest cell side.
        spacing: Option<f32>,
    },
}

/// Parameters of the occupancy build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OccupancyParams {
    /// Resolution rule.
    pub resolution: Resolution,
    /// How gray cells are found.
    pub marking: Marking,
    /// Triangles below which the build runs on one thread.
    pub parallel_threshold: usize,
}

impl OccupancyParams {
    /// Exact voxelisation at the paper's rule for a character of largest
    /// edge `agent_size` metres.
    #[must_use]
    pub const fn agent(agent_size: f32) -> Self {
        Self {
            resolution: Resolution::AgentSize(agent_size),
            marking: Marking::Voxelize,
            parallel_threshold: 4096,
        }
    }

    /// Exact voxelisation with finest cells of `cell_size` metres.
    #[must_use]
    pub const fn cell(cell_size: f32) -> Self {
        Self {
            resolution: Resolution::CellSize(cell_size),
            marking: Marking::Voxelize,
            parallel_threshold: 4096,
        }
    }
}

/// Triangles in a rayon task.
const CHUNK: usize = 256;

impl LinearOctree {
    /// Builds the occupancy octree of `scene`: gray leaves at the finest
    /// level where geometry is, the coarsest empty cells elsewhere.
    /// Deterministic: the same octree for any number of threads.
    ///
    /// # Errors
    /// Bad parameters (see [`Resolution::root_and_depth`]).
    pub fn build_occupancy(scene: &Scene, params: &OccupancyParams) -> Result<Self, OctreeError> {
        let (root, depth) = params.resolution.root_and_depth(scene)?;
        let parallel = scene.triangles().len() >= params.parallel_threshold;
        match params.marking {
            Marking::Voxelize => {
                let keys = if parallel {
                    voxel_keys_parallel(scene, root, depth)
                } else {
                    let mut keys =
                        collect(scene, false, |t, out| voxelize(scene, t, root, depth, out));
                    radix_sort(&mut keys, 3 * u32::from(depth));
                    keys.dedup();
                    keys
                };
                let gray: Vec<MortonKey> = keys.into_iter().map(key_of).collect();
                let mut gray = gray;
                gray.shrink_to_fit();
                Ok(Self::from_parts(
                    root,
                    depth,
                    gray,
                    PayloadKind::None,
                    vec![],
                    vec![],
                    vec![],
                ))
            }
            Marking::PaperSamples { spacing } => {
                let cell = root.cell_size(depth);
                let spacing = spacing.map_or(cell / 2.0, f64::from);
                check_size("sample spacing", spacing as f32)?;
                let samples: Vec<DVec3> = collect(scene, parallel, |t, out| {
                    sample_triangle(scene.triangle(t).map(glam::Vec3::as_dvec3), spacing, out);
                });
                Ok(Self::from_samples(root, depth, &samples, parallel))
            }
        }
    }

    fn from_samples(root: RootCube, depth: u8, samples: &[DVec3], parallel: bool) -> Self {
        let sentinel = 1u64 << (3 * u32::from(depth));
        let key_at = |p: &DVec3| sentinel | encode(root.cell_of_f64(*p, depth));
        // (key, sample id) pairs sorted by key then id: deterministic.
        let mut pairs: Vec<(u64, u32)> = if parallel {
            samples
                .par_iter()
                .enumerate()
                .map(|(i, p)| (key_at(p), i as u32))
                .collect()
        } else {
            samples
                .iter()
                .enumerate()
                .map(|(i, p)| (key_at(p), i as u32))
                .collect()
        };
        if parallel {
            pairs.par_sort_unstable();
        } else {
            pairs.sort_unstable();
        }
        let mut gray = Vec::new();
        let mut start = Vec::new();
        let mut payload = Vec::with_capacity(pairs.len());
        for (i, &(key, id)) in pairs.iter().enumerate() {
            if i == 0 || pairs[i - 1].0 != key {
                gray.push(key_of(key));
                start.push(payload.len() as u32);
            }
            payload.push(id);
        }
        start.push(payload.len() as u32);
        let kept = samples.iter().map(|p| p.as_vec3()).collect();
        Self::from_parts(
            root,
            depth,
            gray,
            PayloadKind::Samples,
            start,
            payload,
            kept,
        )
    }
}

fn key_of(raw: u64) -> MortonKey {
    MortonKey::from_raw(raw).unwrap_or(MortonKey::ROOT)
}

/// Runs `f` over every triangle, in chunks on rayon when `parallel`, and
/// concatenates the outputs in triangle order.
fn collect<T: Send>(
    scene: &Scene,
    parallel: bool,
    f: impl Fn(usize, &mut Vec<T>) + Sync,
) -> Vec<T> {
    let n = scene.triangles().len();
    if !parallel {
        let mut out = Vec::new();
        (0..n).for_each(|t| f(t, &mut out));
        return out;
    }
    let chunks: Vec<Vec<T>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            (c * CHUNK..((c + 1) * CHUNK).min(n)).for_each(|t| f(t, &mut out));
            out
        })
        .collect();
    let mut out = Vec::with_capacity(chunks.iter().map(Vec::len).sum());
    for chunk in chunks {
        out.extend(chunk);
    }
    out
}

/// Sorts keys by their low `bits` bits (the higher bits must be equal, as
/// the sentinel of keys of one level is), least significant byte first.
/// Linear time; a byte on which all keys agree is skipped.
fn radix_sort(keys: &mut Vec<u64>, bits: u32) {
    if keys.len() < 256 {
        keys.sort_unstable();
        return;
    }
    let mut scratch = vec![0u64; keys.len()];
    for pass in 0..bits.div_ceil(8) {
        let shift = 8 * pass;
        let mut counts = [0usize; 256];
        for &k in keys.iter() {
            counts[((k >> shift) & 0xff) as usize] += 1;
        }
        if counts.contains(&keys.len()) {
            continue;
        }
        let mut offset = 0;
        for c in &mut counts {
            let n = *c;
            *c = offset;
            offset += n;
        }
        for &k in keys.iter() {
            let d = ((k >> shift) & 0xff) as usize;
            scratch[counts[d]] = k;
            counts[d] += 1;
        }
        std::mem::swap(keys, &mut scratch);
    }
}

/// Buckets (cells of level 2) for the parallel sort.
const BUCKET_LEVEL: u8 = 2;

/// Voxelises in parallel and returns the sorted, unique raw keys: each task
/// splits its keys by their level-2 ancestor, then each of the 64 buckets is
/// gathered, radix-sorted and deduplicated on its own. Deterministic: the
/// buckets partition the key space and are concatenated in order.
fn voxel_keys_parallel(scene: &Scene, root: RootCube, depth: u8) -> Vec<u64> {
    let n = scene.triangles().len();
    if depth < BUCKET_LEVEL {
        let mut keys = collect(scene, true, |t, out| voxelize(scene, t, root, depth, out));
        radix_sort(&mut keys, 3 * u32::from(depth));
        keys.dedup();
        return keys;
    }
    let buckets = 1usize << (3 * BUCKET_LEVEL);
    let shift = 3 * u32::from(depth - BUCKET_LEVEL);
    let per_task: Vec<Vec<Vec<u64>>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut keys = Vec::new();
            for t in c * CHUNK..((c + 1) * CHUNK).min(n) {
                voxelize(scene, t, root, depth, &mut keys);
            }
            let mut split = vec![Vec::new(); buckets];
            for k in keys {
                split[((k >> shift) as usize) & (buckets - 1)].push(k);
            }
            split
        })
        .collect();
    let sorted: Vec<Vec<u64>> = (0..buckets)
        .into_par_iter()
        .map(|b| {
            let mut keys: Vec<u64> = Vec::with_capacity(per_task.iter().map(|t| t[b].len()).sum());
            for task in &per_task {
                keys.extend_from_slice(&task[b]);
            }
            radix_sort(&mut keys, shift);
            keys.dedup();
            keys
        })
        .collect();
    let mut out = Vec::with_capacity(sorted.iter().map(Vec::len).sum());
    for bucket in sorted {
        out.extend(bucket);
    }
    out
}

/// Floor of a finite `f64` as an integer, without a libm call (`floor` is
/// not inlined without SSE4.1).
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// The paper's sampling of one triangle with spacing `spacing`: its vertices
/// when every edge is shorter, else a barycentric grid of `n + 1` points an
/// edge with `n` the smallest count that makes the spacing shorter.
pub fn sample_triangle(tri: [DVec3; 3], spacing: f64, out: &mut Vec<DVec3>) {
    let [a, b, c] = tri;
    let longest = (b - a).length().max((c - b).length()).max((a - c).length());
    if longest < spacing {
        out.extend_from_slice(&tri);
        return;
    }
    let n = (longest / spacing).floor() as usize + 1;
    let inv = 1.0 / n as f64;
    for i in 0..=n {
        for j in 0..=n - i {
            out.push(a + (b - a) * (i as f64 * inv) + (c - a) * (j as f64 * inv));
        }
    }
}

/// Relative growth of cells in the voxeliser: rounding never loses a cell
/// that the triangle touches.
const CELL_SLACK: f64 = 1e-6;

/// Appends the raw keys (level `depth`) of every cell triangle `t` overlaps.
///
/// Schwarz and Seidel's test, walked column by column along the triangle's
/// dominant normal axis: the plane gives each column's cell range, and the
/// edge functions of the three axis projections reject the rest (together
/// they are the separating-axis test).
fn voxelize(scene: &Scene, t: usize, root: RootCube, depth: u8, out: &mut Vec<u64>) {
    let n_cells = f64::from(1u32 << depth);
    let scale = n_cells / f64::from(root.size);
    let origin = root.min.as_dvec3();
    // Vertices in cell units.
    let v = scene.triangle(t).map(|p| (p.as_dvec3() - origin) * scale);
    let sentinel = 1u64 << (3 * u32::from(depth));
    let max_cell = n_cells - 1.0;
    let lo = v[0].min(v[1]).min(v[2]);
    let hi = v[0].max(v[1]).max(v[2]);
    let cell_lo = (lo - CELL_SLACK)
        .floor()
        .clamp(DVec3::ZERO, DVec3::splat(max_cell));
    let cell_hi = (hi + CELL_SLACK)
        .floor()
        .clamp(DVec3::ZERO, DVec3::splat(max_cell));
    if cell_lo == cell_hi {
        out.push(sentinel | encode(cell_lo.as_uvec3()));
        return;
    }
    let normal = (v[1] - v[0]).cross(v[2] - v[0]);
    let c = normal.abs().max_position();
    let (a, b) = ((c + 1) % 3, (c + 2) % 3);
    let edges = [
        EdgeTests::new(&v, normal, a, b),
        EdgeTests::new(&v, normal, b, c),
        EdgeTests::new(&v, normal, c, a),
    ];
    let box_size = 1.0 + 2.0 * CELL_SLACK;
    let plane_d = normal.dot(v[0]);
    let (na, nb) = (normal[a], normal[b]);
    let inv_nc = 1.0 / normal[c];
    // The plane's c over a column square spans its value at the square's
    // low corner plus these offsets.
    let (da, db) = (-na * box_size * inv_nc, -nb * box_size * inv_nc);
    let (low_offset, high_offset) = (da.min(0.0) + db.min(0.0), da.max(0.0) + db.max(0.0));
    let (b_lo, b_hi) = (cell_lo[b] as i64, cell_hi[b] as i64);
    for ia in cell_lo[a] as u32..=cell_hi[a] as u32 {
        let pa = f64::from(ia) - CELL_SLACK;
        let da_bits = dilate(ia) << a;
        // The columns this row can hold, from the (a, b) edge functions,
        // widened by one so rounding here never loses a column; the exact
        // test below decides.
        let Some((first_b, last_b)) = edges[0].range_w(pa) else {
            continue;
        };
        let first_b = (floor_i64(first_b + CELL_SLACK) - 1).max(b_lo);
        let last_b = (floor_i64(last_b + CELL_SLACK) + 1).min(b_hi);
        for ib in first_b..=last_b {
            let ib = ib as u32;
            let pb = f64::from(ib) - CELL_SLACK;
            if !edges[0].pass(pa, pb) {
                continue;
            }
            let db_bits = dilate(ib) << b;
            // The plane's c-range over the column's square.
            let ca = (plane_d - na * pa - nb * pb) * inv_nc;
            let c_min = ca + low_offset;
            let c_max = ca + high_offset;
            let first = (-floor_i64(-(c_min - box_size + CELL_SLACK))).max(cell_lo[c] as i64);
            let last = floor_i64(c_max + CELL_SLACK).min(cell_hi[c] as i64);
            for ic in first..=last {
                let ic = ic as u32;
                let pc = f64::from(ic) - CELL_SLACK;
                if edges[1].pass(pb, pc) && edges[2].pass(pc, pa) {
                    out.push(sentinel | da_bits | db_bits | (dilate(ic) << c));
                }
            }
        }
    }
}

/// The three edge functions of a triangle projected on the plane of axes
/// `(u, w)`, oriented by the normal's component on the third axis, for a
/// box of side `1 + 2 CELL_SLACK` at `(pu, pw)`.
struct EdgeTests {
    n: [DVec2; 3],
    d: [f64; 3],
}

impl EdgeTests {
    fn new(v: &[DVec3; 3], normal: DVec3, u: usize, w: usize) -> Self {
        let third = 3 - u - w;
        let sign = if normal[third] >= 0.0 { 1.0 } else { -1.0 };
        let size = 1.0 + 2.0 * CELL_SLACK;
        let mut n = [DVec2::ZERO; 3];
        let mut d = [0.0; 3];
        for i in 0..3 {
            let p = DVec2::new(v[i][u], v[i][w]);
            let q = DVec2::new(v[(i + 1) % 3][u], v[(i + 1) % 3][w]);
            let e = q - p;
            let ni = DVec2::new(-e.y, e.x) * sign;
            n[i] = ni;
            d[i] = -ni.dot(p) + (size * ni.x).max(0.0) + (size * ni.y).max(0.0);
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
