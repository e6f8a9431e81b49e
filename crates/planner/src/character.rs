//! Characters and their TOML profiles.
//!
//! ```toml
//! [characters.rabbit]
//! role = "walk"             # "fly" | "walk" | "crawl"
//! size = [0.3, 0.3, 0.4]    # bounding box: width, height, length in metres
//! radius = 0.15             # optional: a sphere or cylinder instead of the box
//! max_slope_deg = 30        # walkers (default 45)
//! max_step = 0.1            # walkers: highest step (default a quarter of the height)
//! recast_filters = true     # walkers: stand only where Recast would (default false)
//! speed = 1.5               # m/s, for exported animation (default 1)
//! forbidden = ["river*"]    # object names or globs
//! forbidden_file = "forbidden/rabbit.txt"   # the paper's text format, relative to this file
//! ```
//! Unknown keys are an error; every error names the file and the key.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::Vec3;
use octree_core::OctreeError;
use serde::Deserialize;

use crate::forbidden::{ForbiddenError, parse_forbidden};

/// How a character moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Flies: free space, no gravity (eagle, drone).
    Fly,
    /// Walks on the ground under gravity (rabbit).
    Walk,
    /// Crawls on any surface of any object (squirrel, gecko).
    Crawl,
}

impl Role {
    /// The role's name in profiles and JSON.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Fly => "fly",
            Self::Walk => "walk",
            Self::Crawl => "crawl",
        }
    }
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A character: how it moves and how big it is. Lengths in metres, angles in
/// radians.
#[derive(Clone, Debug, PartialEq)]
pub struct Character {
    /// Profile name.
    pub name: String,
    /// How it moves.
    pub role: Role,
    /// Bounding box: width (x), height (y), length (z); all positive.
    pub size: Vec3,
    /// A sphere or cylinder radius used instead of the box, if given.
    pub radius: Option<f32>,
    /// Steepest walkable slope (walkers), in `[0, pi/2)`.
    pub max_slope_rad: f32,
    /// Highest step between faces or objects (walkers), at least 0.
    pub max_step: f32,
    /// Walkers: stand only where Recast's walkability filters and erosion
    /// would keep a walkable span: never within the footprint's half width
    /// of a ledge (a drop deeper than `max_step`) or of a face the
    /// character may not stand on (too steep, or forbidden) between a step
    /// below the feet and the top of the box. (Recast's low-height filter
    /// is the box's clearance already.) Off by default: the box alone
    /// decides, and squeezes past steep slopes that Recast erodes round.
    pub recast_filters: bool,
    /// Speed for exported animation, m/s, positive.
    pub speed: f32,
    /// Names or globs (`*`, `?`) of objects it may not touch: the profile's
    /// list followed by its file's, each pattern once.
    pub forbidden: Vec<String>,
}

impl Character {
    /// A character with defaults for everything but role and size.
    #[must_use]
    pub fn new(name: &str, role: Role, size: Vec3) -> Self {
        Self {
            name: name.to_owned(),
            role,
            size,
            radius: None,
            max_slope_rad: 45f32.to_radians(),
            max_step: size.y / 4.0,
            recast_filters: false,
            speed: 1.0,
            forbidden: Vec::new(),
        }
    }

    /// The largest edge of the bounding box (`L` of the paper's 2/3 rule).
    #[must_use]
    pub fn largest_edge(&self) -> f32 {
        self.size.max_element()
    }

    /// The smallest edge of the bounding box (the paper's sample spacing).
    #[must_use]
    pub fn smallest_edge(&self) -> f32 {
        self.size.min_element()
    }

    /// Checks that the box is finite and positive on every axis (a
    /// profile file guarantees it; a `Character` built in code may not).
    ///
    /// # Errors
    /// [`OctreeError::InvalidParameter`] with the character's name and size.
    pub fn check_size(&self) -> Result<(), OctreeError> {
        let s = self.size;
        if s.is_finite() && s.min_element() > 0.0 {
            return Ok(());
        }
        Err(OctreeError::InvalidParameter {
            name: format!("size of character {:?}", self.name),
            message: format!("must be finite and positive on every axis, not {s}"),
        })
    }

    /// Half the bounding box.
    #[must_use]
    pub fn half_extents(&self) -> Vec3 {
        self.size * 0.5
    }
}

