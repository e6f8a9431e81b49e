//! [`segment_enters_blocked`], the check behind "octree-mode paths never
//! enter a blocked voxel", against independent oracles: a slab clip
//! (Liang–Barsky) of the segment against every blocked voxel's open box,
//! shrunk by a margin; dense sampling (one-sided: what it finds must be
//! found); and analytic cases (corner clips, corners, edges, faces, grazes).
//!
//! Voxel `(i, j, k)` is the cube `[i, i+1) x [j, j+1) x [k, k+1)`; a segment
//! may touch blocked voxels (faces, edges, corners) but not pass through
//! their interiors; outside the map counts as blocked.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]
#![allow(clippy::print_stdout, reason = "the counts are the test's report")]

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;
use planner::movingai::{VoxelMap, segment_enters_blocked};

mod rng;
use rng::Rng;

/// The blocked voxels as the oracles see them: a plain list and the size,
/// with the map built from the same list through the file parser.
struct Grid {
    size: [i64; 3],
    blocked: Vec<bool>,
    map: VoxelMap,
}

impl Grid {
    /// A map of `size` with the voxels `blocked`.
    fn new(size: [u32; 3], blocked: &[[u32; 3]]) -> Self {
        let mut text = format!("voxel {} {} {}\n", size[0], size[1], size[2]);
        let size = size.map(i64::from);
        let mut set = vec![false; (size[0] * size[1] * size[2]) as usize];
        for v in blocked {
            writeln!(text, "{} {} {}", v[0], v[1], v[2]).unwrap();
            let v = v.map(i64::from);
            set[(v[0] + size[0] * (v[1] + size[1] * v[2])) as usize] = true;
        }
        let map = VoxelMap::parse(&text, Path::new("walk.3dmap")).unwrap();
        Self {
            size,
            blocked: set,
            map,
        }
    }

    /// Whether voxel `v` is blocked; outside the map is.
    fn blocked(&self, v: [i64; 3]) -> bool {
        if (0..3).any(|k| v[k] < 0 || v[k] >= self.size[k]) {
            return true;
        }
        self.blocked[(v[0] + self.size[0] * (v[1] + self.size[1] * v[2])) as usize]
    }

