//! Character profiles and forbidden-object lists.

#![allow(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::path::Path;

use glam::{DVec3, Vec3};
use octree_core::{SceneBuilder, UpAxis};
use planner::forbidden::{ForbiddenSet, parse_forbidden};
use planner::{ProfileError, Profiles, Role};

const PROFILES: &str = r#"
[characters.eagle]
role = "fly"
size = [1.0, 0.4, 0.8]
speed = 12

[characters.rabbit]
role = "walk"
size = [0.3, 0.3, 0.4]
max_slope_deg = 30
max_step = 0.1
forbidden = ["slope-*"]

[characters.squirrel]
role = "crawl"
size = [0.25, 0.25, 0.25]
radius = 0.12
forbidden_file = "forbidden/squirrel.txt"
forbidden = ["river"]
"#;

#[test]
fn profiles_load_with_defaults_and_files() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("forbidden")).unwrap();
    std::fs::write(
        dir.path().join("forbidden/squirrel.txt"),
        "\u{feff}# the paper's format\r\nriver\r\n\r\n  pond?  \r\nriver\r\n",
    )
    .unwrap();
    let path = dir.path().join("characters.toml");
    std::fs::write(&path, PROFILES).unwrap();
    let profiles = Profiles::load(&path).unwrap();
    assert_eq!(
        profiles.names().collect::<Vec<_>>(),
        ["eagle", "rabbit", "squirrel"]
    );
    let eagle = profiles.get("eagle").unwrap();
    assert_eq!(eagle.role, Role::Fly);
    assert_eq!(eagle.largest_edge(), 1.0);
    assert_eq!(eagle.smallest_edge(), 0.4);
    assert_eq!(eagle.speed, 12.0);
    assert!(
        (eagle.max_slope_rad - 45f32.to_radians()).abs() < 1e-6,
        "default slope"
    );
    let rabbit = profiles.get("rabbit").unwrap();
    assert!((rabbit.max_slope_rad - 30f32.to_radians()).abs() < 1e-6);
    assert_eq!(rabbit.max_step, 0.1);
    assert_eq!(rabbit.half_extents(), Vec3::new(0.15, 0.15, 0.2));
    let squirrel = profiles.get("squirrel").unwrap();
    assert_eq!(squirrel.radius, Some(0.12));
    // The profile's list first, then the file's, each pattern once.
    assert_eq!(squirrel.forbidden, ["river", "pond?"]);
    assert_eq!(
        squirrel.max_step, 0.0625,
        "default: a quarter of the height"
    );
}

fn error(text: &str) -> String {
    match Profiles::from_toml(text, Path::new("p.toml"), None) {
        Ok(_) => panic!("expected an error for {text}"),
        Err(e) => {
            let s = e.to_string();
            assert!(!s.contains('\n'), "one line: {s}");
            s
        }
    }
}

#[test]
fn bad_profiles_name_the_key() {
    let e = error("[characters.a]\nrole = \"fly\"\nsize = [1, 1, 1]\nwings = 2\n");
    assert!(e.contains("wings") && e.starts_with("p.toml"), "{e}");
    let e = error("[characters.a]\nrole = \"swim\"\nsize = [1, 1, 1]\n");
    assert!(e.contains("swim"), "{e}");
    let e = error("[characters.a]\nrole = \"fly\"\nsize = [1, -1, 1]\n");
    assert!(e.contains("characters.a.size"), "{e}");
    let e = error("[characters.a]\nrole = \"fly\"\nsize = [1, nan, 1]\n");
    assert!(e.contains("characters.a.size"), "{e}");
    let e = error("[characters.a]\nrole = \"walk\"\nsize = [1, 1, 1]\nmax_slope_deg = 95\n");
    assert!(e.contains("characters.a.max_slope_deg"), "{e}");
    let e = error("[characters.a]\nrole = \"walk\"\nsize = [1, 1, 1]\nmax_step = -0.1\n");
    assert!(e.contains("characters.a.max_step"), "{e}");
    let e = error("[characters.a]\nrole = \"fly\"\nsize = [1, 1, 1]\nspeed = 0\n");
    assert!(e.contains("characters.a.speed"), "{e}");
    let e = error("[characters.a]\nrole = \"fly\"\nsize = [1, 1]\n");
    assert!(e.contains("size"), "{e}");
    let e = error("[characters.a]\nrole = \"fly\"\nsize = [1, 1, 1]\nforbidden = [\"\"]\n");
    assert!(e.contains("characters.a.forbidden[0]"), "{e}");
    let e = error("[characters.a]\nrole = \"fly\"\nsize = [1, 1, 1]\nforbidden_file = \"x.txt\"\n");
    assert!(e.contains("characters.a.forbidden_file"), "{e}");
    let e = error("[characters.a\n");
    assert!(e.starts_with("p.toml"), "{e}");
    let e = error("[people.a]\n");
    assert!(e.contains("people"), "{e}");
    let missing = Profiles::load("/no/such/profiles.toml").unwrap_err();
    assert!(matches!(missing, ProfileError::Io { .. }));
}

#[test]
fn forbidden_files_are_checked_line_by_line() {
    let path = Path::new("f.txt");
    assert_eq!(
        parse_forbidden(b"# c\n\nbridge\r\n  tree-*\n", path).unwrap(),
        ["bridge", "tree-*"]
    );
    let e = parse_forbidden(b"ok\n\xff\xfe\n", path).unwrap_err();
    assert_eq!(e.line, 2);
    assert!(e.to_string().starts_with("f.txt:2: not UTF-8"), "{e}");
    let e = parse_forbidden(b"ok\nbad\x07name\n", path).unwrap_err();
    assert_eq!(e.line, 2);
    assert!(parse_forbidden(b"", path).unwrap().is_empty());
    assert!(parse_forbidden(b"\xEF\xBB\xBF", path).unwrap().is_empty());
}

#[test]
fn patterns_resolve_against_scene_objects() {
    let mut b = SceneBuilder::new("s", UpAxis::Y);
    for name in ["river", "river-delta", "bridge", "oak-1", "oak-2"] {
        let o = b.add_object(name);
        let base = b
            .add_vertices(
                [DVec3::ZERO, DVec3::X, DVec3::Z].map(|p| p + DVec3::splat(f64::from(o.0))),
            )
            .unwrap();
        b.add_triangle(o, [base, base + 2, base + 1]);
    }
    let scene = b.build().unwrap();
    let set = ForbiddenSet::resolve(
        &scene,
        &["river*".to_owned(), "oak-?".to_owned(), "brigde".to_owned()],
    );
    assert_eq!(set.objects, [true, true, false, true, true]);
    assert_eq!(set.warnings.len(), 1);
    assert!(
        set.warnings[0].contains("\"brigde\"") && set.warnings[0].contains("\"bridge\""),
        "{:?}",
        set.warnings
    );
    assert!(set.contains(0) && !set.contains(2) && !set.contains(99));
}
