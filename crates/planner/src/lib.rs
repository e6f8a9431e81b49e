//! Per-role path planning over octree scene models, and the `planner`
//! command line.
//!
//! This crate will hold the flight and surface planners, collision checks
//! and path export. Today it holds characters and their TOML profiles, the
//! paper's forbidden-objects lists, the scene summary that `planner info`
//! prints and the octree builds `planner build` runs; the planners follow
//! in their own modules.

pub mod build;
pub mod character;
pub mod flight;
pub mod forbidden;
pub mod movingai;
pub mod summary;
pub mod validate;

pub use octree_core;
