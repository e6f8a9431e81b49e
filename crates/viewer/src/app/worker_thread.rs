//! The body of the worker thread ([`super::worker`] is the UI's side): it
//! takes the jobs the UI sent, drops the superseded ones, runs the rest one
//! at a time against the open scene and the character built over it, and
//! reports each step.

use std::collections::VecDeque;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, TryRecvError};
use std::time::Instant;

use glam::DVec3;
use octree_core::{BuildLimits, Scene, UpAxis};
use planner::Character;
use planner::PlanOptions;

use super::worker::{Job, Report, SceneSource, Stage, supersede};
use crate::draw_data::{self, BoxFilter};
use crate::session;

/// A scene the worker holds, with the up axis it was opened with.
type Loaded = (Arc<Scene>, UpAxis);

/// Takes the next job: drains the channel into `queue`, drops jobs that a
/// later one supersedes and hands out file jobs first (they need no scene
/// and are quick). Reports idle before it waits. `None` when the UI is
/// gone.
pub(super) fn next(
    jobs: &Receiver<Job>,
    queue: &mut VecDeque<Job>,
    received: &mut u64,
    send: &dyn Fn(Report),
) -> Option<Job> {
    loop {
        loop {
            match jobs.try_recv() {
                Ok(j) => {
                    *received += 1;
                    queue.push_back(j);
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    if queue.is_empty() {
                        return None;
                    }
                    break;
                }
            }
        }
        supersede(queue);
        let first = queue
            .iter()
            .position(|j| !j.kind().supersedable())
            .unwrap_or(0);
        if let Some(j) = queue.remove(first) {
            return Some(j);
        }
        send(Report::Idle(*received));
        match jobs.recv() {
            Ok(j) => {
                *received += 1;
                queue.push_back(j);
            }
            Err(_) => return None,
        }
    }
}

fn ms_since(clock: Instant) -> f64 {
    clock.elapsed().as_secs_f64() * 1e3
}

/// A character's structures, the character and the refinement they were
/// built with.
struct Model {
    name: String,
    character: Character,
    refine: u8,
    built: session::CharacterModel,
}

/// How serving one scene ended.
enum Served {
    /// The UI is gone.
    Quit,
    /// Another scene loaded.
    Loaded(Loaded),
    /// The scene was edited: the edited scene, and the character built
    /// over the scene before, from which the same character's structures
    /// are updated.
    Edited(Loaded, Option<Box<Model>>),
}

/// The worker's state between jobs.
struct Thread<'a> {
    jobs: &'a Receiver<Job>,
    send: &'a dyn Fn(Report),
    cancel: &'a Arc<AtomicBool>,
    queue: VecDeque<Job>,
    received: u64,
    pool: rayon::ThreadPool,
    limits: BuildLimits,
}

/// Runs jobs until the UI is gone.
pub(super) fn run(jobs: &Receiver<Job>, send: &dyn Fn(Report), cancel: &Arc<AtomicBool>) {
    let pool = match planner::octree_build::pool(None) {
        Ok(p) => p,
        Err(e) => {
            send(Report::Failed {
                stage: Stage::Start,
                message: e.to_string(),
            });
            return;
        }
    };
    let mut thread = Thread {
        jobs,
        send,
        cancel,
        queue: VecDeque::new(),
        received: 0,
        pool,
        limits: BuildLimits {
            cancel: Some(Arc::clone(cancel)),
            ..BuildLimits::default()
        },
    };
    let (mut loaded, mut before) = (None, None);
    loop {
        let scene = match loaded.take() {
            Some(s) => s,
            None => match thread.first_scene() {
                Some(s) => s,
                None => return,
            },
        };
        match thread.serve(&scene, before.take()) {
            Served::Quit => return,
            Served::Loaded(s) => loaded = Some(s),
            Served::Edited(s, model) => (loaded, before) = (Some(s), model),
        }
    }
}

