//! What every drawing of the renderer starts from: the target it draws
//! into, the errors it can meet, and the pass that clears the target.

use super::lights;
use crate::geometry::InputError;
use crate::scene::Scene;

pub(super) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter found ({0}). Install a Vulkan driver (on Debian or Ubuntu: \
         `apt-get install mesa-vulkan-drivers` for the lavapipe software renderer), \
         or render on the CPU reference with --cpu"
    )]
    NoAdapter(String),
    #[error("the GPU adapter {adapter:?} refused a device: {reason}")]
    NoDevice { adapter: String, reason: String },
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("the adapter cannot render to {0:?} (float targets need Vulkan, e.g. lavapipe)")]
    UnsupportedFormat(wgpu::TextureFormat),
    #[error("reading the image back failed: {0}")]
    Readback(String),
    #[error("the GPU reported: {0}")]
    Gpu(String),
}

/// The pixel formats a target can have.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TargetFormat {
    /// 8 bits a channel, what the viewport and PNGs show.
    Rgba8,
    /// 32-bit float a channel, for exact comparisons.
    Rgba32Float,
}

impl TargetFormat {
    /// How much light culling may leave out on this target.
    pub(super) fn cull_budget(self) -> f64 {
        match self {
            Self::Rgba8 => lights::CULL_BUDGET,
            Self::Rgba32Float => lights::FLOAT_CULL_BUDGET,
        }
    }

    pub(super) fn texture_format(self) -> wgpu::TextureFormat {
        match self {
            Self::Rgba8 => wgpu::TextureFormat::Rgba8Unorm,
            Self::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        }
    }

    pub(super) fn bytes_per_pixel(self) -> u32 {
        match self {
            Self::Rgba8 => 4,
            Self::Rgba32Float => 16,
        }
    }
}

/// An offscreen color + depth pair (no MSAA).
pub struct RenderTarget {
    pub color: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    pub(super) depth_view: wgpu::TextureView,
    pub width: u32,
    pub height: u32,
    pub format: TargetFormat,
}

/// A buffer binding seen by both stages (see `Renderer::from_device` for
/// which blocks are uniform and which storage).
pub(super) fn block_entry(
    binding: u32,
    ty: wgpu::BufferBindingType,
    dynamic: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A pass on `target` cleared to the scene's background (clamped, as the
/// CPU reference shows it) and the far depth.
pub(super) fn begin_scene_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &RenderTarget,
    scene: &Scene,
) -> wgpu::RenderPass<'e> {
    let bg = scene
        .background
        .clamp(glam::Vec3::ZERO, glam::Vec3::ONE)
        .as_dvec3();
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("scene pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &target.color_view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color {
                    r: bg.x,
                    g: bg.y,
                    b: bg.z,
                    a: 1.0,
                }),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &target.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}
