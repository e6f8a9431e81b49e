//! The fuzz targets' checks as plain functions of the input bytes: each
//! `fuzz_targets/NAME.rs` is `fuzz_target!(|data: &[u8]| checks::NAME(data))`,
//! and `tests/tests/fuzz_inputs.rs` includes this file to run the same
//! checks on stable over seed inputs, seeded mutations of them and
//! `fuzz/regressions/NAME/`. A check returns normally for any input and
//! panics (an assertion) only on a bug; nothing here depends on `libFuzzer`.

use std::path::Path;
use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::{
    BuildLimits, LinearOctree, LoadOptions, OccupancyParams, SceneBuilder, TriangleParams, UpAxis,
    load_slice,
};
use planner::Answer;
use planner::Status;
use planner::collide::first_collision;
use planner::flight::{FlightModel, FlightOptions};
use planner::forbidden::{ForbiddenSet, glob_match, parse_forbidden};
use planner::store::{self, decode, encode};
use planner::surface::{SurfaceModel, SurfaceOptions};
use planner::{Character, Profiles, Role};

/// The `i`-th little-endian `f32` of `data`, missing bytes read as zero.
fn f32_at(data: &[u8], i: usize) -> f32 {
    let mut b = [0u8; 4];
    for (k, v) in b.iter_mut().enumerate() {
        *v = data.get(4 * i + k).copied().unwrap_or(0);
    }
    f32::from_le_bytes(b)
}

/// GLB and glTF bytes through the importer (no folder: external buffers
/// are refused); a loaded scene is also built into both octrees.
pub fn scene_gltf(data: &[u8]) {
    let name = if data.starts_with(b"glTF") {
        "f.glb"
    } else {
        "f.gltf"
    };
    if let Ok(scene) = load_slice(data, Path::new(name), None, &LoadOptions::default()) {
        let cell = scene.bounds().extent().max_element().max(1e-3) / 16.0;
        if let Ok(tree) = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(cell)) {
            assert!(tree.validate().is_ok());
        }
        if let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default()) {
            assert!(tree.validate().is_ok());
        }
    }
}

/// OBJ text through the importer (no folder: no .mtl files are read).
pub fn scene_obj(data: &[u8]) {
    if let Ok(scene) = load_slice(data, Path::new("f.obj"), None, &LoadOptions::default())
        && let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default())
    {
        assert!(tree.validate().is_ok());
    }
}

/// The paper's forbidden-objects text format, and its glob matching (`*`
/// any run of characters, `?` any one, everything else literal: no escapes,
/// no classes).
///
/// The patterns are the trimmed lines that are neither blank nor comments,
/// in order, without repeats. Every pattern matches itself (`?` matches the
/// `?`, `*` the `*`) and its instances (each `*` replaced by "", "x" or
/// "*?ab", each `?` by one character). The first patterns agree with a
/// brute-force matcher ([`glob_oracle`]) on every probe (instances, near
/// misses, "", "tree-01"); one without `*` matches only names of its
/// length, one without globs only itself; and `ForbiddenSet::resolve` on a
/// scene whose objects are named by the probes flags exactly the objects
/// some pattern matches and warns once for each pattern that matches none.
pub fn forbidden(data: &[u8]) {
    let Ok(names) = parse_forbidden(data, Path::new("f.txt")) else {
        return;
    };
    let text = data.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(data);
    let mut expected: Vec<&str> = Vec::new();
    for line in text.split(|&b| b == b'\n') {
        let line = std::str::from_utf8(line)
            .expect("a parsed file is UTF-8")
            .trim();
        if !line.is_empty() && !line.starts_with('#') && !expected.contains(&line) {
            expected.push(line);
        }
    }
    assert_eq!(names, expected);
    for n in &names {
        assert!(!n.chars().any(char::is_control), "{n:?}");
        assert!(glob_match(n, n), "{n:?} does not match itself");
        for s in glob_instances(n) {
            assert!(glob_match(n, &s), "{n:?} does not match {s:?}");
        }
    }
    let patterns = &names[..names.len().min(8)];
    let mut probes = vec![String::new(), "tree-01".to_owned()];
    for p in patterns {
        probes.extend(glob_instances(p));
        let mut chars: Vec<char> = p.chars().collect();
        chars.pop();
        probes.push(chars.iter().collect());
        probes.push(format!("{p}x"));
        probes.push(format!("x{p}"));
        let mut first = p.chars();
        let c = first
            .next()
            .map_or('x', |c| if c == 'x' { 'y' } else { 'x' });
        probes.push(std::iter::once(c).chain(first).collect());
    }
    for p in patterns {
        let p_chars = p.chars().count();
        for s in &probes {
            let s_chars = s.chars().count();
            if !p.contains('*') && s_chars != p_chars {
                assert!(!glob_match(p, s), "{p:?} matches {s:?} of another length");
            }
            if !p.contains(['*', '?']) {
                assert_eq!(glob_match(p, s), p == s, "{p:?} against {s:?}");
            }
            // Brute force is quadratic: short pairs only.
            if p_chars * (s_chars + 1) <= 1 << 14 {
                assert_eq!(glob_match(p, s), glob_oracle(p, s), "{p:?} against {s:?}");
            }
        }
    }
    forbidden_resolve(patterns, &probes);
}

