//! glTF 2.0 import: the default scene's node hierarchy with world
//! transforms, every triangle primitive, one object per node with a mesh.

use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use gltf::json;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::gltf_data::{AccessorReader, Buffers, parse_glb};
use crate::error::SceneError;
use crate::scene::{LoadOptions, ObjectId, Scene, SceneBuilder};

/// Required extensions that change nothing about geometry, or that the
/// accessor reader implements.
const SUPPORTED_REQUIRED: &[&str] = &[
    "KHR_mesh_quantization",
    "KHR_materials_unlit",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_clearcoat",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "KHR_lights_punctual",
];

pub(super) fn load(
    bytes: &[u8],
    path: &Path,
    folder: Option<&Path>,
    options: &LoadOptions,
) -> Result<Scene, SceneError> {
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
        let glb = parse_glb(bytes, path)?;
        (glb.json, glb.bin)
    } else {
        (bytes, None)
    };
    let root: json::Root =
        json::deserialize::from_slice(json_bytes).map_err(|e| SceneError::Json {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    for extension in &root.extensions_required {
        if !SUPPORTED_REQUIRED.contains(&extension.as_str()) {
            let hint = match extension.as_str() {
                "KHR_draco_mesh_compression" | "EXT_meshopt_compression" => {
                    "; decompress the file first, e.g. `gltf-transform copy in.glb out.glb` (npm @gltf-transform/cli)"
                }
                _ => "",
            };
            return Err(SceneError::UnsupportedExtension {
                path: path.to_path_buf(),
                extension: extension.clone(),
                hint: hint.to_owned(),
            });
        }
    }
    let mut walker = Walker {
        path,
        reader: AccessorReader {
            root: &root,
            buffers: Buffers::new(&root, path, folder, bin),
        },
        builder: SceneBuilder::new(path, options.up).cancel_with(options),
        options,
    };
    walker.walk()?;
    walker.builder.build()
}

struct Walker<'r, 'a> {
    path: &'a Path,
    options: &'a LoadOptions,
    reader: AccessorReader<'r, 'a>,
    builder: SceneBuilder,
}

fn local_transform(node: &json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(f64::from));
    }
    let t = node.translation.unwrap_or([0.0; 3]).map(f64::from);
    let s = node.scale.unwrap_or([1.0; 3]).map(f64::from);
    let r = node
        .rotation
        .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
        .map(f64::from);
    let rotation = DQuat::from_array(r);
    // A quaternion that is not unit length is normalised; a zero or
    // non-finite one leaves the transform non-finite, so its triangles are
    // dropped and counted rather than silently placed.
    let rotation = if rotation.length_squared() > 0.0 {
        rotation.normalize()
    } else {
        DQuat::from_xyzw(f64::NAN, f64::NAN, f64::NAN, f64::NAN)
    };
    DMat4::from_scale_rotation_translation(DVec3::from(s), rotation, DVec3::from(t))
}

