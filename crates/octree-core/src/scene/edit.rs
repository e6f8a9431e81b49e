//! Edits of a scene by object name: remove an object, add the objects of
//! another scene placed by a transform, move an object; a list of edits
//! applied in order gives a new validated [`Scene`].
//!
//! Frames: every transform is in the scene frame (world coordinates, Y
//! up). An added scene's coordinates are placed as a glTF node places its
//! mesh: scaled, then rotated, then translated. A move scales and rotates
//! the object about the centre of its bounding box, then translates it.
//! Markers stay where they are; an added scene's markers are not taken.

use glam::{DQuat, DVec3};

use super::{Scene, SceneBuilder, UpAxis};
use crate::error::SceneError;

/// Scale, then rotation, then translation (a glTF node's order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Metres, scene frame.
    pub translation: DVec3,
    /// A unit quaternion.
    pub rotation: DQuat,
    /// Per axis, not zero.
    pub scale: DVec3,
}

impl Default for Placement {
    fn default() -> Self {
        Self {
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
        }
    }
}

/// How far a rotation's length may be from 1 (it is normalised): values
/// written with four decimals, such as `[0, 0.7071, 0, 0.7071]`, pass.
pub const UNIT_TOLERANCE: f64 = 1e-3;

impl Placement {
    /// What is wrong with the placement, naming the part (`translation`,
    /// `rotation` or `scale`); `None` when it can be applied.
    #[must_use]
    pub fn fault(&self) -> Option<(&'static str, String)> {
        if !self.translation.is_finite() {
            return Some(("translation", format!("{} is not finite", self.translation)));
        }
        let q = self.rotation;
        if !q.is_finite() {
            return Some(("rotation", format!("{q} is not finite")));
        }
        if (q.length() - 1.0).abs() > UNIT_TOLERANCE {
            return Some((
                "rotation",
                format!("{q} is not a unit quaternion (length {})", q.length()),
            ));
        }
        if !self.scale.is_finite() || self.scale.cmpeq(DVec3::ZERO).any() {
            return Some((
                "scale",
                format!("{} is not finite and non-zero", self.scale),
            ));
        }
        None
    }

    /// `p` placed about `centre`: scaled and rotated about it, then
    /// translated.
    fn about(&self, centre: DVec3, p: DVec3) -> DVec3 {
        centre + self.translation + self.rotation.normalize() * (self.scale * (p - centre))
    }
}

/// One edit of a scene.
#[derive(Clone, Debug)]
pub enum SceneEdit {
    /// Remove the object of this name (as [`Scene::objects`] names it).
    Remove(String),
    /// Add the objects of `scene`, placed by `placement`; named `name` (all
    /// of them as one object) or else by their own names.
    Add {
        /// The scene whose objects are added (world coordinates, Y up).
        scene: Box<Scene>,
        /// The added object's name.
        name: Option<String>,
        /// Where they go.
        placement: Placement,
    },
    /// Move the object of this name: scaled and rotated about the centre
    /// of its bounds, then translated.
    Move {
        /// The object's name.
        name: String,
        /// How it moves.
        placement: Placement,
    },
}

/// Why an edit cannot be applied.
#[derive(Debug, thiserror::Error)]
pub enum EditError {
    /// A `remove` or `move` names an object the scene does not have.
    #[error("edit {edit}: {key}: no object {name:?} in the scene")]
    UnknownObject {
        /// The edit, counted from 1.
        edit: usize,
        /// `remove` or `move`.
        key: &'static str,
        /// The name.
        name: String,
    },
    /// An `add` would give an object a name the scene already has.
    #[error("edit {edit}: {key}: an object named {name:?} is already in the scene")]
    NameTaken {
        /// The edit, counted from 1.
        edit: usize,
        /// `name`, or `add` for a name of the added file.
        key: &'static str,
        /// The name.
        name: String,
    },
    /// A transform that cannot be applied.
    #[error("edit {edit}: {key}: {message}")]
    BadPlacement {
        /// The edit, counted from 1.
        edit: usize,
        /// `translation`, `rotation` or `scale`.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A moved or added object's triangles would be dropped by the
    /// scene's validation (beyond [`MAX_COORDINATE`](crate::MAX_COORDINATE) or of zero area: a
    /// translation or scale out of range).
    #[error(
        "edit {edit}: {name:?}: {dropped} of its {count} triangles would be dropped (out of range or of zero area)"
    )]
    Dropped {
        /// The last edit that placed the object, counted from 1.
        edit: usize,
        /// The object.
        name: String,
        /// Triangles that would be dropped.
        dropped: usize,
        /// Its triangles.
        count: usize,
    },
    /// The edited scene is not a scene (every triangle removed).
    #[error("after the edits: {0}")]
    Scene(#[from] SceneError),
}

