//! Scene importers: glTF 2.0 (`.gltf`, `.glb`) and Wavefront OBJ.
//!
//! Everything read from a file is checked here, before it reaches the rest
//! of the crate: the importers return a [`SceneError`] naming the file and
//! element instead of panicking, whatever the bytes.

mod gltf;
mod gltf_data;
mod obj;
mod triangulate;

use std::path::Path;

use crate::error::SceneError;
use crate::scene::{LoadOptions, Scene};

/// A scene file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// glTF 2.0, JSON or binary (GLB).
    Gltf,
    /// Wavefront OBJ.
    Obj,
}

impl Format {
    /// The format of `path` by extension, else by the first bytes.
    #[must_use]
    pub fn detect(path: &Path, bytes: &[u8]) -> Option<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("gltf" | "glb") => Some(Self::Gltf),
            Some("obj") => Some(Self::Obj),
            _ if bytes.starts_with(b"glTF") => Some(Self::Gltf),
            _ if bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{') => Some(Self::Gltf),
            _ => None,
        }
    }
}

/// Loads a scene file, choosing the importer by extension (or content).
/// External glTF buffers are read from the file's folder only.
///
/// # Errors
/// Any [`SceneError`]: unreadable file, unknown format, malformed content,
/// no triangles left after validation.
pub fn load(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Scene, SceneError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        what: "the scene file".to_owned(),
        source,
    })?;
    let folder = path.parent().map(|p| {
        if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        }
    });
    load_slice(&bytes, path, folder, options)
}

/// Loads a scene from bytes. `path` names the scene in errors and picks the
/// format; `folder` is where external glTF buffers may be read from (`None`
/// refuses every external buffer).
///
/// # Errors
/// As [`load`].
pub fn load_slice(
    bytes: &[u8],
    path: &Path,
    folder: Option<&Path>,
    options: &LoadOptions,
) -> Result<Scene, SceneError> {
    match Format::detect(path, bytes) {
        Some(Format::Gltf) => gltf::load(bytes, path, folder, options),
        Some(Format::Obj) => obj::load(bytes, path, options),
        None => Err(SceneError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
