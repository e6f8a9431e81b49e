//! Octree builds against brute force on seeded random scenes: occupancy
//! (voxelised and sampled), triangle octrees, point location, determinism
//! across thread counts, and the resolution rules.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::collections::BTreeSet;

use glam::{DVec3, Vec3};
use octree_core::octree::sample_triangle;
use octree_core::predicates::triangle_box_overlap;
use octree_core::{
    LinearOctree, Marking, MortonKey, OccupancyParams, Resolution, Scene, TriangleParams,
};

mod common;
use common::{Rng, random_scene};

fn corners(scene: &Scene, t: usize) -> [DVec3; 3] {
    scene.triangle(t).map(Vec3::as_dvec3)
}

/// Gray cells by brute force: every cell of the finest level against every
/// triangle, with the voxeliser's cell growth.
fn brute_force_gray(scene: &Scene, tree: &LinearOctree, inflate: DVec3) -> BTreeSet<u64> {
    let depth = tree.depth();
    let n = 1u32 << depth;
    let h = tree.root().cell_size(depth);
    let mut out = BTreeSet::new();
    for x in 0..n {
        for y in 0..n {
            for z in 0..n {
                let key = MortonKey::from_cell(depth, glam::UVec3::new(x, y, z)).unwrap();
                let b = tree.root().cell_bounds(key);
                let center = (b.min.as_dvec3() + b.max.as_dvec3()) / 2.0;
                let half = DVec3::splat(h / 2.0 * (1.0 + 2e-6)) + inflate;
                if (0..scene.triangles().len())
                    .any(|t| triangle_box_overlap(corners(scene, t), center, half))
                {
                    out.insert(key.raw());
                }
            }
        }
    }
    out
}

fn assert_complete(tree: &LinearOctree) {
    tree.validate().unwrap();
    let leaves: Vec<_> = tree.leaves().collect();
    assert_eq!(leaves.len(), tree.leaf_count());
    assert_eq!(leaves.first().unwrap().key.curve_range().start, 0);
    assert_eq!(leaves.last().unwrap().key.curve_range().end, 1 << 63);
    for w in leaves.windows(2) {
        assert_eq!(w[0].key.curve_range().end, w[1].key.curve_range().start);
    }
    // Empty leaves are the coarsest: a parent of an empty leaf holds gray.
    let gray: Vec<MortonKey> = tree.gray_keys().collect();
    for leaf in leaves.iter().filter(|l| l.is_empty()) {
        if let Some(parent) = leaf.key.parent() {
            assert!(
                gray.iter().any(|g| parent.contains(*g)),
                "{:?} could merge",
                leaf.key
            );
        }
    }
}

#[test]
fn voxelisation_matches_brute_force() {
    for seed in 0..6 {
        let scene = random_scene(seed, 60, 3);
        for (depth_cells, inflate) in [
            (3.0f32, Vec3::ZERO),
            (0.7, Vec3::ZERO),
            (0.7, Vec3::new(0.3, 0.1, 0.5)),
            (1.1, Vec3::splat(2.0)),
        ] {
            let params = OccupancyParams {
                parallel_threshold: if seed % 2 == 0 { 0 } else { usize::MAX },
                inflate,
                ..OccupancyParams::cell(depth_cells)
            };
            let tree = LinearOctree::build_occupancy(&scene, &params).unwrap();
            assert_complete(&tree);
            let got: BTreeSet<u64> = tree.gray_keys().map(MortonKey::raw).collect();
            let expected = brute_force_gray(&scene, &tree, inflate.as_dvec3());
            assert_eq!(
                got, expected,
                "seed {seed} cell {depth_cells} inflate {inflate}"
            );
        }
    }
}

