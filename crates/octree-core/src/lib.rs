#![doc = include_str!("../README.md")]

mod error;
mod geometry;
mod import;
mod scene;

pub use error::SceneError;
pub use geometry::{Aabb, DAabb};
pub use import::{Format, load, load_slice};
pub use scene::{
    DroppedTriangles, LoadOptions, MAX_COORDINATE, Marker, ObjectId, Scene, SceneBuilder,
    SceneObject, SkippedPrimitives, UpAxis,
};