/// Why a profile file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}", path = path.display())]
    Io {
        /// The profile file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The TOML does not parse or has unknown or mistyped keys.
    #[error("{path}: {message}", path = path.display())]
    Toml {
        /// The profile file.
        path: PathBuf,
        /// The parser's message (with line and key), on one line.
        message: String,
    },
    /// A value is out of its range.
    #[error("{path}: {key}: {message}", path = path.display())]
    Value {
        /// The profile file.
        path: PathBuf,
        /// The key (`characters.rabbit.size`).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The forbidden-objects file of a character is bad.
    #[error("{path}: characters.{character}.forbidden_file: {source}", path = path.display())]
    Forbidden {
        /// The profile file.
        path: PathBuf,
        /// The character.
        character: String,
        /// The forbidden file's error (it names its own file and line).
        #[source]
        source: ForbiddenError,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    characters: BTreeMap<String, RawCharacter>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCharacter {
    role: Role,
    size: [f32; 3],
    radius: Option<f32>,
    max_slope_deg: Option<f32>,
    max_step: Option<f32>,
    recast_filters: Option<bool>,
    speed: Option<f32>,
    forbidden: Option<Vec<String>>,
    forbidden_file: Option<String>,
}

/// The characters of a profile file, by name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profiles {
    characters: BTreeMap<String, Character>,
}

impl Profiles {
    /// Reads a profile file; `forbidden_file`s are read relative to it.
    ///
    /// # Errors
    /// An unreadable file, bad TOML, an unknown key, a value out of range or
    /// a bad forbidden file: each names the file and the key.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ProfileError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ProfileError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let folder = path.parent().unwrap_or(Path::new("."));
        Self::from_toml(&text, path, Some(folder))
    }

    /// Parses profile text; `path` names it in errors, `folder` is where
    /// `forbidden_file`s are read from (`None` refuses them).
    ///
    /// # Errors
    /// As [`Profiles::load`].
    pub fn from_toml(text: &str, path: &Path, folder: Option<&Path>) -> Result<Self, ProfileError> {
        let raw: RawFile = toml::from_str(text).map_err(|e| ProfileError::Toml {
            path: path.to_path_buf(),
            message: e
                .to_string()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" "),
        })?;
        let mut characters = BTreeMap::new();
        for (name, c) in raw.characters {
            let character = Self::check(&name, c, path, folder)?;
            characters.insert(name, character);
        }
        Ok(Self { characters })
    }

    #[expect(
        clippy::too_many_lines,
        reason = "one check per profile key, in the order the file format lists them"
    )]
    fn check(
        name: &str,
        raw: RawCharacter,
        path: &Path,
        folder: Option<&Path>,
    ) -> Result<Character, ProfileError> {
        let bad = |key: &str, message: String| ProfileError::Value {
            path: path.to_path_buf(),
            key: format!("characters.{name}.{key}"),
            message,
        };
        let positive = |key: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(bad(
                    key,
                    format!("must be a finite positive number, not {v}"),
                ))
            }
        };
        for v in raw.size {
            positive("size", v)?;
        }
        let size = Vec3::from(raw.size);
        let mut character = Character::new(name, raw.role, size);
        character.radius = raw.radius.map(|r| positive("radius", r)).transpose()?;
        if let Some(deg) = raw.max_slope_deg {
            if !(0.0..90.0).contains(&deg) {
                return Err(bad(
                    "max_slope_deg",
                    format!("must be in [0, 90), not {deg}"),
                ));
            }
            character.max_slope_rad = deg.to_radians();
        }
        if let Some(step) = raw.max_step {
            if !(step.is_finite() && step >= 0.0) {
                return Err(bad(
                    "max_step",
                    format!("must be a finite number >= 0, not {step}"),
                ));
            }
            character.max_step = step;
        }
        character.recast_filters = raw.recast_filters.unwrap_or(false);
        if let Some(speed) = raw.speed {
            character.speed = positive("speed", speed)?;
        }
        for (i, pattern) in raw.forbidden.iter().flatten().enumerate() {
            if pattern.trim().is_empty() || pattern.chars().any(char::is_control) {
                return Err(bad(
                    &format!("forbidden[{i}]"),
                    format!("{pattern:?} is not an object name"),
                ));
            }
            let pattern = pattern.trim().to_owned();
            if !character.forbidden.contains(&pattern) {
                character.forbidden.push(pattern);
            }
        }
        if let Some(file) = raw.forbidden_file {
            let Some(folder) = folder else {
                return Err(bad(
                    "forbidden_file",
                    "no folder to read it from".to_owned(),
                ));
            };
            let full = folder.join(&file);
            let names = std::fs::read(&full)
                .map_err(|e| {
                    bad(
                        "forbidden_file",
                        format!("cannot read {}: {e}", full.display()),
                    )
                })
                .and_then(|bytes| {
                    parse_forbidden(&bytes, &full).map_err(|source| ProfileError::Forbidden {
                        path: path.to_path_buf(),
                        character: name.to_owned(),
                        source,
                    })
                })?;
            for name in names {
                if !character.forbidden.contains(&name) {
                    character.forbidden.push(name);
                }
            }
        }
        Ok(character)
    }

    /// The character called `name`.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<&Character> {
        self.characters.get(name)
    }

    /// All character names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.characters.keys().map(String::as_str)
    }
}
