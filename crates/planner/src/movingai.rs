//! The Moving AI 3D voxel benchmark (Warframe maps): map and scenario
//! files, and the grid A* that reproduces the files' optimal lengths.
//!
//! Move model (`../shared/assets/movingai/FORMAT.md`): 26-connected, costs
//! 1, sqrt 2 and sqrt 3, no corner cutting (every voxel of a move's bounding
//! box must be free), everything outside the map blocked. Lengths are summed
//! in `f64`.

use std::path::{Path, PathBuf};

use glam::{DVec3, UVec3, Vec3};
use octree_core::octree::Adjacency;
use octree_core::{LinearOctree, MortonKey, RootCube};

use crate::flight::{FlightModel, FlightOptions};
use crate::outcome::Status;
use crate::search::{self, Limits, PagedTable, RadixOpen, Settled, Space, Step, Table};

/// A bad map or scenario file.
#[derive(Debug, thiserror::Error)]
pub enum MovingAiError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A line does not parse or is out of range.
    #[error("{path}:{line}: {message}", path = path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// Line number, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// The largest map accepted, in voxels (the largest Warframe map has 89 M).
pub const MAX_VOXELS: u64 = 1 << 32;

/// A voxel map: blocked voxels as a bit set.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VoxelMap {
    /// Voxels along x, y and z.
    pub size: [u32; 3],
    blocked: Vec<u64>,
    blocked_count: usize,
}

