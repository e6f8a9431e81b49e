//! `viewer SCENE --screenshot OUT.png`: one frame rendered off screen, no
//! window and no display. It ignores persisted settings, waits for build
//! and plan (giving up after a timeout), and frames the whole scene with
//! the camera of DESIGN section 6 ([`OrbitCamera::screenshot`]).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui_wgpu::wgpu;
use glam::DVec3;
use octree_core::{BuildLimits, Scene, TriangleParams, UpAxis};
use planner::octree_build::{BuildRequest, build_tree};
use planner::{Endpoint, PlanOutput};

use crate::camera::OrbitCamera;
use crate::draw_data::{self, BoxFilter, FrameData};
use crate::gpu::{AdapterChoice, Gpu};
use crate::render::{Layers, Renderer, Target, View};
use crate::session;

/// What to render.
#[derive(Clone, Debug)]
#[expect(clippy::struct_excessive_bools, reason = "command-line switches")]
pub struct ScreenshotOptions {
    /// The scene file; `None` is the bundled paper scene 2 (or the demo
    /// scene with `demo`).
    pub scene: Option<PathBuf>,
    /// Without a scene, render the small generated demo scene (the render
    /// tests do).
    pub demo: bool,
    /// Which axis of the file points up.
    pub up: UpAxis,
    /// The PNG to write.
    pub out: PathBuf,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// The character to plan for.
    pub character: Option<String>,
    /// Start (with `character`).
    pub from: Option<Endpoint>,
    /// Goal (with `character`).
    pub to: Option<Endpoint>,
    /// Character profiles.
    pub profiles: PathBuf,
    /// Draw the character's octree leaves (gray ones; see
    /// [`draw_data::MAX_BOXES`] for the cap).
    pub octree_layer: bool,
    /// Boxes drawn at most.
    pub max_boxes: usize,
    /// Draw the triangle-intersection contacts.
    pub contacts_layer: bool,
    /// Draw the paper's surface samples for the character's size.
    pub samples_layer: bool,
    /// Walkers: draw the navigation mesh (shown only: the path is the
    /// planner's default answer, as `planner plan` without `--navmesh`).
    pub navmesh_layer: bool,
    /// Flyers: levels below the 2/3 rule near geometry.
    pub refine: u8,
    /// Render this many more frames and report their median time.
    pub bench_frames: usize,
    /// How long loading, building and planning may take.
    pub timeout: Duration,
    /// Which GPU adapter to use.
    pub adapter: AdapterChoice,
}

/// The CPU side of a screenshot: what to draw and what the plan said.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The arrays to draw.
    pub frame: FrameData,
    /// Which layers to draw.
    pub layers: Layers,
    /// The plan, when one ran.
    pub plan: Option<PlanOutput>,
    /// Notes for the user (e.g. a role the planner cannot plan yet).
    pub notes: Vec<String>,
    /// Leaves that passed the box filter (drawn or not).
    pub boxes_matching: usize,
}

/// What a screenshot run reports.
#[derive(Clone, Debug)]
pub struct ScreenshotReport {
    /// The CPU side.
    pub prepared: Prepared,
    /// The adapter that rendered.
    pub adapter: String,
    /// Median frame time of the bench frames, milliseconds.
    pub median_frame_ms: Option<f64>,
}

/// Loads, builds and plans as `options` asks.
///
/// # Errors
/// Bad files, profiles, characters or endpoints, and failed builds: one
/// message each.
pub fn prepare(options: &ScreenshotOptions) -> Result<Prepared, String> {
    let scene = Arc::new(match &options.scene {
        Some(path) => session::load_scene(path, options.up, None)?,
        None if options.demo => crate::demo::demo_scene(),
        None => crate::demo::paper_scene()?,
    });
    let mut frame = FrameData::of_scene(&scene);
    let mut layers = Layers {
        boxes: options.octree_layer,
        contacts: options.contacts_layer,
        samples: options.samples_layer,
        navmesh: options.navmesh_layer,
        ..Layers::default()
    };
    let pool = planner::octree_build::pool(None).map_err(|e| e.to_string())?;
    let limits = BuildLimits::default();
    let drawn = if let Some(name) = &options.character {
        character_layers(options, name, &scene, &pool, &limits, &mut frame)?
    } else {
        check_without_character(options)?;
        CharacterLayers::default()
    };
    if options.contacts_layer {
        frame.contacts = contacts(&scene, &pool, &limits)?;
    }
    if frame.paths.is_empty() {
        layers.paths = false;
    }
    Ok(Prepared {
        frame,
        layers,
        plan: drawn.plan,
        notes: drawn.notes,
        boxes_matching: drawn.boxes_matching,
    })
}

/// What [`character_layers`] found besides the arrays it drew.
#[derive(Default)]
struct CharacterLayers {
    plan: Option<PlanOutput>,
    notes: Vec<String>,
    boxes_matching: usize,
}

