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
//! | `n` | body: postcard of the [`StoreHeader`] and of the octree's shape (root, depth, payload kind, array lengths), then the arrays as raw little-endian numbers (the gray leaves as keys, or as 4x4x4 block indices and masks; payload; samples); then the free leaves' components (flight builds; a postcard shape, then raw arrays) or a zero byte; then a walker's navigation meshes or a crawler's (postcard of a [`SavedNavmesh`]) or a zero byte |
//! | 8 | FNV-1a 64 of everything before, taken a 64-bit word at a time |
//!
//! The checksum catches any single changed word, so any flipped byte
//! (every FNV-1a step is a bijection of its state, so a changed word changes
//! the result); the decoded octree is checked again by
//! [`LinearOctree::from_raw`], the meshes by
//! [`WalkMesh::from_raw`](crate::navmesh::WalkMesh::from_raw) when they
//! are used. The arrays are raw so that reading them is a
//! copy, not a decode. Files are written to a temporary file beside the
//! target and renamed into place, so a reader never sees half a file.

use std::io::Write;
use std::path::{Path, PathBuf};

use octree_core::octree::{FreeComponents, RawComponents};
use octree_core::{LinearOctree, RawOctree, Scene, UpAxis};
use serde::{Deserialize, Serialize};

use crate::navmesh::SavedNavmesh;

/// The first bytes of every saved octree.
pub const MAGIC: [u8; 8] = *b"OCTPLAN\x1a";

