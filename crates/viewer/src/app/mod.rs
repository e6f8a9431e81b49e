//! The window, split as rerun splits an app: persisted [`settings`], the
//! scene and session [`state`], the UI's transient buffers
//! ([`ui_state`]), and the [`handles`] on the worker thread, the GPU and
//! the file dialog. The panels ([`panels`], [`forbidden_panel`],
//! [`right_panel`], `central`) read the state, edit only UI buffers and
//! emit [`Command`]s; [`ViewerApp::apply`] carries out every command and
//! every worker report (the private `apply` and `reports` modules). The
//! [`worker`] thread (the private `worker_thread`) loads, builds, plans
//! and does the file I/O.

mod apply;
pub mod browser;
mod central;
pub mod command;
mod dialog;
pub mod forbidden_panel;
pub mod handles;
pub mod panels;
mod reports;
pub mod right_panel;
pub mod settings;
pub mod state;
pub mod ui_state;
pub mod viewport;
pub mod worker;
mod worker_thread;

use std::path::PathBuf;

use octree_core::UpAxis;
use planner::{Character, Profiles, Role};
use planner::{Endpoint, PlanOutput};

pub use command::{Command, PickTarget, Picked};
use handles::{Handles, Jobs};
use settings::Settings;
pub use state::{SceneState, Session, Stale, Stats};
pub use ui_state::UiState;
use viewport::Viewport3d;
use worker::{SceneSource, Worker};

/// What the command line hands the window.
#[derive(Clone, Debug, Default)]
pub struct Startup {
    /// Scene to open (`None`: the bundled paper scene 2, or the demo scene
    /// with `demo`).
    pub scene: Option<PathBuf>,
    /// Without a scene, open the small generated demo scene instead of the
    /// paper scene (the UI tests do).
    pub demo: bool,
    /// Its up axis.
    pub up: UpAxis,
    /// Character to select.
    pub character: Option<String>,
    /// Character profiles.
    pub profiles: PathBuf,
    /// Start to plan from.
    pub from: Option<Endpoint>,
    /// Goal.
    pub to: Option<Endpoint>,
}

/// Opens the window and runs until it is closed.
///
/// # Errors
/// When no window can be opened (no display, no GPU).
pub fn run_window(startup: Startup) -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("octree-paths viewer")
            .with_app_id("octree-paths-viewer")
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "octree-paths viewer",
        options,
        Box::new(|cc| Ok(Box::new(ViewerApp::new(cc, startup)))),
    )
    .map_err(|e| format!("cannot open the window: {e}"))
}

/// The viewer application: a few parts, each owning one kind of state.
pub struct ViewerApp {
    /// Persisted settings.
    pub settings: Settings,
    /// The scene, the profiles and what was planned over them.
    pub session: Session,
    /// Text fields, camera, pick target and status line.
    pub ui: UiState,
    /// The worker, the GPU objects, the file dialog and the jobs sent.
    handles: Handles,
    /// Commands this frame's panels queued, applied at its end.
    commands: Vec<Command>,
}

impl ViewerApp {
    /// The app in eframe's creation context: settings from storage, the
    /// worker started, the command line's scene (or the demo) opening.
    #[must_use]
    pub fn new(cc: &eframe::CreationContext<'_>, startup: Startup) -> Self {
        let mut settings: Settings = cc
            .storage
            .and_then(|s| eframe::get_value(s, settings::STORAGE_KEY))
            .unwrap_or_default();
        let (profiles, status) = match crate::session::load_profiles(&startup.profiles) {
            Ok(p) => (p, String::new()),
            Err(e) => (Profiles::default(), format!("profiles: {e}")),
        };
        if let Some(c) = &startup.character {
            settings.character = Some(c.clone());
        }
        if settings
            .character
            .as_deref()
            .is_none_or(|c| profiles.get(c).is_none())
        {
            settings.character = profiles.names().next().map(str::to_owned);
        }
        let ctx = cc.egui_ctx.clone();
        let wake = ctx.clone();
        let worker = Worker::start(move || wake.request_repaint());
        let source = match &startup.scene {
            Some(p) => SceneSource::File(p.clone(), startup.up),
            None if startup.demo => SceneSource::Demo,
            None => SceneSource::Paper,
        };
        let open_path = startup
            .scene
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        let mut app = Self {
            settings,
            session: Session::new(profiles, startup.profiles, startup.from.zip(startup.to)),
            ui: UiState::new(open_path, status),
            handles: Handles {
                worker,
                viewport: cc.wgpu_render_state.as_ref().map(Viewport3d::new),
                dialog: None,
                ctx,
                jobs: Jobs::default(),
            },
            commands: Vec::new(),
        };
        app.apply(Command::Open(source));
        app
    }

