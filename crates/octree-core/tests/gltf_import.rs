//! glTF import: transforms, names, markers, winding, validation errors, on
//! small files generated here.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::{DVec3, Vec3};
use octree_core::{LoadOptions, Scene, SceneError, UpAxis, load_slice};
use serde_json::{Value, json};
use std::path::Path;

/// A unit right triangle in the XZ plane, counter-clockwise seen from +Y.
const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]];

fn bin_of(positions: &[[f32; 3]], indices: &[u16]) -> Vec<u8> {
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    bin
}

/// A document with one triangle mesh (accessor 0 positions, 1 indices) and
/// the given nodes and scene roots.
fn document(nodes: &Value, roots: &[usize]) -> (Value, Vec<u8>) {
    let bin = bin_of(&TRIANGLE, &[0, 1, 2]);
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 0, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ]
    });
    (doc, bin)
}

fn load_glb(doc: &Value, bin: &[u8]) -> Result<Scene, SceneError> {
    let bytes = tests_glb(doc, bin);
    load_slice(&bytes, Path::new("test.glb"), None, &LoadOptions::default())
}

/// The GLB writer of the tests crate is not a dependency of octree-core, so a
/// copy lives here: 12-byte header, JSON chunk, BIN chunk.
fn tests_glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

fn world_triangle(scene: &Scene, t: usize) -> [DVec3; 3] {
    scene.triangle(t).map(|p| scene.to_world(p))
}

fn normal(t: [DVec3; 3]) -> DVec3 {
    (t[1] - t[0]).cross(t[2] - t[0]).normalize()
}

fn assert_close(a: DVec3, b: DVec3) {
    assert!((a - b).length() < 1e-5, "{a} != {b}");
}

#[test]
fn rotated_scaled_mirrored_instances() {
    // Node 0: parent translated by (10, 0, 0) with children 1..3.
    // Node 1: rotated 90 degrees about Y.  Node 2: scaled by 2.
    // Node 3: mirrored in X by a matrix.
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let nodes = json!([
        {"name": "parent", "translation": [10, 0, 0], "children": [1, 2, 3]},
        {"name": "rotated", "mesh": 0, "rotation": [0, s, 0, s]},
        {"name": "scaled", "mesh": 0, "scale": [2, 2, 2]},
        {"name": "mirrored", "mesh": 0,
         "matrix": [-1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]}
    ]);
    let (doc, bin) = document(&nodes, &[0]);
    let scene = load_glb(&doc, &bin).unwrap();
    assert_eq!(scene.triangles().len(), 3);
    let names: Vec<&str> = scene.objects().iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["rotated", "scaled", "mirrored"]);
    // The parent is a named node without a mesh: a marker at its origin.
    assert_eq!(scene.markers().len(), 1);
    assert_close(
        scene.to_world(scene.marker("parent").unwrap().position),
        DVec3::new(10.0, 0.0, 0.0),
    );
    let offset = DVec3::new(10.0, 0.0, 0.0);
    // Rotation by +90 degrees about Y maps (x, y, z) to (z, y, -x).
    let rotated = world_triangle(&scene, 0);
    assert_close(rotated[1], offset + DVec3::new(1.0, 0.0, 0.0));
    assert_close(rotated[2], offset + DVec3::new(0.0, 0.0, -1.0));
    let scaled = world_triangle(&scene, 1);
    assert_close(scaled[1], offset + DVec3::new(0.0, 0.0, 2.0));
    assert_close(scaled[2], offset + DVec3::new(2.0, 0.0, 0.0));
    // Every instance still faces +Y: the mirror flipped the winding back.
    for t in 0..3 {
        assert_close(normal(world_triangle(&scene, t)), DVec3::Y);
    }
    let mirrored = world_triangle(&scene, 2);
    let mut xs: Vec<f64> = mirrored.iter().map(|p| p.x - 10.0).collect();
    xs.sort_by(f64::total_cmp);
    assert_close(DVec3::new(xs[0], xs[1], xs[2]), DVec3::new(-1.0, 0.0, 0.0));
}

