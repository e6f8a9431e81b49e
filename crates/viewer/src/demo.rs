//! The scenes the viewer opens without a file: the paper's scene 2
//! (`assets/scenes/paper_scene2.glb`, embedded in the binary), the default
//! with no argument; and a small scene generated in code (a ground slab, a
//! wall with a doorway, two pillars and a bridge, with markers `S` and `T`
//! on either side of the wall), which the tests use and the **Demo scene**
//! button opens.

use glam::DVec3;
use octree_core::{LoadOptions, Scene, SceneBuilder, UpAxis};

/// The paper's scene 2 (walking and crawling: river, bridge, slopes, cave,
/// tunnel, spiral road; markers `S1`, `T1`, `S2`, `T2`), as committed.
pub const PAPER_SCENE2: &[u8] = include_bytes!("../../../assets/scenes/paper_scene2.glb");

/// The name the bundled paper scene is shown under.
pub const PAPER_NAME: &str = "paper_scene2.glb (bundled)";

/// Loads the bundled paper scene 2.
///
/// # Errors
/// Never for the committed file; a message if it were damaged.
pub fn paper_scene() -> Result<Scene, String> {
    octree_core::load_slice(
        PAPER_SCENE2,
        std::path::Path::new(PAPER_NAME),
        None,
        &LoadOptions::up(UpAxis::Y),
    )
    .map_err(|e| e.to_string())
}

/// The name the demo scene is shown under.
pub const DEMO_NAME: &str = "generated demo scene";

/// Builds the demo scene (about 100 triangles, 24 x 16 m).
#[must_use]
pub fn demo_scene() -> Scene {
    let mut b = SceneBuilder::new(DEMO_NAME, UpAxis::Y);
    let boxes: [(&str, [f64; 3], [f64; 3]); 7] = [
        ("ground", [-12.0, -0.5, -8.0], [12.0, 0.0, 8.0]),
        ("wall-left", [-1.0, 0.0, -8.0], [1.0, 6.0, -1.5]),
        ("wall-right", [-1.0, 0.0, 1.5], [1.0, 6.0, 8.0]),
        ("lintel", [-1.0, 4.0, -1.5], [1.0, 6.0, 1.5]),
        ("pillar-a", [-7.0, 0.0, 3.0], [-5.5, 8.0, 4.5]),
        ("pillar-b", [5.0, 0.0, -5.0], [6.5, 5.0, -3.5]),
        ("bridge", [3.0, 2.0, 2.0], [10.0, 2.4, 4.0]),
    ];
    for (name, min, max) in boxes {
        // The corners are finite and small: adding a box cannot fail.
        if let Err(e) = b.add_box(name, DVec3::from(min), DVec3::from(max)) {
            unreachable!("demo box {name}: {e}");
        }
    }
    b.add_marker("S", DVec3::new(-9.0, 1.5, -3.0));
    b.add_marker("T", DVec3::new(9.0, 1.5, 0.0));
    match b.build() {
        Ok(scene) => scene,
        Err(e) => unreachable!("demo scene: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_scene_has_its_objects_and_markers() {
        let s = demo_scene();
        assert_eq!(s.objects().len(), 7);
        assert_eq!(s.triangles().len(), 7 * 12);
        assert!(s.marker("S").is_some() && s.marker("T").is_some());
    }

    #[test]
    fn the_bundled_paper_scene_is_scene_2() {
        let s = paper_scene().unwrap_or_else(|e| panic!("{e}"));
        assert!(s.triangles().len() > 41_000);
        for m in ["S1", "T1", "S2", "T2"] {
            assert!(s.marker(m).is_some(), "{m}");
        }
        assert!(s.object_by_name("bridge").is_some());
        // The embedded bytes are the committed file.
        let file = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/scenes/paper_scene2.glb"
        );
        assert!(std::fs::read(file).is_ok_and(|b| b == PAPER_SCENE2));
    }
}
