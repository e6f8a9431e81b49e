//! A walker's navigation mesh: Recast's pipeline (the `rerecast` port) over
//! the scene's triangles, and queries over its polygons without collision
//! tests.
//!
//! The build voxelises the scene into a heightfield (cells of the radius
//! over 2 across, over 3 up, as Recast's demo does for its agent), keeps
//! the spans a walker can stand on (faces within `max_slope`, never a
//! forbidden object's; clearance of the character's height; ledges and
//! steps over `max_step` filtered out as Recast does), erodes them by the
//! radius, and merges them into convex polygons joined across shared
//! edges, with a detail mesh for the ground's heights. A query locates
//! its ends on the polygons, runs A* over them (each polygon entered at
//! the point of the shared edge nearest the line to the goal, so costs
//! follow the final path), then pulls the string through the shared edges
//! (the funnel). `Planner::attach_navmesh` (`--navmesh`) puts a walker's
//! pair of meshes ([`WalkerMeshes`]) in front of the surface graph.
//!
//! The module's parts: the build (here), `recast` (Recast's pipeline over
//! one heightfield, its output as rows), `tiles` (a wide scene built in
//! tiles and joined), `query` (locating, the search, the funnel), `saved`
//! (the mesh as the store keeps it) and `walker` (the pair of meshes a box
//! walker uses).

mod merge;
mod query;
mod recast;
mod saved;
mod tiles;
mod walker;

use recast::{SOLO_CELLS, TILE_CELLS, Voxels, detail_rows, rings, walkable_trimesh};

pub use saved::{RawWalkMesh, SavedNavmesh};
pub use walker::{WALKER_EDGE_ERROR, WalkerMeshes};

use std::time::Instant;

use glam::{Vec2, Vec3};
use octree_core::Scene;
use rerecast::{DetailNavmesh, PolygonNavmesh};

use crate::character::Character;
use crate::forbidden::ForbiddenSet;

/// "No polygon" in a link slot.
const NONE: u32 = u32::MAX;

/// "Not on a tile's outer edge" in a corner slot's side.
const NO_SIDE: u8 = u8::MAX;

/// Why a navigation mesh could not be built.
#[derive(Debug, thiserror::Error)]
pub enum NavmeshError {
    /// The scene has no triangles.
    #[error("the scene has no triangles to build a navigation mesh on")]
    EmptyScene,
    /// A character size the build cannot use.
    #[error("character {name:?}: {message}")]
    BadCharacter {
        /// The character.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// Build parameters with a size that is not finite and positive.
    #[error("navigation mesh parameters {0} have a size that is not finite and positive")]
    BadParams(String),
    /// A saved mesh whose arrays do not make a mesh.
    #[error("navigation mesh: {0}")]
    Invalid(String),
    /// A stage of Recast's pipeline failed (for example a walker taller
    /// than 65,535 cells, or a scene of more than 16 million tiles).
    #[error("navigation mesh {stage}: {message}")]
    Stage {
        /// The stage: `heightfield`, `rasterize`, `compact`, `regions`,
        /// `polygons` or `detail`.
        stage: &'static str,
        /// Recast's reason.
        message: String,
    },
}

/// The voxel sizes and agent figures of a build, in metres (Recast's
/// `rcConfig` in world units).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NavmeshParams {
    /// Cell size across (x and z).
    pub cell_size: f32,
    /// Cell size up (y).
    pub cell_height: f32,
    /// The walker's radius.
    pub radius: f32,
    /// The walker's height.
    pub height: f32,
    /// The highest step it climbs.
    pub climb: f32,
    /// The steepest walkable slope, radians.
    pub max_slope: f32,
    /// How far a polygon's simplified border may leave the eroded
    /// region's outline, in cells (Recast's `maxSimplificationError`):
    /// smaller keeps paths further from the walls, with more polygons.
    pub edge_error: f32,
}

