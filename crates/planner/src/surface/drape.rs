//! Laying a walker's polyline found elsewhere (a navigation mesh's path)
//! onto the scene's faces, as the surface search's own answers lie: each
//! move on one face, a step link where the ground breaks.

use glam::{Vec2, Vec3};

use super::SurfaceModel;
use super::ground::push;
use crate::navmesh::xz;
use crate::outcome::{Answer, Status, polyline_length};

impl SurfaceModel {
    /// The height of face `t`'s plane at `q` (xz), `None` for a face seen
    /// edge-on from above.
    pub(super) fn height_on(&self, t: u32, q: Vec2) -> Option<f32> {
        let [a, b, c] = self.scene.triangle(t as usize);
        let n = (b - a).cross(c - a);
        (n.y.abs() > 1e-12).then(|| a.y - (n.x * (q.x - a.x) + n.z * (q.y - a.z)) / n.y)
    }

    /// Whether `q` (xz) lies in face `t` seen from above, within `tol`.
    pub(super) fn over_face(&self, t: u32, q: Vec2, tol: f32) -> bool {
        let [a, b, c] = self.scene.triangle(t as usize).map(xz);
        let area = (b - a).perp_dot(c - a);
        if area.abs() < 1e-12 {
            return false;
        }
        let s = area.signum();
        [(a, b), (b, c), (c, a)].iter().all(|&(p, r)| {
            let e = r - p;
            s * e.perp_dot(q - p) >= -tol * e.length()
        })
    }

    /// The allowed face under or over `q` (xz) within `window` of height
    /// `y`, but `skip`: the one nearest `y`, or with `highest` the highest
    /// (the ground a walker stands on where faces overlap, such as a floor
    /// running on under a low platform: it steps up onto the top); the
    /// face and the point on it.
    pub(super) fn face_at(
        &self,
        q: Vec2,
        y: f32,
        window: f32,
        skip: u32,
        highest: bool,
    ) -> Option<(u32, Vec3)> {
        let tol = self.eps;
        let lo = Vec3::new(q.x - tol, y - window, q.y - tol);
        let hi = Vec3::new(q.x + tol, y + window, q.y + tol);
        let mut best: Option<(f32, u32, Vec3)> = None;
        self.bvh.any_in_box(lo, hi, |t| {
            if t == skip || !self.allowed[t as usize] || !self.over_face(t, q, tol) {
                return false;
            }
            if let Some(h) = self.height_on(t, q) {
                let d = (h - y).abs();
                let rank = if highest { -h } else { d };
                if d <= window && best.is_none_or(|b| (rank, t) < (b.0, b.1)) {
                    best = Some((rank, t, Vec3::new(q.x, h, q.y)));
                }
            }
            false
        });
        best.map(|(_, t, p)| (t, p))
    }

    /// The part of the xz segment `a..b` over face `t` (seen from
    /// above), as fractions of the way: `None` when it only touches.
    pub(super) fn span_over(&self, t: u32, a: Vec2, b: Vec2) -> Option<(f32, f32)> {
        let [p, q, r] = self.scene.triangle(t as usize).map(xz);
        let s = (q - p).perp_dot(r - p).signum();
        let d = b - a;
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        for (e0, e1) in [(p, q), (q, r), (r, p)] {
            let e = e1 - e0;
            let inward = Vec2::new(-e.y, e.x) * s;
            let at = (a - e0).dot(inward);
            let rate = d.dot(inward);
            if rate.abs() < 1e-12 {
                if at < 0.0 {
                    return None;
                }
            } else {
                let t_edge = -at / rate;
                if rate > 0.0 {
                    lo = lo.max(t_edge);
                } else {
                    hi = hi.min(t_edge);
                }
            }
        }
        (hi - lo > 1e-6).then_some((lo, hi))
    }

