//! The 3D pass, shared by the window and the headless screenshot: GPU
//! pipelines and buffers for the arrays of [`crate::draw_data`], drawn into a
//! [`Target`] (an `Rgba8Unorm` colour texture, the format egui shows
//! native textures in, and a depth texture). Knows nothing of the app.
//!
//! Order of drawing in one pass: shaded triangles and grid and boxes with
//! the depth test, contacts with it (pulled towards the eye), then markers
//! and paths without it, so a path is never hidden.

mod target;

use egui_wgpu::wgpu;
use glam::{Mat4, Vec3};
use wgpu::PrimitiveTopology::{LineList, TriangleList};
use wgpu::util::DeviceExt;

pub use target::{COLOR_FORMAT, DEPTH_FORMAT, Target};

use crate::draw_data::{BoxInstance, ColorVertex, FrameData, WideLine};
use crate::palette;

/// Which layers a frame draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[expect(clippy::struct_excessive_bools, reason = "independent switches")]
pub struct Layers {
    /// Shaded scene triangles.
    pub mesh: bool,
    /// The ground grid.
    pub grid: bool,
    /// Octree leaves.
    pub boxes: bool,
    /// Triangle-intersection contacts.
    pub contacts: bool,
    /// Surface samples of the paper's sampled mode.
    #[serde(default)]
    pub samples: bool,
    /// A walker's navigation mesh: polygon borders and the shared edges
    /// (portals) between polygons.
    #[serde(default)]
    pub navmesh: bool,
    /// Paths and their markers.
    pub paths: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            mesh: true,
            grid: true,
            boxes: false,
            contacts: false,
            samples: false,
            navmesh: false,
            paths: true,
        }
    }
}

/// The camera of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Local frame to clip space.
    pub clip_from_world: Mat4,
    /// Eye position, local frame.
    pub eye: Vec3,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    viewport: [f32; 4],
}

/// A vertex or instance buffer and how many elements it holds.
struct Buffer {
    buffer: wgpu::Buffer,
    count: u32,
}

fn upload<T: bytemuck::Pod>(device: &wgpu::Device, label: &str, data: &[T]) -> Option<Buffer> {
    if data.is_empty() {
        return None;
    }
    Some(Buffer {
        buffer: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(data),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        count: u32::try_from(data.len()).unwrap_or(u32::MAX),
    })
}

/// The frame's one pass into `target`: colour cleared to the background,
/// depth to the far plane.
fn begin_pass<'e>(encoder: &'e mut wgpu::CommandEncoder, target: &Target) -> wgpu::RenderPass<'e> {
    let bg = palette::BACKGROUND.map(|c| f64::from(c) / 255.0);
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("viewer-3d"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target.color_view(),
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color {
                    r: bg[0],
                    g: bg[1],
                    b: bg[2],
                    a: 1.0,
                }),
                store: wgpu::StoreOp::Store,
            },
            depth_slice: None,
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: target.depth_view(),
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        occlusion_query_set: None,
        timestamp_writes: None,
        multiview_mask: None,
    })
}

