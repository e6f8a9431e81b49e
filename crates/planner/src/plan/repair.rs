//! Paths after a scene edit: whether an earlier answer still holds on
//! this planner's scene (the same independent checks as a new answer's),
//! and a new plan from where the character is when it does not (Detour's
//! path corridor does this for moving agents).

use glam::{DVec3, Vec3};

use super::{PlanError, PlanOptions, PlanOutput, Planner};
use crate::surface::PathFault;

/// Why an earlier path does not hold on a planner's scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PathInvalid {
    /// A flyer's box swept along segment `segment` meets a triangle.
    #[error("segment {segment} meets triangle {triangle}")]
    Collision {
        /// Segment index.
        segment: usize,
        /// Triangle index (of this planner's scene).
        triangle: u32,
    },
    /// A walker's or crawler's waypoint lies on no face it may use (the
    /// ground under it was removed or moved).
    #[error("waypoint {0} lies on no face the character may use")]
    NoSurface(usize),
    /// A walker's or crawler's path fails the surface check.
    #[error("{0}")]
    Surface(PathFault),
}

/// What [`Planner::repair`] did.
#[derive(Clone, Debug, PartialEq)]
pub enum Repair {
    /// The rest of the path still holds.
    Valid,
    /// It did not (why), and this is the new plan from the character's
    /// position to the path's goal.
    Replanned(PathInvalid, Box<PlanOutput>),
}

impl Planner {
    /// Whether `path` (an answer of any planner for this character, such
    /// as one planned before the scene was edited) holds on this
    /// planner's scene: a flyer's box swept along it meets no triangle; a
    /// walker's or crawler's waypoints lie on faces it may use and the
    /// path passes [`SurfaceModel::check_path`](crate::surface::SurfaceModel::check_path)
    /// on them. A path with no waypoints holds.
    ///
    /// # Errors
    /// [`PathInvalid`]: the first place where it does not hold.
    pub fn recheck(&self, path: &PlanOutput) -> Result<(), PathInvalid> {
        let points: Vec<DVec3> = path.waypoints.iter().map(|&p| DVec3::from(p)).collect();
        self.recheck_points(&points)
    }

    /// [`Planner::recheck`] on world-frame points.
    fn recheck_points(&self, points: &[DVec3]) -> Result<(), PathInvalid> {
        if points.is_empty() {
            return Ok(());
        }
        let local: Vec<Vec3> = points.iter().map(|&p| self.scene.to_local(p)).collect();
        match &self.model {
            super::Model::Flight(_, bvh) => {
                let half = self.character.half_extents();
                match bvh.first_collision(&local, half) {
                    Some((segment, triangle)) => Err(PathInvalid::Collision { segment, triangle }),
                    None => Ok(()),
                }
            }
            super::Model::Surface(model) => {
                let answer = model
                    .answer_on_faces(&local)
                    .map_err(PathInvalid::NoSurface)?;
                model.check_path(&answer).map_err(PathInvalid::Surface)
            }
        }
    }

    /// For a character at `at` (scene frame) on `path`: the rest of the
    /// path (from `at`, then the waypoints after the segment nearest it)
    /// checked as [`Planner::recheck`] checks; when it does not hold, a
    /// new plan from `at` to the path's goal.
    ///
    /// # Errors
    /// As [`Planner::plan`] for the new plan.
    pub fn repair(
        &self,
        path: &PlanOutput,
        at: impl Into<DVec3>,
        options: &PlanOptions,
    ) -> Result<Repair, PlanError> {
        let at = at.into();
        let points: Vec<DVec3> = path.waypoints.iter().map(|&p| DVec3::from(p)).collect();
        // The segment nearest `at`: the rest of the path starts there.
        let nearest = (0..points.len().saturating_sub(1)).min_by(|&i, &j| {
            let d = |k: usize| distance_to_segment(at, points[k], points[k + 1]);
            d(i).total_cmp(&d(j))
        });
        let rest: Vec<DVec3> = match nearest {
            Some(k) => std::iter::once(at)
                .chain(points[k + 1..].iter().copied())
                .collect(),
            None => points,
        };
        match self.recheck_points(&rest) {
            Ok(()) => Ok(Repair::Valid),
            Err(why) => {
                let plan = self.plan(at, DVec3::from(path.goal), options)?;
                Ok(Repair::Replanned(why, Box::new(plan)))
            }
        }
    }
}

/// How far `p` lies from segment `a..b`.
fn distance_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t).distance(p)
}
