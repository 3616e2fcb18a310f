//! WGSL sources, composed: a shader names the files it needs on a line
//! `// uses: a.wgsl b.wgsl`, and those are prepended in order. WGSL has no
//! imports; this keeps `lighting.wgsl` one file that every shader shares.

/// Every shader file, by name, as shipped in the binary.
pub const SOURCES: &[(&str, &str)] = &[
    ("lighting.wgsl", include_str!("../../shaders/lighting.wgsl")),
    ("mesh.wgsl", include_str!("../../shaders/mesh.wgsl")),
    ("radiance.wgsl", include_str!("../../shaders/radiance.wgsl")),
];

/// The files a source says it uses.
fn uses(source: &str) -> impl Iterator<Item = &str> {
    source
        .lines()
        .filter_map(|line| line.trim().strip_prefix("// uses:"))
        .flat_map(str::split_whitespace)
}

/// The source of `name` with what it uses prepended, or `None` if a file is unknown.
pub fn compose(name: &str) -> Option<String> {
    let source = lookup(name)?;
    let mut out = String::new();
    for dependency in uses(source) {
        out.push_str(lookup(dependency)?);
        out.push('\n');
    }
    out.push_str(source);
    Some(out)
}

fn lookup(name: &str) -> Option<&'static str> {
    SOURCES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn mesh_is_composed_after_lighting() {
        let mesh = super::compose("mesh.wgsl").expect("known");
        let lighting = mesh.find("fn specular_power").expect("lighting included");
        assert!(lighting < mesh.find("fn vs_flat").expect("entry point"));
        assert_eq!(super::compose("missing.wgsl"), None);
    }
}
