//! The viewer's scene and session state, apart from the UI (rerun's split
//! of an app): what was loaded and computed, changed only by
//! [`super::ViewerApp::apply`].

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;
use octree_core::Scene;
use planner::Profiles;
use planner::forbidden::ForbiddenSet;
use planner::{Endpoint, PlanOutput};

/// The loaded scene as the UI sees it.
pub struct SceneState {
    /// The scene.
    pub scene: Arc<Scene>,
    /// Its name.
    pub name: String,
    /// Load time, milliseconds.
    pub load_ms: f64,
}

/// Figures of the statistics panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Leaves of the drawn octree.
    pub leaves: usize,
    /// Gray leaves.
    pub gray: usize,
    /// Deepest level.
    pub depth: u8,
    /// Build time, milliseconds.
    pub build_ms: Option<f64>,
    /// Boxes that pass the filter.
    pub boxes_matching: usize,
    /// Boxes drawn.
    pub boxes_drawn: usize,
    /// The coarsest and finest levels the gray leaves were merged to (over
    /// the cap).
    pub boxes_level: Option<(u8, u8)>,
    /// The eye they were merged for by distance.
    pub boxes_eye: Option<glam::Vec3>,
    /// Contact lines drawn.
    pub contact_lines: Option<usize>,
    /// Contact search time, milliseconds.
    pub contacts_ms: Option<f64>,
    /// Sample points of the paper's sampled mode (all, drawn).
    pub samples: Option<(usize, usize)>,
    /// The navigation mesh drawn: polygons and build time, milliseconds.
    pub navmesh: Option<(usize, f64)>,
}

/// Edits made since the last build, applied by
/// [`super::Command::Rebuild`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stale {
    /// The forbidden list changed.
    pub forbidden: bool,
    /// The character's values changed.
    pub character: bool,
}

/// A character's forbidden patterns resolved against the scene: the
/// forbidden-objects panel reads this instead of matching the globs every
/// frame. [`Session::refresh_forbidden`] recomputes it when the scene, the
/// character or its patterns change.
#[derive(Clone, Debug)]
pub struct ForbiddenView {
    /// The scene resolved against.
    pub scene: Arc<Scene>,
    /// The character.
    pub character: String,
    /// Its patterns.
    pub patterns: Vec<String>,
    /// What they match, and warnings for those that match nothing.
    pub set: ForbiddenSet,
}

/// The scene, the character profiles and what was planned over them.
pub struct Session {
    /// Character profiles.
    pub profiles: Profiles,
    /// Where they came from.
    pub profiles_path: PathBuf,
    /// The loaded scene.
    pub scene: Option<SceneState>,
    /// Figures of the statistics panel.
    pub stats: Stats,
    /// The latest plan per character.
    pub plans: BTreeMap<String, PlanOutput>,
    /// Start, scene frame.
    pub start: Option<DVec3>,
    /// Goal, scene frame.
    pub goal: Option<DVec3>,
    /// Edits the shown octree and paths do not have yet.
    pub stale: Stale,
    /// The current character's forbidden patterns, resolved.
    pub forbidden: Option<ForbiddenView>,
    /// Endpoints from the command line, resolved once the scene loads.
    pub startup_endpoints: Option<(Endpoint, Endpoint)>,
}

impl Session {
    /// A session without a scene yet.
    #[must_use]
    pub fn new(
        profiles: Profiles,
        profiles_path: PathBuf,
        startup_endpoints: Option<(Endpoint, Endpoint)>,
    ) -> Self {
        Self {
            profiles,
            profiles_path,
            scene: None,
            stats: Stats::default(),
            plans: BTreeMap::new(),
            start: None,
            goal: None,
            stale: Stale::default(),
            forbidden: None,
            startup_endpoints,
        }
    }

    /// Resolves `patterns` of `character` against the scene unless the
    /// cached resolution is for the same scene, character and patterns
    /// (`None`: no character, or no scene).
    pub fn refresh_forbidden(&mut self, character: Option<(&str, &[String])>) {
        let (Some((name, patterns)), Some(scene)) = (character, &self.scene) else {
            self.forbidden = None;
            return;
        };
        let fresh = self.forbidden.as_ref().is_some_and(|f| {
            Arc::ptr_eq(&f.scene, &scene.scene) && f.character == name && f.patterns == patterns
        });
        if !fresh {
            self.forbidden = Some(ForbiddenView {
                scene: Arc::clone(&scene.scene),
                character: name.to_owned(),
                patterns: patterns.to_vec(),
                set: ForbiddenSet::resolve(&scene.scene, patterns),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forbidden_resolution_follows_scene_character_and_patterns() {
        let mut s = Session::new(Profiles::default(), PathBuf::new(), None);
        let patterns = vec!["bridge".to_owned()];
        s.refresh_forbidden(Some(("eagle", &patterns)));
        assert!(s.forbidden.is_none(), "no scene");
        let scene = Arc::new(crate::demo::demo_scene());
        s.scene = Some(SceneState {
            scene: Arc::clone(&scene),
            name: "demo".to_owned(),
            load_ms: 0.0,
        });
        s.refresh_forbidden(Some(("eagle", &patterns)));
        let first = s.forbidden.clone().expect("resolved");
        assert_eq!(first.set, ForbiddenSet::resolve(&scene, &patterns));
        assert_eq!(first.set.objects.iter().filter(|&&f| f).count(), 1);
        // Unchanged inputs keep the cached resolution.
        s.forbidden
            .as_mut()
            .unwrap()
            .set
            .warnings
            .push("kept".to_owned());
        s.refresh_forbidden(Some(("eagle", &patterns)));
        assert_eq!(s.forbidden.as_ref().unwrap().set.warnings, ["kept"]);
        // Each input that changes resolves again.
        s.refresh_forbidden(Some(("drone", &patterns)));
        assert!(s.forbidden.as_ref().unwrap().set.warnings.is_empty());
        let none: Vec<String> = Vec::new();
        s.refresh_forbidden(Some(("drone", &none)));
        assert!(
            s.forbidden
                .as_ref()
                .unwrap()
                .set
                .objects
                .iter()
                .all(|&f| !f)
        );
        s.forbidden
            .as_mut()
            .unwrap()
            .set
            .warnings
            .push("old".to_owned());
        s.scene.as_mut().unwrap().scene = Arc::new(crate::demo::demo_scene());
        s.refresh_forbidden(Some(("drone", &none)));
        assert!(s.forbidden.as_ref().unwrap().set.warnings.is_empty());
        s.refresh_forbidden(None);
        assert!(s.forbidden.is_none());
    }
}
