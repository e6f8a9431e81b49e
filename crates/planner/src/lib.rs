//! Collision-free paths for flying, walking and crawling characters
//! through a 3D scene, over parallel linear octrees.
//!
//! Load a scene (glTF or OBJ), describe a character (a role and a
//! bounding box), build a [`Planner`] for it once and ask it for paths:
//! every path it returns has passed an exact collision check against the
//! scene's triangles. Flyers plan through free space over a
//! configuration-space octree; walkers on the ground within their slope
//! and step; crawlers over any face, walls and ceilings too. Each example
//! below builds its scene in a few lines (`load` reads a file instead).
//!
//! # Fly
//! ```
//! use planner::glam::{DVec3, Vec3};
//! use planner::{Character, PlanOptions, Planner, Role, SceneBuilder, Status, UpAxis};
//!
//! // A 10 m floor with a 2 m wall across the middle, 4 m of it.
//! let mut scene = SceneBuilder::new("room", UpAxis::Y);
//! scene.add_box("floor", DVec3::new(-5.0, -0.1, -5.0), DVec3::new(5.0, 0.0, 5.0))?;
//! scene.add_box("wall", DVec3::new(-2.0, 0.0, -0.1), DVec3::new(2.0, 2.0, 0.1))?;
//! let scene = scene.build()?;
//!
//! let bird = Character::new("bird", Role::Fly, Vec3::splat(0.5));
//! let planner = Planner::builder(scene, &bird).threads(1).build()?;
//! let path = planner.plan([0.0, 1.0, -3.0], [0.0, 1.0, 3.0], &PlanOptions::default())?;
//! assert_eq!(path.status, Status::Found);
//! // Round the wall or over it: longer than the straight 6 m.
//! assert!(path.length.unwrap() > 6.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Walk
//! ```
//! use planner::glam::{DVec3, Vec3};
//! use planner::{Character, PlanOptions, Planner, Role, SceneBuilder, Status, UpAxis};
//!
//! let mut scene = SceneBuilder::new("yard", UpAxis::Y);
//! scene.add_box("floor", DVec3::new(-5.0, -0.1, -5.0), DVec3::new(5.0, 0.0, 5.0))?;
//! scene.add_box("crate", DVec3::new(-1.0, 0.0, -1.0), DVec3::new(1.0, 1.0, 1.0))?;
//! let scene = scene.build()?;
//!
//! // Walkers stay on the ground: 1 m is too high a step for a 0.4 m one.
//! let mut cat = Character::new("cat", Role::Walk, Vec3::new(0.3, 0.4, 0.3));
//! cat.max_step = 0.1;
//! let planner = Planner::builder(scene, &cat).threads(1).build()?;
//! let path = planner.plan([0.0, 0.0, -3.0], [0.0, 0.0, 3.0], &PlanOptions::default())?;
//! assert_eq!(path.status, Status::Found);
//! assert!(path.waypoints.iter().all(|p| p[1].abs() < 0.01), "on the floor");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Crawl
//! ```
//! use planner::glam::{DVec3, Vec3};
//! use planner::{Character, PlanOptions, Planner, Role, SceneBuilder, Status, UpAxis};
//!
//! let mut scene = SceneBuilder::new("block", UpAxis::Y);
//! scene.add_box("block", DVec3::ZERO, DVec3::splat(2.0))?;
//! let scene = scene.build()?;
//!
//! // From one side of a block to the opposite side, over its top.
//! let ant = Character::new("ant", Role::Crawl, Vec3::splat(0.1));
//! let planner = Planner::builder(scene, &ant).threads(1).build()?;
//! let path = planner.plan([1.0, 1.0, 0.0], [1.0, 1.0, 2.0], &PlanOptions::default())?;
//! assert_eq!(path.status, Status::Found);
//! // Up 1 m, across the 2 m top, down 1 m: the shortest way round.
//! assert!((path.length.unwrap() - 4.0).abs() < 0.05);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The crate
//! The root holds what a user needs: [`Planner`] (built with
//! [`Planner::builder`]) and its [`PlanOutput`]; [`Character`] and
//! [`Profiles`] (characters from a TOML file); [`PlanOptions`]; the scene
//! ([`load`], [`SceneBuilder`], [`Scene`], re-exported from
//! [`octree_core`]); [`export_path`] (JSON, CSV or an animated glTF); and
//! the errors. [`glam`] is re-exported, so points and sizes need no glam
//! dependency of your own.
//!
//! The public modules below are the layers under that facade, for tools
//! that need them (the `planner` command line, the viewer, the benchmarks):
//! [`flight`] (the flyers' octree model and search), [`surface`] (the
//! walkers' and crawlers' surface graph and the crawlers' mesh),
//! [`navmesh`] (the walkers' navigation meshes), [`collide`] (collision
//! checks without an octree), [`forbidden`] (the paper's forbidden-object
//! lists), [`store`] (saved octrees), [`octree_build`] (the builds of
//! `planner build`), [`movingai`] (the Moving AI benchmark), [`export`]
//! and, with the `cli` feature, `summary` (what `planner info` reports).
//!
//! # Features
//! `cli` (default) adds the `planner` command line (`clap`, `indicatif`)
//! and the reports it prints (`summary`, `octree_build::run`); a library
//! user leaves it out with `default-features = false`. `serde` (part of
//! `cli`) implements `serde::Serialize` for the answers and statistics
//! ([`PlanOutput`], [`Setup`], [`Status`], ...), which the command line
//! prints as JSON.
//!
//! # Logging
//! Builds and queries write [`log`](https://docs.rs/log) records at debug
//! level (what was built, from where, in how long; each query's status,
//! length and time); the library prints nothing. `env_logger` with
//! `RUST_LOG=planner=debug` shows them.

mod character;
pub mod collide;
pub mod edits;
pub mod export;
pub mod flight;
pub mod forbidden;
pub mod movingai;
pub mod navmesh;
pub mod octree_build;
mod outcome;
mod plan;
mod search;
mod smooth;
pub mod store;
#[cfg(feature = "cli")]
pub mod summary;
pub mod surface;
#[cfg(test)]
mod test_rng;

pub use character::{Character, ProfileError, Profiles, Role};
pub use export::{ExportError, Format as ExportFormat, write as export_path};
pub use flight::{FlightError, FlightOptions};
pub use navmesh::NavmeshError;
pub use octree_build::BuildError;
pub use outcome::{Answer, Reason, Status, polyline_length};
pub use plan::{
    CHECK_SURFACE_BODY, CHECK_SWEPT_BOX, CacheUse, Endpoint, EndpointError, LivePlanner,
    PathInvalid, PlanError, PlanOptions, PlanOutput, Planner, PlannerBuilder, Prepared, Repair,
    Search, Setup, UpdateError, Version,
};
pub use store::StoreError;
pub use surface::SurfaceOptions;

pub use glam;
pub use octree_core;
pub use octree_core::{
    Adjacency, BuildLimits, EditError, LoadOptions, Placement, Scene, SceneBuilder, SceneEdit,
    SceneError, UpAxis, load,
};

/// The README's example, compiled with the doc tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
