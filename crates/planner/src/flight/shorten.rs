//! Straightening a flight path: greedy shortcuts, then each waypoint
//! slides and moves along the axes while the path gets shorter and every
//! leg stays in sight.

use glam::{DVec3, Vec3};

use super::FlightModel;
use crate::smooth;

impl FlightModel {
    /// Shortens a path found some other way (a grid path, say) as the
    /// search's own are: shortcuts in order, the waypoints tightened, then
    /// the farthest shortcuts. Every leg of `points` must be in sight
    /// ([`FlightModel::line_of_sight`]); so is every leg of the answer,
    /// which is never longer and keeps both ends.
    #[must_use]
    pub fn shorten(&self, points: &[Vec3]) -> Vec<Vec3> {
        if points.len() < 3 {
            return points.to_vec();
        }
        let mut tests = 0;
        let kept = smooth::shortcut_in_order(points.len(), |i, j| {
            self.line_of_sight(points[i], points[j])
        });
        let mut out: Vec<DVec3> = kept.into_iter().map(|i| points[i].as_dvec3()).collect();
        self.tighten(&mut out, &mut tests);
        let mut out: Vec<Vec3> = self
            .shortcut(&out, &mut tests)
            .into_iter()
            .map(DVec3::as_vec3)
            .collect();
        out.dedup();
        out
    }

    /// Greedy shortcuts: from each kept point, jump to the farthest later
    /// point in sight.
    pub(super) fn shortcut(&self, points: &[DVec3], los_tests: &mut usize) -> Vec<DVec3> {
        smooth::shortcut_farthest(points.len(), |i, j| {
            *los_tests += 1;
            self.line_of_sight(points[i].as_vec3(), points[j].as_vec3())
        })
        .into_iter()
        .map(|i| points[i])
        .collect()
    }

    /// Local improvement of the waypoints, each accepted move tested:
    /// for `a, b, c`, `b` first slides towards `c` as far as `a` still sees
    /// it (and towards `a` as far as `c` does; the leg it slid along is
    /// tested again, as the f32 waypoint may round off it); then a pattern search moves `b` along the axes
    /// (obstacles in configuration space are unions of axis-aligned cubes,
    /// so a taut path bends round axis-aligned edges, and `b` must be able
    /// to slide along them), with steps halving down to a fraction of the
    /// finest leaf (24 tries at most), keeping a move only when both legs stay in sight and
    /// the path gets shorter.
    pub(super) fn tighten(&self, points: &mut [DVec3], los_tests: &mut usize) {
        const PASSES: usize = 3;
        const HALVINGS: usize = 10;
        const STEPS: usize = 24;
        // Moves below a hundredth of the finest leaf shorten a path by
        // less than a millionth (measured on the Moving AI maps).
        const FLOOR: f64 = 1e-2;
        let finest = self.tree.root().cell_size(self.tree.depth());
        let legs = |a: DVec3, b: DVec3, c: DVec3| a.distance(b) + b.distance(c);
        for _ in 0..PASSES {
            let mut moved = false;
            for i in 1..points.len().saturating_sub(1) {
                for (from, to) in [(i - 1, i + 1), (i + 1, i - 1)] {
                    let (a, b, c) = (points[from], points[i], points[to]);
                    let lo = smooth::bisect(HALVINGS, |t| {
                        *los_tests += 1;
                        self.line_of_sight(a.as_vec3(), b.lerp(c, t).as_vec3())
                    });
                    // The waypoint is stored in f32: rounded, it may leave
                    // the leg it slid along, so that leg is tested too.
                    let q = b.lerp(c, lo).as_vec3().as_dvec3();
                    if lo > 0.0 && legs(a, q, c) < legs(a, b, c) && {
                        *los_tests += 1;
                        self.line_of_sight(q.as_vec3(), c.as_vec3())
                    } {
                        points[i] = q;
                        moved = true;
                    }
                }
                let (a, c) = (points[i - 1], points[i + 1]);
                let mut step = 0.25 * a.distance(points[i]).min(points[i].distance(c));
                let mut tries = 0;
                while step > finest * FLOOR && tries < STEPS {
                    let b = points[i];
                    let better = [
                        DVec3::X,
                        DVec3::NEG_X,
                        DVec3::Y,
                        DVec3::NEG_Y,
                        DVec3::Z,
                        DVec3::NEG_Z,
                    ]
                    .into_iter()
                    .map(|d| (b + d * step).as_vec3().as_dvec3())
                    .filter(|&q| legs(a, q, c) < legs(a, b, c) - 1e-12)
                    .find(|&q| {
                        tries += 1;
                        *los_tests += 2;
                        self.tree.root().contains(q.as_vec3())
                            && self.line_of_sight(a.as_vec3(), q.as_vec3())
                            && self.line_of_sight(q.as_vec3(), c.as_vec3())
                    });
                    match better {
                        Some(q) => {
                            points[i] = q;
                            moved = true;
                        }
                        None => step *= 0.5,
                    }
                }
            }
            if !moved {
                break;
            }
        }
    }
}
