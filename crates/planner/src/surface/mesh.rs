//! The surface graph's first layer, for walking and crawling characters:
//! vertices welded within the scene's tolerance (glTF meshes split vertices
//! for normals and UVs), faces joined across shared edges, and the
//! edge-connected *pieces* of the scene (a mesh is often many disconnected
//! pieces; contacts between pieces, like those between objects, become
//! doorways in the next layer).

use std::collections::HashMap;

use glam::{I64Vec3, Vec3};
use octree_core::Scene;
use octree_core::union_find::{find, union};

/// Welded vertices, shared edges and pieces of a scene's triangles.
#[derive(Clone, Debug)]
pub struct SurfaceMesh {
    /// Welded vertex of each triangle corner.
    corners: Vec<[u32; 3]>,
    /// Number of welded vertices.
    vertex_count: usize,
    /// Faces across each edge of each face (`edge k` joins corners `k` and
    /// `k + 1`), as a CSR list: `neighbors[start[3 t + k]..start[3 t + k + 1]]`.
    start: Vec<u32>,
    neighbors: Vec<u32>,
    /// Edge-connected piece of each face, numbered from 0 in order of the
    /// lowest face.
    piece: Vec<u32>,
    piece_count: usize,
}

/// Welds `points` within `tol` (Euclidean): points closer than `tol` end in
/// one class, transitively. Returns each point's class, numbered in order
/// of first appearance.
#[must_use]
pub(crate) fn weld(points: &[Vec3], tol: f32) -> Vec<u32> {
    let n = points.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    if n == 0 {
        return Vec::new();
    }
    let tol = f64::from(tol.max(f32::MIN_POSITIVE));
    let cell = |p: Vec3| (p.as_dvec3() / tol).floor().as_i64vec3();
    let mut grid: HashMap<I64Vec3, Vec<u32>> = HashMap::new();
    for (i, &p) in points.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(i as u32);
    }
    let tol2 = tol * tol;
    for (i, &p) in points.iter().enumerate() {
        let c = cell(p);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let Some(list) = grid.get(&(c + I64Vec3::new(dx, dy, dz))) else {
                        continue;
                    };
                    for &j in list {
                        if (j as usize) > i
                            && p.as_dvec3().distance_squared(points[j as usize].as_dvec3()) <= tol2
                        {
                            union(&mut parent, i as u32, j);
                        }
                    }
                }
            }
        }
    }
    let mut class = vec![u32::MAX; n];
    let mut next = 0;
    let mut out = Vec::with_capacity(n);
    for i in 0..n as u32 {
        let root = find(&mut parent, i) as usize;
        if class[root] == u32::MAX {
            class[root] = next;
            next += 1;
        }
        out.push(class[root]);
    }
    out
}

