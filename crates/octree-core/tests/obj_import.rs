//! OBJ import: the object rule, triangulation, errors with line numbers.

#![allow(clippy::unwrap_used, reason = "test helpers fail loudly")]

use glam::DVec3;
use octree_core::{LoadOptions, Scene, SceneError, UpAxis, load_slice};
use std::path::Path;

fn load(text: &str) -> Result<Scene, SceneError> {
    load_slice(
        text.as_bytes(),
        Path::new("dir/stem.obj"),
        None,
        &LoadOptions::default(),
    )
}

fn names(scene: &Scene) -> Vec<(&str, u32)> {
    scene
        .objects()
        .iter()
        .map(|o| (o.name.as_str(), o.triangle_count))
        .collect()
}

const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 2 0 0\n";

#[test]
fn objects_follow_last_o_then_g_then_stem() {
    let text = format!(
        "{SQUARE}f 1 2 3\ng first\nf 1 2 3\no obj\ng ignored\nf 1 3 4\nusemtl m\nf 1 2 3\ng later\nf 2 3 4\no other\nf 1 2 3\ng first\n"
    );
    let scene = load(&text).unwrap();
    // tobj splits at every g, o and usemtl; faces regroup by the rule.
    assert_eq!(
        names(&scene),
        [("stem", 1), ("first", 1), ("obj", 3), ("other", 1)]
    );
}

#[test]
fn polygons_are_triangulated_and_points_lines_skipped() {
    let text = format!("{SQUARE}f 1 2 3 4\nf 1/1 2/1 5/1 3/1 4/1\nl 1 2 3\np 1\nf 1 2\nvt 0 0\n");
    // The texture coordinate comes after the face that uses it: an error.
    let e = load(&text).unwrap_err().to_string();
    assert!(e.contains("stem.obj:7") && e.contains("texture"), "{e}");
    let text = format!("{SQUARE}vt 0 0\nf 1 2 3 4\nf 1/1 2/1 5/1 3/1 4/1\nl 1 2 3\np 1\nf 1 2\n");
    let scene = load(&text).unwrap();
    // The pentagon's fan from vertex 1 starts with 1, 2, 5: collinear, so
    // one of its three triangles is dropped as zero-area.
    assert_eq!(scene.triangles().len(), 2 + 2);
    assert_eq!(scene.dropped().zero_area, 1);
    assert_eq!(scene.skipped().lines, 2);
    assert_eq!(scene.skipped().points, 1);
    // The quad's two triangles face the same way as the quad (-Y for this
    // winding: (1,0,0) x (1,0,1) points down).
    for t in 0..2 {
        let [a, b, c] = scene.triangle(t).map(glam::Vec3::as_dvec3);
        assert!(
            (b - a)
                .cross(c - a)
                .normalize()
                .abs_diff_eq(-DVec3::Y, 1e-9)
        );
    }
}

#[test]
fn negative_indices_and_weights() {
    let scene = load("v 0 0 0\nv 2 0 0 2\nv 0 0 1\nf -3 -2 -1\n").unwrap();
    // w = 2 halves the second vertex.
    let [_, b, _] = scene.triangle(0).map(|p| scene.to_world(p));
    assert!((b - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-9);
}

#[test]
fn errors_name_the_line() {
    for (text, line, what) in [
        ("v 0 0\n", 1, "needs 3"),
        ("v 0 0 0\nv 1 0 x\n", 2, "not a number"),
        ("v 0 0 0\nv 1 0 0 0\n", 2, "weight"),
        ("v 0 0 0\nf 1 2 3\n", 2, "out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 -4 3\n", 4, "out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 0 3\n", 4, "out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 a 3\n", 4, "not an index"),
        ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2/1 3\n", 4, "texture"),
        ("\n\nusemtl\n", 3, "usemtl"),
        ("v 0 0 0\n\u{00e9}\u{0301}\nv \u{ff}", 3, "not"),
    ] {
        let e = load(text).unwrap_err();
        match &e {
            SceneError::ObjLine { line: l, .. } => assert_eq!(*l, line, "{text:?}: {e}"),
            other => panic!("{text:?}: expected a line error, got {other}"),
        }
        assert!(e.to_string().contains(what), "{text:?}: {e}");
    }
    let bad_utf8 = b"v 0 0 0\n\xff\n";
    let e = load_slice(bad_utf8, Path::new("b.obj"), None, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("b.obj:2: not UTF-8"), "{e}");
}

#[test]
fn empty_and_degenerate_files_are_errors() {
    let e = load("").unwrap_err().to_string();
    assert!(e.contains("no triangles"), "{e}");
    let e = load("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("1 of zero area"), "{e}");
    let e = load("v 0 0 0\nv 1 0 0\nv 0 0 1e300\nf 1 2 3\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("1 with vertices beyond"), "{e}");
}

#[test]
fn up_z_and_crlf() {
    let text = "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\no a\r\nf 1 2 3\r\n";
    let options = LoadOptions::up(UpAxis::Z);
    let scene = load_slice(text.as_bytes(), Path::new("z.obj"), None, &options).unwrap();
    assert_eq!(names(&scene), [("a", 1)]);
    let [_, _, c] = scene.triangle(0).map(|p| scene.to_world(p));
    // (0, 1, 0) in a Z-up file is (0, 0, -1) in Y up.
    assert!((c - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-9);
}

#[test]
fn far_from_origin_keeps_precision() {
    // 1 mm triangles 5 km away (Recast's undulating.obj sits at x, z = 5000).
    let text = "v 5000 0 5000\nv 5000.001 0 5000\nv 5000 0 5000.001\nv 5003 1 5003\nv 5003.001 1 5003\nv 5003 1 5003.001\nf 1 3 2\nf 4 6 5\n";
    let scene = load(text).unwrap();
    let [a, b, _] = scene.triangle(0).map(|p| scene.to_world(p));
    assert!(((b - a).length() - 0.001).abs() < 1e-7);
    assert!((scene.world_bounds().min - DVec3::new(5000.0, 0.0, 5000.0)).length() < 1e-9);
}

#[test]
fn a_raised_cancel_flag_stops_the_load() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let text = format!("{SQUARE}f 1 2 3\n");
    let flag = Arc::new(AtomicBool::new(false));
    let options = LoadOptions {
        cancel: Some(Arc::clone(&flag)),
        ..LoadOptions::default()
    };
    let path = Path::new("dir/c.obj");
    let scene = load_slice(text.as_bytes(), path, None, &options).unwrap();
    assert_eq!(scene.triangles().len(), 1);
    flag.store(true, Ordering::Relaxed);
    let e = load_slice(text.as_bytes(), path, None, &options).unwrap_err();
    assert!(matches!(e, SceneError::Cancelled { .. }), "{e:?}");
    assert_eq!(e.to_string(), "dir/c.obj: loading cancelled");
}