impl NavmeshParams {
    /// Recast demo's ratios for `character`: cells of the radius / 2
    /// across and / 3 up (0.3 m and 0.2 m for a 0.6 m radius, Recast's
    /// own agent), borders within 1.3 cells of the outline. The radius is
    /// the character's, or half its larger horizontal edge.
    ///
    /// # Errors
    /// [`NavmeshError::BadCharacter`] for a size or radius that is not
    /// finite and positive.
    pub fn for_character(character: &Character) -> Result<Self, NavmeshError> {
        let size = character.size;
        let radius = character.radius.unwrap_or(0.5 * size.x.max(size.z));
        let bad = |message: String| NavmeshError::BadCharacter {
            name: character.name.clone(),
            message,
        };
        if !(size.is_finite() && size.min_element() > 0.0) {
            return Err(bad(format!("size {size} is not finite and positive")));
        }
        if !(radius.is_finite() && radius > 0.0) {
            return Err(bad(format!("radius {radius} is not finite and positive")));
        }
        Ok(Self {
            cell_size: radius / 2.0,
            cell_height: radius / 3.0,
            radius,
            height: size.y,
            climb: character.max_step.max(0.0),
            max_slope: character.max_slope_rad,
            edge_error: 1.3,
        })
    }
}

impl NavmeshParams {
    /// [`NavmeshError::BadParams`] unless every size is finite and
    /// positive, and the climb and edge error finite and not negative.
    fn check(&self) -> Result<(), NavmeshError> {
        let sizes = [self.cell_size, self.cell_height, self.radius, self.height];
        let positive = sizes.iter().all(|v| v.is_finite() && *v > 0.0);
        let others = [self.climb, self.edge_error];
        if positive && others.iter().all(|v| v.is_finite() && *v >= 0.0) {
            Ok(())
        } else {
            Err(NavmeshError::BadParams(format!("{self:?}")))
        }
    }
}

/// What a build made and what it took.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavmeshStats {
    /// Milliseconds of the whole build.
    pub build_ms: f64,
    /// Polygons.
    pub polygons: usize,
    /// Polygon vertices.
    pub vertices: usize,
    /// Triangles of the detail mesh.
    pub detail_triangles: usize,
    /// Heap bytes of the mesh as stored here.
    pub bytes: usize,
}

/// A walker's navigation mesh (local frame): convex polygons in the xz
/// plane, joined across shared edges, with the ground's heights.
#[derive(Clone, Debug)]
pub struct WalkMesh {
    /// Polygon corners.
    vertices: Vec<Vec3>,
    /// Polygon `p`'s corners are `corners[start[p]..start[p + 1]]`, in
    /// the order that makes the polygon's signed xz area positive.
    start: Vec<u32>,
    corners: Vec<u32>,
    /// For each corner slot `k` of a polygon, the polygon across the
    /// edge from corner `k` to the next one, or [`NONE`].
    links: Vec<u32>,
    /// For each corner slot, its edge's two ends (the slot's corner, then
    /// the next).
    edges: Vec<[Vec3; 2]>,
    /// Polygon `p`'s detail triangles are
    /// `detail[detail_start[p]..detail_start[p + 1]]`.
    detail_start: Vec<u32>,
    detail: Vec<[Vec3; 3]>,
    /// xz bounds of each polygon.
    bounds: Vec<[Vec2; 2]>,
    /// Each polygon's island: polygons joined through their links share
    /// one, so ends on two islands have no path, known without a search.
    island: Vec<u32>,
    /// Buckets of polygons by the grid cells their bounds overlap.
    grid: query::Buckets,
    scratch: crate::search::Scratch,
    params: NavmeshParams,
    stats: NavmeshStats,
}

/// A mesh's polygons: corners, rows of corner indices, and the polygon
/// across each corner slot's edge ([`NONE`] on a border).
struct Rings {
    vertices: Vec<Vec3>,
    start: Vec<u32>,
    corners: Vec<u32>,
    links: Vec<u32>,
}

/// The xz coordinates of a point (the ground plane a walker's mesh and
/// its laid paths work in).
pub(crate) fn xz(p: Vec3) -> Vec2 {
    Vec2::new(p.x, p.z)
}

impl WalkMesh {
    /// Builds the navigation mesh of `scene` for the walker `character`,
    /// with `forbidden` objects' faces never walkable (they still block).
    ///
    /// # Errors
    /// An empty scene, a bad character size, or a stage of the pipeline
    /// that fails (a walker taller than 65,535 cells, say).
    pub fn build(
        scene: &Scene,
        character: &Character,
        forbidden: &ForbiddenSet,
    ) -> Result<Self, NavmeshError> {
        Self::build_with(scene, &NavmeshParams::for_character(character)?, forbidden)
    }

