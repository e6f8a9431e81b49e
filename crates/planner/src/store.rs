//! Saved octrees (`planner build --out FILE`, reused by `plan` and
//! `batch`): a file that names what it was built from, so a stale one is
//! rebuilt and a damaged one is refused.
//!
//! Layout, all integers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic number [`MAGIC`] |
//! | 4 | format version [`FORMAT_VERSION`] |
//! | 8 | body length `n` |
//! | `n` | body: postcard of the [`StoreHeader`], then of the octree's arrays |
//! | 8 | FNV-1a 64 of everything before |
//!
//! The checksum catches any single flipped byte (every FNV-1a step is a
//! bijection of its state, so a changed byte changes the result); the
//! decoded octree is checked again by [`LinearOctree::from_raw`]. Files are
//! written to a temporary file beside the target and renamed into place, so
//! a reader never sees half a file.

use std::io::Write;
use std::path::{Path, PathBuf};

use octree_core::{LinearOctree, RawOctree, Scene, UpAxis};
use serde::{Deserialize, Serialize};

/// The first bytes of every saved octree.
pub const MAGIC: [u8; 8] = *b"OCTPLAN\x1a";

/// The layout version this planner writes and reads.
pub const FORMAT_VERSION: u32 = 1;

const PREFIX: usize = 8 + 4 + 8;

/// What a saved octree was built for: it is reused only when all of it
/// matches (DESIGN section 6: file hash, up axis, mode, parameters).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoreHeader {
    /// [`scene_hash`] of the scene it was built from.
    pub scene_hash: u64,
    /// The up axis the scene was loaded with.
    pub up_z: bool,
    /// Mode and parameters.
    pub build: BuildKey,
}

/// Which structure, with every parameter that changes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BuildKey {
    /// A flying character's configuration-space octree.
    Flight {
        /// The character's box, metres.
        size: [f32; 3],
        /// Levels refined below the 2/3 rule near geometry.
        refine: u8,
    },
    /// An occupancy octree (`build --mode sampled`).
    Occupancy {
        /// `true` for `--cell-size`, `false` for `--agent-size`.
        cell_size: bool,
        /// The size, metres.
        value: f32,
        /// `true` for the paper's samples, `false` for voxelisation.
        samples: bool,
    },
    /// A triangle octree (`build --mode triangles`).
    Triangles {
        /// Triangles a leaf may hold before it splits.
        max_per_leaf: u32,
        /// Deepest level.
        max_depth: u8,
    },
}

impl StoreHeader {
    /// The header for `build` of `scene` loaded with `up`.
    #[must_use]
    pub fn new(scene: &Scene, up: UpAxis, build: BuildKey) -> Self {
        Self {
            scene_hash: scene_hash(scene),
            up_z: up == UpAxis::Z,
            build,
        }
    }
}

