//! Malformed files: the assimp edge cases in `../shared/assets/edge-cases`
//! and 1,000 seeded mutations each of a small GLB and a small OBJ give a
//! result or a clear error, never a panic or a hang.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::path::{Path, PathBuf};

use octree_core::{LoadOptions, SceneError, load, load_slice};
use tests::SplitMix64;

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            files_under(&path, out);
        } else if matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("gltf" | "glb" | "obj")
        ) {
            out.push(path);
        }
    }
}

#[test]
fn assimp_edge_cases_give_documented_answers() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let dir = assets.join("edge-cases");
    let mut files = Vec::new();
    files_under(&dir, &mut files);
    assert!(files.len() >= 9, "edge cases found: {files:?}");
    for path in files {
        let name = path.strip_prefix(&dir).unwrap().display().to_string();
        let result = load(&path, &LoadOptions::default());
        // The documented answer for each known file.
        let expected: Option<&str> = match name.as_str() {
            "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb" => {
                Some("no triangles (12 dropped: 12 with non-finite vertices")
            }
            "IndexOutOfRange/AllIndicesOutOfRange.gltf" => {
                Some("meshes[0].primitives[0].indices: index 65535 at position 0 is out of range")
            }
            "IndexOutOfRange/IndexOutOfRange.gltf" => {
                Some("meshes[0].primitives[0].indices: index 255 at position 0 is out of range")
            }
            "MissingBin/BoxTextured.gltf" => Some("cannot read buffers[0] \"BoxTextured0.bin\""),
            "RecursiveNodes/RecursiveNodes.gltf" => {
                Some("nodes[1].children: node 0 is reached twice")
            }
            "empty.obj" => Some("the scene has no triangles"),
            "malformed.obj" => {
                Some("malformed.obj:23: face vertex \"12\": vertex index 12 is out of range")
            }
            "number_formats.obj" => {
                Some("number_formats.obj:11: vertex: \"3.1+e2\" is not a number")
            }
            "box_longline.obj" => None,
            other => {
                // A file added later: any clean answer will do.
                eprintln!(
                    "{other}: {:?}",
                    result.as_ref().map(|s| s.triangles().len())
                );
                continue;
            }
        };
        match (expected, result) {
            (Some(message), Err(e)) => {
                let text = e.to_string();
                assert!(text.contains(message), "{name}: got {text:?}");
                assert!(!text.contains('\n'), "{name}: one line");
            }
            (None, Ok(scene)) => {
                // The box's faces are written as one very long line each, with
                // repeated corners; the repeats triangulate to zero-area
                // triangles, which are dropped and counted.
                assert_eq!(scene.objects().len(), 1, "{name}");
                assert!(scene.triangles().len() >= 12, "{name}");
                assert!(scene.dropped().zero_area > 0, "{name}");
                let b = scene.world_bounds();
                assert!((b.max - b.min - glam::DVec3::ONE).length() < 1e-9, "{name}");
            }
            (Some(_), Ok(_)) => panic!("{name}: expected an error"),
            (None, Err(e)) => panic!("{name}: {e}"),
        }
    }
}

/// One random change of a byte string.
fn mutate(rng: &mut SplitMix64, bytes: &mut Vec<u8>, numbers: &[&[u8]]) {
    match rng.below(6) {
        0 => {
            let at = rng.below(bytes.len() + 1);
            bytes.truncate(at);
        }
        1 => {
            for _ in 0..=rng.below(8) {
                if !bytes.is_empty() {
                    let at = rng.below(bytes.len());
                    bytes[at] ^= 1 << rng.below(8);
                }
            }
        }
        2 => {
            if !bytes.is_empty() {
                let at = rng.below(bytes.len());
                bytes[at] = rng.next_u64() as u8;
            }
        }
        3 | 4 => {
            // Replace a run of digits by a huge, negative or odd number.
            let digits: Vec<usize> = (0..bytes.len())
                .filter(|&i| bytes[i].is_ascii_digit())
                .collect();
            if digits.is_empty() {
                return;
            }
            let start = digits[rng.below(digits.len())];
            let end = (start..bytes.len())
                .find(|&i| !bytes[i].is_ascii_digit())
                .unwrap_or(bytes.len());
            let number = numbers[rng.below(numbers.len())];
            bytes.splice(start..end, number.iter().copied());
        }
        _ => {
            // Duplicate or delete a slice.
            if bytes.is_empty() {
                return;
            }
            let a = rng.below(bytes.len());
            let b = (a + rng.below(64)).min(bytes.len());
            if rng.below(2) == 0 {
                let copy: Vec<u8> = bytes[a..b].to_vec();
                bytes.splice(a..a, copy);
            } else {
                bytes.drain(a..b);
            }
        }
    }
}

