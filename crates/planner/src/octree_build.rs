//! Octree builds as the command line runs them: a thread pool of the asked
//! size, timing, and (with the `cli` feature) a serialisable report
//! (`planner build`).

use std::time::Instant;

use glam::Vec3;
use octree_core::{
    BuildLimits, LinearOctree, Marking, OccupancyParams, OctreeError, OctreeUpdate, Resolution,
    Scene, TriangleParams,
};
#[cfg(feature = "cli")]
use serde::Serialize;

use crate::character::{Character, Role};
use crate::store::BuildKey;
#[cfg(feature = "cli")]
use octree_core::octree::FreeComponents;

/// Which octree to build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BuildRequest {
    /// The occupancy octree (flying characters).
    Occupancy(OccupancyParams),
    /// The triangle octree (walking and crawling characters).
    Triangles(TriangleParams),
    /// A flying character's configuration-space octree: the 2/3 rule on
    /// the box's largest edge, cells grown by its half extents, `refine`
    /// levels finer near geometry.
    Flight {
        /// The character's box.
        size: Vec3,
        /// Levels below the 2/3 rule near geometry.
        refine: u8,
    },
}

impl BuildRequest {
    /// The occupancy parameters of a flight build.
    #[must_use]
    pub fn flight_params(size: Vec3, refine: u8) -> OccupancyParams {
        let l = size.max_element();
        OccupancyParams {
            resolution: Resolution::AgentSize(l),
            inflate: size * 0.5,
            refine,
            ..OccupancyParams::agent(l)
        }
    }

    /// The structure `character` plans over: a flyer's configuration-space
    /// octree (`refine` levels finer near geometry), else the triangle
    /// octree the surface graph is built on.
    #[must_use]
    pub fn for_character(character: &Character, refine: u8) -> Self {
        if character.role == Role::Fly {
            Self::Flight {
                size: character.size,
                refine,
            }
        } else {
            Self::Triangles(TriangleParams::default())
        }
    }

    /// What a saved octree of this build records.
    #[must_use]
    pub fn key(&self) -> BuildKey {
        match *self {
            Self::Occupancy(p) => {
                let (cell_size, value) = match p.resolution {
                    Resolution::CellSize(c) => (true, c),
                    Resolution::AgentSize(l) => (false, l),
                };
                BuildKey::Occupancy {
                    cell_size,
                    value,
                    samples: matches!(p.marking, Marking::PaperSamples { .. }),
                }
            }
            Self::Triangles(p) => BuildKey::Triangles {
                max_per_leaf: u32::try_from(p.max_per_leaf).unwrap_or(u32::MAX),
                max_depth: p.max_depth,
            },
            Self::Flight { size, refine } => BuildKey::Flight {
                size: size.to_array(),
                refine,
            },
        }
    }

    /// The report's `mode`.
    #[cfg(feature = "cli")]
    fn mode(&self) -> &'static str {
        match self {
            Self::Occupancy(_) => "sampled",
            Self::Triangles(_) => "triangles",
            Self::Flight { .. } => "flight",
        }
    }
}

/// Why a build could not run.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// Bad build parameters.
    #[error(transparent)]
    Octree(#[from] OctreeError),
    /// The thread pool could not start.
    #[error("cannot start {threads} threads: {message}")]
    Threads {
        /// Requested threads.
        threads: usize,
        /// The pool's error.
        message: String,
    },
}

