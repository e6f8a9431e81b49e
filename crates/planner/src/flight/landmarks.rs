//! Landmarks for long flights (a differential heuristic): the distances
//! from a few far-apart free leaves to every other, through the free-leaf
//! graph, so that a search through a maze is guided around walls instead
//! of filling every dead end the straight-line distance leaves open.
//!
//! A landmark's distance to a leaf is the length of a real path from the
//! landmark leaf's centre to the leaf's centre, through the centres of the
//! leaves and of the faces between them (each piece inside one convex free
//! leaf). By the triangle inequality, `|D(L, goal) - D(L, v)|` estimates the
//! distance from leaf `v` to the goal's leaf; the estimate can exceed the
//! shortest free path (centre paths zigzag), so, like a heuristic weight,
//! it trades a little length for far fewer expanded leaves.

use std::cmp::Reverse;

use glam::DVec3;
use octree_core::RootCube;
use octree_core::octree::FreeGraph;

use crate::search::{Open, RadixOpen};

/// Per landmark and leaf, the centre-path distance; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct Landmarks {
    /// The landmark leaves.
    leaves: Vec<u32>,
    /// `dist[k * n + v]`; infinite where `v` is not reached.
    dist: Vec<f32>,
    n: usize,
}

/// Every leaf's bounds, in `f64`.
fn leaf_boxes(graph: &FreeGraph, root: &RootCube) -> Vec<(DVec3, DVec3)> {
    (0..graph.len() as u32)
        .map(|i| {
            let b = graph.bounds(i, root);
            (b.min.as_dvec3(), b.max.as_dvec3())
        })
        .collect()
}

/// Dijkstra over the leaves from `from`'s centre: path lengths through
/// leaf and face centres (`boxes` holds each leaf's bounds).
fn centre_paths(graph: &FreeGraph, boxes: &[(DVec3, DVec3)], from: u32) -> Vec<f32> {
    let n = graph.len();
    let centre = |i: u32| {
        let (lo, hi) = boxes[i as usize];
        (lo + hi) * 0.5
    };
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    // Dijkstra pops its keys in order: a radix heap.
    let mut heap = RadixOpen::default();
    dist[from as usize] = 0.0;
    heap.push(0.0, from);
    while let Some(u) = heap.pop() {
        if std::mem::replace(&mut done[u as usize], true) {
            continue;
        }
        let d = dist[u as usize];
        let (lo_u, hi_u) = boxes[u as usize];
        let cu = (lo_u + hi_u) * 0.5;
        for &v in graph.neighbors(u) {
            let (lo_v, hi_v) = boxes[v as usize];
            let f = (lo_u.max(lo_v) + hi_u.min(hi_v)) * 0.5;
            let dv = d + cu.distance(f) + f.distance(centre(v));
            if dv < dist[v as usize] {
                dist[v as usize] = dv;
                heap.push(dv, v);
            }
        }
    }
    dist.into_iter().map(|d| d as f32).collect()
}

impl Landmarks {
    /// Picks up to `count` landmarks in the component with the most leaves
    /// (`components` labels each leaf), each the leaf farthest from those
    /// before (the first farthest from the component's coarsest leaf),
    /// with their distances.
    #[must_use]
    pub fn build(graph: &FreeGraph, root: &RootCube, components: &[u32], count: usize) -> Self {
        let n = graph.len();
        let mut leaves = Vec::new();
        let mut dist = Vec::new();
        let mut sizes = std::collections::BTreeMap::<u32, usize>::new();
        for &c in components {
            *sizes.entry(c).or_default() += 1;
        }
        let largest = sizes
            .iter()
            .max_by_key(|&(&c, &s)| (s, Reverse(c)))
            .map(|(&c, _)| c);
        let start = (0..n as u32)
            .filter(|&i| components.get(i as usize).copied() == largest)
            .min_by_key(|&i| graph.key(i).level());
        let Some(start) = start else {
            return Self { leaves, dist, n };
        };
        let boxes = leaf_boxes(graph, root);
        let mut nearest = centre_paths(graph, &boxes, start);
        for _ in 0..count {
            let far = (0..n as u32)
                .filter(|&i| nearest[i as usize].is_finite())
                .max_by(|&a, &b| nearest[a as usize].total_cmp(&nearest[b as usize]));
            let Some(far) = far.filter(|&f| nearest[f as usize] > 0.0) else {
                break;
            };
            let d = centre_paths(graph, &boxes, far);
            for (m, &x) in nearest.iter_mut().zip(&d) {
                *m = m.min(x);
            }
            leaves.push(far);
            dist.extend(d);
        }
        Self { leaves, dist, n }
    }

    /// Number of landmarks.
    #[must_use]
    pub fn len(&self) -> usize {
        self.leaves.len()
    }