#[test]
fn names_fall_back_and_repeat() {
    let nodes = json!([
        {"name": "box", "mesh": 0},
        {"mesh": 0, "children": [2]},
        {"name": "box", "mesh": 0, "translation": [0, 1, 0]},
        {"name": "box", "mesh": 0, "translation": [0, 2, 0]},
        {"name": "S", "translation": [1, 2, 3]},
        {"name": "", "translation": [1, 2, 3]}
    ]);
    let (mut doc, bin) = document(&nodes, &[0, 1, 3, 4, 5]);
    // Mesh name "tri" is used for the unnamed node 1; without it, the index.
    let scene = load_glb(&doc, &bin).unwrap();
    let names: Vec<&str> = scene.objects().iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["box", "tri", "box#2", "box#3"]);
    doc["meshes"][0].as_object_mut().unwrap().remove("name");
    let scene = load_glb(&doc, &bin).unwrap();
    let names: Vec<&str> = scene.objects().iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["box", "object-1", "box#2", "box#3"]);
    // Only the named meshless node is a marker.
    assert_eq!(scene.markers().len(), 1);
    assert_close(
        scene.to_world(scene.marker("S").unwrap().position),
        DVec3::new(1.0, 2.0, 3.0),
    );
    assert_eq!(scene.object_by_name("box#3").map(|o| o.0), Some(3));
}

#[test]
fn up_z_maps_to_y_up() {
    let nodes = json!([{"name": "t", "mesh": 0}, {"name": "M", "translation": [1, 2, 3]}]);
    let (doc, bin) = document(&nodes, &[0, 1]);
    let bytes = tests_glb(&doc, &bin);
    let options = LoadOptions::up(UpAxis::Z);
    let scene = load_slice(&bytes, Path::new("z.glb"), None, &options).unwrap();
    assert_close(
        scene.to_world(scene.marker("M").unwrap().position),
        DVec3::new(1.0, 3.0, -2.0),
    );
    let t = world_triangle(&scene, 0);
    assert_close(t[1], DVec3::new(0.0, 1.0, 0.0));
}

#[test]
fn strips_fans_points_lines() {
    // Five vertices of a zig-zag strip in the XZ plane.
    let positions = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [1.0, 0.0, 1.0],
        [2.0, 0.0, 0.0],
    ];
    let bin = bin_of(&positions, &[]);
    let prim = |mode: u32| json!({"attributes": {"POSITION": 0}, "mode": mode});
    let doc = json!({
        "asset": {"version": "2.0"},
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [prim(5), prim(6), prim(0), prim(1), prim(3)]}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [{"buffer": 0, "byteLength": bin.len()}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3"}]
    });
    let scene = load_glb(&doc, &bin).unwrap();
    // Strip and fan make 3 triangles each; the strip's all face +Y (its
    // alternating winding is corrected). Points and lines are counted.
    assert_eq!(scene.skipped().points, 1);
    assert_eq!(scene.skipped().lines, 2);
    assert_eq!(scene.triangles().len(), 6);
    for t in 0..3 {
        assert_close(normal(world_triangle(&scene, t)), DVec3::Y);
    }
}

#[test]
fn dropped_triangles_are_counted_by_reason() {
    let positions = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [f32::NAN, 0.0, 0.0],
        [2.0, 0.0, 0.0],
    ];
    // Good, NaN corner, repeated index, collinear.
    let indices = [0, 1, 2, 0, 1, 3, 0, 0, 1, 0, 2, 4];
    let bin = bin_of(&positions, &indices);
    let doc = json!({
        "asset": {"version": "2.0"},
        "nodes": [{"name": "n", "mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 60},
            {"buffer": 0, "byteOffset": 60, "byteLength": 24}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}
        ]
    });
    let scene = load_glb(&doc, &bin).unwrap();
    assert_eq!(scene.triangles().len(), 1);
    assert_eq!(scene.dropped().non_finite_vertex, 1);
    assert_eq!(scene.dropped().zero_area, 2);
    // Only the vertices of kept triangles remain; bounds cover them only.
    assert_eq!(scene.positions().len(), 3);
    assert_eq!(scene.bounds().extent(), Vec3::new(1.0, 0.0, 1.0));
    assert_eq!(scene.objects()[0].triangle_count, 1);
}

