//! Picking start and goal points by clicking on the 3D view: a ray
//! against the scene's triangles (the surface, for walkers and crawlers;
//! for flyers the surface lifted straight up by the fly height), or
//! against a horizontal plane at a chosen height (a flyer's click that
//! meets no triangle). Local frame throughout (Y up: the scene's up after
//! the import's up-axis mapping).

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

/// Where a flyer's click puts a point (local frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlyerPick {
    /// The surface under the pointer, lifted straight up by the fly height.
    Lifted(Vec3),
    /// No triangle under the pointer: the plane at the fly height above
    /// the scene's floor (its bounds' lowest point).
    Plane(Vec3),
}

impl FlyerPick {
    /// The picked point, local frame.
    #[must_use]
    pub fn point(self) -> Vec3 {
        match self {
            Self::Lifted(p) | Self::Plane(p) => p,
        }
    }
}

/// A flyer's pick: the surface hit of the ray `origin + t dir` (t > 0, as
/// [`pick_surface`]) moved up (+Y) by `fly_height_m`; without a hit, the
/// ray's point on the plane `floor + fly_height_m` (as [`pick_plane`]).
/// `None` when neither exists.
#[must_use]
pub fn pick_flyer(scene: &Scene, origin: Vec3, dir: Vec3, fly_height_m: f32) -> Option<FlyerPick> {
    match pick_surface(scene, origin, dir) {
        Some((hit, _)) => Some(FlyerPick::Lifted(hit + Vec3::Y * fly_height_m)),
        None => pick_plane(origin, dir, scene.bounds().min.y + fly_height_m).map(FlyerPick::Plane),
    }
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
    fn flyer_pick_lifts_the_surface_or_falls_back_to_the_plane() {
        let mut b = SceneBuilder::new("fly", UpAxis::Y);
        b.add_box(
            "block",
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(1.0, 4.0, 1.0),
        )
        .unwrap();
        let scene = b.build().unwrap();
        let above = scene.to_local(DVec3::new(0.5, 10.0, -0.25));
        let lifted = pick_flyer(&scene, above, Vec3::NEG_Y, 1.5).unwrap();
        let FlyerPick::Lifted(p) = lifted else {
            panic!("{lifted:?} is not on the surface");
        };
        let world = to_scene(&scene, p);
        assert!(
            (world - DVec3::new(0.5, 5.5, -0.25)).length() < 1e-4,
            "{world}"
        );

        // Beside the box, down at 45 degrees away from it: no triangle, so
        // the plane at the floor (y = 0) plus the height.
        let beside = scene.to_local(DVec3::new(3.0, 10.0, 0.0));
        let dir = Vec3::new(1.0, -1.0, 0.0).normalize();
        let plane = pick_flyer(&scene, beside, dir, 1.5).unwrap();
        let FlyerPick::Plane(p) = plane else {
            panic!("{plane:?} is not on the plane");
        };
        let world = to_scene(&scene, p);
        assert!(
            (world - DVec3::new(11.5, 1.5, 0.0)).length() < 1e-4,
            "{world}"
        );
        assert_eq!(plane.point(), p);

        // Up and away: neither.
        assert!(pick_flyer(&scene, beside, Vec3::Y, 1.5).is_none());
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
