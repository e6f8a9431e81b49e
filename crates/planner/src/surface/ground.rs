//! The walkable ground as a walk across shared edges: laying a segment on
//! the faces without searching the BVH, where the ground is simple.
//!
//! [`SurfaceModel::drape`](super::SurfaceModel::drape) finds the faces under
//! a segment from the BVH and picks, stretch by stretch, the highest within
//! a step. Where the segment runs over one sheet of ground (each face it
//! leaves joined to exactly one allowed face across that edge, at the same
//! height, and no allowed face above any of them within a step) that choice
//! is the face across each edge it crosses: [`Ground::walk`] follows those
//! edges instead, and says `None` wherever the ground is not that simple (a
//! step, a seam between objects, a vertex crossed, a face with another over
//! it), so the caller lays that segment the general way.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::{NONE, SurfaceMesh, SurfaceModel};
use crate::navmesh::xz;
use crate::outcome::Answer;

/// The walkable faces' single neighbours and the faces with ground above.
#[derive(Clone, Debug)]
pub(super) struct Ground {
    /// Per face and edge (corners `k`, `k + 1`): the one allowed face
    /// across, or [`NONE`] (a border, several faces, or a face not
    /// allowed).
    across: Vec<[u32; 3]>,
    /// Per face, the allowed faces over part of it (seen from above),
    /// above it by more than the tolerance somewhere and at most a step:
    /// the general drape may climb onto one where the segment runs under
    /// it (`covers[cover_start[t]..cover_start[t + 1]]`). (Faces in one
    /// plane within the tolerance, such as two objects' floors overlapping
    /// at a seam, are one ground.)
    cover_start: Vec<u32>,
    covers: Vec<u32>,
}

/// Whether triangles `p` and `q` (xz) share interior points: no edge
/// normal of either separates them by more than `-tol` (touching along an
/// edge or at a corner is not overlapping).
fn interiors_overlap(p: [Vec2; 3], q: [Vec2; 3], tol: f32) -> bool {
    for (tri, other) in [(p, q), (q, p)] {
        let s = (tri[1] - tri[0]).perp_dot(tri[2] - tri[0]).signum();
        for k in 0..3 {
            let (e0, e1) = (tri[k], tri[(k + 1) % 3]);
            let e = e1 - e0;
            let length = e.length();
            if length <= 0.0 {
                continue;
            }
            // `other` entirely on the outer side of this edge (or on it).
            if other
                .iter()
                .all(|&v| s * e.perp_dot(v - e0) <= tol * length)
            {
                return false;
            }
        }
    }
    true
}

/// Whether face `g`'s plane rises more than `eps` above face `f`'s at any
/// of `points` (xz): over the faces' common part the gap between the
/// planes, affine in xz, is at most its largest value at the two faces'
/// corners, so `false` there means `g` is nowhere above `f`.
fn rises_above<'p>(
    model: &SurfaceModel,
    g: u32,
    f: u32,
    points: impl Iterator<Item = &'p Vec3>,
    eps: f32,
) -> bool {
    points
        .map(|&p| xz(p))
        .any(|q| match (model.height_on(g, q), model.height_on(f, q)) {
            (Some(hg), Some(hf)) => hg - hf > eps,
            _ => true,
        })
}

impl Ground {
    /// The ground of `model`'s allowed faces (joined as in `mesh`), the
    /// covered test run in parallel.
    pub(super) fn new(model: &SurfaceModel, mesh: &SurfaceMesh) -> Self {
        let scene = &*model.scene;
        let n = scene.triangles().len();
        let allowed = &model.allowed;
        let across: Vec<[u32; 3]> = (0..n)
            .map(|t| {
                let mut row = [NONE; 3];
                if allowed[t] {
                    for (k, slot) in row.iter_mut().enumerate() {
                        let mut faces = mesh.across(t, k).iter().filter(|&&g| allowed[g as usize]);
                        if let (Some(&g), None) = (faces.next(), faces.next()) {
                            *slot = g;
                        }
                    }
                }
                row
            })
            .collect();
        let eps = model.eps;
        let step = model.body.max_step + 4.0 * eps;
        let over: Vec<Vec<u32>> = (0..n)
            .into_par_iter()
            .map(|t| {
                let mut found = Vec::new();
                if !allowed[t] {
                    return found;
                }
                let tri = scene.triangle(t);
                let lo = tri[0].min(tri[1]).min(tri[2]);
                let hi = tri[0].max(tri[1]).max(tri[2]);
                let flat = tri.map(xz);
                model.bvh.any_in_box(
                    Vec3::new(lo.x, lo.y - eps, lo.z),
                    Vec3::new(hi.x, hi.y + step, hi.z),
                    |g| {
                        if g as usize == t || !allowed[g as usize] {
                            return false;
                        }
                        let other = scene.triangle(g as usize);
                        if interiors_overlap(flat, other.map(xz), eps)
                            && rises_above(model, g, t as u32, tri.iter().chain(&other), eps)
                        {
                            found.push(g);
                        }
                        false
                    },
                );
                found.sort_unstable();
                found
            })
            .collect();
        let mut cover_start = Vec::with_capacity(n + 1);
        cover_start.push(0);
        let mut covers = Vec::new();
        for list in over {
            covers.extend(list);
            cover_start.push(covers.len() as u32);
        }
        Self {
            across,
            cover_start,
            covers,
        }
    }

