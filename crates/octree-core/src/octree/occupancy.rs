//! The occupancy ("sampled") build for flying characters: gray cells at one
//! finest level, marked by exact triangle voxelisation (the default) or by
//! the paper's surface samples.

use glam::DVec3;
use rayon::prelude::*;

use super::voxelize::{update_voxel_words, voxel_words};
use super::{BuildLimits, LinearOctree, OctreeUpdate, PayloadKind, RootCube};
use crate::error::OctreeError;
use crate::morton::{MAX_LEVEL, MortonKey, encode};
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
    /// Half extents in metres by which every cell is grown before the test
    /// (zero for plain occupancy). With a character's half extents the gray
    /// cells are its configuration-space obstacles: an empty leaf is then
    /// free for the character's centre anywhere inside it.
    pub inflate: glam::Vec3,
    /// Extra levels below the resolution rule (at most 21 in all): empty
    /// space stays coarse, so this refines only near geometry, where narrow
    /// passages would otherwise close.
    pub refine: u8,
    /// Triangles below which the build runs on one thread. The default (64)
    /// is low because the work follows the cells marked, not the triangles:
    /// `cargo bench -p benches --bench octree -- threshold` measured the
    /// parallel build 1.1 to 1.6 times faster on 2 threads from 50 triangles
    /// up, and below that a build takes microseconds either way.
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
            inflate: glam::Vec3::ZERO,
            refine: 0,
            parallel_threshold: PARALLEL_THRESHOLD,
        }
    }

    /// Exact voxelisation with finest cells of `cell_size` metres.
    #[must_use]
    pub const fn cell(cell_size: f32) -> Self {
        Self {
            resolution: Resolution::CellSize(cell_size),
            marking: Marking::Voxelize,
            inflate: glam::Vec3::ZERO,
            refine: 0,
            parallel_threshold: PARALLEL_THRESHOLD,
        }
    }
}

/// Default `parallel_threshold` (see the field's documentation).
const PARALLEL_THRESHOLD: usize = 64;

/// Triangles in a rayon task.
const CHUNK: usize = 256;

impl LinearOctree {
    /// Builds the occupancy octree of `scene`: gray leaves at the finest
    /// level where geometry is, the coarsest empty cells elsewhere.
    /// Deterministic: the same octree for any number of threads.
    ///
    /// # Errors
    /// Bad parameters (see [`Resolution::root_and_depth`]), or a build over
    /// the default memory budget (8 GiB).
    pub fn build_occupancy(scene: &Scene, params: &OccupancyParams) -> Result<Self, OctreeError> {
        Self::build_occupancy_limited(scene, params, &BuildLimits::default())
    }

    /// [`LinearOctree::build_occupancy`] under `limits`: its memory is
    /// estimated before the big arrays are allocated, and it stops when the
    /// cancel flag is set.
    ///
    /// # Errors
    /// Bad parameters, [`OctreeError::OverBudget`], [`OctreeError::Cancelled`].
    pub fn build_occupancy_limited(
        scene: &Scene,
        params: &OccupancyParams,
        limits: &BuildLimits,
    ) -> Result<Self, OctreeError> {
        let (root, depth) = params.resolution.root_and_depth(scene)?;
        let depth = depth.saturating_add(params.refine).min(MAX_LEVEL);
        let parallel = crate::parallel::take(scene.triangles().len() >= params.parallel_threshold);
        match params.marking {
            Marking::Voxelize => {
                let (index, mask) =
                    voxel_words(scene, root, depth, params.inflate, parallel, limits)?;
                Self::from_words(root, depth, index, mask)
            }
            Marking::PaperSamples { spacing } => {
                let cell = root.cell_size(depth);
                let spacing = spacing.map_or(cell / 2.0, f64::from);
                check_size("sample spacing", spacing as f32)?;
                // A sample a spacing squared of area, plus the edges and
                // corners; 12 bytes kept, 16 a (key, id) pair, 12 sorting.
                let estimate: f64 = (0..scene.triangles().len())
                    .map(|t| {
                        let v = scene.triangle(t).map(glam::Vec3::as_dvec3);
                        let area = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length();
                        let rim = v[0].distance(v[1]) + v[1].distance(v[2]) + v[2].distance(v[0]);
                        area / (spacing * spacing) + rim / spacing + 3.0
                    })
                    .sum();
                limits.check_memory(
                    "the paper's sampling",
                    (40.0 * estimate).min(u64::MAX as f64) as u64,
                )?;
                limits.check_cancel()?;
                let samples: Vec<DVec3> = collect(scene, parallel, |t, out| {
                    sample_triangle(scene.triangle(t).map(glam::Vec3::as_dvec3), spacing, out);
                });
                Ok(Self::from_samples(root, depth, &samples, parallel))
            }
        }
    }

