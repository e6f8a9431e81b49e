//! [`ViewerApp::apply`]: the one place the viewer's state changes. A
//! command may ask for follow-ups; they run next, before anything queued
//! later, from a queue (no recursion). The worker's reports are handled in
//! [`super::reports`].

use std::collections::VecDeque;
use std::path::PathBuf;

use glam::DVec3;

use super::settings::{CharacterEdit, SearchSettings};
use super::worker::{Job, SceneSource};
use super::{Command, PickTarget, Stale, Stats, ViewerApp};
use crate::camera::OrbitCamera;

/// Seconds the camera stays still before the octree boxes are selected
/// again for it (see [`ViewerApp::refresh_box_lod`]).
pub const LOD_SETTLE_S: f64 = 0.3;
use crate::draw_data::{self, PathDraw};
use crate::session;

/// Commands a command asks for, run right after it.
pub(super) type FollowUps = Vec<Command>;

impl ViewerApp {
    /// Carries out `command` and the follow-ups it asks for, in order,
    /// then refreshes what is derived from the state (the forbidden
    /// objects' resolution).
    pub fn apply(&mut self, command: Command) {
        let mut queue = VecDeque::from([command]);
        while let Some(command) = queue.pop_front() {
            let mut follow_ups = FollowUps::new();
            self.apply_one(command, &mut follow_ups);
            for c in follow_ups.into_iter().rev() {
                queue.push_front(c);
            }
        }
        let character = self.character();
        self.session.refresh_forbidden(
            character
                .as_ref()
                .map(|c| (c.name.as_str(), c.forbidden.as_slice())),
        );
    }

    fn apply_one(&mut self, command: Command, then: &mut FollowUps) {
        match command {
            Command::Open(source) => self.open(source),
            Command::OpenFile(path) => {
                self.ui.open_path = path.display().to_string();
                self.open(SceneSource::File(path, self.settings.up_axis()));
            }
            Command::ShowFileDialog => self.show_file_dialog(),
            Command::FileChosen(chosen) => self.on_file_chosen(chosen, then),
            Command::SetZUp(z_up) => self.settings.z_up = z_up,
            Command::SelectCharacter(name) => {
                if self.session.profiles.get(&name).is_some() {
                    self.settings.character = Some(name);
                    then.push(Command::Rebuild);
                }
            }
            Command::SetForbidden(patterns) => {
                if let Some(name) = self.settings.character.clone() {
                    self.set_forbidden(name, patterns);
                }
            }
            Command::ReadForbidden(path) => {
                if let Some(character) = self.settings.character.clone() {
                    self.handles.send(Job::ReadForbidden { character, path });
                }
            }
            Command::WriteForbidden(path) => self.write_forbidden(path),
            Command::EditCharacter(edit) => self.edit_character(edit),
            Command::SetSearch(search) => self.set_search(search),
            Command::SetRefine(refine) => self.settings.refine = refine,
            Command::Rebuild => self.rebuild(),
            Command::RemoveObject(name) => {
                self.ui.status = format!("removing {name}");
                self.handles
                    .send(Job::Edit(vec![octree_core::SceneEdit::Remove(name)]));
            }
            Command::SetBoxFilter(filter) => {
                self.settings.boxes = filter;
                self.sync_overlays();
            }
            Command::SetLayers(layers) => {
                self.settings.layers = layers;
                self.sync_overlays();
            }
            Command::SetFlyHeight(m) => self.settings.fly_height_m = m,
            Command::Pick(p) => self.pick(p),
            Command::SetEndpoints(start, goal) => {
                (self.session.start, self.session.goal) = (start, goal);
                self.endpoints_changed();
            }
            Command::Cancel => {
                self.handles.worker.cancel();
                "cancelling...".clone_into(&mut self.ui.status);
            }
            Command::FrameAll => self.frame_all(),
            Command::Worker(report) => self.on_report(report, then),
        }
    }

