// Radiosity's solution drawn view-independently (SPEC.md 8.2): each corner
// carries the radiance B leaving its patch; nothing is lit here, so orbiting
// the camera recomputes nothing.
// uses: lighting.wgsl

// `ENCODING_*` (lighting.wgsl): a pipeline constant, since it decides a
// branch (see the note on the bindings in mesh.wgsl).
override ENCODING: u32 = 0u;

// Twin of `GpuRadianceView` (src/render/radiance.rs).
struct RadianceView {
    clip_from_world: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> view: RadianceView;

struct RadianceIn {
    @location(0) position: vec3<f32>,
    @location(1) radiance: vec3<f32>,
}

struct RadianceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) radiance: vec3<f32>,
}

@vertex
fn vs_radiance(in: RadianceIn) -> RadianceOut {
    var out: RadianceOut;
    out.clip = view.clip_from_world * vec4<f32>(in.position, 1.0);
    out.radiance = in.radiance;
    return out;
}

// A patch's back side sends nothing (8.1: area lights and patches leave
// from the front); it is drawn black, not culled, so that it hides what is
// behind it as it does in the CPU image.
@fragment
fn fs_radiance(in: RadianceOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    if !front {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    return encode_output(in.radiance, ENCODING);
}
