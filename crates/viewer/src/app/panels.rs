//! The panels around the 3D view: the menu bar, the status bar with
//! progress and cancel, the left panel (scene, character, forbidden
//! objects) and the right panel (layers, octree filter, statistics, build
//! and search settings). They read the app and push [`Command`]s; only
//! settings that need no work (layer switches, the fly height) are written
//! directly.

use planner::character::Role;
use planner::forbidden::ForbiddenSet;

use super::settings::{CharacterEdit, EditAdjacency, EditRole};
use super::worker::SceneSource;
use super::{Command, PickTarget, ViewerApp};

/// File menu and open field.
pub fn top_bar(app: &mut ViewerApp, ui: &mut egui::Ui) {
    egui::Panel::top("menu").show(ui, |ui| {
        ui.horizontal(|ui| {
            let label = ui.label("Scene file:");
            let field = ui
                .add(
                    egui::TextEdit::singleline(&mut app.open_path)
                        .hint_text(".glb, .gltf or .obj (or drop a file on the window)")
                        .desired_width(360.0),
                )
                .labelled_by(label.id);
            ui.checkbox(&mut app.settings.z_up, "Z up");
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if (ui.button("Open").clicked() || enter) && !app.open_path.trim().is_empty() {
                app.open_file(std::path::PathBuf::from(app.open_path.trim()));
            }
            if ui
                .add_enabled(!app.dialog_open(), egui::Button::new("Open file..."))
                .on_hover_text("The system's file dialog")
                .clicked()
            {
                app.open_dialog(ui.ctx());
            }
            if ui
                .button("Browse...")
                .on_hover_text("A file browser inside the window")
                .clicked()
            {
                let folder = app.browse_folder();
                app.browser.show_folder(folder);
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
            if let Some(busy) = &app.busy {
                ui.add(
                    egui::ProgressBar::new(busy.fraction)
                        .desired_width(180.0)
                        .animate(true)
                        .text(format!(
                            "{} ({:.1} s)",
                            busy.stage,
                            busy.since.elapsed().as_secs_f32()
                        )),
                );
                if ui.button("Cancel").clicked() {
                    app.push(Command::Cancel);
                }
            }
            ui.label(&app.status);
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
                forbidden_section(app, ui);
            });
        });
}

fn scene_section(app: &ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Scene");
    match &app.scene {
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
    let names: Vec<String> = app.profiles.names().map(str::to_owned).collect();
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
        .profiles_path
        .file_name()
        .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    ui.small(format!("from {file}"))
        .on_hover_text(app.profiles_path.display().to_string());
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
        if app.stale.character && ui.button("Apply (rebuild)").clicked() {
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
    if app.stale.character {
        ui.small("the octree and paths shown use the old values");
    } else if edited {
        ui.small("edited here (kept between runs)");
    }
}

/// The editable grid of role, box and walker limits.
fn character_values(
    ui: &mut egui::Ui,
    c: &planner::character::Character,
    edit: &mut CharacterEdit,
) {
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
        ui.radio_value(&mut app.pick, PickTarget::Start, "start");
        ui.radio_value(&mut app.pick, PickTarget::Goal, "goal");
    });
    if app.role() == Some(Role::Fly) {
        ui.horizontal(|ui| {
            let label = ui.label("fly height");
            ui.add(
                egui::DragValue::new(&mut app.settings.fly_height_m)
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
    } else {
        ui.small("clicks pick a point on the surface");
    }
    let show = |p: Option<glam::DVec3>| {
        p.map_or_else(
            || "-".to_owned(),
            |p| format!("{:.2}, {:.2}, {:.2}", p.x, p.y, p.z),
        )
    };
    ui.label(format!("start: {}", show(app.start)));
    ui.label(format!("goal:  {}", show(app.goal)));
    if ui.button("Clear").clicked() {
        app.push(Command::SetEndpoints(None, None));
    }
}

fn forbidden_section(app: &mut ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Forbidden objects");
    let (Some(character), Some(scene)) = (app.character(), app.scene.as_ref()) else {
        return;
    };
    let scene = std::sync::Arc::clone(&scene.scene);
    let mut patterns = character.forbidden.clone();
    let set = ForbiddenSet::resolve(&scene, &patterns);
    let mut changed = false;
    ui.horizontal(|ui| {
        let label = ui.label("pattern");
        ui.add(
            egui::TextEdit::singleline(&mut app.new_pattern)
                .hint_text("name or glob: river*, tree-??")
                .desired_width(150.0),
        )
        .labelled_by(label.id);
        if ui.button("Add").clicked() && !app.new_pattern.trim().is_empty() {
            let p = app.new_pattern.trim().to_owned();
            if !patterns.contains(&p) {
                patterns.push(p);
                changed = true;
            }
            app.new_pattern.clear();
        }
    });
    let mut remove = None;
    for (i, p) in patterns.iter().enumerate() {
        ui.horizontal(|ui| {
            ui.monospace(p);
            if ui.small_button("x").on_hover_text("remove").clicked() {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = remove {
        patterns.remove(i);
        changed = true;
    }
    for w in &set.warnings {
        ui.colored_label(ui.visuals().warn_fg_color, w);
    }
    ui.horizontal(|ui| {
        let label = ui.label("search");
        ui.text_edit_singleline(&mut app.object_filter)
            .labelled_by(label.id);
    });
    let filter = app.object_filter.trim();
    let shown: Vec<usize> = scene
        .objects()
        .iter()
        .enumerate()
        .filter(|(_, o)| {
            filter.is_empty()
                || if filter.contains(['*', '?']) {
                    planner::forbidden::glob_match(filter, &o.name)
                } else {
                    o.name.to_lowercase().contains(&filter.to_lowercase())
                }
        })
        .map(|(i, _)| i)
        .collect();
    ui.small(format!(
        "{} of {} objects, {} forbidden",
        shown.len(),
        scene.objects().len(),
        set.objects.iter().filter(|&&f| f).count()
    ));
    // Above the list, where it stays in view: the paths on screen were
    // planned with the old list until this is pressed.
    if app.stale.forbidden {
        ui.horizontal(|ui| {
            if ui.button("Apply (rebuild)").clicked() {
                app.push(Command::Rebuild);
            }
            ui.small("the paths shown use the old list");
        });
    }
    let row = ui.text_style_height(&egui::TextStyle::Body) + 4.0;
    egui::ScrollArea::vertical()
        .id_salt("objects")
        .max_height(240.0)
        .show_rows(ui, row, shown.len(), |ui, range| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Truncate);
            for &i in &shown[range] {
                let name = &scene.objects()[i].name;
                let mut on = set.contains(i);
                if ui.checkbox(&mut on, name).changed() {
                    if on {
                        patterns.push(name.clone());
                    } else {
                        patterns.retain(|p| p != name);
                    }
                    changed = true;
                }
            }
        });
    changed |= forbidden_file_row(app, ui, &character.name, &mut patterns);
    if changed {
        app.push(Command::SetForbidden(patterns));
    }
}

/// Loading and saving the paper's text file; `true` when `patterns` were
/// replaced.
fn forbidden_file_row(
    app: &mut ViewerApp,
    ui: &mut egui::Ui,
    character: &str,
    patterns: &mut Vec<String>,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let label = ui.label("file");
        ui.add(
            egui::TextEdit::singleline(&mut app.forbidden_path)
                .hint_text("forbidden/NAME.txt")
                .desired_width(120.0),
        )
        .labelled_by(label.id);
        let path = std::path::PathBuf::from(app.forbidden_path.trim());
        if ui.button("Load").clicked() && !app.forbidden_path.trim().is_empty() {
            match std::fs::read(&path)
                .map_err(|e| format!("{}: cannot read: {e}", path.display()))
                .and_then(|bytes| {
                    planner::forbidden::parse_forbidden(&bytes, &path).map_err(|e| e.to_string())
                }) {
                Ok(names) => {
                    *patterns = names;
                    changed = true;
                    app.status =
                        format!("read {} patterns from {}", patterns.len(), path.display());
                }
                Err(e) => app.status = e,
            }
        }
        if ui.button("Save").clicked() && !app.forbidden_path.trim().is_empty() {
            app.status = match std::fs::write(&path, forbidden_text(character, patterns)) {
                Ok(()) => format!("wrote {}", path.display()),
                Err(e) => format!("{}: cannot write: {e}", path.display()),
            };
        }
    });
    changed
}

/// The paper's forbidden-objects text format: one name a line, `#`
/// comments.
#[must_use]
pub fn forbidden_text(character: &str, patterns: &[String]) -> String {
    let mut text = format!("# Objects {character} may not pass (one name or glob a line).\n");
    for p in patterns {
        text.push_str(p);
        text.push('\n');
    }
    text
}

/// Layers, octree filter, build settings and statistics.
pub fn right_panel(app: &mut ViewerApp, ui: &mut egui::Ui) {
    egui::Panel::right("right")
        .resizable(true)
        .default_size(250.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                layers_section(app, ui);
                ui.separator();
                stats_section(app, ui);
                ui.separator();
                build_section(app, ui);
            });
        });
}

fn layers_section(app: &mut ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Layers");
    let layers = &mut app.settings.layers;
    let mut changed = false;
    changed |= ui.checkbox(&mut layers.mesh, "scene").changed();
    changed |= ui.checkbox(&mut layers.grid, "ground grid").changed();
    changed |= ui.checkbox(&mut layers.boxes, "octree leaves").changed();
    changed |= ui.checkbox(&mut layers.contacts, "contacts").changed();
    changed |= ui
        .checkbox(&mut layers.samples, "sample points")
        .on_hover_text("The paper's surface samples, spaced for the character's box")
        .changed();
    changed |= ui.checkbox(&mut layers.paths, "paths").changed();
    if changed {
        app.push(Command::LayersChanged);
    }
    ui.separator();
    ui.heading("Octree leaves");
    let filter = &mut app.settings.boxes;
    let before = *filter;
    ui.horizontal(|ui| {
        ui.checkbox(&mut filter.gray, "gray");
        ui.checkbox(&mut filter.empty, "empty");
    });
    ui.horizontal(|ui| {
        let label = ui.label("levels");
        ui.add(egui::DragValue::new(&mut filter.min_level).range(0..=octree_core::MAX_LEVEL))
            .labelled_by(label.id);
        let label = ui.label("to");
        ui.add(egui::DragValue::new(&mut filter.max_level).range(0..=octree_core::MAX_LEVEL))
            .labelled_by(label.id);
    });
    ui.horizontal(|ui| {
        let label = ui.label("at most");
        ui.add(
            egui::DragValue::new(&mut filter.cap)
                .range(1..=1_000_000)
                .speed(1000.0),
        )
        .labelled_by(label.id);
        ui.label("boxes");
    });
    if filter.min_level > filter.max_level {
        filter.max_level = filter.min_level;
    }
    if *filter != before {
        app.push(Command::BoxFilterChanged);
    }
}

fn build_section(app: &mut ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Build and search");
    ui.small(
        "Flyers: configuration-space octree from the character's box (DESIGN 6); \
         walkers and crawlers: triangle octree, at most 8 triangles a leaf, and a \
         graph over the surfaces.",
    );
    ui.horizontal(|ui| {
        let label = ui.label("flyers' refine levels");
        ui.add(egui::DragValue::new(&mut app.settings.refine).range(0..=6))
            .labelled_by(label.id)
            .on_hover_text(
                "Octree levels below the 2/3 rule near geometry (planner plan --refine)",
            );
        if ui.button("Rebuild").clicked() {
            app.push(Command::Rebuild);
        }
    });
    let flyer = app.role() == Some(Role::Fly);
    let search = &mut app.settings.search;
    let before = *search;
    ui.add_enabled_ui(flyer, |ui| {
        ui.checkbox(&mut search.any_angle, "any-angle paths (Theta*)")
            .on_hover_text("Flyers: off gives leaf-to-leaf A* (planner plan --grid-paths)");
        ui.horizontal(|ui| {
            let label = ui.label("leaves joined across");
            egui::ComboBox::from_id_salt("adjacency")
                .selected_text(adjacency_name(search.adjacency))
                .show_ui(ui, |ui| {
                    for a in [EditAdjacency::Face, EditAdjacency::Edge, EditAdjacency::All] {
                        ui.selectable_value(&mut search.adjacency, a, adjacency_name(a));
                    }
                })
                .response
                .labelled_by(label.id);
        });
    });
    ui.checkbox(&mut search.partial, "partial paths")
        .on_hover_text("An unreachable goal gives the path to the nearest point reached");
    ui.horizontal(|ui| {
        let mut auto = search.snap_m.is_none();
        if ui
            .checkbox(&mut auto, "snap by role")
            .on_hover_text(
                "Blocked or off-surface ends move this far at most: flyers their largest \
                 edge, walkers 0.5 m, crawlers their largest edge",
            )
            .changed()
        {
            search.snap_m = if auto { None } else { Some(0.5) };
        }
        if let Some(snap) = &mut search.snap_m {
            let label = ui.label("snap");
            ui.add(
                egui::DragValue::new(snap)
                    .speed(0.05)
                    .range(0.0..=1.0e4)
                    .suffix(" m"),
            )
            .labelled_by(label.id);
        }
    });
    ui.horizontal(|ui| {
        let label = ui.label("node budget");
        ui.add(
            egui::DragValue::new(&mut search.budget_k)
                .range(1..=100_000)
                .speed(10.0)
                .suffix(" k"),
        )
        .labelled_by(label.id)
        .on_hover_text("Expanded nodes after which a search gives up (budget_exhausted)");
    });
    if *search != before {
        app.push(Command::SearchChanged);
    }
}

fn adjacency_name(a: EditAdjacency) -> &'static str {
    match a {
        EditAdjacency::Face => "faces",
        EditAdjacency::Edge => "faces and edges",
        EditAdjacency::All => "faces, edges, corners",
    }
}

