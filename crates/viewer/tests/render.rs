//! Render tests of the 3D pass on the software adapter: what the viewer
//! draws is found in the image where the test's own camera maths puts it,
//! and is absent when its layer is off.

mod common;

use std::sync::Arc;

use common::{Mask, TestCamera, color_near, count_color, samples, software_gpu};
use glam::DVec3;
use octree_core::{BuildLimits, MortonKey, TriangleParams};
use planner::Endpoint;
use planner::octree_build::{BuildRequest, build_tree};
use viewer::draw_data::MAX_BOXES;
use viewer::gpu::AdapterChoice;
use viewer::palette;
use viewer::render::Layers;
use viewer::screenshot::{self, ScreenshotOptions};

const W: u32 = 640;
const H: u32 = 400;

fn options(octree: bool) -> ScreenshotOptions {
    let (character, from, to) = if octree {
        // The rabbit's triangle octree has a few hundred leaves in the
        // demo scene (the eagle's configuration-space octree, 145,000).
        ("rabbit", None, None)
    } else {
        (
            "eagle",
            Some(Endpoint::Marker("S".to_owned())),
            Some(Endpoint::Marker("T".to_owned())),
        )
    };
    ScreenshotOptions {
        scene: None,
        demo: true,
        up: octree_core::UpAxis::Y,
        out: std::env::temp_dir().join("unused.png"),
        width: W,
        height: H,
        character: Some(character.to_owned()),
        from,
        to,
        profiles: viewer::session::default_profiles_path(),
        octree_layer: octree,
        max_boxes: MAX_BOXES,
        contacts_layer: false,
        samples_layer: false,
        navmesh_layer: false,
        refine: planner::flight::DEFAULT_REFINE,
        bench_frames: 0,
        timeout: std::time::Duration::from_mins(2),
        adapter: AdapterChoice::Software,
    }
}

fn camera_of(scene: &octree_core::Scene) -> TestCamera {
    let b = scene.bounds();
    TestCamera::new(b.min.as_dvec3(), b.max.as_dvec3(), W, H)
}

/// Fraction of `points` with `color` within 2 px.
fn hit_ratio(image: &image::RgbaImage, points: &[(f64, f64)], color: [u8; 4]) -> f64 {
    let hits = points
        .iter()
        .filter(|&&(x, y)| color_near(image, x, y, 2, color))
        .count();
    hits as f64 / points.len().max(1) as f64
}

#[test]
fn the_path_is_drawn_where_the_test_projects_it() {
    let Some(gpu) = software_gpu("render path") else {
        return;
    };
    let prepared = screenshot::prepare(&options(false)).unwrap();
    let plan = prepared.plan.as_ref().expect("a plan ran");
    assert_eq!(plan.status, planner::Status::Found, "{plan:?}");
    assert!(plan.waypoints.len() >= 2);
    let scene = viewer::demo::demo_scene();
    let camera = camera_of(&scene);
    let color = palette::path_color(1); // eagle: the second profile name
    let mut points = Vec::new();
    let mut segments = Vec::new();
    for w in plan.waypoints.windows(2) {
        let a = scene.to_local(DVec3::from(w[0])).as_dvec3();
        let b = scene.to_local(DVec3::from(w[1])).as_dvec3();
        points.extend(samples(&camera, a, b, 2.0));
        segments.push((a, b));
    }
    assert!(points.len() > 50, "{} samples", points.len());
    let image = screenshot::render_image(&gpu, &prepared.frame, &prepared.layers, W, H).unwrap();
    let ratio = hit_ratio(&image, &points, color);
    eprintln!("path: {} samples, {:.1}% hit", points.len(), ratio * 100.0);
    assert!(
        ratio >= 0.9,
        "path colour near {:.1}% of samples",
        ratio * 100.0
    );
    // And the other way round: the path's pixels lie along the projection
    // (3 px wide: within 3 px of the centre line).
    let (share, pixels) = Mask::around(&camera, &segments, 3).share_of(&image, color);
    assert!(
        pixels > 100 && share >= 0.98,
        "{pixels} path pixels, {:.1}% near the projection",
        share * 100.0
    );

    let without = Layers {
        paths: false,
        ..prepared.layers
    };
    let image = screenshot::render_image(&gpu, &prepared.frame, &without, W, H).unwrap();
    assert_eq!(
        count_color(&image, color),
        0,
        "path colour without the path"
    );
    // The scene itself is there: mostly not background.
    let background = count_color(&image, palette::BACKGROUND);
    assert!(background < (W * H) as usize * 9 / 10);
}

