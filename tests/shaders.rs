//! Every WGSL file parses and validates with naga, and the WGSL structs have
//! the layout of their Rust twins.

use std::mem::offset_of;

use shadelab::render::gpu_types::{GpuFrame, GpuLight, GpuMaterial, GpuObject};
use shadelab::render::shaders::{SOURCES, compose};

fn parse(name: &str) -> Result<naga::Module, String> {
    let source = compose(name).ok_or_else(|| format!("{name}: a file it uses is missing"))?;
    let module = naga::front::wgsl::parse_str(&source)
        .map_err(|e| format!("{name}: {}", e.emit_to_string(&source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| format!("{name}: {}", e.emit_to_string(&source)))?;
    Ok(module)
}

#[test]
fn every_shader_parses_and_validates() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
    let mut failures = Vec::new();
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).expect("shaders/ exists") {
        let name = entry
            .expect("readable")
            .file_name()
            .to_string_lossy()
            .into_owned();
        if !name.ends_with(".wgsl") {
            continue;
        }
        if !SOURCES.iter().any(|(n, _)| *n == name) {
            failures.push(format!("{name}: not listed in render::shaders::SOURCES"));
            continue;
        }
        checked += 1;
        if let Err(e) = parse(&name) {
            failures.push(e);
        }
    }
    assert!(
        checked >= 2,
        "expected lighting.wgsl and mesh.wgsl, checked {checked}"
    );
    assert!(
        failures.is_empty(),
        "{} shader(s) failed:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

/// `(size, [(member, offset)])` of a WGSL struct, from naga's layouter.
fn wgsl_layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, ty)| ty.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL struct {name}"));
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    let members = members
        .iter()
        .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
        .collect();
    (layouter[handle].size, members)
}

#[test]
fn wgsl_structs_match_their_rust_twins() {
    let module = parse("mesh.wgsl").expect("mesh.wgsl validates");
    let expect = |name: &str, size: usize, offsets: &[(&str, usize)]| {
        let (wgsl_size, wgsl_members) = wgsl_layout(&module, name);
        assert_eq!(wgsl_size as usize, size, "size of {name}");
        let rust: Vec<(String, u32)> = offsets
            .iter()
            .map(|(n, o)| ((*n).to_owned(), *o as u32))
            .collect();
        assert_eq!(wgsl_members, rust, "members of {name}");
    };
    expect(
        "Light",
        size_of::<GpuLight>(),
        &[
            ("position", offset_of!(GpuLight, position)),
            ("kind", offset_of!(GpuLight, kind)),
            ("direction", offset_of!(GpuLight, direction)),
            ("falloff", offset_of!(GpuLight, falloff)),
            ("color", offset_of!(GpuLight, color)),
            ("kc", offset_of!(GpuLight, kc)),
            ("ambient", offset_of!(GpuLight, ambient)),
            ("kl", offset_of!(GpuLight, kl)),
            ("kq", offset_of!(GpuLight, kq)),
            ("cos_inner", offset_of!(GpuLight, cos_inner)),
            ("cos_outer", offset_of!(GpuLight, cos_outer)),
            ("_pad", offset_of!(GpuLight, _pad)),
        ],
    );
    expect(
        "Material",
        size_of::<GpuMaterial>(),
        &[
            ("ambient", offset_of!(GpuMaterial, ambient)),
            ("shininess", offset_of!(GpuMaterial, shininess)),
            ("diffuse", offset_of!(GpuMaterial, diffuse)),
            (
                "use_vertex_colors",
                offset_of!(GpuMaterial, use_vertex_colors),
            ),
            ("specular", offset_of!(GpuMaterial, specular)),
            ("_pad0", offset_of!(GpuMaterial, _pad0)),
            ("emissive", offset_of!(GpuMaterial, emissive)),
            ("_pad1", offset_of!(GpuMaterial, _pad1)),
        ],
    );
    expect(
        "Frame",
        size_of::<GpuFrame>(),
        &[
            ("clip_from_world", offset_of!(GpuFrame, clip_from_world)),
            ("eye", offset_of!(GpuFrame, eye)),
            ("light_count", offset_of!(GpuFrame, light_count)),
            ("specular_model", offset_of!(GpuFrame, specular_model)),
            ("encoding", offset_of!(GpuFrame, encoding)),
            ("terms", offset_of!(GpuFrame, terms)),
            ("_pad", offset_of!(GpuFrame, _pad)),
            ("lights", offset_of!(GpuFrame, lights)),
        ],
    );
    expect(
        "Object",
        size_of::<GpuObject>(),
        &[
            ("world_from_local", offset_of!(GpuObject, world_from_local)),
            (
                "normal_from_local",
                offset_of!(GpuObject, normal_from_local),
            ),
            ("material", offset_of!(GpuObject, material)),
            ("culled_ambient", offset_of!(GpuObject, culled_ambient)),
            ("light_count", offset_of!(GpuObject, light_count)),
            ("light_indices", offset_of!(GpuObject, light_indices)),
        ],
    );
}
