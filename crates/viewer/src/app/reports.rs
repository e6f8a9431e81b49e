//! The worker's reports, as [`ViewerApp::apply`] carries them out
//! ([`super::Command::Worker`]).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use octree_core::{Scene, UpAxis};
use planner::PlanOutput;

use super::apply::FollowUps;
use super::handles::Busy;
use super::worker::{Report, SceneSource, Stage};
use super::{Command, SceneState, Stats, ViewerApp};
use crate::camera::OrbitCamera;
use crate::draw_data::ColorVertex;

impl ViewerApp {
    /// Carries out one report of the worker.
    pub(super) fn on_report(&mut self, report: Report, then: &mut FollowUps) {
        match report {
            Report::Started(stage) => {
                self.handles.jobs.busy = Some(Busy {
                    stage,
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
                self.on_loaded(scene, source, name, load_ms, &mesh, &grid);
                then.push(Command::Rebuild);
            }
            Report::Edited {
                scene,
                edits,
                ms,
                mesh,
                grid,
            } => {
                self.on_edited(scene, &mesh, &grid);
                self.ui.status = format!(
                    "applied {edits} scene edit{} in {ms:.1} ms",
                    if edits == 1 { "" } else { "s" }
                );
                then.push(Command::Rebuild);
            }
            built @ Report::Built { .. } => self.on_built(built),
            overlay @ (Report::Boxes(_)
            | Report::Contacts { .. }
            | Report::Samples { .. }
            | Report::Navmesh { .. }) => self.on_overlay(overlay),
            Report::Planned { character, output } => self.on_planned(character, *output),
            Report::ForbiddenRead {
                character,
                path,
                patterns,
            } => self.on_forbidden_read(character, &path, patterns),
            Report::ForbiddenWritten { path, result } => {
                self.ui.status = match result {
                    Ok(()) => format!("wrote {}", path.display()),
                    Err(e) => e,
                };
            }
            Report::Failed { stage, message } => {
                self.ui.status = format!("{stage}: {message}");
                if stage == Stage::Load && self.session.scene.is_some() {
                    self.after_failed_load(then);
                }
            }
            Report::Idle(received) => {
                if self.handles.all_done(received) {
                    self.handles.jobs.busy = None;
                    self.handles.jobs.outstanding = false;
                }
            }
        }
    }

    /// A character's structures built or updated: the statistics and the
    /// status line.
    fn on_built(&mut self, report: Report) {
        let Report::Built {
            character,
            build_ms,
            leaves,
            gray,
            depth,
            updated,
            note,
        } = report
        else {
            return;
        };
        let stats = &mut self.session.stats;
        (stats.leaves, stats.gray, stats.depth) = (leaves, gray, depth);
        stats.build_ms = Some(build_ms);
        let how = if updated {
            "updated after the edit"
        } else {
            "built"
        };
        self.ui.status =
            note.unwrap_or_else(|| format!("{character}'s structures {how} in {build_ms:.0} ms"));
    }

    /// An overlay the worker made: boxes, contacts, samples or a
    /// navigation mesh.
    fn on_overlay(&mut self, report: Report) {
        match report {
            Report::Boxes(selection) => {
                self.session.stats.boxes_matching = selection.matching;
                self.session.stats.boxes_drawn = selection.boxes.len();
                self.session.stats.boxes_level = selection.merged_levels;
                self.session.stats.boxes_eye = selection.eye;
                self.handles
                    .with_viewport(|v| v.set_boxes(&selection.boxes));
            }
            Report::Contacts { lines, ms } => {
                self.session.stats.contact_lines = Some(lines.len());
                self.session.stats.contacts_ms = Some(ms);
                self.handles.with_viewport(|v| v.set_contacts(&lines));
            }
            Report::Samples { points, total } => {
                self.session.stats.samples = Some((total, points.len()));
                self.handles.with_viewport(|v| v.set_samples(&points));
            }
            Report::Navmesh {
                lines,
                polygons,
                ms,
            } => {
                self.session.stats.navmesh = Some((polygons, ms));
                self.handles.with_viewport(|v| v.set_navmesh(&lines));
            }
            _ => {}
        }
    }

    /// A new scene: reset everything that belonged to the old one (the
    /// caller then builds the character over it).
    fn on_loaded(
        &mut self,
        scene: Arc<Scene>,
        source: SceneSource,
        name: String,
        load_ms: f64,
        mesh: &[ColorVertex],
        grid: &[ColorVertex],
    ) {
        // Remembered once it opened: a file that fails to load is not
        // tried again at the next start.
        if let SceneSource::File(path, up) = source {
            self.settings.last_scene = Some(path);
            self.settings.z_up = up == UpAxis::Z;
        }
        self.show_new_scene(mesh, grid);
        self.ui.camera = OrbitCamera::screenshot(&scene.bounds(), self.ui.aspect);
        self.ui.camera_moved_at = Some(f64::NEG_INFINITY);
        self.ui.status = format!("opened {name}");
        let session = &mut self.session;
        let endpoints = session.startup_endpoints.take().map(|(f, t)| {
            let at =
                |flag, e: &planner::Endpoint| e.resolve(&scene).map_err(|e| format!("{flag}: {e}"));
            (at("--from", &f), at("--to", &t))
        });
        session.scene = Some(SceneState {
            scene,
            name,
            load_ms,
        });
        (session.start, session.goal) = (None, None);
        match endpoints {
            Some((Ok(f), Ok(t))) => (session.start, session.goal) = (Some(f), Some(t)),
            Some((Err(e), _) | (_, Err(e))) => self.ui.status = e,
            None => {}
        }
        self.upload_paths();
    }

    /// The edited scene replaces the open one: its triangles drawn, the
    /// overlays and paths of the old one gone; the camera, the start and
    /// the goal stay (the rebuild plans again between them).
    fn on_edited(&mut self, scene: Arc<Scene>, mesh: &[ColorVertex], grid: &[ColorVertex]) {
        self.show_new_scene(mesh, grid);
        if let Some(state) = &mut self.session.scene {
            state.scene = scene;
        }
        self.upload_paths();
    }

    /// A scene that replaces the open one (loaded or edited): its
    /// triangles and grid drawn, the old one's overlays, paths and
    /// statistics gone.
    fn show_new_scene(&mut self, mesh: &[ColorVertex], grid: &[ColorVertex]) {
        self.handles.with_viewport(|v| {
            v.set_scene(mesh, grid);
            v.set_boxes(&[]);
            v.set_contacts(&[]);
            v.set_samples(&[]);
            v.set_navmesh(&[]);
        });
        self.session.plans.clear();
        self.session.stats = Stats::default();
        self.handles.jobs.forget_overlays();
    }

    /// The worker keeps the open scene when a load fails, but a newer load
    /// drops the jobs queued before it: ask again for what may be lost.
    fn after_failed_load(&mut self, then: &mut FollowUps) {
        if self.session.stats.build_ms.is_none() {
            then.push(Command::Rebuild);
        } else {
            self.handles.jobs.forget_overlays();
            self.sync_overlays();
            if self.current_plan().is_none() {
                self.replan();
            }
        }
    }

    fn on_planned(&mut self, character: String, output: PlanOutput) {
        self.ui.status = format!(
            "{character}: {}{}",
            output.status,
            output.reason.map(|r| format!(" ({r})")).unwrap_or_default()
        );
        self.session.plans.insert(character, output);
        self.upload_paths();
    }

    fn on_forbidden_read(
        &mut self,
        character: String,
        path: &Path,
        patterns: Result<Vec<String>, String>,
    ) {
        match patterns {
            Ok(names) => {
                self.ui.status = format!("read {} patterns from {}", names.len(), path.display());
                self.set_forbidden(character, names);
            }
            Err(e) => self.ui.status = e,
        }
    }
}