fn read(path: &Path) -> Result<String, MovingAiError> {
    std::fs::read_to_string(path).map_err(|source| MovingAiError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn numbers<const N: usize, T: std::str::FromStr>(text: &str) -> Option<[T; N]> {
    let mut words = text.split_whitespace();
    let mut out = Vec::with_capacity(N);
    for _ in 0..N {
        out.push(words.next()?.parse().ok()?);
    }
    out.try_into().ok()
}

impl VoxelMap {
    /// Reads a `.3dmap` file.
    ///
    /// # Errors
    /// An unreadable file, a bad header, a line that is not three integers
    /// or a voxel outside the map: each names the line.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, MovingAiError> {
        let path = path.as_ref();
        Self::parse(&read(path)?, path)
    }

    /// Parses map text; `path` names it in errors.
    ///
    /// # Errors
    /// As [`VoxelMap::load`].
    pub fn parse(text: &str, path: &Path) -> Result<Self, MovingAiError> {
        let err = |line: usize, message: String| MovingAiError::Line {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text.lines().enumerate();
        let (_, header) = lines
            .next()
            .ok_or_else(|| err(1, "empty file".to_owned()))?;
        let size: [u32; 3] = header
            .strip_prefix("voxel")
            .and_then(numbers)
            .ok_or_else(|| err(1, format!("expected `voxel X Y Z`, found {header:?}")))?;
        let voxels = size.iter().map(|&s| u64::from(s)).product::<u64>();
        if size.contains(&0) || voxels > MAX_VOXELS {
            return Err(err(
                1,
                format!("map size {size:?} must be positive and at most {MAX_VOXELS} voxels"),
            ));
        }
        let mut map = Self {
            size,
            blocked: vec![0; voxels.div_ceil(64) as usize],
            blocked_count: 0,
        };
        for (n, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let v: [u32; 3] = numbers(line)
                .ok_or_else(|| err(n + 1, format!("expected `x y z`, found {line:?}")))?;
            let i = map
                .index(v)
                .ok_or_else(|| err(n + 1, format!("voxel {v:?} is outside the map {size:?}")))?;
            let (word, bit) = (i as usize / 64, i % 64);
            if map.blocked[word] & (1 << bit) == 0 {
                map.blocked[word] |= 1 << bit;
                map.blocked_count += 1;
            }
        }
        Ok(map)
    }

    /// Linear index of voxel `v`, `None` outside the map.
    #[must_use]
    pub fn index(&self, v: [u32; 3]) -> Option<u32> {
        let [x, y, z] = v;
        let [sx, sy, sz] = self.size;
        (x < sx && y < sy && z < sz).then(|| x + sx * (y + sy * z))
    }

    fn coords(&self, i: u32) -> [u32; 3] {
        let [sx, sy, _] = self.size;
        [i % sx, (i / sx) % sy, i / (sx * sy)]
    }

    /// Whether voxel `v` is blocked (outside the map counts as blocked).
    #[must_use]
    pub fn is_blocked(&self, v: [i64; 3]) -> bool {
        let inside = (0..3).all(|a| v[a] >= 0 && v[a] < i64::from(self.size[a]));
        if !inside {
            return true;
        }
        let i = u64::from(self.size[0]) * (v[1] as u64 + u64::from(self.size[1]) * v[2] as u64)
            + v[0] as u64;
        self.bit(i)
    }

    /// Whether the voxel of linear index `i` (inside the map) is blocked.
    fn bit(&self, i: u64) -> bool {
        self.blocked[(i / 64) as usize] & (1 << (i % 64)) != 0
    }

    /// Number of blocked voxels.
    #[must_use]
    pub fn blocked_count(&self) -> usize {
        self.blocked_count
    }

    /// The blocked voxels, in index order.
    pub fn blocked_voxels(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.blocked.iter().enumerate().flat_map(move |(w, &word)| {
            let mut bits = word;
            std::iter::from_fn(move || {
                if bits == 0 {
                    return None;
                }
                let b = bits.trailing_zeros();
                bits &= bits - 1;
                Some(self.coords(w as u32 * 64 + b))
            })
        })
    }
}

/// One benchmark problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Problem {
    /// Start voxel.
    pub start: [u32; 3],
    /// Goal voxel.
    pub goal: [u32; 3],
    /// The file's optimal length.
    pub optimal: f64,
}

/// Reads a `.3dscen` file.
///
/// # Errors
/// An unreadable file, a bad header or a problem line that does not parse,
/// naming the line.
pub fn load_scenarios(path: impl AsRef<Path>) -> Result<Vec<Problem>, MovingAiError> {
    let path = path.as_ref();
    let text = read(path)?;
    let err = |line: usize, message: String| MovingAiError::Line {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, l)) if l.trim() == "version 1" => {}
        other => {
            return Err(err(
                1,
                format!("expected `version 1`, found {:?}", other.map(|o| o.1)),
            ));
        }
    }
    lines
        .next()
        .ok_or_else(|| err(2, "missing map name".to_owned()))?;
    let mut problems = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let values: [f64; 7] = numbers(line).ok_or_else(|| {
            err(
                n + 1,
                format!("expected 6 coordinates and a length, found {line:?}"),
            )
        })?;
        let coord = |v: f64| {
            (v >= 0.0 && v.fract() == 0.0 && v < f64::from(u32::MAX))
                .then_some(v as u32)
                .ok_or_else(|| err(n + 1, format!("{v} is not a voxel coordinate")))
        };
        problems.push(Problem {
            start: [coord(values[0])?, coord(values[1])?, coord(values[2])?],
            goal: [coord(values[3])?, coord(values[4])?, coord(values[5])?],
            optimal: values[6],
        });
    }
    Ok(problems)
}

/// Every `floor(P / n)`-th problem from the first, `n` of them at most (all
/// when `n` is `None` or at least `P`).
#[must_use]
pub fn spread(problems: &[Problem], n: Option<usize>) -> Vec<Problem> {
    match n {
        Some(n) if n > 0 && n < problems.len() => {
            let step = problems.len() / n;
            problems.iter().step_by(step).take(n).copied().collect()
        }
        Some(0) => Vec::new(),
        _ => problems.to_vec(),
    }
}

