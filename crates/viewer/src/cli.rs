//! The command line (DESIGN section 5): `viewer [SCENE]` opens the window;
//! with `--screenshot` one frame is rendered off screen and written as a
//! PNG. Bad input: one `error: ...` line on stderr and exit status 2.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::{Parser, ValueEnum};
use octree_core::UpAxis;
use planner::Endpoint;

use crate::gpu::AdapterChoice;
use crate::screenshot::{self, ScreenshotOptions};

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Up {
    Y,
    Z,
}

impl From<Up> for UpAxis {
    fn from(up: Up) -> Self {
        match up {
            Up::Y => Self::Y,
            Up::Z => Self::Z,
        }
    }
}

/// The viewer's arguments.
#[derive(Debug, Parser)]
#[command(
    name = "viewer",
    version,
    about = "View octree scene models and planned paths",
    allow_negative_numbers = true
)]
#[expect(clippy::struct_excessive_bools, reason = "command-line switches")]
pub struct Args {
    /// A .gltf, .glb or .obj file (default: the bundled paper scene 2).
    pub scene: Option<PathBuf>,
    /// Without a scene file, open the small generated demo scene instead.
    #[arg(long, conflicts_with = "scene")]
    pub demo: bool,
    /// Which axis of the file points up (`z` maps (x, y, z) to (x, z, -y)).
    #[arg(long, value_enum, default_value = "y")]
    up: Up,
    /// The character to plan for (a name in the profile file).
    #[arg(long)]
    pub character: Option<String>,
    /// Character profiles (TOML; default: assets/characters.toml).
    #[arg(long)]
    pub profiles: Option<PathBuf>,
    /// Start: X,Y,Z in the scene's frame, or a marker name.
    #[arg(long, allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Goal: X,Y,Z or a marker name.
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Render one frame off screen to this PNG and exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Screenshot size, `WIDTHxHEIGHT` pixels.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Draw the character's octree leaves in the screenshot.
    #[arg(long)]
    pub octree_layer: bool,
    /// Octree boxes drawn at most (every k-th leaf beyond it).
    #[arg(long, default_value_t = crate::draw_data::MAX_BOXES)]
    pub max_boxes: usize,
    /// Draw the triangle-intersection contacts in the screenshot.
    #[arg(long)]
    pub contacts_layer: bool,
    /// Draw the paper's surface samples (spacing from the character's box)
    /// in the screenshot.
    #[arg(long)]
    pub samples_layer: bool,
    /// Walkers: draw the navigation mesh (`planner plan --navmesh`'s
    /// first) in the screenshot.
    #[arg(long)]
    pub navmesh_layer: bool,
    /// Flyers: octree levels below the 2/3 rule near geometry (as
    /// `planner plan --refine`).
    #[arg(long, default_value_t = planner::flight::DEFAULT_REFINE)]
    pub refine: u8,
    /// After the screenshot, render N more frames and print their median
    /// time.
    #[arg(long, default_value_t = 0)]
    pub frames: usize,
    /// Seconds the screenshot may wait for loading, building and planning.
    #[arg(long, default_value_t = 300)]
    pub timeout: u64,
    /// Use a software rasterizer (lavapipe) for the screenshot.
    #[arg(long)]
    pub software: bool,
}

/// `WIDTHxHEIGHT`.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{text:?} is not WIDTHxHEIGHT (e.g. 1280x720)");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        return Err(format!("{text:?}: each side must be 1 to 8192 pixels"));
    }
    Ok((w, h))
}

/// Parses the command line and runs the window or the screenshot.
#[must_use]
pub fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("bad arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("error: {first} (see viewer --help)");
            return ExitCode::from(2);
        }
    };
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn endpoint(what: &'static str, text: Option<&String>) -> Result<Option<Endpoint>, String> {
    text.map(|t| t.parse::<Endpoint>().map_err(|e| format!("{what}: {e}")))
        .transpose()
}

fn run(args: Args) -> Result<(), String> {
    let from = endpoint("--from", args.from.as_ref())?;
    let to = endpoint("--to", args.to.as_ref())?;
    let profiles = args
        .profiles
        .clone()
        .unwrap_or_else(crate::session::default_profiles_path);
    let Some(out) = args.screenshot.clone() else {
        return crate::app::run_window(crate::app::Startup {
            scene: args.scene,
            demo: args.demo,
            up: args.up.into(),
            character: args.character,
            profiles,
            from,
            to,
        });
    };
    let options = ScreenshotOptions {
        scene: args.scene,
        demo: args.demo,
        up: args.up.into(),
        out,
        width: args.size.0,
        height: args.size.1,
        character: args.character,
        from,
        to,
        profiles,
        octree_layer: args.octree_layer,
        max_boxes: args.max_boxes,
        contacts_layer: args.contacts_layer,
        samples_layer: args.samples_layer,
        navmesh_layer: args.navmesh_layer,
        refine: args.refine,
        bench_frames: args.frames,
        timeout: Duration::from_secs(args.timeout.max(1)),
        adapter: if args.software {
            AdapterChoice::Software
        } else {
            AdapterChoice::Default
        },
    };
    let report = screenshot::run(&options)?;
    for note in &report.prepared.notes {
        eprintln!("note: {note}");
    }
    eprintln!("{}", summary_line(&options, &report));
    if let Some(ms) = report.median_frame_ms {
        eprintln!(
            "frame: median {ms:.1} ms over {} frames at {}x{}",
            options.bench_frames, options.width, options.height
        );
    }
    Ok(())
}

/// The screenshot's one-line summary: the file, the adapter, the path and
/// what the layers drew.
fn summary_line(options: &ScreenshotOptions, report: &screenshot::ScreenshotReport) -> String {
    let mut line = format!(
        "wrote {} ({}x{}, {})",
        options.out.display(),
        options.width,
        options.height,
        report.adapter
    );
    if let Some(plan) = &report.prepared.plan {
        let _ = write!(
            line,
            "; path {} {}",
            plan.status,
            plan.length
                .map_or_else(|| "-".to_owned(), |l| format!("{l:.2} m"))
        );
    }
    if options.octree_layer {
        let _ = write!(
            line,
            "; {} of {} boxes drawn",
            report.prepared.frame.boxes.len(),
            report.prepared.boxes_matching
        );
    }
    if options.navmesh_layer {
        let _ = write!(
            line,
            "; navigation mesh {} lines",
            report.prepared.frame.navmesh.len()
        );
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("960x540"), Ok((960, 540)));
        assert!(parse_size("960").is_err());
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("axb").is_err());
    }
}
