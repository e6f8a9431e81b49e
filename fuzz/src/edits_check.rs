//! The `scene_edits` target's check: scene edits, from an edits file's
//! TOML or decoded from bytes, applied to a small scene, and a flyer's
//! octree updated to the edited scene.
//!
//! Layout: byte 0 even, the rest is the text of an edits file (read
//! without a folder, so `add` entries are refused); odd, the rest is a
//! list of edits, 42 bytes each: a kind (`% 3`: remove, move, add), a
//! name (an index into [`NAMES`]) and ten little-endian `f32`s (the
//! translation, the rotation's x, y, z, w and the scale; an add places a
//! unit box), missing bytes read as zero.

use std::collections::BTreeSet;
use std::path::Path;

use glam::{DQuat, DVec3, Vec3};
use octree_core::octree::FreeGraph;
use octree_core::{
    BuildLimits, LinearOctree, LoadOptions, OccupancyParams, Placement, Scene, SceneBuilder,
    SceneEdit, UpAxis,
};
use planner::edits::parse_edits;

/// The names the byte layout picks from: the scene's objects, names it
/// does not have, and one that its builder would rename.
pub const NAMES: [&str; 7] = ["floor", "crate", "car#2", "car", "door", "", "crate#2"];

/// A floor, a crate and two cars (the second named `car#2`).
fn scene() -> Scene {
    let mut b = SceneBuilder::new("edits", UpAxis::Y);
    let boxes = [
        ("floor", [-5.0, -0.1, -5.0], [5.0, 0.0, 5.0]),
        ("crate", [1.0, 0.0, 1.0], [2.0, 1.0, 2.0]),
        ("car", [-3.0, 0.0, -3.0], [-1.0, 1.0, -2.0]),
        ("car", [3.0, 0.0, -3.0], [4.0, 1.0, -2.0]),
    ];
    for (name, lo, hi) in boxes {
        b.add_box(name, DVec3::from(lo), DVec3::from(hi))
            .expect("a box");
    }
    b.build().expect("the scene")
}

/// A unit box, the scene an add places.
fn unit_box() -> Scene {
    let mut b = SceneBuilder::new("unit", UpAxis::Y);
    b.add_box("unit", DVec3::ZERO, DVec3::ONE).expect("a box");
    b.build().expect("the box")
}

/// The `i`-th little-endian `f32` of `data` as `f64`, missing bytes read
/// as zero.
fn number(data: &[u8], i: usize) -> f64 {
    let mut b = [0u8; 4];
    for (k, v) in b.iter_mut().enumerate() {
        *v = data.get(4 * i + k).copied().unwrap_or(0);
    }
    f64::from(f32::from_le_bytes(b))
}

/// The edits the bytes encode (see the module docs).
fn decoded(data: &[u8]) -> Vec<SceneEdit> {
    data.chunks(42)
        .take(16)
        .map(|op| {
            let name = NAMES[usize::from(op.get(1).copied().unwrap_or(0)) % NAMES.len()].to_owned();
            let f = |i| number(&op[2.min(op.len())..], i);
            let placement = Placement {
                translation: DVec3::new(f(0), f(1), f(2)),
                rotation: DQuat::from_xyzw(f(3), f(4), f(5), f(6)),
                scale: DVec3::new(f(7), f(8), f(9)),
            };
            match op[0] % 3 {
                0 => SceneEdit::Remove(name),
                1 => SceneEdit::Move { name, placement },
                _ => SceneEdit::Add {
                    scene: Box::new(unit_box()),
                    name: (op.get(1).copied().unwrap_or(0) % 2 == 0).then_some(name),
                    placement,
                },
            }
        })
        .collect()
}

/// Applies the input's edits to [`scene`] and checks the result: an
/// error names its edit; an edited scene has unique names, holds no
/// removed object that was not added again, no more triangles than the
/// scene and its adds, and is the same when the edits are applied again;
/// a flyer's octree updated to it is the one built from scratch.
pub fn scene_edits(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let edits = if mode % 2 == 0 {
        let Ok(text) = std::str::from_utf8(rest) else {
            return;
        };
        match parse_edits(text, Path::new("e.toml"), None, &LoadOptions::default()) {
            Ok(edits) => edits,
            Err(e) => {
                let message = e.to_string();
                assert!(message.starts_with("e.toml: "), "{message}");
                return;
            }
        }
    } else {
        decoded(rest)
    };
    let base = scene();
    let edited = match base.edited(&edits) {
        Ok(s) => s,
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.starts_with("edit ") || message.starts_with("after the edits: "),
                "{message}"
            );
            return;
        }
    };
    let names: Vec<&str> = edited.objects().iter().map(|o| o.name.as_str()).collect();
    let unique: BTreeSet<&str> = names.iter().copied().collect();
    assert_eq!(unique.len(), names.len(), "{names:?}");
    let mut gone = BTreeSet::new();
    let mut added = 0;
    for e in &edits {
        match e {
            SceneEdit::Remove(n) => {
                gone.insert(n.as_str());
            }
            SceneEdit::Add { scene, name, .. } => {
                added += scene.triangles().len();
                let new: Vec<&str> = match name {
                    Some(n) => vec![n.as_str()],
                    None => scene.objects().iter().map(|o| o.name.as_str()).collect(),
                };
                for n in new {
                    gone.remove(n);
                }
            }
            SceneEdit::Move { .. } => {}
        }
    }
    for n in gone {
        assert!(edited.object_by_name(n).is_none(), "{n:?} was removed");
    }
    assert!(edited.triangles().len() <= base.triangles().len() + added);
    let again = base.edited(&edits).expect("the same edits apply again");
    assert_eq!(again.positions(), edited.positions());
    assert_eq!(again.triangles(), edited.triangles());
    assert_eq!(again.objects(), edited.objects());
    check_update(&base, &edited);
}

/// A flyer's configuration-space octree of `base` updated to `edited`
/// where the edits reach is the one built from scratch over `edited`, and
/// so is its free-leaf graph.
fn check_update(base: &Scene, edited: &Scene) {
    let params = OccupancyParams {
        inflate: Vec3::splat(0.25),
        refine: 3,
        ..OccupancyParams::agent(0.5)
    };
    let limits = BuildLimits {
        memory_budget: 64 << 20,
        cancel: None,
    };
    let build = |scene| LinearOctree::build_occupancy_limited(scene, &params, &limits);
    let (Ok(before), Ok(after)) = (build(base), build(edited)) else {
        return;
    };
    let (updated, update) = before
        .update_occupancy((base, edited), &params, &limits)
        .expect("an update within the builds' budget");
    assert!(
        updated == after,
        "the update differs from the build ({update:?})"
    );
    // The free-leaf graph updated with it is the one built afresh.
    let (Some(update), Ok(graph), Ok(fresh)) = (
        update,
        FreeGraph::build(&before, &limits),
        FreeGraph::build(&after, &limits),
    ) else {
        return;
    };
    let graph = graph
        .update((&before, &updated), &update.buckets, &limits)
        .expect("a graph update within the builds' budget");
    assert!(graph == fresh, "the updated graph differs from the build");
}
