//! The tests' own answers: the planner library's plans on the demo scene
//! and camera rays written out from the camera's parameters (not the
//! viewer's ray code).

use std::sync::Arc;
use viewer::app::ViewerApp;

/// Runs `f` on the demo scene and the character built by the library, as
/// the viewer's worker and `planner plan` build it.
pub fn with_library_model<R>(
    character: &planner::Character,
    f: impl FnOnce(&octree_core::Scene, &viewer::session::CharacterModel) -> R,
) -> R {
    with_library_model_on(viewer::demo::demo_scene(), character, f)
}

/// [`with_library_model`] on `scene`.
pub fn with_library_model_on<R>(
    scene: octree_core::Scene,
    character: &planner::Character,
    f: impl FnOnce(&octree_core::Scene, &viewer::session::CharacterModel) -> R,
) -> R {
    let pool = planner::octree_build::pool(None).expect("a thread pool");
    let scene = Arc::new(scene);
    let model = viewer::session::build_character(
        &scene,
        octree_core::UpAxis::Y,
        character,
        planner::flight::DEFAULT_REFINE,
        &pool,
        &octree_core::BuildLimits::default(),
    )
    .expect("the character builds");
    f(&scene, &model)
}

/// What the planner itself gives on the demo scene from S to T: leaves of
/// the character's octree and the plan (the oracle of the edit test).
pub fn library_plan(
    character: &planner::Character,
    options: &planner::PlanOptions,
) -> (usize, planner::PlanOutput) {
    with_library_model(character, |scene, model| {
        let at = |m: &str| scene.to_world(scene.marker(m).expect("demo markers").position);
        let plan = model.plan(at("S"), at("T"), options).expect("a plan");
        (model.tree().leaf_count(), plan)
    })
}

pub fn assert_same_plan(a: &planner::PlanOutput, b: &planner::PlanOutput) {
    assert_eq!((a.status, a.waypoints.len()), (b.status, b.waypoints.len()));
    let (la, lb) = (a.length.expect("a path"), b.length.expect("a path"));
    assert!((la - lb).abs() < 1e-9, "{la} vs {lb}");
}

/// The ray through `pixel` of the view, scene frame, in `f64` from the
/// camera's parameters (a pinhole written out here, not the viewer's ray
/// code): the eye and a direction (not unit).
pub fn test_ray(
    app: &ViewerApp,
    view: egui::Rect,
    pixel: egui::Pos2,
) -> (glam::DVec3, glam::DVec3) {
    let scene = &app.session.scene.as_ref().expect("a scene").scene;
    let c = app.ui.camera;
    let (az, el) = (f64::from(c.azimuth_rad), f64::from(c.elevation_rad));
    let back = glam::DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
    let eye = scene.to_world(c.target) + back * f64::from(c.distance);
    let forward = -back;
    let right = forward.cross(glam::DVec3::Y).normalize();
    let up = right.cross(forward);
    let tan_half_y = (f64::from(c.fov_y_rad) / 2.0).tan();
    let aspect = f64::from(view.width()) / f64::from(view.height());
    let ndc_x = f64::from(pixel.x - view.min.x) / f64::from(view.width()) * 2.0 - 1.0;
    let ndc_y = 1.0 - f64::from(pixel.y - view.min.y) / f64::from(view.height()) * 2.0;
    let dir = forward + right * (ndc_x * tan_half_y * aspect) + up * (ndc_y * tan_half_y);
    (eye, dir)
}

/// What the planner library gives for `start` to `goal` (scene frame) on
/// the demo scene, as `planner plan --from X,Y,Z --to X,Y,Z` runs it.
pub fn library_plan_between(
    character: &planner::Character,
    options: &planner::PlanOptions,
    start: glam::DVec3,
    goal: glam::DVec3,
) -> planner::PlanOutput {
    with_library_model(character, |_, model| {
        model.plan(start, goal, options).expect("a plan")
    })
}

/// Two ground pixels, one either side of the wall (x = -1..1), whose
/// ground points (y = 0, hit by the test's own ray) are visible and at
/// least 2 m from every other object's footprint: each pixel and its
/// ground point.
pub fn ground_clicks_either_side_of_the_wall(app: &ViewerApp) -> Vec<(egui::Pos2, glam::DVec3)> {
    let view = app.viewport_rect().expect("the 3D view is laid out");
    let scene = &app.session.scene.as_ref().expect("a scene").scene;
    let clear = |p: glam::DVec3| {
        scene.objects().iter().skip(1).all(|o| {
            let b = o.bounds.expect("object bounds");
            let (lo, hi) = (scene.to_world(b.min), scene.to_world(b.max));
            let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
            let dz = (lo.z - p.z).max(p.z - hi.z).max(0.0);
            dx.hypot(dz) > 2.0
        }) && p.x.abs() < 10.0
            && p.z.abs() < 6.0
    };
    let mut clicks = Vec::new();
    for want_left in [true, false] {
        let found = (0..24)
            .flat_map(|i| (0..16).map(move |j| (i, j)))
            .find_map(|(i, j)| {
                let at = view.min
                    + egui::vec2(
                        view.width() * (i as f32 + 0.5) / 24.0,
                        view.height() * (j as f32 + 0.5) / 16.0,
                    );
                let ground = expected_ground_pick(app, view, at)?;
                let (o, d) = test_ray(app, view, at);
                let hit = o + d * (-o.y / d.y);
                (clear(hit) && (hit.x < -3.0) == want_left && hit.x.abs() > 3.0).then(|| {
                    assert!(ground.distance(hit) < 0.05, "{ground} vs {hit}");
                    (at, hit)
                })
            })
            .expect("a clear ground pixel on each side of the wall");
        clicks.push(found);
    }
    clicks
}

/// Where the ray through `pixel` of the view meets the demo scene's ground
/// top (y = 0, scene frame), from the camera's own matrices inverted here
/// (not the viewer's ray code); `None` when it misses the ground or an
/// object box is in front.
pub fn expected_ground_pick(
    app: &ViewerApp,
    view: egui::Rect,
    pixel: egui::Pos2,
) -> Option<glam::DVec3> {
    let scene = &app.session.scene.as_ref()?.scene;
    let aspect = view.width() / view.height();
    let inverse = app.ui.camera.clip_from_world(aspect).inverse();
    let ndc = glam::Vec2::new(
        (pixel.x - view.min.x) / view.width() * 2.0 - 1.0,
        1.0 - (pixel.y - view.min.y) / view.height() * 2.0,
    );
    let near = inverse.project_point3(ndc.extend(0.0)).as_dvec3();
    let far = inverse.project_point3(ndc.extend(1.0)).as_dvec3();
    let (o, d) = (scene.to_world(near.as_vec3()), far - near);
    let t = -o.y / d.y;
    let hit = o + d * t;
    if !(t > 0.0 && hit.x.abs() < 11.9 && hit.z.abs() < 7.9) {
        return None;
    }
    // Every object but the ground: nothing in front of the hit (slab test).
    for object in scene.objects().iter().skip(1) {
        let b = object.bounds?;
        let (lo, hi) = (
            scene.to_world(b.min) - glam::DVec3::splat(0.05),
            scene.to_world(b.max) + glam::DVec3::splat(0.05),
        );
        let (mut t0, mut t1) = (0.0f64, t);
        for k in 0..3 {
            let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        if t0 <= t1 {
            return None;
        }
    }
    Some(hit)
}
