//! The library's diagnostics: a build and a query each leave a debug
//! record (what was built and how long it took; the query's status and
//! time), caught here by a logger of the test's own.

use std::sync::Arc;
use std::sync::Mutex;

use log::{Level, LevelFilter, Log, Metadata, Record};
use planner::glam::{DVec3, Vec3};
use planner::{Character, PlanOptions, Planner, Role, SceneBuilder, Status, UpAxis};

/// Keeps every record's level and text.
struct Catch(Mutex<Vec<(Level, String)>>);

impl Log for Catch {
    fn enabled(&self, _: &Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &Record<'_>) {
        if record.target().starts_with("planner") {
            let text = record.args().to_string();
            if let Ok(mut records) = self.0.lock() {
                records.push((record.level(), text));
            }
        }
    }
    fn flush(&self) {}
}

static CATCH: Catch = Catch(Mutex::new(Vec::new()));

#[test]
fn a_build_and_a_query_are_logged_at_debug_level() {
    log::set_logger(&CATCH).unwrap();
    log::set_max_level(LevelFilter::Trace);

    let mut scene = SceneBuilder::new("logged", UpAxis::Y);
    scene
        .add_box(
            "floor",
            DVec3::new(-4.0, -0.1, -4.0),
            DVec3::new(4.0, 0.0, 4.0),
        )
        .unwrap();
    let scene = Arc::new(scene.build().unwrap());
    let kite = Character::new("kite", Role::Fly, Vec3::splat(0.5));
    let planner = Planner::builder(Arc::clone(&scene), &kite)
        .threads(1)
        .build()
        .unwrap();
    let out = planner
        .plan([-2.0, 1.0, -2.0], [2.0, 1.0, 2.0], &PlanOptions::default())
        .unwrap();
    assert_eq!(out.status, Status::Found);

    let records = CATCH.0.lock().unwrap().clone();
    let has = |needle: &str| {
        records
            .iter()
            .any(|(level, text)| *level == Level::Debug && text.contains(needle))
    };
    assert!(has("kite (fly): structure built in"), "{records:#?}");
    assert!(has("kite (fly): found in"), "{records:#?}");
    // Nothing louder than debug from a build and a query that went well.
    assert!(
        records.iter().all(|(l, _)| *l >= Level::Debug),
        "{records:#?}"
    );
}
