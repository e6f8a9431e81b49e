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
    /// Flyers: octree levels below the 2/3 rule near geometry.
    pub refine: u8,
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
            refine: planner::flight::DEFAULT_REFINE,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// eframe's storage in memory.
    #[derive(Default)]
    struct Memory(BTreeMap<String, String>);

    impl eframe::Storage for Memory {
        fn get_string(&self, key: &str) -> Option<String> {
            self.0.get(key).cloned()
        }
        fn set_string(&mut self, key: &str, value: String) {
            self.0.insert(key.to_owned(), value);
        }
        fn remove_string(&mut self, key: &str) {
            self.0.remove(key);
        }
        fn flush(&mut self) {}
    }

    #[test]
    fn settings_survive_a_restart() {
        let mut s = Settings {
            last_scene: Some(PathBuf::from("scenes/a.glb")),
            z_up: true,
            character: Some("squirrel".to_owned()),
            fly_height_m: 7.5,
            refine: 1,
            ..Settings::default()
        };
        s.forbidden
            .insert("squirrel".to_owned(), vec!["river*".to_owned()]);
        s.layers.boxes = true;
        s.boxes.max_level = 9;
        let mut storage = Memory::default();
        eframe::set_value(&mut storage, STORAGE_KEY, &s);
        let back: Settings = eframe::get_value(&storage, STORAGE_KEY).unwrap();
        assert_eq!(back, s);
        // Settings of an older viewer (fields missing) still load.
        eframe::Storage::set_string(&mut storage, STORAGE_KEY, "(z_up: true)".to_owned());
        let old: Settings = eframe::get_value(&storage, STORAGE_KEY).unwrap();
        assert!(old.z_up && old.fly_height_m == Settings::default().fly_height_m);
    }
}
