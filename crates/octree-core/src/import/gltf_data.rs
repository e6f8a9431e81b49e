//! The byte-level half of glTF import: the GLB container, buffers (GLB chunk,
//! data URI, external file inside the scene's folder) and accessors, each
//! bounds-checked before any byte is read.
//!
//! The `gltf` crate's own readers panic on some malformed files (accessor
//! counts of 0 or near 2^64, a `%FF` URI), so this module reads the bytes
//! itself and uses `gltf` only for the JSON schema.

use std::borrow::Cow;
use std::path::{Component, Path, PathBuf};

use base64::Engine as _;
use glam::DVec3;
use gltf::json;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

use crate::error::SceneError;

const GLB_MAGIC: u32 = 0x4654_6C67;
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// The two chunks of a GLB file.
pub(super) struct Glb<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

/// Splits a GLB file into its JSON and BIN chunks, checking every length.
pub(super) fn parse_glb<'a>(bytes: &'a [u8], path: &Path) -> Result<Glb<'a>, SceneError> {
    let err = |message: String| SceneError::Glb {
        path: path.to_path_buf(),
        message,
    };
    let (Some(magic), Some(version), Some(length)) =
        (u32_at(bytes, 0), u32_at(bytes, 4), u32_at(bytes, 8))
    else {
        return Err(err(format!(
            "header needs 12 bytes, file has {}",
            bytes.len()
        )));
    };
    if magic != GLB_MAGIC {
        return Err(err("bad magic number".to_owned()));
    }
    if version != 2 {
        return Err(err(format!("version {version} (only 2 is supported)")));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(err(format!(
            "header says {length} bytes, file has {} (truncated)",
            bytes.len()
        )));
    }
    let mut at = 12usize;
    let mut json_chunk = None;
    let mut bin = None;
    let mut index = 0usize;
    while at < length {
        let (Some(chunk_len), Some(chunk_type)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(err(format!(
                "chunk {index}: header does not fit at byte {at}"
            )));
        };
        let start = at + 8;
        let end = start
            .checked_add(chunk_len as usize)
            .filter(|&e| e <= length)
            .ok_or_else(|| {
                err(format!(
                    "chunk {index}: {chunk_len} bytes at byte {start} run past the end ({length})"
                ))
            })?;
        let data = &bytes[start..end];
        match (index, chunk_type) {
            (0, CHUNK_JSON) => json_chunk = Some(data),
            (0, _) => return Err(err("the first chunk is not JSON".to_owned())),
            (1, CHUNK_BIN) => bin = Some(data),
            (_, CHUNK_JSON) => return Err(err(format!("chunk {index}: a second JSON chunk"))),
            _ => {} // Unknown chunks are to be ignored.
        }
        // Chunks are 4-byte aligned; tolerate a missing final padding.
        at = end
            .checked_add(3)
            .map_or(usize::MAX, |e| e & !3)
            .min(length);
        index += 1;
    }
    let json = json_chunk.ok_or_else(|| err("no JSON chunk".to_owned()))?;
    Ok(Glb { json, bin })
}

/// Percent-decodes a URI path strictly: a bad escape or bad UTF-8 is `None`.
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            let hex = std::str::from_utf8(hex).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The buffers of a glTF file, read on first use.
pub(super) struct Buffers<'a> {
    path: &'a Path,
    folder: Option<&'a Path>,
    bin: Option<&'a [u8]>,
    loaded: Vec<Option<Cow<'a, [u8]>>>,
}

impl<'a> Buffers<'a> {
    pub fn new(
        root: &json::Root,
        path: &'a Path,
        folder: Option<&'a Path>,
        bin: Option<&'a [u8]>,
    ) -> Self {
        Self {
            path,
            folder,
            bin,
            loaded: vec![None; root.buffers.len()],
        }
    }

