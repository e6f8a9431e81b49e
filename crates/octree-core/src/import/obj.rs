//! Wavefront OBJ import through `tobj`, with the object rule of the design:
//! a face belongs to the last `o` before it, else the last `g`, else the
//! file stem.
//!
//! `tobj` splits models at `o`, `g` and `usemtl` alike and reports errors
//! without line numbers, so a first pass here checks every line that `tobj`
//! would reject (naming the line) and records each face's object; `tobj`
//! then parses the numbers. Materials are never read: a broken `.mtl` can
//! neither fail nor panic the load.

use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;

use super::triangulate::triangulate;
use crate::error::SceneError;
use crate::scene::{LoadOptions, ObjectId, Scene, SceneBuilder};

/// What the first pass learned.
struct Prescan {
    /// Object name of each face with at least three vertices, in file order.
    face_objects: Vec<ObjectId>,
    /// Byte offsets of lines `tobj` must not see: `l` lines and faces with
    /// fewer than three vertices, which it would turn into empty or polygon
    /// faces.
    hidden_lines: Vec<usize>,
    builder: SceneBuilder,
}

fn line_error(path: &Path, line: usize, message: String) -> SceneError {
    SceneError::ObjLine {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// Checks one `v`/`vt`/`vn` line: `want` leading floats must parse.
fn check_floats<'l>(
    words: &mut impl Iterator<Item = &'l str>,
    want: usize,
    what: &str,
) -> Result<(), String> {
    let mut n = 0;
    for w in words.take(want) {
        w.parse::<f64>()
            .map_err(|_| format!("{what}: {w:?} is not a number"))?;
        n += 1;
    }
    if n < want {
        return Err(format!("{what}: needs {want} numbers, found {n}"));
    }
    Ok(())
}

/// Checks what may follow a vertex's `x y z`: nothing, a non-zero `w`, or an
/// `r g b` colour (as `tobj` accepts).
fn check_vertex_tail<'l>(words: impl Iterator<Item = &'l str>) -> Result<(), String> {
    let rest: Vec<&str> = words.take(4).collect();
    match rest.as_slice() {
        [] | [_, _, _] => Ok(()),
        [w] => match w.parse::<f64>() {
            Ok(w) if w != 0.0 => Ok(()),
            Ok(_) => Err("vertex: weight w is zero".to_owned()),
            Err(_) => Err(format!("vertex: weight {w:?} is not a number")),
        },
        _ => Err("vertex: expected x y z, x y z w or x y z r g b".to_owned()),
    }
}

/// Checks one face vertex `v`, `v/vt`, `v//vn` or `v/vt/vn` against the
/// counts so far (OBJ indices start at 1; negative ones count back).
fn check_face_vertex(word: &str, counts: [usize; 3]) -> Result<(), String> {
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    for (k, part) in word.split('/').enumerate() {
        if k >= 3 {
            return Err(format!("face vertex {word:?} has more than three parts"));
        }
        if part.is_empty() {
            if k == 0 {
                return Err(format!("face vertex {word:?} has no vertex index"));
            }
            continue;
        }
        let i: isize = part
            .parse()
            .map_err(|_| format!("face vertex {word:?}: {part:?} is not an index"))?;
        let n = counts[k] as isize;
        let ok = (i > 0 && i <= n) || (i < 0 && -i <= n);
        if !ok {
            return Err(format!(
                "face vertex {word:?}: {} index {i} is out of range ({n} so far)",
                KINDS[k]
            ));
        }
    }
    Ok(())
}

