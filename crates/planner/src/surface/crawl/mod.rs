//! A crawler's navigation mesh: every face it may use cut into cells
//! where its body fits ([`cells`]), joined across shared edges, across
//! the contacts of the intersection pass, and within a face; and queries
//! over it ([`query`]): A* over the cells, then the funnel through their
//! portals unfolded into one plane, so the path is the shortest over the
//! bends between walls, floors and objects along its cells. No collision
//! test in a query; the path is checked as every answer is.

mod cells;
mod portals;
mod query;
mod saved;

pub use saved::RawCrawlMesh;

use std::time::Instant;

use glam::Vec3;
use octree_core::contacts::contacts_between_groups;
use octree_core::predicates::TriangleContact;
use octree_core::union_find;
use rayon::prelude::*;

use super::{NONE, SurfaceMesh, SurfaceModel};
use cells::FaceCells;
use portals::Side;

/// How far paths keep off walls' ends and portals' ends, in the
/// crawler's foot marker heights (its lowest marker, just above the
/// face): a path that grazes a corner where walls meet crosses the one
/// it runs past.
const CAP: f32 = 2.0;

/// How far, in the scene's tolerances, a cell's edge may lie off the line
/// where two faces meet (welded corners may be that far apart).
const MATCH: f32 = 1.5;

/// How far apart, in body heights, a portal between faces is tested.
const STEP: f32 = 1.0;

/// What a crawler's mesh holds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CrawlMeshStats {
    /// Cells (triangles where the body fits).
    pub cells: usize,
    /// Portals, each direction counted.
    pub portals: usize,
    /// Connected components of the cells.
    pub components: usize,
    /// Heap bytes of the mesh.
    pub bytes: usize,
    /// Build time, milliseconds.
    pub build_ms: f64,
}

/// A crawler's navigation mesh over a [`SurfaceModel`]'s faces.
#[derive(Debug)]
pub struct CrawlMesh {
    /// Per cell: its face and corners (counter-clockwise from the front).
    face: Vec<u32>,
    corners: Vec<[Vec3; 3]>,
    /// Face `f`'s cells are `face_start[f]..face_start[f + 1]`.
    face_start: Vec<u32>,
    /// Cell `c`'s portals are `portal_start[c]..portal_start[c + 1]`: the
    /// cell across and the shared segment.
    portal_start: Vec<u32>,
    portal_to: Vec<u32>,
    portal_seg: Vec<[Vec3; 2]>,
    /// Per cell: its connected component.
    component: Vec<u32>,
    scratch: crate::search::Scratch,
    /// What it holds and how long it took.
    pub stats: CrawlMeshStats,
}

/// A portal before the mesh is put together: the two cells (numbered
/// over every face) and the segment they share.
type Pair = (u32, u32, [Vec3; 2]);

/// The faces' cells numbered one after another.
struct Laid {
    face: Vec<u32>,
    corners: Vec<[Vec3; 3]>,
    face_start: Vec<u32>,
}

impl Laid {
    fn new(faces: &[FaceCells]) -> Self {
        let mut face_start = Vec::with_capacity(faces.len() + 1);
        let (mut face, mut corners) = (Vec::new(), Vec::new());
        for (f, cells) in faces.iter().enumerate() {
            face_start.push(corners.len() as u32);
            face.extend(std::iter::repeat_n(f as u32, cells.cells.len()));
            corners.extend_from_slice(&cells.cells);
        }
        face_start.push(corners.len() as u32);
        Self {
            face,
            corners,
            face_start,
        }
    }

    /// The portals within each face.
    fn inner(&self, faces: &[FaceCells]) -> Vec<Pair> {
        let mut pairs = Vec::new();
        for (f, cells) in faces.iter().enumerate() {
            let base = self.face_start[f];
            pairs.extend(
                cells
                    .inner
                    .iter()
                    .map(|&(a, b, seg)| (base + a, base + b, seg)),
            );
        }
        pairs
    }
}

/// A contact between two faces the crawler may use: the faces and the
/// segments where they meet (a coplanar overlap's outline).
type Meeting = (u32, u32, Vec<[Vec3; 2]>);