    fn invalid(&self, element: String, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.to_path_buf(),
            element,
            message,
        }
    }

    fn forbidden(&self, index: usize, uri: &str, message: &str) -> SceneError {
        SceneError::ForbiddenUri {
            path: self.path.to_path_buf(),
            element: format!("buffers[{index}].uri"),
            uri: uri.to_owned(),
            message: message.to_owned(),
        }
    }

    /// The bytes of buffer `index`, at least `byteLength` of them.
    pub fn get(&mut self, root: &json::Root, index: usize) -> Result<&[u8], SceneError> {
        let buffer = root.buffers.get(index).ok_or_else(|| {
            self.invalid(
                format!("buffers[{index}]"),
                format!("does not exist ({} buffers)", root.buffers.len()),
            )
        })?;
        if self.loaded[index].is_none() {
            let data = self.read(index, buffer.uri.as_deref())?;
            let declared = buffer.byte_length.0;
            if (data.len() as u64) < declared {
                return Err(self.invalid(
                    format!("buffers[{index}]"),
                    format!(
                        "byteLength is {declared} but only {} bytes exist",
                        data.len()
                    ),
                ));
            }
            self.loaded[index] = Some(data);
        }
        Ok(self.loaded[index].as_deref().unwrap_or_default())
    }

    fn read(&self, index: usize, uri: Option<&str>) -> Result<Cow<'a, [u8]>, SceneError> {
        let Some(uri) = uri else {
            return match (index, self.bin) {
                (0, Some(bin)) => Ok(Cow::Borrowed(bin)),
                _ => Err(self.invalid(
                    format!("buffers[{index}]"),
                    "has no uri and is not the GLB binary chunk".to_owned(),
                )),
            };
        };
        if let Some(rest) = uri.strip_prefix("data:") {
            let (header, payload) = rest.split_once(',').ok_or_else(|| {
                self.forbidden(
                    index,
                    &uri[..uri.len().min(64)],
                    "is a data URI without ','",
                )
            })?;
            if !header.ends_with(";base64") {
                return Err(self.forbidden(
                    index,
                    &uri[..uri.len().min(64)],
                    "is a data URI that is not base64",
                ));
            }
            return base64::engine::general_purpose::STANDARD
                .decode(payload)
                .map(Cow::Owned)
                .map_err(|e| {
                    self.invalid(format!("buffers[{index}].uri"), format!("bad base64: {e}"))
                });
        }
        if uri.contains(':') && !uri.starts_with("./") {
            // A scheme (http:, file:) or a drive letter: not a relative file.
            return Err(self.forbidden(index, uri, "is not a relative file reference"));
        }
        let decoded = percent_decode(uri)
            .ok_or_else(|| self.forbidden(index, uri, "has a bad %-escape or is not UTF-8"))?;
        let relative = PathBuf::from(&decoded);
        if relative
            .components()
            .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(self.forbidden(index, uri, "leaves the scene's folder"));
        }
        let folder = self
            .folder
            .ok_or_else(|| self.forbidden(index, uri, "is external and no folder was given"))?;
        let io = |source| SceneError::Io {
            path: self.path.to_path_buf(),
            what: format!("buffers[{index}] {decoded:?}"),
            source,
        };
        // Symbolic links may still point elsewhere: compare canonical paths.
        let canonical_folder = folder.canonicalize().map_err(io)?;
        let file = folder.join(&relative).canonicalize().map_err(io)?;
        if !file.starts_with(&canonical_folder) {
            return Err(self.forbidden(index, uri, "leaves the scene's folder (through a link)"));
        }
        std::fs::read(&file).map(Cow::Owned).map_err(io)
    }
}

/// Where an accessor's elements lie: `count` elements of `elem_size` bytes,
/// `stride` apart, starting at `offset` in `data`.
struct Layout<'d> {
    data: &'d [u8],
    offset: usize,
    stride: usize,
    count: usize,
}

impl Layout<'_> {
    fn element(&self, i: usize) -> &[u8] {
        &self.data[self.offset + i * self.stride..]
    }
}

fn component_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

/// Reads accessor data with every offset checked.
pub(super) struct AccessorReader<'r, 'a> {
    pub root: &'r json::Root,
    pub buffers: Buffers<'a>,
}