/// [`forbidden`]'s check of `ForbiddenSet::resolve`: `patterns` against a
/// scene with one object (one triangle) named by each short probe.
fn forbidden_resolve(patterns: &[String], probes: &[String]) {
    const SHORT: usize = 64;
    let patterns: Vec<String> = patterns
        .iter()
        .filter(|p| p.chars().count() <= SHORT)
        .cloned()
        .collect();
    let mut b = SceneBuilder::new("forbidden", UpAxis::Y);
    let Ok(base) = b.add_vertices([DVec3::ZERO, DVec3::X, DVec3::Z]) else {
        return;
    };
    for s in probes
        .iter()
        .filter(|s| s.chars().count() <= SHORT)
        .take(16)
    {
        let o = b.add_object(s);
        b.add_triangle(o, [base, base + 1, base + 2]);
    }
    let Ok(scene) = b.build() else { return };
    let set = ForbiddenSet::resolve(&scene, &patterns);
    let objects = scene.objects();
    assert_eq!(set.objects.len(), objects.len());
    for (i, o) in objects.iter().enumerate() {
        let matched = patterns.iter().any(|p| glob_oracle(p, &o.name));
        assert_eq!(set.contains(i), matched, "object {:?}", o.name);
    }
    assert!(!set.contains(objects.len()));
    let unmatched = patterns
        .iter()
        .filter(|p| !objects.iter().any(|o| glob_oracle(p, &o.name)))
        .count();
    assert_eq!(set.warnings.len(), unmatched, "{:?}", set.warnings);
}

/// Names that `pattern` describes: each `*` replaced by "", "x" and
/// "*?ab" (its metacharacters literal in a name), each `?` by `a`, `é` and
/// `?`.
fn glob_instances(pattern: &str) -> [String; 3] {
    [("", 'a'), ("x", 'é'), ("*?ab", '?')].map(|(star, one)| {
        let mut s = String::new();
        for c in pattern.chars() {
            match c {
                '*' => s.push_str(star),
                '?' => s.push(one),
                c => s.push(c),
            }
        }
        s
    })
}

/// Glob matching by brute force: which prefixes of `name` the pattern's
/// first characters match, one pattern character at a time.
fn glob_oracle(pattern: &str, name: &str) -> bool {
    let s: Vec<char> = name.chars().collect();
    let mut m = vec![false; s.len() + 1];
    m[0] = true;
    for c in pattern.chars() {
        let mut next = vec![false; s.len() + 1];
        if c == '*' {
            let mut any = false;
            for (n, &here) in next.iter_mut().zip(&m) {
                any |= here;
                *n = any;
            }
        } else {
            for j in 1..=s.len() {
                next[j] = m[j - 1] && (c == '?' || c == s[j - 1]);
            }
        }
        m = next;
    }
    m[s.len()]
}

/// TOML character profiles (no folder: `forbidden_file` is refused).
pub fn profiles(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(p) = Profiles::from_toml(text, Path::new("f.toml"), None)
    {
        for name in p.names() {
            let c = p.get(name).expect("listed");
            assert!(c.size.is_finite() && c.size.min_element() > 0.0);
            assert!(c.speed.is_finite() && c.speed > 0.0);
        }
    }
}

