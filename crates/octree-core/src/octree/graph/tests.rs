//! The graph against the octree's own neighbour search and segment walk,
//! on seeded random trees in both gray layouts.

use glam::{UVec3, Vec3};

use super::*;
use crate::octree::{Adjacency, RootCube};

use crate::test_rng::Rng;

/// Gray cells at `depth` with `density` percent, plus (for `mixed`) a few
/// coarser ones, so that the keys layout is used.
fn random_tree(rng: &mut Rng, depth: u8, density: u64, mixed: bool) -> LinearOctree {
    let n = 1u32 << depth;
    let mut cells: Vec<MortonKey> = (0..n * n * n)
        .map(|i| UVec3::new(i % n, (i / n) % n, i / (n * n)))
        .filter(|_| rng.next() % 100 < density)
        .filter_map(|c| MortonKey::from_cell(depth, c))
        .collect();
    if mixed {
        // Coarse cells replace what they cover.
        for _ in 0..3 {
            let m = 1u32 << (depth - 2);
            let c = UVec3::new(
                (rng.next() % u64::from(m)) as u32,
                (rng.next() % u64::from(m)) as u32,
                (rng.next() % u64::from(m)) as u32,
            );
            let coarse = MortonKey::from_cell(depth - 2, c).unwrap();
            cells.retain(|k| !coarse.contains(*k));
            cells.push(coarse);
        }
    }
    let root = RootCube {
        min: Vec3::new(-3.0, 1.0, 0.5),
        size: 8.0,
    };
    LinearOctree::from_cells(root, depth, cells).unwrap()
}

fn trees() -> Vec<LinearOctree> {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut out = Vec::new();
    for depth in [2u8, 3, 5] {
        for density in [0u64, 10, 40, 80] {
            for mixed in [false, true] {
                out.push(random_tree(&mut rng, depth, density, mixed));
            }
        }
    }
    out
}

#[test]
fn rows_are_the_octree_face_neighbours() {
    for tree in trees() {
        let graph = FreeGraph::build(&tree, &BuildLimits::default()).unwrap();
        assert!(graph.fits(&tree));
        let free: Vec<Leaf> = tree.leaves().filter(Leaf::is_empty).collect();
        assert_eq!(graph.len(), free.len());
        let mut near = Vec::new();
        for leaf in free {
            let i = graph
                .index_of(leaf.key)
                .expect("every free leaf is indexed");
            assert_eq!(graph.key(i), leaf.key);
            tree.free_neighbors_into(leaf.key, Adjacency::Face, &mut near);
            let expected: Vec<MortonKey> = near.iter().map(|l| l.key).collect();
            let got: Vec<MortonKey> = graph.neighbors(i).iter().map(|&j| graph.key(j)).collect();
            assert_eq!(got, expected, "leaf {:?}", leaf.key);
        }
        // Index order is raw key order.
        assert!(
            (1..graph.len()).all(|i| graph.key(i as u32 - 1).raw() < graph.key(i as u32).raw())
        );
    }
}

#[test]
fn gray_cells_are_not_indexed() {
    for tree in trees() {
        let graph = FreeGraph::build(&tree, &BuildLimits::default()).unwrap();
        assert!(tree.gray_keys().all(|k| graph.index_of(k).is_none()));
    }
}

#[test]
fn walks_through_the_graph_visit_the_same_leaves() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for tree in trees() {
        let graph = FreeGraph::build(&tree, &BuildLimits::default()).unwrap();
        let root = tree.root();
        let point = |rng: &mut Rng| {
            // Some points on the grid planes, some beyond the root.
            let unit = glam::DVec3::new(rng.unit(), rng.unit(), rng.unit()).as_vec3();
            let mut p = root.min + unit * root.size;
            if rng.next().is_multiple_of(4) {
                p.x = root.min.x + (rng.next() % 33) as f32 * root.size / 32.0;
            }
            if rng.next().is_multiple_of(10) {
                p.y += root.size * 0.3;
            }
            p
        };
        for _ in 0..300 {
            let (a, b) = (point(&mut rng), point(&mut rng));
            let expected = tree.segment_leaves(a, b);
            // The walk's start as its leaf, another free leaf, or none.
            let start = tree.locate(a);
            let hints = [
                graph.index_of(start.key),
                (!graph.is_empty()).then(|| (rng.next() % graph.len() as u64) as u32),
                None,
            ];
            for from in hints {
                let mut got = Vec::new();
                tree.walk_segment_in(&graph, from, a, b, |c| {
                    got.push(c);
                    true
                });
                assert_eq!(got, expected, "{a} -> {b} from {from:?}");
            }
        }
    }
}

#[test]
fn one_and_many_threads_build_the_same_graph() {
    let mut rng = Rng(7);
    // Enough free leaves for the parallel branch.
    let tree = random_tree(&mut rng, 6, 30, false);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| FreeGraph::build(&tree, &BuildLimits::default()).unwrap());
    let before = crate::parallel::branches_taken();
    let many = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(|| FreeGraph::build(&tree, &BuildLimits::default()).unwrap());
    assert!(crate::parallel::branches_taken() > before);
    assert_eq!(one, many);
}

#[test]
fn the_budget_and_the_cancel_flag_are_honoured() {
    let mut rng = Rng(11);
    let tree = random_tree(&mut rng, 4, 20, false);
    let tight = BuildLimits {
        memory_budget: 100,
        ..BuildLimits::default()
    };
    assert!(matches!(
        FreeGraph::build(&tree, &tight),
        Err(OctreeError::OverBudget { .. })
    ));
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let cancelled = BuildLimits {
        cancel: Some(flag),
        ..BuildLimits::default()
    };
    assert!(matches!(
        FreeGraph::build(&tree, &cancelled),
        Err(OctreeError::Cancelled)
    ));
}

#[test]
fn bounds_are_the_cells_bounds() {
    for tree in trees() {
        let graph = FreeGraph::build(&tree, &BuildLimits::default()).unwrap();
        let root = tree.root();
        for i in 0..graph.len() as u32 {
            assert_eq!(graph.bounds(i, &root), root.cell_bounds(graph.key(i)));
        }
    }
}

#[test]
fn component_labels_are_the_components_of_each_leaf() {
    for tree in trees() {
        let graph = FreeGraph::build(&tree, &BuildLimits::default()).unwrap();
        let components = tree.free_components();
        let labels = graph.component_labels(&tree, &components);
        let mut lookup = components.lookup(&tree);
        for (i, &label) in labels.iter().enumerate() {
            assert_eq!(Some(label), lookup.of(graph.key(i as u32)));
        }
    }
}
