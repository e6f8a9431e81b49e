//! Recast's pipeline as the walker's mesh runs it: the scene's triangles
//! marked walkable, one heightfield (a tile's or the whole scene's)
//! through every stage to polygons and a detail mesh, and those read out
//! as this crate's rows.

use glam::{UVec3, Vec3, Vec3A};
use octree_core::Scene;
use rerecast::{
    Aabb3d, AreaType, BuildContoursFlags, CompactHeightfield, ContourSet, DetailNavmesh,
    HeightfieldBuilder, PolygonNavmesh, RegionId, RegionVertexId, TriMesh,
};

use super::{NO_SIDE, NONE, NavmeshError, NavmeshParams, Rings, xz};
use crate::forbidden::ForbiddenSet;

/// Scenes up to this many cells across are built as one tile (as
/// Recast's "solo" mesh); wider ones in tiles of [`TILE_CELLS`].
pub(super) const SOLO_CELLS: u16 = 512;

/// The side of a tile, in cells, where a scene is built in tiles.
pub(super) const TILE_CELLS: u16 = 256;

/// The scene's triangles as Recast takes them: faces within `max_slope`
/// walkable, unless a forbidden object's.
pub(super) fn walkable_trimesh(
    scene: &Scene,
    params: &NavmeshParams,
    forbidden: &ForbiddenSet,
) -> TriMesh {
    let mut trimesh = TriMesh {
        vertices: scene.positions().iter().map(|&p| Vec3A::from(p)).collect(),
        indices: scene
            .triangles()
            .iter()
            .map(|&t| UVec3::from_array(t))
            .collect(),
        area_types: vec![AreaType::NOT_WALKABLE; scene.triangles().len()],
    };
    trimesh.mark_walkable_triangles(params.max_slope);
    for (area, object) in trimesh.area_types.iter_mut().zip(scene.triangle_objects()) {
        if forbidden.contains(object.0 as usize) {
            *area = AreaType::NOT_WALKABLE;
        }
    }
    trimesh
}

/// A build's agent figures in cells (Recast's `walkable*` settings).
pub(super) struct Voxels {
    pub(super) height: u16,
    pub(super) climb: u16,
    pub(super) radius: u16,
    pub(super) max_edge: u16,
}

impl Voxels {
    pub(super) fn new(params: &NavmeshParams) -> Result<Self, NavmeshError> {
        let cells = |metres: f32, cell: f32, round: fn(f32) -> f32| {
            u16::try_from(round(metres / cell) as i64).map_err(|_| NavmeshError::Stage {
                stage: "heightfield",
                message: format!("{metres} m is over 65,535 cells of {cell} m"),
            })
        };
        Ok(Self {
            height: cells(params.height, params.cell_height, f32::ceil)?,
            climb: cells(params.climb, params.cell_height, f32::floor)?,
            radius: cells(params.radius, params.cell_size, f32::ceil)?,
            max_edge: cells(12.0 * params.radius / 0.6, params.cell_size, f32::floor)?,
        })
    }

