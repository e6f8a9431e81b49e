//! A `LivePlanner` whose door room changes while queries run: a query
//! that holds a version plans on it through any update; a prepared
//! version is seen only once published, and a stale one is refused; and
//! queries from two threads while another thread opens and closes the
//! door each give the answer of a planner built from scratch over the
//! scene of the version they ran on; an update stops on the build's
//! cancel flag.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

mod scenes;

use std::collections::BTreeSet;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use glam::{DQuat, DVec3};
use octree_core::{Placement, SceneEdit};
use planner::{
    CacheUse, Character, LivePlanner, PlanOutput, Planner, Status, UpdateError, Version,
};

/// The door moved `dz` metres along z: 3 takes it out of the doorway into
/// the wall beside it (open), -3 brings it back (closed); the scene's
/// bounds stay, so a flyer's octree is updated where the door was and is.
fn move_door(dz: f64) -> SceneEdit {
    SceneEdit::Move {
        name: "door".into(),
        placement: Placement {
            translation: DVec3::new(0.0, 0.0, dz),
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
        },
    }
}

/// Queries through the doorway and on one side of the wall.
const QUERIES: [([f64; 3], [f64; 3]); 4] = [
    ([-5.0, 0.0, 0.0], [5.0, 0.0, 0.0]),
    ([-5.0, 0.0, -3.0], [-5.0, 0.0, 3.0]),
    ([5.0, 0.0, -3.0], [3.0, 0.0, 2.0]),
    ([-8.0, 0.0, 4.0], [8.0, 0.0, -4.0]),
];

/// What the test compares of an answer.
type Answer = (Status, Option<f64>, Vec<[f64; 3]>);

fn answer(planner: &Planner, query: usize) -> Answer {
    let (s, g) = QUERIES[query];
    let out: PlanOutput = planner
        .plan(DVec3::from(s), DVec3::from(g), &scenes::no_partial())
        .unwrap();
    (out.status, out.length, out.waypoints)
}

fn live(character: &Character) -> LivePlanner {
    LivePlanner::new(Planner::builder(scenes::door_room(), character).threads(1)).unwrap()
}

/// Every query's answer on a planner built from scratch over `version`'s
/// scene.
fn oracle(version: &Version, character: &Character) -> Vec<Answer> {
    let fresh = Planner::builder(Arc::clone(version.scene()), character)
        .threads(1)
        .build()
        .unwrap();
    (0..QUERIES.len()).map(|q| answer(&fresh, q)).collect()
}

#[test]
fn a_query_holding_a_version_plans_on_it_through_an_update() {
    for character in [scenes::room_walker(), scenes::room_flyer()] {
        let live = live(&character);
        let closed = live.current();
        let open = live.update(&[move_door(3.0)]).unwrap();
        assert_eq!((closed.number(), open.number()), (0, 1));
        assert_eq!((closed.edits(), open.edits()), (0, 1));
        assert!(closed.setup.update_ms.is_none());
        assert!(open.setup.update_ms.is_some());
        let expected = if character.role == planner::Role::Fly {
            CacheUse::Updated
        } else {
            CacheUse::Built
        };
        assert_eq!(open.setup.cache, expected, "{}", character.name);
        assert_eq!(live.current().number(), 1);
        // The version held from before the update still has its door.
        let (through_closed, through_open) = (answer(&closed, 0), answer(&open, 0));
        assert_eq!(through_closed, oracle(&closed, &character)[0]);
        assert_eq!(through_open, oracle(&open, &character)[0]);
        assert_eq!(through_open.0, Status::Found, "{}", character.name);
        assert!(through_open.1.unwrap() < 10.5, "{through_open:?}");
        if character.role == planner::Role::Walk {
            assert_eq!(through_closed.0, Status::Unreachable);
        } else {
            // Over the 3 m wall: longer than through the doorway.
            let over = through_closed.1.unwrap();
            assert!(over > through_open.1.unwrap() + 1.0, "{through_closed:?}");
        }
        // A bad edit leaves the current version as it was.
        let bad = live.update(&[SceneEdit::Remove("gate".into())]);
        assert!(matches!(bad, Err(UpdateError::Edit(_))), "{:?}", bad.err());
        assert_eq!(live.current().number(), 1);
    }
}

#[test]
fn a_prepared_version_is_seen_once_published_and_a_stale_one_is_refused() {
    let walker = scenes::room_walker();
    let live = live(&walker);
    let answered = AtomicUsize::new(0);
    let prepared = std::thread::scope(|s| {
        let build = s.spawn(|| live.prepare(&[move_door(3.0)]).unwrap());
        // Queries while it builds, and after: the door is still there.
        while !build.is_finished() || answered.load(Ordering::Relaxed) == 0 {
            let version = live.current();
            assert_eq!(version.number(), 0);
            assert_eq!(answer(&version, 0).0, Status::Unreachable);
            answered.fetch_add(1, Ordering::Relaxed);
        }
        build.join().unwrap()
    });
    assert_eq!(prepared.version().number(), 1);
    assert_eq!(live.current().number(), 0);
    let other = live.prepare(&[SceneEdit::Remove("crate".into())]).unwrap();
    let open = live.publish(prepared).unwrap();
    assert_eq!(live.current().number(), 1);
    assert_eq!(answer(&live.current(), 0).0, Status::Found);
    let stale = live.publish(other);
    assert!(
        matches!(
            stale,
            Err(UpdateError::Stale {
                base: 0,
                current: 1
            })
        ),
        "{:?}",
        stale.err()
    );
    assert!(Arc::ptr_eq(&live.current(), &open));
    assert_eq!(live.current().scene().objects().len(), 6, "the crate stays");
}

