//! The command line's arguments (clap).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use octree_core::UpAxis;
use octree_core::octree::Adjacency;
use planner::flight::{DEFAULT_HEURISTIC_WEIGHT, DEFAULT_LANDMARKS, DEFAULT_REFINE};

#[derive(Parser)]
#[command(
    name = "planner",
    version,
    about = "Octree scene models and per-role 3D path planning"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Up {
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

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Mode {
    /// Occupancy octree for flying characters.
    Sampled,
    /// Triangle octree for walking and crawling characters.
    Triangles,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum MarkingArg {
    /// Exact triangle voxelisation (collision-safe).
    Voxel,
    /// The paper's surface samples.
    Samples,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum SearchMode {
    /// A* on the voxels under the benchmark's move model.
    Grid,
    /// The octree flight planner, any-angle, for a point character.
    Octree,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum AdjacencyArg {
    /// Leaves joined across faces.
    Face,
    /// Across faces and edges.
    Edge,
    /// Across faces, edges and corners.
    All,
}

impl From<AdjacencyArg> for Adjacency {
    fn from(a: AdjacencyArg) -> Self {
        match a {
            AdjacencyArg::Face => Self::Face,
            AdjacencyArg::Edge => Self::FaceEdge,
            AdjacencyArg::All => Self::All,
        }
    }
}

/// The character and how to search for it (`plan` and `batch`).
#[derive(Args)]
#[expect(clippy::struct_excessive_bools, reason = "command-line switches")]
pub(crate) struct PlanArgs {
    /// A .gltf, .glb or .obj file.
    pub(crate) scene: PathBuf,
    /// The character's profile name.
    #[arg(long)]
    pub(crate) character: String,
    /// Character profiles (TOML).
    #[arg(long, default_value = "assets/characters.toml")]
    pub(crate) profiles: PathBuf,
    /// Which axis of the file points up.
    #[arg(long, value_enum, default_value = "y")]
    pub(crate) up: Up,
    /// Snap distance for a start or goal in geometry or off the surface
    /// (default: flyers and crawlers the character's largest edge,
    /// walkers 0.5 m).
    #[arg(long)]
    pub(crate) snap: Option<f32>,
    /// Answer `unreachable` instead of a partial path.
    #[arg(long)]
    pub(crate) no_partial: bool,
    /// Nodes a search expands at most (it is `budget_exhausted` when it
    /// would expand one more).
    #[arg(long, default_value_t = 1_000_000)]
    pub(crate) budget: usize,
    /// Which octree leaves are joined.
    #[arg(long, value_enum, default_value = "face")]
    pub(crate) adjacency: AdjacencyArg,
    /// Leaf-to-leaf A* instead of any-angle paths.
    #[arg(long)]
    pub(crate) grid_paths: bool,
    /// Flyers: the factor on the search's distance-to-goal heuristic, at
    /// least 1 (1: the plain search, slower, paths a fraction of a percent
    /// shorter).
    #[arg(long, default_value_t = DEFAULT_HEURISTIC_WEIGHT)]
    pub(crate) weight: f64,
    /// Flyers: landmarks whose distances guide the search round walls
    /// (long indoor flights expand far fewer leaves, for 0.1 s a million
    /// free leaves each at setup; 0: none).
    #[arg(long, default_value_t = DEFAULT_LANDMARKS)]
    pub(crate) landmarks: usize,
    /// Walkers and crawlers: try a navigation mesh (walkers: Recast's
    /// pipeline; crawlers: the faces cut where the body fits) before the
    /// surface graph; its path is the answer when it passes the check.
    #[arg(long)]
    pub(crate) navmesh: bool,
    /// Levels below the 2/3 rule near geometry (flyers).
    #[arg(long, default_value_t = DEFAULT_REFINE)]
    pub(crate) refine: u8,
    /// A saved octree (`planner build --character ... --out FILE`): used
    /// when it matches, rebuilt and rewritten when it does not, written
    /// when missing.
    #[arg(long)]
    pub(crate) octree: Option<PathBuf>,
    /// Scene edits applied in order before the queries (a TOML file of
    /// `[[edit]]` entries: `remove`, `add` or `move` an object by name;
    /// see the README). With --octree, the saved octree is the loaded
    /// scene's, and a flyer's is updated from it where the edits reach.
    #[arg(long)]
    pub(crate) edits: Option<PathBuf>,
    /// Worker threads for the build (default: all cores).
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Show build progress on stderr even with --json.
    #[arg(long)]
    pub(crate) progress: bool,
    /// Memory a build may use, in GiB; a build estimated above it is refused.
    #[arg(long, default_value_t = 8.0)]
    pub(crate) memory_budget: f64,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

/// What `planner build` takes.
#[derive(Args)]
pub(crate) struct BuildArgs {
    /// A .gltf, .glb or .obj file.
    pub(crate) scene: PathBuf,
    /// Which octree to build (not with --character).
    #[arg(long, value_enum, required_unless_present = "character")]
    pub(crate) mode: Option<Mode>,
    /// Build what `plan` builds for this character (its
    /// configuration-space octree), to save with --out.
    #[arg(long, conflicts_with_all = ["mode", "agent_size", "cell_size"])]
    pub(crate) character: Option<String>,
    /// Character profiles (TOML), with --character.
    #[arg(long, default_value = "assets/characters.toml")]
    pub(crate) profiles: PathBuf,
    /// Levels below the 2/3 rule near geometry, with --character.
    #[arg(long, default_value_t = DEFAULT_REFINE)]
    pub(crate) refine: u8,
    /// Walkers and crawlers (with --character): build their navigation
    /// meshes too, and save them with --out (`plan --octree FILE
    /// --navmesh` reads them; a crawler's needs --out).
    #[arg(long)]
    pub(crate) navmesh: bool,
    /// Save the built structure here (reused by `plan --octree`).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Largest box edge of the character (sampled mode: the paper's 2/3 rule).
    #[arg(long, conflicts_with = "cell_size")]
    pub(crate) agent_size: Option<f32>,
    /// Finest cell side in metres, grid anchored at the bounds' centre (sampled mode).
    #[arg(long)]
    pub(crate) cell_size: Option<f32>,
    /// How sampled mode finds gray cells.
    #[arg(long, value_enum, default_value = "voxel")]
    pub(crate) marking: MarkingArg,
    /// Triangles a leaf may hold before it splits (triangle mode).
    #[arg(long, default_value_t = 8)]
    pub(crate) max_per_leaf: usize,
    /// Deepest level (triangle mode).
    #[arg(long, default_value_t = 21)]
    pub(crate) max_depth: u8,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Memory the build may use, in GiB; a build estimated above it is refused.
    #[arg(long, default_value_t = 8.0)]
    pub(crate) memory_budget: f64,
    /// Which axis of the file points up.
    #[arg(long, value_enum, default_value = "y")]
    pub(crate) up: Up,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Load a scene and report triangles, objects, markers and bounds.
    Info {
        /// A .gltf, .glb or .obj file.
        scene: PathBuf,
        /// Which axis of the file points up (`z` maps (x, y, z) to (x, z, -y)).
        #[arg(long, value_enum, default_value = "y")]
        up: Up,
        /// Print one JSON object on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Solve Moving AI 3D benchmark problems and compare with their optimal lengths.
    Movingai {
        /// A .3dmap file.
        map: PathBuf,
        /// Its .3dscen file.
        scen: PathBuf,
        /// Search to run.
        #[arg(long, value_enum, default_value = "grid")]
        mode: SearchMode,
        /// Take N problems spread evenly over the file (every floor(P/N)-th).
        #[arg(long)]
        limit: Option<usize>,
        /// Which octree leaves are joined (octree mode).
        #[arg(long, value_enum, default_value = "face")]
        adjacency: AdjacencyArg,
        /// The factor on the octree search's heuristic, at least 1.
        #[arg(long, default_value_t = DEFAULT_HEURISTIC_WEIGHT)]
        weight: f64,
        /// Octree mode: the flight planner's paths as they are, without
        /// the bounded grid search that holds each to the grid optimum.
        #[arg(long)]
        no_grid_bound: bool,
        /// Print one JSON object on stdout instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Plan one path for a character.
    #[command(allow_negative_numbers = true)]
    Plan {
        #[command(flatten)]
        args: PlanArgs,
        /// Start: X,Y,Z in the scene's frame, or a marker name.
        #[arg(long, allow_hyphen_values = true)]
        from: String,
        /// Goal: X,Y,Z or a marker name.
        #[arg(long, allow_hyphen_values = true)]
        to: String,
        /// Write the path: .json, .csv, .gltf or .glb.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Plan every query line (sx,sy,sz,gx,gy,gz) of a file.
    #[command(allow_negative_numbers = true)]
    Batch {
        #[command(flatten)]
        args: PlanArgs,
        /// The query file (CSV; `#` lines are comments).
        #[arg(long)]
        queries: PathBuf,
    },
    /// Build an octree of a scene and report its size and build time.
    #[command(allow_negative_numbers = true)]
    Build(BuildArgs),
}
