//! The independent check of a walker's or crawler's path.

use glam::Vec3;

use super::SurfaceModel;
use crate::collide::{closest_on_triangle, segment_crosses};
use crate::outcome::Answer;

/// Why a walker's or crawler's path fails [`SurfaceModel::check_path`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PathFault {
    /// A waypoint's face is one the character may not use.
    #[error("waypoint {waypoint} is on face {face}, which the character may not use")]
    NotAllowed {
        /// Waypoint index.
        waypoint: usize,
        /// Triangle index.
        face: u32,
    },
    /// A waypoint (or a segment's start) is not on the face it names.
    #[error("waypoint {waypoint} is off its face {face}")]
    OffFace {
        /// Waypoint index.
        waypoint: usize,
        /// Triangle index.
        face: u32,
    },
    /// A link between faces is longer than the step or reach allows.
    #[error("segment {segment} is a link longer than the step or reach")]
    LinkTooLong {
        /// Segment index.
        segment: usize,
    },
    /// The body swept along a segment meets a triangle.
    #[error("segment {segment} meets triangle {triangle}")]
    Collision {
        /// Segment index.
        segment: usize,
        /// Triangle index.
        triangle: u32,
    },
}

impl SurfaceModel {
    /// Checks a planned path without the search's structures: every
    /// waypoint on an allowed face (within 1e-4 of the scene's size); each
    /// move between two points of one face, or a link within the step (or
    /// gap) reach; a walker's lifted box swept along the path meets no
    /// triangle (the same test as [`TriangleBvh::first_collision`](crate::collide::TriangleBvh::first_collision)); a
    /// crawler's feet, just above each face, cross no triangle.
    ///
    /// # Errors
    /// The first failure, as a [`PathFault`] naming the waypoint or
    /// segment and the face or triangle.
    pub fn check_path(&self, path: &Answer) -> Result<(), PathFault> {
        let scene = &*self.scene;
        let tol = 1e-4 * f64::from(scene.bounds().diagonal());
        let on = |p: Vec3, f: u32| {
            let tri = scene.triangle(f as usize).map(Vec3::as_dvec3);
            closest_on_triangle(p.as_dvec3(), tri).distance(p.as_dvec3()) <= tol
        };
        let w = &path.waypoints;
        for (i, (&p, &f)) in w.iter().zip(&path.faces).enumerate() {
            if !self.allowed[f as usize] {
                return Err(PathFault::NotAllowed {
                    waypoint: i,
                    face: f,
                });
            }
            if !on(p, f) {
                return Err(PathFault::OffFace {
                    waypoint: i,
                    face: f,
                });
            }
        }
        for i in 1..w.len() {
            let (a, b, f) = (w[i - 1], w[i], path.faces[i]);
            if path.links.get(i).copied().unwrap_or(false) {
                let d = b - a;
                let reach = f64::from(self.body.reach) + tol;
                let ok = if self.body.crawl {
                    f64::from(d.length()) <= reach
                } else {
                    f64::from(d.y.abs()) <= f64::from(self.body.max_step) + tol
                        && f64::from(d.x.hypot(d.z)) <= reach
                };
                if !ok {
                    return Err(PathFault::LinkTooLong { segment: i - 1 });
                }
                continue;
            }
            if !on(a, f) {
                return Err(PathFault::OffFace {
                    waypoint: i - 1,
                    face: f,
                });
            }
            if self.body.crawl
                && let Some(triangle) = self.feet_cross(a, b, f)
            {
                return Err(PathFault::Collision {
                    segment: i - 1,
                    triangle,
                });
            }
        }
        if !self.body.crawl {
            let up = Vec3::Y * self.body.lift_centre;
            let lifted: Vec<Vec3> = w.iter().map(|&p| p + up).collect();
            if let Some((segment, triangle)) = self.bvh.first_collision(&lifted, self.body.half) {
                return Err(PathFault::Collision { segment, triangle });
            }
        }
        Ok(())
    }

    /// A path known only by its points (a [`PlanOutput`](crate::PlanOutput)'s
    /// waypoints, local frame) as [`SurfaceModel::check_path`] takes it:
    /// each move on an allowed face that holds both its ends (within the
    /// check's tolerance), else a link into a face that holds its end;
    /// the start on a face that holds it. `Err(i)` when waypoint `i` lies
    /// on no allowed face (the ground under it went; `0` for no points).
    /// What it does not settle (a link's length, the body's sweep) the
    /// check then tests.
    ///
    /// # Errors
    /// The first waypoint on no allowed face.
    pub fn answer_on_faces(&self, waypoints: &[Vec3]) -> Result<Answer, usize> {
        let tol = 1e-4 * f64::from(self.scene.bounds().diagonal());
        let pad = Vec3::splat(tol as f32);
        let faces_at = |p: Vec3| {
            let mut faces = Vec::new();
            self.bvh.any_in_box(p - pad, p + pad, |t| {
                let tri = self.scene.triangle(t as usize).map(Vec3::as_dvec3);
                if self.allowed[t as usize]
                    && closest_on_triangle(p.as_dvec3(), tri).distance(p.as_dvec3()) <= tol
                {
                    faces.push(t);
                }
                false
            });
            faces.sort_unstable();
            faces
        };
        let first = *waypoints.first().ok_or(0usize)?;
        let mut before = faces_at(first);
        let mut answer = Answer::new(crate::outcome::Status::Found);
        answer.faces.push(*before.first().ok_or(0usize)?);
        answer.links.push(false);
        for (i, &p) in waypoints.iter().enumerate().skip(1) {
            let here = faces_at(p);
            let shared = here.iter().find(|f| before.binary_search(f).is_ok());
            let (face, link) = match shared {
                Some(&f) => (f, false),
                None => (*here.first().ok_or(i)?, true),
            };
            answer.faces.push(face);
            answer.links.push(link);
            before = here;
        }
        answer.waypoints = waypoints.to_vec();
        answer.length = Some(crate::outcome::polyline_length(waypoints));
        Ok(answer)
    }

    /// The first triangle a crawler's feet, just above face `f`, cross
    /// on the move from `a` to `b`.
    fn feet_cross(&self, a: Vec3, b: Vec3, f: u32) -> Option<u32> {
        let n = self.normal[f as usize] * self.body.heights[0];
        let (pa, pb) = ((a + n).as_dvec3(), (b + n).as_dvec3());
        let e = f64::from(self.eps);
        let mut hit = None;
        self.bvh.any_in_box(
            (a + n).min(b + n) - self.eps,
            (a + n).max(b + n) + self.eps,
            |t| {
                let tri = self.scene.triangle(t as usize).map(Vec3::as_dvec3);
                let crosses = segment_crosses(pa, pb, tri, e, e);
                if crosses {
                    hit = Some(t);
                }
                crosses
            },
        );
        hit
    }
}
