//! The validated scene: a triangle soup with named objects and markers.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use glam::{DVec3, Vec3};

use crate::error::SceneError;
use crate::geometry::{Aabb, DAabb};

mod builder;
mod diff;
mod edit;

pub use builder::SceneBuilder;
pub use diff::SceneDiff;
pub use edit::{EditError, Placement, SceneEdit};

/// Index of an object in [`Scene::objects`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ObjectId(pub u32);

impl ObjectId {
    /// The index as a `usize`.
    #[must_use]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Which file axis points up. The scene is always Y up; a Z-up file's
/// `(x, y, z)` becomes `(x, z, -y)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UpAxis {
    /// The file is Y up (glTF's convention): coordinates are kept.
    #[default]
    Y,
    /// The file is Z up: `(x, y, z)` maps to `(x, z, -y)`.
    Z,
}

impl UpAxis {
    /// Maps a point from the file's frame into the scene's Y-up frame.
    #[must_use]
    pub fn to_y_up(self, p: DVec3) -> DVec3 {
        match self {
            Self::Y => p,
            Self::Z => DVec3::new(p.x, p.z, -p.y),
        }
    }
}

/// Options for every importer.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// Up axis of the file.
    pub up: UpAxis,
    /// Set to `true` (from another thread) to stop the load with
    /// [`SceneError::Cancelled`]; checked per glTF node and primitive, per
    /// 4,096 lines, 64 KiB and 65,536 faces of OBJ, and between the
    /// scene's validation passes. (`tobj` gathers an OBJ's faces after its
    /// last line without a check: about a third of an OBJ load.)
    pub cancel: Option<Arc<AtomicBool>>,
}

impl LoadOptions {
    /// Options for a file whose up axis is `up`.
    #[must_use]
    pub fn up(up: UpAxis) -> Self {
        Self { up, cancel: None }
    }

    /// [`SceneError::Cancelled`] naming `path` once the cancel flag is set.
    pub(crate) fn check_cancel(&self, path: &Path) -> Result<(), SceneError> {
        check_cancel(self.cancel.as_deref(), path)
    }
}

/// [`SceneError::Cancelled`] naming `path` once `flag` is set.
fn check_cancel(flag: Option<&AtomicBool>, path: &Path) -> Result<(), SceneError> {
    if flag.is_some_and(|c| c.load(Ordering::Relaxed)) {
        Err(SceneError::Cancelled {
            path: path.to_path_buf(),
        })
    } else {
        Ok(())
    }
}

/// One named object of the scene (a glTF node with a mesh, an OBJ `o`/`g`).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneObject {
    /// Unique name (repeated names get `#2`, `#3`, ...).
    pub name: String,
    /// Number of kept triangles.
    pub triangle_count: u32,
    /// Bounds of its kept triangles in the local frame, `None` when it kept
    /// none.
    pub bounds: Option<Aabb>,
}

/// A named point of the scene (a glTF node without a mesh), used as start or
/// goal by name.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// Unique marker name.
    pub name: String,
    /// Position in the local frame.
    pub position: Vec3,
}

/// The largest coordinate magnitude a vertex may have, in metres (a million
/// kilometres). Beyond it the `f32` local frame has no useful precision left
/// and differences can overflow, so such triangles are dropped and counted.
pub const MAX_COORDINATE: f64 = 1e9;

/// Triangles dropped by validation, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DroppedTriangles {
    /// A vertex had a NaN or infinite coordinate.
    pub non_finite_vertex: usize,
    /// A vertex had a coordinate beyond [`MAX_COORDINATE`] metres.
    pub out_of_range_vertex: usize,
    /// The triangle has zero area (repeated or collinear vertices).
    pub zero_area: usize,
}

