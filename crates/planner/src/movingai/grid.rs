//! The benchmark's move model as a space of the search core: 26 moves,
//! costs 1, sqrt 2 and sqrt 3, no corner cutting.

use super::{VoxelMap, octile};
use crate::search::{self, Limits, Open, PagedTable, RadixOpen, Settled, Space, Step, Table};

/// A move: offset, cost, and the bits (in the 3 x 3 x 3 neighbourhood mask
/// of [`neighbourhood_bit`]) of the target and of every other voxel of its
/// bounding box, all of which must be free.
pub(super) struct Move {
    delta: [i64; 3],
    cost: f64,
    need: u32,
}

/// Bit of offset `d` (each coordinate -1, 0 or 1) in a neighbourhood mask.
pub(super) fn neighbourhood_bit(d: [i64; 3]) -> u32 {
    1 << ((d[0] + 1) + 3 * (d[1] + 1) + 9 * (d[2] + 1))
}

pub(super) fn moves() -> Vec<Move> {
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
pub(super) struct Grid<'m> {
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

    /// (Every free move is listed: its cost is a constant, and the search
    /// looks its target up anyway.)
    fn successors(
        &mut self,
        index: u32,
        (): &(),
        _skip: impl FnMut(u32) -> bool,
        out: &mut Vec<Step<u32, (), f64>>,
    ) {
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
    let (path, expanded) = grid_path_below(map, start, goal, f64::INFINITY);
    GridResult {
        length: path.map(|p| p.length),
        expanded,
    }
}

/// An optimal grid path: its length and its voxels, start to goal.
#[derive(Clone, Debug, PartialEq)]
pub struct GridPath {
    /// Length (moves cost 1, sqrt 2 and sqrt 3).
    pub length: f64,
    /// The voxels from the start to the goal, each a move from the last.
    pub voxels: Vec<[u32; 3]>,
}

/// [`grid_astar`] with the path, and through the voxels whose cost from
/// the start plus octile distance to the goal is below `bound` only: the
/// optimal grid path when one is shorter than `bound`, else `None` (also
/// for an unreachable goal or a blocked end); with the nodes expanded. A
/// bound just above the octile distance keeps the search near the
/// straight line.
#[must_use]
pub fn grid_path_below(
    map: &VoxelMap,
    start: [u32; 3],
    goal: [u32; 3],
    bound: f64,
) -> (Option<GridPath>, usize) {
    let (Some(s), Some(g)) = (map.index(start), map.index(goal)) else {
        return (None, 0);
    };
    if map.is_blocked(start.map(i64::from)) || map.is_blocked(goal.map(i64::from)) {
        return (None, 0);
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
    let mut open = Below {
        open: RadixOpen::default(),
        bound,
    };
    let outcome = search::run::<_, _, _, Settled<u32>>(
        &mut grid,
        &mut table,
        &mut open,
        (s, ()),
        &Limits::EXACT,
    );
    let path = outcome.end.map(|end| GridPath {
        length: table.get(end).g,
        voxels: search::walk_back(&mut table, end)
            .into_iter()
            .map(|(v, ())| map.coords(v))
            .collect(),
    });
    (path, outcome.expanded)
}

/// An open list that drops every item queued at `f >= bound`: with a
/// consistent heuristic, A* then finds exactly the paths shorter than the
/// bound.
struct Below<O> {
    open: O,
    bound: f64,
}

impl<I, O: Open<f64, I>> Open<f64, I> for Below<O> {
    fn push(&mut self, f: f64, item: I) {
        if f < self.bound {
            self.open.push(f, item);
        }
    }
    fn pop(&mut self) -> Option<I> {
        self.open.pop()
    }
}

#[cfg(test)]
mod tests {
    use std::fmt::Write as _;
    use std::path::Path;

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

    /// A bounded search finds the optimum exactly when it is below the
    /// bound, and its path is a chain of free moves whose costs sum to
    /// the length.
    #[test]
    fn bounded_paths_are_the_optimum_below_the_bound() {
        // A wall across x = 2 with one gap at the far corner.
        let mut text = String::from("voxel 5 4 2\n");
        for y in 0..4 {
            for z in 0..2 {
                if (y, z) != (3, 1) {
                    let _ = writeln!(text, "2 {y} {z}");
                }
            }
        }
        let m = map(&text);
        let (start, goal) = ([0, 0, 0], [4, 0, 0]);
        let best = grid_astar(&m, start, goal).length.unwrap();
        assert!(best > octile(start, goal) + 1.0);
        let (path, _) = grid_path_below(&m, start, goal, best + 1e-9);
        let path = path.unwrap();
        assert_eq!(path.length, best);
        assert_eq!(
            (path.voxels[0], *path.voxels.last().unwrap()),
            (start, goal)
        );
        let table = moves();
        let mut sum = 0.0;
        for w in path.voxels.windows(2) {
            let delta = [0, 1, 2].map(|i| i64::from(w[1][i]) - i64::from(w[0][i]));
            let mv = table.iter().find(|mv| mv.delta == delta).unwrap();
            // Every voxel of the move's box is free.
            for (bit, d) in (0..27).map(|b| (1 << b, [b % 3 - 1, b / 3 % 3 - 1, b / 9 - 1])) {
                if mv.need & bit != 0 {
                    let v = [0, 1, 2].map(|i| i64::from(w[0][i]) + d[i]);
                    assert!(!m.is_blocked(v), "{w:?} cuts {v:?}");
                }
            }
            sum += mv.cost;
        }
        assert!((sum - best).abs() < 1e-12);
        // At or below the optimum: nothing, and fewer voxels expanded.
        let (none, fewer) = grid_path_below(&m, start, goal, best);
        assert_eq!(none, None);
        assert!(fewer < grid_astar(&m, start, goal).expanded);
        assert_eq!(
            grid_path_below(&m, start, goal, octile(start, goal)),
            (None, 0)
        );
    }
}
