//! What the 3D view draws, as plain CPU-side arrays in the scene's local
//! frame: the shaded triangles, the ground grid, octree leaves as boxes,
//! contact lines, a walker's navigation mesh, and paths with their start and goal markers. Built from
//! the scene, an octree and plan outputs; the renderer uploads them as they
//! are and knows nothing of where they came from.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use octree_core::predicates::TriangleContact;
use octree_core::{Aabb, Contact, Scene};
use planner::navmesh::WalkMesh;

use crate::palette::{self, Rgba};

mod boxes;
pub use boxes::{BoxFilter, BoxSelection, MAX_BOXES, lod_cells, select_boxes};

/// Width of paths on screen, pixels (DESIGN section 6).
pub const PATH_WIDTH_PX: f32 = 3.0;
/// Width of contact lines, pixels.
pub const CONTACT_WIDTH_PX: f32 = 2.0;
/// Side of a sample point, pixels.
pub const SAMPLE_PX: f32 = 3.0;
/// Sample points drawn at most (every k-th beyond it, as for empty leaves).
pub const MAX_SAMPLES: usize = 200_000;
/// Side of the start and goal markers, pixels.
pub const MARKER_PX: f32 = 11.0;

/// A vertex of the shaded mesh or of a thin line.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ColorVertex {
    /// Local frame, metres.
    pub position: [f32; 3],
    /// RGBA.
    pub color: Rgba,
}

/// One wireframe box (an octree leaf), drawn as 12 one-pixel edges.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct BoxInstance {
    /// Lowest corner, local frame.
    pub min: [f32; 3],
    /// RGBA.
    pub color: Rgba,
    /// Edge lengths, metres.
    pub size: [f32; 3],
    /// Padding to 32 bytes.
    pub pad: u32,
}

/// A segment drawn `width_px` wide in screen space (a zero-length one is a
/// square marker).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct WideLine {
    /// One end, local frame.
    pub a: [f32; 3],
    /// Width on screen, pixels.
    pub width_px: f32,
    /// The other end, local frame.
    pub b: [f32; 3],
    /// RGBA.
    pub color: Rgba,
}

impl WideLine {
    /// A segment from `a` to `b`.
    #[must_use]
    pub fn new(a: Vec3, b: Vec3, width_px: f32, color: Rgba) -> Self {
        Self {
            a: a.to_array(),
            width_px,
            b: b.to_array(),
            color,
        }
    }
}

/// Three vertices a triangle, coloured by object
/// ([`palette::object_color`]); normals come from screen derivatives in
/// the shader, so no vertex is shared.
#[must_use]
pub fn mesh_vertices(scene: &Scene) -> Vec<ColorVertex> {
    let positions = scene.positions();
    let objects = scene.triangle_objects();
    let mut out = Vec::with_capacity(scene.triangles().len() * 3);
    for (t, tri) in scene.triangles().iter().enumerate() {
        let color = palette::object_color(objects[t].index());
        for &v in tri {
            out.push(ColorVertex {
                position: positions[v as usize].to_array(),
                color,
            });
        }
    }
    out
}

/// A ground grid under `bounds` (at its lowest y), about 20 lines across
/// the larger horizontal extent, spaced 1, 2 or 5 times a power of ten
/// metres, one step beyond the bounds on every side. Line-list vertices.
#[must_use]
pub fn grid_lines(bounds: &Aabb) -> Vec<ColorVertex> {
    if bounds.is_empty() {
        return Vec::new();
    }
    let extent = bounds.extent();
    let step = nice_step(extent.x.max(extent.z).max(1e-3) / 20.0);
    let lo = (
        (bounds.min.x / step).floor() - 1.0,
        (bounds.min.z / step).floor() - 1.0,
    );
    let hi = (
        (bounds.max.x / step).ceil() + 1.0,
        (bounds.max.z / step).ceil() + 1.0,
    );
    let y = bounds.min.y;
    let mut out = Vec::new();
    let mut push = |a: Vec3, b: Vec3| {
        for p in [a, b] {
            out.push(ColorVertex {
                position: p.to_array(),
                color: palette::GRID,
            });
        }
    };
    let (x0, x1, z0, z1) = (lo.0 * step, hi.0 * step, lo.1 * step, hi.1 * step);
    for i in lo.0 as i64..=hi.0 as i64 {
        let x = i as f32 * step;
        push(Vec3::new(x, y, z0), Vec3::new(x, y, z1));
    }
    for k in lo.1 as i64..=hi.1 as i64 {
        let z = k as f32 * step;
        push(Vec3::new(x0, y, z), Vec3::new(x1, y, z));
    }
    out
}

