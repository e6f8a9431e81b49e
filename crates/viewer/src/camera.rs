//! The orbit camera of the 3D view, in the scene's local frame (Y up,
//! right-handed, metres; `Scene` positions are relative to its origin).
//!
//! Conventions (the screenshot camera of DESIGN section 6 follows them):
//! * the eye sits at `target + distance * (cos(el) sin(az), sin(el),
//!   cos(el) cos(az))`: azimuth turns from +Z towards +X, elevation lifts
//!   towards +Y;
//! * *framing* a box puts its centre at the target and its bounding sphere
//!   (radius: half the box's diagonal) just inside the narrower of the two
//!   fields of view: `distance = radius / sin(min(fov_y, fov_x) / 2)`;
//! * the projection is `glam`'s right-handed perspective with depth 0..1
//!   (wgpu), near `distance / 1000`, far `distance + 4 radius`.

use glam::{Mat4, Vec2, Vec3};
use octree_core::Aabb;

/// The screenshot camera's azimuth (DESIGN section 6), degrees.
pub const SCREENSHOT_AZIMUTH_DEG: f32 = 45.0;
/// The screenshot camera's elevation, degrees.
pub const SCREENSHOT_ELEVATION_DEG: f32 = 30.0;
/// The vertical field of view of every view, degrees.
pub const FOV_Y_DEG: f32 = 45.0;

/// An orbit camera around a target point.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrbitCamera {
    /// The point looked at (local frame).
    pub target: Vec3,
    /// Eye to target, metres (> 0).
    pub distance: f32,
    /// Turn about +Y from +Z towards +X, radians.
    pub azimuth_rad: f32,
    /// Lift above the XZ plane, radians, within +-89 degrees.
    pub elevation_rad: f32,
    /// Vertical field of view, radians.
    pub fov_y_rad: f32,
    /// Radius of the scene's bounding sphere, metres: sets the far plane.
    pub scene_radius: f32,
}

impl OrbitCamera {
    /// The camera that frames `bounds` (see the module docs) from the given
    /// angles for a view of width / height `aspect`.
    #[must_use]
    pub fn framing(bounds: &Aabb, aspect: f32, azimuth_rad: f32, elevation_rad: f32) -> Self {
        let fov_y_rad = FOV_Y_DEG.to_radians();
        let radius = if bounds.is_empty() {
            1.0
        } else {
            (bounds.diagonal() * 0.5).max(1e-3)
        };
        let mut camera = Self {
            target: if bounds.is_empty() {
                Vec3::ZERO
            } else {
                bounds.center()
            },
            distance: 1.0,
            azimuth_rad,
            elevation_rad,
            fov_y_rad,
            scene_radius: radius,
        };
        camera.distance = radius / (camera.narrow_fov(aspect) * 0.5).sin();
        camera
    }

    /// The screenshot camera of DESIGN section 6 for `bounds`.
    #[must_use]
    pub fn screenshot(bounds: &Aabb, aspect: f32) -> Self {
        Self::framing(
            bounds,
            aspect,
            SCREENSHOT_AZIMUTH_DEG.to_radians(),
            SCREENSHOT_ELEVATION_DEG.to_radians(),
        )
    }

    /// The narrower of the vertical and horizontal fields of view.
    #[must_use]
    pub fn narrow_fov(&self, aspect: f32) -> f32 {
        let fov_x = 2.0 * (aspect * (self.fov_y_rad * 0.5).tan()).atan();
        self.fov_y_rad.min(fov_x)
    }

    /// Unit vector from the target to the eye.
    #[must_use]
    pub fn back(&self) -> Vec3 {
        let (se, ce) = self.elevation_rad.sin_cos();
        let (sa, ca) = self.azimuth_rad.sin_cos();
        Vec3::new(ce * sa, se, ce * ca)
    }

