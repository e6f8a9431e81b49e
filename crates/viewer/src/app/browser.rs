//! A small file browser inside egui for opening scenes: the folders and
//! the `.glb`, `.gltf` and `.obj` files of one folder, sorted, folders
//! first. It works wherever the window does; **Open file...** shows the
//! system's dialog instead (rfd), which on Linux needs a desktop portal
//! or zenity.

use std::path::{Path, PathBuf};

/// File extensions the viewer opens.
pub const SCENE_EXTENSIONS: [&str; 3] = ["glb", "gltf", "obj"];

/// The browser's state.
#[derive(Clone, Debug, Default)]
pub struct Browser {
    /// Whether the window is shown.
    pub open: bool,
    /// The folder listed.
    pub folder: PathBuf,
    entries: Vec<Entry>,
    error: Option<String>,
}

/// One line of the listing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// Its path.
    pub path: PathBuf,
    /// A folder (else a scene file).
    pub is_dir: bool,
}

/// The folders and scene files of `folder`, folders first, each sorted by
/// name; hidden entries (a leading dot) left out.
///
/// # Errors
/// When the folder cannot be read.
pub fn list(folder: &Path) -> Result<Vec<Entry>, String> {
    let read = std::fs::read_dir(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let mut entries: Vec<Entry> = read
        .filter_map(Result::ok)
        .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
        .filter_map(|e| {
            let path = e.path();
            let is_dir = path.is_dir();
            let scene = path
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| SCENE_EXTENSIONS.contains(&x.to_ascii_lowercase().as_str()));
            (is_dir || scene).then_some(Entry { path, is_dir })
        })
        .collect();
    entries.sort_by(|a, b| b.is_dir.cmp(&a.is_dir).then_with(|| a.path.cmp(&b.path)));
    Ok(entries)
}

impl Browser {
    /// Opens the window on `folder`.
    pub fn show_folder(&mut self, folder: PathBuf) {
        self.open = true;
        match list(&folder) {
            Ok(entries) => {
                self.entries = entries;
                self.error = None;
            }
            Err(e) => {
                self.entries.clear();
                self.error = Some(e);
            }
        }
        self.folder = folder;
    }

    /// Draws the window; the scene file picked, if any.
    pub fn ui(&mut self, ctx: &egui::Context) -> Option<PathBuf> {
        if !self.open {
            return None;
        }
        let mut picked = None;
        let mut go = None;
        let mut open = self.open;
        egui::Window::new("Open a scene")
            .open(&mut open)
            .default_size([420.0, 360.0])
            .show(ctx, |ui| {
                ui.horizontal(|ui| {
                    if ui.button("Up").clicked()
                        && let Some(parent) = self.folder.parent()
                    {
                        go = Some(parent.to_path_buf());
                    }
                    ui.monospace(self.folder.display().to_string());
                });
                if let Some(e) = &self.error {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                ui.separator();
                egui::ScrollArea::vertical().show(ui, |ui| {
                    for entry in &self.entries {
                        let name = entry
                            .path
                            .file_name()
                            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                        let label = if entry.is_dir {
                            format!("{name}/")
                        } else {
                            name
                        };
                        if ui.selectable_label(false, label).clicked() {
                            if entry.is_dir {
                                go = Some(entry.path.clone());
                            } else {
                                picked = Some(entry.path.clone());
                            }
                        }
                    }
                    if self.entries.is_empty() && self.error.is_none() {
                        ui.label("no folders or .glb, .gltf, .obj files here");
                    }
                });
            });
        self.open = open && picked.is_none();
        if let Some(folder) = go {
            self.show_folder(folder);
        }
        picked
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_folders_then_scene_files() {
        let dir = std::env::temp_dir().join(format!("viewer-browser-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::create_dir_all(dir.join(".hidden")).unwrap();
        for f in ["b.obj", "a.GLB", "notes.txt", "c.gltf"] {
            std::fs::write(dir.join(f), "").unwrap();
        }
        let names: Vec<String> = list(&dir)
            .unwrap()
            .iter()
            .map(|e| e.path.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["sub", "a.GLB", "b.obj", "c.gltf"]);
        assert!(list(&dir.join("missing")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
