//! A linear octree as raw arrays (what a saved octree holds) and its
//! invariants.

use glam::Vec3;

use super::blocks::Blocks;
use super::gray::Gray;
use super::{LinearOctree, PayloadKind, RootCube};
use crate::morton::{MAX_LEVEL, MortonKey};

/// The arrays of a [`LinearOctree`] as plain numbers, for storing it
/// (`planner build --out`) and reading it back with
/// [`LinearOctree::from_raw`], which checks every invariant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawOctree {
    /// The root cube's smallest corner (local frame).
    pub root_min: [f32; 3],
    /// The root cube's side.
    pub root_size: f32,
    /// Deepest level.
    pub depth: u8,
    /// Gray leaves: raw Morton keys, in curve order (empty when they are
    /// stored as blocks).
    pub gray: Vec<u64>,
    /// The level of the gray leaves stored as 4x4x4 blocks (at least 2),
    /// or 0 when they are stored as keys.
    pub gray_block_level: u8,
    /// The blocks' Morton codes at `gray_block_level - 2`, ascending.
    pub gray_blocks: Vec<u64>,
    /// Each block's gray cells: bit `i` for its `i`-th cell along the
    /// curve.
    pub gray_masks: Vec<u64>,
    /// 0 none, 1 triangles, 2 samples.
    pub payload_kind: u8,
    /// Payload offsets per gray leaf (empty without payload).
    pub payload_start: Vec<u32>,
    /// Payload ids.
    pub payload: Vec<u32>,
    /// Sample points (paper sampling).
    pub samples: Vec<[f32; 3]>,
}

/// An invariant [`LinearOctree::validate`] found broken.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("octree invariant broken: {0}")]
pub struct InvariantError(pub String);

impl LinearOctree {
    /// The octree's arrays as plain numbers.
    #[must_use]
    pub fn to_raw(&self) -> RawOctree {
        let (gray, gray_block_level, gray_blocks, gray_masks) = match &self.gray {
            Gray::Keys(_) => (
                self.gray_keys().map(MortonKey::raw).collect(),
                0,
                vec![],
                vec![],
            ),
            Gray::Blocks(blocks) => {
                let (index, mask) = blocks.parts();
                (vec![], blocks.level(), index.to_vec(), mask.to_vec())
            }
        };
        RawOctree {
            root_min: self.root.min.to_array(),
            root_size: self.root.size,
            depth: self.depth,
            gray,
            gray_block_level,
            gray_blocks,
            gray_masks,
            payload_kind: match self.payload_kind {
                PayloadKind::None => 0,
                PayloadKind::Triangles => 1,
                PayloadKind::Samples => 2,
            },
            payload_start: self.payload_start.clone(),
            payload: self.payload.clone(),
            samples: self.samples.iter().map(Vec3::to_array).collect(),
        }
    }