/// The smallest of 1, 2, 5 times a power of ten that is at least `raw`.
fn nice_step(raw: f32) -> f32 {
    let power = 10f32.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power)
}

/// Contact segments (coplanar overlaps as their outlines),
/// [`CONTACT_WIDTH_PX`] wide.
#[must_use]
pub fn contact_lines(contacts: &[Contact]) -> Vec<WideLine> {
    let mut out = Vec::new();
    for c in contacts {
        match &c.shape {
            TriangleContact::Segment([a, b]) => out.push(WideLine::new(
                a.as_vec3(),
                b.as_vec3(),
                CONTACT_WIDTH_PX,
                palette::CONTACT,
            )),
            TriangleContact::Coplanar(polygon) => {
                for (i, a) in polygon.iter().enumerate() {
                    let b = polygon[(i + 1) % polygon.len()];
                    out.push(WideLine::new(
                        a.as_vec3(),
                        b.as_vec3(),
                        CONTACT_WIDTH_PX,
                        palette::CONTACT,
                    ));
                }
            }
        }
    }
    out
}

/// A walker's navigation mesh as lines [`CONTACT_WIDTH_PX`] wide: each
/// polygon's border edges in [`palette::NAVMESH`], each shared edge
/// (portal) once in [`palette::NAVMESH_PORTAL`].
#[must_use]
pub fn navmesh_lines(mesh: &WalkMesh) -> Vec<WideLine> {
    let mut out = Vec::new();
    for p in 0..mesh.polygon_count() {
        let corners: Vec<Vec3> = mesh.polygon(p).collect();
        for (k, across) in mesh.neighbours(p).enumerate() {
            let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
            let color = match across {
                None => palette::NAVMESH,
                // The portal once, from its lower-numbered polygon.
                Some(q) if (q as usize) < p => continue,
                Some(_) => palette::NAVMESH_PORTAL,
            };
            out.push(WideLine::new(a, b, CONTACT_WIDTH_PX, color));
        }
    }
    out
}

/// A crawler's navigation mesh as lines (local frame): its cells' edges
/// where the mesh ends in [`palette::NAVMESH`], its portals between faces
/// (across edges and contacts) in [`palette::NAVMESH_PORTAL`].
#[must_use]
pub fn crawl_mesh_lines(mesh: &planner::surface::CrawlMesh) -> Vec<WideLine> {
    let (borders, portals) = mesh.outline();
    borders
        .iter()
        .map(|&[a, b]| WideLine::new(a, b, CONTACT_WIDTH_PX, palette::NAVMESH))
        .chain(
            portals
                .iter()
                .map(|&[a, b]| WideLine::new(a, b, CONTACT_WIDTH_PX, palette::NAVMESH_PORTAL)),
        )
        .collect()
}

/// The paper's surface samples as [`SAMPLE_PX`] squares, thinned to
/// [`MAX_SAMPLES`]; also how many there are in all.
#[must_use]
pub fn sample_points(samples: &[Vec3]) -> (Vec<WideLine>, usize) {
    let stride = samples.len().div_ceil(MAX_SAMPLES).max(1);
    let points = samples
        .iter()
        .step_by(stride)
        .map(|&p| WideLine::new(p, p, SAMPLE_PX, palette::SAMPLE))
        .collect();
    (points, samples.len())
}