    /// The occupancy octree of `new` made from this one, which `params`
    /// built over `old`: only the buckets of 64^3 finest cells that the
    /// triangles of [`Scene::diff`] reach are voxelised again. The same
    /// octree as [`LinearOctree::build_occupancy_limited`] over `new` with
    /// `params`, which it falls back to (the update is then `None`) when
    /// the local frames differ, when the edit changes the root cube or the
    /// depth (the scene's bounds moved), for the paper's sampling, or for
    /// a tree of fewer than two levels.
    ///
    /// # Errors
    /// As [`LinearOctree::build_occupancy_limited`]; the update's own
    /// memory (the buckets voxelised again) is checked against `limits`.
    pub fn update_occupancy(
        &self,
        (old, new): (&Scene, &Scene),
        params: &OccupancyParams,
        limits: &BuildLimits,
    ) -> Result<(Self, Option<OctreeUpdate>), OctreeError> {
        let rebuild = || Ok((Self::build_occupancy_limited(new, params, limits)?, None));
        let (root, depth) = params.resolution.root_and_depth(new)?;
        let depth = depth.saturating_add(params.refine).min(MAX_LEVEL);
        let same_grid = root == self.root && depth == self.depth && depth >= 2;
        let (Some(diff), Marking::Voxelize, true, Some(blocks)) =
            (old.diff(new), params.marking, same_grid, self.gray.blocks())
        else {
            return rebuild();
        };
        let parallel = crate::parallel::take(new.triangles().len() >= params.parallel_threshold);
        let ((index, mask), buckets) = update_voxel_words(
            blocks.parts(),
            (old, &diff.old),
            (new, &diff.new),
            (root, depth, params.inflate),
            parallel,
            limits,
        )?;
        let update = OctreeUpdate {
            buckets,
            triangles: diff.old.len() + diff.new.len(),
        };
        Ok((Self::from_words(root, depth, index, mask)?, Some(update)))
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

/// The paper's sampling of one triangle with spacing `spacing`: its three
/// vertices when every edge is shorter; otherwise a grid spanned by the two
/// edges at the corner opposite the longest edge, with steps shorter than
/// the spacing along both, plus the longest edge sampled at that spacing.
/// The sample count follows the area (a barycentric grid on the longest edge
/// would oversample slivers by the square of their aspect ratio).
pub fn sample_triangle(tri: [DVec3; 3], spacing: f64, out: &mut Vec<DVec3>) {
    let lengths = [
        (tri[1] - tri[2]).length(),
        (tri[2] - tri[0]).length(),
        (tri[0] - tri[1]).length(),
    ];
    // `a` is the corner opposite the longest edge.
    let k = (0..3)
        .max_by(|&i, &j| lengths[i].total_cmp(&lengths[j]))
        .unwrap_or(0);
    let (a, b, c) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
    if lengths[k].is_nan() || lengths[k] < spacing {
        out.extend_from_slice(&tri);
        return;
    }
    let steps = |len: f64| (len / spacing).floor() as usize + 1;
    let (n1, n2, n3) = (
        steps((b - a).length()),
        steps((c - a).length()),
        steps(lengths[k]),
    );
    let (ab, ac) = ((b - a) / n1 as f64, (c - a) / n2 as f64);
    for i in 0..=n1 {
        // i / n1 + j / n2 <= 1
        let j_max = (n2 * (n1 - i)) / n1;
        for j in 0..=j_max {
            out.push(a + ab * i as f64 + ac * j as f64);
        }
    }
    let bc = (c - b) / n3 as f64;
    for step in 1..n3 {
        out.push(b + bc * step as f64);
    }
}
