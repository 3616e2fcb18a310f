// Bindings and entry points for the three shading modes (SPEC.md section 4).
// Composed after lighting.wgsl (see `src/render/shaders.rs`).
// uses: lighting.wgsl

const MAX_LIGHTS: u32 = 16u;
const SPECULAR_PHONG: u32 = 1u;
const TERMS_FULL: u32 = 0u;
const TERMS_EMISSIVE: u32 = 1u;
const TERMS_AMBIENT: u32 = 2u;
const TERMS_DIFFUSE: u32 = 3u;
const TERMS_SPECULAR: u32 = 4u;

// Pipeline constants (src/render/variants.rs). What a draw's lights and
// material use: the defaults are the generic path, which keeps everything.
override HAS_DIRECTIONAL: bool = true;
override HAS_POSITIONAL: bool = true;
override HAS_SPOT: bool = true;
override HAS_ATTENUATION: bool = true;
override HAS_SPECULAR: bool = true;
override HAS_VERTEX_COLORS: bool = true;
// And the scene's choices that steer control flow: `SPECULAR_*`, `TERMS_*`
// and `ENCODING_*` (lighting.wgsl).
override SPECULAR_MODEL: u32 = 0u;
override TERMS: u32 = 0u;
override ENCODING: u32 = 0u;

// Twin of `GpuFrame` (src/render/gpu_types.rs).
struct Frame {
    clip_from_world: mat4x4<f32>,
    eye: vec3<f32>,
    _pad0: u32,
    // Σ A of every enabled light, culled or not: ambient is neither
    // attenuated nor coned, so Ka ⊙ Σ A is added once, not per light.
    ambient: vec3<f32>,
    _pad1: u32,
    lights: array<Light, MAX_LIGHTS>,
}

// Twin of `GpuObject` (src/render/gpu_types.rs).
struct Object {
    world_from_local: mat4x4<f32>,
    normal_from_local: mat4x4<f32>,
    material: Material,
    light_count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    // Indices into frame.lights of the lights that can reach this object.
    light_indices: array<vec4<u32>, 4>,
}

// Uniform blocks, read for arithmetic only. No branch or loop bound may
// depend on uniform values alone: Mesa 22.3's lavapipe inlines such values
// and compiles the shader again at every draw, never freeing the old one.
// So the scene's choices are pipeline constants, and the one per-object
// value that bounds a loop, the light count, is read from the same block
// through a read-only storage view (`Renderer::from_device`).
@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var<uniform> object: Object;
@group(1) @binding(1) var<storage, read> object_steering: Object;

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

// The lights the object's draw loops over (see the bindings above).
fn object_light_count() -> u32 {
    return min(object_steering.light_count, MAX_LIGHTS);
}

// The whole sum of SPEC.md section 3 at one point, before clamping, over
// the object's first `light_count` lights (twin of `shade` in
// src/shading.rs, which adds each light's ambient in its loop: the same
// sum). `n.w` is 0 where no usable normal exists.
fn shade(p: vec3<f32>, n: vec4<f32>, vertex_color: vec3<f32>, light_count: u32) -> vec3<f32> {
    let m = object.material;
    // A select, not a branch: the flag is a uniform (see the bindings).
    let tint = select(vec3<f32>(1.0), vertex_color, HAS_VERTEX_COLORS && m.use_vertex_colors != 0u);
    let ka = m.ambient * tint;
    let kd = m.diffuse * tint;
    let v = normalize(frame.eye - p);
    let variant = Variant(HAS_DIRECTIONAL, HAS_POSITIONAL, HAS_SPOT, HAS_ATTENUATION, HAS_SPECULAR);
    var terms = Terms(m.emissive, ambient(ka, frame.ambient), vec3<f32>(0.0), vec3<f32>(0.0));
    if n.w > 0.0 {
        for (var i = 0u; i < light_count; i++) {
            let light = frame.lights[object.light_indices[i / 4u][i % 4u]];
            terms = shade_light(terms, light, p, n.xyz, v, kd, m.specular, m.shininess, SPECULAR_MODEL == SPECULAR_PHONG, variant);
        }
    }
    return terms_view(terms, TERMS);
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
    return encode_output(c, ENCODING);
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
    let color = shade(world_point(in.centroid), world_normal(in.face_normal), in.centroid_color, object_light_count());
    return FlatOut(clip_position(in.position), saturate(color));
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return encode(in.color);
}

// Gouraud: per vertex, clamped there, interpolated perspective-correct.
@vertex
fn vs_gouraud(in: VertexIn) -> ColorOut {
    let color = shade(world_point(in.position), corner_normal(in.normal, in.face_normal), in.color, object_light_count());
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
    // Read once per vertex: a storage read costs far more per fragment.
    @location(4) @interpolate(flat) light_count: u32,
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
        object_light_count(),
    );
}

@fragment
fn fs_phong(in: PhongOut) -> @location(0) vec4<f32> {
    var n = unit_normal(in.world_normal);
    if n.w == 0.0 {
        n = in.world_face_normal;
    }
    return encode(shade(in.world_position, n, in.color, in.light_count));
}
