//! Per-role path planning over octree scene models, and the `planner`
//! command line.
//!
//! This crate will hold the characters, flight and surface planners,
//! collision checks and path export. Today it holds the scene summary that
//! `planner info` prints and the octree builds `planner build` runs; the
//! planners follow in their own modules.

pub mod build;
pub mod summary;

pub use octree_core;
