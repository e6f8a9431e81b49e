//! Recast's polygon stage with a faster merge: the same polygons as
//! `rerecast`'s `ContourSet::into_polygon_mesh`, in the same order.
//!
//! Recast triangulates each contour and then merges its triangles
//! greedily: at each step the pair of polygons whose shared edge is
//! longest (the first such pair in index order), as long as the merged
//! polygon is convex and has at most `nvp` corners. The port finds that
//! pair by testing every pair of the contour's polygons at every step, n³
//! tests for a contour of n triangles: a quarter of munich's build went
//! there. Only polygons that share an edge can merge, so here each
//! contour keeps its polygons' edges and its mergeable pairs ordered as
//! Recast picks them, and a merge updates the pairs of the few polygons
//! it changes.
//!
//! The port does the triangulation (`into_polygon_mesh` with three
//! corners a polygon merges nothing); this module merges each contour's
//! run of triangles, then links the polygons and marks the tile-edge
//! portals as the port does.

use std::cmp::Reverse;
use std::collections::{BTreeSet, HashMap};

use glam::U16Vec3;
use rerecast::{ContourSet, PolygonNavmesh, RegionId, RegionVertexId};

use super::NavmeshError;

const NO_INDEX: u16 = PolygonNavmesh::NO_INDEX;

/// The polygon mesh of `contours`, at most `nvp` corners a polygon:
/// equal to `contours.into_polygon_mesh(nvp)`.
///
/// Contours with corners flagged for removal (Recast's tile-border
/// vertices) go through the port's own stage, which removes them after
/// the merge.
///
/// # Errors
/// [`NavmeshError::Stage`] (`polygons`) where the port fails (a contour
/// it cannot triangulate, or too many vertices), or where its
/// triangulation is not n - 2 triangles for each contour of n corners.
pub(super) fn polygon_mesh(contours: ContourSet, nvp: u16) -> Result<PolygonNavmesh, NavmeshError> {
    let stage = |message: String| NavmeshError::Stage {
        stage: "polygons",
        message,
    };
    let flagged = contours.contours.iter().any(|c| {
        c.vertices
            .iter()
            .any(|(_, flags)| flags & RegionVertexId::BORDER_VERTEX.bits() != 0)
    });
    if nvp <= 3 || flagged {
        return contours
            .into_polygon_mesh(nvp)
            .map_err(|e| stage(e.to_string()));
    }
    // A contour of n corners gives n - 2 triangles, stored in order (the
    // port's ear clipping cuts one a corner, or fails; its failures do
    // not depend on `nvp`).
    let runs: Vec<usize> = contours
        .contours
        .iter()
        .filter(|c| c.vertices.len() >= 3)
        .map(|c| c.vertices.len() - 2)
        .collect();
    let (width, height) = (contours.width, contours.height);
    let triangles = contours
        .into_polygon_mesh(3)
        .map_err(|e| stage(e.to_string()))?;
    let expected: usize = runs.iter().sum();
    if expected != triangles.polygon_count() {
        return Err(stage(format!(
            "{} triangles where the contours make {expected}",
            triangles.polygon_count()
        )));
    }
    let nvp = usize::from(nvp);
    let mut out = Merged::default();
    let mut first = 0;
    for &count in &runs {
        let mut run = Run::new(&triangles, first..first + count, nvp);
        run.merge_all(&triangles.vertices);
        for p in 0..run.len {
            out.polygons.extend_from_slice(run.poly(p));
            out.regions.push(triangles.regions[first]);
            out.areas.push(triangles.areas[first]);
        }
        first += count;
    }
    let count = out.regions.len();
    let mut neighbors = link(&out.polygons, triangles.vertices.len(), nvp);
    if triangles.border_size > 0 {
        mark_portals(
            &out.polygons,
            &mut neighbors,
            &triangles.vertices,
            (width, height),
            nvp,
        );
    }
    // The port leaves the region list at its triangle count.
    out.regions
        .resize(triangles.polygon_count(), RegionId::default());
    Ok(PolygonNavmesh {
        vertices: triangles.vertices,
        polygons: out.polygons,
        polygon_neighbors: neighbors,
        flags: vec![0; count],
        regions: out.regions,
        areas: out.areas,
        max_vertices_per_polygon: nvp as u16,
        aabb: triangles.aabb,
        cell_size: triangles.cell_size,
        cell_height: triangles.cell_height,
        border_size: triangles.border_size,
        max_edge_error: triangles.max_edge_error,
    })
}