    /// Oracle (c): whether the segment meets, over a positive length, the
    /// open box `(i + shrink, i + 1 - shrink)^3` of some blocked voxel
    /// (slab clipping of the parameter interval `[0, 1]`). Every voxel of
    /// the segment's bounding box, widened by one, is tried.
    fn clipped(&self, a: DVec3, b: DVec3, shrink: f64) -> bool {
        let lo = a.min(b).floor().as_i64vec3() - 1;
        let hi = b.max(a).floor().as_i64vec3() + 1;
        for x in lo.x..=hi.x {
            for y in lo.y..=hi.y {
                for z in lo.z..=hi.z {
                    let v = [x, y, z];
                    if self.blocked(v) && clip_box(a, b, v, shrink) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Oracle (a): a point every `step` along the segment (and both ends)
    /// counts when it is inside a blocked voxel by more than 1e-6 on every
    /// axis. `step = 0.01` is the sampling that `segment_enters_blocked`
    /// used before the exact walk.
    fn sampled(&self, a: DVec3, b: DVec3, step: f64) -> bool {
        let d = b - a;
        let steps = (d.length() / step).ceil() as usize + 1;
        (0..=steps).any(|s| {
            let p = a + d * (s as f64 / steps as f64);
            let f = p - p.floor();
            let inside =
                f.cmpgt(DVec3::splat(1e-6)).all() && f.cmplt(DVec3::splat(1.0 - 1e-6)).all();
            inside && self.blocked(p.floor().as_i64vec3().to_array())
        })
    }
}

/// Liang–Barsky: whether the segment `a`–`b` meets the open box
/// `(v + shrink, v + 1 - shrink)^3` over a parameter interval of positive
/// length.
fn clip_box(a: DVec3, b: DVec3, v: [i64; 3], shrink: f64) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let lo = v[k] as f64 + shrink;
        let hi = v[k] as f64 + 1.0 - shrink;
        let d = b[k] - a[k];
        if d == 0.0 {
            if !(lo < a[k] && a[k] < hi) {
                return false;
            }
        } else {
            let (u, w) = ((lo - a[k]) / d, (hi - a[k]) / d);
            t0 = t0.max(u.min(w));
            t1 = t1.min(u.max(w));
        }
    }
    t1 > t0
}

/// A random coordinate in `[lo, hi]`: uniform, an integer, a half integer,
/// or an integer nudged by a tiny amount (so ties and margins come up).
fn coordinate(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    let x = lo + (hi - lo) * rng.unit();
    match rng.below(10) {
        0..=3 => x,
        4..=6 => x.round(),
        7 => x.floor() + 0.5,
        _ => {
            let nudge = [1e-12, 1e-10, 1e-9, 2e-9, 3e-9, 1e-7, 1e-4][rng.below(7) as usize];
            x.round() + if rng.below(2) == 0 { nudge } else { -nudge }
        }
    }
}

/// A random point: mostly in the map, sometimes up to 1.5 voxels out.
fn point(rng: &mut Rng, size: [u32; 3]) -> DVec3 {
    let out = if rng.below(5) == 0 { 1.5 } else { 0.0 };
    DVec3::from_array(size.map(|s| coordinate(rng, -out, f64::from(s) + out)))
}

#[test]
fn walk_agrees_with_clipping_and_sampling_on_random_segments() {
    let size = [10, 9, 8];
    let mut rng = Rng(0x5EED_0007);
    let mut blocked = Vec::new();
    for x in 0..size[0] {
        for y in 0..size[1] {
            for z in 0..size[2] {
                if rng.below(4) == 0 {
                    blocked.push([x, y, z]);
                }
            }
        }
    }
    let grid = Grid::new(size, &blocked);
    let cases = 12_000;
    let (mut entered, mut touching, mut margin, mut old_missed) = (0, 0, 0, 0);
    for case in 0..cases {
        let a = point(&mut rng, size);
        let mut b = point(&mut rng, size);
        // A third of the segments keep one or two coordinates constant
        // (often integral: along a face or an edge).
        for k in 0..3 {
            if rng.below(6) == 0 {
                b[k] = a[k];
            }
        }
        if a == b {
            continue;
        }
        let got = segment_enters_blocked(&grid.map, a, b);
        let why = format!("case {case}: {a:?} -> {b:?}: walk {got}");
        // Its midpoint rule puts the walk between the boxes shrunk by 1e-9
        // and by 2e-9; rounding aside (one ulp of a coordinate near 1e-9
        // from an integer), it enters only where the 0.5e-9-shrunk boxes
        // are met, and wherever the 3e-9-shrunk ones are.
        assert!(
            !got || grid.clipped(a, b, 0.5e-9),
            "{why}, clip 0.5e-9 finds nothing"
        );
        assert!(
            got || !grid.clipped(a, b, 3e-9),
            "{why}, clip 3e-9 finds one"
        );
        if got != grid.clipped(a, b, 1e-9) {
            margin += 1;
        }
        // One-sided: a sample inside a blocked voxel is an entry.
        let dense = grid.sampled(a, b, 2e-3);
        assert!(got || !dense, "{why}, a sample 2e-3 apart is inside");
        if got {
            entered += 1;
            if !grid.sampled(a, b, 0.01) {
                old_missed += 1;
            }
        } else if grid.clipped(a, b, -1e-9) {
            // Touches a blocked voxel's closed box but enters none.
            touching += 1;
        }
    }
    println!(
        "{cases} segments: {entered} enter a blocked voxel ({old_missed} of them missed by \
         0.01 sampling), {touching} only touch one, {margin} within the 1e-9 margin"
    );
    // The cases cover both answers and the touching ties.
    assert!(entered > cases / 4 && entered < cases * 9 / 10, "{entered}");
    assert!(touching > cases / 50, "{touching}");
    assert!(margin < cases / 40, "{margin}");
}

/// The walk's answer, checked against the clip oracle with a 1e-9 margin
/// (which the analytic cases below stay clear of).
fn walk(grid: &Grid, a: DVec3, b: DVec3) -> bool {
    let got = segment_enters_blocked(&grid.map, a, b);
    assert_eq!(
        got,
        grid.clipped(a, b, 1e-9),
        "{a:?} -> {b:?}: walk and clip disagree"
    );
    got
}

#[test]
fn corner_clips_count_even_by_1e_4() {
    let grid = Grid::new([4, 4, 4], &[[1, 1, 1]]);
    let e = 1e-4;
    // Across the edge x = y = 1 (z = 1.5), inside x, y > 1 for a length of
    // about 1.4e-4: the old 0.01 sampling steps over it.
    let a = DVec3::new(0.5, 1.5 + e, 1.5);
    let b = DVec3::new(1.5 + e, 0.5, 1.5);
    assert!(!grid.sampled(a, b, 0.01));
    assert!(walk(&grid, a, b));
    assert!(walk(&grid, b, a));
    // Past the corner (1, 1, 1), inside all three coordinates by up to 1e-4.
    let c = DVec3::splat(1.0 + e);
    let (a, b) = (
        c + DVec3::new(-0.5, 0.5, 0.0),
        c + DVec3::new(0.5, -0.5, 0.0),
    );
    assert!(!grid.sampled(a, b, 0.01));
    assert!(walk(&grid, a, b));
    // Skew, through the same tiny corner region of another corner: just
    // inside (2, 2, 2) by e / 2 on each axis at the middle.
    let c = DVec3::splat(2.0 - e / 2.0);
    let (a, b) = (
        c + DVec3::new(-0.6, 0.4, 0.2),
        c + DVec3::new(0.6, -0.4, -0.2),
    );
    assert!(!grid.sampled(a, b, 0.01));
    assert!(walk(&grid, a, b));
    // A segment the octree planner returns on Complex.3dmap (face
    // adjacency, problem [156, 85, 130] -> [64, 52, 66]): inside voxel
    // (71, 55, 71) by 4.8e-9 on every axis, over a length of 1.5e-8.
    let complex = Grid::new([112, 74, 103], &[[71, 55, 71]]);
    let a = DVec3::new(
        110.444_908_142_089_84,
        73.010_246_276_855_47,
        102.017_547_607_421_88,
    );
    let b = DVec3::new(
        70.998_786_926_269_53,
        55.506_454_467_773_44,
        71.999_076_843_261_72,
    );
    assert!(complex.clipped(a, b, 4e-9) && !complex.clipped(a, b, 5e-9));
    assert!(walk(&complex, a, b));
    // The same lines moved 1e-4 the other way miss.
    let a = DVec3::new(0.5, 1.5 - e, 1.5);
    let b = DVec3::new(1.5 - e, 0.5, 1.5);
    assert!(!walk(&grid, a, b));
}

#[test]
#[expect(
    clippy::too_many_lines,
    reason = "a table of hand-made cases, each with its expected answer"
)]
fn corners_edges_and_faces_only_touch() {
    let mut rng = Rng(0x0070_11C4);
    let s = |x: f64| if x > 0.0 { 0 } else { -1 };
    for _ in 0..2_000 {
        // Through the corner c, in a direction with no zero component and
        // awkward lengths, so the three crossings tie only up to rounding.
        let c = DVec3::new(
            rng.below(3) as f64 + 1.0,
            rng.below(3) as f64 + 1.0,
            rng.below(3) as f64 + 1.0,
        );
        let d = DVec3::from_array([0; 3].map(|_| {
            let m = 0.05 + 0.9 * rng.unit();
            if rng.below(2) == 0 { m } else { -m }
        }));
        let (before, after) = (rng.unit() * 0.95 + 0.01, rng.unit() * 0.95 + 0.01);
        let (a, b) = (c - d * before, c + d * after);
        // It enters the voxel after the corner and the one before; the six
        // others at the corner are only touched.
        let ci = c.as_i64vec3().to_array();
        let into = [0, 1, 2].map(|k| ci[k] + s(d[k]));
        let from = [0, 1, 2].map(|k| ci[k] - 1 - s(d[k]));
        let mut others = Vec::new();
        for o in 0..8 {
            let v = [0, 1, 2].map(|k| ci[k] - 1 + ((o >> k) & 1));
            if v != into && v != from {
                others.push(v.map(|x| x as u32));
            }
        }
        let grid = Grid::new([4, 4, 4], &others);
        assert!(!walk(&grid, a, b), "{a:?} -> {b:?} through {c:?}");
        // Blocking what it enters is seen.
        let mut with = others.clone();
        with.push(into.map(|x| x as u32));
        assert!(walk(&Grid::new([4, 4, 4], &with), a, b), "{a:?} -> {b:?}");

        // Across the edge x = c.x, y = c.y at a non-integral z: two voxels
        // entered, the other two around the edge only touched.
        let z = c.z - 0.5;
        let (a2, b2) = (
            DVec3::new(c.x - d.x * before, c.y - d.y * before, z),
            DVec3::new(c.x + d.x * after, c.y + d.y * after, z),
        );
        let zi = ci[2] - 1;
        let touched = [
            [ci[0] + s(d.x), ci[1] - 1 - s(d.y), zi],
            [ci[0] - 1 - s(d.x), ci[1] + s(d.y), zi],
        ];
        let grid = Grid::new([4, 4, 4], &touched.map(|v| v.map(|x| x as u32)));
        assert!(!walk(&grid, a2, b2), "{a2:?} -> {b2:?}");
    }

    // Along an edge and across faces with all four voxels round the edge
    // line x = y = 2 blocked; and in the face plane x = 2 between two
    // blocked slabs.
    let mut round_edge = Vec::new();
    for z in 0..4 {
        round_edge.extend([[1, 1, z], [1, 2, z], [2, 1, z], [2, 2, z]]);
    }
    let grid = Grid::new([4, 4, 4], &round_edge);
    let along = [
        (DVec3::new(2.0, 2.0, 0.3), DVec3::new(2.0, 2.0, 3.7)),
        (DVec3::new(2.0, 1.1, 0.0), DVec3::new(2.0, 2.9, 4.0)),
        (DVec3::new(1.3, 2.0, 3.9), DVec3::new(2.7, 2.0, 0.1)),
        (DVec3::new(1.0, 1.0, 1.0), DVec3::new(3.0, 1.0, 3.0)),
        (DVec3::new(1.0, 1.0, 1.0), DVec3::new(3.0, 3.0, 1.0)),
    ];
    for (a, b) in along {
        assert!(!walk(&grid, a, b), "{a:?} -> {b:?}");
    }
    assert!(walk(
        &grid,
        DVec3::new(2.0, 2.0, 0.3),
        DVec3::new(2.1, 2.05, 3.7)
    ));

    // The map's own boundary faces: outside is blocked but only touched.
    let open = Grid::new([3, 3, 3], &[]);
    let boundary = [
        (DVec3::new(0.0, 0.2, 0.7), DVec3::new(0.0, 2.9, 2.1)),
        (DVec3::new(3.0, 3.0, 0.0), DVec3::new(3.0, 3.0, 3.0)),
        (DVec3::new(0.0, 0.0, 0.0), DVec3::new(3.0, 3.0, 3.0)),
        (DVec3::new(0.5, 0.5, 0.5), DVec3::new(2.5, 2.5, 2.5)),
    ];
    for (a, b) in boundary {
        assert!(!walk(&open, a, b), "{a:?} -> {b:?}");
    }
    assert!(walk(
        &open,
        DVec3::new(0.5, 0.5, 0.5),
        DVec3::new(-0.5, 0.5, 0.5)
    ));
    assert!(walk(
        &open,
        DVec3::new(0.0, 0.5, 0.5),
        DVec3::new(3.0, 0.5, 3.01)
    ));
}

