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
            ("kl", offset_of!(GpuLight, kl)),
            ("kq", offset_of!(GpuLight, kq)),
            ("cos_inner", offset_of!(GpuLight, cos_inner)),
            ("cos_outer", offset_of!(GpuLight, cos_outer)),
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
            ("_pad0", offset_of!(GpuFrame, _pad0)),
            ("ambient", offset_of!(GpuFrame, ambient)),
            ("_pad1", offset_of!(GpuFrame, _pad1)),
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
            ("light_count", offset_of!(GpuObject, light_count)),
            ("_pad0", offset_of!(GpuObject, _pad0)),
            ("_pad1", offset_of!(GpuObject, _pad1)),
            ("_pad2", offset_of!(GpuObject, _pad2)),
            ("light_indices", offset_of!(GpuObject, light_indices)),
        ],
    );
}

/// What a value depends on, for the branch rule below; the join is `max`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Source {
    /// Literals, constants and pipeline constants only.
    Constant,
    /// Uniforms read at constant offsets too: what lavapipe inlines.
    Uniform,
    /// Anything else: inputs, storage, uniforms read at computed offsets.
    Varying,
}

/// The branches and loop bounds of `module`'s entry points that depend on
/// uniforms alone, as "function: what". Mesa 22.3's lavapipe inlines such
/// uniforms into a shader compiled anew at every draw and never freed
/// (`Renderer::from_device`). Functions are followed through their calls
/// (a function is reported once per call); a local variable takes every
/// value stored to it.
fn uniform_branches(module: &naga::Module) -> Vec<String> {
    let mut found = Vec::new();
    for entry in &module.entry_points {
        let inputs = vec![Source::Varying; entry.function.arguments.len()];
        let mut walk = Walk {
            module,
            found: &mut found,
        };
        walk.function(&entry.function, &entry.name, &inputs);
    }
    found.sort();
    found
}

struct Walk<'a> {
    module: &'a naga::Module,
    found: &'a mut Vec<String>,
}

/// One pass over a function's body with its locals' sources so far.
struct Pass<'f> {
    module: &'f naga::Module,
    function: &'f naga::Function,
    arguments: &'f [Source],
    locals: Vec<Source>,
    calls: std::collections::HashMap<naga::Handle<naga::Expression>, Source>,
    conditions: Vec<(&'static str, Source)>,
    returned: Source,
}

impl Walk<'_> {
    /// The source of what `function` returns given its arguments' sources.
    fn function(&mut self, function: &naga::Function, name: &str, arguments: &[Source]) -> Source {
        let mut locals = vec![Source::Constant; function.local_variables.len()];
        loop {
            // Only the last pass, with the locals settled, reports.
            let reported = self.found.len();
            let mut pass = Pass {
                module: self.module,
                function,
                arguments,
                locals: locals.clone(),
                calls: Default::default(),
                conditions: Vec::new(),
                returned: Source::Constant,
            };
            for (handle, local) in function.local_variables.iter() {
                if let Some(init) = local.init {
                    let source = pass.expression(init);
                    pass.join_local(handle, source);
                }
            }
            self.block(&mut pass, &function.body);
            if pass.locals == locals {
                for (what, source) in pass.conditions {
                    if source == Source::Uniform {
                        self.found.push(format!("{name}: {what}"));
                    }
                }
                return pass.returned;
            }
            self.found.truncate(reported);
            locals = pass.locals;
        }
    }

    fn block(&mut self, pass: &mut Pass<'_>, block: &naga::Block) {
        use naga::Statement as S;
        for statement in block.iter() {
            match statement {
                S::Block(inner) => self.block(pass, inner),
                S::If {
                    condition,
                    accept,
                    reject,
                } => {
                    let source = pass.expression(*condition);
                    pass.conditions.push(("an if", source));
                    self.block(pass, accept);
                    self.block(pass, reject);
                }
                S::Switch { selector, cases } => {
                    let source = pass.expression(*selector);
                    pass.conditions.push(("a switch", source));
                    for case in cases {
                        self.block(pass, &case.body);
                    }
                }
                S::Loop {
                    body,
                    continuing,
                    break_if,
                } => {
                    self.block(pass, body);
                    self.block(pass, continuing);
                    if let Some(condition) = break_if {
                        let source = pass.expression(*condition);
                        pass.conditions.push(("a loop's break", source));
                    }
                }
                S::Return { value: Some(value) } => {
                    let source = pass.expression(*value);
                    pass.returned = pass.returned.max(source);
                }
                S::Store { pointer, value } => {
                    let source = pass.expression(*value).max(pass.place(*pointer));
                    if let Some(local) = pass.local_root(*pointer) {
                        pass.join_local(local, source);
                    }
                }
                S::Call {
                    function,
                    arguments,
                    result,
                } => {
                    let sources: Vec<Source> =
                        arguments.iter().map(|&a| pass.expression(a)).collect();
                    let callee = &self.module.functions[*function];
                    let name = callee.name.clone().unwrap_or_default();
                    let returned = self.function(callee, &name, &sources);
                    if let Some(result) = result {
                        pass.calls.insert(*result, returned);
                    }
                }
                _ => {}
            }
        }
    }
}