/// The merged polygons of every contour, in order.
#[derive(Default)]
struct Merged {
    polygons: Vec<u16>,
    regions: Vec<RegionId>,
    areas: Vec<rerecast::AreaType>,
}

/// A merge Recast may make: the shared edge's squared xz length, then
/// the two polygons' slots (lower first) and the edge's corner in each.
/// Ordered as Recast picks: longest edge, then lowest slots.
type Candidate = (Reverse<u32>, u32, u32, u8, u8);

/// One contour's polygons while they merge, `nvp` corner slots each
/// ([`NO_INDEX`] after the last corner), with the slots that hold each
/// edge and the merges open to them.
struct Run {
    nvp: usize,
    slots: Vec<u16>,
    len: usize,
    /// For each edge (lower corner first), the slots whose polygon has it.
    edges: HashMap<(u16, u16), Vec<u32>>,
    candidates: BTreeSet<Candidate>,
    /// Each open pair's candidate, by its slots.
    pairs: HashMap<(u32, u32), Candidate>,
}

impl Run {
    /// The triangles `range` of `mesh` (three corners a polygon).
    fn new(mesh: &PolygonNavmesh, range: std::ops::Range<usize>, nvp: usize) -> Self {
        let mut slots = vec![NO_INDEX; range.len() * nvp];
        for (k, t) in range.clone().enumerate() {
            slots[k * nvp..k * nvp + 3].copy_from_slice(&mesh.polygons[t * 3..t * 3 + 3]);
        }
        let mut run = Self {
            nvp,
            slots,
            len: range.len(),
            edges: HashMap::new(),
            candidates: BTreeSet::new(),
            pairs: HashMap::new(),
        };
        for p in 0..run.len {
            run.add_edges(p);
        }
        run
    }

    fn poly(&self, p: usize) -> &[u16] {
        &self.slots[p * self.nvp..(p + 1) * self.nvp]
    }

    /// Polygon `p`'s edges, each with its corners in ascending order.
    fn edge_keys(&self, p: usize) -> impl Iterator<Item = (u16, u16)> + '_ {
        let poly = self.poly(p);
        let n = corners(poly);
        (0..n).map(move |i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            (a.min(b), a.max(b))
        })
    }

    fn add_edges(&mut self, p: usize) {
        let keys: Vec<_> = self.edge_keys(p).collect();
        for key in keys {
            self.edges.entry(key).or_default().push(p as u32);
        }
    }

    fn remove_edges(&mut self, p: usize) {
        let keys: Vec<_> = self.edge_keys(p).collect();
        for key in keys {
            if let Some(list) = self.edges.get_mut(&key) {
                list.retain(|&q| q != p as u32);
            }
        }
    }

    /// The slots that share an edge with `p`'s polygon.
    fn neighbours(&self, p: usize) -> Vec<u32> {
        let mut out: Vec<u32> = self
            .edge_keys(p)
            .filter_map(|key| self.edges.get(&key))
            .flatten()
            .copied()
            .filter(|&q| q != p as u32)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    fn drop_pairs(&mut self, p: usize) {
        for q in self.neighbours(p) {
            let key = (q.min(p as u32), q.max(p as u32));
            if let Some(c) = self.pairs.remove(&key) {
                self.candidates.remove(&c);
            }
        }
    }

    fn add_pairs(&mut self, p: usize, vertices: &[U16Vec3]) {
        for q in self.neighbours(p) {
            let (a, b) = (q.min(p as u32), q.max(p as u32));
            let value = merge_value(
                self.poly(a as usize),
                self.poly(b as usize),
                vertices,
                self.nvp,
            );
            if let Some((length, ea, eb)) = value.filter(|v| v.0 > 0) {
                let c = (Reverse(length), a, b, ea as u8, eb as u8);
                if let Some(old) = self.pairs.insert((a, b), c) {
                    self.candidates.remove(&old);
                }
                self.candidates.insert(c);
            }
        }
    }

    /// Merges as Recast does until no pair can merge.
    fn merge_all(&mut self, vertices: &[U16Vec3]) {
        for p in 0..self.len {
            self.add_pairs(p, vertices);
        }
        while let Some(&(_, a, b, ea, eb)) = self.candidates.first() {
            let (a, b, last) = (a as usize, b as usize, self.len - 1);
            for p in [a, b, last] {
                self.drop_pairs(p);
            }
            for p in [a, b, last] {
                self.remove_edges(p);
            }
            let merged = merged(self.poly(a), self.poly(b), ea.into(), eb.into(), self.nvp);
            self.slots[a * self.nvp..(a + 1) * self.nvp].copy_from_slice(&merged);
            if b != last {
                self.slots
                    .copy_within(last * self.nvp..(last + 1) * self.nvp, b * self.nvp);
            }
            self.len -= 1;
            self.slots.truncate(self.len * self.nvp);
            self.add_edges(a);
            if b != last {
                self.add_edges(b);
            }
            self.add_pairs(a, vertices);
            if b != last {
                self.add_pairs(b, vertices);
            }
        }
    }
}

