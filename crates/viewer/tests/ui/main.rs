//! UI tests of the window, driven by `egui_kittest` on the software adapter:
//! open the demo scene, plan, change the character, switch layers, pick
//! start and goal by clicks, and compare snapshots (kittest.toml holds the
//! one tolerance).

#[path = "../common/mod.rs"]
mod common;
mod oracles;

use std::sync::Arc;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use oracles::{
    assert_same_plan, expected_ground_pick, ground_clicks_either_side_of_the_wall, library_plan,
    library_plan_between, with_library_model_on,
};
use planner::Endpoint;
use viewer::app::{Startup, ViewerApp};

fn startup(from_to: bool) -> Startup {
    Startup {
        scene: None,
        demo: true,
        up: octree_core::UpAxis::Y,
        character: Some("eagle".to_owned()),
        profiles: viewer::session::default_profiles_path(),
        from: from_to.then(|| Endpoint::Marker("S".to_owned())),
        to: from_to.then(|| Endpoint::Marker("T".to_owned())),
    }
}

fn harness(from_to: bool) -> Option<Harness<'static, ViewerApp>> {
    common::software_gpu("ui")?;
    let h = Harness::builder()
        .with_size(egui::vec2(1280.0, 760.0))
        .wgpu()
        .build_eframe(move |cc| ViewerApp::new(cc, startup(from_to)));
    Some(h)
}

