//! Writes the paper's two scenes: `cargo run -p tests --bin paper-scenes
//! [FOLDER]` (default `assets/scenes` of the workspace).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let folder = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scenes"),
        PathBuf::from,
    );
    if let Err(e) = std::fs::create_dir_all(&folder) {
        eprintln!("error: {}: {e}", folder.display());
        return ExitCode::from(2);
    }
    for (name, scene) in [
        ("paper_scene1.glb", tests::paper::scene1()),
        ("paper_scene2.glb", tests::paper::scene2()),
    ] {
        let path = folder.join(name);
        if let Err(e) = std::fs::write(&path, scene.to_glb()) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::from(2);
        }
        // A report on stderr: stdout stays empty.
        eprintln!(
            "{}: {} objects, {} triangles, {} markers",
            path.display(),
            scene.objects.len(),
            scene.triangle_count(),
            scene.markers.len()
        );
    }
    ExitCode::SUCCESS
}
