//! The named worker thread that loads scenes, builds a character's
//! structures and plans, off the UI thread. The UI sends [`Job`]s and reads
//! [`Report`]s; a job superseded by a later one of the same kind (or by a
//! later scene) is dropped unrun. Builds stop early when the shared cancel
//! flag is raised (octree-core's `BuildLimits`), and so do scene loads
//! (`LoadOptions::cancel`); a failed or cancelled load keeps the scene
//! that was open.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError};
use std::time::Instant;

use glam::DVec3;
use octree_core::{BuildLimits, Scene, UpAxis};
use planner::character::Character;
use planner::plan::{PlanOptions, PlanOutput};

use crate::draw_data::{self, BoxFilter, BoxSelection, ColorVertex, WideLine};
use crate::session;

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
    /// Select octree boxes of the character's tree.
    Boxes(BoxFilter),
    /// Find the triangle-intersection contacts.
    Contacts,
    /// Sample the surfaces as the paper does for a character whose largest
    /// box edge is this many metres.
    Samples(f32),
    /// Plan from start to goal (scene frame).
    Plan {
        /// Start.
        start: DVec3,
        /// Goal.
        goal: DVec3,
        /// How to search.
        options: PlanOptions,
    },
}

impl Job {
    fn kind(&self) -> u8 {
        match self {
            Self::Load(_) => 0,
            Self::Character(..) => 1,
            Self::Boxes(_) => 2,
            Self::Contacts => 3,
            Self::Plan { .. } => 4,
            Self::Samples(_) => 5,
        }
    }
}

/// What the worker says back.
#[derive(Clone, Debug)]
pub enum Report {
    /// A job started.
    Started {
        /// What it does, for the progress line.
        stage: String,
        /// How far along the usual load-build-plan chain it is (0..1).
        fraction: f32,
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
    /// A plan finished.
    Planned {
        /// The character.
        character: String,
        /// The planner's answer.
        output: Box<PlanOutput>,
    },
    /// A job failed (or was cancelled).
    Failed {
        /// Which job.
        stage: String,
        /// Why.
        message: String,
    },
    /// Nothing left to do after this many jobs received in all.
    Idle(u64),
}

/// The UI's handle on the worker thread.
pub struct Worker {
    jobs: Sender<Job>,
    reports: Receiver<Report>,
    cancel: Arc<AtomicBool>,
}

impl Worker {
    /// Starts the thread `viewer-worker`; `wake` is called after each
    /// report (the UI asks for a repaint there).
    ///
    /// # Panics
    /// When the thread cannot be started.
    #[must_use]
    pub fn start(wake: impl Fn() + Send + 'static) -> Self {
        let (jobs, job_rx) = std::sync::mpsc::channel();
        let (report_tx, reports) = std::sync::mpsc::channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&cancel);
        std::thread::Builder::new()
            .name("viewer-worker".to_owned())
            .spawn(move || {
                let send = |r: Report| {
                    let _ = report_tx.send(r);
                    wake();
                };
                run(&job_rx, &send, &flag);
            })
            .unwrap_or_else(|e| panic!("cannot start the viewer's worker thread: {e}"));
        Self {
            jobs,
            reports,
            cancel,
        }
    }

