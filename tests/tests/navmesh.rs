//! The walker's navigation mesh on Recast's dungeon against Recast and
//! Detour themselves: the same polygon mesh as Recast's published build
//! (`../shared/peers/results/final/recast.jsonl`: polygons, vertices and
//! detail triangles), and Detour's answers row by row
//! (`../shared/assets/recast/detour_dungeon.csv`): every row Detour
//! completes is found, none it leaves partial is, and the lengths agree.

use glam::DVec3;
use octree_core::{LoadOptions, UpAxis, load};
use planner::character::Profiles;
use planner::forbidden::ForbiddenSet;
use planner::navmesh::WalkMesh;
use planner::outcome::Status;

#[test]
fn dungeon_mesh_and_paths_match_recast_and_detour() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let recast = assets.join("recast");
    let options = LoadOptions {
        up: UpAxis::Y,
        cancel: None,
    };
    let scene = load(recast.join("dungeon.obj"), &options).unwrap_or_else(|e| panic!("{e}"));
    let profiles = Profiles::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/characters.toml"
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let agent = profiles.get("recast-agent").unwrap();
    let mesh = WalkMesh::build(&scene, agent, &ForbiddenSet::resolve(&scene, &[]))
        .unwrap_or_else(|e| panic!("{e}"));
    // Recast's own build of the same mesh with the same agent.
    let published = assets.join("../peers/results/final/recast.jsonl");
    let text = std::fs::read_to_string(&published)
        .unwrap_or_else(|e| panic!("{}: {e}", published.display()));
    let peer: serde_json::Value = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|v| v["mesh"] == "dungeon" && v["recast_lib"] == "source")
        .expect("a dungeon line");
    let stats = mesh.stats();
    let count = |key: &str| peer[key].as_u64().unwrap() as usize;
    assert_eq!(stats.polygons, count("polys"), "{stats:?}");
    assert_eq!(stats.vertices, count("poly_verts"), "{stats:?}");
    assert_eq!(stats.detail_triangles, count("detail_tris"), "{stats:?}");

    let rows = std::fs::read_to_string(recast.join("detour_dungeon.csv")).unwrap();
    let mut ratios = Vec::new();
    let (mut complete, mut partial) = (0, 0);
    for line in rows
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let f: Vec<&str> = line.split(',').collect();
        let n: Vec<f64> = f[..6].iter().map(|x| x.parse().unwrap()).collect();
        let start = scene.to_local(DVec3::new(n[0], n[1], n[2]));
        let goal = scene.to_local(DVec3::new(n[3], n[4], n[5]));
        let path = mesh.find_path(start, goal, 1.0, 4096);
        match f[6] {
            "complete" => {
                complete += 1;
                assert_eq!(path.status, Status::Found, "{line}: {path:?}");
                ratios.push(path.length.unwrap() / f[7].parse::<f64>().unwrap());
            }
            "partial" => {
                partial += 1;
                // Detour's partial answer: the goal is on another island.
                assert_eq!(path.status, Status::Unreachable, "{line}: {path:?}");
            }
            other => panic!("{line}: status {other}"),
        }
    }
    assert_eq!((complete, partial), (8153, 1847));
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
    // Our search picks the polygons by the points where the line to the
    // goal crosses their edges, Detour's by edge midpoints: the same mesh,
    // sometimes another corridor.
    assert!((at(0.5) - 1.0).abs() < 1e-3, "median {}", at(0.5));
    assert!(
        at(0.95) < 1.01 && at(0.05) > 0.99,
        "{} {}",
        at(0.05),
        at(0.95)
    );
    assert!(
        ratios[0] > 0.95 && at(1.0) < 1.1,
        "{} {}",
        ratios[0],
        at(1.0)
    );
}
