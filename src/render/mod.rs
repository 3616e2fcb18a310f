//! The wgpu renderer: draws a [`Scene`] into an offscreen color + depth
//! target and reads the pixels back. The editor, the CLI, the tests and the
//! benchmark all go through [`Renderer::render`].

pub mod gpu_types;
pub mod lights;
pub mod radiance;
pub mod shaders;
mod target;
pub mod variants;

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use glam::Vec4;
use wgpu::util::DeviceExt;

use crate::geometry::{InputError, MAX_TARGET_SIZE, check_inputs};
use crate::mesh::{Mesh, SceneMeshes};
use crate::scene::{MAX_LIGHTS, Scene, ShadingMode};
use gpu_types::{GpuFrame, GpuLight, GpuObject, GpuVertex};
use lights::{LightPlan, plan_lights};
use radiance::{RadianceLayer, RadianceVertex};
use target::{DEPTH_FORMAT, begin_scene_pass, block_entry};
pub use target::{RenderError, RenderTarget, TargetFormat};
use variants::PipelineKey;

/// What the renderer may skip. Both on by default; off is the generic path,
/// kept for comparison and as the fallback.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Build each draw's pipeline for what its lights and material use.
    pub specialize: bool,
    /// Leave out of each draw the lights that cannot reach it.
    pub cull_lights: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            specialize: true,
            cull_lights: true,
        }
    }
}

/// What the last render did, for tests, the benchmark and the status bar.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// Lights in the frame uniforms.
    pub lights_uploaded: usize,
    /// Lights each object's draw loops over.
    pub lights_per_object: Vec<usize>,
    /// Bytes written to the frame and object blocks (unchanged data is not
    /// written).
    pub uniform_bytes_written: usize,
    /// Pipelines built since the renderer was made.
    pub pipelines_built: usize,
}

/// A GPU copy of one mesh's unwelded stream, kept while its `Arc` lives.
struct GpuMesh {
    mesh: Arc<Mesh>,
    vertices: wgpu::Buffer,
    vertex_count: u32,
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter_info: wgpu::AdapterInfo,
    float_targets: bool,
    shader: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: HashMap<PipelineKey, wgpu::RenderPipeline>,
    pub options: RenderOptions,
    stats: RenderStats,
    /// The uniforms last written, so that unchanged ones are not written again.
    written_frame: Option<GpuFrame>,
    written_objects: Vec<Option<GpuObject>>,
    frame_buffer: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    object_layout: wgpu::BindGroupLayout,
    object_stride: u64,
    object_capacity: usize,
    object_buffer: wgpu::Buffer,
    object_bind_group: wgpu::BindGroup,
    meshes: Vec<GpuMesh>,
    /// Radiosity's display, made on first use.
    radiance: Option<RadianceLayer>,
    /// Validation and out-of-memory errors the device reported, not yet taken.
    gpu_errors: Arc<Mutex<Vec<String>>>,
}