impl Walker<'_, '_> {
    fn invalid(&self, element: String, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.to_path_buf(),
            element,
            message,
        }
    }

    /// The root nodes to walk: the default scene's, else the first scene's,
    /// else every node that is no node's child.
    fn roots(&self) -> Result<Vec<usize>, SceneError> {
        let root = self.reader.root;
        let scene_index = match root.scene {
            Some(i) => Some(i.value()),
            None if !root.scenes.is_empty() => Some(0),
            None => None,
        };
        if let Some(s) = scene_index {
            let scene = root.scenes.get(s).ok_or_else(|| {
                self.invalid(
                    "scene".to_owned(),
                    format!("scene {s} does not exist ({} scenes)", root.scenes.len()),
                )
            })?;
            return Ok(scene.nodes.iter().map(json::Index::value).collect());
        }
        let mut is_child = vec![false; root.nodes.len()];
        for node in &root.nodes {
            for child in node.children.iter().flatten() {
                if let Some(flag) = is_child.get_mut(child.value()) {
                    *flag = true;
                }
            }
        }
        Ok((0..root.nodes.len()).filter(|&i| !is_child[i]).collect())
    }

    /// Depth-first, pre-order walk with an explicit stack (no recursion limit
    /// to hit); a node reached twice (a cycle, or a shared child) is an error.
    fn walk(&mut self) -> Result<(), SceneError> {
        let root = self.reader.root;
        let mut visited = vec![false; root.nodes.len()];
        let mut stack: Vec<(usize, DMat4, String)> = self
            .roots()?
            .into_iter()
            .rev()
            .map(|n| (n, DMat4::IDENTITY, "scenes.nodes".to_owned()))
            .collect();
        while let Some((index, parent, via)) = stack.pop() {
            self.options.check_cancel(self.path)?;
            let node = root.nodes.get(index).ok_or_else(|| {
                self.invalid(
                    via.clone(),
                    format!("node {index} does not exist ({} nodes)", root.nodes.len()),
                )
            })?;
            if std::mem::replace(&mut visited[index], true) {
                return Err(self.invalid(
                    via,
                    format!("node {index} is reached twice (a cycle or a shared child); the node hierarchy must be a tree"),
                ));
            }
            let world = parent * local_transform(node);
            if let Some(mesh) = node.mesh {
                let name = node
                    .name
                    .clone()
                    .filter(|n| !n.is_empty())
                    .or_else(|| {
                        root.meshes
                            .get(mesh.value())
                            .and_then(|m| m.name.clone())
                            .filter(|n| !n.is_empty())
                    })
                    .unwrap_or_else(|| format!("object-{index}"));
                let object = self.builder.add_object(&name);
                self.add_mesh(index, mesh.value(), object, &world)?;
            } else if let Some(name) = node.name.as_deref().filter(|n| !n.is_empty()) {
                self.builder
                    .add_marker(name, world.transform_point3(DVec3::ZERO));
            }
            for child in node.children.iter().flatten().rev() {
                stack.push((child.value(), world, format!("nodes[{index}].children")));
            }
        }
        Ok(())
    }

    fn add_mesh(
        &mut self,
        node: usize,
        mesh_index: usize,
        object: ObjectId,
        world: &DMat4,
    ) -> Result<(), SceneError> {
        let root = self.reader.root;
        let mesh = root.meshes.get(mesh_index).ok_or_else(|| {
            self.invalid(
                format!("nodes[{node}].mesh"),
                format!(
                    "mesh {mesh_index} does not exist ({} meshes)",
                    root.meshes.len()
                ),
            )
        })?;
        // A mirroring transform turns counter-clockwise into clockwise.
        let flip = world.determinant() < 0.0;
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            self.options.check_cancel(self.path)?;
            let element = format!("meshes[{mesh_index}].primitives[{p}]");
            let Checked::Valid(mode) = primitive.mode else {
                return Err(self.invalid(element, "unknown mode".to_owned()));
            };
            match mode {
                Mode::Points => {
                    self.builder.skipped_mut().points += 1;
                    continue;
                }
                Mode::Lines | Mode::LineLoop | Mode::LineStrip => {
                    self.builder.skipped_mut().lines += 1;
                    continue;
                }
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => {}
            }
            let Some(position_accessor) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
            else {
                self.builder.skipped_mut().without_positions += 1;
                continue;
            };
            let positions = self.reader.positions(position_accessor.value())?;
            let vertex_count = positions.len();
            let indices = match primitive.indices {
                Some(i) => {
                    let indices = self.reader.indices(i.value())?;
                    if let Some((k, &bad)) = indices
                        .iter()
                        .enumerate()
                        .find(|&(_, &v)| v as usize >= vertex_count)
                    {
                        return Err(self.invalid(
                            format!("{element}.indices"),
                            format!("index {bad} at position {k} is out of range ({vertex_count} vertices)"),
                        ));
                    }
                    indices
                }
                None => (0..vertex_count as u32).collect(),
            };
            let triangles = assemble(mode, &indices).ok_or_else(|| {
                self.invalid(
                    element.clone(),
                    format!("{} indices do not make whole triangles", indices.len()),
                )
            })?;
            let base = self
                .builder
                .add_vertices(positions.iter().map(|&p| world.transform_point3(p)))?;
            for [a, b, c] in triangles {
                let tri = if flip { [a, c, b] } else { [a, b, c] };
                let added = self.builder.add_triangle(object, tri.map(|i| base + i));
                debug_assert!(added, "indices were checked against the vertex count");
            }
        }
        Ok(())
    }
}

/// Triangles of a triangle list, strip or fan (with the strip's alternating
/// winding fixed). `None` for a list whose length is not a multiple of 3.
fn assemble(mode: Mode, indices: &[u32]) -> Option<Vec<[u32; 3]>> {
    let n = indices.len();
    match mode {
        Mode::Triangles => {
            if !n.is_multiple_of(3) {
                return None;
            }
            Some(
                indices
                    .chunks_exact(3)
                    .map(|t| [t[0], t[1], t[2]])
                    .collect(),
            )
        }
        Mode::TriangleStrip => Some(
            (0..n.saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [indices[i], indices[i + 1], indices[i + 2]]
                    } else {
                        [indices[i], indices[i + 2], indices[i + 1]]
                    }
                })
                .collect(),
        ),
        Mode::TriangleFan => Some(
            (1..n.saturating_sub(1))
                .map(|i| [indices[0], indices[i], indices[i + 1]])
                .collect(),
        ),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => Some(Vec::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_winding() {
        let strip = assemble(Mode::TriangleStrip, &[0, 1, 2, 3, 4]).unwrap();
        assert_eq!(strip, vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
        let fan = assemble(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap();
        assert_eq!(fan, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(assemble(Mode::Triangles, &[0, 1]).is_none());
        assert!(assemble(Mode::TriangleStrip, &[0, 1]).unwrap().is_empty());
    }
}
