//! The fuzz targets' seed inputs for `fuzz_inputs.rs`: the shared edge
//! cases, our scenes, profiles, lists and saved octrees, and hand-made API
//! inputs.

use std::path::{Path, PathBuf};

use octree_core::{
    BuildLimits, LoadOptions, Marking, OccupancyParams, TriangleParams, UpAxis, load_slice,
};
use planner::navmesh::WalkerMeshes;
use planner::octree_build::BuildRequest;
use planner::store::{self, StoreHeader};
use planner::{Character, Profiles, Role};

use super::{Input, checks, glb_chunks, glb_from_chunks};

// ---- saved octrees (the layout of `planner::store`) ----

/// Magic, version and body length come before the body.
pub(super) const SAVED_PREFIX: usize = 8 + 4 + 8;

/// The body of a saved octree (between the prefix and the checksum).
pub(super) fn saved_body(file: &[u8]) -> &[u8] {
    &file[SAVED_PREFIX..file.len() - 8]
}

/// Saved octrees of the small sample OBJ, one per build mode, written by
/// `planner::store::save` into a temporary folder and read back; each as
/// two inputs of `checks::saved_octree`: the file (mode byte 0) and its
/// body, which the check seals (mode byte 1), so that mutations of it
/// reach the decoder behind the checksum.
pub(super) fn saved_octree_seeds() -> Vec<Input> {
    let scene = load_slice(
        tests::SAMPLE_OBJ.as_bytes(),
        Path::new("sample.obj"),
        None,
        &LoadOptions::default(),
    )
    .expect("the sample OBJ loads");
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz_inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("create the temporary folder");
    let requests = [
        (
            "triangles",
            BuildRequest::Triangles(TriangleParams::default()),
        ),
        (
            "voxels",
            BuildRequest::Occupancy(OccupancyParams::cell(0.1)),
        ),
        (
            "samples",
            BuildRequest::Occupancy(OccupancyParams {
                marking: Marking::PaperSamples { spacing: None },
                ..OccupancyParams::cell(0.25)
            }),
        ),
        (
            "flight",
            BuildRequest::Flight {
                size: glam::Vec3::new(0.3, 0.2, 0.3),
                refine: 1,
            },
        ),
    ];
    let seeds: Vec<Input> = requests
        .iter()
        .flat_map(|(label, request)| {
            let (_, tree, components) =
                planner::octree_build::run(&scene, request, Some(1), &BuildLimits::default())
                    .expect("the sample builds");
            let header = StoreHeader::new(&scene, UpAxis::Y, request.key());
            let path = dir.join(format!("{label}.octree"));
            // The triangle octree carries a small walker's meshes, so that
            // mutations reach their decoding and checks too.
            let navmesh = (*label == "triangles").then(|| {
                let mut walker = Character::new("w", Role::Walk, glam::Vec3::new(0.2, 0.5, 0.2));
                walker.max_step = 0.05;
                let meshes = WalkerMeshes::build(&scene, &walker).expect("the sample's meshes");
                assert!(meshes.meshes[0].polygon_count() > 0);
                meshes.to_saved()
            });
            store::save(&path, &header, &tree, components.as_ref(), navmesh.as_ref())
                .expect("the octree saves");
            let bytes = std::fs::read(&path).expect("the saved octree reads");
            // The seeds reach the end of the check, and the check's seal is
            // the store's.
            let stored = store::decode(&path, bytes.clone()).expect("the saved octree decodes");
            assert!(stored.octree(100).is_ok(), "{label}");
            assert_eq!(checks::seal_saved(saved_body(&bytes)), bytes, "{label}");
            [
                Input::new(format!("saved {label} octree"), [&[0], &bytes[..]].concat()),
                Input::new(
                    format!("saved {label} octree's body"),
                    [&[1], saved_body(&bytes)].concat(),
                ),
            ]
        })
        .collect();
    std::fs::remove_dir_all(&dir).expect("remove the temporary folder");
    seeds
}

// ---- seeds ----

pub(super) fn project_file(path: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Files under `dir` (recursively, sorted) whose extension is in `exts`.
pub(super) fn files_with(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("list a folder").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            files_with(&path, exts, out);
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e))
        {
            out.push(path);
        }
    }
}

/// The shared edge cases with one of `exts` (none without the shared
/// assets, which `tests::shared_assets` turns into a failure in CI).
pub(super) fn shared_edge_cases(exts: &[&str]) -> Vec<Input> {
    let Some(assets) = tests::shared_assets() else {
        return Vec::new();
    };
    let dir = assets.join("edge-cases");
    let mut paths = Vec::new();
    files_with(&dir, exts, &mut paths);
    assert!(!paths.is_empty(), "no {exts:?} in {}", dir.display());
    paths
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).expect("read a shared edge case");
            let name = p.strip_prefix(&dir).expect("under the folder");
            Input::new(format!("edge case {}", name.display()), bytes)
        })
        .collect()
}