/// An object being edited: its name, triangles in world coordinates, and
/// the last edit that placed it (none for an object left as it was).
struct Piece {
    name: String,
    triangles: Vec<[DVec3; 3]>,
    placed: Option<usize>,
}

impl Piece {
    fn centre(&self) -> DVec3 {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in self.triangles.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if lo.is_finite() {
            (lo + hi) * 0.5
        } else {
            DVec3::ZERO
        }
    }
}

/// A scene's objects as pieces (world coordinates), in object order.
fn pieces(scene: &Scene) -> Vec<Piece> {
    let mut out: Vec<Piece> = scene
        .objects()
        .iter()
        .map(|o| Piece {
            name: o.name.clone(),
            triangles: Vec::with_capacity(o.triangle_count as usize),
            placed: None,
        })
        .collect();
    for (t, object) in scene.triangle_objects().iter().enumerate() {
        let tri = scene.triangle(t).map(|p| scene.to_world(p));
        out[object.index()].triangles.push(tri);
    }
    out
}

/// Edit number `edit` applied to `objects`.
fn apply(objects: &mut Vec<Piece>, edit: usize, e: &SceneEdit) -> Result<(), EditError> {
    let find = |objects: &[Piece], key, name: &str| {
        objects
            .iter()
            .position(|o| o.name == name)
            .ok_or_else(|| EditError::UnknownObject {
                edit,
                key,
                name: name.to_owned(),
            })
    };
    let check = |placement: &Placement| match placement.fault() {
        Some((key, message)) => Err(EditError::BadPlacement { edit, key, message }),
        None => Ok(()),
    };
    match e {
        SceneEdit::Remove(name) => {
            let at = find(objects, "remove", name)?;
            objects.remove(at);
        }
        SceneEdit::Move { name, placement } => {
            check(placement)?;
            let at = find(objects, "move", name)?;
            let centre = objects[at].centre();
            for p in objects[at].triangles.iter_mut().flatten() {
                *p = placement.about(centre, *p);
            }
            objects[at].placed = Some(edit);
        }
        SceneEdit::Add {
            scene,
            name,
            placement,
        } => {
            check(placement)?;
            let mut added = pieces(scene);
            if let Some(name) = name {
                added = vec![Piece {
                    name: name.clone(),
                    triangles: added.into_iter().flat_map(|o| o.triangles).collect(),
                    placed: None,
                }];
            }
            let key = if name.is_some() { "name" } else { "add" };
            for piece in &mut added {
                if objects.iter().any(|o| o.name == piece.name) {
                    return Err(EditError::NameTaken {
                        edit,
                        key,
                        name: piece.name.clone(),
                    });
                }
                for p in piece.triangles.iter_mut().flatten() {
                    *p = placement.about(DVec3::ZERO, *p);
                }
                piece.placed = Some(edit);
            }
            objects.extend(added);
        }
    }
    Ok(())
}

