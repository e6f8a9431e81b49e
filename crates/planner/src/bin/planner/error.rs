//! The command line's one error type: the library's typed errors, and the
//! arguments' own checks. `main` prints it as one `error:` line and exits
//! with status 2.

use planner::PlanError;
use planner::ProfileError;
use planner::export::ExportError;
use planner::movingai::MovingAiError;
use planner::octree_build::BuildError;
use planner::store::StoreError;

use crate::batch::QueryError;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CliError {
    /// An argument the parser accepted but the command cannot use.
    #[error("{0}")]
    Argument(String),
    /// A start or goal.
    #[error("{flag}: {source}")]
    Endpoint {
        /// `--from` or `--to`.
        flag: &'static str,
        /// What is wrong.
        source: planner::EndpointError,
    },
    /// A file that cannot be read.
    #[error("{path}: cannot read: {source}", path = path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The scene.
    #[error(transparent)]
    Scene(#[from] octree_core::SceneError),
    /// The character profiles.
    #[error(transparent)]
    Profiles(#[from] ProfileError),
    /// Planning.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// An octree build.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// A walker's navigation meshes (`build --navmesh`).
    #[error("{scene}: {source}", scene = scene.display())]
    Navmesh {
        /// The scene.
        scene: std::path::PathBuf,
        /// Why they could not be built.
        source: planner::navmesh::NavmeshError,
    },
    /// A saved octree.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A path export.
    #[error(transparent)]
    Export(#[from] ExportError),
    /// A Moving AI map or scenario file.
    #[error(transparent)]
    MovingAi(#[from] MovingAiError),
    /// A scene edits file (`--edits`).
    #[error(transparent)]
    Edits(#[from] planner::edits::EditsError),
    /// A batch query file.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// Writing JSON.
    #[error("cannot write JSON: {0}")]
    Json(#[from] serde_json::Error),
}
