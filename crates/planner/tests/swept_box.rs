//! [`swept_box_meets_triangle`], the exact test behind every collision
//! claim, against independent oracles on seeded random cases: `parry3d-f64`
//! GJK on the swept box's support map (two-sided, outside a touching band),
//! parry's box cast along the segment (it must see every hit), and dense
//! sampling of `octree-core`'s static box-triangle test along the segment
//! (a sampled overlap must be a hit; exact for zero-length segments).

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]
#![allow(clippy::print_stdout, reason = "the counts are the test's report")]

use glam::DVec3;
use octree_core::predicates::triangle_box_overlap;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::ShapeCastOptions;
use parry3d_f64::query::details::{
    cast_shapes_support_map_support_map, distance_support_map_support_map,
    intersection_test_support_map_support_map,
};
use parry3d_f64::shape::{Cuboid, SupportMap, Triangle};
use planner::collide::swept_box_meets_triangle;

mod rng;
use rng::Rng;

/// One case: the box of half extents `half` swept from centre `a` to `b`,
/// and a triangle.
#[derive(Clone, Copy, Debug)]
struct Case {
    a: DVec3,
    b: DVec3,
    half: DVec3,
    tri: [DVec3; 3],
}

/// A random case, built so that about half of them hit and many are close
/// calls. Half the triangles are placed beyond a plane that supports the
/// swept box (normal: random, or one of the separating-axis candidates),
/// their nearest corner at a signed gap of 1e-6..1 from it: a positive gap
/// is a miss by at least that much. The other half pass through a point of
/// the swept volume, moved by 1e-7..3 in a random direction.
fn random_case(rng: &mut Rng) -> Case {
    // Box: a cube, or independent extents (any aspect ratio).
    let half = if rng.below(3) == 0 {
        DVec3::splat(rng.log_range(1e-3, 2.0))
    } else {
        DVec3::new(
            rng.log_range(1e-3, 2.0),
            rng.log_range(1e-3, 2.0),
            rng.log_range(1e-3, 2.0),
        )
    };
    // Triangle shape, around its own origin.
    let size = rng.log_range(1e-2, 3.0);
    let p0 = rng.cube() * size;
    let p1 = rng.cube() * size;
    let p2 = match rng.below(6) {
        // Thin: the third corner close to the line of the first two.
        0 => p0.lerp(p1, rng.range(-0.5, 1.5)) + rng.direction() * rng.log_range(1e-9, 1e-3) * size,
        // A sliver: the third corner close to the first.
        1 => p0 + rng.direction() * rng.log_range(1e-9, 1e-3) * size,
        _ => rng.cube() * size,
    };
    let shape = [p0, p1, p2];
    let normal = (p1 - p0).cross(p2 - p0);
    // Segment.
    let length = rng.range(0.0, 5.0);
    let dir = match rng.below(10) {
        0 | 1 => DVec3::ZERO,
        2 | 3 => {
            let axis = [DVec3::X, DVec3::Y, DVec3::Z][rng.below(3) as usize];
            if rng.below(2) == 0 { axis } else { -axis }
        }
        // In the triangle's plane.
        4 => {
            let v = rng.direction();
            let n = normal.normalize_or_zero();
            (v - n * n.dot(v)).normalize_or_zero()
        }
        // Along a triangle edge.
        5 => (p1 - p0).normalize_or_zero(),
        _ => rng.direction(),
    };
    let a = rng.cube() * 3.0;
    let b = a + dir * length;
    let offset = if rng.below(2) == 0 {
        past_support_plane(rng, a, b, half, shape)
    } else {
        through_swept_point(rng, a, b, half, shape)
    };
    Case {
        a,
        b,
        half,
        tri: shape.map(|p| p + offset),
    }
}

