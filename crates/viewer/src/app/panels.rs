//! The panels around the 3D view: the menu bar, the status bar with
//! progress and cancel, and the left panel (scene, character, start and
//! goal, then [`super::forbidden_panel`]); the right one is
//! [`super::right_panel`]. Panels read the app, edit only the UI's buffers
//! ([`super::UiState`]: text fields, the pick target) and push
//! [`Command`]s for everything else.

use planner::Role;

use super::settings::{CharacterEdit, EditRole};
use super::worker::SceneSource;
use super::{Command, PickTarget, ViewerApp};

/// File menu and open field.
pub fn top_bar(app: &mut ViewerApp, ui: &mut egui::Ui) {
    egui::Panel::top("menu").show(ui, |ui| {
        ui.horizontal(|ui| {
            let label = ui.label("Scene file:");
            let field = ui
                .add(
                    egui::TextEdit::singleline(&mut app.ui.open_path)
                        .hint_text(".glb, .gltf or .obj (or drop a file on the window)")
                        .desired_width(360.0),
                )
                .labelled_by(label.id);
            let mut z_up = app.settings.z_up;
            if ui.checkbox(&mut z_up, "Z up").changed() {
                app.push(Command::SetZUp(z_up));
            }
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if (ui.button("Open").clicked() || enter) && !app.ui.open_path.trim().is_empty() {
                app.open_file(std::path::PathBuf::from(app.ui.open_path.trim()));
            }
            if ui
                .add_enabled(!app.dialog_open(), egui::Button::new("Open file..."))
                .on_hover_text("The system's file dialog")
                .clicked()
            {
                app.push(Command::ShowFileDialog);
            }
            if ui
                .button("Browse...")
                .on_hover_text("A file browser inside the window")
                .clicked()
            {
                let folder = app.browse_folder();
                app.ui.browser.show_folder(folder);
            }
            if ui.button("Paper scene").clicked() {
                app.push(Command::Open(SceneSource::Paper));
            }
            if ui.button("Demo scene").clicked() {
                app.push(Command::Open(SceneSource::Demo));
            }
            if let Some(last) = app.settings.last_scene.clone()
                && ui
                    .button("Reopen last")
                    .on_hover_text(last.display().to_string())
                    .clicked()
            {
                app.open_file(last);
            }
            if ui.button("Frame all (F)").clicked() {
                app.push(Command::FrameAll);
            }
        });
    });
}

/// Progress, cancel and the status line.
pub fn status_bar(app: &mut ViewerApp, ui: &mut egui::Ui) {
    egui::Panel::bottom("status").show(ui, |ui| {
        ui.horizontal(|ui| {
            if let Some(busy) = app.busy() {
                ui.add(
                    egui::ProgressBar::new(busy.stage.fraction())
                        .desired_width(180.0)
                        .animate(true)
                        .text(format!(
                            "{} ({:.1} s)",
                            busy.stage.progress(),
                            busy.since.elapsed().as_secs_f32()
                        )),
                );
                if ui.button("Cancel").clicked() {
                    app.push(Command::Cancel);
                }
            }
            ui.label(&app.ui.status);
        });
    });
}

/// Scene, character, endpoints and forbidden objects.
pub fn left_panel(app: &mut ViewerApp, ui: &mut egui::Ui) {
    egui::Panel::left("left")
        .resizable(true)
        .default_size(280.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                scene_section(app, ui);
                ui.separator();
                character_section(app, ui);
                ui.separator();
                endpoints_section(app, ui);
                ui.separator();
                super::forbidden_panel::forbidden_section(app, ui);
            });
        });
}

fn scene_section(app: &ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Scene");
    match &app.session.scene {
        Some(s) => {
            ui.label(&s.name);
            ui.label(format!(
                "{} triangles, {} objects, {} markers",
                s.scene.triangles().len(),
                s.scene.objects().len(),
                s.scene.markers().len()
            ));
        }
        None => {
            ui.label("loading...");
        }
    }
}

