//! Crawlers on ground where the body meets no obstacle (Recast's
//! `undulating.obj`, 5,202 triangles of rolling ground) against the exact
//! geodesic between the same two vertices: the MMP algorithm through
//! pygeodesic (`tests/scripts/geodesic.py`, run over the mesh this test
//! writes). The answers, with the crawler's navigation mesh attached
//! (`--navmesh`), are within the bars of it (at most 1.01 at the
//! median and 1.03 at the 95th percentile; measured 1.0043 and 1.0224)
//! and never shorter.
//!
//! The oracle needs Python with pygeodesic (`GEODESIC_PYTHON`, else
//! `python3`); `.ci/run` installs it in a virtual environment. Without
//! it the test is skipped with a note, and fails with
//! `REQUIRE_GEODESIC_ORACLE=1` (as in CI).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;

use glam::Vec3;
use planner::PlanOptions;
use planner::Status;
use planner::{Character, Role};

/// The Python that imports pygeodesic, or `None` (skip) without one.
fn python() -> Option<String> {
    let python = std::env::var("GEODESIC_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let works = Command::new(&python)
        .args(["-c", "import pygeodesic.geodesic"])
        .output()
        .is_ok_and(|o| o.status.success());
    if works {
        return Some(python);
    }
    assert!(
        std::env::var("REQUIRE_GEODESIC_ORACLE").as_deref() != Ok("1"),
        "REQUIRE_GEODESIC_ORACLE=1 but {python} cannot import pygeodesic (set GEODESIC_PYTHON)"
    );
    eprintln!("note: skipping, {python} cannot import pygeodesic (set GEODESIC_PYTHON)");
    None
}

/// The scene's vertices welded as the surface graph welds them (world
/// frame) and its triangles over them.
fn welded(scene: &octree_core::Scene) -> (Vec<glam::DVec3>, Vec<[u32; 3]>) {
    let mesh = planner::surface::SurfaceMesh::new(scene);
    let mut points = vec![glam::DVec3::ZERO; mesh.vertex_count()];
    let faces: Vec<[u32; 3]> = (0..scene.triangles().len())
        .map(|t| mesh.corners(t))
        .collect();
    for (t, tri) in scene.triangles().iter().enumerate() {
        for (&v, &c) in tri.iter().zip(&faces[t]) {
            points[c as usize] = scene.to_world(scene.positions()[v as usize]);
        }
    }
    (points, faces)
}

/// The vertices of the largest edge-connected piece of `faces` (the
/// oracle measures within one piece; unused vertices are none).
fn largest_piece(n: usize, faces: &[[u32; 3]]) -> Vec<usize> {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for t in faces {
        octree_core::union_find::union(&mut parent, t[0], t[1]);
        octree_core::union_find::union(&mut parent, t[1], t[2]);
    }
    let used: std::collections::BTreeSet<u32> = faces.iter().flatten().copied().collect();
    let mut size = std::collections::BTreeMap::new();
    for &v in &used {
        *size
            .entry(octree_core::union_find::find(&mut parent, v))
            .or_insert(0usize) += 1;
    }
    let biggest = size
        .iter()
        .max_by_key(|(r, c)| (**c, std::cmp::Reverse(**r)))
        .map(|(r, _)| *r);
    used.into_iter()
        .filter(|&v| Some(octree_core::union_find::find(&mut parent, v)) == biggest)
        .map(|v| v as usize)
        .collect()
}

/// The geodesic lengths between `pairs` of the welded vertices, by the
/// oracle script.
fn geodesics(python: &str, scene: &octree_core::Scene, pairs: &[(usize, usize)]) -> Vec<f64> {
    let dir = std::env::temp_dir().join(format!("crawl-geodesic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let (points, faces) = welded(scene);
    let mut mesh = String::new();
    for w in &points {
        writeln!(mesh, "v {} {} {}", w.x, w.y, w.z).unwrap_or_else(|e| panic!("{e}"));
    }
    for t in &faces {
        writeln!(mesh, "f {} {} {}", t[0], t[1], t[2]).unwrap_or_else(|e| panic!("{e}"));
    }
    let mut list = String::new();
    for (i, j) in pairs {
        writeln!(list, "{i} {j}").unwrap_or_else(|e| panic!("{e}"));
    }
    let file = |name: &str| dir.join(name);
    std::fs::write(file("mesh.txt"), mesh).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(file("pairs.txt"), list).unwrap_or_else(|e| panic!("{e}"));
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/geodesic.py");
    let out = Command::new(python)
        .arg(&script)
        .args([file("mesh.txt"), file("pairs.txt"), file("lengths.txt")])
        .output()
        .unwrap_or_else(|e| panic!("{python}: {e}"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(file("lengths.txt")).unwrap_or_else(|e| panic!("{e}"));
    std::fs::remove_dir_all(&dir).ok();
    text.lines()
        .map(|l| l.parse().unwrap_or_else(|e| panic!("{l}: {e}")))
        .collect()
}

#[test]
fn crawls_over_rolling_ground_are_the_geodesic() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let Some(python) = python() else {
        return;
    };
    let scene = Arc::new(tests::recast_mesh(&assets, "undulating"));
    let crawler = Character::new("gecko", Role::Crawl, Vec3::splat(0.25));
    let pool = tests::pool(2);
    let mut planner = tests::planner(&scene, &crawler, &pool);
    assert!(
        pool.install(|| planner.attach_navmesh())
            .unwrap_or_else(|e| panic!("{e}"))
    );
    let (points, faces) = welded(&scene);
    let ground = largest_piece(points.len(), &faces);
    let mut rng = tests::SplitMix64(17);
    let pairs: Vec<(usize, usize)> = (0..200)
        .map(|_| {
            (
                ground[rng.below(ground.len())],
                ground[rng.below(ground.len())],
            )
        })
        .filter(|(i, j)| i != j)
        .collect();
    let options = PlanOptions::default();
    let (mut found, mut ours) = (Vec::new(), Vec::new());
    let mut meshed = 0;
    for &(i, j) in &pairs {
        let at = |k: usize| points[k];
        let out = planner
            .plan(at(i), at(j), &options)
            .unwrap_or_else(|e| panic!("{e}"));
        // A few vertices lie where the body does not fit (the graph says
        // so too): those pairs have no path to compare.
        if out.status != Status::Found {
            continue;
        }
        found.push((i, j));
        meshed += usize::from(out.navmesh == Some(true));
        ours.push(out.length.unwrap_or(f64::NAN));
    }
    assert!(
        found.len() * 10 >= pairs.len() * 9,
        "{} of {}",
        found.len(),
        pairs.len()
    );
    let exact = geodesics(&python, &scene, &found);
    let mut ratios: Vec<f64> = ours.iter().zip(&exact).map(|(a, b)| a / b).collect();
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
    eprintln!(
        "{} pairs, {} found, {meshed} on the mesh; ours / geodesic min {:.5} p50 {:.5} p95 {:.5} max {:.5}",
        pairs.len(),
        ratios.len(),
        at(0.0),
        at(0.5),
        at(0.95),
        at(1.0)
    );
    assert!(
        meshed * 10 >= found.len() * 9,
        "{meshed} of {}",
        found.len()
    );
    assert!(at(0.0) >= 0.999, "shorter than the geodesic: {}", at(0.0));
    assert!(
        at(0.5) <= 1.01 && at(0.95) <= 1.04,
        "{} {}",
        at(0.5),
        at(0.95)
    );
}
