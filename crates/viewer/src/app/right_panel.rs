//! The right panel: layers, the octree-leaf filter, statistics, and the
//! build and search settings. Each edit is made on a copy and pushed as a
//! [`Command`].

use planner::Role;

use super::settings::{EditAdjacency, SearchSettings};
use super::{Command, ViewerApp};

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
    let mut layers = app.settings.layers;
    let mut changed = false;
    // Two a row, so the panel stays short.
    egui::Grid::new("layers").num_columns(2).show(ui, |ui| {
        changed |= ui.checkbox(&mut layers.mesh, "scene").changed();
        changed |= ui.checkbox(&mut layers.grid, "ground grid").changed();
        ui.end_row();
        changed |= ui.checkbox(&mut layers.boxes, "octree leaves").changed();
        changed |= ui.checkbox(&mut layers.contacts, "contacts").changed();
        ui.end_row();
        changed |= ui
            .checkbox(&mut layers.samples, "sample points")
            .on_hover_text("The paper's surface samples, spaced for the character's box")
            .changed();
        changed |= ui
            .checkbox(&mut layers.navmesh, "navigation mesh")
            .on_hover_text("Walkers and crawlers: where the body fits (walkers: as Recast builds it; planner --navmesh)")
            .changed();
        ui.end_row();
        changed |= ui.checkbox(&mut layers.paths, "paths").changed();
        ui.end_row();
    });
    if changed {
        app.push(Command::SetLayers(layers));
    }
    ui.separator();
    ui.heading("Octree leaves");
    let mut filter = app.settings.boxes;
    let before = filter;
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
    if filter != before {
        app.push(Command::SetBoxFilter(filter));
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
        let mut refine = app.settings.refine;
        ui.add(egui::DragValue::new(&mut refine).range(0..=6))
            .labelled_by(label.id)
            .on_hover_text(
                "Octree levels below the 2/3 rule near geometry (planner plan --refine)",
            );
        if refine != app.settings.refine {
            app.push(Command::SetRefine(refine));
        }
        if ui.button("Rebuild").clicked() {
            app.push(Command::Rebuild);
        }
    });
    let flyer = app.role() == Some(Role::Fly);
    let mut search = app.settings.search;
    let before = search;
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
    snap_row(ui, &mut search);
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
    if search != before {
        app.push(Command::SetSearch(search));
    }
}

/// The snap distance: by role, or a typed one.
fn snap_row(ui: &mut egui::Ui, search: &mut SearchSettings) {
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
    let s = &app.session.stats;
    let plan = app.current_plan();
    let ms = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:.1} ms"));
    let rows: Vec<(&str, String)> = vec![
        (
            "triangles",
            app.session.scene.as_ref().map_or_else(
                || "-".to_owned(),
                |sc| sc.scene.triangles().len().to_string(),
            ),
        ),
        ("load", ms(app.session.scene.as_ref().map(|sc| sc.load_ms))),
        ("leaves", format!("{} ({} gray)", s.leaves, s.gray)),
        ("deepest level", s.depth.to_string()),
        ("build", ms(s.build_ms)),
        (
            "boxes drawn",
            match s.boxes_level {
                Some((level, finest)) if level == finest => format!(
                    "{} of {}, merged to level {level}",
                    s.boxes_drawn, s.boxes_matching
                ),
                Some((level, finest)) => format!(
                    "{} of {}, levels {level}-{finest}",
                    s.boxes_drawn, s.boxes_matching
                ),
                None => format!("{} of {}", s.boxes_drawn, s.boxes_matching),
            },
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
        (
            "navmesh",
            s.navmesh.map_or_else(
                || "-".to_owned(),
                |(polygons, ms)| format!("{polygons} polygons, {ms:.0} ms"),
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
