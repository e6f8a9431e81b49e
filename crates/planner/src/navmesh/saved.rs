//! A navigation mesh as the store keeps it ([`RawWalkMesh`]), and the
//! checks that make one read back from a file safe to query.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::{NONE, NavmeshError, NavmeshParams, Rings, WalkMesh};

/// A [`WalkMesh`]'s own arrays, without what is derived from them (the
/// bounds, buckets and edge ends): what the store writes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawWalkMesh {
    /// What it was built with.
    pub params: NavmeshParams,
    /// How long its build took, milliseconds.
    pub build_ms: f64,
    /// Polygon corners (local frame).
    pub vertices: Vec<[f32; 3]>,
    /// Polygon `p`'s corners are `corners[start[p]..start[p + 1]]`.
    pub start: Vec<u32>,
    /// Corner indices, in positive xz order per polygon.
    pub corners: Vec<u32>,
    /// Per corner slot, the polygon across its edge, or `u32::MAX`.
    pub links: Vec<u32>,
    /// Polygon `p`'s detail triangles are
    /// `detail[detail_start[p]..detail_start[p + 1]]`.
    pub detail_start: Vec<u32>,
    /// Detail triangles (the ground's heights).
    pub detail: Vec<[[f32; 3]; 3]>,
}

/// Whether `rows` are row starts over `len` items: from 0, never
/// decreasing, ending at `len`, each row at least `least` long.
fn rows_are_sound(rows: &[u32], len: usize, least: u32) -> bool {
    rows.first() == Some(&0)
        && rows.last().is_some_and(|&l| l as usize == len)
        && rows.windows(2).all(|w| w[1] >= w[0].saturating_add(least))
}

impl WalkMesh {
    /// The mesh's arrays, for the store.
    #[must_use]
    pub fn to_raw(&self) -> RawWalkMesh {
        RawWalkMesh {
            params: self.params,
            build_ms: self.stats.build_ms,
            vertices: self.vertices.iter().map(Vec3::to_array).collect(),
            start: self.start.clone(),
            corners: self.corners.clone(),
            links: self.links.clone(),
            detail_start: self.detail_start.clone(),
            detail: self
                .detail
                .iter()
                .map(|t| t.map(|v| v.to_array()))
                .collect(),
        }
    }

    /// The mesh of `raw`, after checking what a query relies on: sizes
    /// finite and positive, every number finite, polygons of at least
    /// three corners that index existing corners, links to existing
    /// polygons that link back, detail rows within the triangles.
    ///
    /// # Errors
    /// [`NavmeshError::Invalid`] naming the first array that breaks one,
    /// or [`NavmeshError::BadParams`].
    pub fn from_raw(raw: RawWalkMesh) -> Result<Self, NavmeshError> {
        raw.params.check()?;
        let invalid = |what: &str| Err(NavmeshError::Invalid(what.to_owned()));
        let polygons = raw.start.len().saturating_sub(1);
        if !rows_are_sound(&raw.start, raw.corners.len(), 3) || polygons >= NONE as usize {
            return invalid("the polygon rows do not cover the corners");
        }
        if !(raw.build_ms.is_finite() && raw.vertices.iter().flatten().all(|c| c.is_finite())) {
            return invalid("a polygon corner or the build time is not finite");
        }
        if raw
            .corners
            .iter()
            .any(|&v| v as usize >= raw.vertices.len())
        {
            return invalid("a polygon names a corner that does not exist");
        }
        if raw.links.len() != raw.corners.len() {
            return invalid("the links do not match the corner slots");
        }
        let links_back = (0..polygons).all(|p| {
            raw.links[raw.start[p] as usize..raw.start[p + 1] as usize]
                .iter()
                .all(|&q| {
                    q == NONE
                        || ((q as usize) < polygons
                            && raw.links[raw.start[q as usize] as usize
                                ..raw.start[q as usize + 1] as usize]
                                .contains(&(p as u32)))
                })
        });
        if !links_back {
            return invalid("a link names a polygon that does not exist or does not link back");
        }
        if raw.detail_start.len() != polygons + 1
            || !rows_are_sound(&raw.detail_start, raw.detail.len(), 0)
        {
            return invalid("the detail rows do not cover the detail triangles");
        }
        if !raw.detail.iter().flatten().flatten().all(|c| c.is_finite()) {
            return invalid("a detail triangle is not finite");
        }
        let rings = Rings {
            vertices: raw.vertices.into_iter().map(Vec3::from_array).collect(),
            start: raw.start,
            corners: raw.corners,
            links: raw.links,
        };
        let detail = raw
            .detail
            .into_iter()
            .map(|t| t.map(Vec3::from_array))
            .collect();
        let mut mesh = Self::assemble(rings, raw.detail_start, detail, raw.params);
        mesh.stats.build_ms = raw.build_ms;
        Ok(mesh)
    }
}

/// A box walker's navigation meshes as the store keeps them, with the
/// forbidden objects they were built without (their key, with each mesh's
/// parameters).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedNavmesh {
    /// Indices of the objects whose faces were not walkable.
    pub forbidden: Vec<u32>,
    /// The meshes, in the order queries try them.
    pub meshes: Vec<RawWalkMesh>,
    /// A crawler's mesh (then `meshes` is empty).
    pub crawl: Option<crate::surface::RawCrawlMesh>,
}
