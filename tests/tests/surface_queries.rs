//! Walking and crawling on the shared scenes: Recast's dungeon against
//! Detour's own answers, query by query, and a crawler in the Cornell box
//! from the floor to the ceiling by a wall. Every returned path is checked
//! by the planner itself (allowed faces, moves on faces, the body's
//! clearance) before it is handed out. `scripts/test.sh` runs all 10,000
//! Detour rows (optimised, the `ci` profile: under a minute); an
//! unoptimised build runs 100. `DETOUR_ROWS=N` sets the count (every
//! `10000 / N`-th row). The bounds are two-sided, near the README's
//! figures.

use std::sync::Arc;

use glam::DVec3;
use octree_core::{BuildLimits, LoadOptions, Scene, UpAxis, load};
use planner::Profiles;
use planner::surface::SurfaceOptions;
use planner::{PlanOptions, Planner};

fn profiles() -> Profiles {
    tests::profiles()
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// One row of `detour_dungeon.csv`: start, goal, status, length.
struct Row {
    start: DVec3,
    goal: DVec3,
    complete: bool,
    length: f64,
}

fn rows(text: &str) -> Vec<Row> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let n = |i: usize| f[i].parse::<f64>().unwrap_or_else(|e| panic!("{l}: {e}"));
            Row {
                start: DVec3::new(n(0), n(1), n(2)),
                goal: DVec3::new(n(3), n(4), n(5)),
                complete: match f[6] {
                    "complete" => true,
                    "partial" => false,
                    other => panic!("status {other}"),
                },
                length: n(7),
            }
        })
        .collect()
}

/// The rubble mound that Recast's filters remove and we climb: every
/// Detour-partial row we find passes over it (README, walking section).
const MOUND: [f64; 3] = [26.3, 15.6, -82.5];
/// How near to [`MOUND`] such a path must pass, metres.
const MOUND_RADIUS: f64 = 2.0;

/// The distance from `p` to the segment `a..b`.
fn segment_distance(a: DVec3, b: DVec3, p: DVec3) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t).distance(p)
}