/// What `planner build --json` prints.
#[cfg(feature = "cli")]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BuildReport {
    /// `sampled` or `triangles`.
    pub mode: &'static str,
    /// Build time in milliseconds (the scene import excluded).
    pub build_ms: f64,
    /// All leaves, gray and empty.
    pub leaves: usize,
    /// Leaves without geometry.
    pub empty_leaves: usize,
    /// Leaves with geometry.
    pub gray_leaves: usize,
    /// Deepest leaf level.
    pub max_depth: u8,
    /// Finest cell side in metres.
    pub cell_size: f64,
    /// Root cube side in metres.
    pub root_size: f64,
    /// Heap bytes of the built structure.
    pub bytes: usize,
    /// Heap bytes per leaf.
    pub bytes_per_leaf: f64,
    /// Triangle references summed over gray leaves (triangle mode) or
    /// samples (paper sampling).
    pub payload: usize,
    /// Triangle-intersection contacts between objects (triangle mode).
    pub contacts: Option<usize>,
    /// Time of the intersection pass in milliseconds (triangle mode).
    pub contacts_ms: Option<f64>,
    /// Connected components of the free leaves (a flyer's build).
    pub components: Option<usize>,
    /// Of those, the sealed ones (not reaching the root cube's boundary).
    pub sealed_components: Option<usize>,
    /// Time of the component labelling in milliseconds (a flyer's build).
    pub components_ms: Option<f64>,
    /// Heap bytes of the components' labels (a flyer's build), apart from
    /// `bytes`.
    pub components_bytes: Option<usize>,
    /// Heap bytes of the free-leaf graph a flight model searches (a
    /// flyer's build, when it fits
    /// [`GRAPH_MAX_BYTES`](crate::flight::GRAPH_MAX_BYTES); `None` above:
    /// such an octree is searched through look-ups), apart from `bytes`.
    pub graph_bytes: Option<usize>,
    /// Time of the graph's build in milliseconds.
    pub graph_ms: Option<f64>,
    /// Worker threads used.
    pub threads: usize,
    /// A walker's navigation meshes (`build --character NAME --navmesh`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub navmesh: Option<NavmeshReport>,
    /// Where `--out` wrote the structure, its size and the write time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub saved: Option<SavedReport>,
}

/// A walker's navigation meshes as `planner build --navmesh` made them.
#[cfg(feature = "cli")]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NavmeshReport {
    /// Building both meshes, milliseconds.
    pub build_ms: f64,
    /// Their polygons.
    pub polygons: usize,
    /// Their heap bytes.
    pub bytes: usize,
}

/// A saved structure (`planner build --out`).
#[cfg(feature = "cli")]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SavedReport {
    /// The file.
    pub path: String,
    /// Its size in bytes.
    pub file_bytes: u64,
    /// Encoding and writing time in milliseconds.
    pub save_ms: f64,
}

/// A thread pool of `threads` workers (all cores when `None`).
///
/// # Errors
/// [`BuildError::Threads`] when it cannot start.
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, BuildError> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        pool = pool.num_threads(n);
    }
    pool.build().map_err(|e| BuildError::Threads {
        threads: threads.unwrap_or(0),
        message: e.to_string(),
    })
}

/// Builds the requested octree of `scene` in `pool` and returns it with
/// its build time in milliseconds.
///
/// # Errors
/// [`BuildError::Octree`] for bad parameters (a size that is not positive
/// and finite, too many levels), a build over the memory budget of
/// `limits` or one cancelled by its flag.
pub fn build_tree(
    scene: &Scene,
    request: &BuildRequest,
    pool: &rayon::ThreadPool,
    limits: &BuildLimits,
) -> Result<(LinearOctree, f64), BuildError> {
    let tree = pool.install(|| {
        let start = Instant::now();
        let tree = match request {
            BuildRequest::Occupancy(p) => LinearOctree::build_occupancy_limited(scene, p, limits),
            BuildRequest::Triangles(p) => LinearOctree::build_triangles_limited(scene, p, limits),
            BuildRequest::Flight { size, refine } => LinearOctree::build_occupancy_limited(
                scene,
                &BuildRequest::flight_params(*size, *refine),
                limits,
            ),
        };
        tree.map(|t| (t, start.elapsed().as_secs_f64() * 1e3))
    })?;
    debug_assert!(tree.0.validate().is_ok());
    Ok(tree)
}

