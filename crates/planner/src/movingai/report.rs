//! Running a map's problems, grid or octree, and summing them up.

use glam::{UVec3, Vec3};
use octree_core::octree::Adjacency;

use super::{MovingAiError, Problem, VoxelMap, grid_astar, segment_enters_blocked, voxel_octree};
use crate::flight::{FlightModel, FlightOptions};
use crate::outcome::Status;

/// Runs the octree flight planner (any-angle, point character, leaves
/// joined by `adjacency`, the heuristic weighted by `weight`) on
/// `problems`, paths between voxel centres; a path that enters a blocked
/// voxel, or a problem the planner refuses, counts as a mismatch.
///
/// # Errors
/// A map too large for the octree ([`voxel_octree`]).
pub fn run_octree(
    map: &VoxelMap,
    problems: &[Problem],
    load_ms: f64,
    adjacency: Adjacency,
    weight: f64,
) -> Result<Report, MovingAiError> {
    let clock = std::time::Instant::now();
    let model = FlightModel::from_tree(voxel_octree(map)?, Vec3::ZERO, 1.0);
    let build_ms = clock.elapsed().as_secs_f64() * 1e3;
    let options = FlightOptions {
        snap: Some(0.0),
        partial: false,
        adjacency,
        heuristic_weight: weight,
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
        tally.record(p, path.plan_ms, path.expanded, length, clean);
    }
    Ok(tally.report("octree", problems.len(), load_ms + build_ms))
}

/// Per-problem results, summed into a [`Report`].
#[derive(Default)]
pub(super) struct Tally {
    times: Vec<f64>,
    solved: usize,
    mismatches: usize,
    expanded: usize,
    ratio_sum: f64,
    max_ratio: f64,
    worst: Option<Worst>,
}

impl Tally {
    /// One problem: its time, nodes expanded, length (`None` unsolved) and
    /// whether the path is acceptable (`ok`; an unsolved one never is).
    fn record(&mut self, p: &Problem, ms: f64, expanded: usize, length: Option<f64>, ok: bool) {
        self.times.push(ms);
        self.expanded += expanded;
        if let Some(len) = length {
            self.solved += 1;
            let ratio = len / p.optimal;
            self.ratio_sum += ratio;
            if self.worst.is_none() || ratio > self.max_ratio {
                self.worst = Some(Worst {
                    start: p.start,
                    goal: p.goal,
                    ratio,
                });
            }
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
            worst: self.worst,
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
    /// The problem with that ratio (the first of equals), to run again
    /// alone; `None` when none was solved.
    pub worst: Option<Worst>,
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

/// A problem of a report, by its voxels.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Worst {
    /// Start voxel.
    pub start: [u32; 3],
    /// Goal voxel.
    pub goal: [u32; 3],
    /// Length / the file's optimum.
    pub ratio: f64,
}

pub(super) fn percentile(sorted: &[f64], p: f64) -> f64 {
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
        tally.record(p, ms, r.expanded, r.length, exact);
    }
    tally.report("grid", problems.len(), load_ms)
}