    /// The allowed faces under the xz segment `a..b` (heights between
    /// `lo.y` and `hi.y`, with two steps and a metre of slack), each with
    /// its part of the way, and the fractions where any of them begins or
    /// ends (0 and 1 included), in order.
    fn spans_under(
        &self,
        a: Vec2,
        b: Vec2,
        lo: Vec3,
        hi: Vec3,
        step: f32,
    ) -> (Vec<(u32, f32, f32)>, Vec<f32>) {
        let margin = Vec3::new(self.eps, 2.0 * step + 1.0, self.eps);
        let (lo, hi) = (lo - margin, hi + margin);
        // The leaves of the BVH along the segment at every height of the
        // window (those of its box that could hold a face under it).
        let y = 0.5 * (lo.y + hi.y);
        let grow = Vec3::new(self.eps, 0.5 * (hi.y - lo.y), self.eps);
        let mut spans: Vec<(u32, f32, f32)> = Vec::new();
        self.bvh
            .along_segment(Vec3::new(a.x, y, a.y), Vec3::new(b.x, y, b.y), grow, |t| {
                if self.allowed[t as usize]
                    && let Some((t0, t1)) = self.span_over(t, a, b)
                {
                    spans.push((t, t0, t1));
                }
                true
            });
        spans.sort_unstable_by_key(|s| s.0);
        let mut cuts: Vec<f32> = spans.iter().flat_map(|s| [s.1, s.2]).collect();
        cuts.extend([0.0, 1.0]);
        cuts.retain(|c| (0.0..=1.0).contains(c));
        cuts.sort_by(f32::total_cmp);
        cuts.dedup_by(|x, y| (*x - *y).abs() < 1e-6);
        (spans, cuts)
    }

    /// Of `spans`, the highest face over the stretch `t0..t1` of `a..b`
    /// whose height at the stretch's start is within `step` of `y`: that
    /// height and the face.
    fn highest_over(
        &self,
        spans: &[(u32, f32, f32)],
        (a, b): (Vec2, Vec2),
        (t0, t1): (f32, f32),
        y: f32,
        step: f32,
    ) -> Option<(f32, u32)> {
        let mid = 0.5 * (t0 + t1);
        let q0 = a.lerp(b, t0);
        let mut pick: Option<(f32, u32)> = None;
        for &(t, s0, s1) in spans {
            if s0 > mid || s1 < mid {
                continue;
            }
            let Some(h0) = self.height_on(t, q0) else {
                continue;
            };
            if (h0 - y).abs() <= step && pick.is_none_or(|(h, f)| (-h0, t) < (-h, f)) {
                pick = Some((h0, t));
            }
        }
        pick
    }

    /// Where a link from `here` (at fraction `t0` of `a..b`) over ground
    /// the walker cannot stand on lands: just past the first of `cuts`
    /// (the fractions where faces begin or end, after `t0`) with ground
    /// within a step of `here`, within the body's reach of it. The
    /// fraction, the point and its face; `None` past the reach.
    fn bridge(
        &self,
        spans: &[(u32, f32, f32)],
        cuts: &[f32],
        (a, b): (Vec2, Vec2),
        t0: f32,
        here: Vec3,
    ) -> Option<(f32, Vec3, u32)> {
        let step = self.body.max_step + 4.0 * self.eps;
        let length = a.distance(b);
        let reach = (self.body.reach - 2.0 * self.eps) / length;
        let past = self.eps / length;
        cuts.iter()
            .map(|&c| (c + past).min(1.0))
            .take_while(|&t| t - t0 <= reach)
            .find_map(|t| {
                let (h, f) = self.highest_at(spans, (a, b), t, here.y, step)?;
                let q = a.lerp(b, t);
                Some((t, Vec3::new(q.x, h, q.y), f))
            })
    }