/// The offset that puts the triangle `shape` beyond a plane supporting the
/// swept box, its nearest corner at a signed gap of 1e-6..1.
fn past_support_plane(rng: &mut Rng, a: DVec3, b: DVec3, half: DVec3, shape: [DVec3; 3]) -> DVec3 {
    let normal = (shape[1] - shape[0]).cross(shape[2] - shape[0]);
    let d = b - a;
    let edge = shape[rng.below(3) as usize] - shape[rng.below(3) as usize];
    let axis = [DVec3::X, DVec3::Y, DVec3::Z][rng.below(3) as usize];
    let n = match rng.below(6) {
        0 => axis,
        1 => normal,
        2 => edge.cross(axis),
        3 => d.cross(edge),
        4 => d.cross(axis),
        _ => DVec3::ZERO,
    };
    let n = n.try_normalize().unwrap_or_else(|| rng.direction());
    let n = if rng.below(2) == 0 { n } else { -n };
    let centre = if n.dot(d) > 0.0 { b } else { a };
    let support = centre + half * n.signum();
    let gap = rng.log_range(1e-6, 1.0);
    let gap = if rng.below(2) == 0 { gap } else { -gap };
    let nearest = shape
        .into_iter()
        .min_by(|p, q| n.dot(*p).total_cmp(&n.dot(*q)))
        .unwrap();
    support + n * gap - nearest
}

/// The offset that puts a point of the triangle `shape` (often a corner or
/// on an edge) at a point of the swept box (often on its boundary), moved
/// by 1e-7..3 in a random direction (or not at all).
fn through_swept_point(rng: &mut Rng, a: DVec3, b: DVec3, half: DVec3, shape: [DVec3; 3]) -> DVec3 {
    let [p0, p1, p2] = shape;
    // A point of the swept volume, often on its boundary.
    let mut u = rng.cube();
    for k in 0..3 {
        if rng.below(3) == 0 {
            u[k] = u[k].signum();
        }
    }
    let t = match rng.below(4) {
        0 => 0.0,
        1 => 1.0,
        _ => rng.unit(),
    };
    let inside = a.lerp(b, t) + half * u;
    // A point of the triangle, often a corner or on an edge.
    let (w1, w2) = match rng.below(4) {
        0 => (0.0, 0.0),
        1 => (rng.unit(), 0.0),
        _ => {
            let (x, y) = (rng.unit(), rng.unit());
            if x + y > 1.0 {
                (1.0 - x, 1.0 - y)
            } else {
                (x, y)
            }
        }
    };
    let on_tri = p0 + (p1 - p0) * w1 + (p2 - p0) * w2;
    let shift = if rng.below(8) == 0 {
        DVec3::ZERO
    } else {
        rng.direction() * rng.log_range(1e-7, 3.0)
    };
    inside + shift - on_tri
}

/// The box of half extents `half` swept from centre `a` to `b`, as a
/// support map: the corner of the end box farther along the direction.
struct SweptBox {
    a: DVec3,
    b: DVec3,
    half: DVec3,
}

impl SupportMap for SweptBox {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let centre = if dir.dot(self.b - self.a) > 0.0 {
            self.b
        } else {
            self.a
        };
        centre + self.half * dir.signum()
    }
}

/// What parry says of a case.
struct ParryAnswer {
    /// The box cast from `a` along `b - a` meets the triangle by time 1, or
    /// the end boxes already meet it.
    cast_hit: bool,
    /// GJK distance between the swept box and the triangle.
    distance: f64,
    /// GJK: the swept box shrunk by the margin still meets the triangle.
    shrunk_hit: bool,
}

