use std::time::Duration;

use super::super::worker::{JobKind, Worker};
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
        Job::Boxes(BoxFilter::default(), None),
        plan(2.0),
        Job::Boxes(BoxFilter::default(), None),
        plan(3.0),
    ] {
        tx.send(j).unwrap();
    }
    let first = next(&rx, &mut queue, &mut received, &quiet).unwrap();
    assert!(matches!(first, Job::Load(SceneSource::File(..))));
    let second = next(&rx, &mut queue, &mut received, &quiet).unwrap();
    assert!(matches!(second, Job::Boxes(..)));
    let third = next(&rx, &mut queue, &mut received, &quiet).unwrap();
    assert!(matches!(third, Job::Plan { goal, .. } if goal.x == 3.0));
    assert_eq!(received, 8);
    drop(tx);
    assert!(next(&rx, &mut queue, &mut received, &quiet).is_none());
}

#[test]
fn file_jobs_go_first_and_survive_a_later_load() {
    let (tx, rx) = std::sync::mpsc::channel();
    let mut queue = VecDeque::new();
    let mut received = 0;
    let quiet = |_: Report| {};
    for j in [
        Job::Contacts,
        Job::ReadForbidden {
            character: "eagle".to_owned(),
            path: "f.txt".into(),
        },
        Job::Load(SceneSource::Demo),
    ] {
        tx.send(j).unwrap();
    }
    let order: Vec<JobKind> = (0..2)
        .map(|_| next(&rx, &mut queue, &mut received, &quiet).unwrap().kind())
        .collect();
    assert_eq!(order, [JobKind::ReadForbidden, JobKind::Load]);
    assert!(queue.is_empty(), "the load dropped the contacts");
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

/// Waits for reports until `stop` returns `Some`, moving waiting jobs into
/// the channel as the UI does every frame.
fn wait_for<T>(
    worker: &mut Worker,
    wake: &Receiver<()>,
    mut stop: impl FnMut(&Worker, Report) -> Option<T>,
) -> T {
    loop {
        wake.recv_timeout(Duration::from_mins(1)).unwrap();
        while let Some(r) = worker.try_recv() {
            if let Some(t) = stop(worker, r) {
                return t;
            }
        }
        worker.flush();
    }
}

/// A worker whose wake-ups arrive on the returned channel.
fn worker() -> (Worker, Receiver<()>) {
    let (tx, rx) = std::sync::mpsc::channel();
    let worker = Worker::start(move || {
        let _ = tx.send(());
    });
    (worker, rx)
}

fn drone() -> Job {
    let profiles = session::load_profiles(&session::default_profiles_path()).unwrap();
    Job::Character(
        Box::new(profiles.get("drone").unwrap().clone()),
        planner::flight::DEFAULT_REFINE,
    )
}

#[test]
fn the_worker_loads_builds_and_plans() {
    let (mut worker, rx) = worker();
    worker.send(Job::Load(SceneSource::Demo));
    worker.send(drone());
    worker.send(plan_s_to_t());
    let planned = wait_for(&mut worker, &rx, |_, r| match r {
        Report::Planned { output, .. } => Some(output),
        Report::Failed { stage, message } => panic!("{stage}: {message}"),
        _ => None,
    });
    assert_eq!(planned.status, planner::Status::Found);
}

/// An OBJ of a 700 x 700 vertex grid: about 30 MB, a second or so to load.
fn big_obj() -> tempfile::NamedTempFile {
    use std::fmt::Write as _;
    use std::io::Write as _;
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
    file
}

#[test]
fn a_cancelled_load_keeps_the_open_scene() {
    let file = big_obj();
    let (mut worker, rx) = worker();
    worker.send(Job::Load(SceneSource::Demo));
    wait_for(&mut worker, &rx, |_, r| {
        matches!(r, Report::Loaded { .. }).then_some(())
    });
    worker.send(drone());
    wait_for(&mut worker, &rx, |_, r| {
        matches!(r, Report::Built { .. }).then_some(())
    });
    // Cancelled as soon as the load starts.
    worker.send(Job::Load(SceneSource::File(
        file.path().to_path_buf(),
        UpAxis::Y,
    )));
    let failed = wait_for(&mut worker, &rx, |worker, r| match r {
        Report::Started(Stage::Load) => {
            worker.cancel();
            None
        }
        Report::Loaded { name, .. } => panic!("{name} loaded despite the cancel"),
        Report::Failed { stage, message } => Some((stage, message)),
        _ => None,
    });
    assert_eq!(failed.0, Stage::Load);
    assert!(failed.1.ends_with("loading cancelled"), "{}", failed.1);
    // The demo scene and the drone's octree are still there.
    worker.send(plan_s_to_t());
    let planned = wait_for(&mut worker, &rx, |_, r| match r {
        Report::Planned { output, .. } => Some(output),
        Report::Failed { stage, message } => panic!("{stage}: {message}"),
        _ => None,
    });
    assert_eq!(planned.status, planner::Status::Found);
}

#[test]
fn forbidden_files_are_written_and_read_with_or_without_a_scene() {
    let dir = tempfile::tempdir().unwrap();
    let (mut worker, rx) = worker();
    // More jobs than both channels hold, none read until all are sent: the
    // UI's side never blocks, the worker waits for room and nothing is lost.
    let count = super::super::worker::JOB_BOUND + super::super::worker::REPORT_BOUND + 4;
    for i in 0..count {
        worker.send(Job::WriteForbidden {
            path: dir.path().join(format!("{i}.txt")),
            text: format!("tree-{i}\n"),
        });
    }
    let mut written = 0;
    wait_for(&mut worker, &rx, |_, r| match r {
        Report::ForbiddenWritten { result, .. } => {
            result.unwrap();
            written += 1;
            (written == count).then_some(())
        }
        Report::Failed { stage, message } => panic!("{stage}: {message}"),
        _ => None,
    });
    worker.send(Job::ReadForbidden {
        character: "eagle".to_owned(),
        path: dir.path().join("3.txt"),
    });
    let read = wait_for(&mut worker, &rx, |_, r| match r {
        Report::ForbiddenRead {
            character,
            patterns,
            ..
        } => Some((character, patterns)),
        _ => None,
    });
    assert_eq!(read, ("eagle".to_owned(), Ok(vec!["tree-3".to_owned()])));
    // With a scene open, and a file that is not there.
    worker.send(Job::Load(SceneSource::Demo));
    wait_for(&mut worker, &rx, |_, r| {
        matches!(r, Report::Loaded { .. }).then_some(())
    });
    let missing = dir.path().join("missing.txt");
    worker.send(Job::ReadForbidden {
        character: "eagle".to_owned(),
        path: missing.clone(),
    });
    let error = wait_for(&mut worker, &rx, |_, r| match r {
        Report::ForbiddenRead { patterns, .. } => Some(patterns.unwrap_err()),
        _ => None,
    });
    assert!(
        error.starts_with(&format!("{}: cannot read", missing.display())),
        "{error}"
    );
}

#[test]
fn scene_edits_are_never_dropped_and_keep_their_order() {
    let (tx, rx) = std::sync::mpsc::channel();
    let mut queue = VecDeque::new();
    let mut received = 0;
    let quiet = |_: Report| {};
    let remove = |name: &str| Job::Edit(vec![octree_core::SceneEdit::Remove(name.to_owned())]);
    for j in [remove("a"), Job::Contacts, remove("b"), Job::Contacts] {
        tx.send(j).unwrap();
    }
    let names: Vec<String> = (0..3)
        .map(
            |_| match next(&rx, &mut queue, &mut received, &quiet).unwrap() {
                Job::Edit(e) => match &e[0] {
                    octree_core::SceneEdit::Remove(n) => n.clone(),
                    other => panic!("{other:?}"),
                },
                other => format!("{:?}", other.kind()),
            },
        )
        .collect();
    assert_eq!(names, ["a", "b", "Contacts"]);
}
