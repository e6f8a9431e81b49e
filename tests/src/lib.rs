//! Helpers for the cross-crate tests: the shared assets, small generated
//! scenes and a seeded random generator.

use std::path::PathBuf;
use std::sync::Arc;

pub mod paper;
pub mod surface_check;

/// The shared asset folder (`SHARED_ASSETS`, else
/// `<workspace>/../shared/assets`), or `None` with a printed note when it is
/// missing. With `REQUIRE_SHARED_ASSETS=1` (as in CI) a missing folder fails
/// the test instead.
#[must_use]
pub fn shared_assets() -> Option<PathBuf> {
    let dir = std::env::var_os("SHARED_ASSETS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/assets"),
        PathBuf::from,
    );
    if dir.join("README.md").is_file() {
        return Some(dir);
    }
    assert!(
        std::env::var("REQUIRE_SHARED_ASSETS").as_deref() != Ok("1"),
        "REQUIRE_SHARED_ASSETS=1 but the shared assets are not at {} (set SHARED_ASSETS)",
        dir.display()
    );
    eprintln!(
        "note: skipping, shared assets not found at {} (set SHARED_ASSETS)",
        dir.display()
    );
    None
}

/// Recast's test mesh `name` (`dungeon`, `nav_test` or `undulating`) from
/// the shared assets folder `assets`, loaded as the command line loads it.
///
/// # Panics
/// When it does not load.
#[must_use]
pub fn recast_mesh(assets: &std::path::Path, name: &str) -> octree_core::Scene {
    let path = assets.join("recast").join(format!("{name}.obj"));
    octree_core::load(&path, &octree_core::LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// A rayon pool of `threads` workers.
///
/// # Panics
/// When it cannot start.
#[must_use]
pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The project's character profiles (`assets/characters.toml`).
///
/// # Panics
/// When the file does not load: the tests that call it expect it to.
#[must_use]
pub fn profiles() -> planner::Profiles {
    planner::Profiles::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/characters.toml"
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The planner of `who` on `scene` as the command line builds it (the
/// default refinement, no saved octree, default limits), on `pool`.
///
/// # Panics
/// When the build fails: the tests that call it expect a planner.
#[must_use]
pub fn planner(
    scene: &Arc<octree_core::Scene>,
    who: &planner::Character,
    pool: &rayon::ThreadPool,
) -> planner::Planner {
    planner::Planner::new(
        Arc::clone(scene),
        octree_core::UpAxis::Y,
        who,
        planner::flight::DEFAULT_REFINE,
        None,
        pool,
        &octree_core::BuildLimits::default(),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", who.name))
}

/// `SplitMix64`: a tiny seeded generator, the same sequence everywhere.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// A GLB file from a JSON document and a binary chunk (both padded here).
#[must_use]
pub fn glb(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(json).expect("JSON serialises");
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    out
}

/// A small but feature-rich glTF document and its binary chunk: a node
/// hierarchy with TRS and matrix transforms, a mirrored instance, indexed
/// triangles (u16 and u32 indices), a strip, a point primitive and a marker.
#[must_use]
pub fn sample_gltf() -> (serde_json::Value, Vec<u8>) {
    let positions: [[f32; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [1.0, 0.0, 1.0],
        [2.0, 0.5, 0.0],
    ];
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let u16_indices: [u16; 6] = [0, 1, 2, 2, 1, 3];
    bin.extend(u16_indices.iter().flat_map(|i| i.to_le_bytes()));
    let u32_indices: [u32; 3] = [1, 3, 4];
    bin.extend(u32_indices.iter().flat_map(|i| i.to_le_bytes()));
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 4]}],
        "nodes": [
            {"name": "root", "translation": [1, 2, 3], "rotation": [0, 0.382_683_43, 0, 0.923_879_5], "children": [1, 2, 3]},
            {"name": "ground", "mesh": 0, "scale": [2, 1, 2]},
            {"name": "ground", "mesh": 1, "matrix": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1]},
            {"mesh": 1},
            {"name": "S", "translation": [0.5, 1, 0.5]}
        ],
        "meshes": [
            {"name": "quad", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]},
            {"primitives": [
                {"attributes": {"POSITION": 0}, "indices": 2},
                {"attributes": {"POSITION": 0}, "mode": 5},
                {"attributes": {"POSITION": 0}, "mode": 0}
            ]}
        ],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 60, "byteStride": 12},
            {"buffer": 0, "byteOffset": 60, "byteLength": 12},
            {"buffer": 0, "byteOffset": 72, "byteLength": 12}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3", "min": [0, 0, 0], "max": [2, 0.5, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5125, "count": 3, "type": "SCALAR"}
        ]
    });
    (json, bin)
}

/// A small OBJ with objects by `o` and `g`, quads, a concave polygon,
/// texture and normal indices, negative indices and a material reference.
pub const SAMPLE_OBJ: &str = "# sample\nmtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 2 0 0\nv 2 0 2\nv 0 0 2\nvt 0 0\nvn 0 1 0\ng floor\nusemtl stone\nf 1/1/1 4/1/1 3/1/1 2/1/1\no pillar\nf -1//1 -2//1 -3//1\ng extra\nf 1 7 6 5 3 4\nl 1 2\nf 2 5 6\n";
