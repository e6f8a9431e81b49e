//! Per-role path planning over octree scene models, and the `planner`
//! command line.
//!
//! [`plan::Planner`] is the facade: it builds (or reads) a character's
//! structure and answers queries with checked paths, dispatching on the
//! role once. Flyers plan over a configuration-space octree ([`flight`]),
//! walkers and crawlers over a surface graph ([`surface`]); both are
//! spaces of one best-first search ([`search`]), shorten their paths with
//! [`smooth`], and answer with an [`outcome::Answer`]. [`collide`] holds
//! the collision tests that check paths without any octree; [`character`]
//! and [`forbidden`] the profiles and the paper's forbidden-objects lists;
//! [`octree_build`] and [`store`] building and saving octrees; [`export`]
//! writing paths; [`movingai`] the Moving AI benchmark; [`summary`] what
//! `planner info` reports.

pub mod character;
pub mod collide;
pub mod export;
pub mod flight;
pub mod forbidden;
pub mod movingai;
pub mod navmesh;
pub mod octree_build;
pub mod outcome;
pub mod plan;
pub mod search;
pub mod smooth;
pub mod store;
pub mod summary;
pub mod surface;

pub use octree_core;
