//! The UI's side of the named worker thread that loads scenes, builds a
//! character's structures, plans and reads or writes forbidden-list files,
//! off the UI thread (the private `worker_thread` module runs it). The UI sends
//! [`Job`]s and reads [`Report`]s; a job superseded by a later one of the
//! same kind (or by a later scene) is dropped unrun ([`supersede`]). Builds
//! stop early when the shared cancel flag is raised (octree-core's
//! `BuildLimits`), and so do scene loads (`LoadOptions::cancel`); a failed
//! or cancelled load keeps the scene that was open.
//!
//! Both channels are bounded. The UI never blocks on the worker: jobs go
//! out with `try_send`, and what a full channel does not take waits in the
//! handle ([`Worker::flush`], every frame); reports are read with
//! `try_recv`, all of them every frame. The worker blocks when
//! [`REPORT_BOUND`] reports wait unread, which only paces it.

use std::collections::VecDeque;
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};

use glam::DVec3;
use octree_core::{Scene, UpAxis};
use planner::Character;
use planner::{PlanOptions, PlanOutput};

use crate::draw_data::{BoxFilter, BoxSelection, ColorVertex, WideLine};

/// Jobs the channel holds before [`Worker::send`] keeps them in the handle.
pub const JOB_BOUND: usize = 8;

/// Reports the channel holds before the worker waits for the UI.
pub const REPORT_BOUND: usize = 16;

/// Where a scene comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneSource {
    /// A file.
    File(PathBuf, UpAxis),
    /// The generated demo scene.
    Demo,
    /// The bundled paper scene 2 (the default).
    Paper,
}

/// Work for the worker.
#[derive(Clone, Debug)]
pub enum Job {
    /// Load a scene (drops the character's structures).
    Load(SceneSource),
    /// Build a character's structures over the scene (flyers: `refine`
    /// levels below the 2/3 rule near geometry).
    Character(Box<Character>, u8),
    /// Select octree boxes of the character's tree (gray leaves over the
    /// cap merged by how large they look from the eye, when given).
    Boxes(BoxFilter, Option<glam::Vec3>),
    /// Find the triangle-intersection contacts.
    Contacts,
    /// Sample the surfaces as the paper does for a character whose largest
    /// box edge is this many metres.
    Samples(f32),
    /// Build a walker's navigation mesh (to draw it).
    Navmesh(Box<Character>),
    /// Plan from start to goal (scene frame).
    Plan {
        /// Start.
        start: DVec3,
        /// Goal.
        goal: DVec3,
        /// How to search.
        options: PlanOptions,
    },
    /// Edit the scene (remove, add or move objects): the edited scene
    /// replaces it, and the character's structures go.
    Edit(Vec<octree_core::SceneEdit>),
    /// Read a forbidden-objects file (the paper's text format) for a
    /// character.
    ReadForbidden {
        /// Whose list it becomes.
        character: String,
        /// The file.
        path: PathBuf,
    },
    /// Write a forbidden-objects file.
    WriteForbidden {
        /// The file.
        path: PathBuf,
        /// Its text.
        text: String,
    },
}

/// What a [`Job`] does, without its data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobKind {
    /// [`Job::Load`].
    Load,
    /// [`Job::Character`].
    Character,
    /// [`Job::Boxes`].
    Boxes,
    /// [`Job::Contacts`].
    Contacts,
    /// [`Job::Samples`].
    Samples,
    /// [`Job::Navmesh`].
    Navmesh,
    /// [`Job::Plan`].
    Plan,
    /// [`Job::Edit`].
    Edit,
    /// [`Job::ReadForbidden`].
    ReadForbidden,
    /// [`Job::WriteForbidden`].
    WriteForbidden,
}

impl JobKind {
    /// Whether a later job of the same kind, or a later load, makes this
    /// one pointless. File jobs are never dropped: each is a user's ask
    /// and needs no scene; nor are scene edits, which add up.
    #[must_use]
    pub fn supersedable(self) -> bool {
        !matches!(
            self,
            Self::ReadForbidden | Self::WriteForbidden | Self::Edit
        )
    }
}

