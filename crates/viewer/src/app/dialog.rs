//! The system's file dialog (the desktop portal or zenity on Linux, the
//! native one elsewhere, through rfd) on its own thread, and the folder
//! file dialogs start in.

use std::path::PathBuf;

use super::{ViewerApp, browser};

impl ViewerApp {
    /// Shows the system's file dialog on its own thread; the answer
    /// arrives in a later frame ([`super::Command::FileChosen`]).
    pub(super) fn show_file_dialog(&mut self) {
        if self.handles.dialog.is_some() {
            return;
        }
        let folder = self.browse_folder();
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        let ctx = self.handles.ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("viewer-file-dialog".to_owned())
            .spawn(move || {
                let chosen = rfd::FileDialog::new()
                    .set_title("Open a scene")
                    .add_filter("scenes (.glb, .gltf, .obj)", &browser::SCENE_EXTENSIONS)
                    .set_directory(folder)
                    .pick_file();
                // Room for the one answer: this never waits.
                let _ = tx.send(chosen);
                ctx.request_repaint();
            });
        match spawned {
            Ok(_) => self.handles.dialog = Some(rx),
            Err(e) => self.ui.status = format!("cannot show the file dialog: {e}"),
        }
    }

    /// The folder file dialogs start in: the typed path's folder, else the
    /// current one.
    #[must_use]
    pub fn browse_folder(&self) -> PathBuf {
        let typed = PathBuf::from(self.ui.open_path.trim());
        let folder = if typed.is_dir() {
            Some(typed)
        } else {
            typed
                .parent()
                .filter(|p| p.is_dir())
                .map(std::path::Path::to_path_buf)
        };
        folder
            .or_else(|| std::env::current_dir().ok())
            .unwrap_or_default()
    }
}
