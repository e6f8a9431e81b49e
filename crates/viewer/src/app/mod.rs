//! The window: application state, the commands the UI emits and the one
//! function that applies them ([`ViewerApp::apply`]), persisted
//! [`settings`], the [`worker`] thread, the side [`panels`] and the 3D
//! [`viewport`].

pub mod browser;
pub mod panels;
pub mod settings;
pub mod viewport;
pub mod worker;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::DVec3;
use octree_core::{Scene, UpAxis};
use planner::character::{Character, Profiles, Role};
use planner::plan::{Endpoint, PlanOutput};

use crate::camera::OrbitCamera;
use crate::draw_data::{self, BoxFilter, PathDraw};
use crate::session;
use settings::Settings;
use viewport::Viewport3d;
use worker::{Job, Report, SceneSource, Worker};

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

/// Which endpoint the next click sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PickTarget {
    /// The start.
    Start,
    /// The goal.
    Goal,
}

/// What the UI asks for; [`ViewerApp::apply`] carries it out.
#[derive(Clone, Debug)]
pub enum Command {
    /// Open a scene.
    Open(SceneSource),
    /// Choose a character.
    SelectCharacter(String),
    /// Replace the current character's forbidden patterns.
    SetForbidden(Vec<String>),
    /// Replace the current character's edited values (`None`: back to the
    /// profile's).
    EditCharacter(Option<settings::CharacterEdit>),
    /// The search settings changed: plan again.
    SearchChanged,
    /// Build the current character's structures again (after edits).
    Rebuild,
    /// The box filter changed.
    BoxFilterChanged,
    /// A layer was switched.
    LayersChanged,
    /// A click on the scene, scene frame.
    Pick(DVec3),
    /// Set the start and goal (scene frame).
    SetEndpoints(Option<DVec3>, Option<DVec3>),
    /// Stop the running build.
    Cancel,
    /// Frame the whole scene.
    FrameAll,
}

/// A click's point, as [`ViewerApp::pick_at`] finds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Picked {
    /// The point, scene frame.
    pub point: DVec3,
    /// A flyer's click that met no triangle: the point lies on the plane
    /// at the fly height above the scene's floor, not above a surface.
    pub on_fly_plane: bool,
}

/// The loaded scene as the UI sees it.
pub struct SceneState {
    /// The scene.
    pub scene: Arc<Scene>,
    /// Its name.
    pub name: String,
    /// Load time, milliseconds.
    pub load_ms: f64,
}

/// Figures of the statistics panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Leaves of the drawn octree.
    pub leaves: usize,
    /// Gray leaves.
    pub gray: usize,
    /// Deepest level.
    pub depth: u8,
    /// Build time, milliseconds.
    pub build_ms: Option<f64>,
    /// Boxes that pass the filter.
    pub boxes_matching: usize,
    /// Boxes drawn.
    pub boxes_drawn: usize,
    /// Contact lines drawn.
    pub contact_lines: Option<usize>,
    /// Contact search time, milliseconds.
    pub contacts_ms: Option<f64>,
    /// Sample points of the paper's sampled mode (all, drawn).
    pub samples: Option<(usize, usize)>,
}

/// Edits made since the last build, applied by [`Command::Rebuild`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stale {
    /// The forbidden list changed.
    pub forbidden: bool,
    /// The character's values changed.
    pub character: bool,
}

/// The running job, for the progress bar.
#[derive(Clone, Debug)]
pub struct Busy {
    /// What it does.
    pub stage: String,
    /// Along the load-build-plan chain, 0..1.
    pub fraction: f32,
    /// Since when.
    pub since: Instant,
}

