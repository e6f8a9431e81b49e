//! What the viewer remembers between runs (eframe persistence). Window
//! layout (panel sizes) is egui's own memory, persisted by eframe too.

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::draw_data::BoxFilter;
use crate::render::Layers;

/// The key the settings are stored under.
pub const STORAGE_KEY: &str = "viewer-settings";

/// Persisted settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The last scene opened from a file (`None`: the demo scene).
    pub last_scene: Option<PathBuf>,
    /// Whether that file is Z-up.
    pub z_up: bool,
    /// The chosen character.
    pub character: Option<String>,
    /// Per character: forbidden patterns edited in the viewer (replacing
    /// the profile's list).
    pub forbidden: BTreeMap<String, Vec<String>>,
    /// Visible layers.
    pub layers: Layers,
    /// Which octree leaves to draw.
    pub boxes: BoxFilter,
    /// Height above the scene's floor at which flyers' start and goal are
    /// picked, metres.
    pub fly_height_m: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            last_scene: None,
            z_up: false,
            character: None,
            forbidden: BTreeMap::new(),
            layers: Layers::default(),
            boxes: BoxFilter::default(),
            fly_height_m: 1.5,
        }
    }
}