/// Why a saved octree could not be used.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// Reading or writing failed.
    #[error("{path}: {message}: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done.
        message: &'static str,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a saved octree, of another version, truncated or
    /// damaged.
    #[error("{path}: {message}", path = path.display())]
    Bad {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// FNV-1a, 64 bits: small, stable across platforms and versions.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn bytes(&mut self, data: &[u8]) {
        for &b in data {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// A hash of everything of a scene that a build reads: its origin, vertex
/// positions, triangles, their objects and the object names.
#[must_use]
pub fn scene_hash(scene: &Scene) -> u64 {
    let mut h = Fnv::new();
    for c in scene.origin().to_array() {
        h.bytes(&c.to_le_bytes());
    }
    for p in scene.positions() {
        for c in p.to_array() {
            h.bytes(&c.to_le_bytes());
        }
    }
    for (t, o) in scene.triangles().iter().zip(scene.triangle_objects()) {
        for i in t {
            h.bytes(&i.to_le_bytes());
        }
        h.bytes(&(o.index() as u64).to_le_bytes());
    }
    for o in scene.objects() {
        h.bytes(&(o.name.len() as u64).to_le_bytes());
        h.bytes(o.name.as_bytes());
    }
    h.0
}

#[derive(Serialize, Deserialize)]
struct StoredOctree {
    root_min: [f32; 3],
    root_size: f32,
    depth: u8,
    gray: Vec<u64>,
    payload_kind: u8,
    payload_start: Vec<u32>,
    payload: Vec<u32>,
    samples: Vec<[f32; 3]>,
}

/// The bytes of a saved octree.
///
/// # Errors
/// Never in practice (postcard into a vector).
pub fn encode(header: &StoreHeader, tree: &LinearOctree) -> Result<Vec<u8>, postcard::Error> {
    let raw = tree.to_raw();
    let stored = StoredOctree {
        root_min: raw.root_min,
        root_size: raw.root_size,
        depth: raw.depth,
        gray: raw.gray,
        payload_kind: raw.payload_kind,
        payload_start: raw.payload_start,
        payload: raw.payload,
        samples: raw.samples,
    };
    let mut body = postcard::to_stdvec(header)?;
    body.extend(postcard::to_stdvec(&stored)?);
    let mut out = Vec::with_capacity(PREFIX + body.len() + 8);
    out.extend(MAGIC);
    out.extend(FORMAT_VERSION.to_le_bytes());
    out.extend((body.len() as u64).to_le_bytes());
    out.extend(body);
    let mut h = Fnv::new();
    h.bytes(&out);
    out.extend(h.0.to_le_bytes());
    Ok(out)
}

/// Writes `tree` to `path` through a temporary file in the same folder.
///
/// # Errors
/// [`StoreError::Io`] when the file cannot be written.
pub fn save(path: &Path, header: &StoreHeader, tree: &LinearOctree) -> Result<(), StoreError> {
    let io = |message, source| StoreError::Io {
        path: path.to_path_buf(),
        message,
        source,
    };
    let bytes = encode(header, tree).map_err(|e| StoreError::Bad {
        path: path.to_path_buf(),
        message: format!("cannot encode: {e}"),
    })?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut file =
        tempfile::NamedTempFile::new_in(folder).map_err(|e| io("cannot create a file", e))?;
    file.write_all(&bytes)
        .and_then(|()| file.as_file().sync_all())
        .map_err(|e| io("cannot write", e))?;
    file.persist(path)
        .map_err(|e| io("cannot rename into place", e.error))?;
    Ok(())
}

/// A checked saved octree: its header, and the undecoded octree.
pub struct Stored {
    /// What it was built for.
    pub header: StoreHeader,
    body: Vec<u8>,
    octree_at: usize,
    path: PathBuf,
}

impl Stored {
    /// The octree, checked against its invariants and against a scene of
    /// `triangles` triangles.
    ///
    /// # Errors
    /// [`StoreError::Bad`] when it does not decode or breaks an invariant.
    pub fn octree(&self, triangles: usize) -> Result<LinearOctree, StoreError> {
        let bad = |message: String| StoreError::Bad {
            path: self.path.clone(),
            message,
        };
        let (s, rest): (StoredOctree, &[u8]) =
            postcard::take_from_bytes(&self.body[self.octree_at..])
                .map_err(|e| bad(format!("cannot decode the octree: {e}")))?;
        if !rest.is_empty() {
            return Err(bad(format!("{} stray bytes after the octree", rest.len())));
        }
        let raw = RawOctree {
            root_min: s.root_min,
            root_size: s.root_size,
            depth: s.depth,
            gray: s.gray,
            payload_kind: s.payload_kind,
            payload_start: s.payload_start,
            payload: s.payload,
            samples: s.samples,
        };
        LinearOctree::from_raw(raw, triangles).map_err(|e| bad(e.to_string()))
    }
}

/// Checks the bytes of a saved octree read from `path`: magic, version,
/// length, checksum, header.
///
/// # Errors
/// [`StoreError::Bad`] naming what is wrong.
pub fn decode(path: &Path, bytes: Vec<u8>) -> Result<Stored, StoreError> {
    let bad = |message: String| StoreError::Bad {
        path: path.to_path_buf(),
        message,
    };
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(bad(
            "not a saved octree (wrong magic number; write one with `planner build --out`)"
                .to_owned(),
        ));
    }
    if bytes.len() < PREFIX {
        return Err(bad(format!(
            "truncated: {} bytes, the header alone is {PREFIX}",
            bytes.len()
        )));
    }
    let word = |at: usize, n: usize| {
        bytes[at..at + n]
            .iter()
            .rev()
            .fold(0u64, |acc, &b| (acc << 8) | u64::from(b))
    };
    let version = word(8, 4);
    if version != u64::from(FORMAT_VERSION) {
        return Err(bad(format!(
            "format version {version}, this planner reads version {FORMAT_VERSION} (rebuild it)"
        )));
    }
    let body_len = word(12, 8);
    let expected = (PREFIX as u64)
        .checked_add(body_len)
        .and_then(|n| n.checked_add(8));
    if expected != Some(bytes.len() as u64) {
        return Err(bad(format!(
            "truncated or padded: {} bytes, the header says {}",
            bytes.len(),
            expected.map_or_else(|| "more than can exist".to_owned(), |n| n.to_string())
        )));
    }
    let end = bytes.len() - 8;
    let mut h = Fnv::new();
    h.bytes(&bytes[..end]);
    if h.0 != word(end, 8) {
        return Err(bad(
            "checksum mismatch: the file is damaged (rebuild it)".to_owned()
        ));
    }
    let mut body = bytes;
    body.truncate(end);
    body.drain(..PREFIX);
    let (header, rest): (StoreHeader, &[u8]) = postcard::take_from_bytes(&body)
        .map_err(|e| bad(format!("cannot decode the header: {e}")))?;
    let octree_at = body.len() - rest.len();
    Ok(Stored {
        header,
        body,
        octree_at,
        path: path.to_path_buf(),
    })
}

/// Reads and checks a saved octree.
///
/// # Errors
/// [`StoreError::Io`] when it cannot be read, [`StoreError::Bad`] when it
/// is not a good saved octree.
pub fn read(path: &Path) -> Result<Stored, StoreError> {
    let bytes = std::fs::read(path).map_err(|source| StoreError::Io {
        path: path.to_path_buf(),
        message: "cannot read",
        source,
    })?;
    decode(path, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use octree_core::{OccupancyParams, SceneBuilder};

    fn scene() -> Scene {
        let mut b = SceneBuilder::new("t", UpAxis::Y);
        let o = b.add_object("floor");
        let base = b
            .add_vertices([
                glam::DVec3::new(0.0, 0.0, 0.0),
                glam::DVec3::new(4.0, 0.0, 0.0),
                glam::DVec3::new(0.0, 1.0, 4.0),
            ])
            .unwrap();
        b.add_triangle(o, [base, base + 1, base + 2]);
        b.build().unwrap()
    }

    #[test]
    fn round_trip_and_every_flipped_byte_is_refused() {
        let scene = scene();
        let tree = LinearOctree::build_occupancy(&scene, &OccupancyParams::cell(0.5)).unwrap();
        let header = StoreHeader::new(
            &scene,
            UpAxis::Y,
            BuildKey::Occupancy {
                cell_size: true,
                value: 0.5,
                samples: false,
            },
        );
        let bytes = encode(&header, &tree).unwrap();
        let path = Path::new("mem");
        let stored = decode(path, bytes.clone()).unwrap();
        assert_eq!(stored.header, header);
        assert_eq!(stored.octree(1).unwrap(), tree);
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x10;
            let e = decode(path, b).and_then(|s| s.octree(1).map(|_| ()));
            assert!(e.is_err(), "flipping byte {i} went unnoticed");
        }
        for n in [0, 5, 12, PREFIX, bytes.len() - 1] {
            let e = decode(path, bytes[..n].to_vec()).err().unwrap().to_string();
            assert!(e.starts_with("mem: "), "{e}");
        }
        let mut other = bytes.clone();
        other[8] = 9;
        let e = decode(path, other).err().unwrap().to_string();
        assert!(e.contains("format version 9"), "{e}");
    }
}