const NUMBERS: &[&[u8]] = &[
    b"0",
    b"18446744073709551615",
    b"18446744073709551616",
    b"4294967295",
    b"4294967296",
    b"2147483648",
    b"-1",
    b"1e308",
    b"1e-320",
    b"nan",
    b"inf",
    b"65535",
    b"3",
];

/// Mutations per test: 1,000, or `MUTATION_ROUNDS` for a longer search.
fn rounds() -> usize {
    std::env::var("MUTATION_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(1000)
}

/// Loads every mutation; a panic fails the test. Returns how many loaded.
fn run_mutations(seed: u64, base: &[u8], path: &Path, rounds: usize) -> usize {
    let mut rng = SplitMix64(seed);
    let mut ok = 0;
    for _ in 0..rounds {
        let mut bytes = base.to_vec();
        for _ in 0..=rng.below(3) {
            mutate(&mut rng, &mut bytes, NUMBERS);
        }
        match load_slice(&bytes, path, None, &LoadOptions::default()) {
            Ok(scene) => {
                assert!(!scene.triangles().is_empty());
                assert!(scene.positions().iter().all(|p| p.is_finite()));
                ok += 1;
            }
            Err(e) => {
                let text = e.to_string();
                assert!(!text.is_empty() && !text.contains('\n'), "{text:?}");
                assert!(text.starts_with(&path.display().to_string()), "{text:?}");
            }
        }
    }
    ok
}

#[test]
fn mutated_glb_never_panics() {
    let (json, bin) = tests::sample_gltf();
    let base = tests::glb(&json, &bin);
    let scene = load_slice(&base, Path::new("m.glb"), None, &LoadOptions::default()).unwrap();
    assert_eq!(scene.objects().len(), 3);
    // Byte-level mutations of the container.
    let ok = run_mutations(1, &base, Path::new("m.glb"), rounds());
    eprintln!("GLB bytes: {ok}/{} mutations still load", rounds());
    // JSON-level mutations, re-wrapped in a valid container, reach deeper.
    let text = serde_json::to_vec(&json).unwrap();
    let mut rng = SplitMix64(2);
    let mut loaded = 0;
    for _ in 0..rounds() {
        let mut doc = text.clone();
        mutate(&mut rng, &mut doc, NUMBERS);
        let Ok(value) = serde_json::from_slice::<serde_json::Value>(&doc) else {
            continue;
        };
        let bytes = tests::glb(&value, &bin);
        if load_slice(&bytes, Path::new("j.glb"), None, &LoadOptions::default()).is_ok() {
            loaded += 1;
        }
    }
    eprintln!("GLB JSON: {loaded}/{} mutations still load", rounds());
}

#[test]
fn mutated_obj_never_panics() {
    let base = tests::SAMPLE_OBJ.as_bytes();
    let scene = load_slice(base, Path::new("m.obj"), None, &LoadOptions::default()).unwrap();
    let names: Vec<&str> = scene.objects().iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["floor", "pillar"]);
    let ok = run_mutations(3, base, Path::new("m.obj"), rounds());
    eprintln!("OBJ: {ok}/{} mutations still load", rounds());
}

#[test]
fn errors_are_typed() {
    let e = load_slice(
        b"solid x",
        Path::new("a.stl"),
        None,
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, SceneError::UnknownFormat { .. }), "{e}");
    let e = load("/nonexistent/scene.glb", &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }), "{e}");
}
