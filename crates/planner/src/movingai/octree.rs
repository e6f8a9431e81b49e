//! A voxel map as an occupancy octree, and the exact voxel walk that tells
//! whether a segment enters a blocked voxel.

use glam::{DVec3, UVec3, Vec3};
use octree_core::{LinearOctree, MAX_LEVEL, MortonKey, RootCube};

use super::{MovingAiError, VoxelMap};

/// The map as an occupancy octree of unit voxels: blocked voxels are gray
/// cells of the finest level, and so is a shell one voxel thick just past
/// the map's far faces (its near faces lie on the root cube's), which
/// seals the rest of the root cube off: no free leaf of the map touches a
/// free leaf outside it, and a cube holding voxels of both holds shell
/// voxels, so the map's free leaves are those of an octree whose outside
/// is all gray. Every gray leaf is then a voxel, kept as 4x4x4 block
/// masks. Voxel `(i, j, k)` is the cube `[i, i+1) x [j, j+1) x [k, k+1)`.
///
/// # Errors
/// [`MovingAiError::TooLargeForOctree`] for a side over `2^21` voxels.
pub fn voxel_octree(map: &VoxelMap) -> Result<LinearOctree, MovingAiError> {
    let too_large = || MovingAiError::TooLargeForOctree { size: map.size };
    let largest = map.size.iter().copied().max().unwrap_or(1);
    let depth = largest
        .checked_next_power_of_two()
        .map(u32::trailing_zeros)
        .filter(|&d| d <= u32::from(MAX_LEVEL))
        .ok_or_else(too_large)? as u8;
    let root = RootCube {
        min: Vec3::ZERO,
        // A power of two: exact in f32.
        size: (1u64 << depth) as f32,
    };
    let mut cells: Vec<MortonKey> = map
        .blocked_voxels()
        .filter_map(|v| MortonKey::from_cell(depth, UVec3::from(v)))
        .collect();
    // The shell: on each axis where the map ends before the root cube,
    // the layer of voxels just past it, over the map's extent on the other
    // two axes and one voxel beyond (the edges and the corner).
    let size = UVec3::from(map.size);
    let last = (1u32 << depth) - 1;
    for axis in 0..3 {
        if size[axis] > last {
            continue;
        }
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        for u in 0..=size[a].min(last) {
            for v in 0..=size[b].min(last) {
                let mut cell = UVec3::ZERO;
                cell[axis] = size[axis];
                cell[a] = u;
                cell[b] = v;
                cells.extend(MortonKey::from_cell(depth, cell));
            }
        }
    }
    // The depth is within the levels, the cells within the root: the
    // octree's checks pass, and a failure would still be reported.
    LinearOctree::from_cells(root, depth, cells).map_err(|_| too_large())
}