/// Standard base64 with padding (for a glTF data URI).
pub(super) fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = c
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, &b)| n | (u32::from(b) << (16 - 8 * i)));
        for i in 0..4 {
            out.push(if i <= c.len() {
                char::from(ABC[((n >> (18 - 6 * i)) & 63) as usize])
            } else {
                '='
            });
        }
    }
    out
}

/// An API input: `f32` slots and single bytes at their offsets.
pub(super) fn api_input(len: usize, floats: &[(usize, f32)], bytes: &[(usize, u8)]) -> Vec<u8> {
    let mut out = vec![0u8; len];
    for &(slot, v) in floats {
        out[4 * slot..4 * slot + 4].copy_from_slice(&v.to_le_bytes());
    }
    for &(at, b) in bytes {
        out[at] = b;
    }
    out
}

/// Flight API inputs (layout in `checks::flight_api`).
pub(super) fn flight(
    size: [f32; 3],
    start: [f32; 3],
    goal: [f32; 3],
    snap: f32,
    b: [u8; 3],
) -> Vec<u8> {
    let mut floats = vec![(9, snap)];
    for k in 0..3 {
        floats.extend([(k, size[k]), (3 + k, start[k]), (6 + k, goal[k])]);
    }
    api_input(43, &floats, &[(40, b[0]), (41, b[1]), (42, b[2])])
}

/// Surface API inputs (layout in `checks::surface_api`): `role` 1 crawls;
/// `step_slope` is the step in metres and the slope in radians.
pub(super) fn surface(
    role: u8,
    size: [f32; 3],
    step_slope: [f32; 2],
    start_goal: [[f32; 3]; 2],
    snap: f32,
    b: [u8; 2],
) -> Vec<u8> {
    let mut floats = vec![(4, step_slope[0]), (5, step_slope[1]), (12, snap)];
    for k in 0..3 {
        floats.extend([
            (1 + k, size[k]),
            (6 + k, start_goal[0][k]),
            (9 + k, start_goal[1][k]),
        ]);
    }
    api_input(62, &floats, &[(0, role), (60, b[0]), (61, b[1])])
}

/// Navigation-mesh API inputs (layout in `navmesh_check::navmesh_api`): the
/// character's bytes (size, step, slope, snap), start and goal in metres,
/// and extra triangles in metres.
pub(super) fn navmesh_input(
    body: [u8; 6],
    ends: [[f64; 3]; 2],
    triangles: &[[[f64; 3]; 3]],
) -> Vec<u8> {
    let word =
        |v: f64, lo: f64, span: f64| (((v - lo) / span).clamp(0.0, 1.0) * 65535.0).round() as u16;
    let point = |p: [f64; 3]| {
        [
            word(p[0], -1.0, 12.0),
            word(p[1], -1.0, 6.0),
            word(p[2], -1.0, 12.0),
        ]
    };
    let mut out = vec![triangles.len() as u8];
    out.extend_from_slice(&body[..5]);
    for end in ends {
        out.extend(point(end).iter().flat_map(|w| w.to_le_bytes()));
    }
    out.push(body[5]);
    for t in triangles {
        for &c in t {
            out.extend(point(c).iter().flat_map(|w| w.to_le_bytes()));
        }
    }
    out
}

// ---- seeds of each target ----

pub(super) fn scene_gltf_seeds() -> Vec<Input> {
    let mut seeds = shared_edge_cases(&["gltf", "glb"]);
    if let Some(assets) = tests::shared_assets() {
        let cornell = std::fs::read(assets.join("bevy/CornellBox/CornellBox.glb"))
            .expect("read CornellBox.glb");
        seeds.push(Input::new("bevy CornellBox.glb", cornell));
    }
    for name in ["paper_scene1.glb", "paper_scene2.glb"] {
        seeds.push(Input::new(
            name,
            project_file(&format!("assets/scenes/{name}")),
        ));
    }
    let (mut json, bin) = tests::sample_gltf();
    seeds.push(Input::new("sample GLB", tests::glb(&json, &bin)));
    json["buffers"][0]["uri"] =
        format!("data:application/octet-stream;base64,{}", base64(&bin)).into();
    let text = serde_json::to_vec(&json).expect("JSON serialises");
    assert!(
        load_slice(&text, Path::new("f.gltf"), None, &LoadOptions::default()).is_ok(),
        "the data-URI seed loads"
    );
    seeds.push(Input::new("sample glTF with a data URI", text));
    for seed in seeds.iter().filter(|s| s.bytes.starts_with(b"glTF")) {
        if let Some((json, bin)) = glb_chunks(&seed.bytes) {
            // The re-wrapping of mutated JSON chunks writes these files.
            assert_eq!(glb_from_chunks(json, bin), seed.bytes, "{}", seed.label);
        }
    }
    seeds
}