impl Job {
    /// What it does.
    #[must_use]
    pub fn kind(&self) -> JobKind {
        match self {
            Self::Load(_) => JobKind::Load,
            Self::Character(..) => JobKind::Character,
            Self::Boxes(..) => JobKind::Boxes,
            Self::Contacts => JobKind::Contacts,
            Self::Samples(_) => JobKind::Samples,
            Self::Navmesh(_) => JobKind::Navmesh,
            Self::Plan { .. } => JobKind::Plan,
            Self::Edit(_) => JobKind::Edit,
            Self::ReadForbidden { .. } => JobKind::ReadForbidden,
            Self::WriteForbidden { .. } => JobKind::WriteForbidden,
        }
    }
}

/// Drops the jobs of `queue` (oldest first) that a later one makes
/// pointless: every supersedable job before the last load, and every
/// supersedable job with a later one of its kind. The worker applies it to
/// what it received, the handle to what waits for room in the channel.
pub fn supersede(queue: &mut VecDeque<Job>) {
    if let Some(last_load) = queue.iter().rposition(|j| j.kind() == JobKind::Load) {
        let mut i = 0;
        queue.retain(|j| {
            i += 1;
            i > last_load || !j.kind().supersedable()
        });
    }
    let mut kept = VecDeque::with_capacity(queue.len());
    while let Some(j) = queue.pop_front() {
        let kind = j.kind();
        if !kind.supersedable() || !queue.iter().any(|later| later.kind() == kind) {
            kept.push_back(j);
        }
    }
    *queue = kept;
}

/// Which step of the worker a report is about.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Starting the worker (its thread pool).
    Start,
    /// Loading a scene.
    Load,
    /// Editing the scene.
    Edit,
    /// A job that needs a scene, before any scene opened.
    NoScene,
    /// Building this character's structures.
    Build(String),
    /// Selecting octree boxes.
    Boxes,
    /// Finding contacts.
    Contacts,
    /// Sampling the surfaces.
    Samples,
    /// Building a walker's navigation mesh.
    Navmesh,
    /// Planning for this character (`None`: none built yet).
    Plan(Option<String>),
}

impl Stage {
    /// How far along the usual load-build-plan chain it is (0..1).
    #[must_use]
    pub fn fraction(&self) -> f32 {
        match self {
            Self::Start | Self::Load | Self::Edit | Self::NoScene => 0.1,
            Self::Build(_) => 0.4,
            Self::Boxes | Self::Contacts | Self::Samples | Self::Navmesh => 0.7,
            Self::Plan(_) => 0.9,
        }
    }

    /// What it does, for the progress bar: "building eagle's octree".
    #[must_use]
    pub fn progress(&self) -> String {
        match self {
            Self::Start => "starting".to_owned(),
            Self::Load => "loading the scene".to_owned(),
            Self::Edit => "editing the scene".to_owned(),
            Self::NoScene => "waiting for a scene".to_owned(),
            Self::Build(c) => format!("building {c}'s octree"),
            Self::Boxes => "selecting octree boxes".to_owned(),
            Self::Contacts => "finding contacts".to_owned(),
            Self::Samples => "sampling the surfaces".to_owned(),
            Self::Navmesh => "building the navigation mesh".to_owned(),
            Self::Plan(Some(c)) => format!("planning for {c}"),
            Self::Plan(None) => "planning".to_owned(),
        }
    }
}

/// The short name of a failed step, for the status line: "build for eagle".
impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Start => f.write_str("start"),
            Self::Load => f.write_str("load"),
            Self::Edit => f.write_str("edit"),
            Self::NoScene => f.write_str("no scene"),
            Self::Build(c) => write!(f, "build for {c}"),
            Self::Boxes => f.write_str("boxes"),
            Self::Contacts => f.write_str("contacts"),
            Self::Samples => f.write_str("samples"),
            Self::Navmesh => f.write_str("navigation mesh"),
            Self::Plan(Some(c)) => write!(f, "plan for {c}"),
            Self::Plan(None) => f.write_str("plan"),
        }
    }
}