/// The number of corners in a polygon's slots.
fn corners(poly: &[u16]) -> usize {
    poly.iter()
        .position(|&v| v == NO_INDEX)
        .unwrap_or(poly.len())
}

/// Whether `c` lies strictly to the right of a to b in xz (Recast's
/// `uleft`, with its z axis).
fn left(a: U16Vec3, b: U16Vec3, c: U16Vec3) -> bool {
    let (a, b, c) = (a.as_ivec3(), b.as_ivec3(), c.as_ivec3());
    (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z) < 0
}

/// Recast's merge value of polygons `pa` and `pb`: the squared xz length
/// of an edge they share and that edge's corner in each, when the merged
/// polygon has at most `nvp` corners and is convex at the edge's ends.
/// Where they share several edges, Recast takes the last of `pa`'s.
fn merge_value(
    pa: &[u16],
    pb: &[u16],
    vertices: &[U16Vec3],
    nvp: usize,
) -> Option<(u32, usize, usize)> {
    let (na, nb) = (corners(pa), corners(pb));
    if na + nb - 2 > nvp {
        return None;
    }
    let edge = |p: &[u16], i: usize, n: usize| {
        let (a, b) = (p[i], p[(i + 1) % n]);
        (a.min(b), a.max(b))
    };
    let mut shared = None;
    for i in 0..na {
        if let Some(j) = (0..nb).find(|&j| edge(pa, i, na) == edge(pb, j, nb)) {
            shared = Some((i, j));
        }
    }
    let (ea, eb) = shared?;
    let v = |i: u16| vertices[usize::from(i)];
    if !left(v(pa[(ea + na - 1) % na]), v(pa[ea]), v(pb[(eb + 2) % nb])) {
        return None;
    }
    if !left(v(pb[(eb + nb - 1) % nb]), v(pb[eb]), v(pa[(ea + 2) % na])) {
        return None;
    }
    let d = (v(pa[ea]).as_ivec3() - v(pa[(ea + 1) % na]).as_ivec3()).as_i64vec3();
    Some(((d.x * d.x + d.z * d.z) as u32, ea, eb))
}

/// Polygon `pa` merged with `pb` across their shared edge (`pa`'s corner
/// `ea`, `pb`'s `eb`): `pa`'s corners from past the edge, then `pb`'s.
fn merged(pa: &[u16], pb: &[u16], ea: usize, eb: usize, nvp: usize) -> Vec<u16> {
    let (na, nb) = (corners(pa), corners(pb));
    let mut out: Vec<u16> = (0..na - 1).map(|i| pa[(ea + 1 + i) % na]).collect();
    out.extend((0..nb - 1).map(|i| pb[(eb + 1 + i) % nb]));
    out.resize(nvp, NO_INDEX);
    out
}