#[expect(
    clippy::too_many_lines,
    reason = "one pass over the lines, one arm per OBJ statement"
)]
fn prescan(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Prescan, SceneError> {
    let stem = path
        .file_stem()
        .map_or_else(|| "obj".to_owned(), |s| s.to_string_lossy().into_owned());
    let mut builder = SceneBuilder::new(path, options.up).cancel_with(options);
    let mut ids: HashMap<String, ObjectId> = HashMap::new();
    let mut last_o: Option<String> = None;
    let mut last_g: Option<String> = None;
    let mut counts = [0usize; 3];
    let mut face_objects = Vec::new();
    let mut hidden_lines = Vec::new();
    let mut offset = 0usize;
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = n + 1;
        if n.is_multiple_of(4096) {
            options.check_cancel(path)?;
        }
        let line_start = offset;
        offset += raw.len() + 1;
        let text = std::str::from_utf8(raw)
            .map_err(|e| line_error(path, line_no, format!("not UTF-8 ({e})")))?;
        let keyword_at = line_start + (text.len() - text.trim_start().len());
        let mut words = text.split_whitespace();
        let result = match words.next() {
            Some("v") => check_floats(&mut words, 3, "vertex")
                .and_then(|()| check_vertex_tail(words))
                .map(|()| counts[0] += 1),
            Some("vt") => {
                check_floats(&mut words, 2, "texture coordinate").map(|()| counts[1] += 1)
            }
            Some("vn") => check_floats(&mut words, 3, "normal").map(|()| counts[2] += 1),
            Some(kind @ ("f" | "l" | "p")) => {
                let mut arity = 0;
                let mut checked = Ok(());
                for w in words {
                    arity += 1;
                    if let Err(e) = check_face_vertex(w, counts) {
                        checked = Err(e);
                        break;
                    }
                }
                if kind != "p" && !(kind == "f" && arity >= 3) {
                    hidden_lines.push(keyword_at);
                }
                checked.map(|()| match (kind, arity) {
                    ("f", 3..) => {
                        let name = last_o
                            .clone()
                            .or_else(|| last_g.clone())
                            .unwrap_or_else(|| stem.clone());
                        let next = &mut builder;
                        let id = *ids.entry(name).or_insert_with_key(|k| next.add_object(k));
                        face_objects.push(id);
                    }
                    (_, 0) => {}
                    ("p", _) | (_, 1) => builder.skipped_mut().points += 1,
                    _ => builder.skipped_mut().lines += 1,
                })
            }
            Some(kind @ ("o" | "g")) => {
                // tobj takes the rest of the line, trimmed, as the name.
                let name = text.trim_start()[1..].trim();
                if !name.is_empty() {
                    if kind == "o" {
                        last_o = Some(name.to_owned());
                    } else {
                        last_g = Some(name.to_owned());
                    }
                }
                Ok(())
            }
            Some("usemtl") if words.next().is_none() => {
                Err("usemtl without a material name".to_owned())
            }
            _ => Ok(()),
        };
        result.map_err(|message| line_error(path, line_no, message))?;
    }
    Ok(Prescan {
        face_objects,
        hidden_lines,
        builder,
    })
}

