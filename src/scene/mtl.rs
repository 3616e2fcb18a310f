//! Wavefront MTL: `newmtl` materials to and from [`Material`], so that a
//! material moves between shadelab and other tools.
//!
//! Reading goes through the OBJ loader's checks and parser
//! ([`crate::mesh::parse_mtl`]), and [`material_from_obj`] is the one
//! conversion for both a standalone MTL file and an OBJ's `mtllib`.
//!
//! - `Ka`, `Kd`, `Ks`, `Ke` and `Ns` map to ambient, diffuse, specular,
//!   emissive and shininess; what a file leaves out takes
//!   [`Material::default`]'s value (emissive 0).
//! - `illum 0` ("color on, ambient off") shows `Kd` whatever the lights: it
//!   becomes emissive (`Kd + Ke`), with ambient, diffuse and specular 0.
//! - `illum 1` ("color on, ambient on") has no highlight: specular is 0.
//! - `illum 2` and above, or none, keep `Ks`: the reflection and refraction
//!   models beyond 2 are outside local lighting, so they read as 2.
//! - Export writes `illum 2` and every coefficient, as `f32`'s shortest
//!   decimal, which reads back as the same `f32`: export then import gives
//!   the same material. `use_vertex_colors` has no MTL statement: export
//!   leaves it out and import sets it to false.

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use super::preset::{self, Position, PresetError, PresetErrorKind};
use super::{Material, ValidationError};
use crate::mesh::{MAX_MTL_BYTES, ObjMaterial};

/// One `newmtl` entry of a file.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedMaterial {
    pub name: String,
    pub material: Material,
}

/// The shadelab material that an MTL entry describes (see the module docs).
pub fn material_from_obj(m: &ObjMaterial) -> Material {
    let defaults = Material::default();
    let material = Material {
        ambient: m.ambient.unwrap_or(defaults.ambient),
        diffuse: m.diffuse.unwrap_or(defaults.diffuse),
        specular: m.specular.unwrap_or(defaults.specular),
        emissive: m.emissive.unwrap_or(defaults.emissive),
        shininess: m.shininess.unwrap_or(defaults.shininess),
        use_vertex_colors: false,
    };
    match m.illumination {
        Some(0) => Material {
            emissive: material.diffuse + material.emissive,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            ..material
        },
        Some(1) => Material {
            specular: Vec3::ZERO,
            ..material
        },
        _ => material,
    }
}

/// Reads every material of an MTL file's text; `origin` names it in errors,
/// which give the line at fault.
pub fn parse_mtl(text: &str, origin: &Path) -> Result<Vec<NamedMaterial>, PresetError> {
    let entries = crate::mesh::parse_mtl(origin, text).map_err(|e| {
        PresetError::new(
            origin,
            e.line().map(Position::line),
            PresetErrorKind::Mtl(e.kind().to_string()),
        )
    })?;
    if entries.is_empty() {
        return Err(PresetError::new(
            origin,
            Some(Position::line(1)),
            PresetErrorKind::NoMaterials,
        ));
    }
    let statements = statement_lines(text);
    entries
        .into_iter()
        .enumerate()
        .map(|(index, entry)| {
            let material = material_from_obj(&entry);
            if let Err(e) = material.validate("material") {
                let keyword = keyword_of(&e.field, entry.illumination);
                let block = statements.get(index);
                let line = block
                    .and_then(|b| b.lines.get(keyword))
                    .or(block.map(|b| &b.newmtl))
                    .copied()
                    .unwrap_or(1);
                let error = ValidationError {
                    field: format!("`{keyword}` of `{}`", entry.name),
                    ..e
                };
                return Err(PresetError::new(
                    origin,
                    Some(Position::line(line)),
                    PresetErrorKind::Invalid(error),
                ));
            }
            Ok(NamedMaterial {
                name: entry.name,
                material,
            })
        })
        .collect()
}

/// Reads an MTL file: a regular file, within the budget of one model's
/// material libraries ([`MAX_MTL_BYTES`], and their material count).
pub fn load_mtl(path: &Path) -> Result<Vec<NamedMaterial>, PresetError> {
    parse_mtl(&preset::read_text(path, MAX_MTL_BYTES)?, path)
}

/// `material` as an MTL file with one entry, `newmtl name`. Control
/// characters in the name (which would end the statement) become spaces.
pub fn to_mtl(name: &str, material: &Material) -> String {
    let name: String = name
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let name = match name.trim() {
        "" => "material",
        name => name,
    };
    let rgb = |c: Vec3| format!("{} {} {}", c.x, c.y, c.z);
    format!(
        "# shadelab material\nnewmtl {name}\nKa {}\nKd {}\nKs {}\nKe {}\nNs {}\nillum 2\n",
        rgb(material.ambient),
        rgb(material.diffuse),
        rgb(material.specular),
        rgb(material.emissive),
        material.shininess,
    )
}