impl SurfaceMesh {
    /// Welds `scene`'s vertices within its tolerance and joins its faces.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        let welded = weld(scene.positions(), scene.eps());
        let vertex_count = welded.iter().map(|&v| v as usize + 1).max().unwrap_or(0);
        let corners: Vec<[u32; 3]> = scene
            .triangles()
            .iter()
            .map(|t| t.map(|i| welded[i as usize]))
            .collect();
        // Every (edge, face, side) sorted by edge: faces of one edge adjoin.
        let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * corners.len());
        for (t, c) in corners.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (c[k], c[(k + 1) % 3]);
                if a != b {
                    edges.push((a.min(b), a.max(b), t as u32, k as u8));
                }
            }
        }
        edges.sort_unstable();
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); 3 * corners.len()];
        let mut parent: Vec<u32> = (0..corners.len() as u32).collect();
        let mut i = 0;
        while i < edges.len() {
            let mut j = i;
            while j < edges.len() && (edges[j].0, edges[j].1) == (edges[i].0, edges[i].1) {
                j += 1;
            }
            for x in &edges[i..j] {
                for y in &edges[i..j] {
                    if x.2 != y.2 {
                        lists[3 * x.2 as usize + x.3 as usize].push(y.2);
                    }
                }
                union(&mut parent, edges[i].2, x.2);
            }
            i = j;
        }
        let mut start = Vec::with_capacity(lists.len() + 1);
        let mut neighbors = Vec::new();
        for mut l in lists {
            start.push(neighbors.len() as u32);
            l.sort_unstable();
            l.dedup();
            neighbors.extend(l);
        }
        start.push(neighbors.len() as u32);
        let mut number = vec![u32::MAX; corners.len()];
        let mut piece = Vec::with_capacity(corners.len());
        let mut piece_count = 0;
        for t in 0..corners.len() as u32 {
            let root = find(&mut parent, t) as usize;
            if number[root] == u32::MAX {
                number[root] = piece_count as u32;
                piece_count += 1;
            }
            piece.push(number[root]);
        }
        Self {
            corners,
            vertex_count,
            start,
            neighbors,
            piece,
            piece_count,
        }
    }

    /// Number of welded vertices.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Welded vertices of face `t`.
    #[must_use]
    pub fn corners(&self, t: usize) -> [u32; 3] {
        self.corners[t]
    }

    /// Faces across edge `k` (corners `k`, `k + 1`) of face `t`: one on a
    /// manifold edge, none on a border, several where more faces meet.
    #[must_use]
    pub fn across(&self, t: usize, k: usize) -> &[u32] {
        let i = 3 * t + k;
        &self.neighbors[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Edge-connected piece of face `t`.
    #[must_use]
    pub fn piece(&self, t: usize) -> u32 {
        self.piece[t]
    }

    /// Number of pieces.
    #[must_use]
    pub fn piece_count(&self) -> usize {
        self.piece_count
    }

    /// The grouping under which the intersection pass
    /// ([`octree_core::contacts::contacts_between_groups`]) finds the
    /// doorways between faces: faces of one object and one piece share a
    /// group (they meet through their edges), every other pair is tested,
    /// so pieces of one object meet like different objects do.
    #[must_use]
    pub fn contact_groups(&self, scene: &Scene) -> Vec<u32> {
        let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
        scene
            .triangle_objects()
            .iter()
            .zip(&self.piece)
            .map(|(o, &p)| {
                let next = ids.len() as u32;
                *ids.entry((o.index() as u32, p)).or_insert(next)
            })
            .collect()
    }

    /// Border edges (no face across) and non-manifold edges (more than one
    /// face across), each edge counted once per face side.
    #[must_use]
    pub fn edge_stats(&self) -> (usize, usize) {
        let mut border = 0;
        let mut non_manifold = 0;
        for i in 0..3 * self.corners.len() {
            match self.start[i + 1] - self.start[i] {
                0 => border += 1,
                1 => {}
                _ => non_manifold += 1,
            }
        }
        (border, non_manifold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use octree_core::{SceneBuilder, UpAxis};

    /// Brute force: classes by transitive closure of "within tol".
    fn weld_brute(points: &[Vec3], tol: f32) -> Vec<u32> {
        let n = points.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for i in 0..n {
            for j in i + 1..n {
                if points[i].as_dvec3().distance(points[j].as_dvec3()) <= f64::from(tol) {
                    union(&mut parent, i as u32, j as u32);
                }
            }
        }
        let mut class = vec![u32::MAX; n];
        let mut next = 0;
        (0..n as u32)
            .map(|i| {
                let r = find(&mut parent, i) as usize;
                if class[r] == u32::MAX {
                    class[r] = next;
                    next += 1;
                }
                class[r]
            })
            .collect()
    }

    #[test]
    fn welding_matches_brute_force() {
        let mut state = 3u64;
        let mut r = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 40) as f32) / (1u64 << 24) as f32
        };
        for round in 0..20 {
            // Clusters of near points, some chained, on a coarse lattice.
            let points: Vec<Vec3> = (0..400)
                .map(|_| {
                    Vec3::new(
                        (r() * 8.0).floor(),
                        (r() * 8.0).floor(),
                        (r() * 4.0).floor(),
                    ) * 0.01
                        + Vec3::new(r(), r(), r()) * 0.004
                })
                .collect();
            let tol = 0.001 + 0.0005 * round as f32;
            assert_eq!(
                weld(&points, tol),
                weld_brute(&points, tol),
                "round {round}"
            );
        }
    }

    /// A unit cube whose faces each have their own four vertices (as glTF
    /// stores a cube with normals), and a second cube apart from it.
    fn split_cubes() -> Scene {
        let mut b = SceneBuilder::new("cubes", UpAxis::Y);
        let o = b.add_object("cubes");
        for offset in [0.0, 3.0] {
            for axis in 0..3 {
                for side in [0.0, 1.0] {
                    let corner = |u: f64, v: f64| {
                        let mut p = [0.0; 3];
                        p[axis] = side;
                        p[(axis + 1) % 3] = u;
                        p[(axis + 2) % 3] = v;
                        DVec3::from(p) + DVec3::X * offset
                    };
                    let base = b
                        .add_vertices([
                            corner(0.0, 0.0),
                            corner(1.0, 0.0),
                            corner(1.0, 1.0),
                            corner(0.0, 1.0),
                        ])
                        .unwrap();
                    b.add_triangle(o, [base, base + 1, base + 2]);
                    b.add_triangle(o, [base, base + 2, base + 3]);
                }
            }
        }
        b.build().unwrap()
    }

    #[test]
    fn pieces_of_one_object_meet_through_contacts() {
        // Two cubes of one object, the second moved to touch the first
        // face to face: one object, two pieces, coplanar contacts between
        // them and none within a piece.
        let mut b = SceneBuilder::new("touching", UpAxis::Y);
        let o = b.add_object("cubes");
        for offset in [0.0, 1.0] {
            b.add_box_to(o, DVec3::X * offset, DVec3::ONE + DVec3::X * offset)
                .unwrap();
        }
        let scene = b.build().unwrap();
        let mesh = SurfaceMesh::new(&scene);
        // The cubes share the four corners of the touching face, so welding
        // joins them into one piece through those edges...
        assert_eq!(mesh.piece_count(), 1);
        // ...but a cube beside another without shared corners stays apart.
        let mut b = SceneBuilder::new("apart", UpAxis::Y);
        let o = b.add_object("cubes");
        for (offset, size) in [(0.0, 1.0), (1.0, 0.5)] {
            let min = DVec3::new(offset, 0.25, 0.25);
            b.add_box_to(o, min, min + DVec3::splat(size)).unwrap();
        }
        let scene = b.build().unwrap();
        let mesh = SurfaceMesh::new(&scene);
        assert_eq!(mesh.piece_count(), 2);
        let groups = mesh.contact_groups(&scene);
        let tree = octree_core::LinearOctree::build_triangles(
            &scene,
            &octree_core::TriangleParams::default(),
        )
        .unwrap();
        let contacts =
            octree_core::contacts::contacts_between_groups(&scene, &tree, &groups, scene.eps());
        assert!(!contacts.is_empty());
        assert!(
            contacts
                .iter()
                .all(|c| mesh.piece(c.a as usize) != mesh.piece(c.b as usize))
        );
        // The small cube's -x face lies on the big cube's +x face.
        assert!(contacts.iter().any(|c| matches!(
            c.shape,
            octree_core::predicates::TriangleContact::Coplanar(_)
        )));
        // As objects they are one: the object pass finds nothing.
        assert!(octree_core::object_contacts(&scene, &tree, scene.eps()).is_empty());
    }

    #[test]
    fn split_vertices_weld_into_closed_pieces() {
        let scene = split_cubes();
        assert_eq!(scene.positions().len(), 48);
        let mesh = SurfaceMesh::new(&scene);
        assert_eq!(mesh.vertex_count(), 16);
        assert_eq!(mesh.piece_count(), 2);
        assert_eq!(mesh.piece(0), 0);
        assert_eq!(mesh.piece(12), 1);
        // Closed cubes: every edge has exactly one face across.
        assert_eq!(mesh.edge_stats(), (0, 0));
        for t in 0..scene.triangles().len() {
            for k in 0..3 {
                let across = mesh.across(t, k);
                assert_eq!(across.len(), 1);
                // Symmetric, and the face across shares the two vertices.
                let u = across[0] as usize;
                let c = mesh.corners(t);
                let (a, b) = (c[k], c[(k + 1) % 3]);
                let cu = mesh.corners(u);
                assert!(cu.contains(&a) && cu.contains(&b));
                assert!((0..3).any(|j| mesh.across(u, j).contains(&(t as u32))));
            }
        }
    }
}
