//! What changes the viewer's state: the [`Command`]s the UI emits and the
//! worker's reports, all carried out by [`super::ViewerApp::apply`].

use std::path::PathBuf;

use glam::DVec3;

use super::settings::{CharacterEdit, SearchSettings};
use super::worker::{Report, SceneSource};
use crate::draw_data::BoxFilter;
use crate::render::Layers;

/// Which endpoint the next click sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PickTarget {
    /// The start.
    Start,
    /// The goal.
    Goal,
}

/// What the UI asks for (and what the worker reports);
/// [`super::ViewerApp::apply`] carries it out.
#[derive(Clone, Debug)]
pub enum Command {
    /// Open a scene.
    Open(SceneSource),
    /// Open a scene file with the Z-up setting, shown in the path field.
    OpenFile(PathBuf),
    /// Show the system's file dialog (on its own thread; the answer comes
    /// back as [`Command::FileChosen`]).
    ShowFileDialog,
    /// What the system's file dialog answered (`None`: closed, or no
    /// dialog could be shown).
    FileChosen(Option<PathBuf>),
    /// Whether files open Z-up.
    SetZUp(bool),
    /// Choose a character.
    SelectCharacter(String),
    /// Replace the current character's forbidden patterns.
    SetForbidden(Vec<String>),
    /// Read the current character's forbidden patterns from a file (on
    /// the worker).
    ReadForbidden(PathBuf),
    /// Write the current character's forbidden patterns to a file (on the
    /// worker).
    WriteForbidden(PathBuf),
    /// Replace the current character's edited values (`None`: back to the
    /// profile's).
    EditCharacter(Option<CharacterEdit>),
    /// New search settings: plan again.
    SetSearch(SearchSettings),
    /// Flyers' refine levels for the next build.
    SetRefine(u8),
    /// Build the current character's structures again (after edits).
    Rebuild,
    /// Remove the object of this name from the scene (the structures are
    /// built again and the paths planned again, start and goal kept).
    RemoveObject(String),
    /// Which octree leaves to draw.
    SetBoxFilter(BoxFilter),
    /// Which layers to draw.
    SetLayers(Layers),
    /// Height above the scene's floor of flyers' picks, metres.
    SetFlyHeight(f32),
    /// A click on the scene, scene frame.
    Pick(DVec3),
    /// Set the start and goal (scene frame).
    SetEndpoints(Option<DVec3>, Option<DVec3>),
    /// Stop the running build.
    Cancel,
    /// Frame the whole scene.
    FrameAll,
    /// A report of the worker (the app feeds these, the panels do not).
    Worker(Report),
}

/// A click's point, as [`super::ViewerApp::pick_at`] finds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Picked {
    /// The point, scene frame.
    pub point: DVec3,
    /// A flyer's click that met no triangle: the point lies on the plane
    /// at the fly height above the scene's floor, not above a surface.
    pub on_fly_plane: bool,
}
