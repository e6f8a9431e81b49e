//! Grid A* reproduces the Moving AI 3D benchmark's optimal lengths. In an
//! optimised build (as `scripts/test.sh` runs it, the `ci` profile): every
//! problem of Simple and Complex and 20 evenly spread problems of each
//! other map (`MOVINGAI_PROBLEMS=N` or `all` for more). Unoptimised,
//! smaller spreads of the same files.

use octree_core::octree::Adjacency;
use planner::movingai::{OctreeRun, VoxelMap, grid_astar, load_scenarios, run_octree, spread};

fn check(map: &str, count: Option<usize>) {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let dir = assets.join("movingai");
    let voxels = VoxelMap::load(dir.join("maps").join(map)).unwrap_or_else(|e| panic!("{e}"));
    let problems = load_scenarios(dir.join("scenarios").join(format!("{map}.3dscen")))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(problems.len(), 10_000, "{map}");
    for p in spread(&problems, count) {
        let got = grid_astar(&voxels, p.start, p.goal).length;
        let got = got.unwrap_or_else(|| panic!("{map}: {p:?} unsolved"));
        assert!(
            (got - p.optimal).abs() <= 1e-6 * p.optimal,
            "{map}: {p:?}: length {got}"
        );
    }
}

/// Optimised builds (`scripts/test.sh` uses the `ci` profile) run the
/// full-size checks.
fn release() -> bool {
    cfg!(optimized)
}

#[test]
fn simple_all_problems() {
    check("Simple.3dmap", if release() { None } else { Some(500) });
}

#[test]
fn complex_all_problems() {
    check("Complex.3dmap", if release() { None } else { Some(100) });
}

/// Problems per Warframe map: `MOVINGAI_PROBLEMS` if set (a count, or
/// `all`), else 20 optimised and 3 otherwise. Grid A* on 1,000 of each
/// takes minutes, so the default stays small.
fn warframe_problems() -> Option<usize> {
    match std::env::var("MOVINGAI_PROBLEMS") {
        Ok(v) if v == "all" => None,
        Ok(v) => Some(
            v.parse()
                .unwrap_or_else(|_| panic!("MOVINGAI_PROBLEMS={v:?}: expected a count or `all`")),
        ),
        Err(_) => Some(if release() { 20 } else { 3 }),
    }
}

#[test]
fn warframe_maps_spread_problems() {
    let count = warframe_problems();
    assert_ne!(count, Some(0), "MOVINGAI_PROBLEMS=0 checks nothing");
    for map in ["A1.3dmap", "BC1.3dmap", "DA1.3dmap", "EB1.3dmap"] {
        check(map, count);
    }
}

/// The flight planner's own paths: weight 1, no grid bound.
fn plain(adjacency: Adjacency) -> OctreeRun {
    OctreeRun {
        adjacency,
        heuristic_weight: 1.0,
        grid_bound: false,
    }
}

#[test]
fn octree_mode_paths_are_shorter_and_never_enter_blocked_voxels() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let dir = assets.join("movingai");
    for (map, count) in [("Simple.3dmap", 200), ("Complex.3dmap", 50)] {
        let voxels = VoxelMap::load(dir.join("maps").join(map)).unwrap_or_else(|e| panic!("{e}"));
        let problems = load_scenarios(dir.join("scenarios").join(format!("{map}.3dscen")))
            .unwrap_or_else(|e| panic!("{e}"));
        let count = if release() { count } else { count / 10 };
        let sample = spread(&problems, Some(count));
        for adjacency in [Adjacency::Face, Adjacency::All] {
            let report = run_octree(&voxels, &sample, 0.0, &plain(adjacency)).unwrap();
            assert_eq!(report.solved, count, "{map} {adjacency:?}: {report:?}");
            // Unsolved or entering a blocked voxel would count here.
            assert_eq!(report.mismatches, 0, "{map} {adjacency:?}: {report:?}");
            // Any-angle paths beat the 26-connected grid optimum on average
            // and (after tightening) on every problem of these samples but
            // one: with edge and corner steps, Simple's problem 5,000
            // (56,80,49 to 46,80,59) enters the goal's big leaf at a
            // block's corner and goes round the block's far side (1.034;
            // 0.917 across faces only). A leaf keeps the entry point it
            // closed with; removing such wrong-side detours is issue 17's.
            assert!(report.mean_ratio < 0.95, "{map} {adjacency:?}: {report:?}");
            let bound = if (map, adjacency) == ("Simple.3dmap", Adjacency::All) {
                1.04
            } else {
                1.0
            };
            assert!(report.max_ratio < bound, "{map} {adjacency:?}: {report:?}");
        }
    }
}