/// The 3D octile distance: admissible and consistent for this move model.
#[must_use]
pub fn octile(a: [u32; 3], b: [u32; 3]) -> f64 {
    let [x, y, z] = [0, 1, 2].map(|i| u64::from(a[i].abs_diff(b[i])));
    let lo = x.min(y).min(z);
    let hi = x.max(y).max(z);
    let mid = x + y + z - lo - hi;
    (3f64.sqrt() - 2f64.sqrt()) * lo as f64 + (2f64.sqrt() - 1.0) * mid as f64 + hi as f64
}

/// A move: offset, cost, and the bits (in the 3 x 3 x 3 neighbourhood mask
/// of [`neighbourhood_bit`]) of the target and of every other voxel of its
/// bounding box, all of which must be free.
struct Move {
    delta: [i64; 3],
    cost: f64,
    need: u32,
}

/// Bit of offset `d` (each coordinate -1, 0 or 1) in a neighbourhood mask.
fn neighbourhood_bit(d: [i64; 3]) -> u32 {
    1 << ((d[0] + 1) + 3 * (d[1] + 1) + 9 * (d[2] + 1))
}

fn moves() -> Vec<Move> {
    let mut out = Vec::with_capacity(26);
    for dz in -1..=1i64 {
        for dy in -1..=1i64 {
            for dx in -1..=1i64 {
                let delta = [dx, dy, dz];
                let changed = delta.iter().filter(|&&d| d != 0).count();
                if changed == 0 {
                    continue;
                }
                let cost = [0.0, 1.0, 2f64.sqrt(), 3f64.sqrt()][changed];
                // Every voxel of the bounding box but the start.
                let mut need = 0;
                for mz in [0, dz] {
                    for my in [0, dy] {
                        for mx in [0, dx] {
                            if [mx, my, mz] != [0, 0, 0] {
                                need |= neighbourhood_bit([mx, my, mz]);
                            }
                        }
                    }
                }
                out.push(Move { delta, cost, need });
            }
        }
    }
    out
}

/// The result of one grid search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridResult {
    /// Optimal length, `None` when the goal is unreachable or an end is
    /// blocked.
    pub length: Option<f64>,
    /// Nodes expanded.
    pub expanded: usize,
}

/// The voxel grid as a search space: 26 moves, a diagonal one only when
/// every voxel of its bounding box is free.
struct Grid<'m> {
    map: &'m VoxelMap,
    moves: Vec<Move>,
    /// Index offset of each move.
    offsets: Vec<i64>,
    size: [i64; 3],
    goal: [u32; 3],
    goal_index: u32,
}

impl Space for Grid<'_> {
    type Node = u32;
    type Label = ();
    type Cost = f64;

    fn heuristic(&self, node: u32, (): &()) -> f64 {
        octile(self.map.coords(node), self.goal)
    }

    fn is_goal(&self, node: u32) -> bool {
        node == self.goal_index
    }

    fn successors(&mut self, index: u32, (): &(), out: &mut Vec<Step<u32, (), f64>>) {
        out.clear();
        let [sx, sy, sz] = self.size;
        let here = self.map.coords(index).map(i64::from);
        let interior = here[0] > 0
            && here[1] > 0
            && here[2] > 0
            && here[0] + 1 < sx
            && here[1] + 1 < sy
            && here[2] + 1 < sz;
        let mut blocked = 0u32;
        for (m, &off) in self.moves.iter().zip(&self.offsets) {
            let b = if interior {
                self.map.bit(u64::from(index).wrapping_add_signed(off))
            } else {
                self.map.is_blocked([
                    here[0] + m.delta[0],
                    here[1] + m.delta[1],
                    here[2] + m.delta[2],
                ])
            };
            if b {
                blocked |= neighbourhood_bit(m.delta);
            }
        }
        out.extend(
            self.moves
                .iter()
                .zip(&self.offsets)
                .filter(|(m, _)| blocked & m.need == 0)
                .map(|(m, &off)| Step {
                    to: (i64::from(index) + off) as u32,
                    label: (),
                    cost: m.cost,
                }),
        );
    }
}

