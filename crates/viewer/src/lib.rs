//! The viewer of octree scene models and planned paths: an egui + wgpu
//! window (`viewer SCENE`) and a headless screenshot mode
//! (`viewer SCENE --screenshot OUT.png --size WxH`). See `docs/viewer.md`.
//!
//! Layout (after egui's demo app and rerun's viewer): a thin `main` that
//! parses the command line ([`cli`]); the application ([`app`]: state,
//! panels, the commands the UI emits and the one function that applies
//! them, persisted settings, a named worker thread for load, build and
//! plan); the renderer ([`render`], independent of the app, fed with the
//! CPU-side arrays of [`draw_data`]); and the headless path
//! ([`screenshot`]) that shares the renderer. The viewer owns no
//! algorithm: scenes, octrees and paths come from `octree-core` and
//! `planner` ([`session`]).

pub mod app;
pub mod camera;
pub mod cli;
pub mod demo;
pub mod draw_data;
pub mod gpu;
pub mod palette;
pub mod pick;
pub mod render;
pub mod screenshot;
pub mod session;