/// The viewer application.
pub struct ViewerApp {
    /// Persisted settings.
    pub settings: Settings,
    /// Character profiles.
    pub profiles: Profiles,
    /// Where they came from.
    pub profiles_path: PathBuf,
    worker: Worker,
    /// The loaded scene.
    pub scene: Option<SceneState>,
    /// Figures of the statistics panel.
    pub stats: Stats,
    /// The latest plan per character.
    pub plans: BTreeMap<String, PlanOutput>,
    /// Start, scene frame.
    pub start: Option<DVec3>,
    /// Goal, scene frame.
    pub goal: Option<DVec3>,
    /// What the next click sets.
    pub pick: PickTarget,
    /// The status line.
    pub status: String,
    /// The running job.
    pub busy: Option<Busy>,
    /// Jobs sent to the worker.
    sent: u64,
    /// Whether the worker may still have work (it has not reported idle
    /// after the last job sent).
    outstanding: bool,
    /// The camera.
    pub camera: OrbitCamera,
    viewport: Option<Viewport3d>,
    /// Forbidden-list search text.
    pub object_filter: String,
    /// Pattern being typed.
    pub new_pattern: String,
    /// Path typed into the open field.
    pub open_path: String,
    /// The scene file browser.
    pub browser: browser::Browser,
    /// The answer of the system's file dialog while it is up.
    dialog: Option<std::sync::mpsc::Receiver<Option<PathBuf>>>,
    /// Path typed into the forbidden-file field.
    pub forbidden_path: String,
    /// Edits the shown octree and paths do not have yet.
    pub stale: Stale,
    boxes_for: Option<BoxFilter>,
    contacts_asked: bool,
    /// The character size the drawn samples were made for (bits of the f32).
    samples_for: Option<u32>,
    commands: Vec<Command>,
    /// Endpoints from the command line, resolved once the scene loads.
    startup_endpoints: Option<(Endpoint, Endpoint)>,
    /// Width / height of the 3D view.
    aspect: f32,
    /// Where the 3D view was laid out last.
    view_rect: Option<egui::Rect>,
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
        let (profiles, status) = match session::load_profiles(&startup.profiles) {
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
        let worker = Worker::start(move || ctx.request_repaint());
        let source = match &startup.scene {
            Some(p) => SceneSource::File(p.clone(), startup.up),
            None if startup.demo => SceneSource::Demo,
            None => SceneSource::Paper,
        };
        let mut app = Self {
            settings,
            profiles,
            profiles_path: startup.profiles.clone(),
            worker,
            scene: None,
            stats: Stats::default(),
            plans: BTreeMap::new(),
            start: None,
            goal: None,
            pick: PickTarget::Start,
            status,
            busy: None,
            sent: 0,
            outstanding: false,
            camera: OrbitCamera::screenshot(&octree_core::Aabb::EMPTY, 1.6),
            viewport: cc.wgpu_render_state.as_ref().map(Viewport3d::new),
            object_filter: String::new(),
            new_pattern: String::new(),
            open_path: startup
                .scene
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            browser: browser::Browser::default(),
            dialog: None,
            forbidden_path: String::new(),
            stale: Stale::default(),
            boxes_for: None,
            contacts_asked: false,
            samples_for: None,
            commands: Vec::new(),
            startup_endpoints: startup.from.zip(startup.to),
            aspect: 1.6,
            view_rect: None,
        };
        app.apply(Command::Open(source));
        app
    }

    /// Whether work is queued or running.
    #[must_use]
    pub fn is_busy(&self) -> bool {
        self.outstanding
    }

    /// The selected character with the viewer's edits (values and
    /// forbidden list).
    #[must_use]
    pub fn character(&self) -> Option<Character> {
        let name = self.settings.character.as_deref()?;
        let mut c = self.profiles.get(name)?.clone();
        if let Some(edit) = self.settings.edits.get(name) {
            edit.apply_to(&mut c);
        }
        if let Some(patterns) = self.settings.forbidden.get(name) {
            c.forbidden.clone_from(patterns);
        }
        Some(c)
    }

    /// Queues a command for the end of the frame.
    pub fn push(&mut self, command: Command) {
        self.commands.push(command);
    }

    fn send(&mut self, job: Job) {
        self.sent += 1;
        self.outstanding = true;
        self.worker.send(job);
    }