    /// Of `spans`, the highest face over the point at fraction `t` of
    /// `a..b` whose height there is within `step` of `y`: that height and
    /// the face.
    fn highest_at(
        &self,
        spans: &[(u32, f32, f32)],
        (a, b): (Vec2, Vec2),
        t: f32,
        y: f32,
        step: f32,
    ) -> Option<(f32, u32)> {
        let q = a.lerp(b, t);
        let mut pick: Option<(f32, u32)> = None;
        for &(f, s0, s1) in spans {
            if t < s0 || t > s1 {
                continue;
            }
            if let Some(h) = self.height_on(f, q)
                && (h - y).abs() <= step
                && pick.is_none_or(|(best, g)| (-h, f) < (-best, g))
            {
                pick = Some((h, f));
            }
        }
        pick
    }

    /// Lays the walker's polyline `points` (local frame; heights may be
    /// off the ground by up to a step, as a navigation mesh's are) onto
    /// allowed faces: the path goes straight in xz between the points, on
    /// the faces under it, with a waypoint wherever the face changes; where
    /// faces overlap it stays on the highest within a step of where it is
    /// (a floor running on under a low platform: it steps up onto the top),
    /// and where the ground breaks by up to `max_step` it steps (a link,
    /// landing as far on as the body's reach). `None` where the ground
    /// under the polyline is missing or breaks by more than a step. The
    /// answer's status is `found`; its body clearance is not tested
    /// ([`SurfaceModel::check_path`] does).
    ///
    /// After [`SurfaceModel::prepare_drape`], a segment over one simple
    /// sheet of ground is laid by walking across its shared edges (the
    /// same answer, without searching the BVH).
    #[must_use]
    pub fn drape(&self, points: &[Vec3]) -> Option<Answer> {
        self.drape_with(points, true)
    }

    /// [`SurfaceModel::drape`], with `walk` false laying every segment
    /// through the BVH (the oracle of the edge walk's answers).
    #[doc(hidden)]
    #[must_use]
    pub fn drape_with(&self, points: &[Vec3], walk: bool) -> Option<Answer> {
        if self.body.crawl {
            return None;
        }
        let step = self.body.max_step + 4.0 * self.eps;
        let first = *points.first()?;
        let (mut face, mut at) =
            self.face_at(xz(first), first.y, step.max(0.5), u32::MAX, false)?;
        let mut path = Answer::new(Status::Found);
        push(&mut path, at, face, false);
        let ground = self.ground.as_ref().filter(|_| walk);
        for w in points.windows(2) {
            let (a, b) = (xz(w[0]), xz(w[1]));
            if a.distance(b) <= self.eps {
                continue;
            }
            let mark = path.waypoints.len();
            if let Some(end) = ground.and_then(|g| g.walk(self, (a, b), (face, at), &mut path)) {
                (face, at) = end;
                continue;
            }
            path.waypoints.truncate(mark);
            path.faces.truncate(mark);
            path.links.truncate(mark);
            let lo = w[0].min(w[1]).min(at);
            let hi = w[0].max(w[1]).max(at);
            (face, at) = self.lay_segment(&mut path, (a, b), (lo, hi), (face, at))?;
        }
        path.length = Some(polyline_length(&path.waypoints));
        Some(path)
    }