/// Each polygon's neighbour across each corner slot's edge, or
/// [`PolygonNavmesh::NO_CONNECTION`], found as Recast does (after Eric
/// Lengyel): each edge is registered by its polygon with the ascending
/// corners, and a polygon with it descending takes the latest
/// registration not yet matched.
fn link(polygons: &[u16], vertex_count: usize, nvp: usize) -> Vec<u16> {
    const NONE: u32 = u32::MAX;
    struct Edge {
        to: u16,
        poly: [u16; 2],
        slot: [u16; 2],
    }
    let count = polygons.len() / nvp;
    let ends = |p: usize, j: usize| {
        let poly = &polygons[p * nvp..(p + 1) * nvp];
        (poly[j], poly[(j + 1) % corners(poly)])
    };
    let mut head = vec![NONE; vertex_count];
    let mut next = Vec::new();
    let mut edges = Vec::new();
    for p in 0..count {
        for j in 0..corners(&polygons[p * nvp..(p + 1) * nvp]) {
            let (v0, v1) = ends(p, j);
            if v0 < v1 {
                edges.push(Edge {
                    to: v1,
                    poly: [p as u16; 2],
                    slot: [j as u16, 0],
                });
                next.push(head[usize::from(v0)]);
                head[usize::from(v0)] = edges.len() as u32 - 1;
            }
        }
    }
    for p in 0..count {
        for j in 0..corners(&polygons[p * nvp..(p + 1) * nvp]) {
            let (v0, v1) = ends(p, j);
            if v0 > v1 {
                let mut e = head[usize::from(v1)];
                while e != NONE {
                    let edge = &mut edges[e as usize];
                    if edge.to == v0 && edge.poly[0] == edge.poly[1] {
                        edge.poly[1] = p as u16;
                        edge.slot[1] = j as u16;
                        break;
                    }
                    e = next[e as usize];
                }
            }
        }
    }
    let mut neighbors = vec![PolygonNavmesh::NO_CONNECTION; polygons.len()];
    for e in &edges {
        if e.poly[0] != e.poly[1] {
            let [a, b] = e.poly.map(usize::from);
            let [sa, sb] = e.slot.map(usize::from);
            neighbors[a * nvp + sa] = e.poly[1];
            neighbors[b * nvp + sb] = e.poly[0];
        }
    }
    neighbors
}