/// Saved octree files: checks, decoding, queries on what decodes, and a
/// round trip.
///
/// The first byte picks the mode: even, the rest is the file as it is
/// (most mutations then stop at the checksum); odd, the rest is a body
/// that [`seal_saved`] puts behind a good magic number, version, length and
/// checksum, so every input reaches the body decoder. What decodes passes
/// `validate()`, and encoding it again decodes to the same octree and
/// components (byte for byte when encoded once more).
pub fn saved_octree(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let wrapped = mode & 1 == 1;
    let bytes = if wrapped {
        seal_saved(rest)
    } else {
        rest.to_vec()
    };
    let path = Path::new("f.octree");
    let stored = match decode(path, bytes) {
        Ok(stored) => stored,
        Err(e) => {
            // A sealed body passes the magic number, version, length and
            // checksum: only its contents can be wrong.
            assert!(
                !wrapped || e.to_string().contains("cannot decode the header"),
                "a sealed body refused: {e}"
            );
            return;
        }
    };
    let Ok(parts) = stored.parts(100) else {
        return;
    };
    let (tree, components, navmesh) = (parts.tree, parts.components, parts.navmesh);
    assert_eq!(tree.validate(), Ok(()));
    let root = tree.root();
    let c = root.min + Vec3::splat(root.size * 0.5);
    let _ = tree.locate(c);
    let _ = tree.segment_leaves(root.min, root.min + Vec3::splat(root.size));
    let _ = tree.leaf_stats();
    // Components read back are those the octree gives (what decodes
    // has been checked against it), and their look-ups stay in range.
    if let Some(components) = &components {
        let mut lookup = components.lookup(&tree);
        if let Some(label) = lookup.at_point(c) {
            assert!((label as usize) < components.count());
            let _ = components.nearest_box(&tree, label, root.min);
        }
    }
    // Saved navigation meshes either are refused or answer queries.
    for raw in navmesh.iter().flat_map(|n| n.meshes.iter()) {
        if let Ok(mesh) = planner::navmesh::WalkMesh::from_raw(raw.clone()) {
            let a = raw
                .vertices
                .first()
                .map_or(Vec3::ZERO, |&v| Vec3::from_array(v));
            let b = raw
                .vertices
                .last()
                .map_or(Vec3::ZERO, |&v| Vec3::from_array(v));
            let _ = mesh.find_path(a, b, 1.0, 64);
        }
    }
    // The round trip. Postcard reads over-long integers, so the first
    // encoding may differ from the input; it is canonical after that.
    let again =
        encode(&stored.header, &tree, components.as_ref(), navmesh.as_ref()).expect("encodes");
    let back = decode(path, again.clone()).expect("a re-encoded octree decodes");
    let parts2 = back.parts(100).expect("a re-encoded octree's body decodes");
    let (tree2, components2, navmesh2) = (parts2.tree, parts2.components, parts2.navmesh);
    assert_eq!(components2, components);
    // (The meshes may hold NaN, which equals nothing: their encodings are
    // compared below.)
    let third = encode(
        &back.header,
        &tree2,
        components2.as_ref(),
        navmesh2.as_ref(),
    )
    .expect("encodes");
    assert!(third == again, "the round trip changed the octree");
}

/// A saved octree around `body`, as `planner::store` lays one out: magic
/// number, format version, body length, the body, and the checksum
/// (FNV-1a 64 over little-endian words of everything before, the tail
/// zero-padded, the length last). `tests/tests/fuzz_inputs.rs` checks that
/// this reproduces the store's own files.
pub fn seal_saved(body: &[u8]) -> Vec<u8> {
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut out = Vec::with_capacity(8 + 4 + 8 + body.len() + 8);
    out.extend(store::MAGIC);
    out.extend(store::FORMAT_VERSION.to_le_bytes());
    out.extend((body.len() as u64).to_le_bytes());
    out.extend(body);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut chunks = out.chunks_exact(8);
    for c in &mut chunks {
        let w = u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
        h = (h ^ w).wrapping_mul(PRIME);
    }
    let mut tail = [0u8; 8];
    tail[..chunks.remainder().len()].copy_from_slice(chunks.remainder());
    h = (h ^ u64::from_le_bytes(tail)).wrapping_mul(PRIME);
    h = (h ^ out.len() as u64).wrapping_mul(PRIME);
    out.extend(h.to_le_bytes());
    out
}

