//! Scene edits from a TOML file (`planner plan|batch --edits FILE.toml`):
//! `[[edit]]` entries, each one of `remove = "NAME"`, `add = "FILE"` (a
//! scene file, relative to the edits file, with an optional `name`) or
//! `move = "NAME"`, with an optional `translation` (metres, scene frame),
//! `rotation` (a unit quaternion x, y, z, w, as in glTF) and `scale` for
//! `add` and `move`:
//!
//! ```toml
//! [[edit]]
//! remove = "door"
//!
//! [[edit]]
//! add = "crate.glb"
//! name = "crate"
//! translation = [1.0, 0.0, 2.0]
//! rotation = [0.0, 0.0, 0.0, 1.0]
//!
//! [[edit]]
//! move = "car#2"
//! translation = [1.0, 0.0, 0.0]
//! ```
//!
//! [`SceneEdit`] says what each does to the scene; [`Scene::edited`]
//! applies them. Every bad entry is an [`EditsError`] naming the file,
//! the entry (counted from 1) and the key.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use octree_core::{EditError, LoadOptions, Placement, Scene, SceneEdit, SceneError};
use serde::Deserialize;

/// Why an edits file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum EditsError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}", path = path.display())]
    Io {
        /// The edits file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The TOML does not parse or has unknown or mistyped keys.
    #[error("{path}: {message}", path = path.display())]
    Toml {
        /// The edits file.
        path: PathBuf,
        /// The parser's message (with line and key), on one line.
        message: String,
    },
    /// An entry that is not an edit.
    #[error("{path}: edit {edit}: {key}: {message}", path = path.display())]
    Entry {
        /// The edits file.
        path: PathBuf,
        /// The entry, counted from 1.
        edit: usize,
        /// The key.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// An added scene file that does not load.
    #[error("{path}: edit {edit}: add: {source}", path = path.display())]
    Add {
        /// The edits file.
        path: PathBuf,
        /// The entry, counted from 1.
        edit: usize,
        /// The scene file's error (it names that file).
        #[source]
        source: Box<SceneError>,
    },
    /// An edit the scene cannot take (an unknown object, a name it has).
    #[error("{path}: {source}", path = path.display())]
    Apply {
        /// The edits file.
        path: PathBuf,
        /// Which edit and why.
        #[source]
        source: EditError,
    },
}

/// The file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    edit: Vec<RawEdit>,
}

/// One `[[edit]]` as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEdit {
    remove: Option<String>,
    add: Option<PathBuf>,
    #[serde(rename = "move")]
    move_: Option<String>,
    name: Option<String>,
    translation: Option<[f64; 3]>,
    rotation: Option<[f64; 4]>,
    scale: Option<[f64; 3]>,
}

/// The edits of the file at `path`, in order; the scenes `add` names are
/// loaded with `options` (the edited scene's up axis).
///
/// # Errors
/// [`EditsError`] for a file that cannot be read or parsed, an entry that
/// is not one edit with values in range, or an added scene that does not
/// load.
pub fn load_edits(path: &Path, options: &LoadOptions) -> Result<Vec<SceneEdit>, EditsError> {
    let text = std::fs::read_to_string(path).map_err(|source| EditsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_edits(
        &text,
        path,
        Some(path.parent().unwrap_or(Path::new("."))),
        options,
    )
}

/// Parses edits text; `path` names it in errors, `folder` is where `add`
/// files are read from (`None` refuses them).
///
/// # Errors
/// As [`load_edits`], and [`EditsError::Entry`] for an `add` without a
/// folder.
pub fn parse_edits(
    text: &str,
    path: &Path,
    folder: Option<&Path>,
    options: &LoadOptions,
) -> Result<Vec<SceneEdit>, EditsError> {
    let raw: RawFile = toml::from_str(text).map_err(|e| EditsError::Toml {
        path: path.to_path_buf(),
        message: e
            .to_string()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" "),
    })?;
    raw.edit
        .into_iter()
        .enumerate()
        .map(|(i, e)| edit(e, i + 1, path, folder, options))
        .collect()
}

/// Applies the edits of the file at `path` to `scene` (see [`load_edits`]
/// and [`Scene::edited`]): the edited scene and how many edits it took.
///
/// # Errors
/// As [`load_edits`], and [`EditsError::Apply`] for an edit the scene
/// cannot take.
pub fn apply_edits(
    scene: &Scene,
    path: &Path,
    options: &LoadOptions,
) -> Result<(Scene, usize), EditsError> {
    let edits = load_edits(path, options)?;
    let edited = scene.edited(&edits).map_err(|source| EditsError::Apply {
        path: path.to_path_buf(),
        source,
    })?;
    Ok((edited, edits.len()))
}

