//! The navigation meshes of a walker whose body is an upright box: the
//! pair the planner tries before the surface graph, built, saved and read
//! back together.

use octree_core::Scene;
use rayon::prelude::*;

use super::{NavmeshError, NavmeshParams, SavedNavmesh, WalkMesh};
use crate::character::Character;
use crate::forbidden::ForbiddenSet;

/// How far the first mesh's borders may leave the eroded outline, in
/// cells (Recast's demo: 1.3): at 1.3 the box's corners meet a wall on
/// the first lay of 58 % of dungeon's Detour rows, at 0.8 on 14 %. Where
/// Recast's contours fail at 0.8 (`rerecast` gives up on some, as on
/// Recast's `undulating.obj`), the first mesh is built at 1.3.
pub const WALKER_EDGE_ERROR: f32 = 0.8;

/// Recast demo's edge error, the first mesh's fallback.
const RECAST_EDGE_ERROR: f32 = 1.3;

/// A walker's meshes: one eroded by the footprint's half width, as Recast
/// erodes by an agent's radius (its borders within [`WALKER_EDGE_ERROR`]
/// cells of the eroded outline, or 1.3 where that fails), then one by its
/// half diagonal, which the upright box clears whichever way the path
/// runs (at 1.3 cells, or 0.8). A mesh none of whose parameters build is
/// left out (on `undulating.obj` the second: the queries it would have
/// answered go to the surface graph).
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
    /// The build parameters each mesh may have for `character`, in the
    /// order they are tried: the first mesh at [`WALKER_EDGE_ERROR`], then
    /// at Recast's 1.3; the second at 1.3, then at 0.8.
    ///
    /// # Errors
    /// [`NavmeshError::BadCharacter`] for a size that is not finite and
    /// positive.
    pub fn params(character: &Character) -> Result<[Vec<NavmeshParams>; 2], NavmeshError> {
        let s = character.size;
        let foot = character.radius.unwrap_or(0.5 * s.x.max(s.z));
        let mut body = character.clone();
        body.radius = Some(foot);
        let first = NavmeshParams::for_character(&body)?;
        let tight = NavmeshParams {
            edge_error: WALKER_EDGE_ERROR,
            ..first
        };
        let plain = NavmeshParams {
            edge_error: RECAST_EDGE_ERROR,
            ..first
        };
        body.radius = Some(foot * std::f32::consts::SQRT_2);
        let wide = NavmeshParams::for_character(&body)?;
        let wide_tight = NavmeshParams {
            edge_error: WALKER_EDGE_ERROR,
            ..wide
        };
        Ok([vec![tight, plain], vec![wide, wide_tight]])
    }

    /// Builds the meshes of `scene` for `character`, its forbidden
    /// objects' faces not walkable: each from the first of its
    /// [`WalkerMeshes::params`] that builds, left out when none does.
    ///
    /// Both are built at once on the current rayon pool.
    ///
    /// # Errors
    /// As [`WalkMesh::build`] when no mesh builds: the first failure.
    pub fn build(scene: &Scene, character: &Character) -> Result<Self, NavmeshError> {
        let set = ForbiddenSet::resolve(scene, &character.forbidden);
        // The meshes at once (each build is sequential and the same on any
        // thread).
        let built: Vec<Result<WalkMesh, NavmeshError>> = Self::params(character)?
            .into_par_iter()
            .map(|candidates| {
                let mut error = None;
                for params in &candidates {
                    match WalkMesh::build_with(scene, params, &set) {
                        Ok(mesh) => return Ok(mesh),
                        Err(e) => {
                            error.get_or_insert(e);
                        }
                    }
                }
                Err(error.unwrap_or(NavmeshError::EmptyScene))
            })
            .collect();
        let mut meshes = Vec::with_capacity(built.len());
        let mut first_error = None;
        for b in built {
            match b {
                Ok(mesh) => meshes.push(mesh),
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        if meshes.is_empty()
            && let Some(e) = first_error
        {
            return Err(e);
        }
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
            crawl: None,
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
        // Each saved mesh one of the candidates, in slot order (a mesh
        // that failed then fails again: the build is deterministic).
        let mut slots = params.iter();
        let same = saved.forbidden == forbidden_objects(&set)
            && !saved.meshes.is_empty()
            && saved
                .meshes
                .iter()
                .all(|m| slots.any(|candidates| candidates.contains(&m.params)));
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