/// The flight planner's API with arbitrary numbers: character sizes,
/// refinement, start, goal, snap distance and budget, on a small scene.
/// Every answer passes [`check_flight`].
///
/// Input layout: `f32`s 0-2 size, 3-5 start, 6-8 goal (the scene's local
/// frame: the builder's coordinates less the bounds' centre, (5, 2.5, 5)),
/// 9 snap; byte 40 refinement (mod 4), byte 41 node budget / 100, byte 42
/// bit 0 set for grid (not any-angle) search.
pub fn flight_api(data: &[u8]) {
    let mut b = SceneBuilder::new("fuzz", UpAxis::Y);
    let o = b.add_object("floor");
    let Ok(base) = b.add_vertices([
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(10.0, 0.0, 0.0),
        DVec3::new(0.0, 3.0, 10.0),
        DVec3::new(5.0, 5.0, 5.0),
    ]) else {
        return;
    };
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 1, base + 3]);
    let Ok(scene) = b.build().map(Arc::new) else {
        return;
    };
    let size = Vec3::new(f32_at(data, 0), f32_at(data, 1), f32_at(data, 2));
    let refine = data.get(40).copied().unwrap_or(0) % 4;
    let character = Character::new("c", Role::Fly, size);
    // A small memory budget: tiny characters in this 10 m scene are legal
    // but slow to build; the fuzzer exercises the refusal instead.
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let Ok(mut model) = FlightModel::build_limited(&scene, &character, refine, &limits) else {
        return;
    };
    model.attach_landmarks(usize::from(data.get(43).copied().unwrap_or(0) % 4));
    let start = Vec3::new(f32_at(data, 3), f32_at(data, 4), f32_at(data, 5));
    let goal = Vec3::new(f32_at(data, 6), f32_at(data, 7), f32_at(data, 8));
    let options = FlightOptions {
        snap: Some(f32_at(data, 9)),
        node_budget: usize::from(data.get(41).copied().unwrap_or(0)) * 100,
        any_angle: data.get(42).is_none_or(|b| b & 1 == 0),
        heuristic_weight: 1.0 + f64::from(data.get(44).copied().unwrap_or(0) % 64) / 32.0,
        ..FlightOptions::default()
    };
    if let Ok(path) = model.plan(start, goal, &options) {
        assert!(path.waypoints.iter().all(|p| p.is_finite()));
        assert!(path.length.is_none_or(f64::is_finite));
        check_flight(&scene, &character, (start, goal), &options, &path);
    }
}

/// What a flight answer promises: a path (`found` or `partial`) with a
/// length, anything else none; a reason exactly for the blocked statuses;
/// snaps within the snap distance; a path that starts at the snapped
/// start (`start_snap` from the start, within the scene's tolerance) and,
/// when found, ends at the snapped goal; that misses every triangle (the
/// swept-box check `Planner::plan` runs, by brute force); whose length is
/// the sum of its segments' (relative 1e-4); and no more nodes expanded
/// than the budget allows.
fn check_flight(
    scene: &Arc<octree_core::Scene>,
    character: &Character,
    (start, goal): (Vec3, Vec3),
    options: &FlightOptions,
    path: &Answer,
) {
    let eps = scene.eps();
    let found = path.status == Status::Found;
    let has_path = found || path.status == Status::Partial;
    assert_eq!(!path.waypoints.is_empty(), has_path, "{path:?}");
    assert_eq!(path.length.is_some(), has_path, "{path:?}");
    let blocked = matches!(path.status, Status::StartBlocked | Status::GoalBlocked);
    assert_eq!(path.reason.is_some(), blocked, "{path:?}");
    let snap = options.snap.unwrap_or(character.largest_edge()).max(0.0);
    for d in [path.start_snap, path.goal_snap] {
        assert!(
            (0.0..=snap).contains(&d),
            "snap {d} beyond {snap}: {path:?}"
        );
    }
    // At most the budget is expanded; a search that gave up expanded all
    // of it (one that ends on its last expansion's goal has not given up).
    assert!(path.expanded <= options.node_budget, "{path:?}");
    if path.status == Status::BudgetExhausted {
        assert_eq!(path.expanded, options.node_budget, "{path:?}");
    }
    let (Some(&first), Some(&last), Some(length)) =
        (path.waypoints.first(), path.waypoints.last(), path.length)
    else {
        return;
    };
    let off = (first.distance(start) - path.start_snap).abs();
    assert!(
        off <= eps,
        "first waypoint {first} {off} m off the snapped start: {path:?}"
    );
    if found {
        let off = (last.distance(goal) - path.goal_snap).abs();
        assert!(
            off <= eps,
            "last waypoint {last} {off} m off the snapped goal: {path:?}"
        );
    }
    assert_eq!(
        first_collision(scene, &path.waypoints, character.half_extents()),
        None,
        "{path:?}"
    );
    let sum: f64 = path
        .waypoints
        .windows(2)
        .map(|w| w[0].as_dvec3().distance(w[1].as_dvec3()))
        .sum();
    assert!(
        (length - sum).abs() <= 1e-4 * sum + f64::from(eps),
        "length {length}, segments {sum}: {path:?}"
    );
}