/// The 12 edges of the box `min`..`max`.
fn box_edges(min: glam::Vec3, max: glam::Vec3) -> Vec<(DVec3, DVec3)> {
    let corner = |c: usize| {
        DVec3::new(
            if c & 1 == 0 { min.x } else { max.x }.into(),
            if c & 2 == 0 { min.y } else { max.y }.into(),
            if c & 4 == 0 { min.z } else { max.z }.into(),
        )
    };
    [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7),
        (0, 2),
        (1, 3),
        (4, 6),
        (5, 7),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ]
    .into_iter()
    .map(|(a, c)| (corner(a), corner(c)))
    .collect()
}

/// The octree boxes alone.
fn boxes_only() -> Layers {
    Layers {
        mesh: false,
        grid: false,
        boxes: true,
        contacts: false,
        samples: false,
        navmesh: false,
        paths: false,
    }
}

#[test]
fn octree_boxes_are_drawn_where_the_test_projects_them() {
    let Some(gpu) = software_gpu("render boxes") else {
        return;
    };
    let prepared = screenshot::prepare(&options(true)).unwrap();
    let scene = viewer::demo::demo_scene();
    // The test's own tree and boxes: the triangle octree walkers plan
    // over (planner's defaults), every gray leaf.
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let request = BuildRequest::Triangles(TriangleParams::default());
    let (tree, _) = build_tree(&scene, &request, &pool, &BuildLimits::default()).unwrap();
    let gray: Vec<MortonKey> = tree.gray_keys().collect();
    assert!(
        !gray.is_empty() && gray.len() <= MAX_BOXES,
        "{}",
        gray.len()
    );
    assert_eq!(prepared.frame.boxes.len(), gray.len());
    let camera = camera_of(&scene);
    let root = tree.root();
    let mut points = Vec::new();
    let mut segments = Vec::new();
    for &key in &gray {
        let b = root.cell_bounds(key);
        for (a, c) in box_edges(b.min, b.max) {
            points.extend(samples(&camera, a, c, 4.0));
            segments.push((a, c));
        }
    }
    assert!(points.len() > 100, "{} samples", points.len());
    let boxes_only = boxes_only();
    let image = screenshot::render_image(&gpu, &prepared.frame, &boxes_only, W, H).unwrap();
    let ratio = hit_ratio(&image, &points, palette::GRAY_LEAF);
    assert!(
        ratio >= 0.9,
        "box colour near {:.1}% of samples",
        ratio * 100.0
    );
    let (share, pixels) = Mask::around(&camera, &segments, 2).share_of(&image, palette::GRAY_LEAF);
    assert!(
        pixels > 100 && share >= 0.98,
        "{pixels} box pixels, {:.1}% near the projection",
        share * 100.0
    );

    let no_boxes = Layers {
        boxes: false,
        ..prepared.layers
    };
    let image = screenshot::render_image(&gpu, &prepared.frame, &no_boxes, W, H).unwrap();
    assert_eq!(count_color(&image, palette::GRAY_LEAF), 0);
    let with_scene =
        screenshot::render_image(&gpu, &prepared.frame, &prepared.layers, W, H).unwrap();
    assert!(count_color(&with_scene, palette::GRAY_LEAF) > 100);
}

