//! A crawler's mesh as the store keeps it ([`RawCrawlMesh`]), and the
//! checks that make one read back from a file safe to query.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::{CrawlMesh, CrawlMeshStats};
use crate::surface::SurfaceModel;

/// A [`CrawlMesh`]'s arrays with the key it was built for (the body's
/// size and the faces it may use): what the store writes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawCrawlMesh {
    /// What the body was built with: its marker heights along the
    /// normal, its foot and the scene's tolerance, metres.
    pub body: [f32; 5],
    /// Per scene triangle, whether the crawler may use it (forbidden
    /// objects' faces and degenerate ones may not).
    pub allowed: Vec<bool>,
    /// How long its build took, milliseconds.
    pub build_ms: f64,
    /// Per cell: its face.
    pub face: Vec<u32>,
    /// Per cell: its corners (local frame).
    pub corners: Vec<[[f32; 3]; 3]>,
    /// Face `f`'s cells are `face_start[f]..face_start[f + 1]`.
    pub face_start: Vec<u32>,
    /// Cell `c`'s portals are `portal_start[c]..portal_start[c + 1]`.
    pub portal_start: Vec<u32>,
    /// Per portal: the cell across.
    pub portal_to: Vec<u32>,
    /// Per portal: the segment the two cells share.
    pub portal_seg: Vec<[[f32; 3]; 2]>,
    /// Per cell: its connected component.
    pub component: Vec<u32>,
}

/// Whether `rows` are row starts over `len` items: from 0, never
/// decreasing, ending at `len`.
fn rows_are_sound(rows: &[u32], len: usize) -> bool {
    rows.first() == Some(&0)
        && rows.last().is_some_and(|&l| l as usize == len)
        && rows.windows(2).all(|w| w[1] >= w[0])
}

impl CrawlMesh {
    /// The mesh's arrays, keyed by `model`'s crawler and faces, for the
    /// store.
    #[must_use]
    pub fn to_raw(&self, model: &SurfaceModel) -> RawCrawlMesh {
        RawCrawlMesh {
            body: model.crawl_key(),
            allowed: model.allowed.clone(),
            build_ms: self.stats.build_ms,
            face: self.face.clone(),
            corners: self
                .corners
                .iter()
                .map(|c| c.map(|v| v.to_array()))
                .collect(),
            face_start: self.face_start.clone(),
            portal_start: self.portal_start.clone(),
            portal_to: self.portal_to.clone(),
            portal_seg: self
                .portal_seg
                .iter()
                .map(|s| s.map(|v| v.to_array()))
                .collect(),
            component: self.component.clone(),
        }
    }

    /// The mesh of `raw` for `model`, or `Ok(None)` when `raw` was built
    /// for another crawler or other faces (then it is built again).
    /// Before it is used, what a query relies on is checked: one face row
    /// per scene triangle, each cell in its face's row and on a face the
    /// crawler may use, every number finite, portals to existing cells,
    /// components within the cells.
    ///
    /// # Errors
    /// A message naming the first array that breaks one.
    pub fn from_raw(raw: RawCrawlMesh, model: &SurfaceModel) -> Result<Option<Self>, String> {
        if raw.body != model.crawl_key() || raw.allowed != model.allowed {
            return Ok(None);
        }
        let cells = raw.face.len();
        let faces = model.allowed.len();
        if raw.face_start.len() != faces + 1 || !rows_are_sound(&raw.face_start, cells) {
            return Err("the crawler mesh's face rows do not cover its cells".into());
        }
        let in_row = (0..faces).all(|f| {
            let row = raw.face_start[f] as usize..raw.face_start[f + 1] as usize;
            (row.is_empty() || model.allowed[f]) && raw.face[row].iter().all(|&g| g as usize == f)
        });
        if !in_row {
            return Err("a crawler mesh cell lies outside its face's row".into());
        }
        if raw.corners.len() != cells || raw.component.len() != cells {
            return Err("the crawler mesh's corners or components are not one a cell".into());
        }
        if raw.component.iter().any(|&c| c as usize >= cells) {
            return Err("a crawler mesh component is not a cell's".into());
        }
        if raw.portal_start.len() != cells + 1
            || !rows_are_sound(&raw.portal_start, raw.portal_to.len())
            || raw.portal_seg.len() != raw.portal_to.len()
        {
            return Err("the crawler mesh's portal rows do not cover its portals".into());
        }
        if raw.portal_to.iter().any(|&c| c as usize >= cells) {
            return Err("a crawler mesh portal leads to no cell".into());
        }
        let finite = raw.build_ms.is_finite()
            && raw
                .corners
                .iter()
                .flatten()
                .flatten()
                .all(|v| v.is_finite())
            && raw
                .portal_seg
                .iter()
                .flatten()
                .flatten()
                .all(|v| v.is_finite());
        if !finite {
            return Err("a crawler mesh corner, portal or build time is not finite".into());
        }
        let mut components: Vec<u32> = raw.component.clone();
        components.sort_unstable();
        components.dedup();
        let mut mesh = Self {
            face: raw.face,
            corners: raw
                .corners
                .iter()
                .map(|c| c.map(Vec3::from_array))
                .collect(),
            face_start: raw.face_start,
            portal_start: raw.portal_start,
            portal_to: raw.portal_to,
            portal_seg: raw
                .portal_seg
                .iter()
                .map(|s| s.map(Vec3::from_array))
                .collect(),
            component: raw.component,
            scratch: crate::search::Scratch::default(),
            stats: CrawlMeshStats {
                cells,
                components: components.len(),
                build_ms: raw.build_ms,
                ..CrawlMeshStats::default()
            },
        };
        mesh.stats.portals = mesh.portal_to.len();
        mesh.stats.bytes = mesh.heap_bytes();
        Ok(Some(mesh))
    }
}

impl SurfaceModel {
    /// The body figures a crawler's mesh depends on (see
    /// [`RawCrawlMesh::body`]).
    fn crawl_key(&self) -> [f32; 5] {
        let [a, b, c] = self.body.heights;
        [a, b, c, self.body.foot, self.eps]
    }
}