/// Whether the segment between two points (voxel units, voxel `(i, j, k)`
/// the cube `[i, i+1) x [j, j+1) x [k, k+1)`) passes through the interior
/// of a blocked voxel; outside the map counts as blocked.
///
/// Exact, by a voxel walk (Amanatides–Woo) in `f64`: the segment is cut at
/// every integer plane it crosses, and each piece lies in one closed voxel.
/// A piece enters that voxel iff its midpoint has no coordinate within
/// 1e-9 of an integer; otherwise it lies in a face or edge plane (or within
/// 2e-9 of one) and only touches. So running along faces and edges,
/// passing through edges and corners, or grazing by less than 1e-9 does
/// not count. A zero-length segment enters the voxel containing its point;
/// a point that is not finite or lies 2^40 voxels out counts as entering.
/// Cost: one step per plane crossed.
#[must_use]
pub fn segment_enters_blocked(map: &VoxelMap, a: DVec3, b: DVec3) -> bool {
    // How close to an integer a midpoint coordinate may be and still lie
    // in a grid plane.
    const PLANE: f64 = 1e-9;
    // Far outside any map (sides are below 2^32 voxels).
    const FAR: f64 = (1u64 << 40) as f64;
    // The comparison is false for NaN too.
    let near = |p: DVec3| p.abs().cmplt(DVec3::splat(FAR)).all();
    if !near(a) || !near(b) {
        return true;
    }
    let d = b - a;
    if d == DVec3::ZERO {
        return map.is_blocked(a.floor().as_i64vec3().to_array());
    }
    let (a, d) = (a.to_array(), d.to_array());
    // Per axis: the next integer plane ahead, the direction, and the segment
    // parameter there (infinite along a constant coordinate).
    let mut plane = [0.0; 3];
    let mut step = [0.0; 3];
    let mut next = [f64::INFINITY; 3];
    for k in 0..3 {
        if d[k] > 0.0 {
            (plane[k], step[k]) = (a[k].floor() + 1.0, 1.0);
        } else if d[k] < 0.0 {
            (plane[k], step[k]) = (a[k].ceil() - 1.0, -1.0);
        } else {
            continue;
        }
        next[k] = (plane[k] - a[k]) / d[k];
    }
    let mut t0 = 0.0;
    loop {
        let t1 = next[0].min(next[1]).min(next[2]).min(1.0);
        if t1 > t0 {
            let t = 0.5 * (t0 + t1);
            let m = [0, 1, 2].map(|k| a[k] + d[k] * t);
            let interior = m.iter().all(|&c| (c - c.round()).abs() > PLANE);
            if interior && map.is_blocked(m.map(|c| c.floor() as i64)) {
                return true;
            }
        }
        if t1 >= 1.0 {
            return false;
        }
        // Cross every plane at t1 together (an edge or a corner); near ties
        // leave pieces too short to count.
        for k in 0..3 {
            if next[k] == t1 {
                plane[k] += step[k];
                next[k] = (plane[k] - a[k]) / d[k];
            }
        }
        t0 = t1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use octree_core::octree::Adjacency;
    use std::path::Path;

    fn map(text: &str) -> VoxelMap {
        VoxelMap::parse(text, Path::new("t.3dmap")).unwrap()
    }

    #[test]
    fn maps_too_long_for_the_octree_are_refused() {
        // A side of 2^21 voxels fits, one more does not (it panicked
        // before: the octree's depth would have been 22).
        let fits = map("voxel 2097152 1 1\n");
        assert_eq!(voxel_octree(&fits).unwrap().depth(), 21);
        let long = map("voxel 2097153 1 1\n");
        let e = voxel_octree(&long).unwrap_err();
        assert!(
            matches!(
                e,
                MovingAiError::TooLargeForOctree {
                    size: [2_097_153, 1, 1]
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("grid mode has no such limit"), "{e}");
    }

    #[test]
    fn voxel_octree_closes_the_outside() {
        let m = map("voxel 5 3 2\n1 1 1\n4 2 0\n");
        let tree = voxel_octree(&m).unwrap();
        tree.validate().unwrap();
        assert_eq!(tree.depth(), 3);
        assert!(tree.has_gray_blocks());
        let inside = |key: MortonKey| {
            let b = tree.root().cell_bounds(key);
            b.max.cmple(Vec3::new(5.0, 3.0, 2.0)).all()
        };
        for x in 0..8 {
            for y in 0..8 {
                for z in 0..8 {
                    let p = Vec3::new(x as f32 + 0.5, y as f32 + 0.5, z as f32 + 0.5);
                    let leaf = tree.locate(p);
                    if x < 5 && y < 3 && z < 2 {
                        // A map voxel: gray when blocked; a free one lies
                        // in a free leaf inside the map that touches free
                        // leaves inside the map only.
                        assert_eq!(!leaf.is_empty(), m.is_blocked([x, y, z]), "{x} {y} {z}");
                        if leaf.is_empty() {
                            assert!(inside(leaf.key), "{x} {y} {z}");
                            for n in tree.all_neighbors(leaf.key, Adjacency::All) {
                                assert!(!n.is_empty() || inside(n.key), "{x} {y} {z}: {n:?}");
                            }
                        }
                    } else if x <= 5 && y <= 3 && z <= 2 {
                        assert!(!leaf.is_empty(), "the shell at {x} {y} {z}");
                    }
                }
            }
        }
        // Touching a blocked voxel's face is not entering it.
        assert!(!segment_enters_blocked(
            &m,
            DVec3::new(0.5, 1.5, 1.0),
            DVec3::new(3.5, 1.5, 1.0)
        ));
        assert!(segment_enters_blocked(
            &m,
            DVec3::new(0.5, 1.5, 1.5),
            DVec3::new(3.5, 1.5, 1.5)
        ));
    }
}
