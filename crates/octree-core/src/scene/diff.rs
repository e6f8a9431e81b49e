//! What differs between two versions of a scene: the triangles of the
//! objects that one has and the other has not, or has elsewhere. The
//! octrees' local updates voxelise again only where those reach.

use std::collections::HashMap;

use super::Scene;

/// The triangles of the objects that differ between two scenes with the
/// same local frame ([`Scene::diff`]): an object differs when the other
/// scene has no object of its name, or one whose triangles are not the
/// same corners, bit for bit, in the same order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SceneDiff {
    /// Triangles of the first scene, ascending.
    pub old: Vec<u32>,
    /// Triangles of the second scene, ascending.
    pub new: Vec<u32>,
}

impl SceneDiff {
    /// Whether the scenes hold the same objects.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.old.is_empty() && self.new.is_empty()
    }
}

/// Each object's triangles, in order.
fn by_object(scene: &Scene) -> Vec<Vec<u32>> {
    let mut rows = vec![Vec::new(); scene.objects().len()];
    for (t, o) in scene.triangle_objects().iter().enumerate() {
        rows[o.index()].push(t as u32);
    }
    rows
}

impl Scene {
    /// The triangles that differ between this scene and `new` (see
    /// [`SceneDiff`]); `None` when their local frames differ (another
    /// origin), where every coordinate may differ.
    #[must_use]
    pub fn diff(&self, new: &Self) -> Option<SceneDiff> {
        if self.origin() != new.origin() {
            return None;
        }
        let (old_rows, new_rows) = (by_object(self), by_object(new));
        let old_names: HashMap<&str, usize> = self
            .objects()
            .iter()
            .enumerate()
            .map(|(i, o)| (o.name.as_str(), i))
            .collect();
        let same_corners = |old_row: &[u32], row: &[u32]| {
            old_row.len() == row.len()
                && old_row
                    .iter()
                    .zip(row)
                    .all(|(&a, &b)| self.triangle(a as usize) == new.triangle(b as usize))
        };
        let mut diff = SceneDiff::default();
        let mut matched = vec![false; old_rows.len()];
        for (o, row) in new_rows.iter().enumerate() {
            match old_names.get(new.objects()[o].name.as_str()) {
                Some(&id) if same_corners(&old_rows[id], row) => matched[id] = true,
                _ => diff.new.extend(row),
            }
        }
        for (row, _) in old_rows.iter().zip(&matched).filter(|(_, m)| !**m) {
            diff.old.extend(row);
        }
        diff.old.sort_unstable();
        diff.new.sort_unstable();
        Some(diff)
    }
}

#[cfg(test)]
mod tests {
    use glam::{DQuat, DVec3};

    use super::*;
    use crate::scene::{Placement, SceneBuilder, SceneEdit, UpAxis};

    /// A floor wider than anything moved, and two crates.
    fn yard() -> Scene {
        let mut b = SceneBuilder::new("yard", UpAxis::Y);
        b.add_box(
            "floor",
            DVec3::new(-20.0, -0.1, -20.0),
            DVec3::new(20.0, 0.0, 20.0),
        )
        .unwrap();
        b.add_box("a", DVec3::new(1.0, 0.0, 1.0), DVec3::new(2.0, 1.0, 2.0))
            .unwrap();
        b.add_box("b", DVec3::new(-3.0, 0.0, 1.0), DVec3::new(-2.0, 1.0, 2.0))
            .unwrap();
        b.build().unwrap()
    }

    fn rows(scene: &Scene, name: &str) -> Vec<u32> {
        by_object(scene)[scene.object_by_name(name).unwrap().index()].clone()
    }

    #[test]
    fn a_moved_object_differs_and_the_others_do_not() {
        let s = yard();
        assert_eq!(s.diff(&s), Some(SceneDiff::default()));
        let moved = s
            .edited(&[SceneEdit::Move {
                name: "a".into(),
                placement: Placement {
                    translation: DVec3::new(0.0, 0.0, 3.0),
                    rotation: DQuat::IDENTITY,
                    scale: DVec3::ONE,
                },
            }])
            .unwrap();
        let d = s.diff(&moved).unwrap();
        assert_eq!(
            (d.old.clone(), d.new.clone()),
            (rows(&s, "a"), rows(&moved, "a"))
        );
        // A removed object's triangles are the old scene's only; the
        // triangles after it are renumbered but the same.
        let removed = s.edited(&[SceneEdit::Remove("a".into())]).unwrap();
        let d = s.diff(&removed).unwrap();
        assert_eq!(d.old, rows(&s, "a"));
        assert!(d.new.is_empty());
        // Back again: the other way round.
        let d = removed.diff(&s).unwrap();
        assert!(d.old.is_empty());
        assert_eq!(d.new, rows(&s, "a"));
    }

    #[test]
    fn scenes_of_another_origin_are_not_compared() {
        let s = yard();
        // Removing the floor shrinks the bounds: the origin moves.
        let small = s.edited(&[SceneEdit::Remove("floor".into())]).unwrap();
        assert_ne!(s.origin(), small.origin());
        assert_eq!(s.diff(&small), None);
    }
}
