//! `SceneBuilder`, the one place where a scene is validated.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use glam::{DVec3, Vec3};

use super::{
    DroppedTriangles, LoadOptions, MAX_COORDINATE, Marker, ObjectId, Scene, SceneObject,
    SkippedPrimitives, UpAxis, check_cancel,
};
use crate::error::SceneError;
use crate::geometry::{Aabb, DAabb};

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
    /// The local frame's origin to keep while the scene's bounds hold it.
    origin: Option<DVec3>,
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
            origin: None,
        }
    }

    /// Keeps `origin` as the local frame's origin when the scene's bounds
    /// hold it (so its `f32` positions lose at most one bit against a
    /// frame at the bounds' centre), instead of the bounds' centre: an
    /// edited scene keeps its frame, and the unchanged objects their
    /// positions bit for bit.
    pub(crate) fn keep_origin(mut self, origin: DVec3) -> Self {
        self.origin = Some(origin);
        self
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
        let kept_origin = |bounds: &DAabb| self.origin.filter(|&o| bounds.contains(o));
        let origin = if world_bounds.is_empty() {
            DVec3::ZERO
        } else {
            kept_origin(&world_bounds).unwrap_or_else(|| world_bounds.center())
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
        if !pass.3.is_empty() {
            let centred = kept_origin(&pass.3).unwrap_or_else(|| pass.3.center());
            if centred != origin {
                origin = centred;
                pass = local_pass(origin);
            }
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