    /// Whether there is none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.leaves.is_empty()
    }

    /// Heap bytes.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.dist.capacity() * size_of::<f32>() + self.leaves.capacity() * size_of::<u32>()
    }

    /// The estimated distance between the centres of leaves `a` and `b`:
    /// the largest `|D(L, a) - D(L, b)|` over the landmarks that reach
    /// both (0 when none does).
    #[must_use]
    pub fn estimate(&self, a: u32, b: u32) -> f64 {
        let mut best = 0.0f32;
        for k in 0..self.leaves.len() {
            let (da, db) = (
                self.dist[k * self.n + a as usize],
                self.dist[k * self.n + b as usize],
            );
            if da.is_finite() && db.is_finite() {
                best = best.max((da - db).abs());
            }
        }
        f64::from(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{UVec3, Vec3};
    use octree_core::octree::BuildLimits;
    use octree_core::{LinearOctree, MortonKey};

    /// Walls across a 32^3 grid with one gap each, so that centre paths
    /// wind, plus seeded scattered cells.
    fn maze() -> LinearOctree {
        let n = 32u32;
        let mut cells = Vec::new();
        for (i, x) in [6u32, 13, 20, 27].into_iter().enumerate() {
            let gap_z = if i % 2 == 0 { 1 } else { n - 2 };
            for y in 0..n {
                for z in 0..n {
                    if !(z == gap_z || z + 1 == gap_z) {
                        cells.push(UVec3::new(x, y, z));
                    }
                }
            }
        }
        let mut s = 0x2545_f491_u64;
        for _ in 0..400 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            cells.push(UVec3::new(
                (s % 32) as u32,
                ((s >> 8) % 32) as u32,
                ((s >> 16) % 32) as u32,
            ));
        }
        let keys = cells
            .into_iter()
            .filter_map(|c| MortonKey::from_cell(5, c))
            .collect();
        let root = RootCube {
            min: Vec3::ZERO,
            size: 32.0,
        };
        LinearOctree::from_cells(root, 5, keys).unwrap()
    }

    /// The maze, its graph and each leaf's component.
    fn maze_graph() -> (LinearOctree, FreeGraph, Vec<u32>) {
        let tree = maze();
        let graph = FreeGraph::build(&tree, &BuildLimits::default()).unwrap();
        let components = graph.component_labels(&tree, &tree.free_components());
        (tree, graph, components)
    }

    #[test]
    fn estimates_obey_the_triangle_inequality_of_centre_paths() {
        let (tree, graph, components) = maze_graph();
        let root = tree.root();
        let marks = Landmarks::build(&graph, &root, &components, 4);
        assert_eq!(marks.len(), 4);
        let boxes = leaf_boxes(&graph, &root);
        // Landmarks lie in the largest component, apart.
        let mut sizes = std::collections::HashMap::<u32, usize>::new();
        for &c in &components {
            *sizes.entry(c).or_default() += 1;
        }
        let largest = *sizes.iter().max_by_key(|e| *e.1).unwrap().0;
        assert!(
            marks
                .leaves
                .iter()
                .all(|&l| components[l as usize] == largest)
        );
        let mut distinct = marks.leaves.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), 4);
        let step = (graph.len() / 40).max(1);
        for a in (0..graph.len() as u32).step_by(step) {
            // The oracle: centre paths from `a` itself.
            let from_a = centre_paths(&graph, &boxes, a);
            assert_eq!(marks.estimate(a, a), 0.0);
            for b in (0..graph.len() as u32).step_by(step / 2 + 1) {
                let e = marks.estimate(a, b);
                assert_eq!(e, marks.estimate(b, a));
                let d = f64::from(from_a[b as usize]);
                if components[a as usize] == components[b as usize] {
                    assert!(e <= d * (1.0 + 1e-5) + 1e-4, "{a} {b}: {e} > {d}");
                } else {
                    assert!(d.is_infinite());
                }
            }
        }
    }

    #[test]
    fn centre_paths_run_round_the_walls() {
        let (tree, graph, components) = maze_graph();
        let root = tree.root();
        let marks = Landmarks::build(&graph, &root, &components, 2);
        // Two leaves on either side of the first wall, near its closed
        // end: the path goes round through the gap at the other end.
        let leaf = |p: Vec3| graph.index_of(tree.locate(p).key).unwrap();
        let (a, b) = (
            leaf(Vec3::new(5.5, 16.5, 28.5)),
            leaf(Vec3::new(7.5, 16.5, 28.5)),
        );
        let straight = 2.0;
        assert!(
            marks.estimate(a, b) > 10.0 * straight,
            "{}",
            marks.estimate(a, b)
        );
    }
}
