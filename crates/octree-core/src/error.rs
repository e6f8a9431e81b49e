//! The one error type of scene import.

use std::path::PathBuf;

/// Why a scene could not be imported. Every variant names the file and, where
/// there is one, the element (`accessors[3]`, `nodes[7].children`) or the
/// line, so the message alone tells the user what to fix.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file (or a file it refers to) could not be read.
    #[error("{path}: cannot read {what}: {source}", path = path.display())]
    Io {
        /// The scene file.
        path: PathBuf,
        /// What was being read (the scene itself, or `buffers[0] 'a.bin'`).
        what: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a format this crate reads.
    #[error("{path}: unknown scene format (expected .gltf, .glb or .obj)", path = path.display())]
    UnknownFormat {
        /// The scene file.
        path: PathBuf,
    },
    /// The binary glTF container is malformed (bad header, chunks that do not
    /// fit, lying lengths).
    #[error("{path}: GLB container: {message}", path = path.display())]
    Glb {
        /// The scene file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The glTF JSON does not parse.
    #[error("{path}: glTF JSON: {message}", path = path.display())]
    Json {
        /// The scene file.
        path: PathBuf,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A glTF element is invalid or refers to something that is not there.
    #[error("{path}: {element}: {message}", path = path.display())]
    Invalid {
        /// The scene file.
        path: PathBuf,
        /// The element, as a JSON path (`meshes[0].primitives[1].indices`).
        element: String,
        /// What is wrong.
        message: String,
    },
    /// The file requires a glTF extension this crate does not implement.
    #[error(
        "{path}: extensionsRequired: {extension} is not supported{hint}",
        path = path.display()
    )]
    UnsupportedExtension {
        /// The scene file.
        path: PathBuf,
        /// The extension's name.
        extension: String,
        /// How to work around it, starting with `; ` (may be empty).
        hint: String,
    },
    /// A buffer URI points outside the scene's folder, or is not a relative
    /// file reference at all.
    #[error("{path}: {element}: URI {uri:?} {message}", path = path.display())]
    ForbiddenUri {
        /// The scene file.
        path: PathBuf,
        /// The element (`buffers[2].uri`).
        element: String,
        /// The URI as written in the file.
        uri: String,
        /// Why it is refused.
        message: String,
    },
    /// An OBJ line does not parse, or refers to a vertex that is not there.
    #[error("{path}:{line}: {message}", path = path.display())]
    ObjLine {
        /// The scene file.
        path: PathBuf,
        /// The line number, counting from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The OBJ reader failed somewhere it could not place on a line.
    #[error("{path}: OBJ: {message}", path = path.display())]
    Obj {
        /// The scene file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// After validation no triangle is left.
    #[error("{path}: the scene has no triangles{detail}", path = path.display())]
    Empty {
        /// The scene file.
        path: PathBuf,
        /// What was dropped, starting with ` (` (may be empty).
        detail: String,
    },
    /// The scene has more vertices or triangles than 32-bit indices address.
    #[error("{path}: too large: {message}", path = path.display())]
    TooLarge {
        /// The scene file.
        path: PathBuf,
        /// What overflowed.
        message: String,
    },
    /// The load was stopped through [`crate::LoadOptions::cancel`].
    #[error("{path}: loading cancelled", path = path.display())]
    Cancelled {
        /// The scene file.
        path: PathBuf,
    },
}

/// Why an octree could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OctreeError {
    /// A build parameter is out of its range.
    #[error("{name}: {message}")]
    InvalidParameter {
        /// The parameter.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// The requested resolution needs more than 21 levels.
    #[error("{what} needs more than 21 octree levels; use a coarser resolution")]
    TooDeep {
        /// The request.
        what: String,
    },
    /// The build would need more memory than its budget allows.
    #[error(
        "{what} needs about {estimate} bytes ({:.2} GiB), above the memory budget of {limit} bytes ({:.2} GiB); use a coarser resolution or raise the budget",
        *estimate as f64 / GIB,
        *limit as f64 / GIB
    )]
    OverBudget {
        /// The build.
        what: String,
        /// Estimated (or reached) bytes.
        estimate: u64,
        /// The budget.
        limit: u64,
    },
    /// The build was cancelled through [`crate::BuildLimits::cancel`].
    #[error("the build was cancelled")]
    Cancelled,
}

const GIB: f64 = (1u64 << 30) as f64;