    fn open(&mut self, source: SceneSource) {
        self.handles.worker.cancel();
        self.handles.send(Job::Load(source));
    }

    fn on_file_chosen(&mut self, chosen: Option<PathBuf>, then: &mut FollowUps) {
        self.handles.dialog = None;
        match chosen {
            Some(path) => then.push(Command::OpenFile(path)),
            None => {
                "no file chosen (on Linux the system dialog needs a desktop portal or \
                 zenity; Browse... works everywhere)"
                    .clone_into(&mut self.ui.status);
            }
        }
    }

    /// Replaces `character`'s forbidden patterns; the current character's
    /// octree and paths are then stale.
    pub(super) fn set_forbidden(&mut self, character: String, patterns: Vec<String>) {
        let current = self.settings.character.as_ref() == Some(&character);
        self.settings.forbidden.insert(character, patterns);
        if current {
            self.session.stale.forbidden = true;
        }
    }

    fn write_forbidden(&mut self, path: PathBuf) {
        if let Some(c) = self.character() {
            let text = super::forbidden_panel::forbidden_text(&c.name, &c.forbidden);
            self.handles.send(Job::WriteForbidden { path, text });
        }
    }

    fn edit_character(&mut self, edit: Option<CharacterEdit>) {
        let Some(name) = self.settings.character.clone() else {
            return;
        };
        let profile = self.session.profiles.get(&name).map(CharacterEdit::of);
        match edit {
            Some(e) if Some(e) != profile => {
                self.settings.edits.insert(name, e);
            }
            _ => {
                self.settings.edits.remove(&name);
            }
        }
        self.session.stale.character = true;
    }

    fn set_search(&mut self, search: SearchSettings) {
        self.settings.search = search;
        self.session.plans.clear();
        self.upload_paths();
        self.replan();
    }

    /// Builds the current character over the scene again, with the
    /// overlays and the plan that go with it.
    fn rebuild(&mut self) {
        self.session.stale = Stale::default();
        if self.session.scene.is_none() {
            return;
        }
        let Some(c) = self.character() else {
            return;
        };
        self.handles.worker.cancel();
        let stats = &mut self.session.stats;
        *stats = Stats {
            contact_lines: stats.contact_lines,
            contacts_ms: stats.contacts_ms,
            ..Stats::default()
        };
        self.handles.jobs.boxes_for = None;
        self.handles.jobs.samples_for = None;
        self.handles.with_viewport(|v| {
            v.set_boxes(&[]);
            v.set_samples(&[]);
        });
        self.handles
            .send(Job::Character(Box::new(c), self.settings.refine));
        self.sync_overlays();
        self.replan();
    }

    fn pick(&mut self, p: DVec3) {
        match self.ui.pick {
            PickTarget::Start => {
                self.session.start = Some(p);
                self.ui.pick = PickTarget::Goal;
            }
            PickTarget::Goal => {
                self.session.goal = Some(p);
                self.ui.pick = PickTarget::Start;
            }
        }
        self.endpoints_changed();
    }

    fn frame_all(&mut self) {
        if let Some(s) = &self.session.scene {
            let c = &self.ui.camera;
            self.ui.camera = OrbitCamera::framing(
                &s.scene.bounds(),
                self.ui.aspect,
                c.azimuth_rad,
                c.elevation_rad,
            );
            self.ui.camera_moved_at = Some(f64::NEG_INFINITY);
        }
    }

    fn endpoints_changed(&mut self) {
        self.session.plans.clear();
        self.upload_paths();
        self.replan();
    }

    /// Asks for a plan of the current character when both endpoints are set.
    pub(super) fn replan(&mut self) {
        if let (Some(start), Some(goal)) = (self.session.start, self.session.goal)
            && self.session.scene.is_some()
        {
            self.handles.send(Job::Plan {
                start,
                goal,
                options: self.settings.search.options(),
            });
        }
    }

