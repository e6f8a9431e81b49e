//! The validated scene: a triangle soup with named objects and markers.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use glam::{DVec3, Vec3};

use crate::error::SceneError;
use crate::geometry::{Aabb, DAabb};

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

/// Collects world-space geometry from an importer (or from code that makes
/// scenes) and turns it into a validated [`Scene`].
///
/// Names are made unique as they are added: a repeated object name gets
/// `#2`, `#3`, ... in the order the objects are added.
#[derive(Debug)]
pub struct SceneBuilder {
    path: PathBuf,
    up: UpAxis,
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    triangle_objects: Vec<ObjectId>,
    object_names: Vec<String>,
    markers: Vec<(String, DVec3)>,
    object_name_uses: HashMap<String, u32>,
    marker_name_uses: HashMap<String, u32>,
    skipped: SkippedPrimitives,
    cancel: Option<Arc<AtomicBool>>,
}

fn unique_name(uses: &mut HashMap<String, u32>, name: &str) -> String {
    let count = uses.entry(name.to_owned()).or_insert(0);
    *count += 1;
    if *count == 1 {
        name.to_owned()
    } else {
        // A generated name may itself collide with a later literal name
        // ("a#2" in the file): keep counting until the name is free.
        let mut n = *count;
        loop {
            let candidate = format!("{name}#{n}");
            if !uses.contains_key(&candidate) {
                uses.insert(candidate.clone(), 1);
                return candidate;
            }
            n += 1;
        }
    }
}

/// ` (N dropped: ...)` for an error message, or nothing when none was.
fn describe_dropped(dropped: &DroppedTriangles) -> String {
    if dropped.total() == 0 {
        return String::new();
    }
    format!(
        " ({} dropped: {} with non-finite vertices, {} with vertices beyond {MAX_COORDINATE} m, {} of zero area)",
        dropped.total(),
        dropped.non_finite_vertex,
        dropped.out_of_range_vertex,
        dropped.zero_area
    )
}

/// Per-object triangle counts and bounds.
fn object_table(
    names: Vec<String>,
    triangles: &[[u32; 3]],
    triangle_objects: &[ObjectId],
    positions: &[Vec3],
) -> Vec<SceneObject> {
    let mut objects: Vec<SceneObject> = names
        .into_iter()
        .map(|name| SceneObject {
            name,
            triangle_count: 0,
            bounds: None,
        })
        .collect();
    for (tri, object) in triangles.iter().zip(triangle_objects) {
        let entry = &mut objects[object.index()];
        entry.triangle_count += 1;
        let b = entry.bounds.get_or_insert(Aabb::EMPTY);
        for &i in tri {
            b.grow(positions[i as usize]);
        }
    }
    objects
}

impl SceneBuilder {
    /// A builder for the scene read from `path` (used in error messages only).
    #[must_use]
    pub fn new(path: impl AsRef<Path>, up: UpAxis) -> Self {
        Self {
            path: path.as_ref().to_path_buf(),
            up,
            positions: Vec::new(),
            triangles: Vec::new(),
            triangle_objects: Vec::new(),
            object_names: Vec::new(),
            markers: Vec::new(),
            object_name_uses: HashMap::new(),
            marker_name_uses: HashMap::new(),
            skipped: SkippedPrimitives::default(),
            cancel: None,
        }
    }

    /// Makes [`Self::build`] stop with [`SceneError::Cancelled`] between its
    /// passes once `options`' cancel flag is set.
    pub(crate) fn cancel_with(mut self, options: &LoadOptions) -> Self {
        self.cancel.clone_from(&options.cancel);
        self
    }

    /// Pass 1 of [`Self::build`]: the triangles without non-finite or
    /// out-of-range vertices, their world bounds, and the drop counts.
    fn finite_triangles(&self) -> (Vec<usize>, DAabb, DroppedTriangles) {
        let mut dropped = DroppedTriangles::default();
        let mut world_bounds = DAabb::EMPTY;
        let mut finite: Vec<usize> = Vec::with_capacity(self.triangles.len());
        for (t, tri) in self.triangles.iter().enumerate() {
            let corners = tri.map(|i| self.positions[i as usize]);
            if !corners.iter().all(|p| p.is_finite()) {
                dropped.non_finite_vertex += 1;
            } else if corners
                .iter()
                .any(|p| p.abs().max_element() > MAX_COORDINATE)
            {
                dropped.out_of_range_vertex += 1;
            } else {
                for &p in &corners {
                    world_bounds.grow(p);
                }
                finite.push(t);
            }
        }
        (finite, world_bounds, dropped)
    }

    fn check_cancel(&self) -> Result<(), SceneError> {
        check_cancel(self.cancel.as_deref(), &self.path)
    }

    /// The file this builder reads, for error messages.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds an object and returns its id; a repeated name gets a `#n` suffix.
    pub fn add_object(&mut self, name: &str) -> ObjectId {
        let id = ObjectId(self.object_names.len() as u32);
        let unique = unique_name(&mut self.object_name_uses, name);
        self.object_names.push(unique);
        id
    }

    /// Adds a named point (world coordinates, file frame).
    pub fn add_marker(&mut self, name: &str, position: DVec3) {
        if !position.is_finite() || position.abs().max_element() > MAX_COORDINATE {
            self.skipped.non_finite_markers += 1;
            return;
        }
        let unique = unique_name(&mut self.marker_name_uses, name);
        self.markers.push((unique, self.up.to_y_up(position)));
    }