/// Recast's portal marks on a tile's unlinked edges that lie on its
/// outer sides (`BORDER_REGION` with the side: 0 for x = 0, 1 for z at
/// the far end, 2 for x at the far end, 3 for z = 0).
fn mark_portals(
    polygons: &[u16],
    neighbors: &mut [u16],
    vertices: &[U16Vec3],
    (w, h): (u16, u16),
    nvp: usize,
) {
    let border = RegionId::BORDER_REGION.bits();
    for (poly, links) in polygons
        .chunks_exact(nvp)
        .zip(neighbors.chunks_exact_mut(nvp))
    {
        let n = corners(poly);
        for j in 0..n {
            if links[j] != PolygonNavmesh::NO_CONNECTION {
                continue;
            }
            let (a, b) = (
                vertices[usize::from(poly[j])],
                vertices[usize::from(poly[(j + 1) % n])],
            );
            let side = if a.x == 0 && b.x == 0 {
                Some(0)
            } else if a.z == h && b.z == h {
                Some(1)
            } else if a.x == w && b.x == w {
                Some(2)
            } else if a.z == 0 && b.z == 0 {
                Some(3)
            } else {
                None
            };
            if let Some(side) = side {
                links[j] = border | side;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! The oracle is the port's own polygon stage: on generated scenes,
    //! whole and cut into bordered tiles, `polygon_mesh` gives the mesh
    //! `into_polygon_mesh` gives, field for field.

    use glam::{DVec3, Vec3};
    use octree_core::{Scene, SceneBuilder, UpAxis};
    use rerecast::Aabb3d;

    use super::super::NavmeshParams;
    use super::super::recast::{Voxels, walkable_trimesh};
    use super::*;
    use crate::character::{Character, Role};
    use crate::forbidden::ForbiddenSet;

    /// A 24 m floor with `blocks` seeded boxes (some low enough to step
    /// on, some to stand on, some walls) and ramps of random slope.
    fn scene(seed: u64, blocks: usize) -> Scene {
        let mut unit = crate::test_rng::units(seed);
        let mut b = SceneBuilder::new("blocks", UpAxis::Y);
        b.add_box(
            "floor",
            DVec3::new(-12.0, -0.2, -12.0),
            DVec3::new(12.0, 0.0, 12.0),
        )
        .unwrap();
        for i in 0..blocks {
            let lo = DVec3::new(unit() * 22.0 - 11.0, 0.0, unit() * 22.0 - 11.0);
            let size = DVec3::new(0.3 + unit() * 4.0, 0.1 + unit() * 2.5, 0.3 + unit() * 4.0);
            b.add_box(&format!("b{i}"), lo, lo + size).unwrap();
        }
        for i in 0..blocks / 4 {
            let (x, z, rise) = (unit() * 20.0 - 10.0, unit() * 20.0 - 10.0, unit() * 2.0);
            let ramp = b.add_object(&format!("ramp{i}"));
            let base = b
                .add_vertices([
                    DVec3::new(x, 0.0, z),
                    DVec3::new(x + 3.0, rise, z),
                    DVec3::new(x + 3.0, rise, z + 2.0),
                    DVec3::new(x, 0.0, z + 2.0),
                ])
                .unwrap();
            b.add_triangle(ramp, [base, base + 2, base + 1]);
            b.add_triangle(ramp, [base, base + 3, base + 2]);
        }
        b.build().unwrap()
    }

    fn params(edge_error: f32) -> NavmeshParams {
        let mut c = Character::new("w", Role::Walk, Vec3::new(0.6, 1.8, 0.6));
        c.radius = Some(0.3);
        c.max_step = 0.3;
        c.max_slope_rad = 45f32.to_radians();
        NavmeshParams {
            edge_error,
            ..NavmeshParams::for_character(&c).unwrap()
        }
    }

    /// The contours of `scene` over the whole of it, and over each of
    /// four quarter tiles with a border of 5 cells.
    fn contour_sets(scene: &Scene, params: &NavmeshParams) -> Vec<ContourSet> {
        let trimesh = walkable_trimesh(scene, params, &ForbiddenSet::resolve(scene, &[]));
        let aabb = trimesh.compute_aabb().unwrap();
        let voxels = Voxels::new(params).unwrap();
        let mut sets = vec![voxels.contours(&trimesh, aabb, params, 0).unwrap().0];
        let (mid, pad) = ((aabb.min + aabb.max) / 2.0, 5.0 * params.cell_size);
        for (qx, qz) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let pick = |q: i32, lo: f32, hi: f32| if q == 0 { (lo, hi) } else { (hi, lo) };
            let (x0, x1) = pick(qx, aabb.min.x, mid.x);
            let (z0, z1) = pick(qz, aabb.min.z, mid.z);
            let tile = Aabb3d {
                min: Vec3::new(x0.min(x1) - pad, aabb.min.y, z0.min(z1) - pad),
                max: Vec3::new(x0.max(x1) + pad, aabb.max.y, z0.max(z1) + pad),
            };
            sets.push(voxels.contours(&trimesh, tile, params, 5).unwrap().0);
        }
        sets
    }

    #[test]
    fn merges_as_the_port_does() {
        let (mut compared, mut merged) = (0, 0);
        for seed in 0..6 {
            let scene = scene(seed, 12 + 6 * seed as usize);
            for edge_error in [0.8, 1.3] {
                let params = params(edge_error);
                for set in contour_sets(&scene, &params) {
                    let ours = polygon_mesh(set.clone(), 6).unwrap();
                    let port = set.into_polygon_mesh(6).unwrap();
                    assert_eq!(ours, port, "seed {seed}, edge error {edge_error}");
                    compared += ours.polygon_count();
                    merged += ours
                        .polygons
                        .chunks_exact(6)
                        .filter(|p| corners(p) > 3)
                        .count();
                }
            }
        }
        // Enough polygons, and merged ones among them, to mean something.
        assert!(
            compared > 2000 && merged > compared / 4,
            "{compared} polygons, {merged} merged"
        );
    }

    #[test]
    fn a_merge_takes_the_longest_convex_edge() {
        // A unit square split along its diagonal, and a triangle on its
        // right edge: the square's diagonal (length² 2·10²) is the longest
        // shared edge and merges first; the triangle then joins the square
        // (the pentagon is convex).
        let v = |x: u16, z: u16| U16Vec3::new(x, 0, z);
        let vertices = [v(0, 0), v(10, 0), v(10, 10), v(0, 10), v(15, 5)];
        let a = [0, 3, 2, NO_INDEX, NO_INDEX, NO_INDEX];
        let b = [0, 2, 1, NO_INDEX, NO_INDEX, NO_INDEX];
        assert_eq!(merge_value(&a, &b, &vertices, 6), Some((200, 2, 0)));
        let square = merged(&a, &b, 2, 0, 6);
        assert_eq!(square, [0, 3, 2, 1, NO_INDEX, NO_INDEX]);
        let c = [1, 2, 4, NO_INDEX, NO_INDEX, NO_INDEX];
        let (length, ea, eb) = merge_value(&square, &c, &vertices, 6).unwrap();
        assert_eq!(length, 100);
        assert_eq!(corners(&merged(&square, &c, ea, eb, 6)), 5);
        // Not past `nvp` corners, nor concave: with the triangle's apex
        // past the square's top edge, corner 2 would be reflex.
        assert_eq!(merge_value(&square, &c, &vertices, 4), None);
        let dent = [v(0, 0), v(10, 0), v(10, 10), v(0, 10), v(12, 14)];
        assert_eq!(merge_value(&square, &c, &dent, 6), None);
    }
}