    /// Lays the xz segment `a..b` (heights within `lo.y..hi.y`) from `at`
    /// on `face` through the faces the BVH finds under it, pushing its
    /// waypoints onto `path`: the face and point it ends on, `None` where
    /// the ground breaks by more than a step.
    fn lay_segment(
        &self,
        path: &mut Answer,
        (a, b): (Vec2, Vec2),
        (lo, hi): (Vec3, Vec3),
        (mut face, mut at): (u32, Vec3),
    ) -> Option<(u32, Vec3)> {
        let step = self.body.max_step + 4.0 * self.eps;
        let length = a.distance(b);
        let (spans, cuts) = self.spans_under(a, b, lo, hi, step);
        // How far along the segment the path is (a step may land past
        // the stretch it starts on).
        let mut done = 0.0f32;
        // The spans over each stretch's middle, swept along the segment
        // (the middles only move on): `live` holds those begun and not yet
        // ended, `by_start` the others in the order they begin.
        let mut by_start: Vec<u32> = (0..spans.len() as u32).collect();
        by_start.sort_unstable_by(|&i, &j| spans[i as usize].1.total_cmp(&spans[j as usize].1));
        let mut begun = 0;
        let mut live: Vec<(u32, f32, f32)> = Vec::new();
        for k in 0..cuts.len().saturating_sub(1) {
            if cuts[k + 1] <= done + 1e-6 {
                continue;
            }
            let (t0, t1) = (cuts[k].max(done), cuts[k + 1]);
            let mid = 0.5 * (t0 + t1);
            while let Some(&i) = by_start.get(begun)
                && spans[i as usize].1 <= mid
            {
                live.push(spans[i as usize]);
                begun += 1;
            }
            live.retain(|s| s.2 >= mid);
            let q0 = a.lerp(b, t0);
            // From the height where the path is when the stretch starts
            // (it may have climbed since the last waypoint).
            let y0 = self.height_on(face, q0).unwrap_or(at.y);
            let Some((h0, next)) = self.highest_over(&live, (a, b), (t0, t1), y0, step) else {
                // No ground to go on over the stretch (a bump too steep to
                // stand on, as on rubble, which Recast's voxels smooth
                // over): a link over it, to the first ground past it
                // within reach and a step.
                let here = Vec3::new(q0.x, self.height_on(face, q0)?, q0.y);
                let (t, point, f) = self.bridge(&spans, &cuts[k + 1..], (a, b), t0, here)?;
                if here.distance(at) > self.eps {
                    push(path, here, face, false);
                }
                push(path, point, f, true);
                (at, face, done) = (point, f, t);
                continue;
            };
            if next == face {
                continue;
            }
            let here = Vec3::new(q0.x, self.height_on(face, q0)?, q0.y);
            if here.distance(at) > self.eps {
                push(path, here, face, false);
                at = here;
            }
            face = next;
            if Vec3::new(q0.x, h0, q0.y).distance(at) <= self.eps {
                continue;
            }
            // A step: it lands as far on as a link reaches (the ground
            // there within a step), so stairs are climbed along their
            // slope; else just across the edge.
            let reach = (self.body.reach - 2.0 * self.eps) / length;
            let mut landing = (t0, Vec3::new(q0.x, h0, q0.y), next);
            for ahead in [reach, 0.75 * reach, 0.5 * reach, 0.25 * reach] {
                let t = (t0 + ahead).min(1.0);
                if let Some((h, f)) = self.highest_at(&spans, (a, b), t, at.y, step) {
                    let q = a.lerp(b, t);
                    landing = (t, Vec3::new(q.x, h, q.y), f);
                    break;
                }
            }
            let (t, point, f) = landing;
            push(path, point, f, true);
            at = point;
            face = f;
            done = t;
        }
        let end = Vec3::new(b.x, self.height_on(face, b)?, b.y);
        if end.distance(at) > self.eps {
            push(path, end, face, false);
            at = end;
        }
        Some((face, at))
    }
}

impl SurfaceModel {
    /// [`SurfaceModel::drape`] and [`SurfaceModel::check_path`] together:
    /// where the laid path's body meets a triangle, the polyline's inner
    /// corners at the ends of the leg it met it on move `push` metres out
    /// of their bend (away from what the path bends round), and the path
    /// is laid again, up to `rounds` times. Where the body still meets a
    /// triangle, the same rounds again from `points`, a corner moving off
    /// a wall met (a triangle within about 25 degrees of upright) along
    /// the wall's normal, as far as the box's footprint reaches along it
    /// past the corner's distance from the wall's plane and at least
    /// `push` metres (on a wall slanting across the box's axes a corner
    /// moved out of its bend may move towards it). The first laid path
    /// that passes the check, with the milliseconds its check took; `None`
    /// when none does (or the ground breaks).
    #[must_use]
    pub fn lay_checked(&self, points: &[Vec3], push: f32, rounds: usize) -> Option<(Answer, f64)> {
        match self.lay_pushed(points, push, rounds, false) {
            Ok(found) => Some(found),
            Err(true) => self.lay_pushed(points, push, rounds, true).ok(),
            Err(false) => None,
        }
    }