/// Asks parry about `case`; `margin` is the width of the "touching" band.
fn parry_answer(case: &Case, margin: f64) -> ParryAnswer {
    let Case { a, b, half, tri } = *case;
    let cuboid = Cuboid::new(half);
    let triangle = Triangle::new(tri[0], tri[1], tri[2]);
    let options = ShapeCastOptions {
        max_time_of_impact: 1.0,
        target_distance: 0.0,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    // What `query::cast_shapes` dispatches to for two support maps (both
    // exist only with parry's `alloc` feature), without the dynamic
    // dispatch. The triangle's pose and velocity are relative to the box.
    let cast = cast_shapes_support_map_support_map(
        &Pose::from_translation(-a),
        a - b,
        &cuboid,
        &triangle,
        options,
    );
    let meets_at = |centre: DVec3| {
        intersection_test_support_map_support_map(
            &Pose::from_translation(-centre),
            &cuboid,
            &triangle,
        )
    };
    let cast_hit = cast.is_some_and(|hit| hit.time_of_impact <= 1.0) || meets_at(a) || meets_at(b);
    let swept = SweptBox { a, b, half };
    let distance = distance_support_map_support_map(&Pose::IDENTITY, &swept, &triangle);
    let shrunk = SweptBox {
        a,
        b,
        half: half - margin,
    };
    let shrunk_hit = intersection_test_support_map_support_map(&Pose::IDENTITY, &shrunk, &triangle);
    ParryAnswer {
        cast_hit,
        distance,
        shrunk_hit,
    }
}

/// Whether the box of half extents `half` at some of `samples + 1` evenly
/// spaced centres along the segment (both ends included) overlaps the
/// triangle, by the static test of `octree-core`.
fn sampled_hit(case: &Case, half: DVec3, samples: u32) -> bool {
    (0..=samples).any(|i| {
        let centre = case.a.lerp(case.b, f64::from(i) / f64::from(samples));
        triangle_box_overlap(case.tri, centre, half)
    })
}

/// The width of the band where rounding may decide either way: `rel` of
/// the case's largest coordinate or extent.
fn margin(case: &Case, rel: f64) -> f64 {
    let mut scale = case.a.abs().max(case.b.abs()).max(case.half);
    for v in case.tri {
        scale = scale.max(v.abs());
    }
    rel * scale.max_element()
}

/// Counts over a run of random cases, and the disagreements found.
#[derive(Debug, Default)]
struct Tally {
    hits: usize,
    misses: usize,
    touching: usize,
    /// Robust misses closer than 1000 margins.
    close_misses: usize,
    /// Robust cases with a zero-length segment (compared with the static
    /// test both ways).
    zero_length: usize,
    /// Robust hits that no sampled box overlapped (grazing sweeps).
    sampling_missed: usize,
    /// Robust misses where parry's box cast reports a hit.
    cast_false_hits: usize,
    failures: Vec<String>,
}

/// A swept box-triangle test: start centre, end centre, half extents,
/// triangle.
type SweptTest = fn(DVec3, DVec3, DVec3, [DVec3; 3]) -> bool;

/// Compares `test` with the oracles on `cases` random cases from `seed`,
/// with a touching band of `rel` of each case's scale.
fn compare(test: SweptTest, seed: u64, cases: usize, rel: f64) -> Tally {
    let mut rng = Rng(seed);
    let mut tally = Tally::default();
    for i in 0..cases {
        let case = random_case(&mut rng);
        let got = test(case.a, case.b, case.half, case.tri);
        let margin = margin(&case, rel);
        let parry = parry_answer(&case, margin);
        let sampled = sampled_hit(&case, case.half, 256);
        // Sampling is one-sided: an overlap of a sampled box, shrunk by the
        // margin, means a hit whatever parry says.
        let sampled_shrunk = sampled_hit(&case, case.half - margin, 256);
        // Robust answers: a hit that survives shrinking the box by the
        // margin, a miss by more than the margin.
        let expected = if parry.shrunk_hit {
            Some(true)
        } else if parry.distance > margin {
            Some(false)
        } else {
            None
        };
        let mut fail = |why: String| {
            tally.failures.push(format!(
                "case {i}: {case:?}: function says {got}, {why} (parry distance {:e}, \
                 margin {margin:e}, shrunk box hits: {})",
                parry.distance, parry.shrunk_hit
            ));
        };
        if sampled_shrunk && !got {
            fail("a sampled box, shrunk by the margin, overlaps".into());
        }
        let Some(expected) = expected else {
            tally.touching += 1;
            continue;
        };
        if got != expected {
            fail(format!("parry says {expected}"));
        }
        // With a zero-length segment, the one sample is the whole sweep.
        if case.a == case.b {
            tally.zero_length += 1;
            if got != sampled {
                fail(format!("the static test says {sampled}"));
            }
        }
        if expected {
            tally.hits += 1;
            tally.sampling_missed += usize::from(!sampled);
        } else {
            tally.misses += 1;
            tally.close_misses += usize::from(parry.distance < 1e3 * margin);
        }
        // Parry's box cast is a second parry path. It sometimes reports a
        // hit where its GJK distance (and the function, and an exact
        // rational separating-axis check) says the sweep clears by up to
        // 6e-3: those are counted, not failed. It must not miss a hit.
        if parry.cast_hit && !expected {
            tally.cast_false_hits += 1;
        }
        if !parry.cast_hit && expected {
            fail("parry's box cast says false".into());
        }
    }
    tally
}

/// The seed of the random cases.
const SEED: u64 = 0x5EED_0B0C_5EED_0003;

/// The touching band, relative to each case's scale. Parry's GJK stops at
/// a relative tolerance of sqrt(10 eps) = 4.7e-8; with a band of 1e-8 it
/// called two cases hits that an exact rational check finds separated (or
/// exactly touching).
const REL: f64 = 1e-7;

#[test]
fn swept_box_agrees_with_parry_and_sampling() {
    let cases = 10_000;
    let tally = compare(swept_box_meets_triangle, SEED, cases, REL);
    println!(
        "{cases} cases: {} hits, {} misses, {} touching, {} disagreements; \
         close misses (< 1e-4 of the scale): {}; zero-length sweeps: {}; \
         robust hits no sample saw: {}; parry box cast false hits: {}",
        tally.hits,
        tally.misses,
        tally.touching,
        tally.failures.len(),
        tally.close_misses,
        tally.zero_length,
        tally.sampling_missed,
        tally.cast_false_hits
    );
    for f in tally.failures.iter().take(5) {
        println!("{f}");
    }
    assert!(
        tally.failures.is_empty(),
        "{} disagreements",
        tally.failures.len()
    );
    // Both answers, and close calls, must be exercised.
    assert!(
        tally.hits > cases / 4 && tally.misses > cases / 4 && tally.close_misses > cases / 20,
        "{tally:?}"
    );
    assert!(tally.touching < cases / 10, "{tally:?}");
    assert!(tally.zero_length > cases / 20, "{tally:?}");
}

/// The static separating-axis test on the box swept to the segment's
/// bounding box (the axes without the segment direction): right for a
/// point or an axis-aligned segment, too eager for any other.
fn without_sweep_axes(a: DVec3, b: DVec3, half: DVec3, tri: [DVec3; 3]) -> bool {
    triangle_box_overlap(tri, (a + b) * 0.5, half + (b - a).abs() * 0.5)
}

/// Only the end boxes: misses the sweep between them.
fn end_boxes_only(a: DVec3, b: DVec3, half: DVec3, tri: [DVec3; 3]) -> bool {
    triangle_box_overlap(tri, a, half) || triangle_box_overlap(tri, b, half)
}

#[test]
fn the_comparison_catches_wrong_sweeps() {
    // The random cases must tell a right test from these near misses.
    for (name, test) in [
        ("without sweep axes", without_sweep_axes as SweptTest),
        ("end boxes only", end_boxes_only),
    ] {
        let tally = compare(test, SEED, 2_000, REL);
        println!("{name}: {} disagreements", tally.failures.len());
        assert!(tally.failures.len() > 20, "{name}: {tally:?}");
    }
}