impl Renderer {
    /// A renderer on the adapter wgpu picks (`WGPU_BACKEND`,
    /// `WGPU_ADAPTER_NAME` and `WGPU_POWER_PREF` steer it), without a window.
    pub fn new_headless() -> Result<Self, RenderError> {
        Self::new_headless_on(wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()))
    }

    /// A headless renderer on one of `backends` (tests pin Vulkan for lavapipe).
    pub fn new_headless_on(backends: wgpu::Backends) -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
        });
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
            &instance, None,
        ))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("shadelab device"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::NoDevice {
            adapter: info.name.clone(),
            reason: e.to_string(),
        })?;
        let float_targets = adapter
            .get_texture_format_features(wgpu::TextureFormat::Rgba32Float)
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT);
        Ok(Self::from_device(device, queue, info, float_targets))
    }

    /// A renderer on a device made elsewhere (the editor's, from eframe).
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
        float_targets: bool,
    ) -> Self {
        // wgpu's default handler panics; a frame that meets an error must not.
        let gpu_errors = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&gpu_errors);
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            log::error!("wgpu: {error}");
            if let Ok(mut errors) = sink.lock() {
                errors.push(error.to_string());
            }
        }));
        let source = shaders::compose("mesh.wgsl").expect("mesh.wgsl and its uses ship in SOURCES");
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        // The frame and object blocks are uniform buffers: the cheapest
        // reads on every GPU, and on lavapipe a gathered or broadcast load
        // where a storage read is a loop over the lanes with a bounds check
        // each (what cost the light loop 5 to 10 times its arithmetic).
        // But Mesa 22.3's lavapipe inlines a uniform that alone decides a
        // branch or a loop bound into a shader compiled anew at every draw
        // and never freed (Flat and Gouraud grew by megabytes a second while
        // animating). So nothing in a uniform steers control flow: the
        // scene's choices are pipeline constants (`PipelineKey`), and the
        // object's light count, the loop bound, is read from the object
        // block through a second, read-only storage view of it.
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame layout"),
            entries: &[block_entry(0, wgpu::BufferBindingType::Uniform, false)],
        });
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("object layout"),
            entries: &[
                block_entry(0, wgpu::BufferBindingType::Uniform, true),
                block_entry(
                    1,
                    wgpu::BufferBindingType::Storage { read_only: true },
                    true,
                ),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh pipeline layout"),
            bind_group_layouts: &[Some(&frame_layout), Some(&object_layout)],
            immediate_size: 0,
        });
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame block"),
            size: size_of::<GpuFrame>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame bind group"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let limits = device.limits();
        let alignment = u64::from(
            limits
                .min_uniform_buffer_offset_alignment
                .max(limits.min_storage_buffer_offset_alignment),
        );
        let object_stride = (size_of::<GpuObject>() as u64).div_ceil(alignment) * alignment;
        let (object_buffer, object_bind_group) =
            Self::object_storage(&device, &object_layout, object_stride, 1);
        Self {
            device,
            queue,
            adapter_info,
            float_targets,
            shader,
            pipeline_layout,
            pipelines: HashMap::new(),
            options: RenderOptions::default(),
            stats: RenderStats::default(),
            written_frame: None,
            written_objects: Vec::new(),
            frame_buffer,
            frame_bind_group,
            object_layout,
            object_stride,
            object_capacity: 1,
            object_buffer,
            object_bind_group,
            meshes: Vec::new(),
            radiance: None,
            gpu_errors,
        }
    }

    /// The errors the device reported since the last call (shader,
    /// validation, out of memory), oldest first.
    pub fn take_gpu_errors(&self) -> Vec<String> {
        self.gpu_errors
            .lock()
            .map(|mut errors| std::mem::take(&mut *errors))
            .unwrap_or_default()
    }

    /// `Err` with the device's errors, if it reported any.
    fn check_gpu_errors(&self) -> Result<(), RenderError> {
        let errors = self.take_gpu_errors();
        if errors.is_empty() {
            Ok(())
        } else {
            Err(RenderError::Gpu(errors.join("; ")))
        }
    }

    fn object_storage(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        stride: u64,
        capacity: usize,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("object blocks"),
            size: stride * capacity as u64,
            usage: wgpu::BufferUsages::UNIFORM
                | wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // One object's block, as a uniform and as storage (its light count).
        let block = |binding| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &buffer,
                offset: 0,
                size: wgpu::BufferSize::new(size_of::<GpuObject>() as u64),
            }),
        };
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("object bind group"),
            layout,
            entries: &[block(0), block(1)],
        });
        (buffer, bind_group)
    }

    fn radiance_layer(&mut self) -> &mut RadianceLayer {
        let device = &self.device;
        self.radiance
            .get_or_insert_with(|| RadianceLayer::new(device))
    }

    /// Uploads a solution to draw with [`Renderer::render_radiance`],
    /// replacing the last one; no vertices: nothing to draw.
    pub fn set_radiance(&mut self, vertices: &[RadianceVertex]) {
        let device = self.device.clone();
        self.radiance_layer().set(&device, vertices);
    }

    /// Whether a solution is uploaded.
    pub fn has_radiance(&self) -> bool {
        self.radiance
            .as_ref()
            .is_some_and(RadianceLayer::has_vertices)
    }

    /// Draws the uploaded solution from `scene`'s camera, clamped and
    /// encoded as the scene says, over its background.
    pub fn render_radiance(
        &mut self,
        scene: &Scene,
        target: &RenderTarget,
    ) -> Result<(), RenderError> {
        let (device, queue) = (self.device.clone(), self.queue.clone());
        self.radiance_layer().draw(&device, &queue, scene, target);
        self.check_gpu_errors()
    }

    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.adapter_info
    }

    /// "name (backend, device type)", for status lines and the CLI.
    pub fn adapter_description(&self) -> String {
        let info = &self.adapter_info;
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// A color + depth target of the given size and format.
    pub fn create_target(
        &self,
        width: u32,
        height: u32,
        format: TargetFormat,
    ) -> Result<RenderTarget, RenderError> {
        if !(1..=MAX_TARGET_SIZE).contains(&width) || !(1..=MAX_TARGET_SIZE).contains(&height) {
            return Err(InputError::Size { width, height }.into());
        }
        if format == TargetFormat::Rgba32Float && !self.float_targets {
            return Err(RenderError::UnsupportedFormat(format.texture_format()));
        }
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, usage| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = texture(
            "target color",
            format.texture_format(),
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let depth = texture(
            "target depth",
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        Ok(RenderTarget {
            color_view: color.create_view(&wgpu::TextureViewDescriptor::default()),
            depth_view: depth.create_view(&wgpu::TextureViewDescriptor::default()),
            color,
            width,
            height,
            format,
        })
    }

    /// The pipeline for `key`, built the first time it is asked for.
    fn pipeline(&mut self, key: PipelineKey) -> &wgpu::RenderPipeline {
        let (device, shader, layout) = (&self.device, &self.shader, &self.pipeline_layout);
        let built = &mut self.stats.pipelines_built;
        self.pipelines.entry(key).or_insert_with(|| {
            *built += 1;
            let (vs, fs) = match key.shading {
                ShadingMode::Flat => ("vs_flat", "fs_flat"),
                ShadingMode::Gouraud => ("vs_gouraud", "fs_gouraud"),
                ShadingMode::Phong => ("vs_phong", "fs_phong"),
            };
            let constants = key.constants();
            let options = wgpu::PipelineCompilationOptions {
                constants: &constants,
                zero_initialize_workgroup_memory: true,
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(&format!("mesh {key:?}")),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some(vs),
                    compilation_options: options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: size_of::<GpuVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &GpuVertex::ATTRIBUTES,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    // Back faces are culled, as in the CPU reference: a
                    // closed mesh never shows them, and a face resting on
                    // another (the cube's bottom on the plane) cannot fight.
                    cull_mode: Some(wgpu::Face::Back),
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
                    entry_point: Some(fs),
                    compilation_options: options,
                    targets: &[Some(key.format.texture_format().into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        })
    }

    /// The pipeline key of each object's draw under the current options.
    fn draw_keys(
        &self,
        scene: &Scene,
        meshes: &SceneMeshes,
        plan: &LightPlan,
        format: TargetFormat,
        shading: ShadingMode,
    ) -> Vec<PipelineKey> {
        scene
            .objects
            .iter()
            .zip(&meshes.0)
            .zip(&plan.objects)
            .map(|((object, mesh), lights)| {
                if self.options.specialize {
                    PipelineKey::specialized(
                        scene,
                        shading,
                        format,
                        lights.indices.iter().map(|&i| plan.uploaded[i as usize]),
                        &object.material,
                        mesh,
                    )
                } else {
                    PipelineKey::generic(scene, shading, format)
                }
            })
            .collect()
    }

    /// Builds now the pipelines `scene` needs in every shading mode, so that
    /// opening a scene or switching modes does not stall a frame. Returns
    /// how many were built.
    pub fn warm_up(
        &mut self,
        scene: &Scene,
        meshes: &SceneMeshes,
        time: f32,
        format: TargetFormat,
    ) -> usize {
        let before = self.stats.pipelines_built;
        if meshes.0.len() == scene.objects.len() {
            let plan = plan_lights(scene, &meshes.0, time, self.cull_budget(format));
            for shading in ShadingMode::ALL {
                for key in self.draw_keys(scene, meshes, &plan, format, shading) {
                    self.pipeline(key);
                }
            }
        }
        self.stats.pipelines_built - before
    }

    /// The culling budget on `format`, or `None` with culling off.
    fn cull_budget(&self, format: TargetFormat) -> Option<f64> {
        self.options.cull_lights.then(|| format.cull_budget())
    }

    /// What the last render did.
    pub fn last_stats(&self) -> &RenderStats {
        &self.stats
    }

    /// Writes a uniform block unless it equals what was last written there.
    fn write_uniform<T: bytemuck::Pod + PartialEq>(
        queue: &wgpu::Queue,
        buffer: &wgpu::Buffer,
        offset: u64,
        value: &T,
        written: &mut Option<T>,
        bytes: &mut usize,
    ) {
        if written.as_ref() != Some(value) {
            queue.write_buffer(buffer, offset, bytemuck::bytes_of(value));
            *written = Some(*value);
            *bytes += size_of::<T>();
        }
    }

    /// The GPU stream of a mesh, uploaded the first time it is seen.
    fn mesh_index(&mut self, mesh: &Arc<Mesh>) -> usize {
        if let Some(i) = self.meshes.iter().position(|m| Arc::ptr_eq(&m.mesh, mesh)) {
            return i;
        }
        let vertices: Vec<GpuVertex> = mesh.corners().map(GpuVertex::from).collect();
        let buffer = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
        self.meshes.push(GpuMesh {
            mesh: Arc::clone(mesh),
            vertices: buffer,
            vertex_count: vertices.len() as u32,
        });
        self.meshes.len() - 1
    }

    /// Drops GPU copies of meshes no longer in `keep`.
    pub fn retain_meshes(&mut self, keep: &SceneMeshes) {
        self.meshes
            .retain(|m| keep.0.iter().any(|k| Arc::ptr_eq(k, &m.mesh)));
    }

    /// Renders `scene` with its lights where the animation puts them at
    /// `time` seconds. The scene is validated first: an invalid value never
    /// reaches the GPU.
    pub fn render(
        &mut self,
        scene: &Scene,
        meshes: &SceneMeshes,
        time: f32,
        target: &RenderTarget,
    ) -> Result<(), RenderError> {
        check_inputs(scene, meshes, target.width, target.height)?;
        let plan = plan_lights(scene, &meshes.0, time, self.cull_budget(target.format));
        let mut bytes = 0;
        Self::write_uniform(
            &self.queue,
            &self.frame_buffer,
            0,
            &frame_uniforms(scene, &plan, target),
            &mut self.written_frame,
            &mut bytes,
        );
        if scene.objects.len() > self.object_capacity {
            self.object_capacity = scene.objects.len().next_power_of_two();
            (self.object_buffer, self.object_bind_group) = Self::object_storage(
                &self.device,
                &self.object_layout,
                self.object_stride,
                self.object_capacity,
            );
            self.written_objects.clear();
        }
        self.written_objects.resize(scene.objects.len(), None);
        for (i, (object, lights)) in scene.objects.iter().zip(&plan.objects).enumerate() {
            let uniforms = GpuObject::new(
                object.transform.world_from_local(),
                &object.material,
                &lights.indices,
            );
            Self::write_uniform(
                &self.queue,
                &self.object_buffer,
                i as u64 * self.object_stride,
                &uniforms,
                &mut self.written_objects[i],
                &mut bytes,
            );
        }
        let draws: Vec<usize> = meshes.0.iter().map(|m| self.mesh_index(m)).collect();
        let keys = self.draw_keys(scene, meshes, &plan, target.format, scene.shading);
        for &key in &keys {
            self.pipeline(key);
        }
        self.stats.lights_uploaded = plan.uploaded.len();
        self.stats.lights_per_object = plan.objects.iter().map(|o| o.indices.len()).collect();
        self.stats.uniform_bytes_written = bytes;

        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("render scene"),
            });
        {
            let mut pass = begin_scene_pass(&mut encoder, target, scene);
            pass.set_bind_group(0, &self.frame_bind_group, &[]);
            for (i, (&mesh, key)) in draws.iter().zip(&keys).enumerate() {
                pass.set_pipeline(&self.pipelines[key]);
                let offset = (i as u64 * self.object_stride) as u32;
                pass.set_bind_group(1, &self.object_bind_group, &[offset, offset]);
                let gpu_mesh = &self.meshes[mesh];
                pass.set_vertex_buffer(0, gpu_mesh.vertices.slice(..));
                pass.draw(0..gpu_mesh.vertex_count, 0..1);
            }
        }
        self.queue.submit([encoder.finish()]);
        self.check_gpu_errors()
    }

    /// Blocks until the GPU has finished all submitted work (frame timing).
    pub fn wait_idle(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(drop)
            .map_err(|e| RenderError::Readback(e.to_string()))
    }

    /// Copies the target's color into memory, row by row, tightly packed.
    fn read_bytes(&self, target: &RenderTarget) -> Result<Vec<u8>, RenderError> {
        let row = target.width * target.format.bytes_per_pixel();
        let padded_row =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row) * u64::from(target.height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        encoder.copy_texture_to_buffer(
            target.color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: None,
                },
            },
            target.color.size(),
        );
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            // The receiver waits below; a send can only fail if it is gone.
            let _ = sender.send(result);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mapped = buffer
            .get_mapped_range(..)
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut bytes = Vec::with_capacity((row * target.height) as usize);
        for chunk in mapped.chunks(padded_row as usize) {
            bytes.extend_from_slice(&chunk[..row as usize]);
        }
        Ok(bytes)
    }

    /// The target as an 8-bit image (an `Rgba8` target).
    pub fn read_rgba8(&self, target: &RenderTarget) -> Result<image::RgbaImage, RenderError> {
        if target.format != TargetFormat::Rgba8 {
            return Err(RenderError::Readback("the target is not 8-bit".into()));
        }
        let bytes = self.read_bytes(target)?;
        image::RgbaImage::from_raw(target.width, target.height, bytes)
            .ok_or_else(|| RenderError::Readback("short image".into()))
    }

    /// The target as float pixels, row-major (an `Rgba32Float` target).
    pub fn read_rgba32f(&self, target: &RenderTarget) -> Result<Vec<Vec4>, RenderError> {
        if target.format != TargetFormat::Rgba32Float {
            return Err(RenderError::Readback("the target is not float".into()));
        }
        let bytes = self.read_bytes(target)?;
        Ok(bytes
            .chunks_exact(16)
            .map(|px| Vec4::from_array(bytemuck::pod_read_unaligned(px)))
            .collect())
    }
}

/// The per-render uniforms: the camera, and the lights that reach some object.
fn frame_uniforms(scene: &Scene, plan: &LightPlan, target: &RenderTarget) -> GpuFrame {
    let aspect = target.width as f32 / target.height as f32;
    let mut lights = [GpuLight::default(); MAX_LIGHTS];
    for (slot, light) in lights.iter_mut().zip(&plan.uploaded) {
        *slot = GpuLight::from(light);
    }
    GpuFrame {
        clip_from_world: scene.camera.clip_from_world(aspect).to_cols_array_2d(),
        eye: scene.camera.eye().to_array(),
        _pad0: 0,
        ambient: plan.ambient.to_array(),
        _pad1: 0,
        lights,
    }
}