/// The surface planner's API with arbitrary numbers: role, body size,
/// step, slope, start, goal, snap distance and budget, on a floor with a
/// box and a ramp. Every returned path must pass `check_path`.
///
/// Input layout: byte 0 bit 0 set for a crawler (else a walker); `f32`s
/// 1-3 size, 4 step, 5 slope (radians), 6-8 start, 9-11 goal, 12 snap;
/// byte 60 node budget / 100, byte 61 bit 0 set for no partial paths.
pub fn surface_api(data: &[u8]) {
    let mut b = SceneBuilder::new("fuzz", UpAxis::Y);
    let o = b.add_object("floor");
    let Ok(base) = b.add_vertices([
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::new(10.0, 0.0, 10.0),
        DVec3::new(10.0, 0.0, 0.0),
        DVec3::new(10.0, 2.0, 10.0),
        DVec3::new(10.0, 2.0, 0.0),
    ]) else {
        return;
    };
    b.add_triangle(o, [base, base + 1, base + 2]);
    b.add_triangle(o, [base, base + 2, base + 3]);
    b.add_triangle(o, [base + 3, base + 2, base + 4]);
    b.add_triangle(o, [base + 3, base + 4, base + 5]);
    if b.add_box("box", DVec3::new(4.0, 0.0, 4.0), DVec3::new(6.0, 1.0, 6.0))
        .is_err()
    {
        return;
    }
    let Ok(scene) = b.build().map(Arc::new) else {
        return;
    };
    let role = if data.first().is_some_and(|b| b & 1 == 1) {
        Role::Crawl
    } else {
        Role::Walk
    };
    let size = Vec3::new(f32_at(data, 1), f32_at(data, 2), f32_at(data, 3));
    let mut character = Character::new("c", role, size);
    character.max_step = f32_at(data, 4);
    character.max_slope_rad = f32_at(data, 5);
    let allowed = character.max_step.is_finite()
        && character.max_step >= 0.0
        && (0.0..1.57).contains(&character.max_slope_rad);
    if !allowed {
        // Profiles refuse these; the API takes what profiles allow.
        return;
    }
    let Ok(tree) = LinearOctree::build_triangles(&scene, &TriangleParams::default()) else {
        return;
    };
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let forbidden = ForbiddenSet::resolve(&scene, &[]);
    let Ok(model) = SurfaceModel::build(&scene, tree, &character, &forbidden, 50_000, &limits)
    else {
        return;
    };
    let start = Vec3::new(f32_at(data, 6), f32_at(data, 7), f32_at(data, 8));
    let goal = Vec3::new(f32_at(data, 9), f32_at(data, 10), f32_at(data, 11));
    let options = SurfaceOptions {
        snap: Some(f32_at(data, 12)),
        node_budget: usize::from(data.get(60).copied().unwrap_or(0)) * 100,
        partial: data.get(61).is_none_or(|b| b & 1 == 0),
    };
    let path = model.plan(start, goal, &options);
    assert!(path.waypoints.iter().all(|p| p.is_finite()));
    assert!(path.length.is_none_or(f64::is_finite));
    if !path.waypoints.is_empty() {
        assert_eq!(model.check_path(&path), Ok(()));
    }
}
