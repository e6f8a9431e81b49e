#![doc = include_str!("../README.md")]

pub mod contacts;
mod error;
mod geometry;
mod import;
pub mod morton;
pub mod octree;
pub mod parallel;
pub mod predicates;
mod scene;
#[cfg(test)]
mod test_rng;
pub mod union_find;

pub use contacts::{Contact, object_contacts};
pub use error::{OctreeError, SceneError};
pub use geometry::{Aabb, DAabb};
pub use import::{Format, load, load_slice};
pub use morton::{MAX_LEVEL, MortonKey};
pub use octree::{
    Adjacency, BuildLimits, DEFAULT_MEMORY_BUDGET, InvariantError, Leaf, LinearOctree, Marking,
    OccupancyParams, OctreeUpdate, PayloadKind, RawOctree, Resolution, RootCube, TriangleParams,
};
pub use scene::{
    DroppedTriangles, EditError, LoadOptions, MAX_COORDINATE, Marker, ObjectId, Placement, Scene,
    SceneBuilder, SceneDiff, SceneEdit, SceneObject, SkippedPrimitives, UpAxis,
};