#[test]
fn contacts_are_drawn_where_the_test_projects_them() {
    let Some(gpu) = software_gpu("render contacts") else {
        return;
    };
    let mut with_contacts = options(true);
    with_contacts.octree_layer = false;
    with_contacts.contacts_layer = true;
    let prepared = screenshot::prepare(&with_contacts).unwrap();
    let scene = viewer::demo::demo_scene();
    // The test's own contacts: the triangle pass over its own octree.
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let request = BuildRequest::Triangles(TriangleParams::default());
    let (tree, _) = build_tree(&scene, &request, &pool, &BuildLimits::default()).unwrap();
    let contacts = octree_core::object_contacts(&scene, &tree, scene.eps());
    let mut segments = Vec::new();
    for c in &contacts {
        match &c.shape {
            octree_core::predicates::TriangleContact::Segment([a, b]) => segments.push((*a, *b)),
            octree_core::predicates::TriangleContact::Coplanar(p) => {
                for (i, a) in p.iter().enumerate() {
                    segments.push((*a, p[(i + 1) % p.len()]));
                }
            }
        }
    }
    assert!(!segments.is_empty());
    let camera = camera_of(&scene);
    let contacts_only = Layers {
        mesh: false,
        grid: false,
        boxes: false,
        contacts: true,
        samples: false,
        navmesh: false,
        paths: false,
    };
    let image = screenshot::render_image(&gpu, &prepared.frame, &contacts_only, W, H).unwrap();
    let points: Vec<_> = segments
        .iter()
        .flat_map(|&(a, b)| samples(&camera, a, b, 3.0))
        .collect();
    let ratio = hit_ratio(&image, &points, palette::CONTACT);
    assert!(
        ratio >= 0.9,
        "contact colour near {:.1}% of samples",
        ratio * 100.0
    );
    let (share, pixels) = Mask::around(&camera, &segments, 2).share_of(&image, palette::CONTACT);
    assert!(
        pixels > 100 && share >= 0.98,
        "{pixels} contact pixels, {:.1}% near",
        share * 100.0
    );
    let off = Layers {
        contacts: false,
        ..prepared.layers
    };
    let image = screenshot::render_image(&gpu, &prepared.frame, &off, W, H).unwrap();
    assert_eq!(count_color(&image, palette::CONTACT), 0);
}

/// Segments to find on screen (scene frame).
type Segments<'a> = &'a [(DVec3, DVec3)];

/// Renders `prepared`'s navigation-mesh layer alone: each colour drawn
/// only near its own segments (borders, portals), and with `hits` on at
/// least that share of points sampled along them; with the layer off,
/// neither colour.
fn assert_navmesh_layer(
    gpu: &viewer::gpu::Gpu,
    prepared: &screenshot::Prepared,
    camera: &TestCamera,
    (borders, portals): (Segments<'_>, Segments<'_>),
    hits: Option<f64>,
) {
    let mesh_only = Layers {
        mesh: false,
        grid: false,
        boxes: false,
        contacts: false,
        samples: false,
        navmesh: true,
        paths: false,
    };
    let image = screenshot::render_image(gpu, &prepared.frame, &mesh_only, W, H)
        .unwrap_or_else(|e| panic!("{e}"));
    for (segments, color, what) in [
        (borders, palette::NAVMESH, "border"),
        (portals, palette::NAVMESH_PORTAL, "portal"),
    ] {
        if let Some(least) = hits {
            let points: Vec<_> = segments
                .iter()
                .flat_map(|&(a, b)| samples(camera, a, b, 3.0))
                .collect();
            let ratio = hit_ratio(&image, &points, color);
            assert!(
                ratio >= least,
                "{what} colour near {:.1}% of samples",
                ratio * 100.0
            );
        }
        let (share, pixels) = Mask::around(camera, segments, 2).share_of(&image, color);
        assert!(
            pixels > 100 && share >= 0.98,
            "{pixels} {what} pixels, {:.1}% near",
            share * 100.0
        );
    }
    let off = Layers {
        navmesh: false,
        ..prepared.layers
    };
    let image = screenshot::render_image(gpu, &prepared.frame, &off, W, H)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(count_color(&image, palette::NAVMESH), 0);
    assert_eq!(count_color(&image, palette::NAVMESH_PORTAL), 0);
}