fn character_section(app: &mut ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Character");
    let names: Vec<String> = app.session.profiles.names().map(str::to_owned).collect();
    let current = app.settings.character.clone().unwrap_or_default();
    let label = ui.label("profile");
    egui::ComboBox::from_id_salt("character")
        .selected_text(&current)
        .show_ui(ui, |ui| {
            for name in &names {
                if ui.selectable_label(*name == current, name).clicked() && *name != current {
                    app.push(Command::SelectCharacter(name.clone()));
                }
            }
        })
        .response
        .labelled_by(label.id);
    let file = app
        .session
        .profiles_path
        .file_name()
        .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    ui.small(format!("from {file}"))
        .on_hover_text(app.session.profiles_path.display().to_string());
    let Some(c) = app.character() else {
        ui.label("no character profiles");
        return;
    };
    let before = CharacterEdit::of(&c);
    let mut edit = before;
    character_values(ui, &c, &mut edit);
    if edit != before {
        app.push(Command::EditCharacter(Some(edit)));
    }
    let edited = app.settings.edits.contains_key(&c.name);
    ui.horizontal(|ui| {
        if app.session.stale.character && ui.button("Apply (rebuild)").clicked() {
            app.push(Command::Rebuild);
        }
        if edited
            && ui
                .button("Profile values")
                .on_hover_text("Forget the edits made here and use the profile's values")
                .clicked()
        {
            app.push(Command::EditCharacter(None));
        }
    });
    if app.session.stale.character {
        ui.small("the octree and paths shown use the old values");
    } else if edited {
        ui.small("edited here (kept between runs)");
    }
}

/// The editable grid of role, box and walker limits.
fn character_values(ui: &mut egui::Ui, c: &planner::Character, edit: &mut CharacterEdit) {
    egui::Grid::new("character-grid")
        .num_columns(2)
        .show(ui, |ui| {
            let label = ui.label("role");
            egui::ComboBox::from_id_salt("role")
                .selected_text(role_name(edit.role))
                .show_ui(ui, |ui| {
                    for r in [EditRole::Fly, EditRole::Walk, EditRole::Crawl] {
                        ui.selectable_value(&mut edit.role, r, role_name(r));
                    }
                })
                .response
                .labelled_by(label.id);
            ui.end_row();
            let label = ui.label("box (w h l)");
            ui.horizontal(|ui| {
                for (v, what) in edit.size.iter_mut().zip(["width", "height", "length"]) {
                    ui.add(
                        egui::DragValue::new(v)
                            .speed(0.01)
                            .range(0.001..=1.0e5)
                            .max_decimals(3),
                    )
                    .labelled_by(label.id)
                    .on_hover_text(format!("{what}, metres"));
                }
            });
            ui.end_row();
            if let Some(r) = c.radius {
                ui.label("radius");
                ui.label(format!("{r:.2} m (profile)"));
                ui.end_row();
            }
            if edit.role == EditRole::Walk {
                let label = ui.label("max slope");
                ui.add(
                    egui::DragValue::new(&mut edit.max_slope_deg)
                        .speed(0.5)
                        .range(0.0..=89.0)
                        .max_decimals(1)
                        .suffix(" deg"),
                )
                .labelled_by(label.id);
                ui.end_row();
                let label = ui.label("max step");
                ui.add(
                    egui::DragValue::new(&mut edit.max_step)
                        .speed(0.01)
                        .range(0.0..=1.0e5)
                        .max_decimals(3)
                        .suffix(" m"),
                )
                .labelled_by(label.id);
                ui.end_row();
            }
            ui.label("speed");
            ui.label(format!("{:.1} m/s", c.speed));
            ui.end_row();
        });
}

fn role_name(r: EditRole) -> &'static str {
    match r {
        EditRole::Fly => "fly",
        EditRole::Walk => "walk",
        EditRole::Crawl => "crawl",
    }
}

fn endpoints_section(app: &mut ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Start and goal");
    ui.horizontal(|ui| {
        ui.label("next click sets:");
        ui.radio_value(&mut app.ui.pick, PickTarget::Start, "start");
        ui.radio_value(&mut app.ui.pick, PickTarget::Goal, "goal");
    });
    if app.role() == Some(Role::Fly) {
        let mut height = app.settings.fly_height_m;
        ui.horizontal(|ui| {
            let label = ui.label("fly height");
            ui.add(
                egui::DragValue::new(&mut height)
                    .speed(0.1)
                    .suffix(" m")
                    .range(0.0..=10_000.0),
            )
            .labelled_by(label.id);
        })
        .response
        .on_hover_text(
            "Flyers' clicks pick the surface under the pointer and lift it straight up \
             by this height (over empty background: this height above the scene's floor)",
        );
        if height != app.settings.fly_height_m {
            app.push(Command::SetFlyHeight(height));
        }
    } else {
        ui.small("clicks pick a point on the surface");
    }
    let show = |p: Option<glam::DVec3>| {
        p.map_or_else(
            || "-".to_owned(),
            |p| format!("{:.2}, {:.2}, {:.2}", p.x, p.y, p.z),
        )
    };
    ui.label(format!("start: {}", show(app.session.start)));
    ui.label(format!("goal:  {}", show(app.session.goal)));
    if ui.button("Clear").clicked() {
        app.push(Command::SetEndpoints(None, None));
    }
}
