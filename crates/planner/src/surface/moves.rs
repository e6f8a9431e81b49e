//! Whether a move on the surface is free: a walker's lifted box swept
//! along it, a crawler's marker segments; and the cache of graph arcs'
//! answers, shared by every query.

use std::sync::atomic::Ordering;

use glam::Vec3;

use super::{MarkerSearch, NONE, SurfaceModel};
use crate::collide::segment_crosses;
use crate::navmesh::xz;

/// The least normal y of a face the Recast filters treat as a surface
/// (about 84 degrees from level): steeper ones are walls.
const UPWARD: f32 = 0.1;

/// How far from the foot point, as a share of the footprint's half width,
/// the Recast filters look for a ledge or an unwalkable face: Recast
/// erodes by the radius from the cells next to them, and a cell (half the
/// radius across, as the navigation mesh's) may hold the border anywhere
/// in it. (On dungeon's Detour rows 0.5 and 1 find the same rows; 0.5
/// keeps the lengths.)
const RECAST_REACH: f32 = 0.5;

/// [`SurfaceModel::move_cache`]: not tested yet.
pub(super) const MOVE_UNKNOWN: u8 = 0;
/// The move is free.
pub(super) const MOVE_FREE: u8 = 1;
/// The move is blocked.
pub(super) const MOVE_BLOCKED: u8 = 2;

impl SurfaceModel {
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
                && !(self.body.recast_filters && (self.near_unwalkable(p) || self.near_ledge(p)))
        }
    }

    /// Whether an upward face the walker may not stand on (too steep,
    /// forbidden) meets the box [`RECAST_REACH`] of the footprint's half
    /// width round the foot point `p`, from a step below it to the top of
    /// the body: Recast erodes the walkable area by the radius from such
    /// spans, where the lifted box alone passes over a steep slope's foot.
    fn near_unwalkable(&self, p: Vec3) -> bool {
        let step = self.body.max_step;
        let top = self.body.lift_centre + self.body.half.y;
        let reach = RECAST_REACH * self.body.foot;
        let lo = p - Vec3::new(reach, step, reach);
        let hi = p + Vec3::new(reach, top, reach);
        let (centre, half) = (
            0.5 * (lo + hi),
            (0.5 * (hi - lo) - self.eps).max(Vec3::ZERO),
        );
        let (c, h) = (centre.as_dvec3(), half.as_dvec3());
        self.bvh.any_in_box(lo, hi, |t| {
            // An upward face it may not stand on: a walkable span's top
            // in Recast, unwalkable. (Walls and risers are the box's, or
            // a step's.)
            !self.allowed[t as usize]
                && self.normal[t as usize].y > UPWARD
                && octree_core::predicates::triangle_box_overlap(
                    self.scene.triangle(t as usize).map(Vec3::as_dvec3),
                    c,
                    h,
                )
        })
    }

    /// Whether the ground drops by more than a step within [`RECAST_REACH`]
    /// of the footprint's half width of `p` (a walker's foot point), as
    /// Recast's ledge filter and erosion find: in one of 16 directions, at
    /// that distance, no face lies between a step above and a step below,
    /// and no triangle stands between (a wall is not a ledge).
    fn near_ledge(&self, p: Vec3) -> bool {
        let step = self.body.max_step + 4.0 * self.eps;
        let reach = RECAST_REACH * self.body.foot;
        let lift = Vec3::Y * (0.5 * step);
        (0..16).any(|i| {
            let a = i as f32 * std::f32::consts::TAU / 16.0;
            let q = p + Vec3::new(a.cos(), 0.0, a.sin()) * reach;
            !self.ground_near(q, step) && !self.crosses_any(p + lift, q + lift)
        })
    }

    /// Whether a face (not seen edge-on from above) lies over or under
    /// `q` within `window` of its height.
    fn ground_near(&self, q: Vec3, window: f32) -> bool {
        let (e, z) = (self.eps, xz(q));
        self.bvh.any_in_box(
            q - Vec3::new(e, window, e),
            q + Vec3::new(e, window, e),
            |t| {
                self.over_face(t, z, e)
                    && self
                        .height_on(t, z)
                        .is_some_and(|h| (h - q.y).abs() <= window)
            },
        )
    }

    /// Whether the segment `a..b` crosses any triangle.
    fn crosses_any(&self, a: Vec3, b: Vec3) -> bool {
        let (da, db, e) = (a.as_dvec3(), b.as_dvec3(), f64::from(self.eps));
        self.bvh
            .any_in_box(a.min(b) - self.eps, a.max(b) + self.eps, |t| {
                let tri = self.scene.triangle(t as usize).map(Vec3::as_dvec3);
                segment_crosses(da, db, tri, e, e)
            })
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