    /// An octree from stored arrays, after checking them: keys, order,
    /// depth, payload offsets and ids ([`LinearOctree::validate`]), and, for
    /// a triangle payload, ids below `triangles` (the scene's count).
    ///
    /// # Errors
    /// [`InvariantError`] naming the first broken invariant.
    pub fn from_raw(raw: RawOctree, triangles: usize) -> Result<Self, InvariantError> {
        if let Some((i, k)) = raw
            .gray
            .iter()
            .enumerate()
            .find(|(_, k)| MortonKey::from_raw(**k).is_none())
        {
            return Err(InvariantError(format!(
                "gray leaf {i}: {k:#x} is not a key"
            )));
        }
        let gray = if raw.gray_block_level == 0 && raw.gray_blocks.is_empty() {
            // Checked above; a plain map collects in place (no second array).
            let keys: Vec<MortonKey> = raw
                .gray
                .into_iter()
                .map(|k| MortonKey::from_raw(k).unwrap_or(MortonKey::ROOT))
                .collect();
            Gray::from_keys(keys)
        } else {
            if !raw.gray.is_empty() {
                return Err(InvariantError(
                    "gray leaves stored both as keys and as blocks".to_owned(),
                ));
            }
            Gray::Blocks(Blocks::from_masks(
                raw.gray_block_level,
                raw.gray_blocks,
                raw.gray_masks,
            )?)
        };
        let payload_kind = match raw.payload_kind {
            0 => PayloadKind::None,
            1 => PayloadKind::Triangles,
            2 => PayloadKind::Samples,
            k => return Err(InvariantError(format!("unknown payload kind {k}"))),
        };
        if payload_kind == PayloadKind::Triangles
            && let Some(&t) = raw.payload.iter().find(|&&t| t as usize >= triangles)
        {
            return Err(InvariantError(format!(
                "triangle {t} out of range ({triangles} triangles)"
            )));
        }
        let tree = Self {
            root: RootCube {
                min: Vec3::from_array(raw.root_min),
                size: raw.root_size,
            },
            depth: raw.depth,
            gray,
            payload_kind,
            payload_start: raw.payload_start,
            payload: raw.payload,
            samples: raw.samples.into_iter().map(Vec3::from_array).collect(),
        };
        tree.validate()?;
        Ok(tree)
    }

    /// Checks every structural invariant: gray keys sorted, disjoint and no
    /// deeper than `depth`; the root cube finite and positive; payload
    /// offsets monotone and in range, each gray leaf with a non-empty
    /// payload when a payload is kept; sample ids in range.
    ///
    /// # Errors
    /// The first broken invariant.
    pub fn validate(&self) -> Result<(), InvariantError> {
        let fail = |m: String| Err(InvariantError(m));
        if !(self.root.min.is_finite() && self.root.size.is_finite() && self.root.size > 0.0) {
            return fail(format!("bad root cube {:?}", self.root));
        }
        if self.depth > MAX_LEVEL {
            return fail(format!("depth {} > {MAX_LEVEL}", self.depth));
        }
        if let Gray::Blocks(blocks) = &self.gray
            && blocks.level() > self.depth
        {
            return fail(format!(
                "gray blocks of level {} deeper than {}",
                blocks.level(),
                self.depth
            ));
        }
        // Blocks are sorted, disjoint and of one level by construction
        // (`Blocks::from_masks` checks stored ones): only keys are walked.
        if let Gray::Keys(_) = &self.gray {
            let mut previous_end = 0u64;
            for (i, key) in self.gray_keys().enumerate() {
                let level = key.level();
                if level > self.depth {
                    return fail(format!("gray leaf {i} {key:?} deeper than {}", self.depth));
                }
                let start = key.curve_start();
                if i > 0 && start < previous_end {
                    return fail(format!(
                        "gray leaves {} and {i} overlap or are unsorted",
                        i - 1
                    ));
                }
                previous_end = start + (1u64 << (3 * u32::from(MAX_LEVEL - level)));
            }
        }
        match self.payload_kind {
            PayloadKind::None => {
                if !self.payload.is_empty() || !self.payload_start.is_empty() {
                    return fail("payload stored for an occupancy octree".to_owned());
                }
            }
            PayloadKind::Triangles | PayloadKind::Samples => {
                if self.payload_start.len() != self.gray_count() + 1 {
                    return fail("payload offsets do not match the gray leaves".to_owned());
                }
                if self.payload_start.first() != Some(&0)
                    || self.payload_start.last().map(|&n| n as usize) != Some(self.payload.len())
                {
                    return fail("payload offsets do not span the payload".to_owned());
                }
                if let Some(i) = self.payload_start.windows(2).position(|w| w[0] >= w[1]) {
                    return fail(format!("gray leaf {i} has an empty or negative payload"));
                }
                if self.payload_kind == PayloadKind::Samples
                    && self
                        .payload
                        .iter()
                        .any(|&s| s as usize >= self.samples.len())
                {
                    return fail("sample id out of range".to_owned());
                }
            }
        }
        Ok(())
    }
}
