//! Picking start and goal points by clicking on the 3D view: a ray
//! against the scene's triangles (the surface, for walkers and crawlers),
//! or against a horizontal plane at a chosen height (free space, for
//! flyers). Local frame throughout.

use glam::{DVec3, Vec3};
use octree_core::Scene;
use octree_core::predicates::ray_triangle;
use rayon::prelude::*;

/// The nearest triangle the ray `origin + t dir` (t > 0) meets: the hit
/// point (local frame) and the triangle's index. A linear scan over the
/// triangles, in parallel: a click, not a per-frame query.
#[must_use]
pub fn pick_surface(scene: &Scene, origin: Vec3, dir: Vec3) -> Option<(Vec3, usize)> {
    let (o, d) = (origin.as_dvec3(), dir.as_dvec3());
    let best = (0..scene.triangles().len())
        .into_par_iter()
        .filter_map(|t| {
            let tri = scene.triangle(t).map(Vec3::as_dvec3);
            ray_triangle(o, d, tri).filter(|&s| s > 0.0).map(|s| (s, t))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))?;
    Some(((o + d * best.0).as_vec3(), best.1))
}

/// Where the ray meets the plane `y = height` (local frame), in front of
/// the origin.
#[must_use]
pub fn pick_plane(origin: Vec3, dir: Vec3, height: f32) -> Option<Vec3> {
    if dir.y.abs() < 1e-9 {
        return None;
    }
    let t = (height - origin.y) / dir.y;
    (t > 0.0).then(|| origin + dir * t)
}

/// Converts a local-frame pick to the scene frame.
#[must_use]
pub fn to_scene(scene: &Scene, local: Vec3) -> DVec3 {
    scene.to_world(local)
}

#[cfg(test)]
mod tests {
    use super::*;
    use octree_core::{SceneBuilder, UpAxis};

    #[test]
    fn surface_pick_finds_the_nearest_face() {
        let mut b = SceneBuilder::new("pick", UpAxis::Y);
        b.add_box(
            "low",
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(1.0, 1.0, 1.0),
        )
        .unwrap();
        b.add_box(
            "high",
            DVec3::new(-1.0, 3.0, -1.0),
            DVec3::new(1.0, 4.0, 1.0),
        )
        .unwrap();
        let scene = b.build().unwrap();
        let top = scene.to_local(DVec3::new(0.0, 10.0, 0.0));
        let (hit, t) = pick_surface(&scene, top, Vec3::NEG_Y).unwrap();
        let world = to_scene(&scene, hit);
        assert!((world.y - 4.0).abs() < 1e-4, "{world}");
        assert_eq!(scene.triangle_objects()[t].index(), 1);
        assert!(pick_surface(&scene, top, Vec3::Y).is_none());
    }

    #[test]
    fn plane_pick() {
        let p = pick_plane(
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::new(0.0, -1.0, 1.0).normalize(),
            2.0,
        )
        .unwrap();
        assert!((p - Vec3::new(0.0, 2.0, 8.0)).length() < 1e-5);
        assert!(pick_plane(Vec3::ZERO, Vec3::X, 1.0).is_none());
        assert!(pick_plane(Vec3::ZERO, Vec3::Y, -1.0).is_none());
    }
}