/// The requested octree of `new`, made in `pool` from `base` (the same
/// request's octree of `old`, a version of `new` before an edit) by a
/// local update where the request has one (flyers' configuration-space
/// octrees and occupancy octrees: [`LinearOctree::update_occupancy`]),
/// else built; with its time in milliseconds and the update (`None`:
/// built). The same octree as [`build_tree`] over `new`.
///
/// # Errors
/// As [`build_tree`].
pub fn update_tree(
    base: &LinearOctree,
    (old, new): (&Scene, &Scene),
    request: &BuildRequest,
    pool: &rayon::ThreadPool,
    limits: &BuildLimits,
) -> Result<(LinearOctree, f64, Option<OctreeUpdate>), BuildError> {
    let params = match request {
        BuildRequest::Occupancy(p) => *p,
        BuildRequest::Flight { size, refine } => BuildRequest::flight_params(*size, *refine),
        BuildRequest::Triangles(_) => {
            let (tree, ms) = build_tree(new, request, pool, limits)?;
            return Ok((tree, ms, None));
        }
    };
    let (tree, update) = pool.install(|| {
        let start = Instant::now();
        base.update_occupancy((old, new), &params, limits)
            .map(|(t, u)| ((t, start.elapsed().as_secs_f64() * 1e3), u))
    })?;
    debug_assert!(tree.0.validate().is_ok());
    Ok((tree.0, tree.1, update))
}

/// Builds the requested octree of `scene` on `threads` worker threads (all
/// cores when `None`), checks its invariants, and reports; the tree comes
/// back too (for `--out`).
///
/// # Errors
/// [`BuildError::Octree`] for bad parameters, a build over the memory
/// budget or a cancelled build; [`BuildError::Threads`] for a thread pool
/// that cannot start.
#[cfg(feature = "cli")]
pub fn run(
    scene: &Scene,
    request: &BuildRequest,
    threads: Option<usize>,
    limits: &BuildLimits,
) -> Result<(BuildReport, LinearOctree, Option<FreeComponents>), BuildError> {
    let pool = pool(threads)?;
    let (tree, build_ms) = build_tree(scene, request, &pool, limits)?;
    let (components, components_ms) = match request {
        BuildRequest::Flight { .. } => pool.install(|| {
            let start = Instant::now();
            let c = tree.free_components();
            (Some(c), Some(start.elapsed().as_secs_f64() * 1e3))
        }),
        BuildRequest::Occupancy(_) | BuildRequest::Triangles(_) => (None, None),
    };
    let (contacts, contacts_ms) = match request {
        BuildRequest::Triangles(_) => pool.install(|| {
            let start = Instant::now();
            let n = octree_core::object_contacts(scene, &tree, scene.eps()).len();
            (Some(n), Some(start.elapsed().as_secs_f64() * 1e3))
        }),
        BuildRequest::Occupancy(_) | BuildRequest::Flight { .. } => (None, None),
    };
    let graph = match request {
        BuildRequest::Flight { .. } => pool.install(|| {
            let start = Instant::now();
            let graph = crate::flight::flight_graph(&tree, limits)?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            Ok::<_, OctreeError>(graph.map(|g| (g.heap_bytes(), ms)))
        })?,
        BuildRequest::Occupancy(_) | BuildRequest::Triangles(_) => None,
    };
    let (empty, max_depth) = tree.leaf_stats();
    let leaves = tree.gray_count() + empty;
    let bytes = tree.heap_bytes();
    let report = BuildReport {
        mode: request.mode(),
        build_ms,
        leaves,
        empty_leaves: empty,
        gray_leaves: tree.gray_count(),
        max_depth,
        cell_size: tree.root().cell_size(max_depth),
        root_size: f64::from(tree.root().size),
        bytes,
        bytes_per_leaf: bytes as f64 / leaves.max(1) as f64,
        payload: (0..tree.gray_count() as u32)
            .map(|g| tree.payload(g).len())
            .sum(),
        contacts,
        contacts_ms,
        components: components.as_ref().map(FreeComponents::count),
        sealed_components: components
            .as_ref()
            .map(|c| (0..c.count() as u32).filter(|&i| !c.is_open(i)).count()),
        components_ms,
        components_bytes: components.as_ref().map(FreeComponents::heap_bytes),
        graph_bytes: graph.map(|g| g.0),
        graph_ms: graph.map(|g| g.1),
        threads: pool.current_num_threads(),
        navmesh: None,
        saved: None,
    };
    Ok((report, tree, components))
}