    /// Carries out one command.
    pub fn apply(&mut self, command: Command) {
        match command {
            Command::Open(source) => {
                self.worker.cancel();
                self.send(Job::Load(source));
            }
            Command::SelectCharacter(name) => {
                if self.profiles.get(&name).is_some() {
                    self.settings.character = Some(name);
                    self.apply(Command::Rebuild);
                }
            }
            Command::SetForbidden(patterns) => {
                if let Some(name) = self.settings.character.clone() {
                    self.settings.forbidden.insert(name, patterns);
                    self.stale.forbidden = true;
                }
            }
            Command::EditCharacter(edit) => {
                if let Some(name) = self.settings.character.clone() {
                    let profile = self.profiles.get(&name).map(settings::CharacterEdit::of);
                    match edit {
                        Some(e) if Some(e) != profile => {
                            self.settings.edits.insert(name, e);
                        }
                        _ => {
                            self.settings.edits.remove(&name);
                        }
                    }
                    self.stale.character = true;
                }
            }
            Command::SearchChanged => {
                self.plans.clear();
                self.upload_paths();
                self.replan();
            }
            Command::Rebuild => {
                self.stale = Stale::default();
                if self.scene.is_some()
                    && let Some(c) = self.character()
                {
                    self.worker.cancel();
                    self.stats = Stats {
                        contact_lines: self.stats.contact_lines,
                        contacts_ms: self.stats.contacts_ms,
                        ..Stats::default()
                    };
                    self.boxes_for = None;
                    if let Some(v) = &mut self.viewport {
                        v.set_boxes(&[]);
                    }
                    self.samples_for = None;
                    if let Some(v) = &mut self.viewport {
                        v.set_samples(&[]);
                    }
                    self.send(Job::Character(Box::new(c), self.settings.refine));
                    self.sync_overlays();
                    self.replan();
                }
            }
            Command::BoxFilterChanged | Command::LayersChanged => self.sync_overlays(),
            Command::Pick(p) => {
                match self.pick {
                    PickTarget::Start => {
                        self.start = Some(p);
                        self.pick = PickTarget::Goal;
                    }
                    PickTarget::Goal => {
                        self.goal = Some(p);
                        self.pick = PickTarget::Start;
                    }
                }
                self.endpoints_changed();
            }
            Command::SetEndpoints(s, g) => {
                self.start = s;
                self.goal = g;
                self.endpoints_changed();
            }
            Command::Cancel => {
                self.worker.cancel();
                "cancelling...".clone_into(&mut self.status);
            }
            Command::FrameAll => {
                if let Some(s) = &self.scene {
                    let aspect = self.camera_aspect();
                    self.camera = OrbitCamera::framing(
                        &s.scene.bounds(),
                        aspect,
                        self.camera.azimuth_rad,
                        self.camera.elevation_rad,
                    );
                }
            }
        }
    }

    fn camera_aspect(&self) -> f32 {
        self.aspect
    }

    fn endpoints_changed(&mut self) {
        self.plans.clear();
        self.upload_paths();
        self.replan();
    }

    /// Asks for a plan of the current character when both endpoints are set.
    fn replan(&mut self) {
        if let (Some(start), Some(goal)) = (self.start, self.goal)
            && self.scene.is_some()
        {
            self.send(Job::Plan {
                start,
                goal,
                options: self.settings.search.options(),
            });
        }
    }

    /// Asks the worker for the boxes and contacts the layers need.
    fn sync_overlays(&mut self) {
        if self.scene.is_none() {
            return;
        }
        let layers = self.settings.layers;
        if layers.boxes && self.boxes_for != Some(self.settings.boxes) {
            self.boxes_for = Some(self.settings.boxes);
            self.send(Job::Boxes(self.settings.boxes));
        }
        if layers.contacts && !self.contacts_asked {
            self.contacts_asked = true;
            self.send(Job::Contacts);
        }
        if layers.samples
            && let Some(c) = self.character()
            && self.samples_for != Some(c.largest_edge().to_bits())
        {
            self.samples_for = Some(c.largest_edge().to_bits());
            self.send(Job::Samples(c.largest_edge()));
        }
    }

    fn upload_paths(&mut self) {
        let Some(s) = &self.scene else {
            return;
        };
        let mut draws: Vec<PathDraw> = self
            .plans
            .iter()
            .map(|(name, plan)| {
                session::path_draw(&s.scene, plan, session::path_color_of(&self.profiles, name))
            })
            .collect();
        let current = self.settings.character.as_deref().unwrap_or_default();
        if !self.plans.contains_key(current) {
            draws.push(session::endpoints_draw(
                &s.scene,
                self.start,
                self.goal,
                session::path_color_of(&self.profiles, current),
            ));
        }
        let lines = draw_data::path_lines(&draws);
        if let Some(v) = &mut self.viewport {
            v.set_paths(&lines);
        }
    }

    /// A new scene: reset everything that belonged to the old one and
    /// build the character over it.
    fn on_loaded(
        &mut self,
        scene: Arc<Scene>,
        name: String,
        load_ms: f64,
        mesh: &[draw_data::ColorVertex],
        grid: &[draw_data::ColorVertex],
    ) {
        if let Some(v) = &mut self.viewport {
            v.set_scene(mesh, grid);
            v.set_boxes(&[]);
            v.set_contacts(&[]);
            v.set_samples(&[]);
        }
        self.camera = OrbitCamera::screenshot(&scene.bounds(), self.camera_aspect());
        self.status = format!("opened {name}");
        self.plans.clear();
        self.stats = Stats::default();
        self.boxes_for = None;
        self.contacts_asked = false;
        self.samples_for = None;
        let endpoints = self
            .startup_endpoints
            .take()
            .map(|(f, t)| (f.resolve("--from", &scene), t.resolve("--to", &scene)));
        self.scene = Some(SceneState {
            scene,
            name,
            load_ms,
        });
        (self.start, self.goal) = (None, None);
        match endpoints {
            Some((Ok(f), Ok(t))) => (self.start, self.goal) = (Some(f), Some(t)),
            Some((Err(e), _) | (_, Err(e))) => self.status = e.to_string(),
            None => {}
        }
        self.upload_paths();
        self.apply(Command::Rebuild);
    }

