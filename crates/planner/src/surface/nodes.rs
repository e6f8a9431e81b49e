//! The graph's nodes and arcs: welded vertices, points along edges, a
//! lattice inside each face, points along contacts, walkers' step links,
//! and the arcs between nodes of one face.

use std::collections::{HashMap, HashSet};

use glam::{I64Vec3, Vec3};
use octree_core::Scene;
use octree_core::contacts::Contact;
use octree_core::predicates::TriangleContact;
use rayon::prelude::*;

use super::body::Body;
use super::graph::Rows;
use super::{NONE, SurfaceMesh};
use crate::collide::{TriangleBvh, closest_on_triangle};

/// Nodes as they are gathered.
#[derive(Default)]
pub(super) struct NodeSet {
    pub(super) pos: Vec<Vec3>,
    pub(super) seg: Vec<u32>,
    pub(super) segs: Vec<[Vec3; 2]>,
    pub(super) contact: Vec<u32>,
    pub(super) contact_faces: Vec<[u32; 2]>,
    /// (node, face) pairs.
    pub(super) membership: Vec<(u32, u32)>,
}

/// Nodes of each welded edge: (first, count) of its inner points.
pub(super) type EdgeNodes = HashMap<(u32, u32), (u32, u32)>;

/// What the step and gap links need.
pub(super) struct LinkInput<'a> {
    pub(super) scene: &'a Scene,
    pub(super) mesh: &'a SurfaceMesh,
    pub(super) bvh: &'a TriangleBvh,
    pub(super) allowed: &'a [bool],
    pub(super) body: &'a Body,
    pub(super) vnode: &'a [u32],
    pub(super) edge_nodes: &'a EdgeNodes,
}

impl NodeSet {
    pub(super) fn push(&mut self, p: Vec3, seg: u32, contact: u32) -> u32 {
        self.pos.push(p);
        self.seg.push(seg);
        self.contact.push(contact);
        (self.pos.len() - 1) as u32
    }

    /// A node per welded vertex of an allowed face (on every allowed face
    /// round it), and points along each welded edge (on every allowed face
    /// of it). Returns the vertex nodes and the edges' node ranges.
    pub(super) fn add_vertices_and_edges(
        &mut self,
        scene: &Scene,
        mesh: &SurfaceMesh,
        allowed: &[bool],
        spacing: f32,
    ) -> (Vec<u32>, EdgeNodes) {
        let n_tri = allowed.len();
        let mut vpos = vec![Vec3::ZERO; mesh.vertex_count()];
        for t in 0..n_tri {
            let (c, p) = (mesh.corners(t), scene.triangle(t));
            for k in 0..3 {
                vpos[c[k] as usize] = p[k];
            }
        }
        let mut vnode = vec![NONE; mesh.vertex_count()];
        for t in (0..n_tri).filter(|&t| allowed[t]) {
            for v in mesh.corners(t) {
                if vnode[v as usize] == NONE {
                    vnode[v as usize] = self.push(vpos[v as usize], NONE, NONE);
                }
                self.membership.push((vnode[v as usize], t as u32));
            }
        }
        let mut edge_nodes = EdgeNodes::new();
        for t in (0..n_tri).filter(|&t| allowed[t]) {
            let c = mesh.corners(t);
            for k in 0..3 {
                let (va, vb) = (c[k], c[(k + 1) % 3]);
                let key = (va.min(vb), va.max(vb));
                if edge_nodes.contains_key(&key) {
                    continue;
                }
                let (a, b) = (vpos[key.0 as usize], vpos[key.1 as usize]);
                let n = ((a.distance(b) / spacing).ceil() as u32).max(1);
                let first = self.pos.len() as u32;
                let s = self.segs.len() as u32;
                self.segs.push([a, b]);
                let faces: Vec<u32> = std::iter::once(t as u32)
                    .chain(
                        mesh.across(t, k)
                            .iter()
                            .copied()
                            .filter(|&u| allowed[u as usize]),
                    )
                    .collect();
                for i in 1..n {
                    let node = self.push(a.lerp(b, i as f32 / n as f32), s, NONE);
                    for &f in &faces {
                        self.membership.push((node, f));
                    }
                }
                edge_nodes.insert(key, (first, n - 1));
            }
        }
        (vnode, edge_nodes)
    }

