//! Path export by file extension: `.json` (the whole answer), `.csv`
//! (`x,y,z,t`) and `.gltf` / `.glb` (the path as a line strip and a box of
//! the character's size, named after it, animated along the path at its
//! speed and turned to face the direction of travel).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine;
use glam::{DVec3, Mat3, Quat, Vec3};
use serde::Serialize;
use serde_json::json;

use crate::character::Character;
use crate::plan::PlanOutput;

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// An extension this exporter does not write.
    #[error("{path}: unknown extension (write .json, .csv, .gltf or .glb)", path = path.display())]
    Extension {
        /// The file.
        path: PathBuf,
    },
    /// No path to animate.
    #[error("{path}: no path to write as glTF (status {status})", path = path.display())]
    NoPath {
        /// The file.
        path: PathBuf,
        /// The plan's status.
        status: crate::outcome::Status,
    },
    /// Writing failed.
    #[error("{path}: cannot write: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

/// The formats, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.json`.
    Json,
    /// `.csv`.
    Csv,
    /// `.gltf` (JSON with the buffer embedded as a data URI).
    Gltf,
    /// `.glb`.
    Glb,
}

impl Format {
    /// The format `path`'s extension names.
    ///
    /// # Errors
    /// [`ExportError::Extension`] for any other extension.
    pub fn of(path: &Path) -> Result<Self, ExportError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("json") => Ok(Self::Json),
            Some("csv") => Ok(Self::Csv),
            Some("gltf") => Ok(Self::Gltf),
            Some("glb") => Ok(Self::Glb),
            _ => Err(ExportError::Extension {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Writes `plan` to `path` in the format its extension names; `report` is
/// what the `.json` file holds (the plan and its timings).
///
/// # Errors
/// An unknown extension, a glTF export without a path, or a write error.
pub fn write(
    path: &Path,
    plan: &PlanOutput,
    character: &Character,
    report: &impl Serialize,
) -> Result<(), ExportError> {
    let bytes = match Format::of(path)? {
        Format::Json => {
            let mut text = serde_json::to_string_pretty(report).unwrap_or_default();
            text.push('\n');
            text.into_bytes()
        }
        Format::Csv => csv(plan, character.speed).into_bytes(),
        format @ (Format::Gltf | Format::Glb) => gltf(plan, character, format == Format::Glb)
            .ok_or_else(|| ExportError::NoPath {
                path: path.to_path_buf(),
                status: plan.status,
            })?,
    };
    std::fs::write(path, bytes).map_err(|source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Time at each waypoint at `speed` m/s, from 0.
fn times(points: &[DVec3], speed: f32) -> Vec<f64> {
    let speed = f64::from(speed);
    let mut t = 0.0;
    let mut out = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            t += points[i - 1].distance(*p) / speed;
        }
        out.push(t);
    }
    out
}

/// The CSV text: a header and one `x,y,z,t` line a waypoint (`t` in
/// seconds at the character's speed).
#[must_use]
pub fn csv(plan: &PlanOutput, speed: f32) -> String {
    let points: Vec<DVec3> = plan.waypoints.iter().map(|&p| DVec3::from(p)).collect();
    let mut out = String::from("x,y,z,t\n");
    for (p, t) in points.iter().zip(times(&points, speed)) {
        let _ = writeln!(out, "{},{},{},{t}", p.x, p.y, p.z);
    }
    out
}

/// The rotation that turns a node's forward (+Z) to `dir`, keeping its up
/// (+Y) as close to the world's up as possible; the identity for a zero
/// (or non-finite) direction.
fn facing(dir: DVec3) -> Quat {
    let Some(f) = dir.try_normalize() else {
        return Quat::IDENTITY;
    };
    let up = if f.y.abs() > 0.999 {
        DVec3::Z
    } else {
        DVec3::Y
    };
    let right = up.cross(f).normalize();
    let m = Mat3::from_cols(right.as_vec3(), f.cross(right).as_vec3(), f.as_vec3());
    Quat::from_mat3(&m).normalize()
}

/// Little-endian bytes of `values`.
fn f32_bytes(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// The glTF document (JSON and binary buffer) of `plan`, or `None` when it
/// has fewer than two distinct waypoints. `binary` gives GLB bytes, else
/// JSON with the buffer as a base64 data URI.
#[must_use]
#[expect(
    clippy::too_many_lines,
    reason = "one glTF document, laid out in order"
)]
pub fn gltf(plan: &PlanOutput, character: &Character, binary: bool) -> Option<Vec<u8>> {
    let mut points: Vec<DVec3> = Vec::new();
    for &p in &plan.waypoints {
        let p = DVec3::from(p);
        if points.last().is_none_or(|q| q.distance(p) > 1e-9) {
            points.push(p);
        }
    }
    if points.len() < 2 {
        return None;
    }
    let n = points.len();
    let times = times(&points, character.speed);
    // Positions relative to the first point, which the `origin` node holds
    // in full precision: world coordinates far from zero lose centimetres
    // in `f32`, offsets along a path do not.
    let origin = points[0];
    let positions: Vec<Vec3> = points.iter().map(|p| (*p - origin).as_vec3()).collect();
    let rotations: Vec<Quat> = points.windows(2).map(|w| facing(w[1] - w[0])).collect();
    let (pmin, pmax) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let half = character.half_extents();
    let corners: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { -half.x } else { half.x },
                if i & 2 == 0 { -half.y } else { half.y },
                if i & 4 == 0 { -half.z } else { half.z },
            )
        })
        .collect();
    // Two triangles a face, counter-clockwise seen from outside.
    let indices: [u16; 36] = [
        0, 2, 1, 1, 2, 3, // -z
        4, 5, 6, 5, 7, 6, // +z
        0, 1, 4, 1, 5, 4, // -y
        2, 6, 3, 3, 6, 7, // +y
        0, 4, 2, 2, 4, 6, // -x
        1, 3, 5, 3, 7, 5, // +x
    ];
    // Buffer views, each 4-byte aligned.
    let views: Vec<Vec<u8>> = vec![
        f32_bytes(positions.iter().flat_map(Vec3::to_array)),
        f32_bytes(times.iter().map(|&t| t as f32)),
        f32_bytes(rotations.iter().flat_map(Quat::to_array)),
        f32_bytes(corners.iter().flat_map(Vec3::to_array)),
        indices.iter().flat_map(|i| i.to_le_bytes()).collect(),
        // The translation keys: the same points, in a view of their own
        // (a vertex-buffer view may not also feed an animation).
        f32_bytes(positions.iter().flat_map(Vec3::to_array)),
    ];
    let mut buffer = Vec::new();
    let mut view_json = Vec::new();
    for (i, v) in views.iter().enumerate() {
        let mut view = json!({"buffer": 0, "byteOffset": buffer.len(), "byteLength": v.len()});
        match i {
            0 | 3 => view["target"] = json!(34962),
            4 => view["target"] = json!(34963),
            _ => {}
        }
        view_json.push(view);
        buffer.extend(v);
        while buffer.len() % 4 != 0 {
            buffer.push(0);
        }
    }
    let last_t = times[n - 1] as f32;
    let second_last_t = times[n - 2] as f32;
    let accessors = json!([
        {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
         "min": pmin.to_array(), "max": pmax.to_array()},
        {"bufferView": 1, "componentType": 5126, "count": n, "type": "SCALAR",
         "min": [0.0], "max": [last_t]},
        {"bufferView": 1, "componentType": 5126, "count": n - 1, "type": "SCALAR",
         "min": [0.0], "max": [second_last_t]},
        {"bufferView": 2, "componentType": 5126, "count": n - 1, "type": "VEC4"},
        {"bufferView": 3, "componentType": 5126, "count": 8, "type": "VEC3",
         "min": (-half).to_array(), "max": half.to_array()},
        {"bufferView": 4, "componentType": 5123, "count": 36, "type": "SCALAR"},
        {"bufferView": 5, "componentType": 5126, "count": n, "type": "VEC3"},
    ]);
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": concat!("octree planner ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"name": "planned path", "nodes": [2]}],
        "nodes": [
            {"name": "path", "mesh": 0},
            {"name": character.name, "mesh": 1,
             "translation": positions[0].to_array(), "rotation": rotations[0].to_array()},
            {"name": "origin", "translation": origin.to_array(), "children": [0, 1]},
        ],
        "materials": [
            {"name": "path", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.1, 0.6, 1.0],
             "metallicFactor": 0.0, "roughnessFactor": 1.0}},
            {"name": "character", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.7, 0.1, 1.0],
             "metallicFactor": 0.0, "roughnessFactor": 0.8}},
        ],
        "meshes": [
            {"name": "path", "primitives": [{"attributes": {"POSITION": 0}, "mode": 3, "material": 0}]},
            {"name": format!("{} box", character.name),
             "primitives": [{"attributes": {"POSITION": 4}, "indices": 5, "mode": 4, "material": 1}]},
        ],
        "animations": [{
            "name": format!("{} along the path", character.name),
            "samplers": [
                {"input": 1, "output": 6, "interpolation": "LINEAR"},
                {"input": 2, "output": 3, "interpolation": "STEP"},
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 1, "path": "translation"}},
                {"sampler": 1, "target": {"node": 1, "path": "rotation"}},
            ],
        }],
        "accessors": accessors,
        "bufferViews": view_json,
        "buffers": [{"byteLength": buffer.len()}],
        "extras": {"status": plan.status.as_str(), "length": plan.length, "speed": character.speed},
    });
    if !binary {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&buffer)
        );
        doc["buffers"][0]["uri"] = json!(uri);
        let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
        text.push('\n');
        return Some(text.into_bytes());
    }
    let mut json_bytes = serde_json::to_vec(&doc).unwrap_or_default();
    while !json_bytes.len().is_multiple_of(4) {
        json_bytes.push(b' ');
    }
    let total = 12 + 8 + json_bytes.len() + 8 + buffer.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json_bytes.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json_bytes);
    out.extend((buffer.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(buffer);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn facing_turns_forward_to_the_direction() {
        for d in [
            Vec3::X,
            Vec3::NEG_Z,
            Vec3::new(1.0, 2.0, -3.0),
            Vec3::Y,
            Vec3::NEG_Y,
        ] {
            let q = facing(d.as_dvec3());
            assert!((q * Vec3::Z).distance(d.normalize()) < 1e-5, "{d}");
            assert!((q.length() - 1.0).abs() < 1e-6);
        }
        // Level flight keeps the node upright.
        assert!((facing(DVec3::new(1.0, 0.0, 1.0)) * Vec3::Y).distance(Vec3::Y) < 1e-5);
        // No direction, no turn (never a NaN rotation).
        assert_eq!(facing(DVec3::ZERO), Quat::IDENTITY);
        assert_eq!(facing(DVec3::splat(f64::NAN)), Quat::IDENTITY);
    }

    /// A path 10 km from the scene's origin with centimetre steps: in
    /// `f32` world coordinates the steps would round away (and the
    /// rotations become NaN); offsets from the `origin` node keep them.
    #[test]
    fn a_path_far_from_the_origin_keeps_its_centimetres() {
        let base = DVec3::new(1.0e4, 2.0, -1.0e4);
        let steps = [
            DVec3::ZERO,
            DVec3::new(0.01, 0.0, 0.0),
            DVec3::new(0.01, 0.0, 0.013),
        ];
        let waypoints: Vec<[f64; 3]> = steps.iter().map(|s| (base + *s).to_array()).collect();
        let plan = PlanOutput {
            character: "c".to_owned(),
            role: crate::character::Role::Fly,
            status: crate::outcome::Status::Found,
            reason: None,
            length: Some(0.023),
            plan_ms: 0.0,
            validate_ms: 0.0,
            expanded: 0,
            los_tests: 0,
            start: waypoints[0],
            goal: waypoints[2],
            start_snapped: false,
            goal_snapped: false,
            snap_distance: 0.0,
            waypoint_objects: vec![None; 3],
            waypoint_leaves: vec![String::new(); 3],
            waypoints,
            validated: Some(crate::plan::CHECK_SWEPT_BOX),
            navmesh: None,
        };
        let character = Character::new("c", crate::character::Role::Fly, Vec3::splat(0.1));
        let text = gltf(&plan, &character, false).expect("two distinct points");
        let doc: serde_json::Value = serde_json::from_slice(&text).expect("JSON");
        let origin = &doc["nodes"][2];
        assert_eq!(origin["name"], "origin");
        assert_eq!(origin["children"], json!([0, 1]));
        let at: Vec<f64> = (0..3)
            .map(|a| origin["translation"][a].as_f64().expect("a number"))
            .collect();
        assert_eq!(DVec3::from_slice(&at), base);
        let uri = doc["buffers"][0]["uri"].as_str().expect("a data URI");
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(uri.split_once("base64,").expect("base64").1)
            .expect("base64 data");
        let floats: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        // View 0: the line's positions; view 2 (after 3 times): rotations.
        for (i, s) in steps.iter().enumerate() {
            let p = Vec3::from_slice(&floats[3 * i..3 * i + 3]).as_dvec3();
            assert!(p.distance(*s) < 1e-7, "{p} vs {s}");
        }
        let rotations = &floats[9 + 3..9 + 3 + 8];
        assert!(rotations.iter().all(|r| r.is_finite()), "{rotations:?}");
        let q = Quat::from_slice(&rotations[4..8]);
        assert!((q * Vec3::Z).distance(Vec3::Z) < 1e-6, "{q}");
    }
}