/// The layout version this planner writes and reads.
pub const FORMAT_VERSION: u32 = 5;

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
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn bytes(&mut self, data: &[u8]) {
        for &b in data {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(Self::PRIME);
        }
    }

    /// FNV-1a over little-endian 64-bit words (the tail zero-padded), with
    /// the length last: eight times fewer steps than byte by byte.
    fn words(mut self, data: &[u8]) -> u64 {
        let mut chunks = data.chunks_exact(8);
        for c in &mut chunks {
            let w = u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
            self.0 = (self.0 ^ w).wrapping_mul(Self::PRIME);
        }
        let mut tail = [0u8; 8];
        tail[..chunks.remainder().len()].copy_from_slice(chunks.remainder());
        self.0 = (self.0 ^ u64::from_le_bytes(tail)).wrapping_mul(Self::PRIME);
        self.0 = (self.0 ^ data.len() as u64).wrapping_mul(Self::PRIME);
        self.0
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

/// The octree's shape; its arrays follow as raw numbers.
#[derive(Serialize, Deserialize)]
struct Shape {
    root_min: [f32; 3],
    root_size: f32,
    depth: u8,
    payload_kind: u8,
    gray: u64,
    /// The level of gray leaves stored as 4x4x4 blocks, 0 for keys.
    gray_block_level: u8,
    /// Blocks; as many masks follow their indices.
    gray_blocks: u64,
    payload_start: u64,
    payload: u64,
    samples: u64,
}

/// The components' array lengths; the arrays follow as raw numbers.
#[derive(Serialize, Deserialize)]
struct ComponentShape {
    keys: u64,
    first: u64,
    labels: u64,
    open: u64,
}

/// The bytes of a saved octree, with its free leaves' components (flight
/// builds) and a walker's navigation meshes when given.
///
/// # Errors
/// postcard's error when a part cannot be serialised; postcard writes
/// into a growing vector here, so no case is known to reach it.
pub fn encode(
    header: &StoreHeader,
    tree: &LinearOctree,
    components: Option<&FreeComponents>,
    navmesh: Option<&SavedNavmesh>,
) -> Result<Vec<u8>, postcard::Error> {
    let raw = tree.to_raw();
    let shape = Shape {
        root_min: raw.root_min,
        root_size: raw.root_size,
        depth: raw.depth,
        payload_kind: raw.payload_kind,
        gray: raw.gray.len() as u64,
        gray_block_level: raw.gray_block_level,
        gray_blocks: raw.gray_blocks.len() as u64,
        payload_start: raw.payload_start.len() as u64,
        payload: raw.payload.len() as u64,
        samples: raw.samples.len() as u64,
    };
    let mut body = postcard::to_stdvec(header)?;
    body.extend(postcard::to_stdvec(&shape)?);
    body.reserve(
        8 * (raw.gray.len() + raw.gray_blocks.len() + raw.gray_masks.len())
            + 4 * (raw.payload_start.len() + raw.payload.len())
            + 12 * raw.samples.len(),
    );
    body.extend(raw.gray.iter().flat_map(|k| k.to_le_bytes()));
    body.extend(raw.gray_blocks.iter().flat_map(|k| k.to_le_bytes()));
    body.extend(raw.gray_masks.iter().flat_map(|k| k.to_le_bytes()));
    body.extend(raw.payload_start.iter().flat_map(|k| k.to_le_bytes()));
    body.extend(raw.payload.iter().flat_map(|k| k.to_le_bytes()));
    body.extend(raw.samples.iter().flatten().flat_map(|c| c.to_le_bytes()));
    body.extend(postcard::to_stdvec(&components.is_some())?);
    if let Some(c) = components {
        let raw = c.to_raw();
        body.extend(postcard::to_stdvec(&ComponentShape {
            keys: raw.keys.len() as u64,
            first: raw.first.len() as u64,
            labels: raw.labels.len() as u64,
            open: raw.open.len() as u64,
        })?);
        body.extend(raw.keys.iter().flat_map(|k| k.to_le_bytes()));
        body.extend(raw.first.iter().flat_map(|k| k.to_le_bytes()));
        body.extend(raw.labels.iter().flat_map(|k| k.to_le_bytes()));
        body.extend(&raw.open);
    }
    body.extend(postcard::to_stdvec(&navmesh)?);
    let mut out = Vec::with_capacity(PREFIX + body.len() + 8);
    out.extend(MAGIC);
    out.extend(FORMAT_VERSION.to_le_bytes());
    out.extend((body.len() as u64).to_le_bytes());
    out.extend(body);
    let sum = Fnv::new().words(&out);
    out.extend(sum.to_le_bytes());
    Ok(out)
}

/// Writes `tree` (with `components` and `navmesh`, as [`encode`]) to
/// `path` through a temporary file in the same folder.
///
/// # Errors
/// [`StoreError::Io`] when the file cannot be written.
pub fn save(
    path: &Path,
    header: &StoreHeader,
    tree: &LinearOctree,
    components: Option<&FreeComponents>,
    navmesh: Option<&SavedNavmesh>,
) -> Result<(), StoreError> {
    let io = |message, source| StoreError::Io {
        path: path.to_path_buf(),
        message,
        source,
    };
    let bytes = encode(header, tree, components, navmesh).map_err(|e| StoreError::Bad {
        path: path.to_path_buf(),
        message: format!("cannot encode: {e}"),
    })?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    // A temporary file is private (0600); the saved one gets the mode any
    // new file gets (0666 less the umask), as `std::fs::write` gives.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut file = builder
        .tempfile_in(folder)
        .map_err(|e| io("cannot create a file", e))?;
    file.write_all(&bytes)
        .and_then(|()| file.as_file().sync_all())
        .map_err(|e| io("cannot write", e))?;
    file.persist(path)
        .map_err(|e| io("cannot rename into place", e.error))?;
    Ok(())
}

/// What a saved file holds, decoded.
pub struct StoredParts {
    /// The octree, checked.
    pub tree: LinearOctree,
    /// A flyer's free-leaf components, checked.
    pub components: Option<FreeComponents>,
    /// A walker's navigation meshes, decoded (checked when used).
    pub navmesh: Option<SavedNavmesh>,
}

/// A checked saved octree: its header, and the undecoded octree.
pub struct Stored {
    /// What it was built for.
    pub header: StoreHeader,
    bytes: Vec<u8>,
    /// Where the octree's shape starts in the body.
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
        self.octree_and_rest(triangles).map(|(tree, _)| tree)
    }

    /// The octree and its components (`None` when the file has none, as
    /// for walkers' and crawlers' triangle octrees), both checked.
    ///
    /// # Errors
    /// [`StoreError::Bad`] when either does not decode or breaks an
    /// invariant, or the rest of the file does not decode.
    pub fn octree_and_components(
        &self,
        triangles: usize,
    ) -> Result<(LinearOctree, Option<FreeComponents>), StoreError> {
        self.parts(triangles)
            .map(|parts| (parts.tree, parts.components))
    }

    /// Everything the file holds: the octree and components checked, the
    /// navigation meshes decoded (checked when they are used).
    ///
    /// # Errors
    /// [`StoreError::Bad`] when a part does not decode, the octree or
    /// components break an invariant, or bytes follow the last part.
    pub fn parts(&self, triangles: usize) -> Result<StoredParts, StoreError> {
        let bad = |message: String| StoreError::Bad {
            path: self.path.clone(),
            message,
        };
        let (tree, rest) = self.octree_and_rest(triangles)?;
        let (present, rest): (bool, &[u8]) = postcard::take_from_bytes(rest)
            .map_err(|e| bad(format!("cannot decode the components flag: {e}")))?;
        let (components, rest) = if present {
            let (c, rest) = self.components(&tree, rest)?;
            (Some(c), rest)
        } else {
            (None, rest)
        };
        let (navmesh, rest): (Option<SavedNavmesh>, &[u8]) = postcard::take_from_bytes(rest)
            .map_err(|e| bad(format!("cannot decode the navigation meshes: {e}")))?;
        if !rest.is_empty() {
            return Err(bad(format!("{} bytes after the last part", rest.len())));
        }
        Ok(StoredParts {
            tree,
            components,
            navmesh,
        })
    }

    /// The components whose shape starts `rest`, checked against `tree`,
    /// and the bytes after them.
    fn components<'b>(
        &self,
        tree: &LinearOctree,
        rest: &'b [u8],
    ) -> Result<(FreeComponents, &'b [u8]), StoreError> {
        let bad = |message: String| StoreError::Bad {
            path: self.path.clone(),
            message,
        };
        let (shape, rest): (ComponentShape, &[u8]) = postcard::take_from_bytes(rest)
            .map_err(|e| bad(format!("cannot decode the components: {e}")))?;
        let need = [
            (shape.keys, 8u64),
            (shape.first, 4),
            (shape.labels, 4),
            (shape.open, 1),
        ]
        .iter()
        .try_fold(0u64, |acc, &(n, w)| {
            n.checked_mul(w).and_then(|b| acc.checked_add(b))
        });
        let Some(need) = need.filter(|&n| n <= rest.len() as u64) else {
            return Err(bad(format!(
                "the components take {} bytes, their shape says {}",
                rest.len(),
                need.map_or_else(|| "more than can exist".to_owned(), |n| n.to_string())
            )));
        };
        let (arrays, after) = rest.split_at(need as usize);
        let (keys, rest) = arrays.split_at(8 * shape.keys as usize);
        let (first, rest) = rest.split_at(4 * shape.first as usize);
        let (labels, open) = rest.split_at(4 * shape.labels as usize);
        let raw = RawComponents {
            keys: u64s(keys),
            first: u32s(first),
            labels: u32s(labels),
            open: open.to_vec(),
        };
        let components = FreeComponents::from_raw(raw, tree).map_err(|e| bad(e.to_string()))?;
        Ok((components, after))
    }

    /// The octree and the bytes after its arrays.
    fn octree_and_rest(&self, triangles: usize) -> Result<(LinearOctree, &[u8]), StoreError> {
        let bad = |message: String| StoreError::Bad {
            path: self.path.clone(),
            message,
        };
        let body = &self.bytes[PREFIX..self.bytes.len() - 8];
        let (shape, rest): (Shape, &[u8]) = postcard::take_from_bytes(&body[self.octree_at..])
            .map_err(|e| bad(format!("cannot decode the octree: {e}")))?;
        let sizes = [
            (shape.gray, 8u64),
            (shape.gray_blocks, 16),
            (shape.payload_start, 4),
            (shape.payload, 4),
            (shape.samples, 12),
        ];
        let need = sizes.iter().try_fold(0u64, |acc, &(n, w)| {
            n.checked_mul(w).and_then(|b| acc.checked_add(b))
        });
        let Some(need) = need.filter(|&n| n <= rest.len() as u64) else {
            return Err(bad(format!(
                "the arrays take {} bytes, the shape says {}",
                rest.len(),
                need.map_or_else(|| "more than can exist".to_owned(), |n| n.to_string())
            )));
        };
        let (arrays, after) = rest.split_at(need as usize);
        let (gray, rest) = arrays.split_at(8 * shape.gray as usize);
        let (blocks, rest) = rest.split_at(8 * shape.gray_blocks as usize);
        let (masks, rest) = rest.split_at(8 * shape.gray_blocks as usize);
        let (starts, rest) = rest.split_at(4 * shape.payload_start as usize);
        let (payload, samples) = rest.split_at(4 * shape.payload as usize);
        let raw = RawOctree {
            root_min: shape.root_min,
            root_size: shape.root_size,
            depth: shape.depth,
            gray: u64s(gray),
            gray_block_level: shape.gray_block_level,
            gray_blocks: u64s(blocks),
            gray_masks: u64s(masks),
            payload_kind: shape.payload_kind,
            payload_start: u32s(starts),
            payload: u32s(payload),
            samples: samples
                .chunks_exact(12)
                .map(|c| {
                    let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                    [f(0), f(4), f(8)]
                })
                .collect(),
        };
        let tree = LinearOctree::from_raw(raw, triangles).map_err(|e| bad(e.to_string()))?;
        Ok((tree, after))
    }
}

fn u32s(b: &[u8]) -> Vec<u32> {
    b.chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

fn u64s(b: &[u8]) -> Vec<u64> {
    b.chunks_exact(8)
        .map(|c| u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect()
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
    if Fnv::new().words(&bytes[..end]) != word(end, 8) {
        return Err(bad(
            "checksum mismatch: the file is damaged (rebuild it)".to_owned()
        ));
    }
    let body = &bytes[PREFIX..end];
    let (header, rest): (StoreHeader, &[u8]) = postcard::take_from_bytes(body)
        .map_err(|e| bad(format!("cannot decode the header: {e}")))?;
    let octree_at = body.len() - rest.len();
    Ok(Stored {
        header,
        bytes,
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
mod tests;
