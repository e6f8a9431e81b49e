//! The forbidden-objects section of the left panel: the current
//! character's patterns (add, remove, tick objects), the scene's objects
//! with a search field, and the paper's text file (read and written by the
//! worker). It shows the resolution cached in
//! [`super::state::ForbiddenView`], never resolving the globs itself.

use std::path::PathBuf;

use super::state::ForbiddenView;
use super::{Command, UiState, ViewerApp};

/// The section; edits become [`Command::SetForbidden`] and the file
/// buttons [`Command::ReadForbidden`] and [`Command::WriteForbidden`].
pub fn forbidden_section(app: &mut ViewerApp, ui: &mut egui::Ui) {
    ui.heading("Forbidden objects");
    let ViewerApp {
        session,
        ui: buffers,
        commands,
        ..
    } = app;
    let Some(view) = &session.forbidden else {
        return;
    };
    let mut patterns = view.patterns.clone();
    let mut changed = pattern_rows(ui, buffers, &mut patterns);
    for w in &view.set.warnings {
        ui.colored_label(ui.visuals().warn_fg_color, w);
    }
    ui.horizontal(|ui| {
        let label = ui.label("search");
        ui.text_edit_singleline(&mut buffers.object_filter)
            .labelled_by(label.id);
    });
    let shown = shown_objects(view, buffers.object_filter.trim());
    ui.small(format!(
        "{} of {} objects, {} forbidden",
        shown.len(),
        view.scene.objects().len(),
        view.set.objects.iter().filter(|&&f| f).count()
    ));
    // Above the list, where it stays in view: the paths on screen were
    // planned with the old list until this is pressed.
    if session.stale.forbidden {
        ui.horizontal(|ui| {
            if ui.button("Apply (rebuild)").clicked() {
                commands.push(Command::Rebuild);
            }
            ui.small("the paths shown use the old list");
        });
    }
    changed |= object_list(ui, view, &shown, &mut patterns, commands);
    file_row(ui, buffers, commands);
    if changed {
        commands.push(Command::SetForbidden(patterns));
    }
}

/// The field to add a pattern and one row per pattern with its remove
/// button; `true` when `patterns` changed.
fn pattern_rows(ui: &mut egui::Ui, buffers: &mut UiState, patterns: &mut Vec<String>) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let label = ui.label("pattern");
        ui.add(
            egui::TextEdit::singleline(&mut buffers.new_pattern)
                .hint_text("name or glob: river*, tree-??")
                .desired_width(150.0),
        )
        .labelled_by(label.id);
        if ui.button("Add").clicked() && !buffers.new_pattern.trim().is_empty() {
            let p = buffers.new_pattern.trim().to_owned();
            if !patterns.contains(&p) {
                patterns.push(p);
                changed = true;
            }
            buffers.new_pattern.clear();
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
    changed
}

/// Indices of the scene's objects that `filter` shows: all when empty, a
/// glob match when it has `*` or `?`, else a case-blind substring match.
fn shown_objects(view: &ForbiddenView, filter: &str) -> Vec<usize> {
    let lower = filter.to_lowercase();
    view.scene
        .objects()
        .iter()
        .enumerate()
        .filter(|(_, o)| {
            filter.is_empty()
                || if filter.contains(['*', '?']) {
                    planner::forbidden::glob_match(filter, &o.name)
                } else {
                    o.name.to_lowercase().contains(&lower)
                }
        })
        .map(|(i, _)| i)
        .collect()
}

/// The scrolling list of objects, each ticked when forbidden, with a
/// context menu (a secondary click) that removes it from the scene
/// ([`Command::RemoveObject`]); `true` when a tick changed `patterns`.
fn object_list(
    ui: &mut egui::Ui,
    view: &ForbiddenView,
    shown: &[usize],
    patterns: &mut Vec<String>,
    commands: &mut Vec<Command>,
) -> bool {
    let mut changed = false;
    let row = ui.text_style_height(&egui::TextStyle::Body) + 4.0;
    egui::ScrollArea::vertical()
        .id_salt("objects")
        .max_height(240.0)
        .show_rows(ui, row, shown.len(), |ui, range| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Truncate);
            for &i in &shown[range] {
                let name = &view.scene.objects()[i].name;
                let mut on = view.set.contains(i);
                let row = ui.checkbox(&mut on, name);
                if row.changed() {
                    if on {
                        patterns.push(name.clone());
                    } else {
                        patterns.retain(|p| p != name);
                    }
                    changed = true;
                }
                row.on_hover_text("right-click: remove it from the scene")
                    .context_menu(|ui| {
                        if ui.button("Remove from the scene").clicked() {
                            commands.push(Command::RemoveObject(name.clone()));
                            ui.close();
                        }
                    });
            }
        });
    changed
}

/// The paper's text file: a path field, Load and Save (the worker reads
/// and writes; the status line tells how it went).
fn file_row(ui: &mut egui::Ui, buffers: &mut UiState, commands: &mut Vec<Command>) {
    ui.horizontal(|ui| {
        let label = ui.label("file");
        ui.add(
            egui::TextEdit::singleline(&mut buffers.forbidden_path)
                .hint_text("forbidden/NAME.txt")
                .desired_width(120.0),
        )
        .labelled_by(label.id);
        let typed = buffers.forbidden_path.trim();
        let path = PathBuf::from(typed);
        if ui.button("Load").clicked() && !typed.is_empty() {
            commands.push(Command::ReadForbidden(path.clone()));
        }
        if ui.button("Save").clicked() && !typed.is_empty() {
            commands.push(Command::WriteForbidden(path));
        }
    });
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