    /// Recast's pipeline over the heightfield of bounds `aabb` (a tile's
    /// with a `border` of cells round it, or the scene's with none):
    /// the polygons and their detail mesh.
    pub(super) fn polygons(
        &self,
        trimesh: &TriMesh,
        aabb: Aabb3d,
        params: &NavmeshParams,
        border: u16,
    ) -> Result<(PolygonNavmesh, DetailNavmesh), NavmeshError> {
        let (contours, compact) = self.contours(trimesh, aabb, params, border)?;
        let polygons = super::merge::polygon_mesh(contours, 6)?;
        // Without a detail mesh a polygon's height is its corners' mean.
        // The port's detail stage unwraps in places where Recast's C++ logs
        // and goes on: a panic there (past the case `detail_is_safe` rules
        // out) costs the heights, not the build. (A fuzz run aborts on the
        // panic before it unwinds, so it still reports such inputs.)
        let detail = if detail_is_safe(&polygons, &compact) {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                DetailNavmesh::new(
                    &polygons,
                    &compact,
                    params.cell_size * 6.0,
                    params.cell_height,
                )
            }))
            .unwrap_or_else(|_| Ok(DetailNavmesh::default()))
            .map_err(|e| NavmeshError::Stage {
                stage: "detail",
                message: e.to_string(),
            })?
        } else {
            DetailNavmesh::default()
        };
        Ok((polygons, detail))
    }

    /// Recast's pipeline up to the contours, with the compact heightfield
    /// they came from.
    pub(super) fn contours(
        &self,
        trimesh: &TriMesh,
        aabb: Aabb3d,
        params: &NavmeshParams,
        border: u16,
    ) -> Result<(ContourSet, CompactHeightfield), NavmeshError> {
        let stage = |stage: &'static str| {
            move |e: &dyn std::fmt::Display| NavmeshError::Stage {
                stage,
                message: e.to_string(),
            }
        };
        let mut heightfield = HeightfieldBuilder {
            aabb,
            cell_size: params.cell_size,
            cell_height: params.cell_height,
        }
        .build()
        .map_err(|e| stage("heightfield")(&e))?;
        heightfield
            .rasterize_triangles(trimesh, self.climb)
            .map_err(|e| stage("rasterize")(&e))?;
        heightfield.filter_low_hanging_walkable_obstacles(self.climb);
        heightfield.filter_ledge_spans(self.height, self.climb);
        heightfield.filter_walkable_low_height_spans(self.height);
        let mut compact = heightfield
            .into_compact(self.height, self.climb)
            .map_err(|e| stage("compact")(&e))?;
        compact.erode_walkable_area(self.radius);
        compact.build_distance_field();
        // Recast demo's region sizes (8 and 20 cells a side).
        compact
            .build_regions(border, 8 * 8, 20 * 20)
            .map_err(|e| stage("regions")(&e))?;
        let mut contours = compact.build_contours(
            params.edge_error,
            self.max_edge,
            BuildContoursFlags::default(),
        );
        if border > 0 {
            // Recast removes the corners where regions meet a tile's edge
            // from the polygons; the port's removal loops forever where the
            // hole's edges come out of order (found by the `navmesh_api`
            // fuzz target), so they stay: a corner more on the edge.
            for contour in &mut contours.contours {
                for (_, flags) in &mut contour.vertices {
                    *flags &= !RegionVertexId::BORDER_VERTEX.bits();
                }
            }
        }
        Ok((contours, compact))
    }
}

/// Whether `rerecast`'s detail mesh can be built over `poly`: every
/// polygon has a region and a span of it under its cells. Otherwise the
/// port seeds the polygon's heights from its centre, reading the corners
/// from the wrong array, and panics ("found no start span", found by the
/// `navmesh_api` fuzz target on a 0.16 m walker), or indexes out of bounds
/// past 256 corners.
pub(super) fn detail_is_safe(poly: &PolygonNavmesh, chf: &CompactHeightfield) -> bool {
    let nvp = usize::from(poly.max_vertices_per_polygon);
    let bs = usize::from(poly.border_size);
    let width = usize::from(chf.width);
    (0..poly.polygon_count()).all(|p| {
        let region = poly.regions[p];
        if region == RegionId::NONE {
            return false;
        }
        let corners = poly.polygons[p * nvp..(p + 1) * nvp]
            .iter()
            .take_while(|&&i| i != PolygonNavmesh::NO_INDEX)
            .map(|&i| poly.vertices[usize::from(i)]);
        let (mut lo, mut hi) = ((u16::MAX, u16::MAX), (0u16, 0u16));
        for v in corners {
            lo = (lo.0.min(v.x), lo.1.min(v.z));
            hi = (hi.0.max(v.x), hi.1.max(v.z));
        }
        // The patch the port reads: one cell round the corners' bounds.
        let (x0, z0) = (lo.0.saturating_sub(1), lo.1.saturating_sub(1));
        let x1 =
            hi.0.saturating_add(1)
                .min(chf.width - poly.border_size.min(chf.width));
        let z1 =
            hi.1.saturating_add(1)
                .min(chf.height - poly.border_size.min(chf.height));
        (z0..z1).any(|z| {
            (x0..x1).any(|x| {
                let cell = &chf.cells[usize::from(x) + bs + (usize::from(z) + bs) * width];
                cell.index_range().any(|i| chf.spans[i].region == region)
            })
        })
    })
}