    /// The allowed faces with ground over part of face `t` within a step.
    fn covers(&self, t: u32) -> &[u32] {
        &self.covers
            [self.cover_start[t as usize] as usize..self.cover_start[t as usize + 1] as usize]
    }

    /// Heap bytes held.
    pub(super) fn heap_bytes(&self) -> usize {
        self.across.len() * 12 + (self.cover_start.len() + self.covers.len()) * 4
    }

    /// Lays the xz segment `a..b` from `at` on face `face` (with `xz(at)`
    /// at `a`) by walking across shared edges, pushing a waypoint on the
    /// face left at each crossing and the end on the last face: that face
    /// and the end, or `None` (with `path` as it may have been left) where
    /// the ground is not one simple sheet under the segment.
    pub(super) fn walk(
        &self,
        model: &SurfaceModel,
        (a, b): (Vec2, Vec2),
        (mut face, mut at): (u32, Vec3),
        path: &mut Answer,
    ) -> Option<(u32, Vec3)> {
        let eps = model.eps;
        let d = b - a;
        let mut t = 0.0f32;
        let mut crossed = false;
        loop {
            let corners = model.scene.triangle(face as usize).map(xz);
            let s = (corners[1] - corners[0])
                .perp_dot(corners[2] - corners[0])
                .signum();
            // The nearest exit through an edge the segment runs out of,
            // and the next nearest.
            let mut exits = [(f32::INFINITY, 0usize); 2];
            for k in 0..3 {
                let (e0, e1) = (corners[k], corners[(k + 1) % 3]);
                let inward = Vec2::new(e0.y - e1.y, e1.x - e0.x) * s;
                let rate = d.dot(inward);
                if rate < 0.0 {
                    let te = -(a - e0).dot(inward) / rate;
                    if te < exits[0].0 {
                        exits = [(te, k), exits[0]];
                    } else if te < exits[1].0 {
                        exits[1] = (te, k);
                    }
                }
            }
            let [(te, k), (second, _)] = exits;
            if !te.is_finite() {
                return None;
            }
            let tol = eps / d.length().max(eps);
            // Under ground over this face (a ramp under stairs) the general
            // drape may climb: only where none lies over this stretch does
            // the walk go on.
            let stretch = (t, te.min(1.0));
            let climbs = self.covers(face).iter().any(|&g| {
                model
                    .span_over(g, a, b)
                    .is_some_and(|(lo, hi)| hi.min(stretch.1) - lo.max(stretch.0) > tol)
            });
            if climbs {
                return None;
            }
            if te >= 1.0 - tol {
                let end = Vec3::new(b.x, model.height_on(face, b)?, b.y);
                if end.distance(at) > eps {
                    push(path, end, face, false);
                    at = end;
                }
                return Some((face, at));
            }
            // Running out behind where it is (past a crossing: the
            // segment does not enter the face): not a simple crossing.
            let behind = if crossed { te <= t + tol } else { te < -tol };
            if behind {
                return None;
            }
            let q = a + d * te;
            let here = Vec3::new(q.x, model.height_on(face, q)?, q.y);
            // Through a corner (two edges at once) or onto a face not
            // joined by the edge (a seam between objects or pieces): the
            // face just past the crossing at the same height, if any.
            let mut next = self.across[face as usize][k];
            if next == NONE || second - te < tol {
                let ahead = a + d * (te + 2.0 * tol).min(1.0);
                next = model.face_at(ahead, here.y, 2.0 * eps, face, false)?.0;
            }
            if (model.height_on(next, q)? - here.y).abs() > eps {
                return None;
            }
            if here.distance(at) > eps {
                push(path, here, face, false);
                at = here;
            }
            face = next;
            t = te;
            crossed = true;
        }
    }
}

/// Appends waypoint `p` on face `f` (`link`: reached by a step link).
pub(super) fn push(path: &mut Answer, p: Vec3, f: u32, link: bool) {
    path.waypoints.push(p);
    path.faces.push(f);
    path.links.push(link);
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::interiors_overlap;

    #[test]
    fn triangles_overlap_only_through_their_interiors() {
        let v = |x: f32, y: f32| Vec2::new(x, y);
        let lower = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)];
        let upper = [v(0.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)];
        // Two halves of a square share an edge; a corner touch; apart.
        assert!(!interiors_overlap(lower, upper, 1e-6));
        assert!(!interiors_overlap(
            lower,
            [v(1.0, 1.0), v(2.0, 1.0), v(2.0, 2.0)],
            1e-6
        ));
        assert!(!interiors_overlap(
            lower,
            [v(3.0, 0.0), v(4.0, 0.0), v(4.0, 1.0)],
            1e-6
        ));
        // Shifted across the shared edge by more than the tolerance, or
        // the same triangle (either winding), they overlap.
        let shifted = upper.map(|p| p + v(0.01, -0.01));
        assert!(interiors_overlap(lower, shifted, 1e-6));
        assert!(!interiors_overlap(lower, shifted, 0.02));
        assert!(interiors_overlap(
            lower,
            [lower[2], lower[1], lower[0]],
            1e-6
        ));
    }
}
