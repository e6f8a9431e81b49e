//! What the viewer remembers between runs (eframe persistence). Window
//! layout (panel sizes) is egui's own memory, persisted by eframe too.

use std::collections::BTreeMap;
use std::path::PathBuf;

use octree_core::octree::Adjacency;
use planner::{Character, Role};
use planner::{PlanOptions, Search};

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
    /// Per character: role, box and walker limits edited in the viewer
    /// (replacing the profile's).
    pub edits: BTreeMap<String, CharacterEdit>,
    /// How every plan searches.
    pub search: SearchSettings,
}

impl Settings {
    /// The up axis files are opened with.
    #[must_use]
    pub fn up_axis(&self) -> octree_core::UpAxis {
        if self.z_up {
            octree_core::UpAxis::Z
        } else {
            octree_core::UpAxis::Y
        }
    }
}

/// How a character moves, as the settings store it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EditRole {
    /// Flies.
    Fly,
    /// Walks.
    Walk,
    /// Crawls.
    Crawl,
}

impl From<Role> for EditRole {
    fn from(r: Role) -> Self {
        match r {
            Role::Fly => Self::Fly,
            Role::Walk => Self::Walk,
            Role::Crawl => Self::Crawl,
        }
    }
}

impl From<EditRole> for Role {
    fn from(r: EditRole) -> Self {
        match r {
            EditRole::Fly => Self::Fly,
            EditRole::Walk => Self::Walk,
            EditRole::Crawl => Self::Crawl,
        }
    }
}

/// A character's values edited in the viewer.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CharacterEdit {
    /// How it moves.
    pub role: EditRole,
    /// Box: width, height, length, metres.
    pub size: [f32; 3],
    /// Walkers' steepest slope, degrees.
    pub max_slope_deg: f32,
    /// Walkers' highest step, metres.
    pub max_step: f32,
}

impl CharacterEdit {
    /// The values of `c`.
    #[must_use]
    pub fn of(c: &Character) -> Self {
        Self {
            role: c.role.into(),
            size: c.size.to_array(),
            max_slope_deg: c.max_slope_rad.to_degrees(),
            max_step: c.max_step,
        }
    }

    /// `c` with these values.
    pub fn apply_to(&self, c: &mut Character) {
        c.role = self.role.into();
        c.size = glam::Vec3::from_array(self.size);
        c.max_slope_rad = self.max_slope_deg.to_radians();
        c.max_step = self.max_step;
    }
}

/// Which octree leaves a flyer's search joins, as the settings store it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EditAdjacency {
    /// Across faces.
    Face,
    /// Across faces and edges.
    Edge,
    /// Across faces, edges and corners.
    All,
}

/// The search settings of the statistics-side panel.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SearchSettings {
    /// Flyers: any-angle (Theta*) paths instead of leaf-to-leaf A*.
    pub any_angle: bool,
    /// Flyers: which leaves are joined.
    pub adjacency: EditAdjacency,
    /// Report the path to the reached point nearest an unreachable goal.
    pub partial: bool,
    /// Distance within which a blocked or off-surface start or goal is
    /// moved, metres; `None`: the planner's default for the role.
    pub snap_m: Option<f32>,
    /// Expanded nodes after which a search gives up, thousands.
    pub budget_k: u32,
}

impl Default for SearchSettings {
    fn default() -> Self {
        Self::of(&PlanOptions::default())
    }
}

impl SearchSettings {
    /// The settings of `options` (the budget is the flight search's).
    #[must_use]
    pub fn of(options: &PlanOptions) -> Self {
        let f = &options.flight;
        Self {
            any_angle: f.any_angle,
            adjacency: match f.adjacency {
                Adjacency::Face => EditAdjacency::Face,
                Adjacency::FaceEdge => EditAdjacency::Edge,
                Adjacency::All => EditAdjacency::All,
            },
            partial: f.partial,
            snap_m: f.snap,
            budget_k: u32::try_from(f.node_budget / 1000).unwrap_or(u32::MAX),
        }
    }

    /// The planner's options.
    #[must_use]
    pub fn options(&self) -> PlanOptions {
        PlanOptions::from(Search {
            any_angle: self.any_angle,
            heuristic_weight: planner::flight::DEFAULT_HEURISTIC_WEIGHT,
            node_budget: self.budget_k.max(1) as usize * 1000,
            snap: self.snap_m,
            partial: self.partial,
            adjacency: match self.adjacency {
                EditAdjacency::Face => Adjacency::Face,
                EditAdjacency::Edge => Adjacency::FaceEdge,
                EditAdjacency::All => Adjacency::All,
            },
        })
    }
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
            edits: BTreeMap::new(),
            search: SearchSettings::default(),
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
        s.edits.insert(
            "rabbit".to_owned(),
            CharacterEdit {
                role: EditRole::Crawl,
                size: [0.2, 0.3, 0.4],
                max_slope_deg: 20.0,
                max_step: 0.05,
            },
        );
        s.search.any_angle = false;
        s.search.snap_m = Some(0.25);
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

#[cfg(test)]
mod conversion_tests {
    use super::*;

    #[test]
    fn search_settings_give_back_the_planner_options() {
        // The defaults round-trip; the surface search's own budget default
        // is replaced by the one budget of the panel.
        let d = PlanOptions::default();
        let back = SearchSettings::default().options();
        assert_eq!(back.flight, d.flight);
        assert_eq!(back.surface.snap, d.surface.snap);
        assert_eq!(back.surface.partial, d.surface.partial);
        for adjacency in [EditAdjacency::Face, EditAdjacency::Edge, EditAdjacency::All] {
            let s = SearchSettings {
                adjacency,
                any_angle: false,
                partial: false,
                snap_m: Some(2.0),
                budget_k: 7,
            };
            let o = s.options();
            assert_eq!(SearchSettings::of(&o), s);
            assert_eq!((o.surface.node_budget, o.surface.snap), (7000, Some(2.0)));
            assert!(!o.surface.partial);
        }
    }

    #[test]
    fn an_edit_replaces_the_profile_values() {
        let mut c = Character::new("r", Role::Walk, glam::Vec3::new(0.3, 0.3, 0.5));
        let mut e = CharacterEdit::of(&c);
        e.role = EditRole::Crawl;
        e.size = [1.0, 2.0, 3.0];
        e.max_slope_deg = 30.0;
        e.max_step = 0.1;
        e.apply_to(&mut c);
        assert_eq!(c.role, Role::Crawl);
        assert_eq!(c.size, glam::Vec3::new(1.0, 2.0, 3.0));
        assert!((c.max_slope_rad.to_degrees() - 30.0).abs() < 1e-4);
        assert_eq!(CharacterEdit::of(&c).max_step, 0.1);
    }
}
