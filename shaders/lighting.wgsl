// The lighting contract (SPEC.md sections 2, 3 and 6) in WGSL: pure
// functions, no bindings. Twin of `src/shading.rs`: the same names, the same
// guards. WGSL assumes finite math, so every guard selects; none multiplies a
// possible NaN by zero.
//
// Glossary (world space, unit vectors unless said otherwise): p the lit
// point, n the normal, v towards the eye, l towards the light,
// h = normalize(l + v), r = 2(n·l)n - l, d the distance to a point or spot
// light, s the shininess.

const LIGHT_AT_POINT: f32 = 1e-6;
const MIN_ATTENUATION_DENOMINATOR: f32 = 1e-6;
const ZERO_LENGTH: f32 = 1e-6;

// Twin of `GpuLight` (src/render/gpu_types.rs).
const LIGHT_KIND_DIRECTIONAL: u32 = 0u;
const LIGHT_KIND_POINT: u32 = 1u;
const LIGHT_KIND_SPOT: u32 = 2u;

struct Light {
    position: vec3<f32>,
    kind: u32,
    direction: vec3<f32>,
    falloff: f32,
    color: vec3<f32>,
    kc: f32,
    kl: f32,
    kq: f32,
    cos_inner: f32,
    cos_outer: f32,
}

// Twin of `GpuMaterial` (src/render/gpu_types.rs).
struct Material {
    ambient: vec3<f32>,
    shininess: f32,
    diffuse: vec3<f32>,
    use_vertex_colors: u32,
    specular: vec3<f32>,
    _pad0: f32,
    emissive: vec3<f32>,
    _pad1: f32,
}

// Twin of `Terms` (src/shading.rs).
struct Terms {
    emissive: vec3<f32>,
    ambient: vec3<f32>,
    diffuse: vec3<f32>,
    specular: vec3<f32>,
}

struct LightDirection {
    l: vec3<f32>,
    d: f32,
}

fn ambient(ka: vec3<f32>, light_ambient: vec3<f32>) -> vec3<f32> {
    return ka * light_ambient;
}

fn diffuse(n_dot_l: f32) -> f32 {
    return max(0.0, n_dot_l);
}

// x^s with x clamped to >= 0, x^0 = 1, and 0^s = 0 selected. The guard on
// `s` is a select, not a branch: `s` is often a uniform, and a branch on a
// uniform alone is what lavapipe recompiles shaders for (mesh.wgsl). For
// x > 0, s = 0 gives exp2(0) = 1 exactly.
fn specular_power(x_in: f32, s: f32) -> f32 {
    let x = max(x_in, 0.0);
    if x == 0.0 {
        return select(0.0, 1.0, s == 0.0);
    }
    return exp2(s * log2(x));
}

fn specular_blinn_phong(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, s: f32) -> f32 {
    let l_plus_v = l + v;
    let len = length(l_plus_v);
    if len < ZERO_LENGTH {
        return 0.0;
    }
    return specular_power(dot(n, l_plus_v / len), s);
}

fn specular_phong(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, s: f32) -> f32 {
    let r = 2.0 * dot(n, l) * n - l;
    return specular_power(dot(r, v), s);
}

fn attenuation(kc: f32, kl: f32, kq: f32, d: f32) -> f32 {
    return 1.0 / max(kc + kl * d + kq * d * d, MIN_ATTENUATION_DENOMINATOR);
}

fn spot_factor(cos_alpha: f32, cos_inner: f32, cos_outer: f32, falloff: f32) -> f32 {
    if cos_inner <= cos_outer {
        return select(0.0, 1.0, cos_alpha >= cos_outer);
    }
    let ramp = clamp((cos_alpha - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0);
    if ramp == 0.0 {
        return 0.0;
    }
    return specular_power(ramp, falloff);
}

// What a pipeline variant keeps (override constants in mesh.wgsl). A flag is
// false only when no light or material of the draw needs it, so a variant
// computes the same sum as the generic path, which keeps everything.
struct Variant {
    directional: bool,
    // Point or spot lights.
    positional: bool,
    spot: bool,
    attenuation: bool,
    specular: bool,
}

fn light_direction(light: Light, p: vec3<f32>, n: vec3<f32>, variant: Variant) -> LightDirection {
    if variant.directional && (!variant.positional || light.kind == LIGHT_KIND_DIRECTIONAL) {
        return LightDirection(-light.direction, 0.0);
    }
    let to_light = light.position - p;
    let d = length(to_light);
    if d < LIGHT_AT_POINT {
        return LightDirection(n, 0.0);
    }
    return LightDirection(to_light / d, d);
}

fn light_falloff(light: Light, l: vec3<f32>, d: f32, variant: Variant) -> f32 {
    if variant.directional && (!variant.positional || light.kind == LIGHT_KIND_DIRECTIONAL) {
        return 1.0;
    }
    var att = 1.0;
    if variant.attenuation {
        att = attenuation(light.kc, light.kl, light.kq, d);
    }
    if variant.spot && light.kind == LIGHT_KIND_SPOT {
        return att * spot_factor(dot(-l, light.direction), light.cos_inner, light.cos_outer, light.falloff);
    }
    return att;
}

// One light's diffuse and specular terms at a point with a usable normal,
// added to `terms` (its ambient is in the frame's Σ A: see `shade` in
// mesh.wgsl).
fn shade_light(
    terms: Terms,
    light: Light,
    p: vec3<f32>,
    n: vec3<f32>,
    v: vec3<f32>,
    kd: vec3<f32>,
    ks: vec3<f32>,
    s: f32,
    phong_specular: bool,
    variant: Variant,
) -> Terms {
    var out = terms;
    let ld = light_direction(light, p, n, variant);
    let n_dot_l = dot(n, ld.l);
    if n_dot_l <= 0.0 {
        return out;
    }
    let scale = light_falloff(light, ld.l, ld.d, variant);
    out.diffuse += scale * diffuse(n_dot_l) * kd * light.color;
    if variant.specular {
        var spec: f32;
        if phong_specular {
            spec = specular_phong(n, ld.l, v, s);
        } else {
            spec = specular_blinn_phong(n, ld.l, v, s);
        }
        out.specular += scale * spec * ks * light.color;
    }
    return out;
}

fn terms_sum(t: Terms) -> vec3<f32> {
    return t.emissive + t.ambient + t.diffuse + t.specular;
}

// A normal made unit; `w` is 0 when it is shorter than ZERO_LENGTH.
fn unit_normal(n: vec3<f32>) -> vec4<f32> {
    let len = length(n);
    if len < ZERO_LENGTH {
        return vec4<f32>(0.0, 0.0, 0.0, 0.0);
    }
    return vec4<f32>(n / len, 1.0);
}

// Twins of `encoding_code` (src/render/gpu_types.rs).
const ENCODING_CLASSIC: u32 = 0u;
const ENCODING_SRGB: u32 = 1u;

// SPEC.md section 5: clamped, then encoded as the scene says.
fn encode_output(c: vec3<f32>, encoding: u32) -> vec4<f32> {
    let clamped = saturate(c);
    if encoding == ENCODING_SRGB {
        return vec4<f32>(encode_srgb(clamped), 1.0);
    }
    return vec4<f32>(clamped, 1.0);
}

fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
    let low = 12.92 * c;
    // The low branch covers c <= 0.0031308, so pow never sees 0.
    let high = 1.055 * pow(max(c, vec3<f32>(0.0031308)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, c <= vec3<f32>(0.0031308));
}