/// Four Complex problems whose octree paths clipped a blocked voxel's
/// corner by 3-9e-9 voxel when the line of sight let a blocked leaf pass
/// for a stretch under 1e-9 of the segment's parameter (found by the exact
/// voxel walk); the tolerance is a length now, and none may clip.
#[test]
fn octree_paths_that_clipped_corners_no_longer_do() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let dir = assets.join("movingai");
    let voxels =
        VoxelMap::load(dir.join("maps").join("Complex.3dmap")).unwrap_or_else(|e| panic!("{e}"));
    let problems = load_scenarios(dir.join("scenarios").join("Complex.3dmap.3dscen"))
        .unwrap_or_else(|e| panic!("{e}"));
    let pick = |start: [u32; 3], goal: [u32; 3]| {
        problems
            .iter()
            .find(|p| p.start == start && p.goal == goal)
            .copied()
            .unwrap_or_else(|| panic!("{start:?} -> {goal:?} not in the file"))
    };
    for (adjacency, ends) in [
        (Adjacency::Face, vec![([156, 85, 130], [64, 52, 66])]),
        (
            Adjacency::All,
            vec![
                ([128, 91, 101], [158, 86, 136]),
                ([160, 76, 139], [93, 75, 97]),
                ([110, 97, 128], [69, 58, 79]),
            ],
        ),
    ] {
        let sample: Vec<_> = ends.iter().map(|&(s, g)| pick(s, g)).collect();
        let report = run_octree(&voxels, &sample, 0.0, &plain(adjacency)).unwrap();
        assert_eq!(report.solved, sample.len(), "{adjacency:?}: {report:?}");
        assert_eq!(report.mismatches, 0, "{adjacency:?}: {report:?}");
    }
}

/// With the grid bound (the command line's default), every path of a
/// spread of Simple's problems is at most the file's optimum, and the
/// worst of all 10,000 without it (45 69 47 to 56 71 59: round a hollow
/// column on the longer side, 1.032) comes out below it.
#[test]
fn grid_bound_holds_paths_to_the_optimum() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let dir = assets.join("movingai");
    let voxels =
        VoxelMap::load(dir.join("maps").join("Simple.3dmap")).unwrap_or_else(|e| panic!("{e}"));
    let problems = load_scenarios(dir.join("scenarios").join("Simple.3dmap.3dscen"))
        .unwrap_or_else(|e| panic!("{e}"));
    let worst: Vec<_> = problems
        .iter()
        .filter(|p| p.start == [45, 69, 47] && p.goal == [56, 71, 59])
        .copied()
        .collect();
    assert_eq!(worst.len(), 1);
    let unbounded = OctreeRun {
        grid_bound: false,
        ..OctreeRun::default()
    };
    let before = run_octree(&voxels, &worst, 0.0, &unbounded).unwrap();
    assert!(before.max_ratio > 1.01, "{before:?}");
    let after = run_octree(&voxels, &worst, 0.0, &OctreeRun::default()).unwrap();
    assert_eq!(
        (after.grid_checks, after.grid_replaced),
        (1, 1),
        "{after:?}"
    );
    assert!(after.max_ratio <= 1.0 + 1e-6, "{after:?}");
    assert_eq!(after.mismatches, 0, "{after:?}");
    let count = if release() { 1000 } else { 100 };
    let sample = spread(&problems, Some(count));
    let report = run_octree(&voxels, &sample, 0.0, &OctreeRun::default()).unwrap();
    assert_eq!((report.solved, report.mismatches), (count, 0), "{report:?}");
    assert!(report.max_ratio <= 1.0 + 1e-6, "{report:?}");
    assert!(report.grid_checks > 0, "{report:?}");
}