impl Thread<'_> {
    fn next(&mut self) -> Option<Job> {
        next(self.jobs, &mut self.queue, &mut self.received, self.send)
    }

    /// Runs jobs until a scene loads; `None` when the UI is gone.
    fn first_scene(&mut self) -> Option<Loaded> {
        loop {
            let job = self.next()?;
            match job {
                Job::Load(source) => {
                    self.cancel.store(false, Ordering::Relaxed);
                    if let Some(s) = self.load(&source) {
                        return Some(s);
                    }
                }
                Job::ReadForbidden { character, path } => self.read_forbidden(character, &path),
                Job::WriteForbidden { path, text } => self.write_forbidden(&path, &text),
                _ => (self.send)(Report::Failed {
                    stage: Stage::NoScene,
                    message: "open a scene first".to_owned(),
                }),
            }
        }
    }

    /// Runs jobs against `scene` until another scene loads or the UI is
    /// gone; `before` is the character built over the scene before an
    /// edit, which the first build of the same character updates.
    fn serve(&mut self, scene: &Loaded, mut before: Option<Box<Model>>) -> Served {
        let (shared, up) = (&scene.0, scene.1);
        let scene = &**shared;
        let mut model: Option<Model> = None;
        loop {
            let Some(job) = self.next() else {
                return Served::Quit;
            };
            self.cancel.store(false, Ordering::Relaxed);
            match job {
                Job::Load(source) => {
                    // A failed or cancelled load keeps the current scene.
                    if let Some(s) = self.load(&source) {
                        return Served::Loaded(s);
                    }
                }
                Job::Character(character, refine) => {
                    // The old structures go before the new ones are built,
                    // but for the same character's over the scene before
                    // an edit, which it is updated from.
                    drop(model.take());
                    let base = before
                        .take()
                        .filter(|b| b.character == *character && b.refine == refine);
                    model = self.build(shared, (up, refine), &character, base.as_deref());
                }
                Job::Boxes(filter, eye) => self.boxes(model.as_ref(), &filter, eye),
                Job::Contacts => self.contacts(scene),
                Job::Samples(agent_size) => self.samples(scene, agent_size),
                Job::Navmesh(character) => self.navmesh(shared, &character, model.as_ref()),
                Job::Plan {
                    start,
                    goal,
                    options,
                } => self.plan(model.as_ref(), start, goal, &options),
                Job::Edit(edits) => {
                    if let Some(s) = self.edit(scene, up, &edits) {
                        return Served::Edited(s, model.map(Box::new));
                    }
                }
                Job::ReadForbidden { character, path } => self.read_forbidden(character, &path),
                Job::WriteForbidden { path, text } => self.write_forbidden(&path, &text),
            }
        }
    }

    /// Applies `edits` to `scene` and reports the edited scene (or why
    /// not); `None` when they cannot be applied, the scene kept.
    fn edit(&self, scene: &Scene, up: UpAxis, edits: &[octree_core::SceneEdit]) -> Option<Loaded> {
        (self.send)(Report::Started(Stage::Edit));
        let clock = Instant::now();
        match scene.edited(edits) {
            Ok(edited) => {
                let edited = Arc::new(edited);
                (self.send)(Report::Edited {
                    scene: Arc::clone(&edited),
                    edits: edits.len(),
                    ms: ms_since(clock),
                    mesh: draw_data::mesh_vertices(&edited),
                    grid: draw_data::grid_lines(&edited.bounds()),
                });
                Some((edited, up))
            }
            Err(e) => {
                (self.send)(Report::Failed {
                    stage: Stage::Edit,
                    message: e.to_string(),
                });
                None
            }
        }
    }

    /// Loads a scene and reports it (or why not); `None` when it failed or
    /// was cancelled through the cancel flag.
    fn load(&self, source: &SceneSource) -> Option<Loaded> {
        (self.send)(Report::Started(Stage::Load));
        let clock = Instant::now();
        let (loaded, name, up) = match source {
            SceneSource::File(path, up) => (
                session::load_scene(path, *up, Some(Arc::clone(self.cancel))),
                path.display().to_string(),
                *up,
            ),
            SceneSource::Demo => (
                Ok(crate::demo::demo_scene()),
                crate::demo::DEMO_NAME.to_owned(),
                UpAxis::Y,
            ),
            SceneSource::Paper => (
                crate::demo::paper_scene(),
                crate::demo::PAPER_NAME.to_owned(),
                UpAxis::Y,
            ),
        };
        let scene = match loaded {
            Ok(s) => Arc::new(s),
            Err(message) => {
                (self.send)(Report::Failed {
                    stage: Stage::Load,
                    message,
                });
                return None;
            }
        };
        let bounds = scene.bounds();
        (self.send)(Report::Loaded {
            scene: Arc::clone(&scene),
            source: source.clone(),
            name,
            load_ms: ms_since(clock),
            mesh: draw_data::mesh_vertices(&scene),
            grid: draw_data::grid_lines(&bounds),
        });
        Some((scene, up))
    }

    /// Builds `character` over `scene`, or updates it from `before` (the
    /// same character over the scene before an edit).
    fn build(
        &self,
        scene: &Arc<Scene>,
        (up, refine): (UpAxis, u8),
        character: &Character,
        before: Option<&Model>,
    ) -> Option<Model> {
        (self.send)(Report::Started(Stage::Build(character.name.clone())));
        let built = match before {
            Some(b) => session::update_character(&b.built, scene, &self.pool, &self.limits),
            None => {
                session::build_character(scene, up, character, refine, &self.pool, &self.limits)
            }
        };
        match built {
            Ok(m) => {
                let t = m.tree();
                (self.send)(Report::Built {
                    character: character.name.clone(),
                    build_ms: m.build_ms,
                    leaves: t.leaf_count(),
                    gray: t.gray_count(),
                    depth: t.max_leaf_level(),
                    updated: m.planner.setup.cache == planner::CacheUse::Updated,
                    note: m.note.clone(),
                });
                Some(Model {
                    name: character.name.clone(),
                    character: character.clone(),
                    refine,
                    built: m,
                })
            }
            Err(message) => {
                (self.send)(Report::Failed {
                    stage: Stage::Build(character.name.clone()),
                    message,
                });
                None
            }
        }
    }

    fn boxes(&self, model: Option<&Model>, filter: &BoxFilter, eye: Option<glam::Vec3>) {
        if let Some(m) = model {
            (self.send)(Report::Started(Stage::Boxes));
            (self.send)(Report::Boxes(draw_data::select_boxes(
                m.built.tree(),
                filter,
                eye,
            )));
        }
    }

    fn contacts(&self, scene: &Scene) {
        (self.send)(Report::Started(Stage::Contacts));
        let clock = Instant::now();
        (self.send)(
            match crate::screenshot::contacts(scene, &self.pool, &self.limits) {
                Ok(lines) => Report::Contacts {
                    lines,
                    ms: ms_since(clock),
                },
                Err(message) => Report::Failed {
                    stage: Stage::Contacts,
                    message,
                },
            },
        );
    }

    fn samples(&self, scene: &Scene, agent_size: f32) {
        (self.send)(Report::Started(Stage::Samples));
        (self.send)(
            match session::paper_samples(scene, agent_size, &self.pool, &self.limits) {
                Ok(samples) => {
                    let (points, total) = draw_data::sample_points(&samples);
                    Report::Samples { points, total }
                }
                Err(message) => Report::Failed {
                    stage: Stage::Samples,
                    message,
                },
            },
        );
    }

    fn navmesh(&self, scene: &Arc<Scene>, walker: &Character, model: Option<&Model>) {
        (self.send)(Report::Started(Stage::Navmesh));
        let clock = Instant::now();
        if walker.role == planner::Role::Crawl {
            (self.send)(match self.crawl_mesh(scene, walker, model) {
                Ok(mesh) => Report::Navmesh {
                    lines: mesh
                        .as_ref()
                        .map(draw_data::crawl_mesh_lines)
                        .unwrap_or_default(),
                    polygons: mesh.map_or(0, |m| m.stats.cells),
                    ms: ms_since(clock),
                },
                Err(message) => Report::Failed {
                    stage: Stage::Navmesh,
                    message,
                },
            });
            return;
        }
        let built = self
            .pool
            .install(|| planner::navmesh::WalkerMeshes::build(scene, walker));
        (self.send)(match built {
            Ok(meshes) => {
                let first = meshes.meshes.first();
                Report::Navmesh {
                    lines: first.map(draw_data::navmesh_lines).unwrap_or_default(),
                    polygons: first.map_or(0, planner::navmesh::WalkMesh::polygon_count),
                    ms: ms_since(clock),
                }
            }
            Err(e) => Report::Failed {
                stage: Stage::Navmesh,
                message: e.to_string(),
            },
        });
    }

    /// A crawler's navigation mesh, over its surface graph: the model
    /// built for it, else one built here.
    fn crawl_mesh(
        &self,
        scene: &Arc<Scene>,
        crawler: &Character,
        model: Option<&Model>,
    ) -> Result<Option<planner::surface::CrawlMesh>, String> {
        let mesh = |p: &planner::Planner| {
            p.surface_model()
                .and_then(|m| self.pool.install(|| m.build_crawl_mesh()))
        };
        if let Some(m) = model.filter(|m| m.name == crawler.name) {
            return Ok(mesh(&m.built.planner));
        }
        let built = session::build_character(
            scene,
            UpAxis::Y,
            crawler,
            planner::flight::DEFAULT_REFINE,
            &self.pool,
            &self.limits,
        )?;
        Ok(mesh(&built.planner))
    }

    fn plan(&self, model: Option<&Model>, start: DVec3, goal: DVec3, options: &PlanOptions) {
        let Some(m) = model else {
            (self.send)(Report::Failed {
                stage: Stage::Plan(None),
                message: "no character built yet".to_owned(),
            });
            return;
        };
        (self.send)(Report::Started(Stage::Plan(Some(m.name.clone()))));
        (self.send)(match m.built.plan(start, goal, options) {
            Ok(output) => Report::Planned {
                character: m.name.clone(),
                output: Box::new(output),
            },
            Err(message) => Report::Failed {
                stage: Stage::Plan(Some(m.name.clone())),
                message,
            },
        });
    }

    fn read_forbidden(&self, character: String, path: &Path) {
        let patterns = std::fs::read(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))
            .and_then(|bytes| {
                planner::forbidden::parse_forbidden(&bytes, path).map_err(|e| e.to_string())
            });
        (self.send)(Report::ForbiddenRead {
            character,
            path: path.to_path_buf(),
            patterns,
        });
    }

    fn write_forbidden(&self, path: &Path, text: &str) {
        let result = std::fs::write(path, text)
            .map_err(|e| format!("{}: cannot write: {e}", path.display()));
        (self.send)(Report::ForbiddenWritten {
            path: path.to_path_buf(),
            result,
        });
    }
}

#[cfg(test)]
mod tests;