    /// Asks the worker for the boxes, contacts, samples and navigation
    /// mesh the layers need and do not have.
    pub(super) fn sync_overlays(&mut self) {
        if self.session.scene.is_none() {
            return;
        }
        let layers = self.settings.layers;
        let edge = layers
            .samples
            .then(|| self.character().map(|c| c.largest_edge()))
            .flatten();
        let jobs = &mut self.handles.jobs;
        let mut asked = Vec::new();
        if layers.boxes && jobs.boxes_for != Some(self.settings.boxes) {
            let eye = self.ui.camera.eye();
            jobs.boxes_for = Some(self.settings.boxes);
            jobs.boxes_eye = Some(eye);
            asked.push(Job::Boxes(self.settings.boxes, Some(eye)));
        }
        if layers.contacts && !jobs.contacts_asked {
            jobs.contacts_asked = true;
            asked.push(Job::Contacts);
        }
        if let Some(edge) = edge
            && jobs.samples_for != Some(edge.to_bits())
        {
            jobs.samples_for = Some(edge.to_bits());
            asked.push(Job::Samples(edge));
        }
        // A walker's or crawler's mesh; a flyer draws none.
        let walker = layers
            .navmesh
            .then(|| self.character().filter(|c| c.role != planner::Role::Fly))
            .flatten();
        let jobs = &mut self.handles.jobs;
        if let Some(walker) = walker {
            if jobs.navmesh_for.as_ref() != Some(&walker) {
                jobs.navmesh_for = Some(walker.clone());
                asked.push(Job::Navmesh(Box::new(walker)));
            }
        } else if layers.navmesh && jobs.navmesh_for.take().is_some() {
            self.session.stats.navmesh = None;
            self.handles.with_viewport(|v| v.set_navmesh(&[]));
        }
        for job in asked {
            self.handles.send(job);
        }
    }

    /// Over the cap the octree boxes are merged by how large they look
    /// from the eye ([`draw_data::lod_cells`]): once the camera has been
    /// still for [`LOD_SETTLE_S`] after moving, and its eye is a tenth of
    /// its distance or more from the eye they were selected for, they are
    /// selected again. `now` is egui's clock; the answer is how long to
    /// wait before asking again (`None`: nothing to wait for).
    pub(super) fn refresh_box_lod(&mut self, now: f64) -> Option<f64> {
        let moved = self.ui.camera_moved_at?;
        if !self.settings.layers.boxes || self.session.stats.boxes_level.is_none() {
            return None;
        }
        let wait = LOD_SETTLE_S - (now - moved);
        if wait > 0.0 {
            return Some(wait);
        }
        self.ui.camera_moved_at = None;
        let eye = self.ui.camera.eye();
        let jobs = &mut self.handles.jobs;
        if jobs
            .boxes_eye
            .is_some_and(|old| old.distance(eye) < 0.1 * self.ui.camera.distance)
        {
            return None;
        }
        jobs.boxes_eye = Some(eye);
        self.handles
            .send(Job::Boxes(self.settings.boxes, Some(eye)));
        None
    }

    /// Hands the 3D view every character's path, and the asked endpoints
    /// of the current one when it has no path.
    pub(super) fn upload_paths(&mut self) {
        let Some(s) = &self.session.scene else {
            return;
        };
        let profiles = &self.session.profiles;
        let mut draws: Vec<PathDraw> = self
            .session
            .plans
            .iter()
            .map(|(name, plan)| {
                session::path_draw(&s.scene, plan, session::path_color_of(profiles, name))
            })
            .collect();
        let current = self.settings.character.as_deref().unwrap_or_default();
        if !self.session.plans.contains_key(current) {
            draws.push(session::endpoints_draw(
                &s.scene,
                self.session.start,
                self.session.goal,
                session::path_color_of(profiles, current),
            ));
        }
        let lines = draw_data::path_lines(&draws);
        self.handles.with_viewport(|v| v.set_paths(&lines));
    }
}
