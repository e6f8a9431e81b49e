//! The triangle-intersection pass of the precise model: in every gray leaf
//! of a triangle octree, each pair of triangles from different groups
//! (objects, or pieces of one object) is tested, and where they cross or
//! touch within the tolerance the contact is kept. Pairs met in several
//! leaves are tested once.

use glam::Vec3;
use rayon::prelude::*;

use crate::octree::{LinearOctree, PayloadKind};
use crate::predicates::{TriangleContact, triangle_triangle};
use crate::scene::Scene;

/// Where two triangles of different groups meet.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// The lower triangle index.
    pub a: u32,
    /// The higher triangle index.
    pub b: u32,
    /// The intersection: a segment (possibly a point), or the overlap
    /// polygon of coplanar triangles.
    pub shape: TriangleContact,
}

/// Leaves above which candidate pairs are gathered in parallel.
const PARALLEL_LEAVES: usize = 256;

/// The contacts between triangles of different objects in `scene`, found
/// through the gray leaves of `tree` (a triangle octree of `scene`),
/// touching within `eps` metres. Sorted by `(a, b)`; the same for any
/// number of threads.
#[must_use]
pub fn object_contacts(scene: &Scene, tree: &LinearOctree, eps: f32) -> Vec<Contact> {
    let groups: Vec<u32> = scene.triangle_objects().iter().map(|o| o.0).collect();
    contacts_between_groups(scene, tree, &groups, eps)
}

/// As [`object_contacts`], with any grouping of the triangles: pairs whose
/// `groups` entries differ are tested.
///
/// # Panics
/// When `groups` has not one entry per triangle.
#[must_use]
pub fn contacts_between_groups(
    scene: &Scene,
    tree: &LinearOctree,
    groups: &[u32],
    eps: f32,
) -> Vec<Contact> {
    assert_eq!(
        groups.len(),
        scene.triangles().len(),
        "one group per triangle"
    );
    if tree.payload_kind() != PayloadKind::Triangles {
        return Vec::new();
    }
    let pairs_in = |g: usize| {
        let ids = tree.payload(g as u32);
        let mut pairs = Vec::new();
        for (i, &x) in ids.iter().enumerate() {
            for &y in &ids[i + 1..] {
                if groups[x as usize] != groups[y as usize] {
                    pairs.push((x.min(y), x.max(y)));
                }
            }
        }
        pairs
    };
    let leaves = tree.gray_count();
    let mut pairs: Vec<(u32, u32)> = if crate::parallel::take(leaves >= PARALLEL_LEAVES) {
        (0..leaves)
            .into_par_iter()
            .flat_map_iter(pairs_in)
            .collect()
    } else {
        (0..leaves).flat_map(pairs_in).collect()
    };
    if pairs.len() >= 1 << 16 {
        pairs.par_sort_unstable();
    } else {
        pairs.sort_unstable();
    }
    pairs.dedup();
    let eps = f64::from(eps);
    let test = |&(a, b): &(u32, u32)| {
        let ta = scene.triangle(a as usize).map(Vec3::as_dvec3);
        let tb = scene.triangle(b as usize).map(Vec3::as_dvec3);
        triangle_triangle(ta, tb, eps).map(|shape| Contact { a, b, shape })
    };
    if crate::parallel::take(pairs.len() >= PARALLEL_LEAVES) {
        pairs.par_iter().filter_map(test).collect()
    } else {
        pairs.iter().filter_map(test).collect()
    }
}