/// Validates `material` and saves it as MTL, atomically and keeping the
/// previous file as `PATH.bak`, as presets are saved.
pub fn save_mtl(path: &Path, name: &str, material: &Material) -> Result<(), PresetError> {
    material
        .validate("material")
        .map_err(|e| PresetError::new(path, None, PresetErrorKind::Invalid(e)))?;
    preset::write_atomically(path, to_mtl(name, material).as_bytes())
}

/// The MTL statement a material field comes from.
fn keyword_of(field: &str, illumination: Option<u8>) -> &'static str {
    match field.rsplit('.').next() {
        Some("ambient") => "Ka",
        Some("specular") => "Ks",
        Some("emissive") if illumination != Some(0) => "Ke",
        Some("shininess") => "Ns",
        // `illum 0` moves Kd into the emissive color.
        _ => "Kd",
    }
}

/// The lines of one `newmtl` entry's statements.
struct Statements<'a> {
    newmtl: usize,
    /// The last line of each keyword, the one tobj keeps.
    lines: HashMap<&'a str, usize>,
}

/// Each `newmtl` entry's statement lines, in file order, split as tobj
/// splits them (statements before the first `newmtl` belong to none).
fn statement_lines(text: &str) -> Vec<Statements<'_>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut entries: Vec<Statements<'_>> = Vec::new();
    for (index, line) in text.lines().enumerate() {
        match (line.split_whitespace().next(), entries.last_mut()) {
            (Some("newmtl"), _) => entries.push(Statements {
                newmtl: index + 1,
                lines: HashMap::new(),
            }),
            (Some(keyword), Some(entry)) => {
                entry.lines.insert(keyword, index + 1);
            }
            _ => {}
        }
    }
    entries
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<NamedMaterial>, PresetError> {
        parse_mtl(text, Path::new("m.mtl"))
    }

    #[test]
    fn illum_selects_the_terms() {
        let text = "newmtl a\nKa 0.1 0.1 0.1\nKd 0.5 0.25 0\nKs 1 1 1\nNs 10\nillum 0\n\
                    newmtl b\nKa 0.1 0.1 0.1\nKd 0.5 0.25 0\nKs 1 1 1\nNs 10\nillum 1\n\
                    newmtl c\nKd 0.5 0.25 0\nillum 7\n";
        let materials = parse(text).expect("valid");
        let names: Vec<_> = materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["a", "b", "c"]);
        assert_eq!(
            materials[0].material,
            Material {
                ambient: Vec3::ZERO,
                diffuse: Vec3::ZERO,
                specular: Vec3::ZERO,
                emissive: Vec3::new(0.5, 0.25, 0.0),
                shininess: 10.0,
                use_vertex_colors: false,
            }
        );
        assert_eq!(materials[1].material.specular, Vec3::ZERO);
        assert_eq!(materials[1].material.ambient, Vec3::splat(0.1));
        // Missing values take the defaults; illum 7 reads as 2.
        let defaults = Material::default();
        assert_eq!(
            materials[2].material,
            Material {
                diffuse: Vec3::new(0.5, 0.25, 0.0),
                ..defaults
            }
        );
    }

    #[test]
    fn errors_name_the_line() {
        let error = parse("# x\nnewmtl a\nKd 1 0\n").expect_err("short Kd");
        assert_eq!(error.to_string(), "m.mtl:3: `Kd` needs 3 finite numbers");

        let text = "newmtl good\nKd 1 1 1\n\nnewmtl bad\nKs 1 1 1\nKd -1 0 0\nNs 5\n";
        let error = parse(text).expect_err("negative Kd");
        assert_eq!(error.line(), Some(6));
        assert!(
            error.to_string().starts_with("m.mtl:6: `Kd` of `bad` = "),
            "{error}"
        );
        assert!(error.to_string().contains("from 0 to"), "{error}");

        let error = parse("newmtl a\nillum 0\nKd 2e6 0 0\n").expect_err("emissive from Kd");
        assert_eq!(error.line(), Some(3), "{error}");
        let error = parse("newmtl a\nNs -3\n").expect_err("negative Ns");
        assert_eq!(error.line(), Some(2), "{error}");

        let error = parse("# only a comment\n").expect_err("no material");
        assert_eq!(
            error.to_string(),
            "m.mtl:1: no `newmtl` material in the file"
        );
    }

    #[test]
    fn names_are_kept_on_one_line() {
        let text = to_mtl("  two\nlines ", &Material::default());
        assert!(text.contains("\nnewmtl two lines\n"), "{text}");
        assert!(to_mtl("\n", &Material::default()).contains("\nnewmtl material\n"));
        let back = parse(&to_mtl("my red", &Material::default())).expect("valid");
        assert_eq!(back[0].name, "my red");
    }
}