#[test]
fn queries_during_updates_each_match_a_fresh_build_of_their_version() {
    for character in [scenes::room_walker(), scenes::room_flyer()] {
        plan_while_the_door_opens_and_closes(&character);
    }
}

/// Two threads plan while a third opens and closes the door six times;
/// every answer is checked against a fresh build of its version.
fn plan_while_the_door_opens_and_closes(character: &Character) {
    const UPDATES: usize = 6;
    const AFTER: usize = 8;
    let live = live(character);
    let answered = AtomicUsize::new(0);
    let done = AtomicBool::new(false);
    let (versions, records) = std::thread::scope(|s| {
        let readers: Vec<_> = (0..2)
            .map(|reader| {
                let (live, answered, done) = (&live, &answered, &done);
                s.spawn(move || {
                    let mut records = Vec::new();
                    let (mut i, mut after) = (reader, 0);
                    while after < AFTER {
                        let finished = done.load(Ordering::Acquire);
                        let version = live.current();
                        let q = i % QUERIES.len();
                        records.push((version.number(), q, answer(&version, q)));
                        answered.fetch_add(1, Ordering::Relaxed);
                        after += usize::from(finished);
                        i += 1;
                    }
                    records
                })
            })
            .collect();
        let writer = s.spawn(|| {
            let mut versions = vec![live.current()];
            while answered.load(Ordering::Relaxed) < 2 {
                std::thread::yield_now();
            }
            for k in 0..UPDATES {
                let dz = if k % 2 == 0 { 3.0 } else { -3.0 };
                versions.push(live.update(&[move_door(dz)]).unwrap());
            }
            done.store(true, Ordering::Release);
            versions
        });
        let versions = writer.join().unwrap();
        let records: Vec<_> = readers
            .into_iter()
            .flat_map(|r| r.join().unwrap())
            .collect();
        (versions, records)
    });
    let numbers: Vec<u64> = versions.iter().map(|v| v.number()).collect();
    assert_eq!(numbers, (0..=UPDATES as u64).collect::<Vec<_>>());
    let oracles: Vec<Vec<Answer>> = versions.iter().map(|v| oracle(v, character)).collect();
    // Closed, open, closed, ...: the doorway query tells them apart (the
    // walker cannot pass, the flyer goes over the wall).
    for (n, o) in oracles.iter().enumerate() {
        let closed = n % 2 == 0;
        if character.role == planner::Role::Walk {
            let expected = if closed {
                Status::Unreachable
            } else {
                Status::Found
            };
            assert_eq!(o[0].0, expected, "version {n}");
        } else {
            assert_eq!(o[0].1.unwrap() > 10.5, closed, "version {n}: {:?}", o[0]);
        }
    }
    for (number, q, got) in &records {
        assert_eq!(
            got, &oracles[*number as usize][*q],
            "{}: query {q} on version {number}",
            character.name
        );
    }
    let seen: BTreeSet<u64> = records.iter().map(|r| r.0).collect();
    assert!(
        seen.contains(&0) && seen.contains(&(UPDATES as u64)),
        "{seen:?}"
    );
}

#[test]
fn live_planners_and_their_versions_go_between_threads() {
    fn shared<T: Send + Sync>() {}
    shared::<LivePlanner>();
    shared::<Version>();
    shared::<Arc<Version>>();
}

#[test]
fn an_update_stops_on_the_cancel_flag_and_keeps_the_current_version() {
    let flag = Arc::new(AtomicBool::new(false));
    let limits = octree_core::BuildLimits {
        cancel: Some(Arc::clone(&flag)),
        ..octree_core::BuildLimits::default()
    };
    let flyer = scenes::room_flyer();
    let builder = Planner::builder(scenes::door_room(), &flyer)
        .threads(1)
        .limits(limits);
    let live = LivePlanner::new(builder).unwrap();
    flag.store(true, Ordering::Relaxed);
    let stopped = live.update(&[move_door(3.0)]);
    assert!(
        matches!(stopped, Err(UpdateError::Plan(_))),
        "{:?}",
        stopped.err()
    );
    assert_eq!(live.current().number(), 0);
    flag.store(false, Ordering::Relaxed);
    assert_eq!(live.update(&[move_door(3.0)]).unwrap().number(), 1);
}
