//! Helpers shared by the viewer's GPU tests: the software adapter (skip
//! with a note, or fail under `REQUIRE_GPU_TESTS=1`), the test's own
//! camera maths, and pixel searches.

#![allow(dead_code, reason = "each test binary uses a part")]

use std::io::Write as _;

use glam::DVec3;
use viewer::gpu::{AdapterChoice, Gpu};

/// The software adapter, or `None` (with a note) when there is none and
/// `REQUIRE_GPU_TESTS` is not `1`.
pub fn software_gpu(test: &str) -> Option<Gpu> {
    match Gpu::headless(AdapterChoice::Software) {
        Ok(gpu) => Some(gpu),
        Err(e) => {
            assert!(
                std::env::var("REQUIRE_GPU_TESTS").as_deref() != Ok("1"),
                "{test}: REQUIRE_GPU_TESTS=1 but {e}"
            );
            // Straight to the stderr handle: the test harness captures
            // `eprintln!`, and a skip should be seen.
            let _ = writeln!(std::io::stderr(), "note: {test} skipped: {e}");
            None
        }
    }
}

/// DESIGN section 6's screenshot camera, written out independently of the
/// viewer's code: the bounds' centre looked at from azimuth 45 degrees
/// (from +Z towards +X) and elevation 30 degrees, at the distance where the
/// bounding sphere fills the narrower field of view (vertical 45 degrees).
pub struct TestCamera {
    eye: DVec3,
    right: DVec3,
    up: DVec3,
    forward: DVec3,
    tan_half_y: f64,
    aspect: f64,
    width: f64,
    height: f64,
}

impl TestCamera {
    /// The camera for `min`..`max` (local frame) in a `width` x `height` image.
    pub fn new(min: DVec3, max: DVec3, width: u32, height: u32) -> Self {
        let (width, height) = (f64::from(width), f64::from(height));
        let aspect = width / height;
        let centre = (min + max) * 0.5;
        let radius = (max - min).length() * 0.5;
        let fov_y = 45f64.to_radians();
        let fov_x = 2.0 * (aspect * (fov_y / 2.0).tan()).atan();
        let distance = radius / (fov_y.min(fov_x) / 2.0).sin();
        let (az, el) = (45f64.to_radians(), 30f64.to_radians());
        let back = DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
        let eye = centre + back * distance;
        let forward = -back;
        let right = forward.cross(DVec3::Y).normalize();
        let up = right.cross(forward);
        Self {
            eye,
            right,
            up,
            forward,
            tan_half_y: (fov_y / 2.0).tan(),
            aspect,
            width,
            height,
        }
    }

    /// Pixel coordinates (x right, y down, pixel centres at +0.5) of `p`,
    /// The eye.
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// `None` behind the eye.
    pub fn project(&self, p: DVec3) -> Option<(f64, f64)> {
        let v = p - self.eye;
        let depth = v.dot(self.forward);
        if depth <= 1e-9 {
            return None;
        }
        let ndc_x = v.dot(self.right) / (depth * self.tan_half_y * self.aspect);
        let ndc_y = v.dot(self.up) / (depth * self.tan_half_y);
        Some((
            (ndc_x + 1.0) * 0.5 * self.width,
            (1.0 - ndc_y) * 0.5 * self.height,
        ))
    }
}

/// Whether pixel (x, y) of `image` has `color` (each channel within 8).
pub fn has_color(image: &image::RgbaImage, x: i64, y: i64, color: [u8; 4]) -> bool {
    if x < 0 || y < 0 || x >= i64::from(image.width()) || y >= i64::from(image.height()) {
        return false;
    }
    let p = image.get_pixel(x as u32, y as u32).0;
    (0..3).all(|i| p[i].abs_diff(color[i]) <= 8)
}

/// Whether `color` is within `radius` pixels of (x, y).
pub fn color_near(image: &image::RgbaImage, x: f64, y: f64, radius: i64, color: [u8; 4]) -> bool {
    let (cx, cy) = (x.floor() as i64, y.floor() as i64);
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            if dx * dx + dy * dy <= radius * radius && has_color(image, cx + dx, cy + dy, color) {
                return true;
            }
        }
    }
    false
}

/// Pixels of `image` with `color` (each channel within 40).
pub fn count_color(image: &image::RgbaImage, color: [u8; 4]) -> usize {
    image
        .pixels()
        .filter(|p| (0..3).all(|i| p.0[i].abs_diff(color[i]) <= 40))
        .count()
}

/// Points every `step_px` pixels along the projected segment a-b, inside
/// the image (a 2-pixel margin).
pub fn samples(camera: &TestCamera, a: DVec3, b: DVec3, step_px: f64) -> Vec<(f64, f64)> {
    let (Some(pa), Some(pb)) = (camera.project(a), camera.project(b)) else {
        return Vec::new();
    };
    let len = ((pb.0 - pa.0).powi(2) + (pb.1 - pa.1).powi(2)).sqrt();
    let n = (len / step_px).ceil().max(1.0) as usize;
    (0..=n)
        .filter_map(|i| {
            let t = i as f64 / n as f64;
            camera.project(a.lerp(b, t))
        })
        .filter(|&(x, y)| x >= 2.0 && y >= 2.0 && x < camera.width - 2.0 && y < camera.height - 2.0)
        .collect()
}

/// Pixels within `radius` of the projected segments (sampled every pixel).
pub struct Mask {
    width: i64,
    height: i64,
    near: Vec<bool>,
}

impl Mask {
    /// The pixels near `segments` in the camera's image.
    pub fn around(camera: &TestCamera, segments: &[(DVec3, DVec3)], radius: i64) -> Self {
        let (width, height) = (camera.width as i64, camera.height as i64);
        let mut near = vec![false; (width * height) as usize];
        for &(a, b) in segments {
            let (Some(pa), Some(pb)) = (camera.project(a), camera.project(b)) else {
                continue;
            };
            let len = ((pb.0 - pa.0).powi(2) + (pb.1 - pa.1).powi(2)).sqrt();
            let n = len.ceil().max(1.0) as usize;
            for i in 0..=n {
                let Some((x, y)) = camera.project(a.lerp(b, i as f64 / n as f64)) else {
                    continue;
                };
                let (cx, cy) = (x.floor() as i64, y.floor() as i64);
                for dy in -radius..=radius {
                    for dx in -radius..=radius {
                        let (px, py) = (cx + dx, cy + dy);
                        if dx * dx + dy * dy <= radius * radius
                            && (0..width).contains(&px)
                            && (0..height).contains(&py)
                        {
                            near[(py * width + px) as usize] = true;
                        }
                    }
                }
            }
        }
        Self {
            width,
            height,
            near,
        }
    }

    /// Fraction of the pixels of `color` (each channel within 8) that lie
    /// in the mask, and how many such pixels there are.
    pub fn share_of(&self, image: &image::RgbaImage, color: [u8; 4]) -> (f64, usize) {
        let (mut inside, mut all) = (0usize, 0usize);
        for y in 0..self.height {
            for x in 0..self.width {
                if has_color(image, x, y, color) {
                    all += 1;
                    inside += usize::from(self.near[(y * self.width + x) as usize]);
                }
            }
        }
        (inside as f64 / all.max(1) as f64, all)
    }
}