/// A path to draw: waypoints and the asked start and goal, local frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PathDraw {
    /// The path (may be empty: no path, markers only).
    pub waypoints: Vec<Vec3>,
    /// The start as asked.
    pub start: Option<Vec3>,
    /// The goal as asked.
    pub goal: Option<Vec3>,
    /// The character's path colour.
    pub color: Rgba,
}

/// Markers first, then the path segments over them, all unlit and drawn
/// without depth test.
#[must_use]
pub fn path_lines(paths: &[PathDraw]) -> Vec<WideLine> {
    let mut out = Vec::new();
    for p in paths {
        for (at, color) in [(p.start, palette::START), (p.goal, palette::GOAL)] {
            if let Some(at) = at {
                out.push(WideLine::new(at, at, MARKER_PX, color));
            }
        }
    }
    for p in paths {
        for w in p.waypoints.windows(2) {
            out.push(WideLine::new(w[0], w[1], PATH_WIDTH_PX, p.color));
        }
    }
    out
}

/// Everything one frame draws, CPU side.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameData {
    /// The scene's bounds (local frame): what the screenshot camera frames.
    pub bounds: Aabb,
    /// Shaded triangles.
    pub mesh: Vec<ColorVertex>,
    /// Ground grid.
    pub grid: Vec<ColorVertex>,
    /// Octree boxes.
    pub boxes: Vec<BoxInstance>,
    /// Contact lines.
    pub contacts: Vec<WideLine>,
    /// Sample points.
    pub samples: Vec<WideLine>,
    /// A walker's navigation mesh.
    pub navmesh: Vec<WideLine>,
    /// Paths and markers.
    pub paths: Vec<WideLine>,
}

impl FrameData {
    /// The mesh and grid of `scene`, with no overlay yet.
    #[must_use]
    pub fn of_scene(scene: &Scene) -> Self {
        let bounds = scene.bounds();
        Self {
            bounds,
            mesh: mesh_vertices(scene),
            grid: grid_lines(&bounds),
            boxes: Vec::new(),
            contacts: Vec::new(),
            samples: Vec::new(),
            navmesh: Vec::new(),
            paths: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use octree_core::{SceneBuilder, UpAxis};

    pub(super) fn two_boxes() -> Scene {
        let mut b = SceneBuilder::new("two-boxes", UpAxis::Y);
        b.add_box("a", DVec3::ZERO, DVec3::ONE).unwrap();
        b.add_box("b", DVec3::new(2.0, 0.0, 0.0), DVec3::new(3.0, 1.0, 1.0))
            .unwrap();
        b.build().unwrap()
    }

    #[test]
    fn mesh_has_three_vertices_a_triangle_coloured_by_object() {
        let scene = two_boxes();
        let v = mesh_vertices(&scene);
        assert_eq!(v.len(), scene.triangles().len() * 3);
        assert_eq!(v[0].color, palette::object_color(0));
        assert_eq!(v.last().unwrap().color, palette::object_color(1));
    }

    #[test]
    fn grid_covers_the_bounds_at_the_floor() {
        let scene = two_boxes();
        let b = scene.bounds();
        let g = grid_lines(&b);
        assert!(g.len() >= 40 && g.len().is_multiple_of(2));
        assert!(g.iter().all(|v| v.position[1] == b.min.y));
        let xmin = g.iter().map(|v| v.position[0]).fold(f32::MAX, f32::min);
        assert!(xmin < b.min.x);
        assert_eq!(nice_step(0.13), 0.2);
        assert_eq!(nice_step(3.0), 5.0);
    }

    #[test]
    fn paths_are_drawn_over_their_markers() {
        let p = PathDraw {
            waypoints: vec![Vec3::ZERO, Vec3::X, Vec3::ONE],
            start: Some(Vec3::ZERO),
            goal: Some(Vec3::ONE),
            color: palette::PATHS[0],
        };
        let lines = path_lines(&[p]);
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[0].color, palette::START);
        assert_eq!(lines[3].color, palette::PATHS[0]);
        assert_eq!(lines[3].width_px, PATH_WIDTH_PX);
    }
}
