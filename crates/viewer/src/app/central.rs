//! The central panel: the 3D view, its camera input, and clicks that pick
//! start and goal.

use planner::Role;

use super::{Command, PickTarget, Picked, ViewerApp, viewport};

impl ViewerApp {
    /// Lays out and paints the 3D view; moves the camera and turns clicks
    /// into [`Command::Pick`].
    pub(super) fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        let (rect, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        self.ui.aspect = rect.width() / rect.height().max(1.0);
        self.ui.view_rect = Some(rect);
        if viewport::camera_input(ui, &response, &mut self.ui.camera) {
            self.ui.camera_moved_at = Some(ui.input(|i| i.time));
        }
        if let Some(wait) = self.refresh_box_lod(ui.input(|i| i.time)) {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_secs_f64(wait));
        }
        if response.double_clicked()
            || (response.hovered()
                && !ui.ctx().egui_wants_keyboard_input()
                && ui.input(|i| i.key_pressed(egui::Key::F)))
        {
            self.push(Command::FrameAll);
        }
        if response.clicked()
            && let Some(pos) = response.interact_pointer_pos()
        {
            self.click(self.pick_at(pos - rect.min, rect.size()));
        }
        match &mut self.handles.viewport {
            Some(v) => v.paint(ui, rect, &self.ui.camera, &self.settings.layers),
            None => {
                ui.painter().text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    "the 3D view needs the wgpu renderer",
                    egui::FontId::proportional(16.0),
                    ui.visuals().text_color(),
                );
            }
        }
    }

    /// A click that picked `picked`: the pick, and what the status line
    /// says about it.
    fn click(&mut self, picked: Option<Picked>) {
        match picked {
            Some(picked) => {
                if picked.on_fly_plane {
                    let which = match self.ui.pick {
                        PickTarget::Start => "start",
                        PickTarget::Goal => "goal",
                    };
                    self.ui.status = format!(
                        "no surface under the pointer: {which} set {:.1} m above the scene's floor",
                        self.settings.fly_height_m
                    );
                }
                self.push(Command::Pick(picked.point));
            }
            None if self.session.scene.is_some() => {
                self.ui.status = if self.role() == Some(Role::Fly) {
                    "no point at the fly height under the pointer".to_owned()
                } else {
                    "no surface under the pointer".to_owned()
                };
            }
            None => {}
        }
    }

    /// What a click at `pixel` of a `size` view picks: the surface for
    /// walkers and crawlers; for flyers the surface lifted straight up by
    /// the fly height, else the plane at the fly height above the scene's
    /// floor ([`crate::pick::pick_flyer`]).
    #[must_use]
    pub fn pick_at(&self, pixel: egui::Vec2, size: egui::Vec2) -> Option<Picked> {
        let s = &self.session.scene.as_ref()?.scene;
        let (origin, dir) = self.ui.camera.ray(
            glam::Vec2::new(pixel.x, pixel.y),
            glam::Vec2::new(size.x, size.y),
        )?;
        let (local, on_fly_plane) = if self.role() == Some(Role::Fly) {
            match crate::pick::pick_flyer(s, origin, dir, self.settings.fly_height_m)? {
                crate::pick::FlyerPick::Lifted(p) => (p, false),
                crate::pick::FlyerPick::Plane(p) => (p, true),
            }
        } else {
            (crate::pick::pick_surface(s, origin, dir)?.0, false)
        };
        Some(Picked {
            point: crate::pick::to_scene(s, local),
            on_fly_plane,
        })
    }
}