/// A* on the voxels under the benchmark's move model (the workspace's
/// search core with a radix heap and a paged table). Memory follows the
/// voxels the search touches (pages of 4,096), never the map's size.
#[must_use]
pub fn grid_astar(map: &VoxelMap, start: [u32; 3], goal: [u32; 3]) -> GridResult {
    let unreachable = GridResult {
        length: None,
        expanded: 0,
    };
    let (Some(s), Some(g)) = (map.index(start), map.index(goal)) else {
        return unreachable;
    };
    if map.is_blocked(start.map(i64::from)) || map.is_blocked(goal.map(i64::from)) {
        return unreachable;
    }
    let moves = moves();
    let size = map.size.map(i64::from);
    let offsets = moves
        .iter()
        .map(|m| m.delta[0] + size[0] * (m.delta[1] + size[1] * m.delta[2]))
        .collect();
    let mut grid = Grid {
        map,
        moves,
        offsets,
        size,
        goal,
        goal_index: g,
    };
    let voxels = map.size.iter().map(|&v| v as usize).product();
    let mut table = PagedTable::new(voxels);
    let mut open = RadixOpen::default();
    let outcome = search::run::<_, _, _, Settled<u32>>(
        &mut grid,
        &mut table,
        &mut open,
        (s, ()),
        &Limits::EXACT,
    );
    GridResult {
        length: outcome.end.map(|end| table.record(end).g),
        expanded: outcome.expanded,
    }
}

/// The map as an occupancy octree of unit voxels: blocked voxels are gray
/// cells of the finest level, and everything of the root cube outside the
/// map is gray too (the coarsest cells covering it), so the outside is a
/// closed solid. Voxel `(i, j, k)` is the cube `[i, i+1) x [j, j+1) x [k, k+1)`.
///
/// # Panics
/// Never for a map [`VoxelMap::parse`] accepted.
#[must_use]
pub fn voxel_octree(map: &VoxelMap) -> LinearOctree {
    let largest = map.size.iter().copied().max().unwrap_or(1);
    let depth = largest.next_power_of_two().trailing_zeros() as u8;
    let root = RootCube {
        min: Vec3::ZERO,
        // A power of two: exact in f32.
        size: (1u64 << depth) as f32,
    };
    let mut cells: Vec<MortonKey> = map
        .blocked_voxels()
        .filter_map(|v| MortonKey::from_cell(depth, UVec3::from(v)))
        .collect();
    // The outside of the map within the root cube.
    let size = UVec3::from(map.size).as_u64vec3();
    let mut stack = vec![MortonKey::ROOT];
    while let Some(key) = stack.pop() {
        let shift = u32::from(depth - key.level());
        let lo = key.cell().as_u64vec3() << shift;
        let hi = lo + (1u64 << shift);
        if lo.cmpge(size).any() {
            cells.push(key);
        } else if hi.cmpgt(size).any() {
            stack.extend((0..8).filter_map(|o| key.child(o)));
        }
    }
    LinearOctree::from_cells(root, depth, cells).unwrap_or_else(|e| unreachable!("{e}"))
}

