//! Radiosity's solution on the GPU (SPEC.md 8.2): triangles whose corners
//! carry the radiance `B` leaving them (made by
//! `global::radiosity::radiance_vertices`), uploaded once per solution and
//! drawn from any camera. Orbiting the camera recomputes nothing.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use super::gpu_types::encoding_code;
use super::target::{DEPTH_FORMAT, RenderTarget, TargetFormat, begin_scene_pass, block_entry};
use crate::scene::{OutputEncoding, Scene};

/// WGSL `RadianceIn` (radiance.wgsl): one patch corner.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct RadianceVertex {
    pub position: [f32; 3],
    pub radiance: [f32; 3],
}

/// WGSL `RadianceView` (radiance.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
struct GpuRadianceView {
    clip_from_world: [[f32; 4]; 4],
}

/// The pipeline, its view block, and the solution last uploaded.
pub(super) struct RadianceLayer {
    pipelines: HashMap<(TargetFormat, OutputEncoding), wgpu::RenderPipeline>,
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    view_buffer: wgpu::Buffer,
    view_bind_group: wgpu::BindGroup,
    vertices: Option<(wgpu::Buffer, u32)>,
}

impl RadianceLayer {
    pub(super) fn new(device: &wgpu::Device) -> Self {
        let source = super::shaders::compose("radiance.wgsl")
            .expect("radiance.wgsl and its uses ship in SOURCES");
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("radiance.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("radiance view layout"),
            entries: &[block_entry(0, wgpu::BufferBindingType::Uniform, false)],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("radiance pipeline layout"),
            bind_group_layouts: &[Some(&view_layout)],
            immediate_size: 0,
        });
        let view_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("radiance view block"),
            size: size_of::<GpuRadianceView>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let view_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("radiance view bind group"),
            layout: &view_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: view_buffer.as_entire_binding(),
            }],
        });
        Self {
            pipelines: HashMap::new(),
            shader,
            layout,
            view_buffer,
            view_bind_group,
            vertices: None,
        }
    }

    fn pipeline(
        &mut self,
        device: &wgpu::Device,
        format: TargetFormat,
        encoding: OutputEncoding,
    ) -> &wgpu::RenderPipeline {
        let (shader, layout) = (&self.shader, &self.layout);
        self.pipelines.entry((format, encoding)).or_insert_with(|| {
            let constants = [("ENCODING", f64::from(encoding_code(encoding)))];
            let options = wgpu::PipelineCompilationOptions {
                constants: &constants,
                zero_initialize_workgroup_memory: true,
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("radiance"),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some("vs_radiance"),
                    compilation_options: options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: size_of::<RadianceVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    // Back sides are drawn black by the shader, not culled.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: shader,
                    entry_point: Some("fs_radiance"),
                    compilation_options: options,
                    targets: &[Some(format.texture_format().into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        })
    }
}

impl RadianceLayer {
    /// Uploads a solution, replacing the last one; no vertices: nothing to draw.
    pub(super) fn set(&mut self, device: &wgpu::Device, vertices: &[RadianceVertex]) {
        self.vertices = (!vertices.is_empty()).then(|| {
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("radiance corners"),
                contents: bytemuck::cast_slice(vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
            (buffer, vertices.len() as u32)
        });
    }

    pub(super) fn has_vertices(&self) -> bool {
        self.vertices.is_some()
    }

    /// Draws the uploaded solution from `scene`'s camera, clamped and
    /// encoded as the scene says, over its background.
    pub(super) fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        target: &RenderTarget,
    ) {
        let aspect = target.width as f32 / target.height as f32;
        let view = GpuRadianceView {
            clip_from_world: scene.camera.clip_from_world(aspect).to_cols_array_2d(),
        };
        queue.write_buffer(&self.view_buffer, 0, bytemuck::bytes_of(&view));
        self.pipeline(device, target.format, scene.encoding);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("render radiance"),
        });
        {
            let mut pass = begin_scene_pass(&mut encoder, target, scene);
            if let Some((buffer, count)) = &self.vertices {
                pass.set_pipeline(&self.pipelines[&(target.format, scene.encoding)]);
                pass.set_bind_group(0, &self.view_bind_group, &[]);
                pass.set_vertex_buffer(0, buffer.slice(..));
                pass.draw(0..*count, 0..1);
            }
        }
        queue.submit([encoder.finish()]);
    }
}
