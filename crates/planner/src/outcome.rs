//! What a query answers, for every role: the [`Answer`] (the path and the
//! search's figures), its [`Status`] and, for a blocked start or goal, the
//! [`Reason`] (DESIGN section 6). Status and reason serialise to the
//! snake-case names the JSON output and the text reports use.

use glam::Vec3;

/// What a flight or surface query answers (local frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    /// What happened.
    pub status: Status,
    /// Why the start or goal is blocked, for those statuses.
    pub reason: Option<Reason>,
    /// The path's points from the (snapped) start: a flyer's centre, or a
    /// point on the surface; empty when there is no path.
    pub waypoints: Vec<Vec3>,
    /// Walkers and crawlers: the face each waypoint lies on (the face of
    /// the move into it; the start's own face for the first). Empty for
    /// flyers.
    pub faces: Vec<u32>,
    /// Walkers and crawlers: whether each waypoint was reached by a step
    /// or gap link (not a move on a face). Empty for flyers.
    pub links: Vec<bool>,
    /// Length of the path in metres, `None` when there is no path.
    pub length: Option<f64>,
    /// How far the start was moved into free space or onto the surface.
    pub start_snap: f32,
    /// How far the goal was moved.
    pub goal_snap: f32,
    /// Nodes expanded.
    pub expanded: usize,
    /// Line-of-sight tests (flyers) or move tests (walkers, crawlers).
    pub tests: usize,
    /// Planning time in milliseconds.
    pub plan_ms: f64,
}

/// The length of the polyline through `points`, summed in `f64`.
#[must_use]
pub fn polyline_length(points: &[Vec3]) -> f64 {
    points
        .windows(2)
        .map(|w| w[0].as_dvec3().distance(w[1].as_dvec3()))
        .sum()
}

impl Answer {
    /// No path yet, with `status`.
    #[must_use]
    pub fn new(status: Status) -> Self {
        Self {
            status,
            reason: None,
            waypoints: Vec::new(),
            faces: Vec::new(),
            links: Vec::new(),
            length: None,
            start_snap: 0.0,
            goal_snap: 0.0,
            expanded: 0,
            tests: 0,
            plan_ms: 0.0,
        }
    }
}

/// The answer's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "snake_case")
)]
pub enum Status {
    /// A path to the goal.
    Found,
    /// The goal is unreachable; the path ends at the reached point nearest it.
    Partial,
    /// The start is not in free space (see the reason).
    StartBlocked,
    /// The goal is not in free space (see the reason).
    GoalBlocked,
    /// No path, and partial paths were not asked for.
    Unreachable,
    /// The node budget ran out.
    BudgetExhausted,
}

impl Status {
    /// The status's name in JSON.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Found => "found",
            Self::Partial => "partial",
            Self::StartBlocked => "start_blocked",
            Self::GoalBlocked => "goal_blocked",
            Self::Unreachable => "unreachable",
            Self::BudgetExhausted => "budget_exhausted",
        }
    }

    /// Whether the answer carries a path (`found` or `partial`).
    #[must_use]
    pub fn has_path(self) -> bool {
        matches!(self, Self::Found | Self::Partial)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a start or goal is blocked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "snake_case")
)]
pub enum Reason {
    /// Outside the scene's root cube.
    OutsideScene,
    /// Inside geometry (for the character's size), beyond the snap distance.
    InsideGeometry,
    /// No surface the character may stand on within the snap distance
    /// (walkers and crawlers).
    OffSurface,
    /// The nearest surface belongs to a forbidden object.
    Forbidden,
    /// In free space sealed from the other end (a closed pocket, such as
    /// the inside of a closed mesh), with no free space connected to the
    /// other end within the snap distance.
    Sealed,
}

impl Reason {
    /// The reason's name in JSON.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::OutsideScene => "outside_scene",
            Self::InsideGeometry => "inside_geometry",
            Self::OffSurface => "off_surface",
            Self::Forbidden => "forbidden",
            Self::Sealed => "sealed",
        }
    }
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(all(test, feature = "serde"))]
mod tests {
    use super::*;

    #[test]
    fn names_match_their_json() {
        for s in [
            Status::Found,
            Status::Partial,
            Status::StartBlocked,
            Status::GoalBlocked,
            Status::Unreachable,
            Status::BudgetExhausted,
        ] {
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(json, format!("\"{}\"", s.as_str()));
            assert_eq!(s.to_string(), s.as_str());
        }
        for r in [
            Reason::OutsideScene,
            Reason::InsideGeometry,
            Reason::OffSurface,
            Reason::Forbidden,
            Reason::Sealed,
        ] {
            let json = serde_json::to_string(&r).unwrap();
            assert_eq!(json, format!("\"{}\"", r.as_str()));
        }
    }
}
