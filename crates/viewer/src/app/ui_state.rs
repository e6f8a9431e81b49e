//! The UI's transient buffers: what widgets edit in place from frame to
//! frame (text fields, the camera, the pick target) and the status line.
//! Nothing here is persisted or sent to the worker.

use crate::camera::OrbitCamera;

use super::PickTarget;
use super::browser::Browser;

/// Text fields, the camera and other state that lives only in the UI.
pub struct UiState {
    /// The status line.
    pub status: String,
    /// What the next click sets.
    pub pick: PickTarget,
    /// The camera.
    pub camera: OrbitCamera,
    /// Forbidden-list search text.
    pub object_filter: String,
    /// Pattern being typed.
    pub new_pattern: String,
    /// Path typed into the open field.
    pub open_path: String,
    /// Path typed into the forbidden-file field.
    pub forbidden_path: String,
    /// The scene file browser.
    pub browser: Browser,
    /// Width / height of the 3D view.
    pub aspect: f32,
    /// Where the 3D view was laid out last.
    pub view_rect: Option<egui::Rect>,
    /// When the camera last moved (egui's clock, seconds; `-inf` when it
    /// was set without a frame's clock), until the octree boxes were
    /// selected again for it.
    pub camera_moved_at: Option<f64>,
}

impl UiState {
    /// Empty fields, `open_path` in the open field and `status` shown.
    #[must_use]
    pub fn new(open_path: String, status: String) -> Self {
        let aspect = 1.6;
        Self {
            status,
            pick: PickTarget::Start,
            camera: OrbitCamera::screenshot(&octree_core::Aabb::EMPTY, aspect),
            object_filter: String::new(),
            new_pattern: String::new(),
            open_path,
            forbidden_path: String::new(),
            browser: Browser::default(),
            aspect,
            view_rect: None,
            camera_moved_at: None,
        }
    }
}
