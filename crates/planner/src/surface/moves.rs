//! Whether a move on the surface is free: a walker's lifted box swept
//! along it, a crawler's marker segments; and the cache of graph arcs'
//! answers, shared by every query.

use std::sync::atomic::Ordering;

use glam::Vec3;

use super::{MarkerSearch, NONE, SurfaceModel};
use crate::collide::segment_crosses;

/// [`SurfaceModel::move_cache`]: not tested yet.
pub(super) const MOVE_UNKNOWN: u8 = 0;
/// The move is free.
pub(super) const MOVE_FREE: u8 = 1;
/// The move is blocked.
pub(super) const MOVE_BLOCKED: u8 = 2;

impl SurfaceModel<'_> {
    /// Whether a crawler's marker segment `a..b` crosses a triangle.
    pub(super) fn crosses(&self, a: Vec3, b: Vec3) -> bool {
        let (da, db) = (a.as_dvec3(), b.as_dvec3());
        let e = f64::from(self.eps);
        self.segment_any(a, b, |t| {
            segment_crosses(
                da,
                db,
                self.scene.triangle(t as usize).map(Vec3::as_dvec3),
                e,
                e,
            )
        })
    }

    /// Whether `test` holds for a triangle near segment `a..b`: one whose
    /// BVH box meets the segment's box, or (the paper's way) one of a gray
    /// leaf the segment passes through. Stops at the first.
    pub(super) fn segment_any(&self, a: Vec3, b: Vec3, mut test: impl FnMut(u32) -> bool) -> bool {
        if self.markers == MarkerSearch::Bvh {
            return self
                .bvh
                .any_in_box(a.min(b) - self.eps, a.max(b) + self.eps, test);
        }
        let mut found = false;
        self.tree.walk_segment(a, b, |c| {
            if let Some(g) = c.leaf.gray
                && self.tree.payload(g).iter().any(|&t| test(t))
            {
                found = true;
                return false;
            }
            true
        });
        found
    }

    /// Whether a crawler's column at `p` on a face of normal `n` (from
    /// just behind the surface to its head) crosses a triangle other than
    /// those of the surface it stands on (coplanar, facing the same way):
    /// then the spot is inside something or covered by a face pressed
    /// against it (a box's bottom on the ground).
    pub(super) fn column_blocked(&self, p: Vec3, n: Vec3) -> bool {
        let behind = 2.0 * self.body.heights[0];
        let (a, b) = (p - n * behind, p + n * self.body.heights[2]);
        let (da, db) = (a.as_dvec3(), b.as_dvec3());
        let e = f64::from(self.eps);
        self.segment_any(a, b, |t| {
            let t = t as usize;
            let tri = self.scene.triangle(t);
            if self.normal[t].dot(n) > 0.99 && self.normal[t].dot(p - tri[0]).abs() <= behind {
                return false;
            }
            segment_crosses(da, db, tri.map(Vec3::as_dvec3), e, e)
        })
    }

    /// Columns along a crawler's move on a face of normal `n`: near both
    /// ends and in the middle. The ends themselves are not tested: a move
    /// to the rim of a face pressed against the surface (a box's foot) is
    /// free, one that goes on under it is not.
    pub(super) fn columns_free(&self, p: Vec3, q: Vec3, n: Vec3) -> bool {
        let len = p.distance(q);
        let t = if len > 0.0 {
            (4.0 * self.body.heights[0] / len).min(0.5)
        } else {
            0.5
        };
        [t, 0.5, 1.0 - t]
            .iter()
            .all(|&t| !self.column_blocked(p.lerp(q, t), n))
    }

    /// Whether the body fits standing at `p` on face `f`.
    pub(super) fn fits(&self, p: Vec3, f: u32) -> bool {
        if self.body.crawl {
            !self.column_blocked(p, self.normal[f as usize])
        } else {
            let c = p + Vec3::Y * self.body.lift_centre;
            !self.bvh.sweep_hits(c, c, self.body.half)
        }
    }

    /// Whether the move from `p` (node `pn`) to `q` (node `qn`) on face
    /// `face` (`NONE`: a link) is free.
    pub(super) fn move_ok(&self, p: Vec3, q: Vec3, face: u32, pn: u32, qn: u32) -> bool {
        if face != NONE {
            for (x, y, n) in [(p, q, pn), (q, p, qn)] {
                if n == NONE || self.contact[n as usize] == NONE {
                    continue;
                }
                let [a, b] = self.contact_faces[self.contact[n as usize] as usize];
                let partner = if a == face {
                    b
                } else if b == face {
                    a
                } else {
                    continue;
                };
                if (y - x).dot(self.normal[partner as usize]) < -self.eps {
                    return false;
                }
            }
        }
        if self.body.crawl {
            if face == NONE {
                return true;
            }
            let n = self.normal[face as usize];
            self.body
                .heights
                .iter()
                .all(|&h| !self.crosses(p + n * h, q + n * h))
                && self.columns_free(p, q, n)
        } else {
            let up = Vec3::Y * self.body.lift_centre;
            !self.bvh.sweep_hits(p + up, q + up, self.body.half)
        }
    }

    /// Whether the move from `from` to `to` on `face` is free: from the
    /// cache for graph arcs, else tested (and cached).
    pub(super) fn arc_ok(
        &self,
        from: u32,
        to: u32,
        face: u32,
        test: impl FnOnce() -> bool,
    ) -> bool {
        let n = self.pos.len() as u32;
        let arc = (from < n && to < n)
            .then(|| {
                let row = self.arcs.start[from as usize] as usize
                    ..self.arcs.start[from as usize + 1] as usize;
                row.into_iter()
                    .find(|&k| self.arcs.items[k] == to && self.arc_face[k] == face)
            })
            .flatten();
        let Some(k) = arc else {
            return test();
        };
        match self.move_cache[k].load(Ordering::Relaxed) {
            MOVE_FREE => true,
            MOVE_BLOCKED => false,
            _ => {
                let ok = test();
                let state = if ok { MOVE_FREE } else { MOVE_BLOCKED };
                self.move_cache[k].store(state, Ordering::Relaxed);
                ok
            }
        }
    }
}