/// Steps until the worker has nothing left to do.
fn settle(h: &mut Harness<'_, ViewerApp>) {
    let clock = Instant::now();
    loop {
        h.step();
        if !h.state().is_busy() {
            break;
        }
        assert!(
            clock.elapsed() < Duration::from_mins(2),
            "the worker never went idle"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    h.run_steps(4);
}

/// A left click at `at`: the pointer moves there first, as a mouse does.
fn click_at(h: &mut Harness<'_, ViewerApp>, at: egui::Pos2) {
    h.hover_at(at);
    h.run_steps(1);
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        h.run_steps(1);
    }
}

/// Hides the figures that vary from run to run (timings).
fn mask_timings(h: &mut Harness<'_, ViewerApp>) {
    let top = h.get_by_label("Statistics").rect().bottom();
    let screen = h.ctx.content_rect();
    let rect = egui::Rect::from_min_max(egui::pos2(screen.right() - 250.0, top), screen.max);
    h.mask(rect);
}

#[test]
fn ui_plans_switches_character_and_layers() {
    let Some(mut h) = harness(true) else {
        return;
    };
    settle(&mut h);
    let eagle = h.state().current_plan().cloned().expect("eagle planned");
    assert_eq!(eagle.status, planner::Status::Found);
    h.get_by_label("found");
    assert!(h.state().session.stats.leaves > 0 && h.state().session.stats.build_ms.is_some());
    mask_timings(&mut h);
    h.snapshot("demo_eagle");

    // Change the character through the combo box.
    h.get_by_label("profile").click();
    h.run_steps(2);
    h.get_by_label("drone").click();
    settle(&mut h);
    assert_eq!(h.state().settings.character.as_deref(), Some("drone"));
    let drone = h.state().current_plan().cloned().expect("drone planned");
    assert_eq!(drone.status, planner::Status::Found);
    assert_ne!(
        drone.expanded, eagle.expanded,
        "stats change with the character"
    );
    assert_eq!(
        h.state().session.plans.len(),
        2,
        "both characters' paths are shown"
    );
    assert_eq!(h.get_all_by_label("box (w h l)").count(), 3);
    assert_eq!(
        h.state().character().unwrap().size,
        glam::Vec3::new(0.6, 0.25, 0.6)
    );

    // Switch the octree layer on: boxes arrive.
    assert_eq!(h.state().session.stats.boxes_drawn, 0);
    h.get_by_label("octree leaves").click();
    settle(&mut h);
    assert!(h.state().settings.layers.boxes);
    assert!(h.state().session.stats.boxes_drawn > 0);
    mask_timings(&mut h);
    h.snapshot("demo_drone_octree");

    // Over the cap the boxes are merged by distance to the eye; once the
    // camera has moved and stayed still, they are merged again for it.
    let stats = &h.state().session.stats;
    let (coarsest, finest) = stats.boxes_level.expect("over the cap");
    assert!(coarsest < finest, "{coarsest} {finest}");
    assert_eq!(stats.boxes_eye, Some(h.state().ui.camera.eye()));
    h.state_mut().ui.camera.azimuth_rad += 1.5;
    h.state_mut().ui.camera.distance *= 0.5;
    h.state_mut().ui.camera_moved_at = Some(f64::NEG_INFINITY);
    h.run_steps(2);
    settle(&mut h);
    let eye = h.state().ui.camera.eye();
    assert_eq!(h.state().session.stats.boxes_eye, Some(eye));
    // A small move keeps the boxes.
    h.state_mut().ui.camera.azimuth_rad += 0.01;
    h.state_mut().ui.camera_moved_at = Some(f64::NEG_INFINITY);
    h.run_steps(2);
    settle(&mut h);
    assert_eq!(h.state().session.stats.boxes_eye, Some(eye));
}

#[test]
fn ui_edits_the_character_and_the_search() {
    let Some(mut h) = harness(true) else {
        return;
    };
    settle(&mut h);
    let profile = h.state().character().unwrap();
    let (leaves, plan) = library_plan(&profile, &planner::PlanOptions::default());
    assert_eq!(h.state().session.stats.leaves, leaves);
    assert_same_plan(h.state().current_plan().unwrap(), &plan);

    // A taller eagle: the edit waits for Apply, then the octree and path
    // are the planner's for the edited box.
    let height = h.get_all_by_label("box (w h l)").nth(1).unwrap();
    height.set_value_accesskit(1.5);
    h.run_steps(2);
    assert!(h.state().session.stale.character);
    assert_eq!(h.state().character().unwrap().size.y, 1.5);
    assert_eq!(h.state().settings.edits["eagle"].size, [1.0, 1.5, 1.0]);
    h.get_by_label("Apply (rebuild)").click();
    settle(&mut h);
    let tall = h.state().character().unwrap();
    let (tall_leaves, tall_plan) = library_plan(&tall, &planner::PlanOptions::default());
    assert_ne!(tall_leaves, leaves, "the box changes the octree");
    assert_eq!(h.state().session.stats.leaves, tall_leaves);
    assert_same_plan(h.state().current_plan().unwrap(), &tall_plan);

    // Leaf-to-leaf A* instead of Theta*: planned again at once.
    h.get_by_label("any-angle paths (Theta*)").click();
    settle(&mut h);
    let options = h.state().settings.search.options();
    assert!(!options.flight.any_angle);
    let (_, a_star) = library_plan(&tall, &options);
    assert_same_plan(h.state().current_plan().unwrap(), &a_star);

    // Back to the profile's values.
    h.get_by_label("Profile values").click();
    h.run_steps(2);
    assert!(h.state().settings.edits.is_empty());
    h.get_by_label("Apply (rebuild)").click();
    settle(&mut h);
    assert_eq!(h.state().session.stats.leaves, leaves);
}

#[test]
fn ui_picks_start_and_goal_by_clicks() {
    let Some(mut h) = harness(false) else {
        return;
    };
    settle(&mut h);
    assert!(h.state().session.start.is_none() && h.state().current_plan().is_none());
    // The view's top corners show empty background: no triangle under the
    // pointer, so a flyer's click falls back to the plane at the fly
    // height above the scene's floor, and the status line says so.
    let view = h.state().viewport_rect().expect("the 3D view is laid out");
    click_at(&mut h, view.left_top() + egui::vec2(8.0, 8.0));
    assert!(
        h.state()
            .ui
            .status
            .starts_with("no surface under the pointer: start set"),
        "{}",
        h.state().ui.status
    );
    click_at(&mut h, view.right_top() + egui::vec2(-8.0, 8.0));
    settle(&mut h);
    let app = h.state();
    let (start, goal) = (
        app.session.start.expect("start picked"),
        app.session.goal.expect("goal picked"),
    );
    let floor = app
        .session
        .scene
        .as_ref()
        .unwrap()
        .scene
        .world_bounds()
        .min
        .y;
    for p in [start, goal] {
        assert!(
            (p.y - (floor + f64::from(app.settings.fly_height_m))).abs() < 1e-3,
            "{p}"
        );
    }
    assert!(start.distance(goal) > 1.0);
    // The plan is the library's between the held points, whatever its
    // status (the corners may lie outside the free space).
    let plan = app.current_plan().expect("a plan after the second click");
    assert_eq!(plan.start, start.to_array());
    assert_eq!(plan.goal, goal.to_array());
    let options = app.settings.search.options();
    let library = library_plan_between(&app.character().unwrap(), &options, start, goal);
    assert_eq!((plan.status, plan.reason), (library.status, library.reason));
    assert_eq!(plan.expanded, library.expanded);
    assert_eq!(plan.waypoints.len(), library.waypoints.len());
    for (a, b) in plan.waypoints.iter().zip(&library.waypoints) {
        let (a, b) = (glam::DVec3::from(*a), glam::DVec3::from(*b));
        assert!(a.distance(b) < 1e-9, "{a} vs {b}");
    }
}

#[test]
fn ui_lifts_a_flyers_clicks_by_the_fly_height() {
    let Some(mut h) = harness(false) else {
        return;
    };
    settle(&mut h);
    assert_eq!(h.state().role(), Some(planner::Role::Fly));
    // A fly height other than the default, through the panel.
    let height = 2.25_f32;
    h.get_by_label("fly height")
        .set_value_accesskit(f64::from(height));
    h.run_steps(2);
    assert_eq!(h.state().settings.fly_height_m, height);

    let clicks = ground_clicks_either_side_of_the_wall(h.state());
    for &(at, _) in &clicks {
        click_at(&mut h, at);
    }
    settle(&mut h);

    // (a) The points held (and shown) are the ground points lifted straight
    // up by the fly height.
    let app = h.state();
    let held = [
        app.session.start.expect("start picked"),
        app.session.goal.expect("goal picked"),
    ];
    for (&(at, ground), p) in clicks.iter().zip(held) {
        let expected = ground + glam::DVec3::Y * f64::from(height);
        assert!(
            p.distance(expected) < 1e-3,
            "{p} vs {expected} at {at:?}: {}",
            app.ui.status
        );
    }

    // (b) The viewer's plan is the planner library's for those points.
    let plan = app.current_plan().expect("a plan after the second click");
    assert_eq!(plan.start, held[0].to_array());
    assert_eq!(plan.goal, held[1].to_array());
    let options = app.settings.search.options();
    let library = library_plan_between(&app.character().unwrap(), &options, held[0], held[1]);
    assert_eq!(plan.status, planner::Status::Found, "{}", app.ui.status);
    assert_same_plan(plan, &library);
    assert_eq!(plan.expanded, library.expanded);
    for (a, b) in plan.waypoints.iter().zip(&library.waypoints) {
        let (a, b) = (glam::DVec3::from(*a), glam::DVec3::from(*b));
        assert!(a.distance(b) < 1e-9, "{a} vs {b}");
    }
}

#[test]
fn ui_edits_forbidden_objects_and_opens_files() {
    let Some(mut h) = harness(false) else {
        return;
    };
    settle(&mut h);
    // Tick an object of the scene: the character forbids it, and the
    // rebuild applies it.
    h.get_by_label("bridge").click();
    h.run_steps(2);
    assert!(
        h.state()
            .character()
            .unwrap()
            .forbidden
            .contains(&"bridge".to_owned())
    );
    assert!(h.state().session.stale.forbidden);
    h.get_by_label("Apply (rebuild)").click();
    settle(&mut h);
    assert!(!h.state().session.stale.forbidden && h.state().session.stats.build_ms.is_some());
    assert_eq!(
        h.state().settings.forbidden.get("eagle").map(Vec::len),
        Some(1),
        "the edit is kept in the settings"
    );

    // Open a file through the browser.
    let dir = std::env::temp_dir().join(format!("viewer-ui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("tiny.obj"),
        "o tiny\nv 0 0 0\nv 4 0 0\nv 0 0 4\nv 0 3 0\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n",
    )
    .unwrap();
    h.state_mut().ui.open_path = dir.display().to_string();
    h.get_by_label("Browse...").click();
    h.run_steps(2);
    h.get_by_label("tiny.obj").click();
    settle(&mut h);
    let scene = h.state().session.scene.as_ref().expect("a scene");
    assert!(scene.name.ends_with("tiny.obj"), "{}", scene.name);
    assert_eq!(scene.scene.triangles().len(), 4);
    assert_eq!(
        h.state().settings.last_scene.as_deref(),
        Some(dir.join("tiny.obj").as_path())
    );

    // The system dialog's answers (the dialog itself needs a desktop).
    h.get_by_label("Open file...");
    h.state_mut().file_chosen(None);
    assert!(h.state().ui.status.starts_with("no file chosen"));
    let chosen = dir.join("chosen.obj");
    std::fs::copy(dir.join("tiny.obj"), &chosen).unwrap();
    h.state_mut().file_chosen(Some(chosen));
    h.run_steps(1);
    settle(&mut h);
    let scene = h.state().session.scene.as_ref().expect("a scene");
    assert!(scene.name.ends_with("chosen.obj"), "{}", scene.name);

    // Drop another file on the window.
    let dropped = dir.join("dropped.obj");
    std::fs::copy(dir.join("tiny.obj"), &dropped).unwrap();
    h.input_mut().dropped_files.push(Arc::new(Dropped(dropped)));
    settle(&mut h);
    let scene = h.state().session.scene.as_ref().expect("a scene");
    assert!(scene.name.ends_with("dropped.obj"), "{}", scene.name);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A file dropped on the window, as the integration would hand it over.
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn ui_camera_zooms_orbits_and_frames_all() {
    let Some(mut h) = harness(false) else {
        return;
    };
    settle(&mut h);
    let framed = h.state().ui.camera;
    let view = h.state().viewport_rect().expect("the 3D view is laid out");
    let at = view.center();
    h.hover_at(at);
    h.run_steps(1);
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 200.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(30);
    assert!(
        h.state().ui.camera.distance < framed.distance * 0.9,
        "the wheel zooms in"
    );

    // Left drag orbits.
    let azimuth = h.state().ui.camera.azimuth_rad;
    h.event(egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(1);
    for k in 1..=10 {
        h.hover_at(at + egui::vec2(8.0 * k as f32, 0.0));
        h.run_steps(1);
    }
    h.event(egui::Event::PointerButton {
        pos: at + egui::vec2(80.0, 0.0),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(2);
    assert!(
        (h.state().ui.camera.azimuth_rad - azimuth).abs() > 0.2,
        "a drag orbits"
    );
    assert!(h.state().session.start.is_none(), "a drag is not a click");

    // F frames the whole scene again (same distance as at the start).
    h.key_press(egui::Key::F);
    h.run_steps(2);
    let c = h.state().ui.camera;
    assert!((c.distance - framed.distance).abs() < 1e-3 * framed.distance);
    assert_eq!(c.target, framed.target);
}

#[test]
fn ui_picks_surface_points_for_a_crawler() {
    let Some(mut h) = harness(false) else {
        return;
    };
    settle(&mut h);
    h.get_by_label("profile").click();
    h.run_steps(2);
    h.get_by_label("squirrel").click();
    settle(&mut h);
    let view = h.state().viewport_rect().expect("the 3D view is laid out");
    let mut checked = 0;
    for (i, j) in (0..15).flat_map(|i| (0..11).map(move |j| (i, j))) {
        let at = view.min
            + egui::vec2(
                view.width() * (i as f32 + 0.5) / 15.0,
                view.height() * (j as f32 + 0.5) / 11.0,
            );
        let Some(expected) = expected_ground_pick(h.state(), view, at) else {
            continue;
        };
        h.state_mut().session.start = None;
        h.state_mut().ui.pick = viewer::app::PickTarget::Start;
        click_at(&mut h, at);
        let got = h.state().session.start.unwrap_or_else(|| {
            panic!(
                "no pick at {at:?} (expected {expected}): {}",
                h.state().ui.status
            )
        });
        // A pixel is about 3 cm on the ground here.
        assert!(
            got.distance(expected) < 0.1,
            "{got} vs {expected} at {at:?}"
        );
        checked += 1;
    }
    assert!(checked >= 15, "{checked} ground pixels checked");
}

#[test]
fn ui_opens_the_bundled_paper_scene_without_arguments() {
    if common::software_gpu("ui").is_none() {
        return;
    }
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 760.0))
        .wgpu()
        .build_eframe(|cc| {
            ViewerApp::new(
                cc,
                Startup {
                    demo: false,
                    ..startup(false)
                },
            )
        });
    settle(&mut h);
    let app = h.state();
    let scene = app.session.scene.as_ref().expect("a scene");
    assert_eq!(scene.name, viewer::demo::PAPER_NAME);
    let file = viewer::demo::paper_scene().expect("the bundled scene loads");
    assert_eq!(scene.scene.triangles().len(), file.triangles().len());
    for m in ["S1", "T1", "S2", "T2"] {
        assert!(scene.scene.marker(m).is_some(), "{m}");
    }
    assert!(app.session.stats.build_ms.is_some(), "{}", app.ui.status);
    assert!(app.settings.last_scene.is_none(), "not a file");
}

#[test]
fn ui_draws_a_walkers_navigation_mesh() {
    let Some(mut h) = harness(false) else {
        return;
    };
    settle(&mut h);
    // A flyer has none: the layer on asks for nothing.
    h.get_by_label("navigation mesh").click();
    settle(&mut h);
    assert!(h.state().settings.layers.navmesh);
    assert_eq!(h.state().session.stats.navmesh, None);
    // The rabbit's: the polygons of its first mesh, built here too.
    h.get_by_label("profile").click();
    h.run_steps(2);
    h.get_by_label("rabbit").click();
    settle(&mut h);
    let rabbit = h.state().character().expect("the rabbit");
    let scene = viewer::demo::demo_scene();
    let meshes = planner::navmesh::WalkerMeshes::build(&scene, &rabbit).unwrap();
    let (polygons, _) = h.state().session.stats.navmesh.expect("a mesh drawn");
    assert_eq!(polygons, meshes.meshes[0].polygon_count());
    assert!(polygons > 10, "{polygons}");
    // Back to the eagle: the rabbit's mesh goes.
    h.get_by_label("profile").click();
    h.run_steps(2);
    h.get_by_label("eagle").click();
    settle(&mut h);
    assert_eq!(h.state().session.stats.navmesh, None);
}

#[test]
fn ui_removes_an_object_from_the_scene_and_plans_again() {
    let Some(mut h) = harness(true) else {
        return;
    };
    settle(&mut h);
    let before = h.state().current_plan().cloned().expect("eagle planned");
    let (start, goal) = (h.state().session.start, h.state().session.goal);
    assert!(start.is_some() && goal.is_some());
    // The object list's context menu removes the wall left of the doorway.
    h.get_by_label("wall-left").click_secondary();
    h.run_steps(2);
    h.get_by_label("Remove from the scene").click();
    settle(&mut h);
    let scene = &h.state().session.scene.as_ref().expect("a scene").scene;
    assert!(scene.object_by_name("wall-left").is_none());
    assert!(scene.object_by_name("wall-right").is_some());
    // Start and goal stay, and the path is planned again on the edited
    // scene: the library's plan there (the oracle), no longer than before.
    assert_eq!(
        (h.state().session.start, h.state().session.goal),
        (start, goal)
    );
    let after = h.state().current_plan().cloned().expect("planned again");
    let edited = viewer::demo::demo_scene()
        .edited(&[octree_core::SceneEdit::Remove("wall-left".into())])
        .unwrap();
    let character = h.state().character().unwrap().clone();
    let expected = with_library_model_on(edited, &character, |_, model| {
        model
            .plan(
                start.unwrap(),
                goal.unwrap(),
                &h.state().settings.search.options(),
            )
            .expect("a plan")
    });
    assert_same_plan(&after, &expected);
    // The wall stood in the straight line's way: the new path is shorter,
    // so it was not planned on the old scene.
    let (a, b) = (after.length.unwrap(), before.length.unwrap());
    assert!(a < b - 1e-3, "{a} vs {b}");
    // An object the list no longer has cannot be removed again.
    assert_eq!(h.query_all_by_label("wall-left").count(), 0);
}
