//! Queries over a walker's navigation mesh: locating a point on a polygon,
//! A* over the polygons, and the funnel through their shared edges.

use std::time::Instant;

use glam::{Vec2, Vec3};

use super::{NONE, WalkMesh, xz};
use crate::outcome::{Answer, Reason, Status, polyline_length};
use crate::search::{Space, Step};

/// Polygons bucketed by the square cells of a grid over the xz plane that
/// their bounds overlap.
#[derive(Clone, Debug, Default)]
pub(super) struct Buckets {
    origin: Vec2,
    cell: f32,
    size: [u32; 2],
    /// Cell `c`'s polygons are `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Buckets {
    /// Buckets of `bounds` (xz boxes, one per polygon) in cells of about
    /// `cell` metres (coarser when the grid would exceed a million cells).
    pub(super) fn new(bounds: &[[Vec2; 2]], cell: f32) -> Self {
        let Some(lo) = bounds.iter().map(|b| b[0]).reduce(Vec2::min) else {
            return Self::default();
        };
        let hi = bounds.iter().map(|b| b[1]).fold(lo, Vec2::max);
        let extent = (hi - lo).max(Vec2::splat(1e-3));
        let mut cell = cell.max(1e-3);
        while (extent.x / cell).ceil() * (extent.y / cell).ceil() > 1e6 {
            cell *= 2.0;
        }
        let size = [
            (extent.x / cell).ceil().max(1.0) as u32,
            (extent.y / cell).ceil().max(1.0) as u32,
        ];
        let mut out = Self {
            origin: lo,
            cell,
            size,
            start: Vec::new(),
            items: Vec::new(),
        };
        let mut pairs = Vec::new();
        for (p, b) in bounds.iter().enumerate() {
            let (a, c) = (out.cell_of(b[0]), out.cell_of(b[1]));
            for y in a[1]..=c[1] {
                for x in a[0]..=c[0] {
                    pairs.push((y * size[0] + x, p as u32));
                }
            }
        }
        pairs.sort_unstable();
        let cells = (size[0] * size[1]) as usize;
        out.start = vec![0; cells + 1];
        for &(c, _) in &pairs {
            out.start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            out.start[c + 1] += out.start[c];
        }
        out.items = pairs.into_iter().map(|(_, p)| p).collect();
        out
    }

    /// The cell holding `q`, clamped into the grid.
    fn cell_of(&self, q: Vec2) -> [u32; 2] {
        let f = (q - self.origin) / self.cell;
        [0, 1].map(|i| (f[i].max(0.0) as u32).min(self.size[i].saturating_sub(1)))
    }

    /// The polygons of the cells within `reach` of `q` (with repeats).
    fn near(&self, q: Vec2, reach: f32) -> impl Iterator<Item = u32> + '_ {
        let (a, c) = if self.start.is_empty() {
            ([1, 1], [0, 0])
        } else {
            (self.cell_of(q - reach), self.cell_of(q + reach))
        };
        (a[1]..=c[1]).flat_map(move |y| {
            (a[0]..=c[0]).flat_map(move |x| {
                let cell = (y * self.size[0] + x) as usize;
                self.items[self.start[cell] as usize..self.start[cell + 1] as usize]
                    .iter()
                    .copied()
            })
        })
    }

    pub(super) fn heap_bytes(&self) -> usize {
        (self.start.len() + self.items.len()) * size_of::<u32>()
    }
}

/// Where a point lies on the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located {
    /// The polygon.
    pub polygon: u32,
    /// The point on it (on its detail mesh).
    pub point: Vec3,
    /// How far the point was moved to get there.
    pub distance: f32,
}

