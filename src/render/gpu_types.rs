//! `#[repr(C)]` mirrors of the structs in `shaders/lighting.wgsl` and
//! `shaders/mesh.wgsl`, built from the scene. Each names its WGSL twin; the
//! size asserts here and the layout test in `tests/shaders.rs` keep them equal.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

use crate::geometry::normal_from_local;
use crate::mesh::Corner;
use crate::scene::{MAX_LIGHTS, Material, OutputEncoding, SpecularModel, TermView};
use crate::shading::{LightGeometry, ShadingLight};

/// `LIGHT_KIND_*` in lighting.wgsl.
pub const LIGHT_KIND_DIRECTIONAL: u32 = 0;
pub const LIGHT_KIND_POINT: u32 = 1;
pub const LIGHT_KIND_SPOT: u32 = 2;

/// WGSL `Light` (lighting.wgsl). A light's ambient is not here: the shaders
/// take the frame's Σ A ([`GpuFrame::ambient`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuLight {
    pub position: [f32; 3],
    pub kind: u32,
    /// Unit; the way a directional light travels or a spot shines.
    pub direction: [f32; 3],
    pub falloff: f32,
    pub color: [f32; 3],
    pub kc: f32,
    pub kl: f32,
    pub kq: f32,
    pub cos_inner: f32,
    pub cos_outer: f32,
}
const _: () = assert!(size_of::<GpuLight>() == 64);

impl From<&ShadingLight> for GpuLight {
    fn from(light: &ShadingLight) -> Self {
        let f = |v: glam::DVec3| v.as_vec3().to_array();
        let mut gpu = Self {
            color: f(light.color),
            kc: light.kc as f32,
            kl: light.kl as f32,
            kq: light.kq as f32,
            ..Self::default()
        };
        match light.geometry {
            LightGeometry::Directional { direction } => {
                gpu.kind = LIGHT_KIND_DIRECTIONAL;
                gpu.direction = f(direction);
            }
            LightGeometry::Point { position } => {
                gpu.kind = LIGHT_KIND_POINT;
                gpu.position = f(position);
            }
            LightGeometry::Spot {
                position,
                direction,
                cos_inner,
                cos_outer,
                falloff,
            } => {
                gpu.kind = LIGHT_KIND_SPOT;
                gpu.position = f(position);
                gpu.direction = f(direction);
                gpu.cos_inner = cos_inner as f32;
                gpu.cos_outer = cos_outer as f32;
                gpu.falloff = falloff as f32;
            }
        }
        gpu
    }
}

/// WGSL `Material` (lighting.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    pub ambient: [f32; 3],
    pub shininess: f32,
    pub diffuse: [f32; 3],
    pub use_vertex_colors: u32,
    pub specular: [f32; 3],
    pub _pad0: f32,
    pub emissive: [f32; 3],
    pub _pad1: f32,
}
const _: () = assert!(size_of::<GpuMaterial>() == 64);

impl From<&Material> for GpuMaterial {
    fn from(m: &Material) -> Self {
        Self {
            ambient: m.ambient.to_array(),
            shininess: m.shininess,
            diffuse: m.diffuse.to_array(),
            use_vertex_colors: m.use_vertex_colors.into(),
            specular: m.specular.to_array(),
            emissive: m.emissive.to_array(),
            ..Self::default()
        }
    }
}

/// `SPECULAR_*` and `TERMS_*` in mesh.wgsl, `ENCODING_*` in lighting.wgsl:
/// the values of the pipeline constants of those names.
pub fn specular_model_code(model: SpecularModel) -> u32 {
    match model {
        SpecularModel::BlinnPhong => 0,
        SpecularModel::Phong => 1,
    }
}
pub fn terms_code(view: TermView) -> u32 {
    match view {
        TermView::Full => 0,
        TermView::Emissive => 1,
        TermView::Ambient => 2,
        TermView::Diffuse => 3,
        TermView::Specular => 4,
    }
}
pub fn encoding_code(encoding: OutputEncoding) -> u32 {
    match encoding {
        OutputEncoding::Classic => 0,
        OutputEncoding::Srgb => 1,
    }
}

/// WGSL `Frame` (mesh.wgsl): per render, bind group 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuFrame {
    pub clip_from_world: [[f32; 4]; 4],
    pub eye: [f32; 3],
    pub _pad0: u32,
    /// Σ A of every enabled light, culled or not.
    pub ambient: [f32; 3],
    pub _pad1: u32,
    pub lights: [GpuLight; MAX_LIGHTS],
}
const _: () = assert!(size_of::<GpuFrame>() == 96 + 64 * MAX_LIGHTS);

/// WGSL `Object` (mesh.wgsl): per object, bind group 1 at a dynamic offset,
/// seen as a uniform block and, for `light_count`, as read-only storage.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuObject {
    pub world_from_local: [[f32; 4]; 4],
    /// The inverse transpose of `world_from_local`'s linear part, as a 4×4.
    pub normal_from_local: [[f32; 4]; 4],
    pub material: GpuMaterial,
    pub light_count: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
    /// Indices into the frame's lights, four to a row (WGSL `array<vec4<u32>, 4>`).
    pub light_indices: [[u32; 4]; MAX_LIGHTS / 4],
}
const _: () = assert!(size_of::<GpuObject>() == 272);

impl GpuObject {
    pub fn new(world_from_local: Mat4, material: &Material, lights: &[u32]) -> Self {
        let mut light_indices = [[0; 4]; MAX_LIGHTS / 4];
        for (i, &index) in lights.iter().take(MAX_LIGHTS).enumerate() {
            light_indices[i / 4][i % 4] = index;
        }
        Self {
            world_from_local: world_from_local.to_cols_array_2d(),
            normal_from_local: normal_from_local(world_from_local).to_cols_array_2d(),
            material: material.into(),
            light_count: lights.len().min(MAX_LIGHTS) as u32,
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
            light_indices,
        }
    }
}

/// WGSL `VertexIn` (mesh.wgsl): one triangle corner of the unwelded stream.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub face_normal: [f32; 3],
    pub centroid: [f32; 3],
    pub color: [f32; 3],
    pub centroid_color: [f32; 3],
}
const _: () = assert!(size_of::<GpuVertex>() == 72);

impl GpuVertex {
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x3,
        3 => Float32x3, 4 => Float32x3, 5 => Float32x3,
    ];
}

impl From<Corner> for GpuVertex {
    fn from(c: Corner) -> Self {
        let a = Vec3::to_array;
        Self {
            position: a(&c.position),
            normal: a(&c.normal),
            face_normal: a(&c.face_normal),
            centroid: a(&c.centroid),
            color: a(&c.color),
            centroid_color: a(&c.centroid_color),
        }
    }
}