#[test]
fn dungeon_walks_match_detour() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let scene: Arc<Scene> = Arc::new(
        load(
            assets.join("recast/dungeon.obj"),
            &LoadOptions::up(UpAxis::Y),
        )
        .unwrap_or_else(|e| panic!("{e}")),
    );
    let text = std::fs::read_to_string(assets.join("recast/detour_dungeon.csv"))
        .unwrap_or_else(|e| panic!("{e}"));
    let all = rows(&text);
    assert_eq!(all.len(), 10_000);
    let wanted: usize = std::env::var("DETOUR_ROWS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(if cfg!(optimized) { 10_000 } else { 100 });
    let step = (all.len() / wanted.clamp(1, all.len())).max(1);
    let agent = profiles();
    let agent = agent.get("recast-agent").expect("recast-agent profile");
    let pool = planner::octree_build::pool(None).unwrap_or_else(|e| panic!("{e}"));
    let planner = Planner::new(
        Arc::clone(&scene),
        UpAxis::Y,
        agent,
        0,
        None,
        &pool,
        &BuildLimits::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let graph = planner.setup.surface.expect("surface graph");
    // Detour's query points lie on its detail mesh, within its sample
    // error and half a stair riser of the triangles: snap up to 1 m.
    let options = PlanOptions {
        surface: SurfaceOptions {
            snap: Some(1.0),
            ..SurfaceOptions::default()
        },
        ..PlanOptions::default()
    };
    let mut tally = Tally::default();
    for (i, row) in all.iter().enumerate().step_by(step) {
        let out = planner
            .plan(row.start, row.goal, &options)
            .unwrap_or_else(|e| panic!("row {i}: {e}"));
        if out.status == planner::Status::Found || out.status == planner::Status::Partial {
            assert_eq!(out.validated, Some("surface_body"), "row {i}");
        }
        tally.add(i, row, &out);
    }
    eprintln!(
        "dungeon, recast-agent: graph {} nodes in {:.0} ms",
        graph.nodes, graph.build_ms
    );
    tally.check();
}

/// Our answers to Detour's rows, as the README's walking table counts them.
#[derive(Default)]
struct Tally {
    /// Rows Detour answered `complete`, and those of them we found.
    complete: u32,
    found: u32,
    /// Rows Detour answered `partial`, and those of them we found.
    detour_partial: u32,
    partial_found: u32,
    /// Detour-partial rows we found whose path passes farther than
    /// [`MOUND_RADIUS`] from [`MOUND`] (row, metres), and the farthest
    /// passing distance of any.
    away_from_mound: Vec<(usize, f64)>,
    farthest_from_mound: f64,
    /// Our length over Detour's, on the complete rows we found.
    ratios: Vec<f64>,
    /// Search times, milliseconds.
    times: Vec<f64>,
}

impl Tally {
    fn add(&mut self, i: usize, row: &Row, out: &planner::PlanOutput) {
        self.times.push(out.plan_ms);
        let ours = out.status == planner::Status::Found;
        if row.complete {
            self.complete += 1;
            if ours {
                self.found += 1;
                self.ratios
                    .push(out.length.unwrap_or(f64::NAN) / row.length);
            } else {
                eprintln!(
                    "row {i}: Detour complete, ours {} {:?}",
                    out.status, out.reason
                );
            }
            return;
        }
        self.detour_partial += 1;
        if ours {
            self.partial_found += 1;
            let mound = DVec3::from(MOUND);
            let near = out
                .waypoints
                .windows(2)
                .map(|w| segment_distance(DVec3::from(w[0]), DVec3::from(w[1]), mound))
                .fold(f64::INFINITY, f64::min);
            self.farthest_from_mound = self.farthest_from_mound.max(near);
            if near > MOUND_RADIUS {
                self.away_from_mound.push((i, near));
            }
        }
    }

    /// Prints the figures and bounds them on both sides, near the README's
    /// 10,000-row figures: 99.96 % found; median 1.0050, p95 1.0304, min
    /// 0.953, max 1.446; 244 of 1,847 partial rows found, over the mound.
    fn check(mut self) {
        self.ratios.sort_by(f64::total_cmp);
        self.times.sort_by(f64::total_cmp);
        let (complete, found) = (self.complete, self.found);
        let share = f64::from(found) / f64::from(complete);
        let ratios = &self.ratios;
        let (p50, p95) = (percentile(ratios, 0.5), percentile(ratios, 0.95));
        let (min, max) = (ratios[0], ratios[ratios.len() - 1]);
        let (partial_found, detour_partial) = (self.partial_found, self.detour_partial);
        eprintln!(
            "{} rows: Detour complete {complete}, ours found {found} ({:.2}%); length / Detour \
             p50 {p50:.4} p95 {p95:.4} min {min:.4} max {max:.4}; Detour partial \
             {detour_partial}, ours found {partial_found} (at most {:.2} m from the mound); \
             plan p50 {:.2} ms p95 {:.2} ms",
            self.times.len(),
            100.0 * share,
            self.farthest_from_mound,
            percentile(&self.times, 0.5),
            percentile(&self.times, 0.95),
        );
        assert!(share >= 0.995, "found {found} of {complete}");
        assert!(p50 <= 1.01 && p95 <= 1.05, "p50 {p50}, p95 {p95}");
        // Much shorter than Detour's would mean through a wall or snapped
        // far; much longer, a detour that Detour's mesh does not need.
        assert!(min >= 0.95, "shortest ratio {min}");
        assert!(max <= 1.5, "longest ratio {max}");
        assert!(
            self.away_from_mound.is_empty(),
            "Detour-partial rows found away from the mound (row, metres): {:?}",
            self.away_from_mound
        );
        let partial_share = f64::from(partial_found) / f64::from(detour_partial);
        assert!(
            (0.08..=0.2).contains(&partial_share),
            "{partial_found} of {detour_partial} Detour-partial rows found"
        );
    }
}

#[test]
fn cornell_box_crawl_from_floor_to_ceiling_by_a_wall() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let scene: Arc<Scene> = Arc::new(
        load(
            assets.join("bevy/CornellBox/CornellBox.glb"),
            &LoadOptions::up(UpAxis::Y),
        )
        .unwrap_or_else(|e| panic!("{e}")),
    );
    // The box is 556 units wide: a gecko of 20.
    let profile = Profiles::from_toml(
        "[characters.gecko]\nrole = \"crawl\"\nsize = [20.0, 20.0, 20.0]\n",
        std::path::Path::new("gecko.toml"),
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let gecko = profile.get("gecko").expect("gecko");
    let pool = planner::octree_build::pool(Some(1)).unwrap_or_else(|e| panic!("{e}"));
    let planner = Planner::new(
        Arc::clone(&scene),
        UpAxis::Y,
        gecko,
        0,
        None,
        &pool,
        &BuildLimits::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (start, goal) = (
        DVec3::new(-278.0, 0.0, -280.0),
        DVec3::new(-100.0, 548.8, -100.0),
    );
    let out = planner
        .plan(start, goal, &PlanOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.status, planner::Status::Found);
    assert_eq!(out.validated, Some("surface_body"));
    // Up a wall: some waypoint halfway up, on the box's own faces.
    assert!(
        out.waypoints
            .iter()
            .zip(&out.waypoint_objects)
            .any(|(p, o)| p[1] > 100.0 && p[1] < 450.0 && o.as_deref() == Some("cornell.box"))
    );
    // Unfolded over the floor, the right wall (x = 0) and the ceiling the
    // ends are 278 + 548.8 + 100 apart along the strip and 180 across: no
    // surface path is shorter; the small box on the floor costs a little.
    let unfolded = (278.0f64 + 548.8 + 100.0).hypot(180.0);
    let length = out.length.unwrap_or(f64::NAN);
    eprintln!(
        "CornellBox gecko: {length:.2} (unfolded {unfolded:.2}), {:.1} ms",
        out.plan_ms
    );
    assert!(
        length >= unfolded * (1.0 - 1e-4) && length <= unfolded * 1.02,
        "{length}"
    );
}
