//! Where two faces' cells meet along a line (a shared edge or a contact),
//! and whether the crawler passes there: going round the line from the
//! front of one face to the front of the other, it must not sweep across
//! a triangle standing on the line.

use glam::Vec3;

use super::cells::FaceCells;

/// Where a segment lies along `line` (parameters from `line[0]`, in
/// metres, clipped to the line's ends), when both its ends are within
/// `tol` of the line's extension and the part on the line is longer than
/// `tol`.
pub(super) fn along(line: [Vec3; 2], seg: [Vec3; 2], tol: f32) -> Option<[f32; 2]> {
    let d = line[1] - line[0];
    let len = d.length();
    if len <= tol {
        return None;
    }
    let e = d / len;
    let mut t = [0.0; 2];
    for (k, p) in seg.iter().enumerate() {
        let r = *p - line[0];
        let s = r.dot(e);
        if (r - e * s).length() > tol {
            return None;
        }
        t[k] = s;
    }
    let [lo, hi] = if t[0] <= t[1] { t } else { [t[1], t[0]] };
    let (lo, hi) = (lo.max(0.0), hi.min(len));
    (hi - lo > tol).then_some([lo, hi])
}

/// One side of a meeting: a face's cells, the index of its first cell,
/// and its normal.
pub(super) struct Side<'a> {
    pub(super) cells: &'a FaceCells,
    pub(super) base: u32,
    pub(super) normal: Vec3,
    pub(super) face: u32,
}

/// Whether the crawler crosses at a point of a meeting: `(point, into
/// a, face a, into b, face b)`, the moves from just inside one face's
/// cell to the point and on into the other's tested as the graph tests
/// its moves.
pub(super) type Crossing<'c> = &'c dyn Fn(Vec3, Vec3, u32, Vec3, u32) -> bool;

/// The turn round a line, in the plane across it: angles from the
/// direction into the first face, positive towards its front.
struct Turn {
    x: Vec3,
    y: Vec3,
}

/// Sub-steps a portal's test step splits into next to a failing one.
const FINE: usize = 8;

/// Directions closer than this (radians) to where a turn starts or ends
/// are the faces' own surfaces, not obstacles.
const ALONG: f32 = 0.02;

impl Turn {
    /// The direction at angle `end - by`.
    fn back(&self, end: f32, by: f32) -> Vec3 {
        let a = end - by;
        self.x * a.cos() + self.y * a.sin()
    }

    /// The angle of direction `d` in `[0, 2 pi)`.
    fn angle(&self, d: Vec3) -> f32 {
        let a = d.dot(self.y).atan2(d.dot(self.x));
        if a < 0.0 {
            a + std::f32::consts::TAU
        } else {
            a
        }
    }
}

/// The cells of `a` and `b` that meet along `line`, with the stretch
/// where the crawler passes from one to the other: `(cell of a, cell of
/// b, stretch)` into `out`. `triangle(t)` gives a wall's triangle;
/// `fronts` asks each cell to lie in front of the other face (a contact:
/// the crawler climbs out of the ground, not down a buried part).
pub(super) fn meet(
    line: [Vec3; 2],
    (a, b): (&Side, &Side),
    triangle: &dyn Fn(u32) -> [Vec3; 3],
    crossing: Crossing,
    fronts: bool,
    (tol, step): (f32, f32),
    out: &mut Vec<(u32, u32, [Vec3; 2])>,
) {
    let m = Line {
        o: line[0],
        e: (line[1] - line[0]).normalize_or_zero(),
        tol,
    };
    let on = |s: &Side| -> Vec<(u32, [f32; 2])> {
        s.cells
            .rim
            .iter()
            .filter_map(|&(c, seg)| along(line, seg, tol).map(|t| (c, t)))
            .collect()
    };
    let (ra, rb) = (on(a), on(b));
    if ra.is_empty() || rb.is_empty() {
        return;
    }
    // The triangles standing on the line, with the stretch each covers
    // and the directions it leaves the line in.
    let walls: Vec<([f32; 2], Vec<Vec3>)> = a
        .cells
        .walls
        .iter()
        .chain(&b.cells.walls)
        .filter_map(|(t, seg)| {
            let span = along(line, *seg, tol)?;
            let dirs = triangle(*t)
                .iter()
                .map(|&p| m.across(p))
                .filter(|d| *d != Vec3::ZERO)
                .collect();
            Some((span, dirs))
        })
        .collect();
    for &(ca, ta) in &ra {
        let wa = m.inward(a, ca);
        for &(cb, tb) in &rb {
            let (lo, hi) = (ta[0].max(tb[0]), ta[1].min(tb[1]));
            let wb = m.inward(b, cb);
            if hi - lo <= tol || wa == Vec3::ZERO || wb == Vec3::ZERO {
                continue;
            }
            if fronts && (wa.dot(b.normal) < -ALONG || wb.dot(a.normal) < -ALONG) {
                continue;
            }
            let Some(blocks) = m.turn((a, wa), (b, wb)) else {
                continue;
            };
            let mut blocked: Vec<[f32; 2]> = walls
                .iter()
                .filter(|(_, dirs)| dirs.iter().any(|&d| blocks(d)))
                .map(|(span, _)| *span)
                .collect();
            blocked.sort_by(|x, y| x[0].total_cmp(&y[0]));
            for stretch in m.open(lo, hi, &blocked) {
                let test = |t: f32| crossing(m.o + m.e * t, wa, a.face, wb, b.face);
                for [s0, s1] in passing(stretch, step, &test) {
                    out.push((a.base + ca, b.base + cb, [m.o + m.e * s0, m.o + m.e * s1]));
                }
            }
        }
    }
}

