//! The character's collision body on the surface: a walker's upright box
//! lifted by its step height, a crawler's marker segments along the face
//! normal.

use glam::Vec3;

use crate::character::{Character, Role};

/// The character's body as moves are tested.
#[derive(Clone, Copy, Debug)]
pub(super) struct Body {
    pub(super) crawl: bool,
    /// Walkers: half the footprint (x and z).
    pub(super) foot: f32,
    /// Walkers: the swept box's centre above the foot point and its half
    /// extents.
    pub(super) lift_centre: f32,
    pub(super) half: Vec3,
    /// Crawlers: marker heights along the normal.
    pub(super) heights: [f32; 3],
    pub(super) cos_slope: f32,
    pub(super) max_step: f32,
    /// Walkers: Recast's filters ([`Character::recast_filters`]).
    pub(super) recast_filters: bool,
    /// Walkers: horizontal reach of a step link; crawlers: the largest gap
    /// bridged.
    pub(super) reach: f32,
}

impl Body {
    pub(super) fn new(character: &Character, eps: f32) -> Self {
        let s = character.size;
        let crawl = character.role == Role::Crawl;
        let foot = character.radius.unwrap_or(0.5 * s.x.max(s.z));
        let cos_slope = character.max_slope_rad.cos();
        let tan = character.max_slope_rad.tan().min(1e3);
        // The box must clear the face it stands on at the footprint's far
        // corner, and a step.
        let lift = character
            .max_step
            .max(tan * foot * std::f32::consts::SQRT_2)
            + 4.0 * eps;
        let top = s.y.max(lift + 8.0 * eps);
        let crawl_lift = 8.0 * eps;
        Self {
            crawl,
            foot,
            lift_centre: 0.5 * (lift + top),
            half: Vec3::new(foot, 0.5 * (top - lift), foot),
            heights: [
                crawl_lift,
                0.5 * s.y.max(2.0 * crawl_lift),
                s.y.max(2.0 * crawl_lift),
            ],
            cos_slope,
            max_step: character.max_step,
            recast_filters: !crawl && character.recast_filters,
            reach: if crawl {
                (0.05 * s.y).max(4.0 * eps)
            } else {
                foot
            },
        }
    }
}

/// Whether face normal `n` is walkable for slope cosine `cos_slope`.
pub(super) fn walkable(n: Vec3, cos_slope: f32) -> bool {
    n.y >= cos_slope - 1e-6
}