impl SurfaceModel {
    /// Builds a crawler's navigation mesh (`None` for walkers): the
    /// faces' cells in parallel, then their portals.
    #[must_use]
    pub fn build_crawl_mesh(&self) -> Option<CrawlMesh> {
        if !self.body.crawl {
            return None;
        }
        let clock = Instant::now();
        let mesh = SurfaceMesh::new(&self.scene);
        let contacts = self.crawl_contacts(&mesh);
        let mut cuts: Vec<Vec<[Vec3; 2]>> = vec![Vec::new(); self.scene.triangles().len()];
        for (a, b, segs) in &contacts {
            cuts[*a as usize].extend_from_slice(segs);
            cuts[*b as usize].extend_from_slice(segs);
        }
        let faces: Vec<FaceCells> = (0..cuts.len())
            .into_par_iter()
            .map(|f| {
                if self.allowed[f] {
                    cells::face_cells(self, f as u32, &cuts[f])
                } else {
                    FaceCells::default()
                }
            })
            .collect();
        let laid = Laid::new(&faces);
        let mut pairs = laid.inner(&faces);
        self.join_faces(&mesh, &contacts, (&faces, &laid), &mut pairs);
        let pairs = self.trim_ends(pairs, &laid);
        let mut out = CrawlMesh::assemble(laid, &pairs);
        out.stats.build_ms = clock.elapsed().as_secs_f64() * 1e3;
        Some(out)
    }

    /// The contacts of the intersection pass between faces the crawler
    /// may use.
    fn crawl_contacts(&self, mesh: &SurfaceMesh) -> Vec<Meeting> {
        let scene = &*self.scene;
        contacts_between_groups(scene, &self.tree, &mesh.contact_groups(scene), self.eps)
            .into_iter()
            .filter(|c| self.allowed[c.a as usize] && self.allowed[c.b as usize])
            .map(|c| {
                let segs = match &c.shape {
                    TriangleContact::Segment([p, q]) => vec![[p.as_vec3(), q.as_vec3()]],
                    TriangleContact::Coplanar(poly) => (0..poly.len())
                        .map(|i| [poly[i].as_vec3(), poly[(i + 1) % poly.len()].as_vec3()])
                        .collect(),
                };
                (c.a, c.b, segs)
            })
            .collect()
    }

    /// How far inside a face a crossing is tested from: a few foot
    /// heights, clear of the corner where the faces meet.
    fn crossing_reach(&self) -> f32 {
        4.0 * CAP * self.body.heights[0]
    }

    /// Whether the crawler crosses at `p` from face `fa` (coming from
    /// direction `wa` in it) onto face `fb` (going on along `wb`): both
    /// moves tested as the graph tests its moves.
    fn crosses_at(&self, p: Vec3, (wa, fa): (Vec3, u32), (wb, fb): (Vec3, u32)) -> bool {
        let reach = self.crossing_reach();
        self.move_ok(p + wa * reach, p, fa, NONE, NONE)
            && self.move_ok(p, p + wb * reach, fb, NONE, NONE)
    }

    /// The portals between faces: across shared edges, and across
    /// contacts (where each cell must lie in front of the other face).
    fn join_faces(
        &self,
        mesh: &SurfaceMesh,
        contacts: &[Meeting],
        (faces, laid): (&[FaceCells], &Laid),
        pairs: &mut Vec<Pair>,
    ) {
        let scene = &*self.scene;
        let triangle = |t: u32| scene.triangle(t as usize);
        let side = |f: usize| Side {
            cells: &faces[f],
            base: laid.face_start[f],
            normal: self.normal[f],
            face: f as u32,
        };
        let crossing =
            |p: Vec3, wa: Vec3, fa: u32, wb: Vec3, fb: u32| self.crosses_at(p, (wa, fa), (wb, fb));
        let spacing = (
            MATCH * self.eps,
            STEP * self.body.heights[2].max(self.body.foot),
        );
        for f in (0..faces.len()).filter(|&f| self.allowed[f]) {
            let tri = scene.triangle(f);
            for k in 0..3 {
                for &g in mesh.across(f, k) {
                    if (g as usize) > f && self.allowed[g as usize] {
                        let line = [tri[k], tri[(k + 1) % 3]];
                        let sides = (&side(f), &side(g as usize));
                        portals::meet(line, sides, &triangle, &crossing, false, spacing, pairs);
                    }
                }
            }
        }
        for (a, b, segs) in contacts {
            for &line in segs {
                let sides = (&side(*a as usize), &side(*b as usize));
                portals::meet(line, sides, &triangle, &crossing, true, spacing, pairs);
            }
        }
    }

    /// The portals with each end where the crawler cannot cross (a
    /// corner where walls meet, which a path through the end grazes)
    /// moved in along the portal.
    fn trim_ends(&self, pairs: Vec<Pair>, laid: &Laid) -> Vec<Pair> {
        let margin = 2.0 * CAP * self.body.heights[0];
        let reach = self.crossing_reach();
        // Every way into a cell from a point of its border: to its
        // corners and its centroid.
        let ways = |c: u32, p: Vec3| {
            let [x, y, z] = laid.corners[c as usize];
            [x, y, z, (x + y + z) / 3.0]
                .into_iter()
                .map(move |q| q - p)
                .filter(move |d| d.length() > margin)
                .map(Vec3::normalize)
        };
        pairs
            .into_par_iter()
            .map(|(a, b, [p, q])| {
                let (fa, fb) = (laid.face[a as usize], laid.face[b as usize]);
                let blocked = |x: Vec3| {
                    ways(a, x).any(|w| !self.move_ok(x + w * reach, x, fa, NONE, NONE))
                        || ways(b, x).any(|w| !self.move_ok(x, x + w * reach, fb, NONE, NONE))
                };
                let len = p.distance(q);
                let e = if len > 0.0 { (q - p) / len } else { Vec3::ZERO };
                let step = margin.min(0.5 * len);
                let p2 = if blocked(p) { p + e * step } else { p };
                let q2 = if blocked(q) { q - e * step } else { q };
                (a, b, [p2, q2])
            })
            .collect()
    }
}

