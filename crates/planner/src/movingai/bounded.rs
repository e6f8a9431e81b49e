//! Octree flights held to the grid optimum: an any-angle path is never
//! longer than the grid path it could have taken.

use glam::{UVec3, Vec3};

use super::{VoxelMap, grid_path_below, octile};
use crate::flight::{FlightError, FlightModel, FlightOptions};
use crate::outcome::{Answer, Status, polyline_length};

/// What the grid bound did for one flight ([`plan_within_grid`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridCheck {
    /// Nothing to do: no path was found, or the flight is no longer than
    /// the octile distance, which no grid path beats.
    NotNeeded,
    /// A grid search bounded by the flight's length, which expanded
    /// `voxels`, found no shorter grid path.
    Held {
        /// Voxels the grid search expanded.
        voxels: usize,
    },
    /// It found one: shortened by line of sight, it replaced the flight.
    Replaced {
        /// Voxels the grid search expanded.
        voxels: usize,
    },
}

/// The centre of voxel `v` (voxel `(i, j, k)` is the cube
/// `[i, i+1) x [j, j+1) x [k, k+1)`).
#[must_use]
pub fn voxel_centre(v: [u32; 3]) -> Vec3 {
    UVec3::from(v).as_vec3() + 0.5
}

/// Plans a flight between the centres of two voxels of `map` with `model`
/// (built over the map by [`voxel_octree`](super::voxel_octree) for a
/// point character) and holds it to the grid optimum: when the found
/// length exceeds the octile distance, A* on the voxels looks for a grid
/// path shorter than it ([`grid_path_below`], which only visits voxels
/// whose cost plus octile distance stays below that length); one it finds
/// is shortened by line of sight ([`FlightModel::shorten`]) and replaces
/// the flight. So a found answer is never longer than the grid optimum.
/// The answer's time includes the grid search's; its nodes expanded are
/// the flight search's leaves (the voxels are in the [`GridCheck`]).
///
/// # Errors
/// As [`FlightModel::plan`]: a weight below 1 or not finite.
pub fn plan_within_grid(
    model: &FlightModel,
    map: &VoxelMap,
    start: [u32; 3],
    goal: [u32; 3],
    options: &FlightOptions,
) -> Result<(Answer, GridCheck), FlightError> {
    let clock = std::time::Instant::now();
    let mut path = model.plan(voxel_centre(start), voxel_centre(goal), options)?;
    let check = match (path.status, path.length) {
        (Status::Found, Some(length)) if length > octile(start, goal) => {
            let (grid, voxels) = grid_path_below(map, start, goal, length);
            match grid {
                Some(grid) => {
                    let points: Vec<Vec3> = grid.voxels.iter().map(|&v| voxel_centre(v)).collect();
                    let waypoints = model.shorten(&points);
                    let shorter = polyline_length(&waypoints);
                    // Never longer than the grid path, so shorter than the
                    // flight (the test guards against rounding).
                    if shorter < length {
                        path.length = Some(shorter);
                        path.waypoints = waypoints;
                        GridCheck::Replaced { voxels }
                    } else {
                        GridCheck::Held { voxels }
                    }
                }
                None => GridCheck::Held { voxels },
            }
        }
        _ => GridCheck::NotNeeded,
    };
    path.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
    Ok((path, check))
}

#[cfg(test)]
mod tests {
    use std::fmt::Write as _;
    use std::path::Path;

    use super::*;
    use crate::movingai::{grid_astar, segment_enters_blocked, voxel_octree};

    /// A seeded random map: `share` of the voxels blocked (xorshift64).
    fn random_map(seed: u64, size: [u32; 3], share: f64) -> VoxelMap {
        let mut unit = crate::test_rng::units(seed);
        let mut text = format!("voxel {} {} {}\n", size[0], size[1], size[2]);
        for z in 0..size[2] {
            for y in 0..size[1] {
                for x in 0..size[0] {
                    if unit() < share {
                        let _ = writeln!(text, "{x} {y} {z}");
                    }
                }
            }
        }
        VoxelMap::parse(&text, Path::new("random.3dmap")).unwrap()
    }

    /// Against grid A* (the exact oracle) on seeded random maps, every
    /// pair of a sample of free voxels: a held flight is never longer than
    /// the grid optimum and never enters a blocked voxel. Leaf-to-leaf
    /// paths under a heavy weight (4) are often longer than the grid's,
    /// so there the bound must replace some; the default any-angle ones it
    /// must keep nearly always.
    #[test]
    fn held_flights_are_never_longer_than_the_grid_optimum() {
        let mut counts = [[0usize; 3]; 2];
        for seed in 0..12 {
            let map = random_map(seed, [14, 11, 5], 0.3);
            let model = FlightModel::from_tree(voxel_octree(&map).unwrap(), Vec3::ZERO, 1.0);
            let free: Vec<[u32; 3]> = (0..14 * 11 * 5)
                .map(|i| [i % 14, i / 14 % 11, i / 154])
                .filter(|v| !map.is_blocked(v.map(i64::from)))
                .step_by(9)
                .collect();
            for (k, (any_angle, heuristic_weight)) in
                [(true, 1.1), (false, 4.0)].into_iter().enumerate()
            {
                let options = FlightOptions {
                    any_angle,
                    heuristic_weight,
                    snap: Some(0.0),
                    partial: false,
                    ..FlightOptions::default()
                };
                for &a in &free {
                    for &b in free.iter().step_by(3) {
                        let (path, check) = plan_within_grid(&model, &map, a, b, &options).unwrap();
                        let grid = grid_astar(&map, a, b).length;
                        assert_eq!(path.status == Status::Found, grid.is_some(), "{a:?} {b:?}");
                        let (Some(len), Some(best)) = (path.length, grid) else {
                            continue;
                        };
                        assert!(
                            len <= best * (1.0 + 1e-9),
                            "{seed}: {a:?} {b:?}: {len} > {best}"
                        );
                        let sum: f64 = path
                            .waypoints
                            .windows(2)
                            .map(|w| w[0].as_dvec3().distance(w[1].as_dvec3()))
                            .sum();
                        // (The flight's length is summed before its
                        // waypoints are rounded to f32.)
                        assert!((sum - len).abs() <= 1e-6 * len.max(1.0));
                        assert_eq!(path.waypoints[0], voxel_centre(a));
                        assert_eq!(*path.waypoints.last().unwrap(), voxel_centre(b));
                        for w in path.waypoints.windows(2) {
                            let (p, q) = (w[0].as_dvec3(), w[1].as_dvec3());
                            assert!(
                                !segment_enters_blocked(&map, p, q),
                                "{any_angle} {check:?} {a:?} {b:?}: {p} {q} {:?}",
                                path.waypoints
                            );
                        }
                        let kind = match check {
                            GridCheck::NotNeeded => 0,
                            GridCheck::Held { .. } => 1,
                            GridCheck::Replaced { .. } => 2,
                        };
                        counts[k][kind] += 1;
                    }
                }
            }
        }
        let [any, leaf] = counts;
        assert!(leaf[2] > 100, "{counts:?}");
        assert!(any[2] * 100 < any.iter().sum::<usize>(), "{counts:?}");
    }
}