#[test]
fn the_navigation_mesh_is_drawn_where_the_test_projects_it() {
    let Some(gpu) = software_gpu("render navmesh") else {
        return;
    };
    let mut with_mesh = options(true);
    with_mesh.octree_layer = false;
    with_mesh.navmesh_layer = true;
    let prepared = screenshot::prepare(&with_mesh).unwrap();
    assert!(prepared.layers.navmesh);
    // The test's own mesh: the rabbit's first, built here.
    let scene = viewer::demo::demo_scene();
    let profiles = planner::Profiles::load(viewer::session::default_profiles_path()).unwrap();
    let rabbit = profiles.get("rabbit").unwrap();
    let meshes = planner::navmesh::WalkerMeshes::build(&scene, rabbit).unwrap();
    let mesh = &meshes.meshes[0];
    let (mut borders, mut portals) = (Vec::new(), Vec::new());
    for p in 0..mesh.polygon_count() {
        let corners: Vec<DVec3> = mesh.polygon(p).map(glam::Vec3::as_dvec3).collect();
        for (k, across) in mesh.neighbours(p).enumerate() {
            let edge = (corners[k], corners[(k + 1) % corners.len()]);
            if across.is_some() {
                portals.push(edge);
            } else {
                borders.push(edge);
            }
        }
    }
    assert!(
        borders.len() > 10 && portals.len() > 10,
        "{} {}",
        borders.len(),
        portals.len()
    );
    assert_navmesh_layer(
        &gpu,
        &prepared,
        &camera_of(&scene),
        (&borders, &portals),
        Some(0.9),
    );
}

#[test]
fn a_crawlers_navigation_mesh_is_drawn_where_the_test_projects_it() {
    let Some(gpu) = software_gpu("render crawler navmesh") else {
        return;
    };
    let mut with_mesh = options(true);
    with_mesh.octree_layer = false;
    with_mesh.navmesh_layer = true;
    with_mesh.character = Some("squirrel".to_owned());
    let prepared = screenshot::prepare(&with_mesh).unwrap();
    assert!(prepared.layers.navmesh);
    // The test's own mesh: the squirrel's, over its surface graph.
    let scene = Arc::new(viewer::demo::demo_scene());
    let profiles = planner::Profiles::load(viewer::session::default_profiles_path()).unwrap();
    let squirrel = profiles.get("squirrel").unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let model = viewer::session::build_character(
        &scene,
        octree_core::UpAxis::Y,
        squirrel,
        planner::flight::DEFAULT_REFINE,
        &pool,
        &BuildLimits::default(),
    )
    .unwrap();
    let mesh = model
        .planner
        .surface_model()
        .unwrap()
        .build_crawl_mesh()
        .unwrap();
    let (borders, portals) = mesh.outline();
    let pairs = |s: &[[glam::Vec3; 2]]| -> Vec<(DVec3, DVec3)> {
        s.iter()
            .map(|[a, b]| (a.as_dvec3(), b.as_dvec3()))
            .collect()
    };
    let (borders, portals) = (pairs(&borders), pairs(&portals));
    assert!(borders.len() > 10 && portals.len() > 10);
    // Borders and portals overlap on screen (a portal over a wall seen
    // edge-on): each colour only near its own segments.
    assert_navmesh_layer(
        &gpu,
        &prepared,
        &camera_of(&scene),
        (&borders, &portals),
        None,
    );
}

#[test]
fn sample_points_are_drawn_where_the_test_projects_them() {
    let Some(gpu) = software_gpu("render samples") else {
        return;
    };
    let mut with_samples = options(false);
    with_samples.samples_layer = true;
    let prepared = screenshot::prepare(&with_samples).unwrap();
    let scene = viewer::demo::demo_scene();
    // The test's own samples: the paper's sampled build for the eagle's
    // largest edge (1 m).
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let params = octree_core::OccupancyParams {
        marking: octree_core::Marking::PaperSamples { spacing: None },
        ..octree_core::OccupancyParams::agent(1.0)
    };
    let (tree, _) = build_tree(
        &scene,
        &BuildRequest::Occupancy(params),
        &pool,
        &BuildLimits::default(),
    )
    .unwrap();
    let samples = tree.samples();
    assert!(samples.len() > 100 && samples.len() <= viewer::draw_data::MAX_SAMPLES);
    let camera = camera_of(&scene);
    let points: Vec<_> = samples
        .iter()
        .filter_map(|p| camera.project(p.as_dvec3()))
        .collect();
    let only = Layers {
        mesh: false,
        grid: false,
        boxes: false,
        contacts: false,
        samples: true,
        navmesh: false,
        paths: false,
    };
    let image = screenshot::render_image(&gpu, &prepared.frame, &only, W, H).unwrap();
    let ratio = hit_ratio(&image, &points, palette::SAMPLE);
    assert!(
        ratio >= 0.9,
        "sample colour near {:.1}% of samples",
        ratio * 100.0
    );
    let segments: Vec<_> = samples
        .iter()
        .map(|p| (p.as_dvec3(), p.as_dvec3()))
        .collect();
    let (share, pixels) = Mask::around(&camera, &segments, 2).share_of(&image, palette::SAMPLE);
    assert!(
        pixels > 100 && share >= 0.98,
        "{pixels} sample pixels, {:.1}% near",
        share * 100.0
    );
    let off = Layers {
        samples: false,
        ..prepared.layers
    };
    let image = screenshot::render_image(&gpu, &prepared.frame, &off, W, H).unwrap();
    assert_eq!(count_color(&image, palette::SAMPLE), 0);
}

