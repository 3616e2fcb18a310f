//! Wavefront MTL: `newmtl` materials to and from [`Material`], so that a
//! material moves between shadelab and other tools.
//!
//! Reading goes through the OBJ loader's checks and parser
//! ([`super::obj::parse_mtl`]), and [`material_from_obj`] is the one
//! conversion for both a standalone MTL file and an OBJ's `mtllib`.
//!
//! - `Ka`, `Kd`, `Ks`, `Ke` and `Ns` map to ambient, diffuse, specular,
//!   emissive and shininess; what a file leaves out takes
//!   [`Material::default`]'s value (emissive 0).
//! - `illum 0` ("color on, ambient off") shows `Kd` whatever the lights: it
//!   becomes emissive (`Kd + Ke`), with ambient, diffuse and specular 0.
//! - `illum 1` ("color on, ambient on") has no highlight: specular is 0.
//! - `illum 3` and `5` ("reflection: ray trace on", 5 with Fresnel) weight
//!   the ray-traced reflection by `Ks` in the MTL spec's formula
//!   (`Ks (highlights + Ir)`): mirror `Km` = `Ks`. Fresnel is dropped, as
//!   SPEC.md 8.1 has none.
//! - `illum 4`, `6` and `7` (glass, refraction; 7 with Fresnel) transmit
//!   through the filter `Tf`: transmission `Kt` = `Tf` (white where the
//!   file has none), with mirror 0. The spec adds `Ks`-weighted reflection
//!   to these too, but for the usual glass (`Ks 1`, `Tf 1`) that would
//!   reflect and transmit twice the light that arrives; SPEC.md 8.1's glass
//!   reflects only by total internal reflection. The spec's `(1 − Ks)` on
//!   the refracted ray of 6 and 7 is dropped for the same reason, and so
//!   that export and import are each other's inverse.
//! - `Ni` becomes `ior` only for a material that transmits: exporters
//!   (Blender among them) write `Ni` for every material, and it means
//!   nothing without refraction.
//! - `illum 2`, `8` and above, or none, keep `Ks` and nothing more: 8 and 9
//!   reflect a reflection map only (no ray tracing), 10 is a shadow
//!   catcher.
//! - Export writes every coefficient, as `f32`'s shortest decimal (which
//!   reads back as the same `f32`), with `illum 2`; `illum 3` where the
//!   material mirrors; `illum 6` with `Tf` and `Ni` where it transmits.
//!   MTL holds one coefficient for highlight and mirror and no mirror on
//!   glass: a mirror other than `Ks`, or a mirror on a transmitting
//!   material, cannot be written, and the file says so in a comment
//!   ([`mtl_loses`]). Otherwise export then import gives the same material.
//!   `use_vertex_colors` has no MTL statement: export leaves it out and
//!   import sets it to false.

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use super::obj::{MAX_MTL_BYTES, ObjMaterial};
use crate::scene::Material;
use crate::scene::preset::{self, Position, PresetError, PresetErrorKind};
use crate::scene::validate::ValidationError;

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
        ..defaults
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
        Some(3 | 5) => Material {
            mirror: material.specular,
            ..material
        },
        Some(4 | 6 | 7) => {
            let transmission = m.transmission_filter.unwrap_or(Vec3::ONE);
            let ior = match m.optical_density {
                Some(ior) if transmission != Vec3::ZERO => ior,
                _ => material.ior,
            };
            Material {
                transmission,
                ior,
                ..material
            }
        }
        _ => material,
    }
}

/// What of `material` an MTL file cannot hold (see the module docs), in
/// words; `None` when export then import gives it back.
pub fn mtl_loses(material: &Material) -> Option<String> {
    let mirror = material.mirror;
    if mirror == Vec3::ZERO {
        return None;
    }
    let m = format!("{} {} {}", mirror.x, mirror.y, mirror.z);
    if material.transmission != Vec3::ZERO {
        Some(format!(
            "mirror Km {m} is not written: MTL's glass (illum 6) has no mirror of its own"
        ))
    } else if mirror != material.specular {
        let s = material.specular;
        Some(format!(
            "Ks is the mirror Km {m}, not the specular color {} {} {}: MTL's illum 3 \
             weights highlight and mirror by the one Ks",
            s.x, s.y, s.z
        ))
    } else {
        None
    }
}