/// The point of segment `a..b` nearest `q`.
fn nearest_on_segment(q: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((q - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + d * t
}

impl WalkMesh {
    /// Whether `q` lies in polygon `p` (xz; on its border counts).
    fn contains_xz(&self, p: usize, q: Vec2) -> bool {
        let ring = self.ring(p);
        let n = ring.len();
        (0..n).all(|k| {
            let a = xz(self.vertices[ring[k] as usize]);
            let b = xz(self.vertices[ring[(k + 1) % n] as usize]);
            (b - a).perp_dot(q - a) >= -1e-5 * (b - a).length().max(1.0)
        })
    }

    /// The nearest point of polygon `p` to `q` in xz (`q` itself inside).
    fn nearest_xz(&self, p: usize, q: Vec2) -> Vec2 {
        if self.contains_xz(p, q) {
            return q;
        }
        let ring = self.ring(p);
        let n = ring.len();
        (0..n)
            .map(|k| {
                let a = xz(self.vertices[ring[k] as usize]);
                let b = xz(self.vertices[ring[(k + 1) % n] as usize]);
                nearest_on_segment(q, a, b)
            })
            .min_by(|x, y| x.distance_squared(q).total_cmp(&y.distance_squared(q)))
            .unwrap_or(q)
    }

    /// The ground's height at `q` on polygon `p`: its detail triangle
    /// holding `q`, or the nearest one's plane.
    #[must_use]
    pub fn height_at(&self, p: usize, q: Vec2) -> f32 {
        let mut best = (f32::INFINITY, f32::NAN);
        for t in self.detail_triangles(p) {
            let [a, b, c] = t.map(xz);
            let area = (b - a).perp_dot(c - a);
            if area.abs() < 1e-12 {
                continue;
            }
            let u = (b - q).perp_dot(c - q) / area;
            let v = (c - q).perp_dot(a - q) / area;
            let w = 1.0 - u - v;
            let outside = (-u).max(-v).max(-w).max(0.0);
            let h = u * t[0].y + v * t[1].y + w * t[2].y;
            if outside < best.0 {
                best = (outside, h);
            }
        }
        if best.1.is_nan() {
            // No detail triangles: the polygon's mean corner height.
            let ring = self.ring(p);
            ring.iter()
                .map(|&v| self.vertices[v as usize].y)
                .sum::<f32>()
                / ring.len() as f32
        } else {
            best.1
        }
    }

    /// The polygon under `point`, or the nearest within `snap` metres
    /// (across, and up or down with the walker's height as slack, as
    /// Detour's query box): `None` when none is that close.
    #[must_use]
    pub fn locate(&self, point: Vec3, snap: f32) -> Option<Located> {
        let q = xz(point);
        let reach = snap.max(0.0);
        let up = self.params.height.max(reach);
        let mut best: Option<(f32, Located)> = None;
        for p in self.grid.near(q, reach) {
            let b = self.bounds[p as usize];
            if q.x < b[0].x - reach
                || q.y < b[0].y - reach
                || q.x > b[1].x + reach
                || q.y > b[1].y + reach
            {
                continue;
            }
            let on = self.nearest_xz(p as usize, q);
            let across = on.distance(q);
            // Its rank is at least `across` when it is not under the
            // point: no better than the best so far when that is less.
            if across > reach || best.is_some_and(|(r, _)| across > r) {
                continue;
            }
            let h = self.height_at(p as usize, on);
            let dy = (h - point.y).abs();
            if dy > up {
                continue;
            }
            let at = Vec3::new(on.x, h, on.y);
            let distance = at.distance(point);
            // As Detour ranks them: a polygon under or over the point
            // counts as at the point within a step up or down (the detail
            // heights are off the ground by up to a cell or two), so a
            // neighbour across a border never wins over it.
            let rank = if across == 0.0 {
                (dy - self.params.climb).max(0.0)
            } else {
                distance
            };
            if best.is_none_or(|(r, b)| (rank, p) < (r, b.polygon)) {
                best = Some((
                    rank,
                    Located {
                        polygon: p,
                        point: at,
                        distance,
                    },
                ));
            }
        }
        best.map(|(_, located)| located)
    }

    /// The shared edge from polygon `p` across its slot `k`: its two
    /// corners, the first the one the polygon's ring lists first.
    pub(super) fn edge(&self, p: usize, k: usize) -> (Vec3, Vec3) {
        let [a, b] = self.edges[self.start[p] as usize + k];
        (a, b)
    }

    /// The slot of polygon `p` whose edge leads to `q`.
    pub(super) fn slot_to(&self, p: usize, q: u32) -> Option<usize> {
        self.links[self.start[p] as usize..self.start[p + 1] as usize]
            .iter()
            .position(|&x| x == q)
    }

    /// A path from `start` to `goal` (local frame), each end moved onto
    /// the mesh within `snap` metres: A* over the polygons, then the
    /// funnel. No collision tests: the mesh is where the walker fits.
    #[must_use]
    pub fn find_path(&self, start: Vec3, goal: Vec3, snap: f32, node_budget: usize) -> Answer {
        let clock = Instant::now();
        let mut path = Answer::new(Status::Unreachable);
        let finish = |mut path: Answer| {
            path.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
            path
        };
        if !(start.is_finite() && goal.is_finite()) {
            path.status = if start.is_finite() {
                Status::GoalBlocked
            } else {
                Status::StartBlocked
            };
            path.reason = Some(Reason::OffSurface);
            return finish(path);
        }
        let (s, g) = match (self.locate(start, snap), self.locate(goal, snap)) {
            (Some(s), Some(g)) => (s, g),
            (s, _) => {
                path.status = if s.is_none() {
                    Status::StartBlocked
                } else {
                    Status::GoalBlocked
                };
                path.reason = Some(Reason::OffSurface);
                return finish(path);
            }
        };
        path.start_snap = s.distance;
        path.goal_snap = g.distance;
        if self.island[s.polygon as usize] != self.island[g.polygon as usize] {
            // What the search would find after exhausting the start's
            // island.
            return finish(path);
        }
        let mut space = Polygons {
            mesh: self,
            goal: g.point,
            goal_polygon: g.polygon,
        };
        let (outcome, chain) = self.scratch.search(
            &mut space,
            self.polygon_count(),
            (s.polygon, s.point),
            node_budget,
        );
        path.expanded = outcome.expanded;
        path.status = outcome.status;
        let chain: Option<Vec<u32>> = chain.map(|c| c.into_iter().map(|(p, _)| p).collect());
        let Some(chain) = chain else {
            return finish(path);
        };
        let points = self.funnel(&chain, s.point, g.point);
        path.length = Some(polyline_length(&points));
        path.waypoints = points;
        finish(path)
    }

    /// The portals (left and right corners, as seen walking from one
    /// polygon into the next) of the polygon chain `chain`.
    fn portals(&self, chain: &[u32]) -> Vec<(Vec3, Vec3)> {
        chain
            .windows(2)
            .filter_map(|w| {
                let k = self.slot_to(w[0] as usize, w[1])?;
                let (a, b) = self.edge(w[0] as usize, k);
                // The ring runs with the polygon on its left (positive
                // area): leaving across edge a -> b, `b` is on the left.
                Some((b, a))
            })
            .collect()
    }

    /// The shortest path from `start` to `goal` through the shared edges
    /// of `chain` (the simple stupid funnel in xz; heights from the
    /// corners and the ends).
    fn funnel(&self, chain: &[u32], start: Vec3, goal: Vec3) -> Vec<Vec3> {
        let mut portals = vec![(start, start)];
        portals.extend(self.portals(chain));
        portals.push((goal, goal));
        // Positive when c is to the left of a -> b.
        let cross = |a: Vec3, b: Vec3, c: Vec3| (xz(b) - xz(a)).perp_dot(xz(c) - xz(a));
        let mut out = vec![start];
        let (mut apex, mut left, mut right) = (start, start, start);
        let (mut left_i, mut right_i) = (0, 0);
        let mut i = 1;
        while i < portals.len() {
            let (l, r) = portals[i];
            // The right side moves in when `r` is not right of it.
            if cross(apex, right, r) >= 0.0 {
                if apex == right || cross(apex, left, r) < 0.0 {
                    right = r;
                    right_i = i;
                } else {
                    // Past the left side: its corner is a waypoint.
                    apex = left;
                    out.push(apex);
                    (right, right_i) = (apex, left_i);
                    i = left_i + 1;
                    continue;
                }
            }
            if cross(apex, left, l) <= 0.0 {
                if apex == left || cross(apex, right, l) > 0.0 {
                    left = l;
                    left_i = i;
                } else {
                    apex = right;
                    out.push(apex);
                    (left, left_i) = (apex, right_i);
                    i = right_i + 1;
                    continue;
                }
            }
            i += 1;
        }
        if out.last() != Some(&goal) {
            out.push(goal);
        }
        out.dedup();
        out
    }
}

/// The polygons as a space of the search core: a polygon is reached at
/// the point of the shared edge nearest the line from where its parent
/// was reached to the goal, and a move costs the straight distance.
struct Polygons<'m> {
    mesh: &'m WalkMesh,
    goal: Vec3,
    goal_polygon: u32,
}

impl Space for Polygons<'_> {
    type Node = u32;
    type Label = Vec3;
    type Cost = f64;

    fn heuristic(&self, _: u32, at: &Vec3) -> f64 {
        at.as_dvec3().distance(self.goal.as_dvec3())
    }

    fn is_goal(&self, p: u32) -> bool {
        p == self.goal_polygon
    }

    fn successors(
        &mut self,
        p: u32,
        at: &Vec3,
        mut skip: impl FnMut(u32) -> bool,
        out: &mut Vec<Step<u32, Vec3, f64>>,
    ) {
        out.clear();
        let m = self.mesh;
        let slots = m.start[p as usize] as usize..m.start[p as usize + 1] as usize;
        for (&q, &[a, b]) in m.links[slots.clone()].iter().zip(&m.edges[slots]) {
            if q == NONE || skip(q) {
                continue;
            }
            let point = crossing(*at, self.goal, a, b);
            out.push(Step {
                to: q,
                label: point,
                cost: at.as_dvec3().distance(point.as_dvec3()),
            });
        }
    }
}

/// The point of edge `a..b` where the xz line from `from` to `to` crosses
/// it, or the edge's corner nearest that line.
fn crossing(from: Vec3, to: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let (p, d) = (xz(from), xz(to) - xz(from));
    let (e0, e) = (xz(a), xz(b) - xz(a));
    let denom = d.perp_dot(e);
    let t = if denom.abs() > 1e-12 {
        ((e0 - p).perp_dot(d) / denom).clamp(0.0, 1.0)
    } else {
        // Parallel: the corner nearer the line's start.
        let near_a = e0.distance_squared(p) <= xz(b).distance_squared(p);
        if near_a { 0.0 } else { 1.0 }
    };
    a.lerp(b, t)
}