pub(super) fn scene_obj_seeds() -> Vec<Input> {
    let mut seeds = shared_edge_cases(&["obj"]);
    seeds.push(Input::new("sample OBJ", tests::SAMPLE_OBJ));
    seeds
}

pub(super) fn forbidden_seeds() -> Vec<Input> {
    let seeds = vec![
        Input::new("rabbit.txt", project_file("assets/forbidden/rabbit.txt")),
        Input::new(
            "squirrel.txt",
            project_file("assets/forbidden/squirrel.txt"),
        ),
        Input::new(
            "globs",
            "# comment\n  river  \r\ntree-*\nhouse-??\n*\n?\n**\\*\n\n",
        ),
        Input::new("byte-order mark", b"\xEF\xBB\xBFmesh-*-marble\n".as_slice()),
        Input::new("not UTF-8", b"tree\xff\xfe-01\n".as_slice()),
    ];
    seeds
}

pub(super) fn profiles_seeds() -> Vec<Input> {
    let file = project_file("assets/characters.toml");
    // Without a folder `forbidden_file` is refused, so the file as it is
    // stops there; without those lines it parses and reaches the checks.
    let text = std::str::from_utf8(&file).expect("UTF-8");
    let local: String = text
        .lines()
        .filter(|l| !l.starts_with("forbidden_file"))
        .flat_map(|l| [l, "\n"])
        .collect();
    let parsed = Profiles::from_toml(&local, Path::new("f.toml"), None).expect("parses");
    assert!(parsed.names().count() >= 4);
    let seeds = vec![
        Input::new("characters.toml", file),
        Input::new("characters.toml without forbidden_file", local),
    ];
    seeds
}

pub(super) fn scene_edits_seeds() -> Vec<Input> {
    // Mode byte 0: the edits file's text (README's example without its
    // add, which needs a folder, then with it).
    let toml = "[[edit]]\nremove = \"crate\"\n\n[[edit]]\nmove = \"car#2\"\n\
                translation = [1.0, 0.0, 0.0]\nrotation = [0.0, 0.0, 0.0, 1.0]\n";
    let with_add = format!("{toml}\n[[edit]]\nadd = \"crate.glb\"\nname = \"crate\"\n");
    // Mode byte 1: ops of 42 bytes (kind, name index, ten f32s).
    let op = |kind: u8, name: u8, t: [f32; 3], q: [f32; 4], s: [f32; 3]| {
        let mut v = vec![kind, name];
        for x in t.into_iter().chain(q).chain(s) {
            v.extend(x.to_le_bytes());
        }
        v
    };
    let identity = [0.0, 0.0, 0.0, 1.0];
    let half_turn = [0.0, 1.0, 0.0, 0.0];
    let mut ops = vec![1u8];
    ops.extend(op(1, 1, [0.5, 0.0, 0.0], half_turn, [1.0, 2.0, 1.0]));
    ops.extend(op(2, 4, [0.0, 0.0, 3.0], identity, [1.0, 1.0, 1.0]));
    ops.extend(op(0, 2, [0.0; 3], identity, [1.0; 3]));
    ops.extend(op(2, 3, [0.0; 3], identity, [1.0; 3]));
    let mut bad = vec![1u8];
    bad.extend(op(1, 0, [f32::NAN, 0.0, 0.0], identity, [1.0, 0.0, 1.0]));
    bad.extend(op(0, 0, [0.0; 3], identity, [1.0; 3]));
    vec![
        Input::new("edits file", format!("\0{toml}")),
        Input::new("edits file with an add", format!("\0{with_add}")),
        Input::new("move, add, remove, add", ops),
        Input::new("a bad move, then the floor removed", bad),
    ]
}