    /// [`SurfaceModel::lay_checked`]'s rounds, corners moving off walls
    /// with `off_walls`: the passing path, else whether the path failed
    /// because its body met a triangle (after the last round, or where no
    /// corner could move) rather than because the ground broke or the
    /// check failed otherwise.
    fn lay_pushed(
        &self,
        points: &[Vec3],
        push: f32,
        rounds: usize,
        off_walls: bool,
    ) -> Result<(Answer, f64), bool> {
        let mut points = points.to_vec();
        for _ in 0..=rounds {
            let laid = self.drape(&points).ok_or(false)?;
            let clock = std::time::Instant::now();
            let checked = self.check_path(&laid);
            let check_ms = clock.elapsed().as_secs_f64() * 1e3;
            let (segment, triangle) = match checked {
                Ok(()) => return Ok((laid, check_ms)),
                Err(super::PathFault::Collision { segment, triangle }) => (segment, triangle),
                Err(_) => return Err(false),
            };
            let w = &laid.waypoints;
            let m = xz(0.5 * (w[segment] + w[segment + 1]));
            let distance = |j: usize| {
                let (a, b) = (xz(points[j]), xz(points[j + 1]));
                let d = b - a;
                let t = if d.length_squared() > 0.0 {
                    ((m - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (a + d * t).distance(m)
            };
            let leg = (0..points.len() - 1)
                .min_by(|&i, &j| distance(i).total_cmp(&distance(j)))
                .ok_or(false)?;
            let moved = if off_walls {
                self.off_wall(&mut points, leg, triangle, push)
            } else {
                out_of_bends(&mut points, leg, push)
            };
            if !moved {
                return Err(true);
            }
        }
        Err(true)
    }

    /// Moves the inner corners at the ends of leg `leg` of `points` off
    /// triangle `triangle` when it is a wall (within about 25 degrees of
    /// upright): along its normal, away from it, as far as the box's
    /// footprint reaches along the normal past the corner's distance from
    /// the wall's plane, and at least `push`. Whether a corner moved.
    fn off_wall(&self, points: &mut [Vec3], leg: usize, triangle: u32, push: f32) -> bool {
        let [t0, t1, t2] = self.scene.triangle(triangle as usize);
        let normal = (t1 - t0).cross(t2 - t0);
        let across = xz(normal);
        if across.length() <= 0.9 * normal.length() {
            return false;
        }
        let n = across.normalize();
        let reach = self.body.half.x * n.x.abs() + self.body.half.z * n.y.abs();
        let mut moved = false;
        for i in [leg, leg + 1] {
            if i == 0 || i + 1 >= points.len() {
                continue;
            }
            let p = xz(points[i]);
            let side = (p - xz(t0)).dot(n);
            let away = if side < 0.0 { -n } else { n };
            let q = p + away * (reach - side.abs() + self.eps).max(push);
            points[i].x = q.x;
            points[i].z = q.y;
            moved = true;
        }
        moved
    }
}

/// Moves the inner corners at the ends of leg `leg` of `points` `push`
/// metres out of their bends (away from what the path bends round).
/// Whether a corner moved.
fn out_of_bends(points: &mut [Vec3], leg: usize, push: f32) -> bool {
    let mut moved = false;
    for i in [leg, leg + 1] {
        if i == 0 || i + 1 >= points.len() {
            continue;
        }
        let (a, p, b) = (xz(points[i - 1]), xz(points[i]), xz(points[i + 1]));
        let inward =
            ((a - p).normalize_or_zero() + (b - p).normalize_or_zero()).normalize_or_zero();
        if inward != Vec2::ZERO {
            let q = p - inward * push;
            points[i].x = q.x;
            points[i].z = q.y;
            moved = true;
        }
    }
    moved
}