/// Entry `n` (from 1) as an edit.
fn edit(
    raw: RawEdit,
    n: usize,
    path: &Path,
    folder: Option<&Path>,
    options: &LoadOptions,
) -> Result<SceneEdit, EditsError> {
    let bad = |key: &'static str, message: String| EditsError::Entry {
        path: path.to_path_buf(),
        edit: n,
        key,
        message,
    };
    let verbs = [raw.remove.is_some(), raw.add.is_some(), raw.move_.is_some()];
    if verbs.iter().filter(|&&v| v).count() != 1 {
        return Err(bad(
            "edit",
            "give exactly one of remove, add or move".into(),
        ));
    }
    if raw.name.is_some() && raw.add.is_none() {
        return Err(bad("name", "only an add is named".into()));
    }
    let placed = raw.translation.is_some() || raw.rotation.is_some() || raw.scale.is_some();
    if let Some(name) = raw.remove {
        if placed {
            let key = if raw.translation.is_some() {
                "translation"
            } else if raw.rotation.is_some() {
                "rotation"
            } else {
                "scale"
            };
            return Err(bad(key, "a remove takes no transform".into()));
        }
        return Ok(SceneEdit::Remove(name));
    }
    let placement = Placement {
        translation: raw.translation.map_or(DVec3::ZERO, DVec3::from_array),
        rotation: raw.rotation.map_or(DQuat::IDENTITY, DQuat::from_array),
        scale: raw.scale.map_or(DVec3::ONE, DVec3::from_array),
    };
    if let Some((key, message)) = placement.fault() {
        return Err(bad(key, message));
    }
    if let Some(name) = raw.move_ {
        return Ok(SceneEdit::Move { name, placement });
    }
    let Some(folder) = folder else {
        return Err(bad("add", "scene files are not read here".into()));
    };
    let file = folder.join(raw.add.unwrap_or_default());
    let scene = octree_core::load(&file, options).map_err(|source| EditsError::Add {
        path: path.to_path_buf(),
        edit: n,
        source: Box::new(source),
    })?;
    Ok(SceneEdit::Add {
        scene: Box::new(scene),
        name: raw.name,
        placement,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `text` as `edits.toml` in a new folder with a one-box OBJ
    /// `crate.obj` beside it; the folder and the file's path.
    fn file(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let obj = "o crate\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";
        std::fs::write(dir.path().join("crate.obj"), obj).unwrap();
        let path = dir.path().join("edits.toml");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    fn error(text: &str) -> String {
        let (_dir, path) = file(text);
        load_edits(&path, &LoadOptions::default())
            .map(|_| ())
            .unwrap_err()
            .to_string()
            .replace(&path.display().to_string(), "FILE")
    }

    #[test]
    fn the_issues_example_reads_as_three_edits() {
        let (_dir, path) = file(
            "[[edit]]\nremove = \"door\"\n\n[[edit]]\nadd = \"crate.obj\"\nname = \"crate\"\n\
             translation = [1.0, 0.0, 2.0]\nrotation = [0.0, 0.0, 0.0, 1.0]\nscale = [1.0, 1.0, 1.0]\n\n\
             [[edit]]\nmove = \"car#2\"\ntranslation = [1.0, 0.0, 0.0]\n",
        );
        let edits = load_edits(&path, &LoadOptions::default()).unwrap();
        assert_eq!(edits.len(), 3);
        assert!(matches!(&edits[0], SceneEdit::Remove(n) if n == "door"));
        let SceneEdit::Add {
            scene,
            name,
            placement,
        } = &edits[1]
        else {
            panic!("{:?}", edits[1]);
        };
        assert_eq!(scene.triangles().len(), 2);
        assert_eq!(name.as_deref(), Some("crate"));
        assert_eq!(placement.translation, DVec3::new(1.0, 0.0, 2.0));
        let SceneEdit::Move { name, placement } = &edits[2] else {
            panic!("{:?}", edits[2]);
        };
        assert_eq!(name, "car#2");
        assert_eq!(placement.rotation, DQuat::IDENTITY);
        assert_eq!(placement.scale, DVec3::ONE);
    }

    #[test]
    fn bad_entries_name_the_entry_and_the_key() {
        assert_eq!(
            error("[[edit]]\nremove = \"a\"\n[[edit]]\nremove = \"b\"\nmove = \"c\"\n"),
            "FILE: edit 2: edit: give exactly one of remove, add or move"
        );
        assert_eq!(
            error("[[edit]]\nmove = \"a\"\nscale = [1.0, 0.0, 1.0]\n"),
            "FILE: edit 1: scale: [1, 0, 1] is not finite and non-zero"
        );
        assert!(
            error("[[edit]]\nmove = \"a\"\nrotation = [0.0, 0.0, 0.5, 0.5]\n")
                .starts_with("FILE: edit 1: rotation: ")
        );
        assert!(
            error("[[edit]]\nmove = \"a\"\ntranslation = [nan, 0.0, 0.0]\n")
                .starts_with("FILE: edit 1: translation: ")
        );
        assert_eq!(
            error("[[edit]]\nremove = \"a\"\nname = \"b\"\n"),
            "FILE: edit 1: name: only an add is named"
        );
        assert_eq!(
            error("[[edit]]\nremove = \"a\"\ntranslation = [1.0, 0.0, 0.0]\n"),
            "FILE: edit 1: translation: a remove takes no transform"
        );
        // Unknown keys and wrong types: the parser's message, with the key.
        let unknown = error("[[edit]]\nremove = \"a\"\nspin = 2\n");
        assert!(
            unknown.starts_with("FILE: ") && unknown.contains("spin"),
            "{unknown}"
        );
        let short = error("[[edit]]\nmove = \"a\"\ntranslation = [1.0, 2.0]\n");
        assert!(short.contains("translation"), "{short}");
        // A missing added file names the entry and the file.
        let missing = error("[[edit]]\nadd = \"nothing.glb\"\n");
        assert!(
            missing.starts_with("FILE: edit 1: add: ") && missing.contains("nothing.glb"),
            "{missing}"
        );
    }
}
