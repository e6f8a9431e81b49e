//! The checker on generated scenes, one defect each, named exactly: a
//! slope limit below a ramp, a body taller than the clearance, a link
//! higher than the step, a crawler down the buried part of a trunk, a path
//! touching a forbidden object, a walker under a ceiling or in a gap lower
//! than its lift, a path inside a closed object; and a crawler that goes
//! round a trunk, not through it.

use std::sync::Arc;

use super::*;

#[test]
fn a_slope_limit_below_the_ramp_fails() {
    let (ramp, h) = ramp_scene();
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let who = walker(0.2, 0.5, 0.1, 30.0);
    let p = planner(&ramp, &who, &pool);
    let path = found(&ramp, &p, [-3.0, 0.0, -1.0], [7.0, h, 1.0]);
    let mut flat = who.clone();
    flat.max_slope_rad = 19f32.to_radians();
    let checker = Checker::new(&ramp, &flat);
    let first = path
        .faces
        .iter()
        .position(|&f| checker.object(f) == "ramp")
        .unwrap();
    let e = checker.check(&path).unwrap_err();
    let PathError::TooSteep {
        waypoint,
        slope_deg,
        max_deg,
        ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!(waypoint, first);
    assert!(
        (slope_deg - 20.0).abs() < 1e-3 && (max_deg - 19.0).abs() < 1e-3,
        "{e:?}"
    );
    mutants_fail(&ramp, &who, &path);
}

#[test]
fn a_body_taller_than_the_clearance_fails() {
    let slab = Arc::new(slab_scene(0.5));
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let slab_id = slab.object_by_name("slab").unwrap();
    for short in [walker(0.15, 0.3, 0.1, 30.0), crawler(0.25)] {
        let p = planner(&slab, &short, &pool);
        let path = found(&slab, &p, [-4.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
        let mut tall = short.clone();
        tall.size.y = 0.6;
        let e = Checker::new(&slab, &tall).check(&path).unwrap_err();
        let triangle = match e {
            PathError::BodyCollision { triangle, .. } if short.role == Role::Walk => triangle,
            PathError::MarkerCrossing {
                triangle, marker, ..
            } if short.role == Role::Crawl => {
                // The head (0.6) and middle (0.3) pass 0.5; the head first.
                assert!(marker >= 1, "{e:?}");
                triangle
            }
            e => panic!("{e:?}"),
        };
        assert_eq!(slab.triangle_objects()[triangle as usize], slab_id);
        // A hair under the clearance passes.
        tall.size.y = 0.45;
        Checker::new(&slab, &tall).check(&path).unwrap();
    }
}

#[test]
fn a_link_higher_than_the_step_fails() {
    let (stairs, top) = stairs_scene();
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let who = walker(0.15, 0.3, 0.1, 30.0);
    let p = planner(&stairs, &who, &pool);
    let path = found(&stairs, &p, [-2.0, 0.0, 0.0], [6.0, top, 0.0]);
    let first = path.links.iter().position(|&l| l).unwrap();
    let mut low = who.clone();
    low.max_step = 0.05;
    let e = Checker::new(&stairs, &low).check(&path).unwrap_err();
    let PathError::LinkTooHigh {
        segment,
        rise,
        max_step,
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!(segment, first);
    assert!(
        (rise - 0.08).abs() < 1e-4 && (max_step - 0.05).abs() < 1e-6,
        "{e:?}"
    );
    // The same step with its link flag dropped is a move off its face.
    let mut no_link = path.clone();
    no_link.links[first] = false;
    let e = Checker::new(&stairs, &who).check(&no_link).unwrap_err();
    assert!(
        matches!(e, PathError::LeavesFace { segment, .. } if segment == first),
        "{e:?}"
    );
    mutants_fail(&stairs, &who, &path);
}

#[test]
fn a_crawler_down_the_buried_part_of_a_trunk_fails() {
    let scene = Arc::new(trunk_scene());
    let who = crawler(0.25);
    let checker = Checker::new(&scene, &who);
    let local = |p: [f64; 3]| scene.to_local(DVec3::from(p));
    let ground = (0..scene.triangles().len() as u32)
        .find(|&t| {
            checker.object(t) == "ground"
                && checker.distance_to_face(local([-3.0, 0.0, 0.0]), t) < 1e-6
        })
        .unwrap();
    let wall = (0..scene.triangles().len() as u32)
        .find(|&t| {
            checker.object(t) == "trunk"
                && checker.normal(t).x < -0.99
                && checker.distance_to_face(local([-0.5, 0.0, 0.0]), t) < 1e-6
                && checker.distance_to_face(local([-0.5, -0.5, 0.0]), t) < 1e-6
                && checker.distance_to_face(local([-0.5, 0.5, 0.0]), t) < 1e-6
        })
        .unwrap();
    let path = |end_y: f64| {
        let waypoints = vec![
            local([-3.0, 0.0, 0.0]),
            local([-0.5, 0.0, 0.0]),
            local([-0.5, end_y, 0.0]),
        ];
        SurfacePath {
            status: Status::Found,
            reason: None,
            length: Some(2.5 + end_y.abs()),
            faces: vec![ground, ground, wall],
            links: vec![false; 3],
            waypoints,
            start_snap: 0.0,
            goal_snap: 0.0,
            expanded: 0,
            tests: 0,
            plan_ms: 0.0,
        }
    };
    checker.check(&path(0.5)).unwrap();
    let e = checker.check(&path(-0.5)).unwrap_err();
    let PathError::MarkerCrossing {
        segment,
        marker,
        triangle,
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!((segment, marker), (2, 0), "{e:?}");
    assert_eq!(checker.object(triangle), "ground");
}

#[test]
fn a_path_touching_a_forbidden_object_is_found() {
    // The bank's edge is the river's edge: a walk along it touches the
    // river without standing on one of its faces.
    let scene = Arc::new(river_scene());
    let mut who = crawler(0.25);
    who.forbidden = vec!["river".into()];
    let checker = Checker::new(&scene, &who);
    let local = |p: [f64; 3]| scene.to_local(DVec3::from(p));
    let bank = |p: Vec3| {
        (0..scene.triangles().len() as u32)
            .find(|&t| checker.object(t) == "bank-a" && checker.distance_to_face(p, t) < 1e-6)
            .unwrap()
    };
    let (a, b) = (local([-1.0, 0.0, -8.0]), local([-1.0, 0.0, -2.0]));
    let c = local([-3.0, 0.0, -2.0]);
    let path = |w: Vec<Vec3>| SurfacePath {
        status: Status::Found,
        reason: None,
        length: Some(w.windows(2).map(|p| f64::from(p[0].distance(p[1]))).sum()),
        faces: w.iter().map(|&p| bank(p)).collect(),
        links: vec![false; w.len()],
        waypoints: w,
        start_snap: 0.0,
        goal_snap: 0.0,
        expanded: 0,
        tests: 0,
        plan_ms: 0.0,
    };
    let along = path(vec![c, a, b]);
    checker.check(&along).unwrap();
    let e = checker.touching_forbidden(&along).unwrap();
    let PathError::TouchesForbidden {
        segment, object, ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!((segment, object.as_str()), (1, "river"));
    // 1 cm inland it does not.
    let inland = |p: Vec3| p - Vec3::X * 0.01;
    let inland = path(vec![c, inland(a), inland(b)]);
    assert_eq!(checker.touching_forbidden(&inland), None);
}

/// A manual path over `faces` of `scene` through `points` (world frame).
fn manual(scene: &Scene, checker: &Checker, points: &[[f64; 3]], object: &str) -> SurfacePath {
    let waypoints: Vec<Vec3> = points
        .iter()
        .map(|&p| scene.to_local(DVec3::from(p)))
        .collect();
    let face = |p: Vec3| {
        (0..scene.triangles().len() as u32)
            .find(|&t| checker.object(t) == object && checker.distance_to_face(p, t) < 1e-6)
            .unwrap_or_else(|| panic!("no face of {object} at {p}"))
    };
    // Each move's face holds both its ends.
    let mut faces = vec![face(waypoints[0])];
    for w in waypoints.windows(2) {
        let f = (0..scene.triangles().len() as u32)
            .find(|&t| {
                checker.object(t) == object
                    && checker.distance_to_face(w[0], t) < 1e-6
                    && checker.distance_to_face(w[1], t) < 1e-6
            })
            .unwrap_or_else(|| panic!("no face of {object} holds {} and {}", w[0], w[1]));
        faces.push(f);
    }
    SurfacePath {
        status: Status::Found,
        reason: None,
        length: Some(
            waypoints
                .windows(2)
                .map(|p| f64::from(p[0].distance(p[1])))
                .sum(),
        ),
        faces,
        links: vec![false; waypoints.len()],
        waypoints,
        start_snap: 0.0,
        goal_snap: 0.0,
        expanded: 0,
        tests: 0,
        plan_ms: 0.0,
    }
}

#[test]
fn a_walker_under_a_ceiling_lower_than_its_lift_fails() {
    // A sheet facing down 0.1 over the floor: below the lifted box's bottom
    // (0.12), so only the centre column meets it.
    let mut b = SceneBuilder::new("sheet", UpAxis::Y);
    floor(&mut b, "floor", [-6.0, 6.0], 0.0, [-2.0, 2.0]);
    quad(
        &mut b,
        "sheet",
        [
            [-1.0, 0.1, -2.0],
            [1.0, 0.1, -2.0],
            [1.0, 0.1, 2.0],
            [-1.0, 0.1, 2.0],
        ],
    );
    let scene = Arc::new(b.build().unwrap());
    let who = walker(0.15, 0.3, 0.1, 30.0);
    let checker = Checker::new(&scene, &who);
    assert!(checker.derived().lift > 0.12);
    // Along z = 0.1, over the floor's diagonal (z = x / 3) at x = 0.3.
    let path = manual(
        &scene,
        &checker,
        &[[-4.0, 0.0, 0.1], [0.3, 0.0, 0.1], [4.0, 0.0, 0.1]],
        "floor",
    );
    let e = checker.check(&path).unwrap_err();
    let PathError::Headroom { segment, triangle } = e else {
        panic!("{e:?}")
    };
    assert_eq!((segment, checker.object(triangle)), (1, "sheet"));
    // Up to just short of the sheet it passes.
    let path = manual(
        &scene,
        &checker,
        &[[-4.0, 0.0, 0.1], [-1.2, 0.0, 0.1]],
        "floor",
    );
    checker.check(&path).unwrap();
}

#[test]
fn a_walker_in_a_gap_lower_than_its_lift_fails() {
    // Under a slab 0.1 over the floor the lifted box is inside the slab
    // and meets none of its faces.
    let scene = Arc::new(slab_scene(0.1));
    let who = walker(0.15, 0.3, 0.1, 30.0);
    let checker = Checker::new(&scene, &who);
    let path = manual(
        &scene,
        &checker,
        &[[-0.5, 0.0, 0.2], [0.5, 0.0, 0.3]],
        "floor",
    );
    assert_eq!(
        checker.check(&path).unwrap_err(),
        PathError::InsideSolid {
            waypoint: 0,
            object: "slab".into()
        }
    );
}

#[test]
fn a_path_inside_a_closed_object_fails() {
    // The floor runs on through a rock standing in it.
    let mut b = SceneBuilder::new("rock", UpAxis::Y);
    floor(&mut b, "floor", [-6.0, 6.0], 0.0, [-1.0, 1.0]);
    b.add_box(
        "rock",
        DVec3::new(-1.0, -0.5, -0.5),
        DVec3::new(1.0, 2.0, 0.5),
    )
    .unwrap();
    let scene = Arc::new(b.build().unwrap());
    for who in [walker(0.15, 0.3, 0.1, 30.0), crawler(0.25)] {
        let checker = Checker::new(&scene, &who);
        assert!(checker.closed(scene.object_by_name("rock").unwrap().index()));
        assert!(!checker.closed(scene.object_by_name("floor").unwrap().index()));
        // The floor's diagonal is z = x / 6: these are on one triangle.
        let inside = manual(
            &scene,
            &checker,
            &[[-0.5, 0.0, 0.2], [0.5, 0.0, 0.3]],
            "floor",
        );
        assert_eq!(
            checker.check(&inside).unwrap_err(),
            PathError::InsideSolid {
                waypoint: 0,
                object: "rock".into()
            }
        );
        // In at one side and out at the other, ends just outside (the
        // crawler's markers only touch the rock's faces).
        let through = manual(
            &scene,
            &checker,
            &[[-1.0001, 0.0, 0.3], [1.0001, 0.0, 0.3]],
            "floor",
        );
        let e = checker.check(&through).unwrap_err();
        assert_eq!(
            e,
            PathError::ThroughSolid {
                segment: 1,
                object: "rock".into()
            }
        );
        // Out in the open both pass.
        let open = manual(
            &scene,
            &checker,
            &[[-4.0, 0.0, 0.2], [-3.0, 0.0, -0.2]],
            "floor",
        );
        checker.check(&open).unwrap();
    }
}

/// Paths round a trunk standing in the ground: the crawler's way from
/// the ground to the trunk's far side.
#[test]
fn a_crawler_goes_round_a_trunk_not_through_it() {
    let trunk = Arc::new(trunk_scene());
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let p = planner(&trunk, &crawler(0.25), &pool);
    let path = found(&trunk, &p, [-3.0, 0.0, 0.0], [0.5, 0.5, 0.0]);
    eprintln!("round the trunk: {:.4} m", path.length.unwrap());
}