impl AccessorReader<'_, '_> {
    fn invalid(&self, index: usize, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.buffers.path.to_path_buf(),
            element: format!("accessors[{index}]"),
            message,
        }
    }

    /// The accessor, its component type, and the layout of its bytes, after
    /// checking its type is one of `types`.
    #[expect(
        clippy::too_many_lines,
        reason = "the glTF rules for one accessor, checked in the order the spec gives them"
    )]
    fn layout(
        &mut self,
        index: usize,
        want: Type,
    ) -> Result<(ComponentType, bool, Layout<'_>), SceneError> {
        let root = self.root;
        let path = self.buffers.path;
        let accessor = root.accessors.get(index).ok_or_else(|| {
            self.invalid(
                index,
                format!("does not exist ({} accessors)", root.accessors.len()),
            )
        })?;
        let Checked::Valid(ty) = accessor.type_ else {
            return Err(self.invalid(index, "has an unknown type".to_owned()));
        };
        if ty != want {
            return Err(self.invalid(index, format!("is {ty:?}, expected {want:?}")));
        }
        let Checked::Valid(component) = accessor.component_type else {
            return Err(self.invalid(index, "has an unknown componentType".to_owned()));
        };
        let component = component.0;
        if accessor.sparse.is_some() {
            return Err(self.invalid(index, "sparse accessors are not supported".to_owned()));
        }
        let count = accessor.count.0;
        let elem_size = ty.multiplicity() * component_size(component);
        let Some(view_index) = accessor.buffer_view else {
            return Err(self.invalid(index, "has no bufferView".to_owned()));
        };
        let view_index = view_index.value();
        let view = root.buffer_views.get(view_index).ok_or_else(|| {
            self.invalid(index, format!("bufferView {view_index} does not exist"))
        })?;
        let view_err = |message: String| SceneError::Invalid {
            path: path.to_path_buf(),
            element: format!("bufferViews[{view_index}]"),
            message,
        };
        let stride = match view.byte_stride {
            Some(s) if s.0 < elem_size => {
                return Err(view_err(format!(
                    "byteStride {} is smaller than the element ({elem_size} bytes) of accessors[{index}]",
                    s.0
                )));
            }
            Some(s) => s.0,
            None => elem_size,
        };
        let view_offset = view.byte_offset.map_or(0, |o| o.0);
        let view_len = view.byte_length.0;
        let acc_offset = accessor.byte_offset.map_or(0, |o| o.0);
        let buffer_index = view.buffer.value();
        let normalized = accessor.normalized;
        let data = self.buffers.get(root, buffer_index)?;
        let view_end = view_offset
            .checked_add(view_len)
            .filter(|&e| e <= data.len() as u64)
            .ok_or_else(|| {
                view_err(format!(
                    "bytes {view_offset}..+{view_len} do not fit buffer {buffer_index} ({} bytes)",
                    data.len()
                ))
            })?;
        let needed = if count == 0 {
            Some(acc_offset)
        } else {
            (count - 1)
                .checked_mul(stride as u64)
                .and_then(|n| n.checked_add(acc_offset))
                .and_then(|n| n.checked_add(elem_size as u64))
        };
        match needed {
            Some(n) if n <= view_len => {}
            _ => {
                return Err(SceneError::Invalid {
                    path: path.to_path_buf(),
                    element: format!("accessors[{index}]"),
                    message: format!(
                        "{count} elements of {elem_size} bytes (stride {stride}, offset {acc_offset}) do not fit bufferView {view_index} ({view_len} bytes)"
                    ),
                });
            }
        }
        let data = &data[..view_end as usize];
        Ok((
            component,
            normalized,
            Layout {
                data,
                offset: (view_offset + acc_offset) as usize,
                stride,
                count: count as usize,
            },
        ))
    }

    /// Reads a `VEC3` position accessor (floats, or the integer types of
    /// `KHR_mesh_quantization`).
    pub fn positions(&mut self, index: usize) -> Result<Vec<DVec3>, SceneError> {
        let (component, normalized, layout) = self.layout(index, Type::Vec3)?;
        let size = component_size(component);
        let read = |e: &[u8], k: usize| -> f64 {
            let b = &e[k * size..];
            let (value, scale) = match component {
                ComponentType::F32 => {
                    (f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])), 1.0)
                }
                ComponentType::I8 => (f64::from(b[0] as i8), 127.0),
                ComponentType::U8 => (f64::from(b[0]), 255.0),
                ComponentType::I16 => (f64::from(i16::from_le_bytes([b[0], b[1]])), 32767.0),
                ComponentType::U16 => (f64::from(u16::from_le_bytes([b[0], b[1]])), 65535.0),
                ComponentType::U32 => {
                    (f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])), 1.0)
                }
            };
            if normalized && component != ComponentType::F32 {
                (value / scale).max(-1.0)
            } else {
                value
            }
        };
        Ok((0..layout.count)
            .map(|i| {
                let e = layout.element(i);
                DVec3::new(read(e, 0), read(e, 1), read(e, 2))
            })
            .collect())
    }

    /// Reads a `SCALAR` unsigned index accessor.
    pub fn indices(&mut self, index: usize) -> Result<Vec<u32>, SceneError> {
        let path = self.buffers.path;
        let (component, _, layout) = self.layout(index, Type::Scalar)?;
        let read: fn(&[u8]) -> u32 = match component {
            ComponentType::U8 => |b| u32::from(b[0]),
            ComponentType::U16 => |b| u32::from(u16::from_le_bytes([b[0], b[1]])),
            ComponentType::U32 => |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            other => {
                return Err(SceneError::Invalid {
                    path: path.to_path_buf(),
                    element: format!("accessors[{index}]"),
                    message: format!("indices must be unsigned integers, not {other:?}"),
                });
            }
        };
        Ok((0..layout.count).map(|i| read(layout.element(i))).collect())
    }
}
