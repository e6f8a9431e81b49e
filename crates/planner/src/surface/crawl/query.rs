//! A crawler's query on its mesh: the ends put on the surface as the
//! graph does, A* over the cells (a cell is entered at the point of its
//! portal on the shortest way from where its parent was entered to the
//! goal), then the funnel through the portals unfolded into the plane of
//! the first cell (each face turned about the portal into the previous
//! one), and the path folded back onto the faces; all of it from both
//! ends, the shorter path kept.

use std::time::Instant;

use glam::{DMat3, DVec2, DVec3, Vec3};

use super::CrawlMesh;
use crate::outcome::{Answer, Status, polyline_length};
use crate::search::{Space, Step};
use crate::surface::{SurfaceModel, SurfaceOptions};

/// The point of segment `a..b` on the shortest way from `p` to `q`
/// through it (the segment's line unfolded between them).
pub(super) fn through(p: Vec3, q: Vec3, [a, b]: [Vec3; 2]) -> Vec3 {
    let (p, q, a, b) = (p.as_dvec3(), q.as_dvec3(), a.as_dvec3(), b.as_dvec3());
    let d = b - a;
    let len = d.length();
    if len <= 0.0 {
        return a.as_vec3();
    }
    let e = d / len;
    let (tp, tq) = ((p - a).dot(e), (q - a).dot(e));
    let (rp, rq) = ((p - a - e * tp).length(), (q - a - e * tq).length());
    let t = if rp + rq > 0.0 {
        tp + (tq - tp) * rp / (rp + rq)
    } else {
        tp
    };
    (a + e * t.clamp(0.0, len)).as_vec3()
}

/// Whether `p` lies in triangle `tri` seen along normal `n`, within
/// `tol` metres of it.
fn contains(tri: [Vec3; 3], n: Vec3, p: Vec3, tol: f32) -> bool {
    (0..3).all(|k| {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        let out = (b - a).cross(n).normalize_or_zero();
        (p - a).dot(out) <= tol
    })
}

/// A rigid map of the unfolded faces into the first cell's plane:
/// `(u . x + offset.x, v . x + offset.y)`.
#[derive(Clone, Copy)]
struct Unfold {
    u: DVec3,
    v: DVec3,
    offset: DVec2,
}

impl Unfold {
    fn apply(&self, x: Vec3) -> DVec2 {
        let x = x.as_dvec3();
        DVec2::new(self.u.dot(x), self.v.dot(x)) + self.offset
    }

    /// This map after turning the plane of normal `n_next` about the
    /// portal `a..b` into the plane of normal `n_prev`, the cell beyond
    /// (centroid `c_next`) landing opposite the one before (`c_prev`).
    fn turn(
        &self,
        [a, b]: [Vec3; 2],
        (n_prev, c_prev): (Vec3, Vec3),
        (n_next, c_next): (Vec3, Vec3),
    ) -> Self {
        let (a, b) = (a.as_dvec3(), b.as_dvec3());
        let e = (b - a).normalize_or_zero();
        let inward = |n: Vec3, c: Vec3| {
            let w = e.cross(n.as_dvec3()).normalize_or_zero();
            if w.dot(c.as_dvec3() - a) < 0.0 { -w } else { w }
        };
        let (w_prev, w_next) = (inward(n_prev, c_prev), inward(n_next, c_next));
        if e == DVec3::ZERO || w_prev == DVec3::ZERO || w_next == DVec3::ZERO {
            return *self;
        }
        let to = DMat3::from_cols(e, -w_prev, e.cross(-w_prev));
        let from = DMat3::from_cols(e, w_next, e.cross(w_next));
        let r = to * from.transpose();
        // x -> a + r (x - a), then this map.
        let shift = a - r * a;
        Self {
            u: r.transpose() * self.u,
            v: r.transpose() * self.v,
            offset: self.offset + DVec2::new(self.u.dot(shift), self.v.dot(shift)),
        }
    }
}

impl CrawlMesh {
    /// The cell of face `f` holding `p` (a point on it), or the nearest
    /// of its cells within `tol`.
    fn cell_at(&self, f: u32, n: Vec3, p: Vec3, tol: f32) -> Option<u32> {
        let cells = self.cells_of(f);
        cells
            .clone()
            .find(|&c| contains(self.corners[c as usize], n, p, 0.0))
            .or_else(|| {
                cells
                    .clone()
                    .find(|&c| contains(self.corners[c as usize], n, p, tol))
            })
    }

    fn centroid(&self, c: u32) -> Vec3 {
        let [a, b, d] = self.corners[c as usize];
        (a + b + d) / 3.0
    }
}

/// The cells as a space of the search core.
struct Cells<'m> {
    mesh: &'m CrawlMesh,
    goal: Vec3,
    goal_cell: u32,
}

