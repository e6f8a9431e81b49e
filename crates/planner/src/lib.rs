//! Per-role path planning over octree scene models, and the `planner`
//! command line.
//!
//! Characters and their TOML profiles, the paper's forbidden-objects
//! lists, the flight planner over configuration-space octrees
//! ([`flight`]), planning with saved structures and independent path
//! checks ([`plan`], [`store`], [`validate`]), path export ([`export`]),
//! the Moving AI benchmark ([`movingai`]), and what `planner info` and
//! `planner build` report. Surface planning for walkers and crawlers is in
//! progress.

pub mod build;
pub mod character;
pub mod collide;
pub mod export;
pub mod flight;
pub mod forbidden;
pub mod movingai;
pub mod outcome;
pub mod plan;
pub mod search;
pub mod smooth;
pub mod store;
pub mod summary;
pub mod surface;

pub use octree_core;
