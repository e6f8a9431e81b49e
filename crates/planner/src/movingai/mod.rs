//! The Moving AI 3D voxel benchmark (Warframe maps): map and scenario
//! files, and the grid A* that reproduces the files' optimal lengths.
//!
//! Move model (`../shared/assets/movingai/FORMAT.md`): 26-connected, costs
//! 1, sqrt 2 and sqrt 3, no corner cutting (every voxel of a move's bounding
//! box must be free), everything outside the map blocked. Lengths are summed
//! in `f64`.

//!
//! The module's parts: the files (here), `grid` (the benchmark's move
//! model as a space of the search core), `octree` (the map as an occupancy
//! octree, and the exact voxel walk that checks octree paths), `bounded`
//! (octree flights held to the grid optimum) and `report` (running a
//! map's problems and summing them up).

mod bounded;
mod grid;
mod octree;
mod report;

use std::path::{Path, PathBuf};

pub use bounded::{GridCheck, plan_within_grid, voxel_centre};
pub use grid::{GridPath, GridResult, grid_astar, grid_path_below};
pub use octree::{segment_enters_blocked, voxel_octree};
pub use report::{OctreeRun, Report, Worst, run_grid, run_octree};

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
    /// A side of the map is longer than the octree's finest level allows
    /// (octree mode; the grid search has no such limit).
    #[error(
        "map size {size:?}: a side over {max} voxels does not fit the octree's {levels} levels (grid mode has no such limit)",
        max = 1u64 << octree_core::MAX_LEVEL,
        levels = octree_core::MAX_LEVEL
    )]
    TooLargeForOctree {
        /// The map's size in voxels.
        size: [u32; 3],
    },
}

/// The largest map accepted, in voxels: below 2^32, so that every index
/// and a "none" fit a `u32` (the largest Warframe map has 89 M).
pub const MAX_VOXELS: u64 = u32::MAX as u64;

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

#[cfg(test)]
mod tests {
    use super::*;

    fn map(text: &str) -> VoxelMap {
        VoxelMap::parse(text, Path::new("t.3dmap")).unwrap()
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