/// What the worker says back.
#[derive(Clone, Debug)]
pub enum Report {
    /// A job started.
    Started(Stage),
    /// The scene was edited ([`Job::Edit`]).
    Edited {
        /// The edited scene.
        scene: Arc<Scene>,
        /// Edits applied.
        edits: usize,
        /// Time they took, milliseconds.
        ms: f64,
        /// Its triangles, ready to upload.
        mesh: Vec<ColorVertex>,
        /// Its ground grid.
        grid: Vec<ColorVertex>,
    },
    /// A scene is loaded.
    Loaded {
        /// The scene.
        scene: Arc<Scene>,
        /// Where it came from.
        source: SceneSource,
        /// Its name (file path or the demo's name).
        name: String,
        /// Load time, milliseconds.
        load_ms: f64,
        /// Its shaded triangles.
        mesh: Vec<ColorVertex>,
        /// Its ground grid.
        grid: Vec<ColorVertex>,
    },
    /// A character's structures are built.
    Built {
        /// The character.
        character: String,
        /// Build time, milliseconds.
        build_ms: f64,
        /// Leaves of the drawn tree.
        leaves: usize,
        /// Gray leaves.
        gray: usize,
        /// Deepest leaf level.
        depth: u8,
        /// Whether the octree was updated from the one before an edit
        /// (where the edit reached) instead of built.
        updated: bool,
        /// Why it cannot be planned for, if so.
        note: Option<String>,
    },
    /// Boxes selected.
    Boxes(BoxSelection),
    /// Contacts found.
    Contacts {
        /// Lines to draw.
        lines: Vec<WideLine>,
        /// Time, milliseconds.
        ms: f64,
    },
    /// Sample points found.
    Samples {
        /// Points to draw (thinned to `draw_data::MAX_SAMPLES`).
        points: Vec<WideLine>,
        /// Samples in all.
        total: usize,
    },
    /// A walker's navigation mesh built.
    Navmesh {
        /// Lines to draw.
        lines: Vec<WideLine>,
        /// Its polygons.
        polygons: usize,
        /// Build time, milliseconds.
        ms: f64,
    },
    /// A plan finished.
    Planned {
        /// The character.
        character: String,
        /// The planner's answer.
        output: Box<PlanOutput>,
    },
    /// A forbidden-objects file was read (or not).
    ForbiddenRead {
        /// Whose list it is.
        character: String,
        /// The file.
        path: PathBuf,
        /// Its patterns, or why not (naming the file).
        patterns: Result<Vec<String>, String>,
    },
    /// A forbidden-objects file was written (or not).
    ForbiddenWritten {
        /// The file.
        path: PathBuf,
        /// Why not (naming the file), if so.
        result: Result<(), String>,
    },
    /// A job failed (or was cancelled).
    Failed {
        /// Which job.
        stage: Stage,
        /// Why.
        message: String,
    },
    /// Nothing left to do after this many jobs received in all.
    Idle(u64),
}

/// The UI's handle on the worker thread.
pub struct Worker {
    jobs: SyncSender<Job>,
    reports: Receiver<Report>,
    cancel: Arc<AtomicBool>,
    /// Jobs the full channel did not take yet, oldest first.
    waiting: VecDeque<Job>,
    /// Jobs handed to the channel in all.
    delivered: u64,
}

