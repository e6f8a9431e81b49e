//! Labels against a flood fill over the leaves; a closed shell; saved
//! arrays checked.
use super::*;
use crate::octree::{Adjacency, Leaf, PayloadKind};
use std::collections::HashMap;

/// A tree with gray cells at `depth` from a deterministic pattern.
fn tree_from(depth: u8, cells: &[UVec3]) -> LinearOctree {
    let mut gray: Vec<MortonKey> = cells
        .iter()
        .filter_map(|&c| MortonKey::from_cell(depth, c))
        .collect();
    gray.sort();
    gray.dedup();
    LinearOctree::from_parts(
        RootCube {
            min: Vec3::ZERO,
            size: 1.0,
        },
        depth,
        gray,
        PayloadKind::None,
        vec![],
        vec![],
        vec![],
    )
}

/// Brute force: flood fill over the empty leaves through
/// `all_neighbors` (face adjacency); open when a leaf touches the
/// root's boundary.
fn oracle(tree: &LinearOctree) -> (HashMap<MortonKey, usize>, Vec<bool>) {
    let empty: Vec<Leaf> = tree.leaves().filter(Leaf::is_empty).collect();
    let mut comp: HashMap<MortonKey, usize> = HashMap::new();
    let mut open = Vec::new();
    for leaf in &empty {
        if comp.contains_key(&leaf.key) {
            continue;
        }
        let c = open.len();
        open.push(false);
        let mut stack = vec![leaf.key];
        comp.insert(leaf.key, c);
        while let Some(k) = stack.pop() {
            if FACES.iter().any(|d| k.neighbor(*d).is_none()) {
                open[c] = true;
            }
            for n in tree.all_neighbors(k, Adjacency::Face) {
                if n.is_empty() && !comp.contains_key(&n.key) {
                    comp.insert(n.key, c);
                    stack.push(n.key);
                }
            }
        }
    }
    (comp, open)
}

fn check(tree: &LinearOctree) {
    let fc = tree.free_components();
    assert_eq!(fc, tree.free_components_serial());
    let (comp, open) = oracle(tree);
    assert_eq!(fc.count(), open.len(), "component count");
    let mut map: HashMap<usize, u32> = HashMap::new();
    let mut lookup = fc.lookup(tree);
    for leaf in tree.leaves() {
        let got = lookup.of(leaf.key);
        let Some(&want) = comp.get(&leaf.key) else {
            assert_eq!(got, None, "gray leaf {:?}", leaf.key);
            continue;
        };
        let got = got.expect("an empty leaf has a component");
        // The same partition: a bijection between labels.
        assert_eq!(*map.entry(want).or_insert(got), got, "leaf {:?}", leaf.key);
        assert_eq!(fc.is_open(got), open[want], "open flag of {:?}", leaf.key);
    }
    let raw = fc.to_raw();
    assert_eq!(FreeComponents::from_raw(raw, tree).unwrap(), fc);
}

use crate::test_rng::Rng;

#[test]
fn labels_match_a_flood_fill_on_random_trees() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for depth in [0u8, 1, 2, 3, 4, 7] {
        for density in [0u64, 5, 30, 60, 100] {
            let n = 1u32 << depth;
            let cells: Vec<UVec3> = (0..n * n * n)
                .map(|i| UVec3::new(i % n, (i / n) % n, i / (n * n)))
                .filter(|_| rng.next() % 100 < density)
                .collect();
            if depth == 7 && cells.len() > 40_000 {
                continue;
            }
            check(&tree_from(depth, &cells));
        }
    }
    // Deeper trees (several buckets and coarse leaves between them):
    // walls across the root with a few holes, and scattered cells.
    for (depth, round) in [(7u8, 0), (7, 1), (8, 2), (9, 3)] {
        let n = 1u32 << depth;
        let mut cells = Vec::new();
        for wall in 0..3 + round {
            let axis = (wall + round) % 3;
            let at = (rng.next() % u64::from(n)) as u32;
            let holes: Vec<(u32, u32)> = (0..wall % 3)
                .map(|_| {
                    (
                        (rng.next() % u64::from(n)) as u32,
                        (rng.next() % u64::from(n)) as u32,
                    )
                })
                .collect();
            for u in 0..n {
                for v in 0..n {
                    if holes.contains(&(u, v)) {
                        continue;
                    }
                    let mut c = [u, v, u];
                    c[axis] = at;
                    c[(axis + 1) % 3] = u;
                    c[(axis + 2) % 3] = v;
                    cells.push(UVec3::from_array(c));
                }
            }
        }
        for _ in 0..3000 {
            let r = rng.next();
            cells.push(UVec3::new(
                (r % u64::from(n)) as u32,
                ((r >> 20) % u64::from(n)) as u32,
                ((r >> 40) % u64::from(n)) as u32,
            ));
        }
        check(&tree_from(depth, &cells));
    }
}

#[test]
fn a_closed_shell_seals_its_inside() {
    // A hollow cube of gray cells at depth 8 (so buckets and coarse
    // leaves both appear): the inside is one sealed component, the
    // outside one open component.
    let mut cells = Vec::new();
    let (lo, hi) = (40u32, 180u32);
    for x in lo..=hi {
        for y in lo..=hi {
            for z in lo..=hi {
                let on = [x, y, z].iter().any(|&v| v == lo || v == hi);
                if on {
                    cells.push(UVec3::new(x, y, z));
                }
            }
        }
    }
    let tree = tree_from(8, &cells);
    let fc = tree.free_components();
    assert_eq!(fc.count(), 2);
    let mut lookup = fc.lookup(&tree);
    let inside = lookup.at_point(Vec3::splat(0.5)).unwrap();
    let outside = lookup.at_point(Vec3::splat(0.05)).unwrap();
    assert_ne!(inside, outside);
    assert!(!fc.is_open(inside) && fc.is_open(outside));
    assert_eq!(lookup.at_point(Vec3::splat(40.5 / 256.0)), None);
    // The nearest point of the outside to the centre lies just past the
    // shell's nearest face, cell 181 of 256 (the centre is cell 128).
    let (bmin, bmax, d) = fc.nearest_box(&tree, outside, Vec3::splat(0.5)).unwrap();
    let want = 181.0 / 256.0 - 0.5;
    assert!((d - want).abs() < 1e-6, "{d} vs {want}");
    let q = DVec3::splat(0.5).clamp(bmin + 1e-4, bmax - 1e-4).as_vec3();
    assert_eq!(lookup.at_point(q), Some(outside));
    // Punch a hole: one component, open.
    cells.retain(|c| *c != UVec3::new(lo, 100, 100));
    let tree = tree_from(8, &cells);
    let fc = tree.free_components();
    assert_eq!(fc.count(), 1);
    assert!(fc.is_open(0));
}

#[test]
fn saved_arrays_are_checked() {
    let tree = tree_from(8, &[UVec3::new(1, 1, 1), UVec3::new(200, 5, 7)]);
    let raw = tree.free_components().to_raw();
    let mut bad = raw.clone();
    bad.keys.pop();
    assert!(FreeComponents::from_raw(bad, &tree).is_err());
    let mut bad = raw.clone();
    bad.labels[0] = 99;
    assert!(FreeComponents::from_raw(bad, &tree).is_err());
    let other = tree_from(8, &[UVec3::new(1, 1, 1)]);
    assert!(FreeComponents::from_raw(raw, &other).is_err());
}