    /// Whether work is queued or running.
    #[must_use]
    pub fn is_busy(&self) -> bool {
        self.handles.jobs.outstanding
    }

    /// The running job, for the progress bar.
    #[must_use]
    pub fn busy(&self) -> Option<&handles::Busy> {
        self.handles.jobs.busy.as_ref()
    }

    /// The selected character with the viewer's edits (values and
    /// forbidden list).
    #[must_use]
    pub fn character(&self) -> Option<Character> {
        let name = self.settings.character.as_deref()?;
        let mut c = self.session.profiles.get(name)?.clone();
        if let Some(edit) = self.settings.edits.get(name) {
            edit.apply_to(&mut c);
        }
        if let Some(patterns) = self.settings.forbidden.get(name) {
            c.forbidden.clone_from(patterns);
        }
        Some(c)
    }

    /// The role of the selected character.
    #[must_use]
    pub fn role(&self) -> Option<Role> {
        self.character().map(|c| c.role)
    }

    /// The plan shown for the selected character.
    #[must_use]
    pub fn current_plan(&self) -> Option<&PlanOutput> {
        self.session.plans.get(self.settings.character.as_deref()?)
    }

    /// Queues a command for the end of the frame.
    pub fn push(&mut self, command: Command) {
        self.commands.push(command);
    }

    /// Queues opening `path` with the Z-up setting, shown in the path field.
    pub fn open_file(&mut self, path: PathBuf) {
        self.push(Command::OpenFile(path));
    }

    /// What the file dialog answered: a file to open, or nothing (closed,
    /// or no dialog could be shown).
    pub fn file_chosen(&mut self, chosen: Option<PathBuf>) {
        self.apply(Command::FileChosen(chosen));
    }

    /// Whether the system's file dialog is up.
    #[must_use]
    pub fn dialog_open(&self) -> bool {
        self.handles.dialog.is_some()
    }

    /// Where the 3D view was laid out in the last frame (points).
    #[must_use]
    pub fn viewport_rect(&self) -> Option<egui::Rect> {
        self.ui.view_rect
    }

    /// CPU time of the last 3D frame (record and submit), milliseconds.
    #[must_use]
    pub fn last_frame_ms(&self) -> Option<f64> {
        self.handles.viewport.as_ref().map(|v| v.last_frame_ms)
    }

    /// Applies the worker's reports (all of them: the worker may wait for
    /// room in the channel) and hands it the jobs that waited for room.
    fn poll_worker(&mut self) {
        while let Some(report) = self.handles.worker.try_recv() {
            self.apply(Command::Worker(report));
        }
        self.handles.worker.flush();
    }

    /// Queues the file dialog's answer, once it came.
    fn poll_dialog(&mut self) {
        let answer = self
            .handles
            .dialog
            .as_ref()
            .and_then(|rx| rx.try_recv().ok());
        if let Some(chosen) = answer {
            self.push(Command::FileChosen(chosen));
        }
    }

    fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for file in dropped {
            let path = file.path().to_path_buf();
            if !path.as_os_str().is_empty() {
                self.open_file(path);
            }
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.poll_worker();
        let ctx = ui.ctx().clone();
        self.handle_dropped_files(&ctx);
        panels::top_bar(self, ui);
        panels::status_bar(self, ui);
        panels::left_panel(self, ui);
        right_panel::right_panel(self, ui);
        egui::CentralPanel::no_frame().show(ui, |ui| self.viewport_ui(ui));
        if let Some(path) = self.ui.browser.ui(&ctx) {
            self.open_file(path);
        }
        self.poll_dialog();
        let commands = std::mem::take(&mut self.commands);
        if !commands.is_empty() {
            // The panels drew the state before these: show what they did.
            ctx.request_repaint();
        }
        for command in commands {
            self.apply(command);
        }
        if self.handles.jobs.busy.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, settings::STORAGE_KEY, &self.settings);
    }
}
