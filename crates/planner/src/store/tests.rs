//! Saved octrees: round trips in both layouts, damaged files refused,
//! the saved file's mode.

use super::*;
use octree_core::{OccupancyParams, SceneBuilder};

fn scene() -> Scene {
    let mut b = SceneBuilder::new("t", UpAxis::Y);
    let o = b.add_object("floor");
    let base = b
        .add_vertices([
            glam::DVec3::new(0.0, 0.0, 0.0),
            glam::DVec3::new(4.0, 0.0, 0.0),
            glam::DVec3::new(0.0, 1.0, 4.0),
        ])
        .unwrap();
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.build().unwrap()
}

/// The scene's occupancy octree at 0.5 m cells (its gray leaves as 4x4x4
/// blocks) and the header it is saved with.
fn occupancy() -> (LinearOctree, StoreHeader) {
    let scene = scene();
    let tree = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.5)).unwrap();
    let header = StoreHeader::new(
        &scene,
        UpAxis::Y,
        BuildKey::Occupancy {
            cell_size: true,
            value: 0.5,
            samples: false,
        },
    );
    (tree, header)
}

/// A saved octree gets the mode of any new file in its folder, not a
/// temporary file's private one.
#[cfg(unix)]
#[test]
fn a_saved_octree_has_the_mode_of_a_new_file() {
    use std::os::unix::fs::PermissionsExt;
    let (tree, header) = occupancy();
    let dir = tempfile::tempdir().unwrap();
    let (saved, plain) = (dir.path().join("t.oct"), dir.path().join("plain"));
    save(&saved, &header, &tree, None, None).unwrap();
    std::fs::write(&plain, b"x").unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&saved), mode(&plain));
}

/// Both layouts of the gray leaves: 4x4x4 blocks (an occupancy
/// octree) and keys (a triangle octree's leaves of several levels).
#[test]
fn a_tree_of_keys_round_trips() {
    let scene = scene();
    let tree =
        LinearOctree::build_triangles(&scene, &octree_core::TriangleParams::default()).unwrap();
    assert!(!tree.has_gray_blocks());
    let header = StoreHeader::new(
        &scene,
        UpAxis::Y,
        BuildKey::Triangles {
            max_per_leaf: 8,
            max_depth: 10,
        },
    );
    let bytes = encode(&header, &tree, None, None).unwrap();
    assert_eq!(
        decode(Path::new("mem"), bytes).unwrap().octree(1).unwrap(),
        tree
    );
}

#[test]
fn round_trip_and_every_flipped_byte_is_refused() {
    let (tree, header) = occupancy();
    assert!(tree.has_gray_blocks());
    let components = tree.free_components();
    let path = Path::new("mem");
    for with in [None, Some(&components)] {
        let bytes = encode(&header, &tree, with, None).unwrap();
        let stored = decode(path, bytes.clone()).unwrap();
        assert_eq!(stored.header, header);
        assert_eq!(stored.octree(1).unwrap(), tree);
        let (t, c) = stored.octree_and_components(1).unwrap();
        assert_eq!((t, c.as_ref()), (tree.clone(), with));
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x10;
            let e = decode(path, b).and_then(|s| s.octree_and_components(1).map(|_| ()));
            assert!(e.is_err(), "flipping byte {i} went unnoticed");
        }
    }
    let bytes = encode(&header, &tree, Some(&components), None).unwrap();
    for n in [0, 5, 12, PREFIX, bytes.len() - 1] {
        let e = decode(path, bytes[..n].to_vec()).err().unwrap().to_string();
        assert!(e.starts_with("mem: "), "{e}");
    }
    let mut other = bytes.clone();
    other[8] = 9;
    let e = decode(path, other).err().unwrap().to_string();
    assert!(e.contains("format version 9"), "{e}");
}

/// A walker's meshes saved with the octree come back as they were, and a
/// flipped byte anywhere in them is refused.
#[test]
fn navigation_meshes_round_trip_and_flipped_bytes_are_refused() {
    let mut b = SceneBuilder::new("room", UpAxis::Y);
    b.add_box(
        "floor",
        glam::DVec3::new(-3.0, -0.2, -3.0),
        glam::DVec3::new(3.0, 0.0, 3.0),
    )
    .unwrap();
    let scene = b.build().unwrap();
    let mut walker = crate::character::Character::new(
        "w",
        crate::character::Role::Walk,
        glam::Vec3::new(0.6, 1.8, 0.6),
    );
    walker.max_step = 0.3;
    let meshes = crate::navmesh::WalkerMeshes::build(&scene, &walker).unwrap();
    let saved = meshes.to_saved();
    assert_eq!(saved.meshes.len(), 2);
    let (tree, header) = occupancy();
    let path = Path::new("mem");
    let bytes = encode(&header, &tree, None, Some(&saved)).unwrap();
    let parts = decode(path, bytes.clone()).unwrap().parts(1).unwrap();
    assert_eq!(parts.navmesh.as_ref(), Some(&saved));
    assert_eq!(parts.tree, tree);
    let again = crate::navmesh::WalkerMeshes::from_saved(saved, &scene, &walker)
        .unwrap()
        .unwrap();
    assert_eq!(again.to_saved(), meshes.to_saved());
    // Another walker's key: not these meshes.
    walker.size.x = 0.8;
    let other = crate::navmesh::WalkerMeshes::from_saved(meshes.to_saved(), &scene, &walker);
    assert!(other.unwrap().is_none());
    for i in (0..bytes.len()).step_by(7) {
        let mut b = bytes.clone();
        b[i] ^= 0x04;
        let e = decode(path, b).and_then(|s| s.parts(1).map(|_| ()));
        assert!(e.is_err(), "flipping byte {i} went unnoticed");
    }
}
