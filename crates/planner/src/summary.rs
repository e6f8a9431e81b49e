//! A serialisable summary of an imported scene (`planner info`).

use std::collections::BTreeMap;

use octree_core::{Scene, UpAxis};
use serde::Serialize;

/// World-space bounds, `min` and `max` corners in metres.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bounds {
    /// Smallest corner.
    pub min: [f64; 3],
    /// Largest corner.
    pub max: [f64; 3],
}

/// A named point of the scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MarkerSummary {
    /// Marker name.
    pub name: String,
    /// World position in metres.
    pub position: [f64; 3],
}

/// What `planner info --json` prints. Positions are world coordinates (the
/// scene's origin added back), Y up, metres.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneSummary {
    /// The scene file as given.
    pub file: String,
    /// Up axis of the file (`"y"` or `"z"`).
    pub up: &'static str,
    /// Kept triangles.
    pub triangles: usize,
    /// Kept vertices (before welding).
    pub vertices: usize,
    /// Dropped triangles by reason (`non_finite_vertex`, `zero_area`).
    pub dropped_triangles: BTreeMap<&'static str, usize>,
    /// Skipped primitives by kind (`points`, `lines`, `without_positions`,
    /// `non_finite_markers`).
    pub skipped_primitives: BTreeMap<&'static str, usize>,
    /// Number of objects.
    pub objects: usize,
    /// Object names, by object id.
    pub object_names: Vec<String>,
    /// Named points (glTF nodes without a mesh).
    pub markers: Vec<MarkerSummary>,
    /// Bounds of the kept triangles.
    pub bounds: Bounds,
    /// The scene's length tolerance in metres.
    pub eps: f64,
    /// Time to read and validate the file, in milliseconds.
    pub load_ms: f64,
}

impl SceneSummary {
    /// Summarises `scene`, loaded from `file` in `load_ms` milliseconds.
    #[must_use]
    pub fn new(scene: &Scene, file: &str, up: UpAxis, load_ms: f64) -> Self {
        let b = scene.world_bounds();
        let skipped = scene.skipped();
        Self {
            file: file.to_owned(),
            up: match up {
                UpAxis::Y => "y",
                UpAxis::Z => "z",
            },
            triangles: scene.triangles().len(),
            vertices: scene.positions().len(),
            dropped_triangles: scene.dropped().by_reason().into_iter().collect(),
            skipped_primitives: [
                ("points", skipped.points),
                ("lines", skipped.lines),
                ("without_positions", skipped.without_positions),
                ("non_finite_markers", skipped.non_finite_markers),
            ]
            .into_iter()
            .collect(),
            objects: scene.objects().len(),
            object_names: scene.objects().iter().map(|o| o.name.clone()).collect(),
            markers: scene
                .markers()
                .iter()
                .map(|m| MarkerSummary {
                    name: m.name.clone(),
                    position: scene.to_world(m.position).to_array(),
                })
                .collect(),
            bounds: Bounds {
                min: b.min.to_array(),
                max: b.max.to_array(),
            },
            eps: f64::from(scene.eps()),
            load_ms,
        }
    }
}