/// Whether the segment between two points (voxel units, voxel `(i, j, k)`
/// the cube `[i, i+1) x [j, j+1) x [k, k+1)`) passes through the interior
/// of a blocked voxel; outside the map counts as blocked.
///
/// Exact, by a voxel walk (Amanatides–Woo) in `f64`: the segment is cut at
/// every integer plane it crosses, and each piece lies in one closed voxel.
/// A piece enters that voxel iff its midpoint has no coordinate within
/// 1e-9 of an integer; otherwise it lies in a face or edge plane (or within
/// 2e-9 of one) and only touches. So running along faces and edges,
/// passing through edges and corners, or grazing by less than 1e-9 does
/// not count. A zero-length segment enters the voxel containing its point;
/// a point that is not finite or lies 2^40 voxels out counts as entering.
/// Cost: one step per plane crossed.
#[must_use]
pub fn segment_enters_blocked(map: &VoxelMap, a: DVec3, b: DVec3) -> bool {
    // How close to an integer a midpoint coordinate may be and still lie
    // in a grid plane.
    const PLANE: f64 = 1e-9;
    // Far outside any map (sides are below 2^32 voxels).
    const FAR: f64 = (1u64 << 40) as f64;
    // The comparison is false for NaN too.
    let near = |p: DVec3| p.abs().cmplt(DVec3::splat(FAR)).all();
    if !near(a) || !near(b) {
        return true;
    }
    let d = b - a;
    if d == DVec3::ZERO {
        return map.is_blocked(a.floor().as_i64vec3().to_array());
    }
    let (a, d) = (a.to_array(), d.to_array());
    // Per axis: the next integer plane ahead, the direction, and the segment
    // parameter there (infinite along a constant coordinate).
    let mut plane = [0.0; 3];
    let mut step = [0.0; 3];
    let mut next = [f64::INFINITY; 3];
    for k in 0..3 {
        if d[k] > 0.0 {
            (plane[k], step[k]) = (a[k].floor() + 1.0, 1.0);
        } else if d[k] < 0.0 {
            (plane[k], step[k]) = (a[k].ceil() - 1.0, -1.0);
        } else {
            continue;
        }
        next[k] = (plane[k] - a[k]) / d[k];
    }
    let mut t0 = 0.0;
    loop {
        let t1 = next[0].min(next[1]).min(next[2]).min(1.0);
        if t1 > t0 {
            let t = 0.5 * (t0 + t1);
            let m = [0, 1, 2].map(|k| a[k] + d[k] * t);
            let interior = m.iter().all(|&c| (c - c.round()).abs() > PLANE);
            if interior && map.is_blocked(m.map(|c| c.floor() as i64)) {
                return true;
            }
        }
        if t1 >= 1.0 {
            return false;
        }
        // Cross every plane at t1 together (an edge or a corner); near ties
        // leave pieces too short to count.
        for k in 0..3 {
            if next[k] == t1 {
                plane[k] += step[k];
                next[k] = (plane[k] - a[k]) / d[k];
            }
        }
        t0 = t1;
    }
}

/// Runs the octree flight planner (any-angle, point character, leaves
/// joined by `adjacency`) on `problems`, paths between voxel centres; a
/// path that enters a blocked voxel counts as a mismatch.
#[must_use]
pub fn run_octree(
    map: &VoxelMap,
    problems: &[Problem],
    load_ms: f64,
    adjacency: Adjacency,
) -> Report {
    let clock = std::time::Instant::now();
    let model = FlightModel::from_tree(voxel_octree(map), Vec3::ZERO, 1.0);
    let build_ms = clock.elapsed().as_secs_f64() * 1e3;
    let options = FlightOptions {
        snap: Some(0.0),
        partial: false,
        adjacency,
        ..FlightOptions::default()
    };
    let centre = |v: [u32; 3]| UVec3::from(v).as_vec3() + 0.5;
    let mut tally = Tally::default();
    for p in problems {
        let Ok(path) = model.plan(centre(p.start), centre(p.goal), &options) else {
            tally.mismatches += 1;
            continue;
        };
        let length = match (path.status, path.length) {
            (Status::Found, Some(len)) => Some(len),
            _ => None,
        };
        let clean = length.is_some()
            && !path
                .waypoints
                .windows(2)
                .any(|w| segment_enters_blocked(map, w[0].as_dvec3(), w[1].as_dvec3()));
        tally.record(path.plan_ms, path.expanded, length, p.optimal, clean);
    }
    tally.report("octree", problems.len(), load_ms + build_ms)
}

/// Per-problem results, summed into a [`Report`].
#[derive(Default)]
struct Tally {
    times: Vec<f64>,
    solved: usize,
    mismatches: usize,
    expanded: usize,
    ratio_sum: f64,
    max_ratio: f64,
}

