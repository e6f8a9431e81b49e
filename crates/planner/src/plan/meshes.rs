//! The planner's navigation meshes: attaching a walker's (Recast's, read
//! from or saved with the octree) or a crawler's, and trying them before
//! the surface graph.

use std::time::Instant;

use glam::Vec3;

use super::{CacheUse, Model, NAVMESH_PUSH, NAVMESH_ROUNDS, PlanError, Planner};
use crate::character::Role;
use crate::navmesh::{SavedNavmesh, WalkMesh, WalkerMeshes};
use crate::outcome::{Answer, Status};
use crate::store::{self, StoreError};
use crate::surface::{CrawlMesh, DEFAULT_WALK_SNAP, SurfaceModel, SurfaceOptions};

impl Planner {
    /// Walkers: builds the navigation meshes ([`WalkMesh`]) that queries
    /// try before the surface graph, and notes their time, polygons and
    /// bytes in [`Planner::setup`]: the meshes of [`WalkerMeshes`] (up to
    /// two), and the faces' edge walk that lays their paths
    /// ([`SurfaceModel::prepare_drape`], in the time and bytes). A query
    /// takes the first mesh's path laid on the faces
    /// ([`SurfaceModel::lay_checked`]: where the box meets a wall,
    /// the corners move out of their bends, 5 cm at a time, up
    /// to 10 times), else the second mesh's, else the
    /// surface graph's. With a saved octree the meshes are read from it
    /// when they are this walker's (same sizes and forbidden objects),
    /// else built and saved with it ([`Setup::navmesh_cache`](super::Setup::navmesh_cache)). Crawlers
    /// get their own mesh instead ([`CrawlMesh`], read and saved the same
    /// way).
    /// Returns whether the planner has meshes (walkers and crawlers).
    ///
    /// # Errors
    /// [`PlanError::Navmesh`] when a mesh cannot be built;
    /// [`PlanError::Store`] when the saved octree's meshes are damaged or
    /// the file cannot be written.
    pub fn attach_navmesh(&mut self) -> Result<bool, PlanError> {
        if self.character.role == Role::Crawl {
            return self.attach_crawl_mesh();
        }
        if self.character.role != Role::Walk {
            return Ok(false);
        }
        let clock = Instant::now();
        // The saved octree's meshes when they are this walker's.
        let saved = self.stored_navmesh.take();
        let had_meshes = saved.is_some();
        let stored = match (saved, &self.saved_at) {
            (Some(saved), Some(path)) => {
                WalkerMeshes::from_saved(saved, &self.scene, &self.character).map_err(|e| {
                    StoreError::Bad {
                        path: path.clone(),
                        message: e.to_string(),
                    }
                })?
            }
            _ => None,
        };
        let read = stored.is_some();
        let walker = match stored {
            Some(walker) => walker,
            None => WalkerMeshes::build(&self.scene, &self.character)?,
        };
        let ground = match &mut self.model {
            Model::Surface(model) => model.prepare_drape(),
            Model::Flight(..) => 0,
        };
        let saved = (self.saved_at.is_some() && !read).then(|| walker.to_saved());
        self.keep_meshes(clock, (read, had_meshes), saved.as_ref())?;
        let meshes = walker.meshes;
        self.setup.navmesh_polygons = Some(meshes.iter().map(WalkMesh::polygon_count).sum());
        self.setup.navmesh_bytes =
            Some(meshes.iter().map(WalkMesh::heap_bytes).sum::<usize>() + ground);
        self.navmesh = meshes;
        Ok(true)
    }

    /// Crawlers: builds the navigation mesh ([`CrawlMesh`]) queries try
    /// before the surface graph, and notes its time, cells and bytes in
    /// [`Planner::setup`]. With a saved octree the mesh is read from it
    /// when it is this crawler's (same body and usable faces), else built
    /// and saved with it. A query takes the mesh's path when it passes
    /// [`SurfaceModel::check_path`], else the graph's.
    fn attach_crawl_mesh(&mut self) -> Result<bool, PlanError> {
        let Model::Surface(model) = &self.model else {
            return Ok(false);
        };
        let clock = Instant::now();
        let saved = self.stored_navmesh.take().and_then(|s| s.crawl);
        let had_mesh = saved.is_some();
        let stored = match (saved, &self.saved_at) {
            (Some(raw), Some(path)) => {
                CrawlMesh::from_raw(raw, model).map_err(|message| StoreError::Bad {
                    path: path.clone(),
                    message,
                })?
            }
            _ => None,
        };
        let read = stored.is_some();
        let Some(mesh) = stored.or_else(|| model.build_crawl_mesh()) else {
            return Ok(false);
        };
        let saved = (self.saved_at.is_some() && !read).then(|| SavedNavmesh {
            forbidden: Vec::new(),
            meshes: Vec::new(),
            crawl: Some(mesh.to_raw(model)),
        });
        self.keep_meshes(clock, (read, had_mesh), saved.as_ref())?;
        self.setup.navmesh_polygons = Some(mesh.stats.cells);
        self.setup.navmesh_bytes = Some(mesh.stats.bytes);
        self.crawl_mesh = Some(mesh);
        Ok(true)
    }