impl CrawlMesh {
    /// The mesh of `laid`'s cells joined by `pairs` (each both ways).
    fn assemble(laid: Laid, pairs: &[Pair]) -> Self {
        let n_cells = laid.corners.len();
        let mut directed: Vec<Pair> = pairs
            .iter()
            .flat_map(|&(a, b, s)| [(a, b, s), (b, a, s)])
            .filter(|&(a, b, _)| a != b)
            .collect();
        directed.sort_by_key(|p| (p.0, p.1));
        let mut portal_start = vec![0u32; n_cells + 1];
        for &(a, ..) in &directed {
            portal_start[a as usize + 1] += 1;
        }
        for c in 0..n_cells {
            portal_start[c + 1] += portal_start[c];
        }
        let mut parent: Vec<u32> = (0..n_cells as u32).collect();
        for &(a, b, _) in &directed {
            union_find::union(&mut parent, a, b);
        }
        let (component, components) = union_find::dense_labels(&mut parent);
        let mut out = Self {
            face: laid.face,
            corners: laid.corners,
            face_start: laid.face_start,
            portal_start,
            portal_to: directed.iter().map(|p| p.1).collect(),
            portal_seg: directed.iter().map(|p| p.2).collect(),
            component,
            scratch: crate::search::Scratch::default(),
            stats: CrawlMeshStats {
                components,
                ..CrawlMeshStats::default()
            },
        };
        out.stats.cells = n_cells;
        out.stats.portals = out.portal_to.len();
        out.stats.bytes = out.heap_bytes();
        out
    }
}

impl CrawlMesh {
    /// Heap bytes of the mesh's arrays.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.face.len() * 4
            + self.corners.len() * 36
            + self.face_start.len() * 4
            + self.portal_start.len() * 4
            + self.portal_to.len() * 4
            + self.portal_seg.len() * 24
            + self.component.len() * 4
    }

    /// The cells of face `f`.
    fn cells_of(&self, f: u32) -> std::ops::Range<u32> {
        self.face_start[f as usize]..self.face_start[f as usize + 1]
    }

    /// Cell `c`'s portals: the cells across and the shared segments.
    fn portals(&self, c: u32) -> impl Iterator<Item = (u32, [Vec3; 2])> + '_ {
        let r = self.portal_start[c as usize] as usize..self.portal_start[c as usize + 1] as usize;
        self.portal_to[r.clone()]
            .iter()
            .copied()
            .zip(self.portal_seg[r].iter().copied())
    }

    /// The cells' corners and faces, for drawing.
    pub fn cells(&self) -> impl Iterator<Item = (u32, [Vec3; 3])> + '_ {
        self.face.iter().copied().zip(self.corners.iter().copied())
    }

    /// What to draw: the cells' edges no portal runs along (where the
    /// mesh ends: walls, ledges, blocked ground), and every portal between
    /// faces once (those within a face would cover the faces).
    #[must_use]
    pub fn outline(&self) -> (Vec<[Vec3; 2]>, Vec<[Vec3; 2]>) {
        let mut borders = Vec::new();
        for c in 0..self.corners.len() as u32 {
            let [a, b, d] = self.corners[c as usize];
            for edge in [[a, b], [b, d], [d, a]] {
                let len = edge[0].distance(edge[1]);
                let tol = 1e-4 * len.max(1e-3);
                let covered = self.portals(c).any(|(_, [p, q])| {
                    portals::along(edge, [p, q], tol).is_some() && p.distance(q) >= 0.5 * len
                });
                if !covered {
                    borders.push(edge);
                }
            }
        }
        let between = (0..self.corners.len() as u32)
            .flat_map(|c| {
                self.portals(c)
                    .filter(move |&(d, _)| d > c && self.face[d as usize] != self.face[c as usize])
                    .map(|(_, s)| s)
            })
            .collect();
        (borders, between)
    }

    /// Every portal once: its shared segment.
    #[must_use]
    pub fn portal_segments(&self) -> Vec<[Vec3; 2]> {
        (0..self.corners.len() as u32)
            .flat_map(|c| self.portals(c).filter(move |&(d, _)| d > c).map(|(_, s)| s))
            .collect()
    }
}