impl Tally {
    /// One problem: its time, nodes expanded, length (`None` unsolved) and
    /// whether the path is acceptable (`ok`; an unsolved one never is).
    fn record(&mut self, ms: f64, expanded: usize, length: Option<f64>, optimal: f64, ok: bool) {
        self.times.push(ms);
        self.expanded += expanded;
        if let Some(len) = length {
            self.solved += 1;
            let ratio = len / optimal;
            self.ratio_sum += ratio;
            self.max_ratio = self.max_ratio.max(ratio);
        }
        if !ok || length.is_none() {
            self.mismatches += 1;
        }
    }

    fn report(mut self, mode: &'static str, problems: usize, load_ms: f64) -> Report {
        self.times.sort_by(f64::total_cmp);
        Report {
            mode,
            problems,
            solved: self.solved,
            mismatches: self.mismatches,
            mean_ratio: if self.solved > 0 {
                self.ratio_sum / self.solved as f64
            } else {
                0.0
            },
            max_ratio: self.max_ratio,
            p50_ms: percentile(&self.times, 0.5),
            p95_ms: percentile(&self.times, 0.95),
            max_ms: self.times.last().copied().unwrap_or(0.0),
            mean_expanded: self.expanded as f64 / problems.max(1) as f64,
            load_ms,
        }
    }
}

/// What `planner movingai --json` prints.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Report {
    /// Search mode.
    pub mode: &'static str,
    /// Problems run.
    pub problems: usize,
    /// Problems with a path.
    pub solved: usize,
    /// Grid mode: problems whose length differs from the file's by more
    /// than 1e-6 relative. Octree mode: problems unsolved or whose path
    /// enters a blocked voxel.
    pub mismatches: usize,
    /// Mean of length / file optimum.
    pub mean_ratio: f64,
    /// Largest length / file optimum.
    pub max_ratio: f64,
    /// Median time per problem, ms.
    pub p50_ms: f64,
    /// 95th percentile time per problem, ms.
    pub p95_ms: f64,
    /// Slowest problem, ms.
    pub max_ms: f64,
    /// Mean nodes expanded.
    pub mean_expanded: f64,
    /// Loading the map and scenarios (and, in octree mode, building the
    /// octree), ms: not in the times above.
    pub load_ms: f64,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// Runs grid A* on `problems` and compares with their optimal lengths.
#[must_use]
pub fn run_grid(map: &VoxelMap, problems: &[Problem], load_ms: f64) -> Report {
    let mut tally = Tally::default();
    for p in problems {
        let start = std::time::Instant::now();
        let r = grid_astar(map, p.start, p.goal);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let exact = r
            .length
            .is_some_and(|len| (len - p.optimal).abs() <= 1e-6 * p.optimal.max(1.0));
        tally.record(ms, r.expanded, r.length, p.optimal, exact);
    }
    tally.report("grid", problems.len(), load_ms)
}