    /// Notes the meshes' setup time (from `clock`) and how the saved
    /// octree served them (`read` from it; it `had` meshes), and writes
    /// `saved` into it when given.
    fn keep_meshes(
        &mut self,
        clock: Instant,
        (read, had): (bool, bool),
        saved: Option<&SavedNavmesh>,
    ) -> Result<(), PlanError> {
        self.setup.navmesh_ms = Some(clock.elapsed().as_secs_f64() * 1e3);
        self.setup.navmesh_cache = Some(match (&self.saved_at, read, had) {
            (None, ..) => CacheUse::Built,
            (Some(_), true, _) => CacheUse::Hit,
            (Some(_), false, true) => CacheUse::Rebuilt,
            (Some(_), false, false) => CacheUse::Written,
        });
        if let (Some(path), Some(saved)) = (&self.saved_at, saved) {
            let write = Instant::now();
            store::save(path, &self.header, self.tree(), None, Some(saved))?;
            let ms = write.elapsed().as_secs_f64() * 1e3;
            self.setup.store_write_ms = Some(self.setup.store_write_ms.unwrap_or(0.0) + ms);
        }
        Ok(())
    }

    /// [`Planner::attach_navmesh`], except that a mesh Recast's pipeline
    /// cannot make (it gives up on some contours) leaves the surface graph
    /// answering, with a warning in [`Setup::warnings`](super::Setup::warnings)
    /// (what `planner plan --navmesh` and [`PlannerBuilder::navmesh`](super::PlannerBuilder::navmesh) do).
    ///
    /// # Errors
    /// [`PlanError::Store`] when the saved octree's meshes are damaged or
    /// the file cannot be written.
    pub fn attach_navmesh_or_warn(&mut self) -> Result<bool, PlanError> {
        match self.attach_navmesh() {
            Err(e @ PlanError::Navmesh(_)) => {
                let warning = format!("{e} (the surface graph answers)");
                log::debug!("{}: {warning}", self.character.name);
                self.setup.warnings.push(warning);
                Ok(false)
            }
            other => other,
        }
    }

    /// Crawlers: the navigation mesh, when attached.
    #[must_use]
    pub fn crawl_mesh(&self) -> Option<&CrawlMesh> {
        self.crawl_mesh.as_ref()
    }

    /// The navigation meshes, when attached: eroded by the footprint's
    /// half width, then by its half diagonal.
    #[must_use]
    pub fn navmeshes(&self) -> &[WalkMesh] {
        &self.navmesh
    }

    /// The first navigation mesh's path that passes the check (a walker's
    /// laid on the faces), with the milliseconds its check took; `None`
    /// without meshes or where none does. `clock` started with the query.
    pub(super) fn plan_on_meshes(
        &self,
        model: &SurfaceModel,
        (s, g): (Vec3, Vec3),
        options: &SurfaceOptions,
        clock: Instant,
    ) -> Option<(Answer, f64)> {
        if let Some(found) = self.walk_on_meshes(model, (s, g), options, (clock, false)) {
            return Some(found);
        }
        // Ends the graph's components keep apart: the partial path to the
        // node it would end at, on a mesh and then on to that node.
        if !self.navmesh.is_empty()
            && let Some(end) = model.partial_end(s, g, options)
            && let Some((mut laid, check_ms)) =
                self.walk_on_meshes(model, (s, end), options, (clock, true))
        {
            laid.status = Status::Partial;
            laid.goal_snap = 0.0;
            return Some((laid, check_ms));
        }
        let mut path = model.plan_on_crawl_mesh(self.crawl_mesh.as_ref()?, s, g, options)?;
        let check = Instant::now();
        model.check_path(&path).ok()?;
        let check_ms = check.elapsed().as_secs_f64() * 1e3;
        path.plan_ms = clock.elapsed().as_secs_f64() * 1e3 - check_ms;
        Some((path, check_ms))
    }

    /// The first walker's mesh path from `s` to `g` that passes the check
    /// once laid on the faces. With `onto_goal`, the path goes on to `g`
    /// itself where the mesh's ends short of it (the mesh is eroded, and
    /// snaps an end onto itself): that last leg is laid and checked with
    /// the rest.
    fn walk_on_meshes(
        &self,
        model: &SurfaceModel,
        (s, g): (Vec3, Vec3),
        options: &SurfaceOptions,
        (clock, onto_goal): (Instant, bool),
    ) -> Option<(Answer, f64)> {
        let snap = options.snap.unwrap_or(DEFAULT_WALK_SNAP);
        for mesh in &self.navmesh {
            let mut found = mesh.find_path(s, g, snap, options.node_budget);
            if found.status != Status::Found {
                continue;
            }
            if onto_goal
                && found
                    .waypoints
                    .last()
                    .is_some_and(|&w| w.distance(g) > 1e-4)
            {
                found.waypoints.push(g);
            }
            let laid = model
                .lay_checked(&found.waypoints, NAVMESH_PUSH, NAVMESH_ROUNDS)
                .or_else(|| {
                    // The body may not fit at an end the mesh put it (a
                    // border cuts a wall's corner by up to the edge error):
                    // the mesh's path from and to where the graph puts the
                    // ends, where it fits.
                    let mut w = found.waypoints.clone();
                    let last = w.len().checked_sub(1)?;
                    let ends = (model.attach_point(s, snap)?, model.attach_point(g, snap)?);
                    if ends.0.distance(w[0]) <= model.eps()
                        && ends.1.distance(w[last]) <= model.eps()
                    {
                        return None;
                    }
                    (w[0], w[last]) = ends;
                    model.lay_checked(&w, NAVMESH_PUSH, NAVMESH_ROUNDS)
                });
            if let Some((mut laid, check_ms)) = laid {
                laid.start_snap = laid.waypoints[0].distance(s);
                laid.goal_snap = laid.waypoints[laid.waypoints.len() - 1].distance(g);
                laid.expanded = found.expanded;
                laid.plan_ms = clock.elapsed().as_secs_f64() * 1e3 - check_ms;
                return Some((laid, check_ms));
            }
        }
        None
    }
}