    /// Adds vertices (world coordinates, file frame) and returns the index of
    /// the first one.
    ///
    /// # Errors
    /// [`SceneError::TooLarge`] when the scene would exceed `u32` indices.
    pub fn add_vertices(
        &mut self,
        positions: impl IntoIterator<Item = DVec3>,
    ) -> Result<u32, SceneError> {
        let base = self.positions.len();
        let up = self.up;
        self.positions
            .extend(positions.into_iter().map(|p| up.to_y_up(p)));
        if self.positions.len() > u32::MAX as usize {
            return Err(SceneError::TooLarge {
                path: self.path.clone(),
                message: format!("{} vertices (at most {})", self.positions.len(), u32::MAX),
            });
        }
        Ok(base as u32)
    }

    /// Number of vertices added so far.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Adds an axis-aligned box from `min` to `max` (world coordinates, file
    /// frame) as a new object of 12 triangles, for generated scenes.
    ///
    /// # Errors
    /// [`SceneError::TooLarge`] when the scene would exceed `u32` indices.
    pub fn add_box(&mut self, name: &str, min: DVec3, max: DVec3) -> Result<ObjectId, SceneError> {
        let object = self.add_object(name);
        self.add_box_to(object, min, max)?;
        Ok(object)
    }

    /// Adds an axis-aligned box to an existing `object` (12 triangles,
    /// outward-facing, 8 vertices of its own).
    ///
    /// # Errors
    /// [`SceneError::TooLarge`] when the scene would exceed `u32` indices.
    pub fn add_box_to(
        &mut self,
        object: ObjectId,
        min: DVec3,
        max: DVec3,
    ) -> Result<(), SceneError> {
        let corner = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        let base = self.add_vertices((0..8).map(corner))?;
        for [p, q, r, s] in [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ] {
            // Counter-clockwise seen from outside.
            self.add_triangle(object, [base + p, base + r, base + q]);
            self.add_triangle(object, [base + p, base + s, base + r]);
        }
        Ok(())
    }

    /// Adds a triangle of `object` by absolute vertex indices. Returns `false`
    /// (and adds nothing) when an index is out of range or the object does not
    /// exist; importers check their indices first and name the element.
    pub fn add_triangle(&mut self, object: ObjectId, triangle: [u32; 3]) -> bool {
        let n = self.positions.len();
        if triangle.iter().any(|&i| i as usize >= n) || object.index() >= self.object_names.len() {
            return false;
        }
        self.triangles.push(triangle);
        self.triangle_objects.push(object);
        true
    }

    /// Counts primitives skipped by an importer.
    pub fn skipped_mut(&mut self) -> &mut SkippedPrimitives {
        &mut self.skipped
    }

    /// Validates and freezes the scene: drops triangles with non-finite
    /// vertices or zero area (counting them), keeps only used vertices and
    /// moves the origin to the centre of the bounds.
    ///
    /// # Errors
    /// [`SceneError::Empty`] when no triangle is left.
    #[expect(
        clippy::too_many_lines,
        reason = "one validation pass over the builder's vertices and triangles"
    )]
    pub fn build(self) -> Result<Scene, SceneError> {
        self.check_cancel()?;
        let (finite, world_bounds, mut dropped) = self.finite_triangles();
        self.check_cancel()?;
        let origin = if world_bounds.is_empty() {
            DVec3::ZERO
        } else {
            world_bounds.center()
        };
        // Pass 2: move to the local frame, drop zero-area triangles (in the
        // stored f32 precision), remap used vertices in first-use order.
        let local_pass = |origin: DVec3| {
            let mut zero_area = 0;
            let mut remap = vec![u32::MAX; self.positions.len()];
            let mut positions = Vec::new();
            let mut triangles = Vec::with_capacity(finite.len());
            let mut triangle_objects = Vec::with_capacity(finite.len());
            let mut kept_world_bounds = DAabb::EMPTY;
            for &t in &finite {
                let tri = self.triangles[t];
                let local = tri.map(|i| (self.positions[i as usize] - origin).as_vec3());
                let cross = (local[1] - local[0])
                    .as_dvec3()
                    .cross((local[2] - local[0]).as_dvec3());
                if cross == DVec3::ZERO {
                    zero_area += 1;
                    continue;
                }
                let mapped = tri.map(|i| {
                    let slot = &mut remap[i as usize];
                    if *slot == u32::MAX {
                        *slot = positions.len() as u32;
                        kept_world_bounds.grow(self.positions[i as usize]);
                        positions.push((self.positions[i as usize] - origin).as_vec3());
                    }
                    *slot
                });
                triangles.push(mapped);
                triangle_objects.push(self.triangle_objects[t]);
            }
            (
                positions,
                triangles,
                triangle_objects,
                kept_world_bounds,
                zero_area,
            )
        };
        let mut pass = local_pass(origin);
        // A far triangle that rounds to zero area left the origin behind:
        // centre the frame on what is kept, or its f32 positions lose their
        // precision (a fuzzed navmesh flattened 8 m at a time).
        let mut origin = origin;
        if !pass.3.is_empty() && pass.3.center() != origin {
            origin = pass.3.center();
            pass = local_pass(origin);
        }
        self.check_cancel()?;
        let (positions, triangles, triangle_objects, kept_world_bounds, zero_area) = pass;
        dropped.zero_area += zero_area;
        if triangles.is_empty() {
            return Err(SceneError::Empty {
                path: self.path,
                detail: describe_dropped(&dropped),
            });
        }
        let mut bounds = Aabb::EMPTY;
        for &p in &positions {
            bounds.grow(p);
        }
        let objects = object_table(self.object_names, &triangles, &triangle_objects, &positions);
        let markers = self
            .markers
            .into_iter()
            .map(|(name, p)| Marker {
                name,
                position: (p - origin).as_vec3(),
            })
            .collect();
        Ok(Scene {
            positions,
            triangles,
            triangle_objects,
            objects,
            markers,
            origin,
            bounds,
            world_bounds: kept_world_bounds,
            dropped,
            skipped: self.skipped,
        })
    }
}