/// The line two faces meet along: a point, its direction, the tolerance.
struct Line {
    o: Vec3,
    e: Vec3,
    tol: f32,
}

impl Line {
    /// The unit direction across the line to `p`, or zero on the line.
    fn across(&self, p: Vec3) -> Vec3 {
        let r = p - self.o;
        let r = r - self.e * r.dot(self.e);
        if r.length() <= self.tol {
            Vec3::ZERO
        } else {
            r.normalize()
        }
    }

    /// The direction into cell `c` of `s`: to its corner farthest off
    /// the line (a thin cell's centroid may lie on it).
    fn inward(&self, s: &Side, c: u32) -> Vec3 {
        let off = |p: Vec3| {
            let r = p - self.o;
            (r - self.e * r.dot(self.e)).length_squared()
        };
        let far = s.cells.cells[c as usize]
            .into_iter()
            .max_by(|x, y| off(*x).total_cmp(&off(*y)))
            .unwrap_or(self.o);
        self.across(far)
    }

    /// Whether the crawler turns round the line from the front of `a`
    /// (entered along `wa`) to the front of `b` (along `wb`); if so, which
    /// directions of a triangle standing on the line block the turn.
    fn turn(
        &self,
        (a, wa): (&Side, Vec3),
        (b, wb): (&Side, Vec3),
    ) -> Option<impl Fn(Vec3) -> bool> {
        let y = (a.normal - self.e * a.normal.dot(self.e)).normalize_or_zero();
        let turn = Turn { x: wa, y };
        let end = turn.angle(wb);
        // A flat continuation whose normal flips (a mesh wound both ways)
        // is one sheet, as the graph takes it; so are coplanar faces
        // overlapping there (a coplanar contact), with no turn at all.
        let flat = (end - std::f32::consts::PI).abs() < 2.0 * ALONG;
        let overlap = a.normal.dot(b.normal) > 1.0 - ALONG * ALONG
            && !(2.0 * ALONG..=std::f32::consts::TAU - 2.0 * ALONG).contains(&end);
        // Just before the end, the direction turned back from b's by a
        // little must lie in front of b.
        let reaches = turn.back(end, ALONG).dot(b.normal) > 0.0 && end > ALONG;
        (flat || overlap || reaches).then_some(move |d: Vec3| {
            let x = turn.angle(d);
            !overlap && x > ALONG && x < end - ALONG
        })
    }

    /// The stretches of `lo..hi` that no `blocked` span (sorted) covers.
    fn open(&self, lo: f32, hi: f32, blocked: &[[f32; 2]]) -> Vec<[f32; 2]> {
        let mut open = Vec::new();
        let mut at = lo;
        for w in blocked {
            let end = w[0].min(hi);
            if end - at > self.tol {
                open.push([at, end]);
            }
            at = at.max(w[1]);
        }
        if hi - at > self.tol {
            open.push([at, hi]);
        }
        open
    }
}

/// The runs of stretch `lo..hi` where `test` passes, tested a `step`
/// apart, and [`FINE`] times closer next to a failure so a run ends near
/// where the crossing stops.
fn passing([lo, hi]: [f32; 2], step: f32, test: &dyn Fn(f32) -> bool) -> Vec<[f32; 2]> {
    let n = ((hi - lo) / step).ceil().max(1.0) as usize * FINE;
    let piece = (hi - lo) / n as f32;
    let at = |k: usize| lo + piece * (k as f32 + 0.5);
    let coarse: Vec<bool> = (0..n / FINE)
        .map(|j| test(at(j * FINE + FINE / 2)))
        .collect();
    let mut out = Vec::new();
    let mut run: Option<f32> = None;
    for k in 0..=n {
        let j = k / FINE;
        let ok = k < n && {
            let near_fail =
                !coarse[j] || (j > 0 && !coarse[j - 1]) || (j + 1 < coarse.len() && !coarse[j + 1]);
            !near_fail || test(at(k))
        };
        match (ok, run) {
            (true, None) => run = Some(lo + piece * k as f32),
            (false, Some(start)) => {
                out.push([start, lo + piece * k as f32]);
                run = None;
            }
            _ => {}
        }
    }
    out
}
