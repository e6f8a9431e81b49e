//! The navigation meshes of a walker whose body is an upright box: the
//! pair the planner tries before the surface graph, built, saved and read
//! back together.

use octree_core::Scene;

use super::{NavmeshError, NavmeshParams, SavedNavmesh, WalkMesh};
use crate::character::Character;
use crate::forbidden::ForbiddenSet;

/// How far the first mesh's borders may leave the eroded outline, in
/// cells (Recast's demo: 1.3): at 1.3 the box's corners meet a wall on
/// the first lay of 58 % of dungeon's Detour rows, at 0.8 on 14 %.
pub const WALKER_EDGE_ERROR: f32 = 0.8;

/// A walker's meshes: one eroded by the footprint's half width, as Recast
/// erodes by an agent's radius (its borders within [`WALKER_EDGE_ERROR`]
/// cells of the eroded outline), then one by its half diagonal, which the
/// upright box clears whichever way the path runs.
#[derive(Clone, Debug)]
pub struct WalkerMeshes {
    /// The meshes, in the order queries try them.
    pub meshes: Vec<WalkMesh>,
    /// Indices of the objects whose faces are not walkable.
    pub forbidden: Vec<u32>,
}

/// The indices of `set`'s forbidden objects.
fn forbidden_objects(set: &ForbiddenSet) -> Vec<u32> {
    (0..set.objects.len() as u32)
        .filter(|&o| set.objects[o as usize])
        .collect()
}

impl WalkerMeshes {
    /// The two meshes' build parameters for `character`.
    ///
    /// # Errors
    /// [`NavmeshError::BadCharacter`] for a size that is not finite and
    /// positive.
    pub fn params(character: &Character) -> Result<[NavmeshParams; 2], NavmeshError> {
        let s = character.size;
        let foot = character.radius.unwrap_or(0.5 * s.x.max(s.z));
        let mut body = character.clone();
        body.radius = Some(foot);
        let first = NavmeshParams {
            edge_error: WALKER_EDGE_ERROR,
            ..NavmeshParams::for_character(&body)?
        };
        body.radius = Some(foot * std::f32::consts::SQRT_2);
        Ok([first, NavmeshParams::for_character(&body)?])
    }

    /// Builds both meshes of `scene` for `character`, its forbidden
    /// objects' faces not walkable.
    ///
    /// # Errors
    /// As [`WalkMesh::build`].
    pub fn build(scene: &Scene, character: &Character) -> Result<Self, NavmeshError> {
        let set = ForbiddenSet::resolve(scene, &character.forbidden);
        let meshes = Self::params(character)?
            .iter()
            .map(|params| WalkMesh::build_with(scene, params, &set))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            meshes,
            forbidden: forbidden_objects(&set),
        })
    }

    /// The meshes as the store keeps them.
    #[must_use]
    pub fn to_saved(&self) -> SavedNavmesh {
        SavedNavmesh {
            forbidden: self.forbidden.clone(),
            meshes: self.meshes.iter().map(WalkMesh::to_raw).collect(),
        }
    }

    /// The meshes of `saved` when they were built for `character` on
    /// `scene` (the same parameters and forbidden objects), `None` when
    /// they were built for another.
    ///
    /// # Errors
    /// [`NavmeshError::Invalid`] when a saved mesh's arrays do not make a
    /// mesh, or the character's size is bad.
    pub fn from_saved(
        saved: SavedNavmesh,
        scene: &Scene,
        character: &Character,
    ) -> Result<Option<Self>, NavmeshError> {
        let params = Self::params(character)?;
        let set = ForbiddenSet::resolve(scene, &character.forbidden);
        let same = saved.forbidden == forbidden_objects(&set)
            && saved.meshes.len() == params.len()
            && saved
                .meshes
                .iter()
                .zip(&params)
                .all(|(m, p)| m.params == *p);
        if !same {
            return Ok(None);
        }
        let meshes = saved
            .meshes
            .into_iter()
            .map(WalkMesh::from_raw)
            .collect::<Result<_, _>>()?;
        Ok(Some(Self {
            meshes,
            forbidden: saved.forbidden,
        }))
    }
}