#[expect(
    clippy::too_many_lines,
    reason = "one pass over the lines, one arm per OBJ statement"
)]
pub(super) fn load(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Scene, SceneError> {
    let Prescan {
        face_objects,
        hidden_lines,
        mut builder,
    } = prescan(bytes, path, options)?;
    let bytes: std::borrow::Cow<[u8]> = if hidden_lines.is_empty() {
        bytes.into()
    } else {
        let mut copy = bytes.to_vec();
        for at in hidden_lines {
            copy[at] = b'#';
        }
        copy.into()
    };
    let tobj_options = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = Cancellable {
        rest: &bytes[..],
        cancel: options.cancel.as_deref(),
    };
    let (models, _) = tobj::load_obj_buf(&mut reader, &tobj_options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| {
        options
            .check_cancel(path)
            .err()
            .unwrap_or_else(|| SceneError::Obj {
                path: path.to_path_buf(),
                message: e.to_string(),
            })
    })?;
    // `tobj` gathers its models after the last line, out of reach of the
    // reader's check.
    options.check_cancel(path)?;
    let mismatch = |message: String| SceneError::Obj {
        path: path.to_path_buf(),
        message,
    };
    let mut next_face = 0usize;
    let mut corners = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let vertex_count = mesh.positions.len() / 3;
        let base = builder.add_vertices(
            mesh.positions
                .chunks_exact(3)
                .map(|p| DVec3::new(p[0], p[1], p[2])),
        )?;
        // `face_arities` is empty when every face is a triangle.
        let triangle_faces;
        let arities: &[u32] = if mesh.face_arities.is_empty() {
            triangle_faces = vec![3u32; mesh.indices.len() / 3];
            &triangle_faces
        } else {
            &mesh.face_arities
        };
        let mut at = 0usize;
        for &arity in arities {
            let arity = arity as usize;
            let face = mesh
                .indices
                .get(at..at + arity)
                .ok_or_else(|| mismatch("face indices run past the end".to_owned()))?;
            at += arity;
            if next_face.is_multiple_of(65_536) {
                options.check_cancel(path)?;
            }
            let object = *face_objects
                .get(next_face)
                .ok_or_else(|| mismatch("more faces than the file has lines for".to_owned()))?;
            next_face += 1;
            if face.iter().any(|&i| i as usize >= vertex_count) {
                return Err(mismatch("face index out of range".to_owned()));
            }
            corners.clear();
            corners.extend(face.iter().map(|&i| {
                let p = &mesh.positions[3 * i as usize..];
                DVec3::new(p[0], p[1], p[2])
            }));
            triangles.clear();
            triangulate(&corners, &mut triangles);
            for t in &triangles {
                builder.add_triangle(object, t.map(|k| base + face[k]));
            }
        }
    }
    if next_face != face_objects.len() {
        return Err(mismatch(format!(
            "read {next_face} faces but the file has {}",
            face_objects.len()
        )));
    }
    builder.build()
}

/// The text handed to `tobj`, in chunks of at most 64 KiB, failing with an
/// I/O error once the cancel flag is set (`tobj` then stops and the caller
/// reports [`SceneError::Cancelled`]).
struct Cancellable<'a> {
    rest: &'a [u8],
    cancel: Option<&'a AtomicBool>,
}

impl std::io::Read for Cancellable<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let chunk = std::io::BufRead::fill_buf(self)?;
        let n = chunk.len().min(buf.len());
        buf[..n].copy_from_slice(&chunk[..n]);
        std::io::BufRead::consume(self, n);
        Ok(n)
    }
}

impl std::io::BufRead for Cancellable<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(std::io::Error::other("loading cancelled"));
        }
        Ok(&self.rest[..self.rest.len().min(1 << 16)])
    }

    fn consume(&mut self, n: usize) {
        self.rest = &self.rest[n..];
    }
}

#[cfg(test)]
mod tests {
    use std::io::{BufRead, Read};

    use super::*;

    #[test]
    fn the_cancellable_reader_hands_out_everything_until_cancelled() {
        let text: Vec<u8> = (0..200_000u32).map(|i| b'a' + (i % 26) as u8).collect();
        let flag = AtomicBool::new(false);
        let mut r = Cancellable {
            rest: &text,
            cancel: Some(&flag),
        };
        assert_eq!(r.fill_buf().unwrap().len(), 1 << 16);
        let mut first = vec![0; 1000];
        assert_eq!(r.read(&mut first).unwrap(), 1000);
        assert_eq!(first, text[..1000]);
        let mut rest = Vec::new();
        let mut half = vec![0; 50_000];
        let n = r.read(&mut half).unwrap();
        rest.extend_from_slice(&half[..n]);
        flag.store(true, Ordering::Relaxed);
        assert!(r.read_to_end(&mut rest).is_err());
        flag.store(false, Ordering::Relaxed);
        r.read_to_end(&mut rest).unwrap();
        assert_eq!(rest, text[1000..]);
    }
}