impl Pass<'_> {
    fn join_local(&mut self, local: naga::Handle<naga::LocalVariable>, source: Source) {
        let slot = &mut self.locals[local.index()];
        *slot = (*slot).max(source);
    }

    fn local_root(
        &self,
        pointer: naga::Handle<naga::Expression>,
    ) -> Option<naga::Handle<naga::LocalVariable>> {
        match self.function.expressions[pointer] {
            naga::Expression::LocalVariable(local) => Some(local),
            naga::Expression::Access { base, .. } | naga::Expression::AccessIndex { base, .. } => {
                self.local_root(base)
            }
            _ => None,
        }
    }

    /// The source of what a pointer points at; a uniform read at an
    /// offset computed at run time is not inlined.
    fn place(&self, pointer: naga::Handle<naga::Expression>) -> Source {
        use naga::Expression as E;
        match &self.function.expressions[pointer] {
            E::GlobalVariable(_) => Source::Varying,
            E::LocalVariable(local) => self.locals[local.index()],
            E::FunctionArgument(i) => self.arguments[*i as usize],
            E::AccessIndex { base, .. } => self.place(*base),
            E::Access { base, index } => indexed(self.place(*base), self.expression(*index)),
            _ => Source::Varying,
        }
    }

    fn expression(&self, handle: naga::Handle<naga::Expression>) -> Source {
        use naga::Expression as E;
        let e = |h: &naga::Handle<naga::Expression>| self.expression(*h);
        match &self.function.expressions[handle] {
            E::Literal(_) | E::Constant(_) | E::Override(_) | E::ZeroValue(_) => Source::Constant,
            E::Compose { components, .. } => {
                components.iter().map(e).fold(Source::Constant, Ord::max)
            }
            E::Splat { value, .. } => e(value),
            E::Swizzle { vector, .. } => e(vector),
            E::Unary { expr, .. } | E::As { expr, .. } => e(expr),
            E::Binary { left, right, .. } => e(left).max(e(right)),
            E::Select {
                condition,
                accept,
                reject,
            } => e(condition).max(e(accept)).max(e(reject)),
            E::Relational { argument, .. } => e(argument),
            E::Math {
                arg,
                arg1,
                arg2,
                arg3,
                ..
            } => [Some(arg), arg1.as_ref(), arg2.as_ref(), arg3.as_ref()]
                .into_iter()
                .flatten()
                .map(e)
                .fold(Source::Constant, Ord::max),
            E::FunctionArgument(i) => self.arguments[*i as usize],
            E::Load { pointer } => self.load(*pointer),
            E::AccessIndex { base, .. } if !self.is_pointer(*base) => e(base),
            E::Access { base, index } if !self.is_pointer(*base) => indexed(e(base), e(index)),
            E::CallResult(_) => self.calls.get(&handle).copied().unwrap_or(Source::Varying),
            _ => Source::Varying,
        }
    }

    /// A load: from a uniform global through constant indices, `Uniform`.
    fn load(&self, pointer: naga::Handle<naga::Expression>) -> Source {
        use naga::Expression as E;
        match &self.function.expressions[pointer] {
            E::GlobalVariable(_) if self.uniform_root(pointer) => Source::Uniform,
            E::AccessIndex { base, .. } if self.uniform_root(pointer) => self.load(*base),
            E::Access { base, index } if self.uniform_root(pointer) => {
                indexed(self.load(*base), self.expression(*index))
            }
            _ => self.place(pointer),
        }
    }

    fn uniform_root(&self, pointer: naga::Handle<naga::Expression>) -> bool {
        use naga::Expression as E;
        match &self.function.expressions[pointer] {
            E::GlobalVariable(global) => {
                self.module.global_variables[*global].space == naga::AddressSpace::Uniform
            }
            E::Access { base, .. } | E::AccessIndex { base, .. } => self.uniform_root(*base),
            _ => false,
        }
    }

    fn is_pointer(&self, handle: naga::Handle<naga::Expression>) -> bool {
        use naga::Expression as E;
        match &self.function.expressions[handle] {
            E::GlobalVariable(_) | E::LocalVariable(_) => true,
            E::Access { base, .. } | E::AccessIndex { base, .. } => self.is_pointer(*base),
            _ => false,
        }
    }
}

/// A value indexed by another: a uniform at an offset known only at run
/// time is not one lavapipe can inline.
fn indexed(base: Source, index: Source) -> Source {
    if base == Source::Uniform && index != Source::Constant {
        Source::Varying
    } else {
        base.max(index)
    }
}

#[test]
fn no_branch_or_loop_bound_depends_on_uniforms_alone() {
    for name in ["mesh.wgsl", "radiance.wgsl"] {
        let module = parse(name).expect("validates");
        let found = uniform_branches(&module);
        assert!(
            found.is_empty(),
            "{name} branches on uniforms alone, which lavapipe recompiles at every draw: {found:?}"
        );
    }
    // The check finds what it looks for: the loop bound and the guard on
    // shininess this layout replaced, in a shader of that shape.
    let old = naga::front::wgsl::parse_str(
        "struct Object { count: u32, shininess: f32, index: vec4<u32> }
         @group(0) @binding(0) var<uniform> object: Object;
         fn power(x: f32, s: f32) -> f32 {
             if s == 0.0 { return 1.0; }
             return pow(x, s);
         }
         @fragment fn main(@location(0) x: f32) -> @location(0) vec4<f32> {
             var sum = 0.0;
             for (var i = 0u; i < object.count; i++) {
                 sum += power(x, object.shininess);
             }
             // A computed offset: lavapipe cannot inline this one.
             if object.index[u32(x)] == 0u { sum = 0.0; }
             return vec4<f32>(sum);
         }",
    )
    .expect("parses");
    assert_eq!(
        uniform_branches(&old),
        ["main: an if", "power: an if"],
        "the loop bound (an if that breaks) and the guard on shininess"
    );
}