/// The options that need `--character` when none is named.
fn check_without_character(options: &ScreenshotOptions) -> Result<(), String> {
    if options.from.is_some() || options.to.is_some() {
        return Err("--from and --to need --character".to_owned());
    }
    if options.octree_layer {
        return Err("--octree-layer needs --character (whose octree to draw)".to_owned());
    }
    if options.samples_layer {
        return Err("--samples-layer needs --character (the sample spacing)".to_owned());
    }
    if options.navmesh_layer {
        return Err("--navmesh-layer needs --character (a walker or crawler)".to_owned());
    }
    Ok(())
}

/// The start and goal of `options` on `scene` (scene frame), if asked.
fn endpoints(options: &ScreenshotOptions, scene: &Scene) -> Result<Option<(DVec3, DVec3)>, String> {
    let (f, t) = match (&options.from, &options.to) {
        (Some(f), Some(t)) => (f.resolve(scene), t.resolve(scene)),
        (None, None) => return Ok(None),
        _ => return Err("--from and --to go together".to_owned()),
    };
    Ok(Some((
        f.map_err(|e| format!("--from: {e}"))?,
        t.map_err(|e| format!("--to: {e}"))?,
    )))
}

/// Builds the character `name` and draws into `frame` what it asks for:
/// its octree leaves, its sample points, its navigation mesh, its path.
fn character_layers(
    options: &ScreenshotOptions,
    name: &str,
    scene: &Arc<Scene>,
    pool: &rayon::ThreadPool,
    limits: &BuildLimits,
    frame: &mut FrameData,
) -> Result<CharacterLayers, String> {
    let profiles = session::load_profiles(&options.profiles)?;
    let character = profiles.get(name).ok_or_else(|| {
        let names: Vec<&str> = profiles.names().collect();
        format!(
            "no character {name:?} in {}; characters: {}",
            options.profiles.display(),
            names.join(", ")
        )
    })?;
    let endpoints = endpoints(options, scene)?;
    let model =
        session::build_character(scene, options.up, character, options.refine, pool, limits)?;
    let mut drawn = CharacterLayers::default();
    if options.navmesh_layer {
        frame.navmesh = match character.role {
            planner::Role::Walk => navmesh_lines(scene, character)?,
            planner::Role::Crawl => crawl_mesh_lines(&model.planner, pool),
            planner::Role::Fly => {
                return Err(format!(
                    "--navmesh-layer: {name:?} flies (navigation meshes are for walkers and crawlers)"
                ));
            }
        };
    }
    drawn.notes.extend(model.note.clone());
    if options.octree_layer {
        // Over the cap, cells near the screenshot camera are drawn finer.
        let eye = screenshot_view(frame, options.width, options.height).eye;
        let selection = draw_data::select_boxes(
            model.tree(),
            &BoxFilter {
                cap: options.max_boxes,
                ..BoxFilter::default()
            },
            Some(eye),
        );
        drawn.boxes_matching = selection.matching;
        frame.boxes = selection.boxes;
    }
    if options.samples_layer {
        let samples = session::paper_samples(scene, character.largest_edge(), pool, limits)?;
        frame.samples = draw_data::sample_points(&samples).0;
    }
    let color = session::path_color_of(&profiles, name);
    if let Some((start, goal)) = endpoints {
        let output = model.plan(start, goal, &planner::PlanOptions::default())?;
        if output.waypoints.is_empty() {
            drawn.notes.push(format!(
                "no path: {}{}",
                output.status,
                output.reason.map(|r| format!(" ({r})")).unwrap_or_default()
            ));
        }
        frame.paths = draw_data::path_lines(&[session::path_draw(scene, &output, color)]);
        drawn.plan = Some(output);
    }
    Ok(drawn)
}

/// The lines of `walker`'s first navigation mesh over `scene` (the one
/// most of its `--navmesh` paths come from).
///
/// # Errors
/// A build that fails (Recast's pipeline gives up on some contours).
pub fn navmesh_lines(
    scene: &Scene,
    walker: &planner::Character,
) -> Result<Vec<draw_data::WideLine>, String> {
    let meshes = planner::navmesh::WalkerMeshes::build(scene, walker)
        .map_err(|e| format!("navigation mesh: {e}"))?;
    Ok(meshes
        .meshes
        .first()
        .map(draw_data::navmesh_lines)
        .unwrap_or_default())
}

/// The lines of a crawler's navigation mesh (built on `pool` over the
/// planner's surface graph; none for other roles).
#[must_use]
pub fn crawl_mesh_lines(
    planner: &planner::Planner,
    pool: &rayon::ThreadPool,
) -> Vec<draw_data::WideLine> {
    planner
        .surface_model()
        .and_then(|m| pool.install(|| m.build_crawl_mesh()))
        .map(|mesh| draw_data::crawl_mesh_lines(&mesh))
        .unwrap_or_default()
}