    /// A lattice inside each allowed face.
    pub(super) fn add_lattices(
        &mut self,
        scene: &Scene,
        allowed: &[bool],
        normal: &[Vec3],
        spacing: f32,
    ) {
        let lattice: Vec<Vec<Vec3>> = (0..allowed.len())
            .into_par_iter()
            .map(|t| {
                if allowed[t] {
                    lattice_points(scene.triangle(t), normal[t], spacing)
                } else {
                    Vec::new()
                }
            })
            .collect();
        for (t, points) in lattice.into_iter().enumerate() {
            for p in points {
                let node = self.push(p, NONE, NONE);
                self.membership.push((node, t as u32));
            }
        }
    }

    /// Points along each contact between two allowed faces, on both.
    /// Returns the contacts used.
    pub(super) fn add_contacts(
        &mut self,
        contacts: &[Contact],
        allowed: &[bool],
        spacing: f32,
    ) -> usize {
        let mut used = 0;
        for c in contacts {
            if !(allowed[c.a as usize] && allowed[c.b as usize]) {
                continue;
            }
            used += 1;
            let pieces: Vec<[Vec3; 2]> = match &c.shape {
                TriangleContact::Segment([p, q]) => vec![[p.as_vec3(), q.as_vec3()]],
                TriangleContact::Coplanar(poly) => (0..poly.len())
                    .map(|i| [poly[i].as_vec3(), poly[(i + 1) % poly.len()].as_vec3()])
                    .collect(),
            };
            let id = self.contact_faces.len() as u32;
            self.contact_faces.push([c.a, c.b]);
            for [p, q] in pieces {
                let s = self.segs.len() as u32;
                self.segs.push([p, q]);
                let n = ((p.distance(q) / spacing).ceil() as u32).max(1);
                for i in 0..=n {
                    let node = self.push(p.lerp(q, i as f32 / n as f32), s, id);
                    self.membership.push((node, c.a));
                    self.membership.push((node, c.b));
                }
            }
        }
        used
    }

    /// Step links (walkers) and gap links (crawlers) from the nodes of
    /// border edges (no allowed face across) to the nearest points of up to
    /// four allowed faces within reach that share no vertex with the edge's
    /// face. Returns the links, both directions.
    pub(super) fn add_links(&mut self, input: &LinkInput) -> Vec<(u32, u32)> {
        let LinkInput {
            scene,
            mesh,
            bvh,
            allowed,
            body,
            vnode,
            edge_nodes,
        } = *input;
        let mut links = Vec::new();
        let shares_vertex = |t: usize, u: usize| {
            let (a, b) = (mesh.corners(t), mesh.corners(u));
            a.iter().any(|v| b.contains(v))
        };
        let reach = if body.crawl {
            Vec3::splat(body.reach)
        } else {
            Vec3::new(body.reach, body.max_step.max(body.reach), body.reach)
        };
        let mut seen: HashSet<(u32, u32)> = HashSet::new();
        for t in (0..allowed.len()).filter(|&t| allowed[t]) {
            let c = mesh.corners(t);
            for k in 0..3 {
                if mesh.across(t, k).iter().any(|&u| allowed[u as usize]) {
                    continue;
                }
                let (va, vb) = (c[k], c[(k + 1) % 3]);
                let key = (va.min(vb), va.max(vb));
                if !seen.insert(key) {
                    continue;
                }
                let (first, count) = edge_nodes[&key];
                let sources = [vnode[va as usize], vnode[vb as usize]]
                    .into_iter()
                    .chain(first..first + count);
                for s in sources {
                    let p = self.pos[s as usize];
                    let mut found: Vec<(f32, u32, Vec3)> = Vec::new();
                    bvh.any_in_box(p - reach, p + reach, |g| {
                        let g = g as usize;
                        if !allowed[g] || g == t || shares_vertex(t, g) {
                            return false;
                        }
                        let q = closest_on_triangle(
                            p.as_dvec3(),
                            scene.triangle(g).map(Vec3::as_dvec3),
                        )
                        .as_vec3();
                        let d = q - p;
                        let within = if body.crawl {
                            d.length() <= body.reach
                        } else {
                            d.y.abs() <= body.max_step && d.x.hypot(d.z) <= body.reach
                        };
                        if within {
                            found.push((d.length(), g as u32, q));
                        }
                        false
                    });
                    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    for &(_, g, q) in found.iter().take(4) {
                        let node = self.push(q, NONE, NONE);
                        self.membership.push((node, g));
                        links.push((s, node));
                        links.push((node, s));
                    }
                }
            }
        }
        links
    }
}