impl Worker {
    /// Starts the thread `viewer-worker`; `wake` is called after each
    /// report (the UI asks for a repaint there).
    ///
    /// # Panics
    /// When the thread cannot be started.
    #[must_use]
    pub fn start(wake: impl Fn() + Send + 'static) -> Self {
        let (jobs, job_rx) = std::sync::mpsc::sync_channel(JOB_BOUND);
        let (report_tx, reports) = std::sync::mpsc::sync_channel(REPORT_BOUND);
        let cancel = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&cancel);
        std::thread::Builder::new()
            .name("viewer-worker".to_owned())
            .spawn(move || {
                let send = |r: Report| {
                    // Blocks while the channel is full: the UI reads every
                    // report each frame and never waits for this thread.
                    let _ = report_tx.send(r);
                    wake();
                };
                super::worker_thread::run(&job_rx, &send, &flag);
            })
            .unwrap_or_else(|e| panic!("cannot start the viewer's worker thread: {e}"));
        Self {
            jobs,
            reports,
            cancel,
            waiting: VecDeque::new(),
            delivered: 0,
        }
    }

    /// Queues a job without blocking: into the channel when it has room,
    /// else into the handle until [`Self::flush`] finds room.
    pub fn send(&mut self, job: Job) {
        self.waiting.push_back(job);
        supersede(&mut self.waiting);
        self.flush();
    }

    /// Moves waiting jobs into the channel while it has room (the UI calls
    /// this every frame).
    pub fn flush(&mut self) {
        while let Some(job) = self.waiting.pop_front() {
            match self.jobs.try_send(job) {
                Ok(()) => self.delivered += 1,
                Err(TrySendError::Full(job)) => {
                    self.waiting.push_front(job);
                    return;
                }
                Err(TrySendError::Disconnected(_)) => {
                    self.waiting.clear();
                    return;
                }
            }
        }
    }

    /// Jobs handed to the thread in all (what its [`Report::Idle`] counts
    /// when it has done them all).
    #[must_use]
    pub fn delivered(&self) -> u64 {
        self.delivered
    }

    /// Whether jobs wait in the handle for room in the channel.
    #[must_use]
    pub fn has_waiting(&self) -> bool {
        !self.waiting.is_empty()
    }

    /// Asks the running build to stop.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The next report, if any.
    #[must_use]
    pub fn try_recv(&self) -> Option<Report> {
        self.reports.try_recv().ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(x: f64) -> Job {
        Job::Plan {
            start: DVec3::ZERO,
            goal: DVec3::splat(x),
            options: PlanOptions::default(),
        }
    }

    #[test]
    fn file_jobs_are_never_superseded() {
        let read = |c: &str| Job::ReadForbidden {
            character: c.to_owned(),
            path: "f.txt".into(),
        };
        let mut queue = VecDeque::from([
            read("a"),
            Job::Contacts,
            Job::WriteForbidden {
                path: "g.txt".into(),
                text: String::new(),
            },
            read("b"),
            Job::Load(SceneSource::Demo),
            plan(1.0),
            plan(2.0),
        ]);
        supersede(&mut queue);
        let kinds: Vec<JobKind> = queue.iter().map(Job::kind).collect();
        assert_eq!(
            kinds,
            [
                JobKind::ReadForbidden,
                JobKind::WriteForbidden,
                JobKind::ReadForbidden,
                JobKind::Load,
                JobKind::Plan
            ]
        );
        assert!(matches!(queue[4], Job::Plan { goal, .. } if goal.x == 2.0));
    }

    #[test]
    fn a_full_channel_keeps_jobs_in_the_handle() {
        // A handle whose thread never reads: the channel fills, the rest
        // waits (superseded as the worker would) and `send` never blocks.
        let (jobs, job_rx) = std::sync::mpsc::sync_channel(JOB_BOUND);
        let (_report_tx, reports) = std::sync::mpsc::sync_channel(REPORT_BOUND);
        let mut worker = Worker {
            jobs,
            reports,
            cancel: Arc::new(AtomicBool::new(false)),
            waiting: VecDeque::new(),
            delivered: 0,
        };
        for i in 0..JOB_BOUND + 5 {
            worker.send(plan(i as f64));
        }
        assert_eq!(worker.delivered(), JOB_BOUND as u64);
        assert!(worker.has_waiting());
        assert_eq!(worker.waiting.len(), 1, "the later plans supersede");
        // The thread takes one: the flush fills the room.
        drop(job_rx.recv().unwrap());
        worker.flush();
        assert_eq!(worker.delivered(), JOB_BOUND as u64 + 1);
        assert!(!worker.has_waiting());
    }
}
