//! What the app holds outside its data: the worker thread, the 3D view's
//! GPU objects, the system file dialog's answer channel, and the
//! bookkeeping of the jobs sent.

use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::time::Instant;

use super::viewport::Viewport3d;
use super::worker::{Job, Stage, Worker};
use crate::draw_data::BoxFilter;

/// The running job, for the progress bar.
#[derive(Clone, Debug)]
pub struct Busy {
    /// What it does.
    pub stage: Stage,
    /// Since when.
    pub since: Instant,
}

/// What was asked of the worker.
#[derive(Clone, Debug, Default)]
pub struct Jobs {
    /// Whether the worker may still have work (it has not reported idle
    /// after the last job sent).
    pub outstanding: bool,
    /// The running job.
    pub busy: Option<Busy>,
    /// The box filter the drawn boxes were asked with.
    pub boxes_for: Option<BoxFilter>,
    /// The eye they were asked for.
    pub boxes_eye: Option<glam::Vec3>,
    /// Whether contacts were asked for this scene.
    pub contacts_asked: bool,
    /// The character size the drawn samples were asked for (bits of the
    /// f32).
    pub samples_for: Option<u32>,
    /// The walker the drawn navigation mesh was asked for.
    pub navmesh_for: Option<planner::Character>,
}

impl Jobs {
    /// Forgets the overlays asked for (a new scene or character).
    pub fn forget_overlays(&mut self) {
        self.boxes_for = None;
        self.boxes_eye = None;
        self.contacts_asked = false;
        self.samples_for = None;
        self.navmesh_for = None;
    }
}

/// The worker, the GPU objects and the file dialog.
pub struct Handles {
    /// The worker thread.
    pub worker: Worker,
    /// The 3D view's GPU objects (`None` without the wgpu renderer).
    pub viewport: Option<Viewport3d>,
    /// The answer of the system's file dialog while it is up.
    pub dialog: Option<Receiver<Option<PathBuf>>>,
    /// The UI's context, for threads that ask for a repaint.
    pub ctx: egui::Context,
    /// What was asked of the worker.
    pub jobs: Jobs,
}

impl Handles {
    /// Sends `job`, marking the worker busy until it reports idle.
    pub fn send(&mut self, job: Job) {
        self.jobs.outstanding = true;
        self.worker.send(job);
    }

    /// Whether every job sent is done, after the worker's idle report
    /// counting `received` jobs.
    #[must_use]
    pub fn all_done(&self, received: u64) -> bool {
        received == self.worker.delivered() && !self.worker.has_waiting()
    }

    /// Runs `f` on the 3D view, when there is one.
    pub fn with_viewport(&mut self, f: impl FnOnce(&mut Viewport3d)) {
        if let Some(v) = &mut self.viewport {
            f(v);
        }
    }
}