/// The frame uniform's buffer, its bind group layout and bind group.
fn frame_bindings(device: &wgpu::Device) -> (wgpu::Buffer, wgpu::BindGroupLayout, wgpu::BindGroup) {
    let uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("viewer-frame"),
        size: size_of::<FrameUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("viewer-frame"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("viewer-frame"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    (uniform, layout, bind_group)
}

/// What differs between the renderer's pipelines.
struct PipelineSpec<'a> {
    label: &'a str,
    /// Vertex entry point.
    vs: &'a str,
    /// Fragment entry point.
    fs: &'a str,
    buffer: &'a wgpu::VertexBufferLayout<'a>,
    topology: wgpu::PrimitiveTopology,
    /// Depth test and write (else drawn over everything).
    depth_test: bool,
}

impl<'a> PipelineSpec<'a> {
    /// A pipeline of the flat-colour fragment shader.
    fn flat(
        label: &'a str,
        vs: &'a str,
        buffer: &'a wgpu::VertexBufferLayout<'a>,
        topology: wgpu::PrimitiveTopology,
        depth_test: bool,
    ) -> Self {
        Self {
            label,
            vs,
            fs: "fs_flat",
            buffer,
            topology,
            depth_test,
        }
    }
}

/// One pipeline of the shader `module` for targets of [`COLOR_FORMAT`] and
/// [`DEPTH_FORMAT`].
fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    spec: &PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(spec.vs),
            buffers: &[Some(spec.buffer.clone())],
            compilation_options: wgpu::PipelineCompilationOptions::default(),
        },
        primitive: wgpu::PrimitiveState {
            topology: spec.topology,
            cull_mode: None,
            ..wgpu::PrimitiveState::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(spec.depth_test),
            depth_compare: Some(if spec.depth_test {
                wgpu::CompareFunction::LessEqual
            } else {
                wgpu::CompareFunction::Always
            }),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(spec.fs),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
            compilation_options: wgpu::PipelineCompilationOptions::default(),
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// GPU pipelines and the uploaded arrays of the 3D view.
pub struct Renderer {
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    box_pipeline: wgpu::RenderPipeline,
    contact_pipeline: wgpu::RenderPipeline,
    overlay_pipeline: wgpu::RenderPipeline,
    mesh: Option<Buffer>,
    grid: Option<Buffer>,
    boxes: Option<Buffer>,
    contacts: Option<Buffer>,
    samples: Option<Buffer>,
    navmesh: Option<Buffer>,
    overlay: Option<Buffer>,
}

impl Renderer {
    /// Pipelines for targets of [`COLOR_FORMAT`] and [`DEPTH_FORMAT`].
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("viewer-3d"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let (uniform, layout, bind_group) = frame_bindings(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("viewer-3d"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let color_vertex = wgpu::VertexBufferLayout {
            array_stride: size_of::<ColorVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Unorm8x4],
        };
        let box_instance = wgpu::VertexBufferLayout {
            array_stride: size_of::<BoxInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Unorm8x4, 2 => Float32x3],
        };
        let wide_instance = wgpu::VertexBufferLayout {
            array_stride: size_of::<WideLine>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Unorm8x4],
        };
        let make = |spec: PipelineSpec<'_>| pipeline(device, &pipeline_layout, &module, &spec);
        let spec = PipelineSpec::flat;
        Self {
            mesh_pipeline: make(PipelineSpec {
                fs: "fs_mesh",
                ..spec("mesh", "vs_mesh", &color_vertex, TriangleList, true)
            }),
            line_pipeline: make(spec("grid", "vs_line", &color_vertex, LineList, true)),
            box_pipeline: make(spec("boxes", "vs_box", &box_instance, LineList, true)),
            contact_pipeline: make(spec(
                "contacts",
                "vs_wide_pulled",
                &wide_instance,
                TriangleList,
                true,
            )),
            overlay_pipeline: make(spec(
                "paths",
                "vs_wide",
                &wide_instance,
                TriangleList,
                false,
            )),
            uniform,
            bind_group,
            mesh: None,
            grid: None,
            boxes: None,
            contacts: None,
            samples: None,
            navmesh: None,
            overlay: None,
        }
    }

    /// Replaces the shaded triangles (three vertices each).
    pub fn set_mesh(&mut self, device: &wgpu::Device, vertices: &[ColorVertex]) {
        self.mesh = upload(device, "mesh", vertices);
    }

    /// Replaces the grid (line-list vertices).
    pub fn set_grid(&mut self, device: &wgpu::Device, vertices: &[ColorVertex]) {
        self.grid = upload(device, "grid", vertices);
    }

    /// Replaces the octree boxes.
    pub fn set_boxes(&mut self, device: &wgpu::Device, boxes: &[BoxInstance]) {
        self.boxes = upload(device, "boxes", boxes);
    }

    /// Replaces the contact lines.
    pub fn set_contacts(&mut self, device: &wgpu::Device, lines: &[WideLine]) {
        self.contacts = upload(device, "contacts", lines);
    }

    /// Replaces the sample points.
    pub fn set_samples(&mut self, device: &wgpu::Device, points: &[WideLine]) {
        self.samples = upload(device, "samples", points);
    }

    /// Replaces the paths and markers.
    pub fn set_paths(&mut self, device: &wgpu::Device, lines: &[WideLine]) {
        self.overlay = upload(device, "paths", lines);
    }

    /// Replaces the navigation mesh's lines.
    pub fn set_navmesh(&mut self, device: &wgpu::Device, lines: &[WideLine]) {
        self.navmesh = upload(device, "navmesh", lines);
    }

    /// Uploads every array of `frame`.
    pub fn upload(&mut self, device: &wgpu::Device, frame: &FrameData) {
        self.set_mesh(device, &frame.mesh);
        self.set_grid(device, &frame.grid);
        self.set_boxes(device, &frame.boxes);
        self.set_contacts(device, &frame.contacts);
        self.set_samples(device, &frame.samples);
        self.set_navmesh(device, &frame.navmesh);
        self.set_paths(device, &frame.paths);
    }

    /// Records the frame into `encoder` (the caller submits).
    pub fn draw(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        view: &View,
        layers: &Layers,
    ) {
        let light = Vec3::new(0.4, 1.0, 0.25).normalize();
        let uniform = FrameUniform {
            clip_from_world: view.clip_from_world.to_cols_array_2d(),
            eye: view.eye.extend(1.0).to_array(),
            light: light.extend(0.0).to_array(),
            viewport: [target.width() as f32, target.height() as f32, 0.0, 0.0],
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        let mut pass = begin_pass(encoder, target);
        pass.set_bind_group(0, &self.bind_group, &[]);
        let steps: [(bool, &wgpu::RenderPipeline, Option<&Buffer>, u32, bool); 7] = [
            (
                layers.mesh,
                &self.mesh_pipeline,
                self.mesh.as_ref(),
                0,
                false,
            ),
            (
                layers.grid,
                &self.line_pipeline,
                self.grid.as_ref(),
                0,
                false,
            ),
            (
                layers.boxes,
                &self.box_pipeline,
                self.boxes.as_ref(),
                24,
                true,
            ),
            (
                layers.contacts,
                &self.contact_pipeline,
                self.contacts.as_ref(),
                6,
                true,
            ),
            (
                layers.samples,
                &self.contact_pipeline,
                self.samples.as_ref(),
                6,
                true,
            ),
            (
                layers.navmesh,
                &self.contact_pipeline,
                self.navmesh.as_ref(),
                6,
                true,
            ),
            (
                layers.paths,
                &self.overlay_pipeline,
                self.overlay.as_ref(),
                6,
                true,
            ),
        ];
        for (on, pipeline, buffer, vertices, instanced) in steps {
            let Some(buffer) = buffer.filter(|_| on) else {
                continue;
            };
            pass.set_pipeline(pipeline);
            pass.set_vertex_buffer(0, buffer.buffer.slice(..));
            if instanced {
                pass.draw(0..vertices, 0..buffer.count);
            } else {
                pass.draw(0..buffer.count, 0..1);
            }
        }
    }
}