fn error_of(doc: &Value, bin: &[u8]) -> String {
    match load_glb(doc, bin) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_documents_name_the_element() {
    let nodes = json!([{"name": "a", "mesh": 0}]);
    let (doc, bin) = document(&nodes, &[0]);

    let mut d = doc.clone();
    d["accessors"][0]["count"] = json!(4);
    let e = error_of(&d, &bin);
    assert!(
        e.contains("accessors[0]") && e.contains("do not fit"),
        "{e}"
    );

    let mut d = doc.clone();
    d["accessors"][0]["count"] = json!(u64::MAX);
    let e = error_of(&d, &bin);
    assert!(e.contains("accessors[0]"), "{e}");

    let mut d = doc.clone();
    d["accessors"][1]["count"] = json!(0);
    let e = error_of(&d, &bin);
    assert!(e.contains("no triangles"), "{e}");

    let mut d = doc.clone();
    d["bufferViews"][1]["byteLength"] = json!(1000);
    let e = error_of(&d, &bin);
    assert!(e.contains("bufferViews[1]"), "{e}");

    let mut d = doc.clone();
    d["nodes"][0]["mesh"] = json!(5);
    let e = error_of(&d, &bin);
    assert!(e.contains("nodes[0].mesh"), "{e}");

    let mut d = doc.clone();
    d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let e = error_of(&d, &bin);
    assert!(e.contains("KHR_draco_mesh_compression"), "{e}");

    let mut d = doc.clone();
    d["accessors"][0]["sparse"] = json!({"count": 1, "indices": {"bufferView": 1, "componentType": 5123}, "values": {"bufferView": 0}});
    let e = error_of(&d, &bin);
    assert!(e.contains("sparse"), "{e}");

    let mut d = doc.clone();
    d["accessors"][1]["componentType"] = json!(5126);
    let e = error_of(&d, &bin);
    assert!(e.contains("accessors[1]"), "{e}");

    for uri in [
        "%FF.bin",
        "../outside.bin",
        "/etc/passwd",
        "http://example.com/a.bin",
        "a/../../b.bin",
    ] {
        let mut d = doc.clone();
        d["buffers"][0]["uri"] = json!(uri);
        let e = error_of(&d, &bin);
        assert!(e.contains("buffers[0].uri"), "{uri}: {e}");
    }

    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,!!!");
    let e = error_of(&d, &bin);
    assert!(e.contains("base64"), "{e}");

    let mut d = doc;
    d["nodes"][0]["children"] = json!([0]);
    let e = error_of(&d, &bin);
    assert!(e.contains("reached twice"), "{e}");
}

#[test]
fn data_uri_buffers_load() {
    use base64_encode as enc;
    let nodes = json!([{"name": "a", "mesh": 0}]);
    let (mut doc, bin) = document(&nodes, &[0]);
    doc["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        enc(&bin)
    ));
    let bytes = serde_json::to_vec(&doc).unwrap();
    let scene = load_slice(&bytes, Path::new("a.gltf"), None, &LoadOptions::default()).unwrap();
    assert_eq!(scene.triangles().len(), 1);
}

/// Standard base64 with padding (a few lines beat a dev-dependency).
fn base64_encode(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn glb_container_errors() {
    let nodes = json!([{"name": "a", "mesh": 0}]);
    let (doc, bin) = document(&nodes, &[0]);
    let good = tests_glb(&doc, &bin);
    let load = |bytes: &[u8]| load_slice(bytes, Path::new("c.glb"), None, &LoadOptions::default());
    assert!(load(&good).is_ok());
    let e = load(&good[..good.len() - 4]).unwrap_err().to_string();
    assert!(e.contains("truncated"), "{e}");
    let mut lying = good.clone();
    lying[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = load(&lying).unwrap_err().to_string();
    assert!(e.contains("chunk 0"), "{e}");
    let e = load(&good[..10]).unwrap_err().to_string();
    assert!(e.contains("header"), "{e}");
}

#[test]
fn a_raised_cancel_flag_stops_the_load() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let (doc, bin) = document(&json!([{"name": "a", "mesh": 0}]), &[0]);
    let bytes = tests_glb(&doc, &bin);
    let flag = Arc::new(AtomicBool::new(false));
    let options = LoadOptions {
        cancel: Some(Arc::clone(&flag)),
        ..LoadOptions::default()
    };
    let path = Path::new("c.glb");
    assert_eq!(
        load_slice(&bytes, path, None, &options)
            .unwrap()
            .triangles()
            .len(),
        1
    );
    flag.store(true, Ordering::Relaxed);
    let e = load_slice(&bytes, path, None, &options).unwrap_err();
    assert!(matches!(e, SceneError::Cancelled { .. }), "{e:?}");
    assert!(e.to_string().starts_with("c.glb: "), "{e}");
}
