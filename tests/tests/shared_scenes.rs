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
    // Counts as measured (the welding itself is checked against brute force
    // in the planner's unit tests).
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
        assert_eq!(
            (mesh.piece_count(), mesh.vertex_count()),
            (pieces, welded),
            "{file}"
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