impl Report {
    /// The human-readable form.
    #[must_use]
    pub fn to_text(&self) -> String {
        format!(
            "{} mode: {} of {} solved, {} mismatches; ratio mean {:.6} max {:.6}; per problem p50 {:.2} ms, p95 {:.2} ms, max {:.2} ms; {:.0} nodes expanded on average; loaded in {:.0} ms",
            self.mode,
            self.solved,
            self.problems,
            self.mismatches,
            self.mean_ratio,
            self.max_ratio,
            self.p50_ms,
            self.p95_ms,
            self.max_ms,
            self.mean_expanded,
            self.load_ms
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(text: &str) -> VoxelMap {
        VoxelMap::parse(text, Path::new("t.3dmap")).unwrap()
    }

    #[test]
    fn moves_check_their_bounding_boxes() {
        let m = moves();
        assert_eq!(m.len(), 26);
        let sizes = |n: u32| m.iter().filter(|m| m.need.count_ones() == n).count();
        assert_eq!((sizes(1), sizes(3), sizes(7)), (6, 12, 8));
    }

    #[test]
    fn open_grid_paths_are_octile() {
        let open = map("voxel 6 6 6\n");
        for goal in [[5, 0, 0], [5, 5, 0], [5, 5, 5], [3, 5, 1]] {
            let r = grid_astar(&open, [0, 0, 0], goal);
            assert!((r.length.unwrap() - octile([0, 0, 0], goal)).abs() < 1e-12);
        }
    }

    #[test]
    fn no_corner_cutting() {
        // A single blocked voxel at (1, 0, 0) forbids the diagonal (0,0,0) ->
        // (1,1,0): the path goes round through (0,1,0): 2 instead of sqrt 2.
        let m = map("voxel 2 2 1\n1 0 0\n");
        let r = grid_astar(&m, [0, 0, 0], [1, 1, 0]);
        assert!((r.length.unwrap() - 2.0).abs() < 1e-12);
        // A wall with no way round: unreachable.
        let wall = map("voxel 3 1 1\n1 0 0\n");
        assert_eq!(grid_astar(&wall, [0, 0, 0], [2, 0, 0]).length, None);
        assert_eq!(grid_astar(&wall, [1, 0, 0], [2, 0, 0]).length, None);
        assert_eq!(grid_astar(&wall, [0, 0, 0], [9, 0, 0]).length, None);
    }

    #[test]
    fn bad_files_name_the_line() {
        let e = VoxelMap::parse("voxel 2 2\n", Path::new("m"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m:1:"), "{e}");
        let e = VoxelMap::parse("voxel 2 2 2\n0 0 0\n2 0 0\n", Path::new("m"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m:3:") && e.contains("outside"), "{e}");
        let e = VoxelMap::parse("voxel 2 2 2\n0 x 0\n", Path::new("m"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m:2:"), "{e}");
        let e = VoxelMap::parse("voxel 100000 100000 100000\n", Path::new("m"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("at most"), "{e}");
        let m = map("voxel 3 3 3\n0 0 0\n2 2 2\n0 0 0\n");
        assert_eq!(m.blocked_count(), 2);
        assert_eq!(
            m.blocked_voxels().collect::<Vec<_>>(),
            [[0, 0, 0], [2, 2, 2]]
        );
    }

    #[test]
    fn voxel_octree_closes_the_outside() {
        let m = map("voxel 5 3 2\n1 1 1\n4 2 0\n");
        let tree = voxel_octree(&m);
        tree.validate().unwrap();
        assert_eq!(tree.depth(), 3);
        for x in 0..8 {
            for y in 0..8 {
                for z in 0..8 {
                    let p = Vec3::new(x as f32 + 0.5, y as f32 + 0.5, z as f32 + 0.5);
                    let blocked = m.is_blocked([x, y, z]);
                    assert_eq!(!tree.locate(p).is_empty(), blocked, "{x} {y} {z}");
                }
            }
        }
        // Touching a blocked voxel's face is not entering it.
        assert!(!segment_enters_blocked(
            &m,
            DVec3::new(0.5, 1.5, 1.0),
            DVec3::new(3.5, 1.5, 1.0)
        ));
        assert!(segment_enters_blocked(
            &m,
            DVec3::new(0.5, 1.5, 1.5),
            DVec3::new(3.5, 1.5, 1.5)
        ));
    }

    #[test]
    fn spread_takes_every_kth() {
        let p: Vec<Problem> = (0..10)
            .map(|i| Problem {
                start: [i, 0, 0],
                goal: [0, 0, 0],
                optimal: 0.0,
            })
            .collect();
        let s = spread(&p, Some(3));
        assert_eq!(s.iter().map(|p| p.start[0]).collect::<Vec<_>>(), [0, 3, 6]);
        assert_eq!(spread(&p, None).len(), 10);
        assert_eq!(spread(&p, Some(50)).len(), 10);
    }
}
