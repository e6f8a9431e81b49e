//! Building the surface graph: which faces the character may use, the
//! nodes and arcs, where the body fits, and the graph's connected
//! components.

use std::sync::atomic::AtomicU8;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::Vec3;
use octree_core::contacts::contacts_between_groups;
use octree_core::union_find;
use octree_core::{BuildLimits, LinearOctree, OctreeError, Scene};
use rayon::prelude::*;

use super::body::{Body, walkable};
use super::moves::MOVE_UNKNOWN;
use super::nearest::NodeTree;
use super::nodes::{LinkInput, NodeSet, face_arcs};
use super::{MarkerSearch, NONE, SurfaceMesh, SurfaceModel, SurfaceStats};
use crate::character::{Character, Role};
use crate::collide::TriangleBvh;
use crate::forbidden::ForbiddenSet;

/// Compressed rows: `items[start[i]..start[i + 1]]`.
#[derive(Clone, Debug, Default)]
pub(super) struct Rows {
    pub(super) start: Vec<u32>,
    pub(super) items: Vec<u32>,
}

impl Rows {
    /// From `(row, item)` pairs; items keep their order within a row.
    pub(super) fn from_pairs(rows: usize, pairs: &[(u32, u32)]) -> Self {
        let mut count = vec![0u32; rows + 1];
        for &(r, _) in pairs {
            count[r as usize + 1] += 1;
        }
        for i in 0..rows {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut items = vec![0; pairs.len()];
        for &(r, x) in pairs {
            items[fill[r as usize] as usize] = x;
            fill[r as usize] += 1;
        }
        Self {
            start: count,
            items,
        }
    }

    /// Which faces each node lies on and which nodes each of the `n_tri`
    /// faces holds, from the nodes' memberships (taken from `nodes`).
    pub(super) fn membership(nodes: &mut NodeSet, n_tri: usize) -> (Self, Self) {
        let n_nodes = nodes.pos.len();
        let mut membership = std::mem::take(&mut nodes.membership);
        membership.sort_unstable();
        membership.dedup();
        let node_faces = Self::from_pairs(n_nodes, &membership);
        let by_face: Vec<(u32, u32)> = membership.iter().map(|&(n, f)| (f, n)).collect();
        drop(membership);
        (node_faces, Self::from_pairs(n_tri, &by_face))
    }

    /// The moves out of each node: to nodes of a common face within 1.5
    /// lattice spacings, and along the links; with each move's face
    /// (`NONE` for a link). Counts both in `stats`.
    pub(super) fn arcs(
        nodes: &NodeSet,
        face_nodes: &Self,
        links: &[(u32, u32)],
        spacing: f32,
        stats: &mut SurfaceStats,
    ) -> (Self, Vec<u32>) {
        let mut arc_list = face_arcs(&nodes.pos, face_nodes, 1.5 * spacing);
        stats.arcs = arc_list.len();
        stats.links = links.len();
        arc_list.extend(links.iter().map(|&(a, b)| (a, b, NONE)));
        arc_list.sort_unstable();
        arc_list.dedup();
        let pairs: Vec<(u32, u32)> = arc_list.iter().map(|&(a, b, _)| (a, b)).collect();
        let arcs = Self::from_pairs(nodes.pos.len(), &pairs);
        (arcs, arc_list.iter().map(|&(_, _, f)| f).collect())
    }

    pub(super) fn get(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    pub(super) fn bytes(&self) -> usize {
        4 * (self.start.len() + self.items.len())
    }
}

impl SurfaceModel {
    /// Builds the graph of `scene` for a walking or crawling `character`,
    /// with the contacts found through `tree` (a triangle octree of the
    /// scene) and the objects of `forbidden` closed to it.
    ///
    /// # Errors
    /// A flying character, bad sizes, a graph over the memory budget, or a
    /// cancelled build.
    pub fn build(
        scene: &Arc<Scene>,
        tree: LinearOctree,
        character: &Character,
        forbidden: &ForbiddenSet,
        max_nodes: usize,
        limits: &BuildLimits,
    ) -> Result<Self, OctreeError> {
        let clock = Instant::now();
        check_surface_character(character)?;
        let s = character.size;
        let eps = scene.eps();
        let body = Body::new(character, eps);
        let n_tri = scene.triangles().len();
        let mesh = SurfaceMesh::new(scene);
        let (forbidden_face, normal, allowed) = classify_faces(scene, forbidden, &body);
        let mut stats = SurfaceStats {
            allowed_faces: allowed.iter().filter(|&&a| a).count(),
            forbidden_faces: forbidden_face.iter().filter(|&&f| f).count(),
            ..SurfaceStats::default()
        };
        let base = if body.crawl {
            0.5 * s.x.min(s.z)
        } else {
            body.foot
        };
        let spacing = choose_spacing(scene, &allowed, base.max(eps * 16.0), max_nodes, limits)?;
        stats.spacing = spacing;

        let built = build_nodes(
            scene,
            &tree,
            &mesh,
            (&allowed, &normal),
            &body,
            spacing,
            limits,
        )?;
        let (mut nodes, links, bvh) = (built.nodes, built.links, built.bvh);
        stats.contacts = built.contacts;
        stats.contacts_ms = built.contacts_ms;
        stats.bvh_ms = built.bvh_ms;
        let (node_faces, face_nodes) = Rows::membership(&mut nodes, n_tri);
        let (arcs, arc_face) = Rows::arcs(&nodes, &face_nodes, &links, spacing, &mut stats);
        let arc_count = arc_face.len();
        let mut model = Self {
            scene: Arc::clone(scene),
            tree,
            bvh,
            markers: MarkerSearch::default(),
            body,
            eps,
            normal,
            allowed,
            forbidden_face,
            pos: nodes.pos,
            seg: nodes.seg,
            segs: nodes.segs,
            contact: nodes.contact,
            contact_faces: nodes.contact_faces,
            node_faces,
            face_nodes,
            arcs,
            arc_face,
            valid: Vec::new(),
            move_cache: (0..arc_count)
                .map(|_| AtomicU8::new(MOVE_UNKNOWN))
                .collect(),
            scratch: Mutex::new(Vec::new()),
            component: Vec::new(),
            nearest: std::sync::OnceLock::new(),
            ground: None,
            stats,
        };
        model.find_valid_nodes();
        model.stats.bytes = model.heap_bytes();
        model.stats.build_ms = clock.elapsed().as_secs_f64() * 1e3;
        Ok(model)
    }

    /// Where the body fits (walkers: the lifted box; crawlers: the column
    /// along each lattice node's face normal), and the graph's components
    /// over those nodes.
    fn find_valid_nodes(&mut self) {
        let n_nodes = self.pos.len();
        let valid: Vec<bool> = (0..n_nodes)
            .into_par_iter()
            .map(|n| {
                let faces = self.node_faces.get(n);
                match faces {
                    [f] => self.fits(self.pos[n], *f),
                    _ if !self.body.crawl => self.fits(self.pos[n], faces[0]),
                    _ => true,
                }
            })
            .collect();
        self.stats.blocked_nodes = valid.iter().filter(|&&v| !v).count();
        self.valid = valid;
        self.component = self.graph_components();
        self.stats.components = self.component.iter().max().map_or(0, |&c| c as usize + 1);
        self.stats.nodes = n_nodes;
    }

    /// The connected components of the graph over the nodes where the
    /// body fits (a union-find over the arcs), ranked by their first node.
    pub(super) fn graph_components(&self) -> Vec<u32> {
        let n = self.pos.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for a in 0..n {
            if !self.valid[a] {
                continue;
            }
            for &b in self.arcs.get(a) {
                if self.valid[b as usize] {
                    union_find::union(&mut parent, a as u32, b);
                }
            }
        }
        union_find::dense_labels(&mut parent).0
    }

    /// The components of the nodes where the body fits on face `f`.
    pub(super) fn face_components(&self, f: u32) -> Vec<u32> {
        let mut c: Vec<u32> = self
            .face_nodes
            .get(f as usize)
            .iter()
            .filter(|&&v| self.valid[v as usize])
            .map(|&v| self.component[v as usize])
            .collect();
        c.sort_unstable();
        c.dedup();
        c
    }

    /// Whether a path from a point on face `sf` to one on `gf` may exist:
    /// the faces are the same, or some node of one shares a component with
    /// some node of the other.
    pub(super) fn may_join(&self, sf: u32, gf: u32) -> bool {
        if sf == gf {
            return true;
        }
        let b = self.face_components(gf);
        self.face_components(sf)
            .iter()
            .any(|c| b.binary_search(c).is_ok())
    }

    /// The node where the body fits, of a component of face `f`'s nodes,
    /// nearest `p` (the least index among the nearest).
    pub(super) fn nearest_node_joined_to(&self, f: u32, p: Vec3) -> Option<u32> {
        let comps = self.face_components(f);
        self.nearest
            .get_or_init(|| NodeTree::new(&self.pos, &self.valid, &self.component))
            .nearest(&self.pos, &comps, p)
    }
}

/// The lattice spacing: `base`, coarsened until the estimated node count
/// is under `max_nodes`; an error when even that is over the memory budget.
pub(super) fn choose_spacing(
    scene: &Scene,
    allowed: &[bool],
    base: f32,
    max_nodes: usize,
    limits: &BuildLimits,
) -> Result<f32, OctreeError> {
    let mut area = 0.0f64;
    let mut edge_length = 0.0f64;
    for t in (0..allowed.len()).filter(|&t| allowed[t]) {
        let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
        area += 0.5 * (b - a).cross(c - a).length();
        edge_length += (b - a).length() + (c - b).length() + (a - c).length();
    }
    let faces = allowed.len() as f64;
    let estimate = |d: f64| area / (d * d) + edge_length / (2.0 * d) + 3.0 * faces;
    let max_nodes = max_nodes.max(1024) as f64;
    let mut spacing = base;
    while estimate(f64::from(spacing)) > max_nodes
        && estimate(f64::from(spacing) * 1.25) < estimate(f64::from(spacing))
    {
        spacing *= 1.25;
    }
    // Positions, indices, memberships and about ten moves a node.
    let per_node = 4 * 4 + 12 * 12;
    let bytes = (estimate(f64::from(spacing)) as u64).saturating_mul(per_node);
    if bytes > limits.memory_budget {
        return Err(OctreeError::OverBudget {
            what: "surface graph".into(),
            estimate: bytes,
            limit: limits.memory_budget,
        });
    }
    Ok(spacing)
}

/// A character surface planning accepts: a walker or crawler, with a
/// finite, positive size.
fn check_surface_character(character: &Character) -> Result<(), OctreeError> {
    let invalid = |message: String| OctreeError::InvalidParameter {
        name: format!("character {:?}", character.name),
        message,
    };
    if character.role == Role::Fly {
        return Err(invalid(
            "flies: surface planning is for walkers and crawlers".into(),
        ));
    }
    character.check_size()
}

/// The graph's nodes and links, and the BVH that found the links.
struct NodeBuild {
    nodes: NodeSet,
    links: Vec<(u32, u32)>,
    bvh: TriangleBvh,
    contacts: usize,
    contacts_ms: f64,
    bvh_ms: f64,
}

/// The nodes on the `(allowed, normal)` faces: vertices and edges, face
/// lattices, contacts (found through `tree`), and walkers' step links.
fn build_nodes(
    scene: &Arc<Scene>,
    tree: &LinearOctree,
    mesh: &SurfaceMesh,
    (allowed, normal): (&[bool], &[Vec3]),
    body: &Body,
    spacing: f32,
    limits: &BuildLimits,
) -> Result<NodeBuild, OctreeError> {
    let mut nodes = NodeSet::default();
    let (vnode, edge_nodes) = nodes.add_vertices_and_edges(scene, mesh, allowed, spacing);
    limits.check_cancel()?;
    nodes.add_lattices(scene, allowed, normal, spacing);
    limits.check_cancel()?;
    let clock_contacts = Instant::now();
    let contacts = contacts_between_groups(scene, tree, &mesh.contact_groups(scene), scene.eps());
    let contacts_ms = clock_contacts.elapsed().as_secs_f64() * 1e3;
    let contacts = nodes.add_contacts(&contacts, allowed, spacing);
    let clock_bvh = Instant::now();
    let bvh = TriangleBvh::new(scene);
    let bvh_ms = clock_bvh.elapsed().as_secs_f64() * 1e3;
    let links = nodes.add_links(&LinkInput {
        scene,
        mesh,
        bvh: &bvh,
        allowed,
        body,
        vnode: &vnode,
        edge_nodes: &edge_nodes,
    });
    limits.check_cancel()?;
    Ok(NodeBuild {
        nodes,
        links,
        bvh,
        contacts,
        contacts_ms,
        bvh_ms,
    })
}

/// Per triangle of `scene`: whether it belongs to a forbidden object, its
/// unit normal (zero when degenerate), and whether the body may stand on
/// it (not forbidden, not degenerate, walkable for walkers).
fn classify_faces(
    scene: &Scene,
    forbidden: &ForbiddenSet,
    body: &Body,
) -> (Vec<bool>, Vec<Vec3>, Vec<bool>) {
    let n_tri = scene.triangles().len();
    let forbidden_face: Vec<bool> = scene
        .triangle_objects()
        .iter()
        .map(|o| forbidden.contains(o.index()))
        .collect();
    let normal: Vec<Vec3> = (0..n_tri)
        .map(|t| {
            let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
            (b - a).cross(c - a).normalize_or_zero().as_vec3()
        })
        .collect();
    let allowed: Vec<bool> = (0..n_tri)
        .map(|t| {
            !forbidden_face[t]
                && normal[t] != Vec3::ZERO
                && (body.crawl || walkable(normal[t], body.cos_slope))
        })
        .collect();
    (forbidden_face, normal, allowed)
}