/// Reads every material of an MTL file's text; `origin` names it in errors,
/// which give the line at fault.
pub fn parse_mtl(text: &str, origin: &Path) -> Result<Vec<NamedMaterial>, PresetError> {
    let entries = super::obj::parse_mtl(origin, text).map_err(|e| {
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
    let lost = mtl_loses(material).map_or_else(String::new, |lost| format!("# {lost}\n"));
    let glass = material.transmission != Vec3::ZERO;
    let (specular, illum) = if glass {
        (material.specular, 6)
    } else if material.mirror != Vec3::ZERO {
        (material.mirror, 3)
    } else {
        (material.specular, 2)
    };
    let mut text = format!(
        "# shadelab material\n{lost}newmtl {name}\nKa {}\nKd {}\nKs {}\nKe {}\nNs {}\n",
        rgb(material.ambient),
        rgb(material.diffuse),
        rgb(specular),
        rgb(material.emissive),
        material.shininess,
    );
    if glass {
        text += &format!("Tf {}\nNi {}\n", rgb(material.transmission), material.ior);
    }
    text + &format!("illum {illum}\n")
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
        Some("mirror") => "Ks",
        Some("transmission") => "Tf",
        Some("ior") => "Ni",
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
                    newmtl c\nKd 0.5 0.25 0\nillum 9\n";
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
                ..Material::default()
            }
        );
        assert_eq!(materials[1].material.specular, Vec3::ZERO);
        assert_eq!(materials[1].material.ambient, Vec3::splat(0.1));
        // Missing values take the defaults; illum 9 (no ray tracing) reads as 2.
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
    fn illum_3_to_7_give_mirror_and_glass() {
        let text = "newmtl steel\nKs 0.6 0.6 0.7\nNi 1.45\nillum 3\n\
                    newmtl fresnel\nKs 0.2 0.2 0.2\nillum 5\n\
                    newmtl glass\nKs 1 1 1\nTf 0.9 1 0.9\nNi 1.52\nillum 7\n\
                    newmtl bare\nillum 6\n\
                    newmtl blocked\nTf 0 0 0\nNi 3\nillum 4\n\
                    newmtl plain\nTf 1 1 1\nNi 2\nillum 2\n";
        let materials = parse(text).expect("valid");
        let [steel, fresnel, glass, bare, blocked, plain] =
            [0, 1, 2, 3, 4, 5].map(|i| &materials[i].material);
        assert_eq!(steel.mirror, Vec3::new(0.6, 0.6, 0.7));
        assert_eq!(steel.specular, steel.mirror, "Ks stays the highlight too");
        assert_eq!(
            (steel.transmission, steel.ior),
            (Vec3::ZERO, 1.5),
            "Ni alone is ignored"
        );
        assert_eq!(fresnel.mirror, Vec3::splat(0.2));
        assert_eq!(glass.transmission, Vec3::new(0.9, 1.0, 0.9));
        assert_eq!((glass.mirror, glass.ior), (Vec3::ZERO, 1.52));
        assert_eq!(bare.transmission, Vec3::ONE, "no Tf: white");
        assert_eq!((blocked.transmission, blocked.ior), (Vec3::ZERO, 1.5));
        assert_eq!(
            *plain,
            Material::default(),
            "illum 2 neither mirrors nor transmits"
        );
        // Export writes them back, and import reads the same.
        for named in &materials {
            let text = to_mtl(&named.name, &named.material);
            assert!(!text.contains("\n# "), "nothing lost: {text}");
            let back = parse(&text).expect("valid");
            assert_eq!(back[0].material, named.material, "{text}");
        }
        let exported = to_mtl("glass", glass);
        assert!(
            exported.ends_with("Tf 0.9 1 0.9\nNi 1.52\nillum 6\n"),
            "{exported}"
        );
        assert!(to_mtl("steel", steel).ends_with("illum 3\n"));
        assert!(to_mtl("plain", plain).ends_with("Ns 32\nillum 2\n"));
    }

    #[test]
    fn what_mtl_cannot_hold_is_said_in_the_file() {
        let mirror = Material {
            specular: Vec3::splat(0.5),
            mirror: Vec3::splat(0.9),
            ..Material::default()
        };
        let text = to_mtl("m", &mirror);
        assert!(
            text.contains(
                "\n# Ks is the mirror Km 0.9 0.9 0.9, not the specular color 0.5 0.5 0.5: MTL's \
                 illum 3 weights highlight and mirror by the one Ks\nnewmtl m\n"
            ),
            "{text}"
        );
        let back = &parse(&text).expect("valid")[0].material;
        assert_eq!((back.mirror, back.specular), (mirror.mirror, mirror.mirror));
        let both = Material {
            transmission: Vec3::ONE,
            ..mirror
        };
        let text = to_mtl("m", &both);
        assert!(
            text.contains("# mirror Km 0.9 0.9 0.9 is not written"),
            "{text}"
        );
        assert_eq!(parse(&text).expect("valid")[0].material.mirror, Vec3::ZERO);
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
        let error = parse("newmtl a\nillum 6\nNi 0.01\nKd 1 1 1\n").expect_err("tiny Ni");
        assert_eq!(
            error.to_string(),
            "m.mtl:3: `Ni` of `a` = 0.01: must be a number from 0.1 to 10"
        );
        let error = parse("newmtl a\nTf 1 -1 1\nillum 4\n").expect_err("negative Tf");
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