/// The detail mesh's triangles as rows, one per polygon of the first
/// `count` (empty rows where it has none): the row starts and the
/// triangles in world space.
pub(super) fn detail_rows(detail: &DetailNavmesh, count: usize) -> (Vec<u32>, Vec<[Vec3; 3]>) {
    let mut start = vec![0u32];
    let mut triangles = Vec::new();
    for sub in detail.meshes.iter().take(count) {
        let verts = &detail.vertices[sub.base_vertex_index as usize..][..sub.vertex_count as usize];
        let tris =
            &detail.triangles[sub.base_triangle_index as usize..][..sub.triangle_count as usize];
        triangles.extend(tris.iter().map(|t| t.map(|i| verts[usize::from(i)])));
        start.push(triangles.len() as u32);
    }
    start.resize(count + 1, triangles.len() as u32);
    (start, triangles)
}

/// Recast's polygons as rows: each polygon's corner indices (reversed
/// where its signed xz area over `vertices` is negative) and, per corner
/// slot, the polygon across the edge to the next corner or [`NONE`], and
/// the side of the tile the edge lies on where it is a tile's outer edge
/// (Recast's portal flag: 0 for x = 0, 1 for z at the tile's end, 2 for
/// x at its end, 3 for z = 0), else [`NO_SIDE`].
pub(super) fn rings(poly: &PolygonNavmesh, vertices: Vec<Vec3>) -> (Rings, Vec<u8>) {
    let nvp = usize::from(poly.max_vertices_per_polygon);
    let count = poly.polygon_count();
    let mut start = vec![0u32];
    let mut corners = Vec::new();
    let mut links = Vec::new();
    let mut sides = Vec::new();
    for p in 0..count {
        let slots = &poly.polygons[p * nvp..(p + 1) * nvp];
        let n = slots
            .iter()
            .position(|&i| i == PolygonNavmesh::NO_INDEX)
            .unwrap_or(nvp);
        let mut ring: Vec<u32> = slots[..n].iter().map(|&i| u32::from(i)).collect();
        // Recast marks a border edge with the high bit set; only an index
        // below the polygon count is a neighbour.
        let raw = &poly.polygon_neighbors[p * nvp..p * nvp + n];
        let mut across: Vec<u32> = raw
            .iter()
            .map(|&q| {
                if usize::from(q) < count {
                    u32::from(q)
                } else {
                    NONE
                }
            })
            .collect();
        let mut side: Vec<u8> = raw
            .iter()
            .map(|&q| {
                let portal =
                    q != PolygonNavmesh::NO_CONNECTION && q & RegionId::BORDER_REGION.bits() != 0;
                if portal { (q & 3) as u8 } else { NO_SIDE }
            })
            .collect();
        let area: f32 = (0..n)
            .map(|k| {
                xz(vertices[ring[k] as usize]).perp_dot(xz(vertices[ring[(k + 1) % n] as usize]))
            })
            .sum();
        if area < 0.0 {
            // Reversed, edge k (corner k to k + 1) is the original edge
            // n - 2 - k.
            ring.reverse();
            let (old, old_side) = (across.clone(), side.clone());
            for k in 0..n {
                across[k] = old[(2 * n - 2 - k) % n];
                side[k] = old_side[(2 * n - 2 - k) % n];
            }
        }
        corners.extend(ring);
        links.extend(across);
        sides.extend(side);
        start.push(corners.len() as u32);
    }
    (
        Rings {
            vertices,
            start,
            corners,
            links,
        },
        sides,
    )
}
