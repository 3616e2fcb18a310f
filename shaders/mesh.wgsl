// Bindings and entry points for the three shading modes (SPEC.md section 4).
// Composed after lighting.wgsl (see `src/render/shaders.rs`).
// uses: lighting.wgsl

const MAX_LIGHTS: u32 = 16u;
const SPECULAR_BLINN_PHONG: u32 = 0u;
const SPECULAR_PHONG: u32 = 1u;
const TERMS_FULL: u32 = 0u;
const TERMS_EMISSIVE: u32 = 1u;
const TERMS_AMBIENT: u32 = 2u;
const TERMS_DIFFUSE: u32 = 3u;
const TERMS_SPECULAR: u32 = 4u;

// Pipeline variants (src/render/variants.rs): what a draw's lights and
// material use. The defaults are the generic path, which keeps everything;
// SPECULAR_MODEL 2 reads the model from the frame uniforms.
override HAS_DIRECTIONAL: bool = true;
override HAS_POSITIONAL: bool = true;
override HAS_SPOT: bool = true;
override HAS_ATTENUATION: bool = true;
override HAS_SPECULAR: bool = true;
override HAS_VERTEX_COLORS: bool = true;
override SPECULAR_MODEL: u32 = 2u;

// Twin of `GpuFrame` (src/render/gpu_types.rs).
struct Frame {
    clip_from_world: mat4x4<f32>,
    eye: vec3<f32>,
    light_count: u32,
    specular_model: u32,
    encoding: u32,
    terms: u32,
    _pad: u32,
    lights: array<Light, MAX_LIGHTS>,
}

// Twin of `GpuObject` (src/render/gpu_types.rs).
struct Object {
    world_from_local: mat4x4<f32>,
    normal_from_local: mat4x4<f32>,
    material: Material,
    // Σ A of the lights culled for this object: their ambient still counts.
    culled_ambient: vec3<f32>,
    light_count: u32,
    // Indices into frame.lights of the lights that can reach this object.
    light_indices: array<vec4<u32>, 4>,
}

// Read-only storage, not uniform: see `Renderer::from_device`.
@group(0) @binding(0) var<storage, read> frame: Frame;
@group(1) @binding(0) var<storage, read> object: Object;

// Twin of `GpuVertex` (src/render/gpu_types.rs): one corner of a triangle.
struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) face_normal: vec3<f32>,
    @location(3) centroid: vec3<f32>,
    @location(4) color: vec3<f32>,
    @location(5) centroid_color: vec3<f32>,
}

fn world_point(local: vec3<f32>) -> vec3<f32> {
    return (object.world_from_local * vec4<f32>(local, 1.0)).xyz;
}

fn world_normal(local: vec3<f32>) -> vec4<f32> {
    return unit_normal((object.normal_from_local * vec4<f32>(local, 0.0)).xyz);
}

// The whole sum of SPEC.md section 3 at one point, before clamping.
// `n.w` is 0 where no usable normal exists.
fn shade(p: vec3<f32>, n: vec4<f32>, vertex_color: vec3<f32>) -> vec3<f32> {
    let m = object.material;
    var tint = vec3<f32>(1.0);
    if HAS_VERTEX_COLORS && m.use_vertex_colors != 0u {
        tint = vertex_color;
    }
    let ka = m.ambient * tint;
    let kd = m.diffuse * tint;
    let v = normalize(frame.eye - p);
    var phong_specular = SPECULAR_MODEL == SPECULAR_PHONG;
    if SPECULAR_MODEL > SPECULAR_PHONG {
        phong_specular = frame.specular_model == SPECULAR_PHONG;
    }
    let variant = Variant(HAS_DIRECTIONAL, HAS_POSITIONAL, HAS_SPOT, HAS_ATTENUATION, HAS_SPECULAR);
    var terms = Terms(m.emissive, ambient(ka, object.culled_ambient), vec3<f32>(0.0), vec3<f32>(0.0));
    for (var i = 0u; i < min(object.light_count, MAX_LIGHTS); i++) {
        let light = frame.lights[object.light_indices[i / 4u][i % 4u]];
        terms = shade_light(terms, light, p, n.xyz, n.w > 0.0, v, ka, kd, m.specular, m.shininess, phong_specular, variant);
    }
    return terms_view(terms, frame.terms);
}

// What the image shows: the sum, or one term alone (twin of `Terms::view`).
fn terms_view(t: Terms, view: u32) -> vec3<f32> {
    switch view {
        case TERMS_EMISSIVE: { return t.emissive; }
        case TERMS_AMBIENT: { return t.ambient; }
        case TERMS_DIFFUSE: { return t.diffuse; }
        case TERMS_SPECULAR: { return t.specular; }
        case TERMS_FULL, default: { return terms_sum(t); }
    }
}

// Normal for a corner: the vertex normal, or the face normal where it is degenerate.
fn corner_normal(normal: vec3<f32>, face_normal: vec3<f32>) -> vec4<f32> {
    let n = world_normal(normal);
    if n.w > 0.0 {
        return n;
    }
    return world_normal(face_normal);
}

fn encode(c: vec3<f32>) -> vec4<f32> {
    return encode_output(c, frame.encoding);
}

struct ColorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
}

struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) color: vec3<f32>,
}

fn clip_position(local: vec3<f32>) -> vec4<f32> {
    return frame.clip_from_world * vec4<f32>(world_point(local), 1.0);
}

// Flat: once per triangle, at its centroid with its face normal. All three
// corners compute the same color; the flat interpolant takes one of them.
@vertex
fn vs_flat(in: VertexIn) -> FlatOut {
    let color = shade(world_point(in.centroid), world_normal(in.face_normal), in.centroid_color);
    return FlatOut(clip_position(in.position), saturate(color));
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return encode(in.color);
}

// Gouraud: per vertex, clamped there, interpolated perspective-correct.
@vertex
fn vs_gouraud(in: VertexIn) -> ColorOut {
    let color = shade(world_point(in.position), corner_normal(in.normal, in.face_normal), in.color);
    return ColorOut(clip_position(in.position), saturate(color));
}

@fragment
fn fs_gouraud(in: ColorOut) -> @location(0) vec4<f32> {
    return encode(in.color);
}

struct PhongOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) world_normal: vec3<f32>,
    @location(2) @interpolate(flat) world_face_normal: vec4<f32>,
    @location(3) color: vec3<f32>,
}

// Phong: position and unit vertex normal interpolated, lit per fragment.
@vertex
fn vs_phong(in: VertexIn) -> PhongOut {
    let p = world_point(in.position);
    return PhongOut(
        frame.clip_from_world * vec4<f32>(p, 1.0),
        p,
        corner_normal(in.normal, in.face_normal).xyz,
        world_normal(in.face_normal),
        in.color,
    );
}

@fragment
fn fs_phong(in: PhongOut) -> @location(0) vec4<f32> {
    var n = unit_normal(in.world_normal);
    if n.w == 0.0 {
        n = in.world_face_normal;
    }
    return encode(shade(in.world_position, n, in.color));
}