impl Space for Cells<'_> {
    type Node = u32;
    type Label = Vec3;
    type Cost = f64;

    fn heuristic(&self, _: u32, at: &Vec3) -> f64 {
        at.as_dvec3().distance(self.goal.as_dvec3())
    }

    fn is_goal(&self, c: u32) -> bool {
        c == self.goal_cell
    }

    fn successors(
        &mut self,
        c: u32,
        at: &Vec3,
        mut skip: impl FnMut(u32) -> bool,
        out: &mut Vec<Step<u32, Vec3, f64>>,
    ) {
        out.clear();
        for (d, seg) in self.mesh.portals(c) {
            if skip(d) {
                continue;
            }
            let point = through(*at, self.goal, seg);
            out.push(Step {
                to: d,
                label: point,
                cost: at.as_dvec3().distance(point.as_dvec3()),
            });
        }
    }
}

impl SurfaceModel {
    /// A crawler's path on `mesh` from `start` to `goal` (local frame),
    /// each end put on the surface as [`SurfaceModel::plan`] does; `None`
    /// when the mesh cannot answer (an end off its cells, ends in
    /// different components, the budget spent), for the graph to answer.
    #[must_use]
    pub fn plan_on_crawl_mesh(
        &self,
        mesh: &CrawlMesh,
        start: Vec3,
        goal: Vec3,
        options: &SurfaceOptions,
    ) -> Option<Answer> {
        let clock = Instant::now();
        let snap = options
            .snap
            .unwrap_or(self.body.heights[2].max(2.0 * self.body.foot))
            .max(0.0);
        let (s, sf, sd) = self.attach(start, snap).ok()?;
        let (g, gf, gd) = self.attach(goal, snap).ok()?;
        let tol = 4.0 * self.eps;
        let sc = mesh.cell_at(sf, self.normal[sf as usize], s, tol)?;
        let gc = mesh.cell_at(gf, self.normal[gf as usize], g, tol)?;
        if mesh.component[sc as usize] != mesh.component[gc as usize] {
            return None;
        }
        // A* keeps the crossing point each cell closed with, so now and
        // then a longer corridor wins; searched from both ends, the
        // shorter path is far less often one of those (on undulating's
        // geodesic pairs the 95th percentile goes 1.034 -> 1.022).
        let (mut waypoints, mut faces, mut expanded) =
            self.search_and_funnel(mesh, (s, sc), (g, gc), options)?;
        if let Some((w2, f2, e2)) = self.search_and_funnel(mesh, (g, gc), (s, sc), options) {
            expanded += e2;
            if polyline_length(&w2) < polyline_length(&waypoints) {
                let n = w2.len();
                waypoints = w2.into_iter().rev().collect();
                faces = std::iter::once(f2[n - 1])
                    .chain((1..n).map(|i| f2[n - i]))
                    .collect();
            }
        }
        let mut out = Answer::new(Status::Found);
        out.length = Some(polyline_length(&waypoints));
        out.links = vec![false; waypoints.len()];
        out.waypoints = waypoints;
        out.faces = faces;
        out.start_snap = sd;
        out.goal_snap = gd;
        out.expanded = expanded;
        out.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
        Some(out)
    }

    /// A* over `mesh`'s cells from `s` (in cell `sc`) to `g` (in `gc`),
    /// then the funnel: the waypoints, their faces and the cells expanded.
    fn search_and_funnel(
        &self,
        mesh: &CrawlMesh,
        (s, sc): (Vec3, u32),
        (g, gc): (Vec3, u32),
        options: &SurfaceOptions,
    ) -> Option<(Vec<Vec3>, Vec<u32>, usize)> {
        let mut space = Cells {
            mesh,
            goal: g,
            goal_cell: gc,
        };
        let (outcome, chain) =
            mesh.scratch
                .search(&mut space, mesh.corners.len(), (sc, s), options.node_budget);
        let (waypoints, faces) = self.unfolded_funnel(mesh, &chain?, s, g);
        Some((waypoints, faces, outcome.expanded))
    }