#[test]
fn samples_mark_a_subset_of_voxels() {
    for seed in 10..16 {
        let scene = random_scene(seed, 200, 2);
        for resolution in [Resolution::CellSize(0.4), Resolution::AgentSize(0.5)] {
            let voxel = OccupancyParams {
                resolution,
                ..OccupancyParams::cell(1.0)
            };
            let sampled = OccupancyParams {
                marking: Marking::PaperSamples { spacing: None },
                ..voxel
            };
            let v = LinearOctree::build_occupancy(&scene, &voxel).unwrap();
            let s = LinearOctree::build_occupancy(&scene, &sampled).unwrap();
            assert_complete(&s);
            assert_eq!(v.root(), s.root());
            let voxels: BTreeSet<MortonKey> = v.gray_keys().collect();
            assert!(s.gray_keys().all(|k| voxels.contains(&k)));
            // Every sample lies in its gray leaf.
            for g in 0..s.gray_count() as u32 {
                let bounds = s.root().cell_bounds(s.gray_key(g));
                for &id in s.payload(g) {
                    let p = s.samples()[id as usize];
                    assert!(bounds.min.cmple(p + 1e-5).all() && bounds.max.cmpge(p - 1e-5).all());
                }
            }
        }
    }
}

#[test]
fn paper_sampling_rule() {
    let tri = [DVec3::ZERO, DVec3::X, DVec3::Z];
    let mut out = Vec::new();
    sample_triangle(tri, 1.5, &mut out);
    assert_eq!(
        out.len(),
        3,
        "edges shorter than the spacing: vertices only"
    );
    out.clear();
    sample_triangle(tri, 0.25, &mut out);
    // Legs of 1 m: 5 steps each (0.2 m), a grid of 21 points; the
    // hypotenuse (1.41 m) gets 6 steps, 5 points inside it.
    assert_eq!(out.len(), 26);
    assert!(
        out.iter()
            .all(|p| p.x >= 0.0 && p.z >= 0.0 && p.x + p.z <= 1.0 + 1e-12)
    );
    for corner in tri {
        assert!(out.iter().any(|p| (*p - corner).length() < 1e-12));
    }
    let mut hypotenuse: Vec<f64> = out
        .iter()
        .filter(|p| (p.x + p.z - 1.0).abs() < 1e-12)
        .map(|p| p.x)
        .collect();
    hypotenuse.sort_by(f64::total_cmp);
    assert!(
        hypotenuse
            .windows(2)
            .all(|w| (w[1] - w[0]) * 2f64.sqrt() < 0.25)
    );
    // A sliver 10 m long and 1 cm wide: a grid along its longest edge
    // would take 861 points; the grid on the two shorter edges about 300.
    out.clear();
    sample_triangle(
        [
            DVec3::ZERO,
            DVec3::new(10.0, 0.0, 0.0),
            DVec3::new(5.0, 0.0, 0.01),
        ],
        0.25,
        &mut out,
    );
    assert!(out.len() < 320, "{}", out.len());
}

#[test]
fn resolution_rules() {
    let scene = random_scene(3, 50, 1);
    for l in [0.05f32, 0.3, 1.0, 2.5, 100.0] {
        let (root, depth) = Resolution::AgentSize(l).root_and_depth(&scene).unwrap();
        let s = root.cell_size(depth);
        let l = f64::from(l);
        if depth > 0 {
            assert!(s >= 0.75 * l - 1e-9 && s < 1.5 * l, "L {l}: side {s}");
        } else {
            assert!(s < 1.5 * l);
        }
    }
    let (root, depth) = Resolution::CellSize(0.3).root_and_depth(&scene).unwrap();
    assert!((root.cell_size(depth) - 0.3).abs() < 1e-6);
    // The grid is anchored at the bounds' centre: the centre is a cell corner.
    let k = (f64::from(scene.bounds().center().x - root.min.x)) / 0.3;
    assert!((k - k.round()).abs() < 1e-3, "{k}");
    assert!(Resolution::CellSize(1e-9).root_and_depth(&scene).is_err());
    assert!(
        Resolution::AgentSize(f32::NAN)
            .root_and_depth(&scene)
            .is_err()
    );
    assert!(Resolution::CellSize(-1.0).root_and_depth(&scene).is_err());
}