/// The contact lines of `scene` (through a triangle octree).
///
/// # Errors
/// A failed build.
pub fn contacts(
    scene: &Scene,
    pool: &rayon::ThreadPool,
    limits: &BuildLimits,
) -> Result<Vec<draw_data::WideLine>, String> {
    let request = BuildRequest::Triangles(TriangleParams::default());
    let (tree, _) = build_tree(scene, &request, pool, limits).map_err(|e| e.to_string())?;
    let found = pool.install(|| octree_core::object_contacts(scene, &tree, scene.eps()));
    Ok(draw_data::contact_lines(&found))
}

/// [`prepare`] on a worker thread, given up after `options.timeout`.
///
/// # Errors
/// As [`prepare`], or the timeout.
pub fn prepare_in_time(options: &ScreenshotOptions) -> Result<Prepared, String> {
    let (sender, receiver) = std::sync::mpsc::channel();
    let job = options.clone();
    std::thread::Builder::new()
        .name("viewer-screenshot".to_owned())
        .spawn(move || drop(sender.send(prepare(&job))))
        .map_err(|e| format!("cannot start the worker thread: {e}"))?;
    receiver.recv_timeout(options.timeout).map_err(|_| {
        format!(
            "loading, building and planning took longer than {} s (--timeout)",
            options.timeout.as_secs()
        )
    })?
}

/// The screenshot camera's view of `frame` for a `width` x `height` image.
#[must_use]
pub fn screenshot_view(frame: &FrameData, width: u32, height: u32) -> View {
    let aspect = width as f32 / height.max(1) as f32;
    let camera = OrbitCamera::screenshot(&frame.bounds, aspect);
    View {
        clip_from_world: camera.clip_from_world(aspect),
        eye: camera.eye(),
    }
}

/// Renders `frame` once and reads it back.
///
/// # Errors
/// When the GPU does not finish or the image cannot be read back.
pub fn render_image(
    gpu: &Gpu,
    frame: &FrameData,
    layers: &Layers,
    width: u32,
    height: u32,
) -> Result<image::RgbaImage, String> {
    let mut renderer = Renderer::new(&gpu.device);
    renderer.upload(&gpu.device, frame);
    let target = Target::new(&gpu.device, width, height);
    draw_once(
        gpu,
        &renderer,
        &target,
        &screenshot_view(frame, width, height),
        *layers,
    )?;
    target.read_rgba(&gpu.device, &gpu.queue, Duration::from_mins(1))
}

fn draw_once(
    gpu: &Gpu,
    renderer: &Renderer,
    target: &Target,
    view: &View,
    layers: Layers,
) -> Result<(), String> {
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
    renderer.draw(&gpu.queue, &mut encoder, target, view, &layers);
    let submission = gpu.queue.submit(std::iter::once(encoder.finish()));
    gpu.device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: Some(Duration::from_mins(1)),
        })
        .map(|_| ())
        .map_err(|e| format!("the GPU did not finish the frame: {e}"))
}

/// Median time of `frames` frames of `frame`, milliseconds, each from
/// recording to the GPU's finish (after one warm-up frame).
///
/// # Errors
/// When the GPU does not finish a frame.
pub fn bench(
    gpu: &Gpu,
    frame: &FrameData,
    layers: &Layers,
    width: u32,
    height: u32,
    frames: usize,
) -> Result<f64, String> {
    let mut renderer = Renderer::new(&gpu.device);
    renderer.upload(&gpu.device, frame);
    let target = Target::new(&gpu.device, width, height);
    let view = screenshot_view(frame, width, height);
    draw_once(gpu, &renderer, &target, &view, *layers)?;
    let mut times = Vec::with_capacity(frames);
    for _ in 0..frames.max(1) {
        let clock = Instant::now();
        draw_once(gpu, &renderer, &target, &view, *layers)?;
        times.push(clock.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// The whole screenshot: prepare, render, write the PNG, bench if asked.
///
/// # Errors
/// One message for anything that went wrong.
pub fn run(options: &ScreenshotOptions) -> Result<ScreenshotReport, String> {
    if options.width == 0 || options.height == 0 || options.width > 8192 || options.height > 8192 {
        return Err(format!(
            "--size {}x{}: each side must be 1 to 8192 pixels",
            options.width, options.height
        ));
    }
    let prepared = prepare_in_time(options)?;
    let gpu = Gpu::headless(options.adapter)?;
    let image = render_image(
        &gpu,
        &prepared.frame,
        &prepared.layers,
        options.width,
        options.height,
    )?;
    image
        .save_with_format(&options.out, image::ImageFormat::Png)
        .map_err(|e| format!("{}: cannot write: {e}", options.out.display()))?;
    let median_frame_ms = if options.bench_frames > 0 {
        Some(bench(
            &gpu,
            &prepared.frame,
            &prepared.layers,
            options.width,
            options.height,
            options.bench_frames,
        )?)
    } else {
        None
    };
    Ok(ScreenshotReport {
        prepared,
        adapter: format!("{} ({:?})", gpu.info.name, gpu.info.backend),
        median_frame_ms,
    })
}
