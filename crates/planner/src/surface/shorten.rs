//! Shortening a found surface path: greedy shortcuts within one face,
//! then waypoints on edges and contacts slide along them, and corners
//! towards the chord, as far as the moves stay free.

use glam::Vec3;

use super::{NONE, SurfaceModel};
use crate::collide::shortest_via_segment;

/// A waypoint being refined.
#[derive(Clone, Copy, Debug)]
pub(super) struct Way {
    pub(super) pos: Vec3,
    /// Graph node, or `NONE` for the start and goal.
    pub(super) node: u32,
    /// Face of the move into it (`NONE` for a step link; the start's face
    /// for the first).
    pub(super) face: u32,
}

impl<'s> SurfaceModel<'s> {
    /// The faces a waypoint lies on.
    pub(super) fn way_faces<'a>(&'a self, w: &'a Way) -> &'a [u32] {
        if w.node == NONE {
            std::slice::from_ref(&w.face)
        } else {
            self.faces_of(w.node)
        }
    }

    /// Shortens `ways` in place; returns the move tests run.
    pub(super) fn refine(&self, ways: &mut Vec<Way>) -> usize {
        let mut tests = 0;
        let length = |w: &[Way]| -> f64 {
            w.windows(2)
                .map(|p| f64::from(p[0].pos.distance(p[1].pos)))
                .sum()
        };
        let mut previous = length(ways);
        for _pass in 0..200 {
            tests += self.shortcut(ways);
            tests += self.slide(ways);
            let now = length(ways);
            if previous - now <= 1e-7 * previous.max(1e-9) {
                break;
            }
            previous = now;
        }
        tests
    }

    /// Greedy shortcuts: from each waypoint, the farthest later one on a
    /// common face that a free move reaches.
    pub(super) fn shortcut(&self, ways: &mut Vec<Way>) -> usize {
        let mut tests = 0;
        let mut out: Vec<Way> = Vec::with_capacity(ways.len());
        let mut i = 0;
        out.push(ways[0]);
        while i + 1 < ways.len() {
            let mut next = i + 1;
            let mut j = i + 2;
            while j < ways.len() {
                let common = self
                    .way_faces(&ways[i])
                    .iter()
                    .copied()
                    .find(|f| self.way_faces(&ways[j]).contains(f));
                let Some(f) = common else { break };
                tests += 1;
                if !self.move_ok(ways[i].pos, ways[j].pos, f, ways[i].node, ways[j].node) {
                    break;
                }
                next = j;
                j += 1;
            }
            let mut w = ways[next];
            if next > i + 1 {
                w.face = self
                    .way_faces(&ways[i])
                    .iter()
                    .copied()
                    .find(|f| self.way_faces(&ways[next]).contains(f))
                    .unwrap_or(w.face);
            }
            out.push(w);
            i = next;
        }
        *ways = out;
        tests
    }

    /// One pass of sliding: waypoints on edges and contacts move along
    /// them, waypoints inside one face towards the chord of their
    /// neighbours, as far as the moves stay free.
    pub(super) fn slide(&self, ways: &mut [Way]) -> usize {
        let mut tests = 0;
        for i in 1..ways.len().saturating_sub(1) {
            let (a, b) = (ways[i - 1], ways[i + 1]);
            let w = ways[i];
            let (fin, fout) = (w.face, b.face);
            if fin == NONE || fout == NONE || w.node == NONE {
                continue;
            }
            let s = self.seg[w.node as usize];
            let target = if s != NONE {
                // The shortest point of the segment for the two legs: the
                // sum of distances is convex along it.
                let [p, q] = self.segs[s as usize];
                p.lerp(q, shortest_via_segment(p, q, a.pos, b.pos))
            } else if fin == fout && self.faces_of(w.node).len() == 1 {
                // Inside one face: towards the chord.
                let d = b.pos - a.pos;
                let t = ((w.pos - a.pos).dot(d) / d.length_squared().max(1e-30)).clamp(0.0, 1.0);
                a.pos + d * t
            } else {
                continue;
            };
            if target.distance(w.pos) <= self.eps {
                continue;
            }
            let ok = |x: Vec3, tests: &mut usize| {
                *tests += 2;
                self.move_ok(a.pos, x, fin, a.node, w.node)
                    && self.move_ok(x, b.pos, fout, w.node, b.node)
            };
            let cost = |x: Vec3| a.pos.distance(x) + x.distance(b.pos);
            let before = cost(w.pos);
            if ok(target, &mut tests) {
                if cost(target) < before {
                    ways[i].pos = target;
                }
                continue;
            }
            // The farthest free point on the way there.
            let (mut lo, mut hi) = (0.0f32, 1.0f32);
            for _ in 0..10 {
                let m = 0.5 * (lo + hi);
                if ok(w.pos.lerp(target, m), &mut tests) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let x = w.pos.lerp(target, lo);
            if lo > 0.0 && cost(x) < before {
                ways[i].pos = x;
            }
        }
        tests
    }
}