/// Moves within each face between its nodes within `radius` (every pair
/// on faces of at most 16 nodes), as (from, to, face).
pub(super) fn face_arcs(pos: &[Vec3], face_nodes: &Rows, radius: f32) -> Vec<(u32, u32, u32)> {
    let faces = face_nodes.start.len() - 1;
    let per_face: Vec<Vec<(u32, u32, u32)>> = (0..faces)
        .into_par_iter()
        .map(|f| {
            let nodes = face_nodes.get(f);
            let mut out = Vec::new();
            if nodes.len() <= 16 {
                for &a in nodes {
                    for &b in nodes {
                        if a != b {
                            out.push((a, b, f as u32));
                        }
                    }
                }
                return out;
            }
            let cell = |p: Vec3| (p / radius).floor().as_i64vec3();
            let mut grid: HashMap<I64Vec3, Vec<u32>> = HashMap::new();
            for &a in nodes {
                grid.entry(cell(pos[a as usize])).or_default().push(a);
            }
            for &a in nodes {
                let pa = pos[a as usize];
                let c = cell(pa);
                for dz in -1..=1 {
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            let Some(list) = grid.get(&(c + I64Vec3::new(dx, dy, dz))) else {
                                continue;
                            };
                            for &b in list {
                                if b != a && pa.distance(pos[b as usize]) <= radius {
                                    out.push((a, b, f as u32));
                                }
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    per_face.into_iter().flatten().collect()
}

/// Lattice points of the global grid (spacing `d`) over the two axes
/// farthest from normal `n`, lifted onto triangle `t`, at least `d / 4`
/// inside its edges.
pub(super) fn lattice_points(t: [Vec3; 3], n: Vec3, d: f32) -> Vec<Vec3> {
    let axis = n.abs().max_position();
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let lo = t[0].min(t[1]).min(t[2]);
    let hi = t[0].max(t[1]).max(t[2]);
    let margin = 0.25 * d;
    let mut out = Vec::new();
    let (i0, i1) = ((lo[i] / d).ceil() as i64, (hi[i] / d).floor() as i64);
    let (j0, j1) = ((lo[j] / d).ceil() as i64, (hi[j] / d).floor() as i64);
    if i1 < i0 || j1 < j0 {
        return out;
    }
    for gi in i0..=i1 {
        for gj in j0..=j1 {
            let mut p = Vec3::ZERO;
            p[i] = gi as f32 * d;
            p[j] = gj as f32 * d;
            // On the plane: n . (p - t0) = 0, solved for the axis.
            let rest = n[i] * (p[i] - t[0][i]) + n[j] * (p[j] - t[0][j]);
            p[axis] = t[0][axis] - rest / n[axis];
            let inside = (0..3).all(|k| {
                let e = t[(k + 1) % 3] - t[k];
                let len = e.length();
                len > 0.0 && n.dot(e.cross(p - t[k])) / len >= margin
            });
            if inside {
                out.push(p);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_points_lie_inside_on_the_plane() {
        let t = [
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(4.0, 2.0, 0.0),
            Vec3::new(0.0, 1.5, 3.0),
        ];
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        let points = lattice_points(t, n, 0.25);
        // Area 6.2 m^2 (roughly), a point per 1/16 m^2, less the margin.
        assert!(points.len() > 40, "{}", points.len());
        for p in points {
            assert!(n.dot(p - t[0]).abs() < 1e-5);
            let c = closest_on_triangle(p.as_dvec3(), t.map(Vec3::as_dvec3));
            assert!(c.distance(p.as_dvec3()) < 1e-5);
        }
    }
}