    /// The shortest path from `s` to `g` through the portals of the cell
    /// chain `chain` (each cell with the point it was entered at), with
    /// the face of each waypoint's move.
    fn unfolded_funnel(
        &self,
        mesh: &CrawlMesh,
        chain: &[(u32, Vec3)],
        s: Vec3,
        g: Vec3,
    ) -> (Vec<Vec3>, Vec<u32>) {
        let cell_face = |c: u32| mesh.face[c as usize];
        let normal = |c: u32| self.normal[cell_face(c) as usize];
        // The portals: the one of each step holding its entry point.
        let mut segs: Vec<[Vec3; 2]> = Vec::with_capacity(chain.len());
        for w in chain.windows(2) {
            let (c, (d, at)) = (w[0].0, w[1]);
            let seg = mesh
                .portals(c)
                .filter(|&(x, _)| x == d)
                .map(|(_, seg)| seg)
                .min_by(|x, y| {
                    let dist = |s: &[Vec3; 2]| through(at, at, *s).distance(at);
                    dist(x).total_cmp(&dist(y))
                })
                .unwrap_or([at, at]);
            segs.push(seg);
        }
        // Unfold: portal i (between chain[i] and chain[i + 1]) in 2D,
        // left and right as seen walking on, with its ends in 3D.
        let n0 = normal(chain[0].0).as_dvec3();
        let u = n0.any_orthonormal_vector();
        let mut map = Unfold {
            u,
            v: n0.cross(u),
            offset: DVec2::ZERO,
        };
        let mut flat: Vec<([DVec2; 2], [Vec3; 2])> = Vec::with_capacity(segs.len() + 2);
        flat.push(([map.apply(s); 2], [s; 2]));
        for (i, &seg) in segs.iter().enumerate() {
            let (c, d) = (chain[i].0, chain[i + 1].0);
            let (a2, b2) = (map.apply(seg[0]), map.apply(seg[1]));
            let next = if cell_face(c) == cell_face(d) {
                map
            } else {
                map.turn(
                    seg,
                    (normal(c), mesh.centroid(c)),
                    (normal(d), mesh.centroid(d)),
                )
            };
            let beyond = next.apply(mesh.centroid(d));
            flat.push(if (b2 - a2).perp_dot(beyond - a2) > 0.0 {
                ([a2, b2], seg)
            } else {
                ([b2, a2], [seg[1], seg[0]])
            });
            map = next;
        }
        flat.push(([map.apply(g); 2], [g; 2]));
        let apices = funnel(&flat);
        // Fold back: the apices, and between them where the straight line
        // crosses a portal onto another face.
        let mut points = vec![s];
        let mut faces = vec![cell_face(chain[0].0)];
        for w in apices.windows(2) {
            let ((i, p, _), (j, q, _)) = (w[0], w[1]);
            for m in i + 1..j {
                // Portal m of `flat` is segs[m - 1]: between chain[m - 1]
                // and chain[m].
                let (before, after) = (cell_face(chain[m - 1].0), cell_face(chain[m].0));
                if before == after {
                    continue;
                }
                let ([l2, r2], [l3, r3]) = flat[m];
                let t = crossing_param(p, q, l2, r2);
                points.push(l3.lerp(r3, t as f32));
                faces.push(before);
            }
            // Apex j is a corner of portal j, reached on the cell before.
            points.push(flat[j].1[usize::from(w[1].2)]);
            faces.push(cell_face(chain[j - 1].0));
        }
        // Repeated points (an apex at a crossing) go; the move into the
        // first keeps its face.
        let mut keep_points: Vec<Vec3> = Vec::with_capacity(points.len());
        let mut keep_faces = Vec::with_capacity(points.len());
        for (p, f) in points.into_iter().zip(faces) {
            if keep_points.last() == Some(&p) {
                continue;
            }
            keep_points.push(p);
            keep_faces.push(f);
        }
        (keep_points, keep_faces)
    }
}

/// Where the line `p -> q` crosses segment `l -> r`, as a parameter along
/// it (clamped).
fn crossing_param(p: DVec2, q: DVec2, l: DVec2, r: DVec2) -> f64 {
    let d = q - p;
    let e = r - l;
    let denom = d.perp_dot(e);
    if denom.abs() <= 1e-12 * d.length() * e.length() {
        // Parallel, or no line: the segment's point nearest `p`.
        return if e.length_squared() > 0.0 {
            ((p - l).dot(e) / e.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
    }
    ((l - p).perp_dot(d) / denom).clamp(0.0, 1.0)
}

/// The simple stupid funnel over `portals` (left and right in the plane;
/// the first and last the two ends): the apices as `(portal, point,
/// side)`, side 0 the left corner and 1 the right, from the start to
/// the goal.
fn funnel(portals: &[([DVec2; 2], [Vec3; 2])]) -> Vec<(usize, DVec2, u8)> {
    let start = portals[0].0[0];
    let mut out = vec![(0, start, 0)];
    let (mut apex, mut left, mut right) = (start, start, start);
    let (mut left_i, mut right_i) = (0, 0);
    let cross = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
    let mut i = 1;
    while i < portals.len() {
        let [l, r] = portals[i].0;
        if cross(apex, right, r) >= 0.0 {
            if apex == right || cross(apex, left, r) < 0.0 {
                (right, right_i) = (r, i);
            } else {
                apex = left;
                out.push((left_i, apex, 0));
                (right, right_i) = (apex, left_i);
                i = left_i + 1;
                continue;
            }
        }
        if cross(apex, left, l) <= 0.0 {
            if apex == left || cross(apex, right, l) > 0.0 {
                (left, left_i) = (l, i);
            } else {
                apex = right;
                out.push((right_i, apex, 1));
                (left, left_i) = (apex, right_i);
                i = right_i + 1;
                continue;
            }
        }
        i += 1;
    }
    let last = portals.len() - 1;
    if out.last().map(|o| o.0) != Some(last) {
        out.push((last, portals[last].0[0], 0));
    }
    out
}