#[test]
fn grazes_under_1e_9_only_touch() {
    let grid = Grid::new([4, 4, 4], &[[1, 1, 1]]);
    for g in [1e-12, 1e-10] {
        // Parallel to a face, g inside the blocked voxel.
        let a = DVec3::new(1.0 + g, 0.5, 1.5);
        let b = DVec3::new(1.0 + g, 3.5, 1.5);
        assert!(!segment_enters_blocked(&grid.map, a, b), "{g}");
        assert!(!grid.clipped(a, b, 1e-9));
        // Past the corner (1, 1, 1), g inside on all three axes.
        let c = DVec3::splat(1.0 + g);
        let (a, b) = (
            c + DVec3::new(-0.4, 0.4, 0.0),
            c + DVec3::new(0.4, -0.4, 0.0),
        );
        assert!(!segment_enters_blocked(&grid.map, a, b), "{g}");
        assert!(!grid.clipped(a, b, 1e-9));
    }
    // Beyond the margin a graze counts.
    for g in [1e-8, 1e-6] {
        let a = DVec3::new(1.0 + g, 0.5, 1.5);
        let b = DVec3::new(1.0 + g, 3.5, 1.5);
        assert!(walk(&grid, a, b), "{g}");
        let c = DVec3::splat(1.0 + g);
        assert!(walk(
            &grid,
            c + DVec3::new(-0.4, 0.4, 0.0),
            c + DVec3::new(0.4, -0.4, 0.0)
        ));
    }
}

#[test]
fn points_and_far_ends() {
    let grid = Grid::new([4, 4, 4], &[[1, 1, 1]]);
    let at = |p: DVec3| segment_enters_blocked(&grid.map, p, p);
    // A zero-length segment tests the voxel holding its point.
    assert!(at(DVec3::splat(1.5)));
    assert!(!at(DVec3::splat(2.5)));
    assert!(at(DVec3::new(-0.5, 1.5, 1.5)));
    // Non-finite or absurdly far ends count as entering.
    let free = DVec3::splat(2.5);
    assert!(segment_enters_blocked(
        &grid.map,
        free,
        DVec3::new(f64::NAN, 2.5, 2.5)
    ));
    assert!(segment_enters_blocked(
        &grid.map,
        free,
        DVec3::new(2.5, f64::INFINITY, 2.5)
    ));
    assert!(segment_enters_blocked(&grid.map, free, DVec3::splat(1e15)));
    // A long segment outside the map, in a grid plane, only touches.
    let a = DVec3::new(-3.0, 2.0, 0.5);
    assert!(!walk(&grid, a, a + DVec3::new(-100.0, 0.0, 10.0)));
}