    /// Queues a job.
    pub fn send(&self, job: Job) {
        let _ = self.jobs.send(job);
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

/// Takes the next job: drains the channel into `queue` and drops jobs that
/// a later one supersedes. `None` when the UI is gone.
fn next(
    jobs: &Receiver<Job>,
    queue: &mut VecDeque<Job>,
    received: &mut u64,
    send: &dyn Fn(Report),
) -> Option<Job> {
    loop {
        loop {
            match jobs.try_recv() {
                Ok(j) => {
                    *received += 1;
                    queue.push_back(j);
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    if queue.is_empty() {
                        return None;
                    }
                    break;
                }
            }
        }
        if let Some(last_load) = queue.iter().rposition(|j| j.kind() == 0) {
            queue.drain(..last_load);
        }
        let mut kept = VecDeque::with_capacity(queue.len());
        while let Some(j) = queue.pop_front() {
            if !queue.iter().any(|later| later.kind() == j.kind()) {
                kept.push_back(j);
            }
        }
        *queue = kept;
        if let Some(j) = queue.pop_front() {
            return Some(j);
        }
        send(Report::Idle(*received));
        match jobs.recv() {
            Ok(j) => {
                *received += 1;
                queue.push_back(j);
            }
            Err(_) => return None,
        }
    }
}

fn ms_since(clock: Instant) -> f64 {
    clock.elapsed().as_secs_f64() * 1e3
}

/// Loads a scene and reports it (or why not); `None` when it failed or was
/// cancelled through `cancel`.
fn load(
    source: &SceneSource,
    send: &dyn Fn(Report),
    cancel: &Arc<AtomicBool>,
) -> Option<(Arc<Scene>, UpAxis)> {
    send(Report::Started {
        stage: "loading the scene".to_owned(),
        fraction: 0.1,
    });
    let clock = Instant::now();
    let (loaded, name, up) = match source {
        SceneSource::File(path, up) => (
            session::load_scene(path, *up, Some(Arc::clone(cancel))),
            path.display().to_string(),
            *up,
        ),
        SceneSource::Demo => (
            Ok(crate::demo::demo_scene()),
            crate::demo::DEMO_NAME.to_owned(),
            UpAxis::Y,
        ),
        SceneSource::Paper => (
            crate::demo::paper_scene(),
            crate::demo::PAPER_NAME.to_owned(),
            UpAxis::Y,
        ),
    };
    let scene = match loaded {
        Ok(s) => Arc::new(s),
        Err(message) => {
            send(Report::Failed {
                stage: "load".to_owned(),
                message,
            });
            return None;
        }
    };
    let bounds = scene.bounds();
    send(Report::Loaded {
        scene: Arc::clone(&scene),
        source: source.clone(),
        name,
        load_ms: ms_since(clock),
        mesh: draw_data::mesh_vertices(&scene),
        grid: draw_data::grid_lines(&bounds),
    });
    Some((scene, up))
}

#[allow(clippy::too_many_lines, reason = "one match over the job kinds")]
fn run(jobs: &Receiver<Job>, send: &dyn Fn(Report), cancel: &Arc<AtomicBool>) {
    let pool = match planner::build::pool(None) {
        Ok(p) => p,
        Err(e) => {
            send(Report::Failed {
                stage: "start".to_owned(),
                message: e.to_string(),
            });
            return;
        }
    };
    let limits = BuildLimits {
        cancel: Some(Arc::clone(cancel)),
        ..BuildLimits::default()
    };
    let mut queue = VecDeque::new();
    let mut received = 0;
    let mut loaded_next = None;
    'scenes: loop {
        let (scene, up) = match loaded_next.take() {
            Some(s) => s,
            None => match next(jobs, &mut queue, &mut received, send) {
                None => return,
                Some(Job::Load(source)) => {
                    cancel.store(false, Ordering::Relaxed);
                    match load(&source, send, cancel) {
                        Some(s) => s,
                        None => continue,
                    }
                }
                Some(_) => {
                    send(Report::Failed {
                        stage: "no scene".to_owned(),
                        message: "open a scene first".to_owned(),
                    });
                    continue;
                }
            },
        };
        let mut model: Option<session::CharacterModel<'_>> = None;
        let mut character_name = String::new();
        loop {
            let Some(job) = next(jobs, &mut queue, &mut received, send) else {
                return;
            };
            cancel.store(false, Ordering::Relaxed);
            match job {
                Job::Load(source) => {
                    // A failed or cancelled load keeps the current scene.
                    if let Some(s) = load(&source, send, cancel) {
                        loaded_next = Some(s);
                        continue 'scenes;
                    }
                }
                Job::Character(character, refine) => {
                    model = None;
                    send(Report::Started {
                        stage: format!("building {}'s octree", character.name),
                        fraction: 0.4,
                    });
                    let built =
                        session::build_character(&scene, up, &character, refine, &pool, &limits);
                    match built {
                        Ok(m) => {
                            let t = m.tree();
                            let (leaves, gray, depth) =
                                (t.leaf_count(), t.gray_count(), t.max_leaf_level());
                            send(Report::Built {
                                character: character.name.clone(),
                                build_ms: m.build_ms,
                                leaves,
                                gray,
                                depth,
                                note: m.note.clone(),
                            });
                            character_name.clone_from(&character.name);
                            model = Some(m);
                        }
                        Err(message) => send(Report::Failed {
                            stage: format!("build for {}", character.name),
                            message,
                        }),
                    }
                }
                Job::Boxes(filter) => {
                    if let Some(tree) = model.as_ref().map(session::CharacterModel::tree) {
                        send(Report::Started {
                            stage: "selecting octree boxes".to_owned(),
                            fraction: 0.7,
                        });
                        send(Report::Boxes(draw_data::select_boxes(tree, &filter)));
                    }
                }
                Job::Contacts => {
                    send(Report::Started {
                        stage: "finding contacts".to_owned(),
                        fraction: 0.7,
                    });
                    let clock = Instant::now();
                    match crate::screenshot::contacts(&scene, &pool, &limits) {
                        Ok(lines) => send(Report::Contacts {
                            lines,
                            ms: ms_since(clock),
                        }),
                        Err(message) => send(Report::Failed {
                            stage: "contacts".to_owned(),
                            message,
                        }),
                    }
                }
                Job::Samples(agent_size) => {
                    send(Report::Started {
                        stage: "sampling the surfaces".to_owned(),
                        fraction: 0.7,
                    });
                    match session::paper_samples(&scene, agent_size, &pool, &limits) {
                        Ok(samples) => {
                            let (points, total) = draw_data::sample_points(&samples);
                            send(Report::Samples { points, total });
                        }
                        Err(message) => send(Report::Failed {
                            stage: "samples".to_owned(),
                            message,
                        }),
                    }
                }
                Job::Plan {
                    start,
                    goal,
                    options,
                } => {
                    let Some(m) = &model else {
                        send(Report::Failed {
                            stage: "plan".to_owned(),
                            message: "no character built yet".to_owned(),
                        });
                        continue;
                    };
                    send(Report::Started {
                        stage: format!("planning for {character_name}"),
                        fraction: 0.9,
                    });
                    match m.plan(start, goal, &options) {
                        Ok(output) => send(Report::Planned {
                            character: character_name.clone(),
                            output: Box::new(output),
                        }),
                        Err(message) => send(Report::Failed {
                            stage: format!("plan for {character_name}"),
                            message,
                        }),
                    }
                }
            }
        }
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
    fn later_jobs_supersede_earlier_ones() {
        let (tx, rx) = std::sync::mpsc::channel();
        let mut queue = VecDeque::new();
        let mut received = 0;
        let quiet = |_: Report| {};
        for j in [
            Job::Load(SceneSource::Demo),
            Job::Contacts,
            plan(1.0),
            Job::Load(SceneSource::File("a.obj".into(), UpAxis::Y)),
            Job::Boxes(BoxFilter::default()),
            plan(2.0),
            Job::Boxes(BoxFilter::default()),
            plan(3.0),
        ] {
            tx.send(j).unwrap();
        }
        let first = next(&rx, &mut queue, &mut received, &quiet).unwrap();
        assert!(matches!(first, Job::Load(SceneSource::File(..))));
        let second = next(&rx, &mut queue, &mut received, &quiet).unwrap();
        assert!(matches!(second, Job::Boxes(_)));
        let third = next(&rx, &mut queue, &mut received, &quiet).unwrap();
        assert!(matches!(third, Job::Plan { goal, .. } if goal.x == 3.0));
        assert_eq!(received, 8);
        drop(tx);
        assert!(next(&rx, &mut queue, &mut received, &quiet).is_none());
    }

    /// The plan from the demo scene's S to T.
    fn plan_s_to_t() -> Job {
        let scene = crate::demo::demo_scene();
        let (s, g) = (scene.marker("S").unwrap(), scene.marker("T").unwrap());
        Job::Plan {
            start: scene.to_world(s.position),
            goal: scene.to_world(g.position),
            options: PlanOptions::default(),
        }
    }

    #[test]
    fn the_worker_loads_builds_and_plans() {
        let (tx, rx) = std::sync::mpsc::channel();
        let worker = Worker::start(move || {
            let _ = tx.send(());
        });
        worker.send(Job::Load(SceneSource::Demo));
        let profiles = session::load_profiles(&session::default_profiles_path()).unwrap();
        worker.send(Job::Character(
            Box::new(profiles.get("drone").unwrap().clone()),
            planner::flight::DEFAULT_REFINE,
        ));
        worker.send(plan_s_to_t());
        let mut planned = None;
        while planned.is_none() {
            rx.recv_timeout(std::time::Duration::from_mins(1)).unwrap();
            while let Some(r) = worker.try_recv() {
                match r {
                    Report::Planned { output, .. } => planned = Some(output),
                    Report::Failed { stage, message } => panic!("{stage}: {message}"),
                    _ => {}
                }
            }
        }
        assert_eq!(planned.unwrap().status, planner::outcome::Status::Found);
    }

    /// Waits for reports until `stop` returns `Some`.
    fn wait_for<T>(
        worker: &Worker,
        wake: &Receiver<()>,
        mut stop: impl FnMut(Report) -> Option<T>,
    ) -> T {
        loop {
            wake.recv_timeout(std::time::Duration::from_mins(1))
                .unwrap();
            while let Some(r) = worker.try_recv() {
                if let Some(t) = stop(r) {
                    return t;
                }
            }
        }
    }

    #[test]
    fn a_cancelled_load_keeps_the_open_scene() {
        use std::fmt::Write as _;
        use std::io::Write as _;
        // A 700 x 700 vertex grid: about 30 MB of OBJ, a second or so to
        // load, cancelled as soon as the load starts.
        let mut file = tempfile::Builder::new().suffix(".obj").tempfile().unwrap();
        let n = 700;
        let mut text = String::new();
        for i in 0..n {
            for j in 0..n {
                writeln!(text, "v {i} 0 {j}").unwrap();
            }
        }
        for i in 0..n - 1 {
            for j in 0..n - 1 {
                let a = i * n + j + 1;
                let (b, c, d) = (a + 1, a + n + 1, a + n);
                writeln!(
                    text,
                    "f {a} {b} {c}
f {c} {d} {a}"
                )
                .unwrap();
            }
        }
        file.write_all(text.as_bytes()).unwrap();
        drop(text);

        let (tx, rx) = std::sync::mpsc::channel();
        let worker = Worker::start(move || {
            let _ = tx.send(());
        });
        worker.send(Job::Load(SceneSource::Demo));
        wait_for(&worker, &rx, |r| {
            matches!(r, Report::Loaded { .. }).then_some(())
        });
        let profiles = session::load_profiles(&session::default_profiles_path()).unwrap();
        worker.send(Job::Character(
            Box::new(profiles.get("drone").unwrap().clone()),
            planner::flight::DEFAULT_REFINE,
        ));
        wait_for(&worker, &rx, |r| {
            matches!(r, Report::Built { .. }).then_some(())
        });
        worker.send(Job::Load(SceneSource::File(
            file.path().to_path_buf(),
            UpAxis::Y,
        )));
        let failed = wait_for(&worker, &rx, |r| match r {
            Report::Started { stage, .. } if stage.starts_with("loading") => {
                worker.cancel();
                None
            }
            Report::Loaded { name, .. } => panic!("{name} loaded despite the cancel"),
            Report::Failed { stage, message } => Some((stage, message)),
            _ => None,
        });
        assert_eq!(failed.0, "load");
        assert!(failed.1.ends_with("loading cancelled"), "{}", failed.1);
        // The demo scene and the drone's octree are still there.
        worker.send(plan_s_to_t());
        let planned = wait_for(&worker, &rx, |r| match r {
            Report::Planned { output, .. } => Some(output),
            Report::Failed { stage, message } => panic!("{stage}: {message}"),
            _ => None,
        });
        assert_eq!(planned.status, planner::outcome::Status::Found);
    }
}