    /// The eye position.
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        self.target + self.back() * self.distance
    }

    /// World (local frame) to view.
    #[must_use]
    pub fn view_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye(), self.target, Vec3::Y)
    }

    /// View to clip space for a view of width / height `aspect`.
    #[must_use]
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        let near = self.distance * 1e-3;
        let far = self.distance + 4.0 * self.scene_radius;
        glam::camera::rh::proj::directx::perspective(self.fov_y_rad, aspect.max(1e-3), near, far)
    }

    /// World to clip space.
    #[must_use]
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        self.clip_from_view(aspect) * self.view_from_world()
    }

    /// Turns the camera about its target (radians).
    pub fn orbit(&mut self, d_azimuth: f32, d_elevation: f32) {
        let limit = 89f32.to_radians();
        self.azimuth_rad = (self.azimuth_rad + d_azimuth).rem_euclid(std::f32::consts::TAU);
        self.elevation_rad = (self.elevation_rad + d_elevation).clamp(-limit, limit);
    }

    /// Moves the eye towards the target by `factor` (< 1 zooms in).
    pub fn zoom(&mut self, factor: f32) {
        let min = self.scene_radius * 1e-4;
        self.distance = (self.distance * factor).clamp(min.max(1e-4), self.scene_radius * 100.0);
    }

    /// Moves target and eye in the view plane by `pixels` of a view
    /// `height_px` tall (right and down positive, as the mouse moves: the
    /// scene follows the pointer).
    pub fn pan(&mut self, pixels: Vec2, height_px: f32) {
        let metres_per_px = 2.0 * self.distance * (self.fov_y_rad * 0.5).tan() / height_px.max(1.0);
        let back = self.back();
        let right = Vec3::Y.cross(back).try_normalize().unwrap_or(Vec3::X);
        let up = back.cross(right);
        self.target += (-right * pixels.x + up * pixels.y) * metres_per_px;
    }

    /// Moves target and eye by `offset` metres in the camera's horizontal
    /// frame: x right, y up (world), z forward along the view.
    pub fn fly(&mut self, offset: Vec3) {
        let back = self.back();
        let forward = Vec3::new(-back.x, 0.0, -back.z)
            .try_normalize()
            .unwrap_or(Vec3::NEG_Z);
        let right = forward.cross(Vec3::Y);
        self.target += right * offset.x + Vec3::Y * offset.y + forward * offset.z;
    }

    /// The ray through pixel `pixel` of a `size` view: origin (on the near
    /// plane) and unit direction. `None` for a degenerate view.
    ///
    /// Built from the eye's frame (the one [`Self::view_from_world`] looks
    /// along) and the field of view rather than by inverting
    /// [`Self::clip_from_world`]: the inverse of the `f32` perspective with
    /// its near plane at `distance / 1000` turns directions by about 1e-4
    /// rad, millimetres on the ground of a 30 m scene.
    #[must_use]
    pub fn ray(&self, pixel: Vec2, size: Vec2) -> Option<(Vec3, Vec3)> {
        if size.x < 1.0 || size.y < 1.0 {
            return None;
        }
        let ndc = Vec2::new(pixel.x / size.x * 2.0 - 1.0, 1.0 - pixel.y / size.y * 2.0);
        let forward = -self.back();
        let right = forward.cross(Vec3::Y).try_normalize()?;
        let up = right.cross(forward);
        let tan_half_y = (self.fov_y_rad * 0.5).tan();
        let tan_half_x = tan_half_y * (size.x / size.y);
        let through = forward + right * (ndc.x * tan_half_x) + up * (ndc.y * tan_half_y);
        let dir = through.try_normalize()?;
        let near = self.eye() + through * (self.distance * 1e-3);
        Some((near, dir))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Aabb {
        Aabb::from_corners(Vec3::splat(-1.0), Vec3::splat(1.0))
    }

    #[test]
    fn framing_keeps_every_corner_in_view() {
        for aspect in [0.5_f32, 1.0, 16.0 / 9.0, 3.0] {
            let camera = OrbitCamera::screenshot(&unit_box(), aspect);
            let clip = camera.clip_from_world(aspect);
            for i in 0..8 {
                let c = Vec3::new(
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                );
                let p = clip.project_point3(c);
                assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "{aspect} {c} {p}");
                assert!((0.0..=1.0).contains(&p.z));
            }
        }
    }

    #[test]
    fn the_eye_looks_from_azimuth_and_elevation() {
        let camera = OrbitCamera::screenshot(&unit_box(), 1.0);
        let e = camera.eye();
        assert!(e.x > 0.0 && e.z > 0.0 && (e.x - e.z).abs() < 1e-4);
        let elevation = (e.y / e.length()).asin().to_degrees();
        assert!((elevation - 30.0).abs() < 1e-3);
    }

    #[test]
    fn the_centre_ray_points_at_the_target() {
        let camera = OrbitCamera::screenshot(&unit_box(), 2.0);
        let (o, d) = camera
            .ray(Vec2::new(100.0, 50.0), Vec2::new(200.0, 100.0))
            .unwrap();
        let to_target = (camera.target - o).normalize();
        assert!(d.dot(to_target) > 0.9999);
    }

    #[test]
    fn rays_project_back_onto_their_pixels() {
        let size = Vec2::new(741.0, 710.0);
        let mut camera = OrbitCamera::screenshot(&unit_box(), size.x / size.y);
        camera.orbit(0.3, -0.2);
        let clip = camera.clip_from_world(size.x / size.y);
        for pixel in [Vec2::ZERO, Vec2::new(200.7, 402.2), size] {
            let (o, d) = camera.ray(pixel, size).unwrap();
            assert!((d.length() - 1.0).abs() < 1e-6);
            assert!(clip.project_point3(o).z.abs() < 1e-3, "on the near plane");
            for t in [1.0, 3.0, 5.0] {
                let ndc = clip.project_point3(o + d * t);
                let back = Vec2::new((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
                assert!(back.distance(pixel) < 1e-2, "{pixel} {t}: {back}");
            }
        }
    }

    #[test]
    fn pan_moves_the_target_in_the_view_plane() {
        let mut camera = OrbitCamera::screenshot(&unit_box(), 1.0);
        let before = camera.target;
        camera.pan(Vec2::new(10.0, 0.0), 100.0);
        let moved = camera.target - before;
        assert!(moved.length() > 0.0 && moved.dot(camera.back()).abs() < 1e-5);
    }
}
