//! The 3D view inside egui: the shared [`Renderer`] draws into an
//! off-screen [`Target`] registered with egui-wgpu as a native texture,
//! and the UI shows that texture. Mouse and keyboard move the camera.

use std::sync::Arc;

use egui_wgpu::wgpu;
use glam::{Vec2, Vec3};

use crate::camera::OrbitCamera;
use crate::draw_data::{BoxInstance, ColorVertex, WideLine};
use crate::render::{Layers, Renderer, Target, View};

/// GPU objects of the 3D view (kept apart from the app's state).
pub struct Viewport3d {
    device: wgpu::Device,
    queue: wgpu::Queue,
    egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
    renderer: Renderer,
    target: Option<Target>,
    texture: Option<egui::TextureId>,
    /// What the texture shows now, to skip redrawing an unchanged frame.
    drawn: Option<(View, Layers, [u32; 2], u64)>,
    /// Bumped whenever an uploaded array changes.
    version: u64,
    /// Time of the last 3D frame (record + submit), milliseconds.
    pub last_frame_ms: f64,
}

impl Viewport3d {
    /// The 3D view on egui-wgpu's device.
    #[must_use]
    pub fn new(state: &egui_wgpu::RenderState) -> Self {
        Self {
            device: state.device.clone(),
            queue: state.queue.clone(),
            egui_renderer: Arc::clone(&state.renderer),
            renderer: Renderer::new(&state.device),
            target: None,
            texture: None,
            drawn: None,
            version: 0,
            last_frame_ms: 0.0,
        }
    }

    /// Replaces mesh and grid.
    pub fn set_scene(&mut self, mesh: &[ColorVertex], grid: &[ColorVertex]) {
        self.renderer.set_mesh(&self.device, mesh);
        self.renderer.set_grid(&self.device, grid);
        self.version += 1;
    }

    /// Replaces the boxes.
    pub fn set_boxes(&mut self, boxes: &[BoxInstance]) {
        self.renderer.set_boxes(&self.device, boxes);
        self.version += 1;
    }

    /// Replaces the contacts.
    pub fn set_contacts(&mut self, lines: &[WideLine]) {
        self.renderer.set_contacts(&self.device, lines);
        self.version += 1;
    }

    /// Replaces the navigation mesh's lines.
    pub fn set_navmesh(&mut self, lines: &[WideLine]) {
        self.renderer.set_navmesh(&self.device, lines);
        self.version += 1;
    }

    /// Replaces the sample points.
    pub fn set_samples(&mut self, points: &[WideLine]) {
        self.renderer.set_samples(&self.device, points);
        self.version += 1;
    }

    /// Replaces paths and markers.
    pub fn set_paths(&mut self, lines: &[WideLine]) {
        self.renderer.set_paths(&self.device, lines);
        self.version += 1;
    }

    /// Draws the view into `rect` of `ui` (redrawing the texture only when
    /// camera, layers, size or data changed).
    pub fn paint(
        &mut self,
        ui: &egui::Ui,
        rect: egui::Rect,
        camera: &OrbitCamera,
        layers: &Layers,
    ) {
        let ppp = ui.ctx().pixels_per_point();
        let size = [
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        ];
        let resized = self
            .target
            .as_ref()
            .is_none_or(|t| [t.width(), t.height()] != size);
        if resized {
            let target = Target::new(&self.device, size[0], size[1]);
            let mut egui_renderer = self.egui_renderer.write();
            match self.texture {
                Some(id) => egui_renderer.update_egui_texture_from_wgpu_texture(
                    &self.device,
                    target.color_view(),
                    wgpu::FilterMode::Linear,
                    id,
                ),
                None => {
                    self.texture = Some(egui_renderer.register_native_texture(
                        &self.device,
                        target.color_view(),
                        wgpu::FilterMode::Linear,
                    ));
                }
            }
            self.target = Some(target);
            self.drawn = None;
        }
        let aspect = size[0] as f32 / size[1] as f32;
        let view = View {
            clip_from_world: camera.clip_from_world(aspect),
            eye: camera.eye(),
        };
        let state = (view, *layers, size, self.version);
        if let Some(target) = &self.target
            && self.drawn != Some(state)
        {
            let clock = std::time::Instant::now();
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("viewer-3d"),
                });
            self.renderer
                .draw(&self.queue, &mut encoder, target, &view, layers);
            self.queue.submit(std::iter::once(encoder.finish()));
            self.last_frame_ms = clock.elapsed().as_secs_f64() * 1e3;
            self.drawn = Some(state);
        }
        if let Some(id) = self.texture {
            ui.painter().image(
                id,
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                egui::Color32::WHITE,
            );
        }
    }
}

/// Camera moves from the pointer and keys over the view; `true` when the
/// camera changed. Left drag orbits; right or middle drag (or
/// shift + left) pans; the wheel zooms; W/A/S/D move in the ground plane,
/// Q/E down and up; arrows orbit (keys only while no text field has the
/// keyboard).
pub fn camera_input(ui: &egui::Ui, response: &egui::Response, camera: &mut OrbitCamera) -> bool {
    let before = *camera;
    let shift = ui.input(|i| i.modifiers.shift);
    let delta = response.drag_delta();
    if response.dragged_by(egui::PointerButton::Primary) && !shift {
        camera.orbit(-delta.x * 0.008, delta.y * 0.008);
    } else if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
        || (response.dragged_by(egui::PointerButton::Primary) && shift)
    {
        camera.pan(Vec2::new(delta.x, delta.y), response.rect.height());
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            camera.zoom((-scroll * 0.002).exp());
        }
        if ui.ctx().egui_wants_keyboard_input() {
            return *camera != before;
        }
        let dt = ui.input(|i| i.stable_dt).min(0.1);
        let speed = camera.distance * 0.8 * dt;
        let keys = [
            (egui::Key::W, Vec3::Z),
            (egui::Key::S, Vec3::NEG_Z),
            (egui::Key::D, Vec3::X),
            (egui::Key::A, Vec3::NEG_X),
            (egui::Key::E, Vec3::Y),
            (egui::Key::Q, Vec3::NEG_Y),
        ];
        let mut fly = Vec3::ZERO;
        let mut turn = Vec2::ZERO;
        ui.input(|i| {
            for (key, dir) in keys {
                if i.key_down(key) {
                    fly += dir;
                }
            }
            for (key, d) in [
                (egui::Key::ArrowLeft, Vec2::X),
                (egui::Key::ArrowRight, Vec2::NEG_X),
                (egui::Key::ArrowUp, Vec2::NEG_Y),
                (egui::Key::ArrowDown, Vec2::Y),
            ] {
                if i.key_down(key) {
                    turn += d;
                }
            }
        });
        if fly != Vec3::ZERO {
            camera.fly(fly * speed);
        }
        if turn != Vec2::ZERO {
            camera.orbit(turn.x * 1.5 * dt, turn.y * 1.5 * dt);
        }
    }
    *camera != before
}