#[test]
fn triangle_octree_matches_brute_force() {
    for seed in 20..24 {
        let scene = random_scene(seed, 150, 4);
        let params = TriangleParams {
            max_per_leaf: 6,
            max_depth: 6,
            parallel_threshold: if seed % 2 == 0 { 0 } else { usize::MAX },
            max_leaves: None,
        };
        let tree = LinearOctree::build_triangles(&scene, &params).unwrap();
        assert_complete(&tree);
        let slack = f64::from(scene.eps());
        for leaf in tree.leaves() {
            let b = tree.root().cell_bounds(leaf.key);
            let center = (b.min.as_dvec3() + b.max.as_dvec3()) / 2.0;
            let half = (b.max.as_dvec3() - b.min.as_dvec3()) / 2.0 + slack;
            let expected: Vec<u32> = (0..scene.triangles().len() as u32)
                .filter(|&t| triangle_box_overlap(corners(&scene, t as usize), center, half))
                .collect();
            match leaf.gray {
                Some(g) => {
                    let mut got = tree.payload(g).to_vec();
                    got.sort_unstable();
                    assert_eq!(got, expected, "{:?}", leaf.key);
                    if got.len() > 6 && leaf.key.level() < 6 {
                        assert!(
                            cannot_separate(&scene, &tree, leaf.key, &got),
                            "{:?}",
                            leaf.key
                        );
                    }
                }
                None => assert!(expected.is_empty(), "{:?} holds {expected:?}", leaf.key),
            }
        }
    }
}

/// The documented reasons a leaf over the limit did not split: its
/// children would be below twice the tolerance, or two of them would each
/// keep all its triangles.
fn cannot_separate(scene: &Scene, tree: &LinearOctree, key: MortonKey, triangles: &[u32]) -> bool {
    let slack = f64::from(scene.eps());
    if tree.root().cell_size(key.level() + 1) < 2.0 * slack {
        return true;
    }
    let full = (0..8)
        .filter(|&o| {
            let b = tree.root().cell_bounds(key.child(o).unwrap());
            let center = (b.min.as_dvec3() + b.max.as_dvec3()) / 2.0;
            let half = (b.max.as_dvec3() - b.min.as_dvec3()) / 2.0 + slack;
            triangles
                .iter()
                .all(|&t| triangle_box_overlap(corners(scene, t as usize), center, half))
        })
        .count();
    full >= 2
}

#[test]
fn fans_around_an_edge_do_not_split_to_the_deepest_level() {
    // 24 triangles sharing one 1 m edge (a paddle wheel), far above the
    // per-leaf limit everywhere along the edge.
    let mut b = octree_core::SceneBuilder::new("fan", octree_core::UpAxis::Y);
    let o = b.add_object("wheel");
    let axis = b.add_vertices([DVec3::ZERO, DVec3::Y]).unwrap();
    for k in 0..24 {
        let angle = f64::from(k) * std::f64::consts::TAU / 24.0;
        let tip = b
            .add_vertices([DVec3::new(angle.cos(), 0.5, angle.sin())])
            .unwrap();
        b.add_triangle(o, [axis, axis + 1, tip]);
    }
    let scene = b.build().unwrap();
    let tree = LinearOctree::build_triangles(&scene, &TriangleParams::default()).unwrap();
    assert_complete(&tree);
    assert!(tree.leaf_count() < 5_000, "{} leaves", tree.leaf_count());
    for g in 0..tree.gray_count() as u32 {
        let key = tree.gray_key(g);
        let mut ids = tree.payload(g).to_vec();
        ids.sort_unstable();
        if ids.len() > 8 {
            assert!(cannot_separate(&scene, &tree, key, &ids), "{key:?}");
        }
    }
}