fn stats_section(app: &ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Statistics");
    let s = &app.stats;
    let plan = app.current_plan();
    let ms = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:.1} ms"));
    let rows: Vec<(&str, String)> = vec![
        (
            "triangles",
            app.scene.as_ref().map_or_else(
                || "-".to_owned(),
                |sc| sc.scene.triangles().len().to_string(),
            ),
        ),
        ("load", ms(app.scene.as_ref().map(|sc| sc.load_ms))),
        ("leaves", format!("{} ({} gray)", s.leaves, s.gray)),
        ("deepest level", s.depth.to_string()),
        ("build", ms(s.build_ms)),
        (
            "boxes drawn",
            format!("{} of {}", s.boxes_drawn, s.boxes_matching),
        ),
        (
            "contacts",
            s.contact_lines
                .map_or_else(|| "-".to_owned(), |c| format!("{c} lines")),
        ),
        (
            "samples",
            s.samples.map_or_else(
                || "-".to_owned(),
                |(all, drawn)| format!("{drawn} of {all}"),
            ),
        ),
        ("plan", ms(plan.map(|p| p.plan_ms))),
        (
            "expanded",
            plan.map_or_else(|| "-".to_owned(), |p| p.expanded.to_string()),
        ),
        (
            "path length",
            plan.and_then(|p| p.length)
                .map_or_else(|| "-".to_owned(), |l| format!("{l:.2} m")),
        ),
        (
            "status",
            plan.map_or_else(|| "-".to_owned(), |p| p.status.to_string()),
        ),
        (
            "3D frame",
            app.last_frame_ms()
                .map_or_else(|| "-".to_owned(), |ms| format!("{ms:.1} ms")),
        ),
    ];
    egui::Grid::new("stats").num_columns(2).show(ui, |ui| {
        for (k, v) in rows {
            ui.label(k);
            ui.monospace(v);
            ui.end_row();
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forbidden_text_reads_back() {
        let patterns = vec!["river*".to_owned(), "old bridge".to_owned()];
        let text = forbidden_text("squirrel", &patterns);
        let back =
            planner::forbidden::parse_forbidden(text.as_bytes(), std::path::Path::new("f.txt"))
                .unwrap();
        assert_eq!(back, patterns);
    }
}