pub(super) fn flight_api_seeds() -> Vec<Input> {
    let nan = f32::NAN;
    let seeds = vec![
        Input::new("empty", Vec::new()),
        Input::new(
            "eagle, any-angle",
            flight(
                [1.0, 0.5, 1.0],
                [1.0, 4.0, 8.0],
                [8.0, 1.0, 1.0],
                2.0,
                [0, 255, 0],
            ),
        ),
        Input::new(
            "drone, grid, refined twice",
            flight(
                [0.6, 0.25, 0.6],
                [8.0, 4.0, 8.0],
                [1.0, 1.0, 1.0],
                1.0,
                [2, 50, 1],
            ),
        ),
        Input::new(
            "1 mm character (refused by the budget)",
            flight([1e-3; 3], [1.0, 4.0, 8.0], [8.0, 1.0, 1.0], 1.0, [0, 10, 0]),
        ),
        Input::new(
            "character larger than the scene",
            flight([50.0; 3], [5.0; 3], [6.0; 3], 100.0, [1, 10, 0]),
        ),
        Input::new(
            "far, huge and non-finite endpoints",
            flight(
                [0.5; 3],
                [-1e30, 0.0, 0.0],
                [nan, 1.0, 1.0],
                f32::INFINITY,
                [3, 1, 0],
            ),
        ),
        Input::new(
            "non-finite size",
            flight([nan, 1.0, -1.0], [1.0; 3], [2.0; 3], 1.0, [0, 1, 0]),
        ),
        // Round the wedge the two triangles make (local frame): paths of
        // several waypoints for `check_flight`.
        Input::new(
            "30 cm character round the wedge, any-angle",
            flight(
                [0.3; 3],
                [0.0, 1.5, -4.0],
                [0.0, -1.5, -1.0],
                0.5,
                [0, 255, 0],
            ),
        ),
        Input::new(
            "1 m character round the wedge, grid, refined once",
            flight(
                [1.0; 3],
                [0.0, -2.0, 0.0],
                [0.0, 2.0, -4.0],
                0.5,
                [1, 255, 1],
            ),
        ),
    ];
    seeds
}

pub(super) fn surface_api_seeds() -> Vec<Input> {
    let rabbit = [0.3, 0.3, 0.4];
    let across = [[1.0, 0.0, 1.0], [9.0, 0.0, 9.0]];
    let onto_box = [[1.0, 0.0, 1.0], [5.0, 1.0, 5.0]];
    let up_wall = [[1.0, 0.0, 5.0], [10.0, 1.5, 5.0]];
    let seeds = vec![
        Input::new("empty", Vec::new()),
        Input::new(
            "rabbit walks across",
            surface(0, rabbit, [0.1, 0.52], across, 1.0, [255, 0]),
        ),
        Input::new(
            "walker steps onto the box",
            surface(0, rabbit, [1.0, 0.78], onto_box, 0.5, [255, 0]),
        ),
        Input::new(
            "squirrel crawls onto the box",
            surface(1, [0.25; 3], [0.0, 0.0], onto_box, 0.5, [255, 0]),
        ),
        Input::new(
            "crawler up the wall, no partial, small budget",
            surface(1, [0.25; 3], [0.0, 0.0], up_wall, 0.5, [1, 1]),
        ),
        Input::new(
            "walker larger than the box",
            surface(0, [3.0; 3], [0.5, 0.5], across, 2.0, [20, 0]),
        ),
        Input::new(
            "endpoints off the surface",
            surface(
                0,
                rabbit,
                [0.1, 0.52],
                [[-50.0, 3.0, 1e9], [5.0, 0.5, 5.0]],
                0.1,
                [5, 0],
            ),
        ),
    ];
    seeds
}

pub(super) fn navmesh_api_seeds() -> Vec<Input> {
    // 0.6 m across, 1.8 m tall, a 0.3 m step, 45 degrees, 0.5 m snap.
    let walker = [32, 109, 32, 77, 133, 32];
    let across = [[1.0, 0.0, 1.0], [9.0, 0.0, 9.0]];
    let wall = [
        [[5.0, 0.0, 0.0], [5.0, 3.0, 0.0], [5.0, 0.0, 8.0]],
        [[5.0, 3.0, 0.0], [5.0, 3.0, 8.0], [5.0, 0.0, 8.0]],
    ];
    let ramp = [
        [[6.0, 0.0, 2.0], [9.0, 1.0, 2.0], [6.0, 0.0, 5.0]],
        [[9.0, 1.0, 2.0], [9.0, 1.0, 5.0], [6.0, 0.0, 5.0]],
    ];
    vec![
        Input::new("empty", Vec::new()),
        Input::new("walk across the floor", navmesh_input(walker, across, &[])),
        Input::new("round a wall", navmesh_input(walker, across, &wall)),
        Input::new(
            "up a ramp",
            navmesh_input(walker, [[1.0, 0.0, 3.5], [8.5, 0.8, 3.5]], &ramp),
        ),
        Input::new(
            "a tiny walker, no step",
            navmesh_input([0, 10, 0, 0, 50, 2], across, &wall),
        ),
        Input::new(
            "a walker wider than the room",
            navmesh_input([255, 255, 255, 255, 255, 255], across, &ramp),
        ),
    ]
}