/// The eagle's configuration-space octree over the cap (its gray leaves on
/// the demo scene, 1,000 boxes at most): the gray leaves are merged into
/// cells by how large they look from the screenshot camera, which cover
/// every gray leaf of the test's own build of that octree, are finer near
/// the camera than far from it, and are drawn where the test projects
/// them.
#[test]
fn an_octree_over_the_cap_is_drawn_merged_by_distance_to_the_camera() {
    let Some(gpu) = software_gpu("render merged boxes") else {
        return;
    };
    let cap = 1_000;
    let prepared = screenshot::prepare(&ScreenshotOptions {
        character: Some("eagle".to_owned()),
        from: None,
        to: None,
        max_boxes: cap,
        ..options(true)
    })
    .unwrap();
    let boxes = &prepared.frame.boxes;
    assert!(!boxes.is_empty() && boxes.len() <= cap, "{}", boxes.len());
    let scene = viewer::demo::demo_scene();
    let profiles = planner::Profiles::load(viewer::session::default_profiles_path()).unwrap();
    let eagle = profiles.get("eagle").unwrap();
    let pool = planner::octree_build::pool(Some(1)).unwrap();
    let request = BuildRequest::for_character(eagle, planner::flight::DEFAULT_REFINE);
    let (tree, _) = build_tree(&scene, &request, &pool, &BuildLimits::default()).unwrap();
    let gray: Vec<MortonKey> = tree.gray_keys().collect();
    assert!(gray.len() > cap, "{} gray leaves", gray.len());
    // Boxes of several sizes, the one nearest the camera no larger than
    // the farthest.
    let camera = camera_of(&scene);
    let eye = camera.eye().as_vec3();
    let distance = |b: &&viewer::draw_data::BoxInstance| {
        let min = glam::Vec3::from(b.min);
        eye.clamp(min, min + glam::Vec3::from(b.size)).distance(eye)
    };
    let near = boxes
        .iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .unwrap();
    let far = boxes
        .iter()
        .max_by(|a, b| distance(a).total_cmp(&distance(b)))
        .unwrap();
    assert!(near.size[0] < far.size[0], "{near:?} {far:?}");
    let root = tree.root();
    let inside = |c: glam::Vec3, b: &viewer::draw_data::BoxInstance| {
        (0..3).all(|i| c[i] >= b.min[i] && c[i] <= b.min[i] + b.size[i])
    };
    for key in gray {
        let c = root.cell_bounds(key).center();
        assert!(boxes.iter().any(|b| inside(c, b)), "{key:?} not covered");
    }
    let mut segments = Vec::new();
    for b in boxes {
        let min = glam::Vec3::from(b.min);
        segments.extend(box_edges(min, min + glam::Vec3::from(b.size)));
    }
    let boxes_only = boxes_only();
    let image = screenshot::render_image(&gpu, &prepared.frame, &boxes_only, W, H).unwrap();
    let (share, pixels) = Mask::around(&camera, &segments, 2).share_of(&image, palette::GRAY_LEAF);
    assert!(
        pixels > 100 && share >= 0.98,
        "{pixels} box pixels, {:.1}% near the projection",
        share * 100.0
    );
}
