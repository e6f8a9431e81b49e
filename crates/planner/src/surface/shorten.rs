//! Shortening a found surface path: greedy shortcuts within one face,
//! then waypoints on edges and contacts slide along them, and corners
//! towards the chord, as far as the moves stay free.

use glam::Vec3;

use super::{NONE, SurfaceModel};
use crate::collide::shortest_via_segment;
use crate::outcome::Answer;
use crate::smooth;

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

impl SurfaceModel {
    /// The faces a waypoint lies on.
    pub(super) fn way_faces<'a>(&'a self, w: &'a Way) -> &'a [u32] {
        if w.node == NONE {
            std::slice::from_ref(&w.face)
        } else {
            self.faces_of(w.node)
        }
    }

    /// Shortens `ways` and writes them into `out`: waypoints, faces,
    /// links, length, and the move tests the shortening ran.
    pub(super) fn shorten_into(&self, mut ways: Vec<Way>, out: &mut Answer) {
        out.tests += self.refine(&mut ways);
        let length: f64 = ways
            .windows(2)
            .map(|w| f64::from(w[0].pos.distance(w[1].pos)))
            .sum();
        out.length = Some(length);
        // A waypoint reached by a link lies on its node's face.
        out.faces = ways
            .iter()
            .map(|w| {
                if w.face == NONE && w.node != NONE {
                    self.faces_of(w.node)[0]
                } else {
                    w.face
                }
            })
            .collect();
        out.links = ways
            .iter()
            .enumerate()
            .map(|(i, w)| i > 0 && w.face == NONE)
            .collect();
        out.waypoints = ways.iter().map(|w| w.pos).collect();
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

    /// The first face waypoints `a` and `b` both lie on.
    fn common_face(&self, a: &Way, b: &Way) -> Option<u32> {
        self.way_faces(a)
            .iter()
            .copied()
            .find(|f| self.way_faces(b).contains(f))
    }

    /// Greedy shortcuts in order: from each waypoint, later ones while a
    /// free move on a common face reaches each.
    pub(super) fn shortcut(&self, ways: &mut Vec<Way>) -> usize {
        let mut tests = 0;
        let kept = smooth::shortcut_in_order(ways.len(), |i, j| {
            self.common_face(&ways[i], &ways[j]).is_some_and(|f| {
                tests += 1;
                self.move_ok(ways[i].pos, ways[j].pos, f, ways[i].node, ways[j].node)
            })
        });
        let mut out: Vec<Way> = Vec::with_capacity(kept.len());
        out.push(ways[0]);
        for k in kept.windows(2) {
            let (i, next) = (k[0], k[1]);
            let mut w = ways[next];
            if next > i + 1 {
                w.face = self.common_face(&ways[i], &ways[next]).unwrap_or(w.face);
            }
            out.push(w);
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
            // (Multiples of 2^-10: exact in f32.)
            let lo = smooth::bisect(10, |m| ok(w.pos.lerp(target, m as f32), &mut tests)) as f32;
            let x = w.pos.lerp(target, lo);
            if lo > 0.0 && cost(x) < before {
                ways[i].pos = x;
            }
        }
        tests
    }
}
