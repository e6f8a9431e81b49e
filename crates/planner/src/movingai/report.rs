//! Running a map's problems, grid or octree, and summing them up.

use glam::Vec3;
use octree_core::octree::Adjacency;

use super::bounded::{GridCheck, plan_within_grid, voxel_centre};
use super::{MovingAiError, Problem, VoxelMap, grid_astar, segment_enters_blocked, voxel_octree};
use crate::flight::{DEFAULT_HEURISTIC_WEIGHT, FlightModel, FlightOptions};
use crate::outcome::Status;

/// How [`run_octree`] plans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctreeRun {
    /// Which leaves are joined (faces only by default).
    pub adjacency: Adjacency,
    /// The factor on the search's heuristic
    /// ([`FlightOptions::heuristic_weight`]).
    pub heuristic_weight: f64,
    /// Hold every path to the grid optimum ([`plan_within_grid`]); off,
    /// the flight planner's paths as they are.
    pub grid_bound: bool,
}

impl Default for OctreeRun {
    fn default() -> Self {
        Self {
            adjacency: Adjacency::Face,
            heuristic_weight: DEFAULT_HEURISTIC_WEIGHT,
            grid_bound: true,
        }
    }
}

/// Runs the octree flight planner (any-angle, point character, paths
/// between voxel centres, as `run` says) on `problems`; a path that
/// enters a blocked voxel, or a problem the planner refuses, counts as a
/// mismatch.
///
/// # Errors
/// A map too large for the octree ([`voxel_octree`]).
pub fn run_octree(
    map: &VoxelMap,
    problems: &[Problem],
    load_ms: f64,
    run: &OctreeRun,
) -> Result<Report, MovingAiError> {
    let clock = std::time::Instant::now();
    let model = FlightModel::from_tree(voxel_octree(map)?, Vec3::ZERO, 1.0);
    let build_ms = clock.elapsed().as_secs_f64() * 1e3;
    let options = FlightOptions {
        snap: Some(0.0),
        partial: false,
        adjacency: run.adjacency,
        heuristic_weight: run.heuristic_weight,
        ..FlightOptions::default()
    };
    let mut tally = Tally::default();
    for p in problems {
        let planned = if run.grid_bound {
            plan_within_grid(&model, map, p.start, p.goal, &options)
        } else {
            model
                .plan(voxel_centre(p.start), voxel_centre(p.goal), &options)
                .map(|path| (path, GridCheck::NotNeeded))
        };
        let Ok((path, check)) = planned else {
            tally.mismatches += 1;
            continue;
        };
        if let GridCheck::Held { voxels } | GridCheck::Replaced { voxels } = check {
            tally.grid_checks += 1;
            tally.grid_voxels += voxels;
            tally.grid_replaced += usize::from(matches!(check, GridCheck::Replaced { .. }));
        }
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
    grid_checks: usize,
    grid_replaced: usize,
    grid_voxels: usize,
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
            grid_checks: self.grid_checks,
            grid_replaced: self.grid_replaced,
            mean_grid_voxels: if self.grid_checks > 0 {
                self.grid_voxels as f64 / self.grid_checks as f64
            } else {
                0.0
            },
            load_ms,
        }
    }
}

/// What `planner movingai --json` prints.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
    /// Mean nodes expanded (octree mode: leaves).
    pub mean_expanded: f64,
    /// Octree mode with the grid bound: flights longer than the octile
    /// distance, which a bounded grid search checked.
    pub grid_checks: usize,
    /// Of those, the flights a shorter grid path (shortened) replaced.
    pub grid_replaced: usize,
    /// Voxels a grid bound's search expanded, on average over the checks.
    pub mean_grid_voxels: f64,
    /// Loading the map and scenarios (and, in octree mode, building the
    /// octree), ms: not in the times above.
    pub load_ms: f64,
}

/// A problem of a report, by its voxels.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
