//! `planner batch`: query files, one answer a line, and their summary.

use std::path::Path;

use glam::DVec3;
use planner::Status;
use serde::Serialize;

/// One line of a `batch` answer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BatchResult {
    /// As in [`PlanOutput::status`].
    pub status: Status,
    /// As in [`PlanOutput::length`].
    pub length: Option<f64>,
    /// As in [`PlanOutput::plan_ms`].
    pub plan_ms: f64,
    /// As in [`PlanOutput::navmesh`] (left out without a mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub navmesh: Option<bool>,
}

/// The `summary` of a `batch` answer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BatchSummary {
    /// Query lines.
    pub queries: usize,
    /// `found` answers.
    pub found: usize,
    /// `partial` answers.
    pub partial: usize,
    /// Every other answer.
    pub failed: usize,
    /// Median search time, milliseconds.
    pub p50_ms: f64,
    /// 95th percentile.
    pub p95_ms: f64,
    /// Slowest.
    pub max_ms: f64,
}

impl BatchSummary {
    /// Sums `results`.
    #[must_use]
    pub fn new(results: &[BatchResult]) -> Self {
        let mut times: Vec<f64> = results.iter().map(|r| r.plan_ms).collect();
        times.sort_by(f64::total_cmp);
        let at = |p: f64| {
            if times.is_empty() {
                0.0
            } else {
                times[((times.len() - 1) as f64 * p).round() as usize]
            }
        };
        let count = |s| results.iter().filter(|r| r.status == s).count();
        Self {
            queries: results.len(),
            found: count(Status::Found),
            partial: count(Status::Partial),
            failed: results.len() - count(Status::Found) - count(Status::Partial),
            p50_ms: at(0.5),
            p95_ms: at(0.95),
            max_ms: times.last().copied().unwrap_or(0.0),
        }
    }
}

/// A bad line of a batch query file.
#[derive(Debug, thiserror::Error)]
#[error("{path}:{line}: {message}", path = path.display())]
pub struct QueryError {
    /// The file.
    pub path: std::path::PathBuf,
    /// Line number, from 1.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Reads query lines `sx,sy,sz,gx,gy,gz` (more fields are ignored; `#`
/// lines and blank lines are skipped).
///
/// # Errors
/// [`QueryError`] naming the first bad line.
pub fn parse_queries(text: &str, path: &Path) -> Result<Vec<(DVec3, DVec3)>, QueryError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let error = |message: String| QueryError {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() < 6 {
            return Err(error(format!(
                "{} fields, a query needs sx,sy,sz,gx,gy,gz",
                fields.len()
            )));
        }
        let mut v = [0.0; 6];
        for (k, f) in fields[..6].iter().enumerate() {
            v[k] = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| error(format!("field {}: {f:?} is not a finite number", k + 1)))?;
        }
        out.push((DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5])));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_files_name_their_bad_lines() {
        let p = Path::new("q.csv");
        let q = parse_queries("# s, g\n0,0,0,1,1,1\n\n1,2,3,4,5,6,extra,7\n", p).unwrap();
        assert_eq!(q.len(), 2);
        assert_eq!(q[1].1, DVec3::new(4.0, 5.0, 6.0));
        let e = parse_queries("0,0,0,1,1,1\n0,0,0\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("q.csv:2: 3 fields"), "{e}");
        let e = parse_queries("0,0,0,1,NaN,1\n", p).unwrap_err().to_string();
        assert!(e.starts_with("q.csv:1: field 5"), "{e}");
    }

    #[test]
    fn batch_summary_counts_and_ranks() {
        let r = |status, ms| BatchResult {
            navmesh: None,
            status,
            length: None,
            plan_ms: ms,
        };
        let s = BatchSummary::new(&[
            r(Status::Found, 3.0),
            r(Status::Partial, 1.0),
            r(Status::GoalBlocked, 2.0),
        ]);
        assert_eq!((s.queries, s.found, s.partial, s.failed), (3, 1, 1, 1));
        assert_eq!((s.p50_ms, s.max_ms), (2.0, 3.0));
    }
}