    /// [`WalkMesh::build`] with the voxel sizes and agent figures
    /// `params`.
    ///
    /// # Errors
    /// As [`WalkMesh::build`], with [`NavmeshError::BadParams`] for a
    /// size that is not finite and positive (or a negative climb or edge
    /// error).
    pub fn build_with(
        scene: &Scene,
        params: &NavmeshParams,
        forbidden: &ForbiddenSet,
    ) -> Result<Self, NavmeshError> {
        let clock = Instant::now();
        let params = *params;
        params.check()?;
        let trimesh = walkable_trimesh(scene, &params, forbidden);
        let aabb = trimesh.compute_aabb().ok_or(NavmeshError::EmptyScene)?;
        let voxels = Voxels::new(&params)?;
        let across = |extent: f32| (extent / params.cell_size + 0.5) as u64;
        let wide = across(aabb.max.x - aabb.min.x).max(across(aabb.max.z - aabb.min.z));
        let mut mesh = if wide > u64::from(SOLO_CELLS) {
            tiles::build(&trimesh, aabb, &params, &voxels, TILE_CELLS)?
        } else {
            let (polygons, detail) = voxels.polygons(&trimesh, aabb, &params, 0)?;
            Self::from_recast(&polygons, &detail, params)
        };
        mesh.stats.build_ms = clock.elapsed().as_secs_f64() * 1e3;
        Ok(mesh)
    }

    /// [`WalkMesh::build_with`] in square tiles of `tile_cells` cells a
    /// side (Recast's tiled build: each tile voxelised with a border of
    /// the radius and 3 cells, on the rayon pool), the tiles' polygons
    /// joined into one mesh across the tile edges. `build_with` does this
    /// with tiles of 256 cells for a scene over 512 cells across, where
    /// one tile's regions cost far more than its tiles' together.
    ///
    /// # Errors
    /// As [`WalkMesh::build_with`], with [`NavmeshError::BadParams`] for
    /// `tile_cells` 0.
    pub fn build_tiled(
        scene: &Scene,
        params: &NavmeshParams,
        forbidden: &ForbiddenSet,
        tile_cells: u16,
    ) -> Result<Self, NavmeshError> {
        let clock = Instant::now();
        if tile_cells == 0 {
            return Err(NavmeshError::BadParams("tiles of 0 cells".into()));
        }
        params.check()?;
        let trimesh = walkable_trimesh(scene, params, forbidden);
        let aabb = trimesh.compute_aabb().ok_or(NavmeshError::EmptyScene)?;
        let voxels = Voxels::new(params)?;
        let mut mesh = tiles::build(&trimesh, aabb, params, &voxels, tile_cells)?;
        mesh.stats.build_ms = clock.elapsed().as_secs_f64() * 1e3;
        Ok(mesh)
    }

    /// The mesh in this crate's layout: world-space corners, links as
    /// polygon indices, corners in positive xz order.
    fn from_recast(poly: &PolygonNavmesh, detail: &DetailNavmesh, params: NavmeshParams) -> Self {
        let origin = poly.aabb.min;
        let vertices: Vec<Vec3> = poly
            .vertices
            .iter()
            .map(|v| {
                origin
                    + Vec3::new(
                        f32::from(v.x) * poly.cell_size,
                        f32::from(v.y) * poly.cell_height,
                        f32::from(v.z) * poly.cell_size,
                    )
            })
            .collect();
        let (rings, _) = rings(poly, vertices);
        let (detail_start, triangles) = detail_rows(detail, poly.polygon_count());
        Self::assemble(rings, detail_start, triangles, params)
    }