impl DroppedTriangles {
    /// `(reason, count)` pairs with stable reason names, as the CLI prints them.
    #[must_use]
    pub fn by_reason(&self) -> [(&'static str, usize); 3] {
        [
            ("non_finite_vertex", self.non_finite_vertex),
            ("out_of_range_vertex", self.out_of_range_vertex),
            ("zero_area", self.zero_area),
        ]
    }

    /// All dropped triangles.
    #[must_use]
    pub fn total(&self) -> usize {
        self.non_finite_vertex + self.out_of_range_vertex + self.zero_area
    }
}

/// Primitives that hold no triangles and were skipped, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SkippedPrimitives {
    /// Point primitives (glTF `POINTS`, OBJ `p` and one-vertex faces).
    pub points: usize,
    /// Line primitives (glTF `LINES`/`LINE_LOOP`/`LINE_STRIP`, OBJ `l` and
    /// two-vertex faces).
    pub lines: usize,
    /// glTF primitives without a `POSITION` attribute.
    pub without_positions: usize,
    /// Named nodes whose position is not finite or beyond
    /// [`MAX_COORDINATE`] (not kept as markers).
    pub non_finite_markers: usize,
}

/// A validated triangle scene.
///
/// Invariants: at least one triangle; every index is in range; every position
/// is finite; every triangle has non-zero area in the stored `f32` frame;
/// `triangle_objects.len() == triangles.len()`; object and marker names are
/// unique. Positions are stored relative to [`Scene::origin`] (the centre of
/// the bounds) so that scenes far from the world origin keep their precision;
/// add the origin back with [`Scene::to_world`].
#[derive(Clone, Debug)]
pub struct Scene {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    triangle_objects: Vec<ObjectId>,
    objects: Vec<SceneObject>,
    markers: Vec<Marker>,
    origin: DVec3,
    bounds: Aabb,
    world_bounds: DAabb,
    dropped: DroppedTriangles,
    skipped: SkippedPrimitives,
}

impl Scene {
    /// Vertex positions in the local frame.
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Triangles as vertex index triples (counter-clockwise seen from the
    /// front).
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The object of each triangle.
    #[must_use]
    pub fn triangle_objects(&self) -> &[ObjectId] {
        &self.triangle_objects
    }

    /// The three corners of triangle `t` in the local frame.
    #[must_use]
    pub fn triangle(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// The objects, indexed by [`ObjectId`].
    #[must_use]
    pub fn objects(&self) -> &[SceneObject] {
        &self.objects
    }

    /// The object called `name`, if any.
    #[must_use]
    pub fn object_by_name(&self, name: &str) -> Option<ObjectId> {
        self.objects
            .iter()
            .position(|o| o.name == name)
            .map(|i| ObjectId(i as u32))
    }

    /// The markers (named points) of the scene.
    #[must_use]
    pub fn markers(&self) -> &[Marker] {
        &self.markers
    }

    /// The marker called `name`, if any.
    #[must_use]
    pub fn marker(&self, name: &str) -> Option<&Marker> {
        self.markers.iter().find(|m| m.name == name)
    }

    /// World position of the local frame's origin: the centre of the bounds
    /// of the triangles with finite corners (before zero-area ones are dropped).
    #[must_use]
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// Bounds of all kept triangles in the local frame.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Bounds of all kept triangles in world coordinates, exact (from the
    /// file's `f64` coordinates, not the stored `f32` ones).
    #[must_use]
    pub fn world_bounds(&self) -> DAabb {
        self.world_bounds
    }

    /// The scene's length tolerance: `1e-5` times the bounds' diagonal, at
    /// least `1e-6` m. "Touching" means closer than this.
    #[must_use]
    pub fn eps(&self) -> f32 {
        (self.bounds.diagonal() * 1e-5).max(1e-6)
    }

    /// Converts a local point to world coordinates.
    #[must_use]
    pub fn to_world(&self, local: Vec3) -> DVec3 {
        self.origin + local.as_dvec3()
    }

    /// Converts a world point to the local frame.
    #[must_use]
    pub fn to_local(&self, world: DVec3) -> Vec3 {
        (world - self.origin).as_vec3()
    }

    /// The largest coordinate magnitude a vertex may have, in metres (a million
    /// kilometres). Beyond it the `f32` local frame has no useful precision left
    /// and differences can overflow, so such triangles are dropped and counted.
    pub const MAX_COORDINATE: f64 = 1e9;

    /// Triangles dropped by validation, by reason.
    #[must_use]
    pub fn dropped(&self) -> DroppedTriangles {
        self.dropped
    }

    /// Primitives skipped because they hold no triangles.
    #[must_use]
    pub fn skipped(&self) -> SkippedPrimitives {
        self.skipped
    }
}