#[test]
fn point_location_matches_linear_scan() {
    let scene = random_scene(7, 120, 2);
    let tree = LinearOctree::build_triangles(
        &scene,
        &TriangleParams {
            max_per_leaf: 4,
            ..TriangleParams::default()
        },
    )
    .unwrap();
    let leaves: Vec<_> = tree.leaves().collect();
    let mut rng = Rng(99);
    let root = tree.root();
    for _ in 0..5000 {
        let p = root.min + (rng.v() * f64::from(root.size)).as_vec3();
        let located = tree.locate(p);
        let cell = root.cell_of(p, octree_core::MAX_LEVEL);
        let code = octree_core::morton::encode(cell);
        let scanned = leaves
            .iter()
            .find(|l| l.key.curve_range().contains(&code))
            .unwrap();
        assert_eq!(located, *scanned);
        let b = root.cell_bounds(located.key);
        assert!(
            b.min.cmple(p + Vec3::splat(1e-4)).all() && b.max.cmpge(p - Vec3::splat(1e-4)).all()
        );
    }
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn builds_are_identical_with_one_and_two_threads() {
    let scene = random_scene(42, 3000, 5);
    let occupancy = OccupancyParams {
        parallel_threshold: 0,
        ..OccupancyParams::cell(0.05)
    };
    let samples = OccupancyParams {
        marking: Marking::PaperSamples { spacing: None },
        ..occupancy
    };
    let triangles = TriangleParams {
        parallel_threshold: 0,
        ..TriangleParams::default()
    };
    for build in [
        &(|| LinearOctree::build_occupancy(&scene, &occupancy).unwrap())
            as &(dyn Fn() -> LinearOctree + Sync),
        &|| LinearOctree::build_occupancy(&scene, &samples).unwrap(),
        &|| LinearOctree::build_triangles(&scene, &triangles).unwrap(),
    ] {
        let one = in_pool(1, build);
        let two = in_pool(2, build);
        one.validate().unwrap();
        assert!(one.gray_count() > 1000);
        assert_eq!(one, two);
    }
    // The sequential path (threshold above the scene) agrees too.
    let sequential = LinearOctree::build_occupancy(
        &scene,
        &OccupancyParams {
            parallel_threshold: usize::MAX,
            ..occupancy
        },
    )
    .unwrap();
    assert_eq!(
        sequential,
        in_pool(2, || LinearOctree::build_occupancy(&scene, &occupancy)
            .unwrap())
    );
}

#[test]
fn bad_parameters_are_errors() {
    let scene = random_scene(1, 10, 1);
    let zero = TriangleParams {
        max_per_leaf: 0,
        ..TriangleParams::default()
    };
    assert!(LinearOctree::build_triangles(&scene, &zero).is_err());
    let deep = TriangleParams {
        max_depth: 22,
        ..TriangleParams::default()
    };
    assert!(LinearOctree::build_triangles(&scene, &deep).is_err());
    assert!(LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.0)).is_err());
}

/// A change to a saved octree's arrays.
type Damage = fn(&mut octree_core::RawOctree);

/// An occupancy octree keeps its gray leaves as 4x4x4 block masks; its
/// raw arrays read back to the same tree, as do the same leaves given as
/// keys, and damaged blocks are refused with the reason.
#[test]
fn gray_blocks_round_trip_and_damaged_ones_are_refused() {
    let scene = random_scene(3, 60, 2);
    let tree = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.3)).unwrap();
    assert!(tree.has_gray_blocks() && tree.depth() >= 2);
    let raw = tree.to_raw();
    assert!(raw.gray.is_empty() && raw.gray_block_level == tree.depth());
    assert_eq!(
        raw.gray_masks
            .iter()
            .map(|m| m.count_ones() as usize)
            .sum::<usize>(),
        tree.gray_count()
    );
    let n = scene.triangles().len();
    assert_eq!(LinearOctree::from_raw(raw.clone(), n).unwrap(), tree);
    let as_keys = octree_core::RawOctree {
        gray: tree.gray_keys().map(MortonKey::raw).collect(),
        gray_block_level: 0,
        gray_blocks: vec![],
        gray_masks: vec![],
        ..raw.clone()
    };
    assert_eq!(LinearOctree::from_raw(as_keys.clone(), n).unwrap(), tree);
    let damaged: [(&str, Damage); 5] = [
        ("is empty", |r| r.gray_masks[0] = 0),
        ("unsorted", |r| r.gray_blocks.swap(0, 1)),
        ("masks", |r| {
            r.gray_masks.pop();
        }),
        ("deeper than", |r| r.depth -= 1),
        ("both as keys and as blocks", |r| r.gray.push(8)),
    ];
    for (want, damage) in damaged {
        let mut r = raw.clone();
        damage(&mut r);
        let e = LinearOctree::from_raw(r, n).map_or_else(|e| e.to_string(), |_| "read".into());
        assert!(e.contains(want), "{want}: {e}");
    }
    // The keys layout still checks its keys.
    let mut r = as_keys;
    r.gray.swap(0, 1);
    let e = LinearOctree::from_raw(r, n).unwrap_err().to_string();
    assert!(e.contains("overlap or are unsorted"), "{e}");
}