impl Scene {
    /// This scene with `edits` applied in order (see the module docs for
    /// the frames): a new validated scene, its origin this scene's while
    /// the new bounds hold it (else their centre), so that the objects the
    /// edits leave keep their positions bit for bit. Objects keep their
    /// order; added ones come last.
    ///
    /// # Errors
    /// The first edit that cannot be applied ([`EditError`], numbered from
    /// 1), or [`EditError::Scene`] when no triangle is left.
    pub fn edited(&self, edits: &[SceneEdit]) -> Result<Self, EditError> {
        let mut objects = pieces(self);
        for (i, e) in edits.iter().enumerate() {
            apply(&mut objects, i + 1, e)?;
        }
        let mut builder = SceneBuilder::new("edited scene", UpAxis::Y).keep_origin(self.origin());
        let placed: Vec<(usize, String, usize)> = objects
            .iter()
            .filter_map(|p| p.placed.map(|e| (e, p.name.clone(), p.triangles.len())))
            .collect();
        for piece in objects {
            let object = builder.add_object(&piece.name);
            let base = builder.add_vertices(piece.triangles.iter().flatten().copied())?;
            for k in 0..piece.triangles.len() as u32 {
                builder.add_triangle(object, [base + 3 * k, base + 3 * k + 1, base + 3 * k + 2]);
            }
        }
        for m in self.markers() {
            builder.add_marker(&m.name, self.to_world(m.position));
        }
        let scene = builder.build()?;
        // A placed object whose triangles validation dropped would vanish
        // without a word.
        for (edit, name, count) in placed {
            let kept = scene
                .object_by_name(&name)
                .map_or(0, |o| scene.objects()[o.index()].triangle_count as usize);
            if kept < count {
                return Err(EditError::Dropped {
                    edit,
                    name,
                    dropped: count - kept,
                    count,
                });
            }
        }
        Ok(scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A floor and two boxes.
    fn scene() -> Scene {
        let mut b = SceneBuilder::new("t", UpAxis::Y);
        b.add_box(
            "floor",
            DVec3::new(-5.0, -0.1, -5.0),
            DVec3::new(5.0, 0.0, 5.0),
        )
        .unwrap();
        b.add_box(
            "crate",
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(2.0, 1.0, 3.0),
        )
        .unwrap();
        b.add_box(
            "door",
            DVec3::new(-1.0, 0.0, -0.1),
            DVec3::new(1.0, 2.0, 0.1),
        )
        .unwrap();
        b.add_marker("S", DVec3::new(0.0, 0.0, -3.0));
        b.build().unwrap()
    }

    /// World bounds of the object named `name`.
    fn bounds(scene: &Scene, name: &str) -> (DVec3, DVec3) {
        let id = scene.object_by_name(name).unwrap();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = -lo;
        for t in 0..scene.triangles().len() {
            if scene.triangle_objects()[t] == id {
                for p in scene.triangle(t) {
                    lo = lo.min(scene.to_world(p));
                    hi = hi.max(scene.to_world(p));
                }
            }
        }
        (lo, hi)
    }

    fn near(a: DVec3, b: DVec3) -> bool {
        a.distance(b) < 1e-5
    }

    #[test]
    fn removing_an_object_keeps_the_others_where_they_were() {
        let s = scene();
        let e = s.edited(&[SceneEdit::Remove("door".into())]).unwrap();
        assert!(e.object_by_name("door").is_none());
        assert_eq!(e.triangles().len(), s.triangles().len() - 12);
        for name in ["floor", "crate"] {
            let (a, b) = (bounds(&s, name), bounds(&e, name));
            assert!(near(a.0, b.0) && near(a.1, b.1), "{name}");
        }
        let m = |sc: &Scene| sc.to_world(sc.marker("S").unwrap().position);
        assert!(near(m(&s), m(&e)));
    }

    #[test]
    fn a_move_turns_about_the_bounds_centre_then_shifts() {
        let s = scene();
        // A quarter turn about y: the crate's 1 x 2 footprint becomes 2 x 1
        // about its centre (1.5, 0.5, 2), which then moves 3 m along x.
        let placement = Placement {
            translation: DVec3::new(3.0, 0.0, 0.0),
            rotation: DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2),
            scale: DVec3::ONE,
        };
        let e = s
            .edited(&[SceneEdit::Move {
                name: "crate".into(),
                placement,
            }])
            .unwrap();
        let (lo, hi) = bounds(&e, "crate");
        assert!(near(lo, DVec3::new(3.5, 0.0, 1.5)), "{lo}");
        assert!(near(hi, DVec3::new(5.5, 1.0, 2.5)), "{hi}");
        // Moves add up on the current placement.
        let shift = Placement {
            translation: DVec3::new(0.0, 1.0, 0.0),
            ..Placement::default()
        };
        let twice = s
            .edited(&[
                SceneEdit::Move {
                    name: "crate".into(),
                    placement,
                },
                SceneEdit::Move {
                    name: "crate".into(),
                    placement: shift,
                },
            ])
            .unwrap();
        let (lo2, _) = bounds(&twice, "crate");
        assert!(near(lo2, lo + DVec3::Y), "{lo2}");
    }

    #[test]
    fn an_added_scene_is_scaled_then_rotated_then_translated() {
        let s = scene();
        let mut b = SceneBuilder::new("box", UpAxis::Y);
        b.add_box("unit", DVec3::ZERO, DVec3::ONE).unwrap();
        let unit = b.build().unwrap();
        // (1, 1, 1) scaled by (2, 1, 1) is (2, 1, 1); a half turn about y
        // makes it (-2, 1, -1); translated by (0, 0, 4): (-2, 1, 3).
        let placement = Placement {
            translation: DVec3::new(0.0, 0.0, 4.0),
            rotation: DQuat::from_rotation_y(std::f64::consts::PI),
            scale: DVec3::new(2.0, 1.0, 1.0),
        };
        let e = s
            .edited(&[SceneEdit::Add {
                scene: Box::new(unit.clone()),
                name: Some("block".into()),
                placement,
            }])
            .unwrap();
        let (lo, hi) = bounds(&e, "block");
        assert!(near(lo, DVec3::new(-2.0, 0.0, 3.0)), "{lo}");
        assert!(near(hi, DVec3::new(0.0, 1.0, 4.0)), "{hi}");
        assert_eq!(e.objects().last().unwrap().name, "block");
        // Without a name the file's own names are used.
        let e = s
            .edited(&[SceneEdit::Add {
                scene: Box::new(unit),
                name: None,
                placement: Placement::default(),
            }])
            .unwrap();
        assert!(e.object_by_name("unit").is_some());
    }

    #[test]
    fn bad_edits_name_the_edit_and_the_key() {
        let s = scene();
        let err = |edits: &[SceneEdit]| s.edited(edits).unwrap_err().to_string();
        assert_eq!(
            err(&[
                SceneEdit::Remove("door".into()),
                SceneEdit::Remove("door".into())
            ]),
            "edit 2: remove: no object \"door\" in the scene"
        );
        let mut b = SceneBuilder::new("box", UpAxis::Y);
        b.add_box("crate", DVec3::ZERO, DVec3::ONE).unwrap();
        let other = b.build().unwrap();
        assert_eq!(
            err(&[SceneEdit::Add {
                scene: Box::new(other.clone()),
                name: None,
                placement: Placement::default(),
            }]),
            "edit 1: add: an object named \"crate\" is already in the scene"
        );
        assert!(
            err(&[SceneEdit::Add {
                scene: Box::new(other),
                name: Some("floor".into()),
                placement: Placement::default(),
            }])
            .starts_with("edit 1: name:")
        );
        let bad = |placement: Placement| {
            err(&[SceneEdit::Move {
                name: "crate".into(),
                placement,
            }])
        };
        let zero = Placement {
            scale: DVec3::new(1.0, 0.0, 1.0),
            ..Placement::default()
        };
        assert!(bad(zero).starts_with("edit 1: scale:"), "{}", bad(zero));
        let skew = Placement {
            rotation: DQuat::from_xyzw(0.0, 0.0, 0.0, 2.0),
            ..Placement::default()
        };
        assert!(bad(skew).contains("not a unit quaternion"), "{}", bad(skew));
        // Four decimals pass, normalised: a quarter turn as a user types it.
        #[expect(clippy::approx_constant, reason = "1/sqrt(2) as a user types it")]
        let typed = Placement {
            rotation: DQuat::from_xyzw(0.0, 0.7071, 0.0, 0.7071),
            ..Placement::default()
        };
        let e = s
            .edited(&[SceneEdit::Move {
                name: "crate".into(),
                placement: typed,
            }])
            .unwrap();
        let (lo, hi) = bounds(&e, "crate");
        assert!(
            near(lo, DVec3::new(0.5, 0.0, 1.5)) && near(hi, DVec3::new(2.5, 1.0, 2.5)),
            "{lo} {hi}"
        );
        let far = Placement {
            translation: DVec3::new(f64::NAN, 0.0, 0.0),
            ..Placement::default()
        };
        assert!(bad(far).starts_with("edit 1: translation:"));
        // A placement that sends an object out of range, or flattens it.
        let far = Placement {
            translation: DVec3::new(2e9, 0.0, 0.0),
            ..Placement::default()
        };
        assert_eq!(
            bad(far),
            "edit 1: \"crate\": 12 of its 12 triangles would be dropped (out of range or of zero area)"
        );
        let flat = Placement {
            scale: DVec3::new(1.0, 1e-30, 1.0),
            ..Placement::default()
        };
        assert!(bad(flat).contains("would be dropped"), "{}", bad(flat));
        // Removing everything leaves no scene.
        let all = ["floor", "crate", "door"].map(|n| SceneEdit::Remove(n.into()));
        assert!(err(&all).starts_with("after the edits:"));
    }
}