    /// The mesh of polygons `rings` with detail triangles `detail` (polygon
    /// `p`'s are `detail[detail_start[p]..detail_start[p + 1]]`): the
    /// bounds, buckets and edge ends derived from them. The caller has
    /// checked that every index is in range.
    fn assemble(
        rings: Rings,
        detail_start: Vec<u32>,
        detail: Vec<[Vec3; 3]>,
        params: NavmeshParams,
    ) -> Self {
        let Rings {
            vertices,
            start,
            corners,
            links,
        } = rings;
        let count = start.len() - 1;
        let bounds: Vec<[Vec2; 2]> = (0..count)
            .map(|p| {
                corners[start[p] as usize..start[p + 1] as usize]
                    .iter()
                    .fold(
                        [Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)],
                        |[lo, hi], &v| {
                            let q = xz(vertices[v as usize]);
                            [lo.min(q), hi.max(q)]
                        },
                    )
            })
            .collect();
        let grid = query::Buckets::new(&bounds, 4.0 * params.radius);
        let edges = (0..count)
            .flat_map(|p| {
                let ring = &corners[start[p] as usize..start[p + 1] as usize];
                (0..ring.len())
                    .map(|k| [ring[k], ring[(k + 1) % ring.len()]].map(|v| vertices[v as usize]))
            })
            .collect();
        let mut parent: Vec<u32> = (0..count as u32).collect();
        for p in 0..count {
            for &q in &links[start[p] as usize..start[p + 1] as usize] {
                if (q as usize) < count {
                    octree_core::union_find::union(&mut parent, p as u32, q);
                }
            }
        }
        let island = octree_core::union_find::dense_labels(&mut parent).0;
        let mut mesh = Self {
            vertices,
            start,
            corners,
            links,
            edges,
            detail_start,
            detail,
            bounds,
            island,
            grid,
            scratch: crate::search::Scratch::default(),
            params,
            stats: NavmeshStats {
                build_ms: 0.0,
                polygons: count,
                vertices: 0,
                detail_triangles: 0,
                bytes: 0,
            },
        };
        mesh.stats.vertices = mesh.vertices.len();
        mesh.stats.detail_triangles = mesh.detail.len();
        mesh.stats.bytes = mesh.heap_bytes();
        mesh
    }

    /// Heap bytes held.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        self.vertices.len() * size_of::<Vec3>()
            + (self.start.len()
                + self.corners.len()
                + self.links.len()
                + self.detail_start.len()
                + self.island.len())
                * size_of::<u32>()
            + (self.detail.len() * size_of::<[Vec3; 3]>())
            + self.edges.len() * size_of::<[Vec3; 2]>()
            + self.bounds.len() * size_of::<[Vec2; 2]>()
            + self.grid.heap_bytes()
    }

    /// What the build made and took.
    #[must_use]
    pub fn stats(&self) -> NavmeshStats {
        self.stats
    }

    /// The build's voxel sizes and agent figures.
    #[must_use]
    pub fn params(&self) -> NavmeshParams {
        self.params
    }

    /// Number of polygons.
    #[must_use]
    pub fn polygon_count(&self) -> usize {
        self.start.len() - 1
    }

    /// Polygon `p`'s corners, in positive xz order.
    ///
    /// # Panics
    /// When `p` is not a polygon of the mesh.
    #[must_use]
    pub fn polygon(&self, p: usize) -> impl ExactSizeIterator<Item = Vec3> + '_ {
        self.ring(p).iter().map(|&v| self.vertices[v as usize])
    }

    /// Polygon `p`'s neighbours, one slot per edge (the edge from corner
    /// `k` to the next), `None` for a border edge.
    ///
    /// # Panics
    /// When `p` is not a polygon of the mesh.
    #[must_use]
    pub fn neighbours(&self, p: usize) -> impl ExactSizeIterator<Item = Option<u32>> + '_ {
        self.links[self.start[p] as usize..self.start[p + 1] as usize]
            .iter()
            .map(|&q| (q != NONE).then_some(q))
    }

    /// Polygon `p`'s detail triangles (the ground's heights).
    ///
    /// # Panics
    /// When `p` is not a polygon of the mesh.
    #[must_use]
    pub fn detail_triangles(&self, p: usize) -> &[[Vec3; 3]] {
        &self.detail[self.detail_start[p] as usize..self.detail_start[p + 1] as usize]
    }

    fn ring(&self, p: usize) -> &[u32] {
        &self.corners[self.start[p] as usize..self.start[p + 1] as usize]
    }
}

#[cfg(test)]
mod tests;