    /// The worker keeps the open scene when a load fails, but a newer load
    /// drops the jobs queued before it: ask again for what may be lost.
    fn after_failed_load(&mut self) {
        if self.stats.build_ms.is_none() {
            self.apply(Command::Rebuild);
        } else {
            self.boxes_for = None;
            self.contacts_asked = false;
            self.samples_for = None;
            self.sync_overlays();
            if self.current_plan().is_none() {
                self.replan();
            }
        }
    }

    /// Applies the worker's reports.
    fn poll_worker(&mut self) {
        while let Some(report) = self.worker.try_recv() {
            match report {
                Report::Started { stage, fraction } => {
                    self.busy = Some(Busy {
                        stage,
                        fraction,
                        since: Instant::now(),
                    });
                }
                Report::Loaded {
                    scene,
                    source,
                    name,
                    load_ms,
                    mesh,
                    grid,
                } => {
                    // Remembered once it opened: a file that fails to
                    // load is not tried again at the next start.
                    if let SceneSource::File(path, up) = source {
                        self.settings.last_scene = Some(path);
                        self.settings.z_up = up == UpAxis::Z;
                    }
                    self.on_loaded(scene, name, load_ms, &mesh, &grid);
                }
                Report::Built {
                    character,
                    build_ms,
                    leaves,
                    gray,
                    depth,
                    note,
                } => {
                    self.stats.leaves = leaves;
                    self.stats.gray = gray;
                    self.stats.depth = depth;
                    self.stats.build_ms = Some(build_ms);
                    self.status = note.unwrap_or_else(|| {
                        format!("built {character}'s octree in {build_ms:.0} ms")
                    });
                }
                Report::Boxes(selection) => {
                    self.stats.boxes_matching = selection.matching;
                    self.stats.boxes_drawn = selection.boxes.len();
                    if let Some(v) = &mut self.viewport {
                        v.set_boxes(&selection.boxes);
                    }
                }
                Report::Contacts { lines, ms } => {
                    self.stats.contact_lines = Some(lines.len());
                    self.stats.contacts_ms = Some(ms);
                    if let Some(v) = &mut self.viewport {
                        v.set_contacts(&lines);
                    }
                }
                Report::Samples { points, total } => {
                    self.stats.samples = Some((total, points.len()));
                    if let Some(v) = &mut self.viewport {
                        v.set_samples(&points);
                    }
                }
                Report::Planned { character, output } => {
                    self.status = format!(
                        "{character}: {}{}",
                        output.status,
                        output.reason.map(|r| format!(" ({r})")).unwrap_or_default()
                    );
                    self.plans.insert(character, *output);
                    self.upload_paths();
                }
                Report::Failed { stage, message } => {
                    self.status = format!("{stage}: {message}");
                    if stage == "load" && self.scene.is_some() {
                        self.after_failed_load();
                    }
                }
                Report::Idle(received) => {
                    if received == self.sent {
                        self.busy = None;
                        self.outstanding = false;
                    }
                }
            }
        }
    }

    /// Where the 3D view was laid out in the last frame (points).
    #[must_use]
    pub fn viewport_rect(&self) -> Option<egui::Rect> {
        self.view_rect
    }

    /// CPU time of the last 3D frame (record and submit), milliseconds.
    #[must_use]
    pub fn last_frame_ms(&self) -> Option<f64> {
        self.viewport.as_ref().map(|v| v.last_frame_ms)
    }

    /// The role of the selected character.
    #[must_use]
    pub fn role(&self) -> Option<Role> {
        self.character().map(|c| c.role)
    }

    /// The plan shown for the selected character.
    #[must_use]
    pub fn current_plan(&self) -> Option<&PlanOutput> {
        self.plans.get(self.settings.character.as_deref()?)
    }

    fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        let (rect, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        self.aspect = rect.width() / rect.height().max(1.0);
        self.view_rect = Some(rect);
        viewport::camera_input(ui, &response, &mut self.camera);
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
            match self.pick_at(pos - rect.min, rect.size()) {
                Some(picked) => {
                    if picked.on_fly_plane {
                        let which = match self.pick {
                            PickTarget::Start => "start",
                            PickTarget::Goal => "goal",
                        };
                        self.status = format!(
                            "no surface under the pointer: {which} set {:.1} m above the scene's floor",
                            self.settings.fly_height_m
                        );
                    }
                    self.push(Command::Pick(picked.point));
                }
                None if self.scene.is_some() => {
                    self.status = if self.role() == Some(Role::Fly) {
                        "no point at the fly height under the pointer".to_owned()
                    } else {
                        "no surface under the pointer".to_owned()
                    };
                }
                None => {}
            }
        }
        match &mut self.viewport {
            Some(v) => v.paint(ui, rect, &self.camera, &self.settings.layers),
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

    /// What a click at `pixel` of a `size` view picks: the surface for
    /// walkers and crawlers; for flyers the surface lifted straight up by
    /// the fly height, else the plane at the fly height above the scene's
    /// floor ([`crate::pick::pick_flyer`]).
    #[must_use]
    pub fn pick_at(&self, pixel: egui::Vec2, size: egui::Vec2) -> Option<Picked> {
        let s = &self.scene.as_ref()?.scene;
        let (origin, dir) = self.camera.ray(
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

    fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for file in dropped {
            let path = file.path().to_path_buf();
            if path.as_os_str().is_empty() {
                continue;
            }
            self.open_file(path);
        }
    }

    /// Queues opening `path` with the Z-up setting, shown in the path field.
    pub fn open_file(&mut self, path: PathBuf) {
        self.open_path = path.display().to_string();
        let up = self.settings.up_axis();
        self.push(Command::Open(SceneSource::File(path, up)));
    }

    /// Shows the system's file dialog (the desktop portal or zenity on
    /// Linux, the native one elsewhere) on its own thread; the answer
    /// arrives in a later frame.
    pub fn open_dialog(&mut self, ctx: &egui::Context) {
        if self.dialog.is_some() {
            return;
        }
        let folder = self.browse_folder();
        let (tx, rx) = std::sync::mpsc::channel();
        let ctx = ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("viewer-file-dialog".to_owned())
            .spawn(move || {
                let chosen = rfd::FileDialog::new()
                    .set_title("Open a scene")
                    .add_filter("scenes (.glb, .gltf, .obj)", &browser::SCENE_EXTENSIONS)
                    .set_directory(folder)
                    .pick_file();
                let _ = tx.send(chosen);
                ctx.request_repaint();
            });
        match spawned {
            Ok(_) => self.dialog = Some(rx),
            Err(e) => self.status = format!("cannot show the file dialog: {e}"),
        }
    }

    /// Whether the system's file dialog is up.
    #[must_use]
    pub fn dialog_open(&self) -> bool {
        self.dialog.is_some()
    }

    /// What the file dialog answered: a file to open, or nothing (closed,
    /// or no dialog could be shown).
    pub fn file_chosen(&mut self, chosen: Option<PathBuf>) {
        match chosen {
            Some(path) => self.open_file(path),
            None => {
                "no file chosen (on Linux the system dialog needs a desktop portal or \
                 zenity; Browse... works everywhere)"
                    .clone_into(&mut self.status);
            }
        }
    }

    /// The folder file dialogs start in: the typed path's folder, else the
    /// current one.
    #[must_use]
    pub fn browse_folder(&self) -> PathBuf {
        let typed = PathBuf::from(self.open_path.trim());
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

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.poll_worker();
        let ctx = ui.ctx().clone();
        self.handle_dropped_files(&ctx);
        panels::top_bar(self, ui);
        panels::status_bar(self, ui);
        panels::left_panel(self, ui);
        panels::right_panel(self, ui);
        egui::CentralPanel::no_frame().show(ui, |ui| self.viewport_ui(ui));
        if let Some(path) = self.browser.ui(&ctx) {
            self.open_file(path);
        }
        let answer = self.dialog.as_ref().and_then(|rx| rx.try_recv().ok());
        if let Some(chosen) = answer {
            self.dialog = None;
            self.file_chosen(chosen);
        }
        for command in std::mem::take(&mut self.commands) {
            self.apply(command);
        }
        if self.busy.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, settings::STORAGE_KEY, &self.settings);
    }
}
