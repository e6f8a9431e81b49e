//! Every scene in `../shared/assets` imports with the counts its README
//! gives, and the cross-format pair agrees vertex for vertex.

#![allow(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::DVec3;
use octree_core::{LoadOptions, Scene, load};

fn load_asset(relative: &str) -> Option<Scene> {
    let assets = tests::shared_assets()?;
    let path = assets.join(relative);
    Some(load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn triangle_counts_match_the_assets_readme() {
    for (file, triangles, objects) in [
        ("recast/dungeon.obj", 10_133, Some(1)),
        ("recast/nav_test.obj", 1_612, Some(1)),
        ("recast/undulating.obj", 5_202, Some(1)),
        ("cities/munich.glb", 38_936, Some(2_367)),
        ("cities/etoile.glb", 13_098, Some(565)),
        ("bevy/terrain/terrain.glb", 31_422, None),
        ("bevy/terrain/Mountains.gltf", 25_600, None),
        ("bevy/CornellBox/CornellBox.glb", 36, None),
        ("three-pathfinding/level.glb", 1_612, None),
    ] {
        let Some(scene) = load_asset(file) else {
            return;
        };
        assert_eq!(scene.triangles().len(), triangles, "{file}");
        assert_eq!(scene.dropped().total(), 0, "{file}");
        if let Some(objects) = objects {
            assert_eq!(scene.objects().len(), objects, "{file}");
        }
        // Bounds hold every vertex, in world coordinates.
        let b = scene.world_bounds();
        let slack = 1e-3 * (b.max - b.min).length();
        for &p in scene.positions() {
            let w = scene.to_world(p);
            assert!(
                w.cmpge(b.min - slack).all() && w.cmple(b.max + slack).all(),
                "{file}: {w}"
            );
        }
    }
}

#[test]
fn munich_keeps_building_names() {
    let Some(scene) = load_asset("cities/munich.glb") else {
        return;
    };
    assert!(
        scene
            .object_by_name("mesh-Frauenkirche-itu_marble")
            .is_some()
    );
    let mut names: Vec<&str> = scene.objects().iter().map(|o| o.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), 2_367, "object names are unique");
    // The root node rotates the Z-up data: the city lies in XZ, height in Y.
    let b = scene.world_bounds();
    assert!(b.max.y - b.min.y < 200.0 && b.max.x - b.min.x > 1000.0);
}

#[test]
fn undulating_keeps_millimetres_at_5_km() {
    let Some(scene) = load_asset("recast/undulating.obj") else {
        return;
    };
    let b = scene.world_bounds();
    assert!(b.min.x > 4999.0 && b.max.z < 5099.0, "{b:?}");
    // Local coordinates are small, so f32 keeps sub-millimetre precision.
    let half = scene.bounds().extent().max_element() / 2.0;
    assert!(half < 60.0);
}

#[test]
fn level_glb_is_nav_test_scaled_and_moved() {
    let (Some(level), Some(nav)) = (
        load_asset("three-pathfinding/level.glb"),
        load_asset("recast/nav_test.obj"),
    ) else {
        return;
    };
    assert_eq!(level.triangles().len(), nav.triangles().len());
    assert_eq!(level.positions().len(), nav.positions().len());
    let map = |p: DVec3| p * 0.2 + DVec3::new(0.0, 0.7404, 0.0);
    // The GLB was triangulated by another tool (the OBJ has quads and
    // polygons up to 12 sides), so the vertices match one to one but the
    // triangles and their order do not: match every vertex to the nearest
    // unused mapped vertex, and compare the total area.
    let mapped: Vec<DVec3> = nav
        .positions()
        .iter()
        .map(|&p| map(nav.to_world(p)))
        .collect();
    let mut used = vec![false; mapped.len()];
    let mut worst = 0.0f64;
    for &p in level.positions() {
        let w = level.to_world(p);
        let (best, distance) = mapped
            .iter()
            .enumerate()
            .filter(|&(i, _)| !used[i])
            .map(|(i, m)| (i, (w - *m).length()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        used[best] = true;
        worst = worst.max(distance);
    }
    let area = |s: &Scene| -> f64 {
        (0..s.triangles().len())
            .map(|t| {
                let [a, b, c] = s.triangle(t).map(|p| s.to_world(p));
                (b - a).cross(c - a).length() / 2.0
            })
            .sum()
    };
    let (level_area, nav_area) = (area(&level), area(&nav) * 0.04);
    assert!(
        // Non-planar quads split along other diagonals differ by about 1e-5;
        // a fan over the concave polygons would be 7e-3 off.
        (level_area - nav_area).abs() < 1e-4 * nav_area,
        "areas {level_area} and {nav_area}"
    );
    assert!(worst < 1e-4, "largest vertex difference {worst}");
}

#[test]
fn surface_pieces_of_the_shared_scenes() {
    // Recast's dungeon is one object made of many separate pieces (DESIGN
    // section 6): welding within the tolerance joins split vertices but
    // not the pieces. CornellBox's walls are separate objects, each closed
    // or open by itself.
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    // Each scene against the oracle below, and the counts as measured. On
    // these two files every pair of positions within eps is identical (the
    // dungeon has none, CornellBox's split vertices are copies), so welding
    // of near but different positions is left to the brute-force check in
    // the planner's unit tests.
    for (file, pieces, welded) in [
        ("recast/dungeon.obj", 9, 5101),
        ("bevy/CornellBox/CornellBox.glb", 4, 28),
    ] {
        let scene = load(assets.join(file), &LoadOptions::default()).unwrap();
        let mesh = planner::surface::SurfaceMesh::new(&scene);
        let (border, non_manifold) = mesh.edge_stats();
        eprintln!(
            "{file}: {} triangles, {} positions welded to {}, {} pieces, {border} border and {non_manifold} non-manifold edge sides",
            scene.triangles().len(),
            scene.positions().len(),
            mesh.vertex_count(),
            mesh.piece_count()
        );
        let (vertex, piece) = weld_and_pieces_by_sweep(&scene);
        let count = |labels: &[u32]| labels.iter().map(|&l| l as usize + 1).max().unwrap_or(0);
        assert_eq!(
            (mesh.piece_count(), mesh.vertex_count()),
            (count(&piece), count(&vertex)),
            "{file}: (pieces, welded vertices) against the oracle"
        );
        // Not only the counts: the same classes (both number them in order
        // of first member).
        let corners: Vec<[u32; 3]> = scene
            .triangles()
            .iter()
            .map(|t| t.map(|i| vertex[i as usize]))
            .collect();
        for t in 0..corners.len() {
            assert_eq!(mesh.corners(t), corners[t], "{file}: face {t}");
            assert_eq!(mesh.piece(t), piece[t], "{file}: face {t}");
        }
        assert_eq!(
            (mesh.piece_count(), mesh.vertex_count()),
            (pieces, welded),
            "{file}: as measured"
        );
        // Where the pieces (and objects) meet: the doorways of the surface
        // graph. Each contact joins two different pieces or objects.
        let tree = octree_core::LinearOctree::build_triangles(
            &scene,
            &octree_core::TriangleParams::default(),
        )
        .unwrap();
        let groups = mesh.contact_groups(&scene);
        let contacts =
            octree_core::contacts::contacts_between_groups(&scene, &tree, &groups, scene.eps());
        eprintln!(
            "{file}: {} contacts between pieces or objects",
            contacts.len()
        );
        assert!(!contacts.is_empty(), "{file}");
        assert!(
            contacts
                .iter()
                .all(|c| groups[c.a as usize] != groups[c.b as usize])
        );
    }
}

/// A plain union-find with path halving, for the oracle below.
struct Sets(Vec<usize>);

impl Sets {
    fn root(&mut self, mut x: usize) -> usize {
        while self.0[x] != x {
            self.0[x] = self.0[self.0[x]];
            x = self.0[x];
        }
        x
    }

    fn join(&mut self, a: usize, b: usize) {
        let (a, b) = (self.root(a), self.root(b));
        self.0[a.max(b)] = a.min(b);
    }

    /// Each member's set, numbered in order of first member.
    fn labels(&mut self) -> Vec<u32> {
        let mut number = vec![u32::MAX; self.0.len()];
        let mut next = 0;
        (0..self.0.len())
            .map(|i| {
                let r = self.root(i);
                if number[r] == u32::MAX {
                    number[r] = next;
                    next += 1;
                }
                number[r]
            })
            .collect()
    }
}

/// Oracle for `SurfaceMesh`: positions welded by brute force (every pair
/// within the scene's `eps`, Euclidean, transitively), found by sorting on x
/// and sweeping a window of `eps`; then pieces as the classes of faces that
/// share an edge between two different welded vertices, whatever their
/// objects. Returns each position's welded vertex and each face's piece,
/// numbered in order of first member.
fn weld_and_pieces_by_sweep(scene: &Scene) -> (Vec<u32>, Vec<u32>) {
    let points: Vec<DVec3> = scene.positions().iter().map(|p| p.as_dvec3()).collect();
    let tol = f64::from(scene.eps());
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| points[i].x.total_cmp(&points[j].x));
    let mut welds = Sets((0..points.len()).collect());
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if points[j].x - points[i].x > tol {
                break;
            }
            if points[i].distance_squared(points[j]) <= tol * tol {
                welds.join(i, j);
            }
        }
    }
    let vertex = welds.labels();
    let mut first_face = std::collections::BTreeMap::new();
    let mut faces = Sets((0..scene.triangles().len()).collect());
    for (t, corners) in scene.triangles().iter().enumerate() {
        let v = corners.map(|i| vertex[i as usize]);
        for k in 0..3 {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            if a != b {
                let first = *first_face.entry((a.min(b), a.max(b))).or_insert(t);
                faces.join(first, t);
            }
        }
    }
    (vertex, faces.labels())
}
