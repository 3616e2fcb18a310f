//! Wavefront OBJ loading through tobj, hardened for files from anywhere.
//!
//! tobj trusts its input: it opens any `mtllib` path (`/dev/zero` makes it
//! abort on a huge allocation), panics on a short material color line, accepts
//! NaN coordinates and reports errors without a line number. So before tobj
//! sees a file, [`scan`] checks every statement tobj acts on and reports the
//! first bad one with its line; material libraries are resolved, checked and
//! parsed here; and each tobj call runs inside `catch_unwind` as a last net.
//!
//! Policies:
//! - Errors name the file, and the line where one is to blame.
//! - Material library problems (a rejected path, a missing or malformed file,
//!   a library over the budget below) do not fail the OBJ: the mesh loads
//!   without those materials and the reason is kept in [`LoadedObj::warnings`].
//! - The libraries of one model share one budget, checked before tobj parses
//!   them: [`MAX_MTL_BYTES`] and [`MAX_LIBRARY_MATERIALS`] together. A file
//!   reached twice (by another name, or a link to it) is read and counted once.
//! - A model holds at most the triangles the scene's budget leaves for it
//!   ([`MAX_SCENE_TRIANGLES`]), counted from its faces before tobj
//!   builds anything.
//! - `mtllib` resolves only inside the OBJ's folder: no absolute paths, no
//!   `..`, no symbolic links that lead out, regular files only.
//! - Indices must refer to elements declared earlier in the file (negative
//!   ones count back from the latest), as the OBJ format defines them.
//! - Every vertex has a color (`v x y z r g b`) or none does.
//! - Points, lines and faces with fewer than 3 vertices are skipped and
//!   counted; polylines (`l` with 3+ vertices), which tobj would fill as
//!   polygons, are blanked out before parsing.
//! - The file's normals are used only when every face has them; otherwise
//!   smooth normals with the default crease angle are generated for the
//!   whole model (with a warning when the file had some).

use std::any::Any;
use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::fs;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Component, Path, PathBuf};

use glam::Vec3;

use super::indexed::{Mesh, MeshError, is_degenerate};
use crate::files::{self, ReadFailure};
use crate::scene::validate::MAX_SCENE_TRIANGLES;
use crate::scene::{DEFAULT_CREASE_DEG, Normals};

/// Largest OBJ file read. tobj needs up to about 15 times this in memory.
pub const MAX_OBJ_BYTES: u64 = 256 << 20;
/// Most bytes of material library read for one model, all its `mtllib`
/// files together (and for one MTL file imported alone).
pub const MAX_MTL_BYTES: u64 = 16 << 20;
/// Most `newmtl` materials in one model's libraries together: tobj spends
/// about 640 bytes on each before anything else is checked, and a model
/// stands in a scene as one object per material.
pub const MAX_LIBRARY_MATERIALS: usize = 4096;
/// Distinct `mtllib` files loaded per OBJ: a file naming millions of them
/// would otherwise cost millions of file reads.
pub const MAX_MATERIAL_LIBRARIES: usize = 64;

/// A model read from an OBJ file: all its objects merged into one mesh (local
/// space, as in the file).
#[derive(Debug)]
pub struct LoadedObj {
    /// The file it was read from.
    pub path: PathBuf,
    pub mesh: Mesh,
    /// Names of the objects and groups (`o`, `g`) that have faces, in order
    /// of first appearance, without repeats. Faces before any name belong to
    /// tobj's `unnamed_object`.
    pub object_names: Vec<String>,
    /// The materials of all the libraries that loaded.
    pub materials: Vec<ObjMaterial>,
    /// Problems that did not stop the load.
    pub warnings: Vec<ObjError>,
    /// `p` statements and faces with one vertex, which are not drawn.
    pub skipped_points: usize,
    /// `l` statements and faces with two vertices, which are not drawn.
    pub skipped_lines: usize,
    /// The faces of each material (`usemtl`) that loaded, in the order of
    /// `materials`; empty when no face has a loaded material. Each part
    /// shares the whole model's vertices and normals, so smooth normals do
    /// not break where one material meets the next.
    pub parts: Vec<ObjPart>,
    /// Whether `mesh` has the file's own normals (every face had them).
    pub has_normals: bool,
}

/// The faces of one material of an OBJ model.
#[derive(Debug)]
pub struct ObjPart {
    pub material: ObjMaterial,
    pub mesh: Mesh,
    /// Its triangles' indices in the whole model's `mesh.triangles`.
    pub triangles: Vec<u32>,
}

impl LoadedObj {
    /// The mesh of the whole model (`part` `None`) or of the faces of one
    /// material, with `normals`: as loaded where they are what `normals`
    /// asks for (the file's own unless `recompute`, else the default crease
    /// angle), otherwise generated anew over the whole model, so that they
    /// still agree where one part meets another.
    pub fn mesh_with(&self, part: Option<&str>, normals: Normals) -> Result<Mesh, ObjError> {
        let part = match part {
            None => None,
            Some(name) => Some(
                self.parts
                    .iter()
                    .find(|p| p.material.name == name)
                    .ok_or_else(|| ObjError::unknown_part(&self.path, name))?,
            ),
        };
        let as_loaded = if self.has_normals {
            !normals.recompute
        } else {
            normals.crease_deg == DEFAULT_CREASE_DEG
        };
        if as_loaded {
            return Ok(part.map_or(&self.mesh, |p| &p.mesh).clone());
        }
        let whole = self.mesh.with_crease_normals(normals.crease_deg);
        let Some(part) = part else {
            return Ok(whole);
        };
        let mut mesh = submesh(&whole, &part.triangles)
            .map_err(|e| ObjError::new(&self.path, None, ObjErrorKind::Mesh(e)))?;
        mesh.dropped_degenerate = part.mesh.dropped_degenerate;
        Ok(mesh)
    }
}

/// The lighting terms of one `newmtl` entry.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjMaterial {
    pub name: String,
    /// `Ka`
    pub ambient: Option<Vec3>,
    /// `Kd`
    pub diffuse: Option<Vec3>,
    /// `Ks`
    pub specular: Option<Vec3>,
    /// `Ke`
    pub emissive: Option<Vec3>,
    /// `Ns`
    pub shininess: Option<f32>,
    /// `Tf`, the transmission filter
    pub transmission_filter: Option<Vec3>,
    /// `Ni`, the optical density (index of refraction)
    pub optical_density: Option<f32>,
    /// `illum`
    pub illumination: Option<u8>,
}

impl From<tobj::Material> for ObjMaterial {
    fn from(m: tobj::Material) -> Self {
        // tobj keeps `Tf` as text; `check_material_library` has made sure
        // that it starts with 3 finite numbers.
        let transmission_filter = m
            .unknown_param
            .get("Tf")
            .and_then(|text| parse_numbers::<3>(&mut text.split_whitespace()))
            .map(Vec3::from);
        Self {
            name: m.name,
            ambient: m.ambient.map(Vec3::from),
            diffuse: m.diffuse.map(Vec3::from),
            specular: m.specular.map(Vec3::from),
            emissive: m.emissive.map(Vec3::from),
            shininess: m.shininess,
            transmission_filter,
            optical_density: m.optical_density,
            illumination: m.illumination_model,
        }
    }
}

/// Why an OBJ (or one of its material libraries) could not be read.
///
/// Displays as `path:line: what` or, when no line is to blame, `path: what`.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", location(.path, *.line))]
pub struct ObjError {
    path: PathBuf,
    line: Option<usize>,
    kind: ObjErrorKind,
}

impl ObjError {
    fn new(path: &Path, line: Option<usize>, kind: ObjErrorKind) -> Self {
        Self {
            path: path.to_path_buf(),
            line,
            kind,
        }
    }

    /// A part asked for by material name that the model does not have.
    pub fn unknown_part(path: &Path, name: &str) -> Self {
        Self::new(path, None, ObjErrorKind::UnknownPart(name.to_owned()))
    }

    /// A model (or part) with more triangles than the `left` that the
    /// scene's budget leaves for it.
    pub fn too_many_triangles(path: &Path, left: u64) -> Self {
        Self::new(path, None, ObjErrorKind::TooManyTriangles { left })
    }

    /// The file at fault: the OBJ, or a material library it names.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The 1-based line at fault, where one is.
    pub fn line(&self) -> Option<usize> {
        self.line
    }

    pub fn kind(&self) -> &ObjErrorKind {
        &self.kind
    }
}

fn location(path: &Path, line: Option<usize>) -> String {
    match line {
        Some(line) => format!("{}:{line}", path.display()),
        None => path.display().to_string(),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ObjErrorKind {
    #[error(transparent)]
    Read(#[from] ReadFailure),
    #[error("no faces use the material {0:?}")]
    UnknownPart(String),
    #[error("the file is empty")]
    Empty,
    #[error("the file has no faces")]
    NoFaces,
    #[error("`{keyword}` needs {expected}")]
    Malformed {
        keyword: String,
        expected: &'static str,
    },
    #[error("vertex w is zero")]
    ZeroW,
    #[error("vertex position is not a finite number")]
    NonFinitePosition,
    #[error("vertex color is not 3 finite, non-negative numbers")]
    BadColor,
    #[error("some vertices have a color and others do not")]
    MixedColors,
    #[error("normal is not a finite number")]
    NonFiniteNormal,
    #[error("`{0}` is not a valid vertex reference")]
    BadReference(String),
    #[error("{what} index 0 is invalid (indices start at 1)")]
    ZeroIndex { what: &'static str },
    #[error("{what} index {index} is out of range: {declared} declared so far")]
    IndexOutOfRange {
        what: &'static str,
        index: isize,
        declared: usize,
    },
    #[error("material library `{name}` ignored: {reason}")]
    LibraryRejected { name: String, reason: &'static str },
    #[error(
        "more than {} material libraries: this one and later ones are ignored",
        MAX_MATERIAL_LIBRARIES
    )]
    TooManyLibraries,
    #[error(
        "material library `{name}` ignored: the libraries of one model may hold {} MiB \
         together, and {left} bytes of that budget were left for this one",
        MAX_MTL_BYTES >> 20
    )]
    LibraryOverBudget { name: String, left: u64 },
    #[error(
        "library ignored: this `newmtl` is one more than the {MAX_LIBRARY_MATERIALS} materials \
         that the libraries of one model (or one MTL file) may hold together"
    )]
    TooManyMaterials,
    #[error(
        "more triangles than the {left} left for this model by the scene's budget of \
         {MAX_SCENE_TRIANGLES} (procedural shapes and OBJ models together)"
    )]
    TooManyTriangles { left: u64 },
    #[error("some faces have no normals, so smooth normals were generated for the whole model")]
    PartialNormals,
    #[error("every triangle is degenerate (zero area): {dropped} dropped")]
    AllDegenerate { dropped: usize },
    #[error("more vertices than 32-bit indices can address")]
    TooManyVertices,
    #[error("parse error: {0}")]
    Parser(tobj::LoadError),
    #[error("the parser crashed: {0}")]
    ParserPanicked(String),
    #[error("{0}")]
    Mesh(MeshError),
}

/// Reads an OBJ file and everything it names, within the whole scene's
/// triangle budget. See the module docs for what is checked and what is
/// only warned about.
pub fn load_obj(path: &Path) -> Result<LoadedObj, ObjError> {
    load_obj_within(path, MAX_SCENE_TRIANGLES)
}

/// [`load_obj`] for a model that may hold at most `max_triangles`.
pub(super) fn load_obj_within(path: &Path, max_triangles: u64) -> Result<LoadedObj, ObjError> {
    let error = |line, kind| ObjError::new(path, line, kind);
    let text = read_text(path, MAX_OBJ_BYTES)?;
    let text = strip_bom(&text);
    if text.trim().is_empty() {
        return Err(error(None, ObjErrorKind::Empty));
    }
    let scan = scan(text, max_triangles).map_err(|(line, kind)| error(Some(line), kind))?;
    if scan.faces == 0 {
        return Err(error(None, ObjErrorKind::NoFaces));
    }

    let mut warnings = Vec::new();
    let mut libraries = HashMap::new();
    let mut budget = LibraryBudget::default();
    for (line, name) in &scan.libraries {
        match load_material_library(path, *line, name, &mut budget) {
            Ok(library) => {
                libraries.insert(PathBuf::from(name), library);
            }
            Err(warning) => warnings.push(warning),
        }
    }
    if let Some(line) = scan.too_many_libraries {
        warnings.push(error(Some(line), ObjErrorKind::TooManyLibraries));
    }

    let text = blank_lines(text, &scan.polylines);
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let libraries = RefCell::new(libraries);
    let (models, materials) = contain(|| {
        tobj::load_obj_buf(&mut text.as_bytes(), &options, |name| {
            // Each library was loaded above: hand it over once, and nothing
            // for a repeat or a rejected one (already warned about).
            Ok(libraries.borrow_mut().remove(name).unwrap_or_default())
        })
    })
    .map_err(|kind| error(None, kind))?;

    let merged = merge(models).map_err(|kind| error(None, kind))?;
    if merged.partial_normals {
        warnings.push(error(None, ObjErrorKind::PartialNormals));
    }
    // The triangles that Mesh::new keeps (not degenerate), so that each
    // part can name its own among the whole mesh's; one with an index out
    // of range counts as kept, for Mesh::new to reject.
    let count = merged.positions.len();
    let kept: Vec<bool> = merged
        .triangles
        .iter()
        .map(|&t| t.iter().any(|&i| i as usize >= count) || !is_degenerate(&merged.positions, t))
        .collect();
    let has_normals = merged.normals.is_some();
    let mesh = Mesh::new(
        merged.positions,
        merged.normals,
        merged.colors,
        merged.triangles,
    )
    .map_err(|e| {
        error(
            None,
            match e {
                MeshError::Empty { dropped } => ObjErrorKind::AllDegenerate { dropped },
                e => ObjErrorKind::Mesh(e),
            },
        )
    })?;
    // The loader never fails, so tobj's material result is always `Ok`.
    let materials: Vec<ObjMaterial> = materials
        .unwrap_or_default()
        .into_iter()
        .map(ObjMaterial::from)
        .collect();
    let parts = material_parts(&mesh, &kept, &merged.triangle_materials, &materials);
    Ok(LoadedObj {
        path: path.to_owned(),
        mesh,
        object_names: merged.object_names,
        materials,
        parts,
        warnings,
        skipped_points: scan.skipped_points,
        skipped_lines: scan.skipped_lines,
        has_normals,
    })
}

/// One mesh per material that has faces, in the order of `materials`, and
/// one named "" for the faces without a material, last; none at all when
/// no face has a material. `kept` says which of the file's triangles are
/// in `whole` (the others were degenerate, and are counted in their part's
/// `dropped_degenerate`). Linear in the faces: they are grouped in one
/// pass, and each part holds only the vertices its faces use.
fn material_parts(
    whole: &Mesh,
    kept: &[bool],
    triangle_materials: &[Option<usize>],
    materials: &[ObjMaterial],
) -> Vec<ObjPart> {
    // Keyed by material index, the faces without one (or with one that did
    // not load) under `materials.len()`, after the others: the indices of
    // their triangles in `whole`, and how many were dropped.
    let mut groups: BTreeMap<usize, (Vec<u32>, usize)> = BTreeMap::new();
    let mut next = 0;
    for (&kept, material) in kept.iter().zip(triangle_materials) {
        let id = material.filter(|&id| id < materials.len());
        let group = groups.entry(id.unwrap_or(materials.len())).or_default();
        if kept {
            group.0.push(next);
            next += 1;
        } else {
            group.1 += 1;
        }
    }
    if groups.keys().all(|&id| id == materials.len()) {
        return Vec::new();
    }
    groups
        .into_iter()
        .filter_map(|(id, (triangles, dropped))| {
            // A material left with no face has no part.
            let mut mesh = submesh(whole, &triangles).ok()?;
            mesh.dropped_degenerate = dropped;
            let material = materials.get(id).cloned().unwrap_or_default();
            Some(ObjPart {
                material,
                mesh,
                triangles,
            })
        })
        .collect()
}

/// The mesh of some of `whole`'s triangles (by index), with just the
/// vertices they use (positions, normals and colors copied from `whole`,
/// so that normals match where one part meets another).
fn submesh(whole: &Mesh, triangles: &[u32]) -> Result<Mesh, MeshError> {
    let mut new_index = HashMap::new();
    let mut used = Vec::new();
    let faces = triangles
        .iter()
        .map(|&t| {
            whole.triangles[t as usize].map(|i| {
                *new_index.entry(i).or_insert_with(|| {
                    used.push(i as usize);
                    // At most as many as `whole` has, which fit in u32.
                    (used.len() - 1) as u32
                })
            })
        })
        .collect();
    let pick = |values: &[Vec3]| used.iter().map(|&i| values[i]).collect::<Vec<_>>();
    Mesh::new(
        pick(&whole.positions),
        Some(pick(&whole.normals)),
        whole.colors.as_deref().map(pick),
        faces,
    )
}

/// Reads a whole regular file of at most `limit` bytes as UTF-8.
fn read_text(path: &Path, limit: u64) -> Result<String, ObjError> {
    files::read_text(path, limit)
        .map_err(|failure| ObjError::new(path, failure.line(), failure.into()))
}

/// Editors on Windows may start a file with a byte order mark, which tobj
/// would read as part of the first keyword (and so drop the first vertex).
fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// What [`scan`] learned about a file that passed it.
#[derive(Debug, Default, PartialEq)]
struct Scan {
    /// Faces with 3 or more vertices.
    faces: usize,
    skipped_points: usize,
    skipped_lines: usize,
    /// 0-based indices of the lines holding polylines.
    polylines: Vec<usize>,
    /// Distinct `mtllib` names with their lines, at most
    /// [`MAX_MATERIAL_LIBRARIES`].
    libraries: Vec<(usize, String)>,
    /// The line of the first distinct `mtllib` beyond the limit.
    too_many_libraries: Option<usize>,
}

/// The names of what face references point to, by slot in `v/vt/vn`.
const ELEMENTS: [&str; 3] = ["vertex", "texture coordinate", "normal"];

/// Checks every statement that tobj acts on, in tobj's own terms (keywords
/// split on whitespace, numbers parsed as `f32`, indices as `isize`), and
/// that the faces, fanned into triangles, are at most `max_triangles`;
/// returns the 1-based line of the first bad one.
fn scan(text: &str, max_triangles: u64) -> Result<Scan, (usize, ObjErrorKind)> {
    let mut scan = Scan::default();
    let mut triangles = 0u64;
    let mut declared = [0; 3];
    let mut colored = None;
    let mut seen_libraries = HashSet::new();
    for (index, line) in text.lines().enumerate() {
        let at = |kind| (index + 1, kind);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let has_color = check_vertex(words).map_err(at)?;
                if *colored.get_or_insert(has_color) != has_color {
                    return Err(at(ObjErrorKind::MixedColors));
                }
                declared[0] += 1;
            }
            Some("vt") => {
                parse_numbers::<2>(&mut words).ok_or_else(|| at(malformed("vt", "2 numbers")))?;
                declared[1] += 1;
            }
            Some("vn") => {
                let normal = parse_numbers::<3>(&mut words)
                    .ok_or_else(|| at(malformed("vn", "3 numbers")))?;
                if !Vec3::from(normal).is_finite() {
                    return Err(at(ObjErrorKind::NonFiniteNormal));
                }
                declared[2] += 1;
            }
            Some(keyword @ ("f" | "l")) => match (keyword, check_references(words, declared)) {
                (_, Err(kind)) => return Err(at(kind)),
                // tobj fails on these with a bare "invalid polygon".
                (_, Ok(0)) => return Err(at(malformed(keyword, "at least one vertex"))),
                ("f", Ok(1)) => scan.skipped_points += 1,
                ("f", Ok(2)) => scan.skipped_lines += 1,
                ("f", Ok(count)) => {
                    scan.faces += 1;
                    triangles += count as u64 - 2;
                    if triangles > max_triangles {
                        let left = max_triangles;
                        return Err(at(ObjErrorKind::TooManyTriangles { left }));
                    }
                }
                (_, Ok(count)) => {
                    scan.skipped_lines += 1;
                    if count >= 3 {
                        scan.polylines.push(index);
                    }
                }
            },
            // tobj does not read points at all.
            Some("p") => scan.skipped_points += 1,
            Some("usemtl") if statement_argument(line).is_empty() => {
                return Err(at(malformed("usemtl", "a material name")));
            }
            Some("mtllib") => {
                let name = statement_argument(line);
                if seen_libraries.contains(name) {
                    // tobj calls the loader again; it gets nothing the second time.
                } else if seen_libraries.len() < MAX_MATERIAL_LIBRARIES {
                    seen_libraries.insert(name);
                    scan.libraries.push((index + 1, name.to_owned()));
                } else {
                    scan.too_many_libraries.get_or_insert(index + 1);
                }
            }
            _ => {}
        }
    }
    Ok(scan)
}

fn malformed(keyword: &str, expected: &'static str) -> ObjErrorKind {
    ObjErrorKind::Malformed {
        keyword: keyword.to_owned(),
        expected,
    }
}

/// The rest of a statement after its first space, trimmed, as tobj takes
/// `mtllib` and `usemtl` names (which may hold spaces).
fn statement_argument(line: &str) -> &str {
    line.split_once(' ').map_or("", |(_, rest)| rest).trim()
}

/// The first `N` words as numbers (tobj ignores any after them).
fn parse_numbers<'a, const N: usize>(
    words: &mut impl Iterator<Item = &'a str>,
) -> Option<[f32; N]> {
    let mut numbers = [0.0; N];
    for number in &mut numbers {
        *number = words.next()?.parse().ok()?;
    }
    Some(numbers)
}

/// Checks the fields of a `v` statement (`x y z`, `x y z w` or
/// `x y z r g b`) and returns whether it has a color.
fn check_vertex<'a>(mut words: impl Iterator<Item = &'a str>) -> Result<bool, ObjErrorKind> {
    let bad = || malformed("v", "3 numbers, optionally followed by w or by r g b");
    let xyz = Vec3::from(parse_numbers::<3>(&mut words).ok_or_else(bad)?);
    let (position, color) = match [words.next(), words.next(), words.next(), words.next()] {
        [None, ..] => (xyz, None),
        [Some(w), None, ..] => {
            let w: f32 = w.parse().map_err(|_| bad())?;
            if w == 0.0 {
                return Err(ObjErrorKind::ZeroW);
            }
            // As tobj applies it; a tiny w can overflow to infinity.
            (xyz / w, None)
        }
        [Some(r), Some(g), Some(b), None] => {
            let rgb = parse_numbers::<3>(&mut [r, g, b].into_iter()).ok_or_else(bad)?;
            (xyz, Some(Vec3::from(rgb)))
        }
        _ => return Err(bad()),
    };
    if !position.is_finite() {
        return Err(ObjErrorKind::NonFinitePosition);
    }
    if color.is_some_and(|c| !c.is_finite() || c.min_element() < 0.0) {
        return Err(ObjErrorKind::BadColor);
    }
    Ok(color.is_some())
}

/// Checks the `v/vt/vn` references of an `f` or `l` statement against the
/// counts declared so far and returns how many there are.
fn check_references<'a>(
    words: impl Iterator<Item = &'a str>,
    declared: [usize; 3],
) -> Result<usize, ObjErrorKind> {
    let mut count = 0;
    for word in words {
        let bad = || ObjErrorKind::BadReference(word.to_owned());
        // `v//vn` leaves the texture slot empty; tobj ignores empty slots.
        let mut indices = [None; 3];
        for (slot, part) in word.split('/').enumerate() {
            if !part.is_empty() {
                let index = indices.get_mut(slot).ok_or_else(bad)?;
                *index = Some(part.parse::<isize>().map_err(|_| bad())?);
            }
        }
        if indices[0].is_none() {
            return Err(bad());
        }
        for ((index, what), declared) in indices.into_iter().zip(ELEMENTS).zip(declared) {
            let Some(index) = index else {
                continue;
            };
            if index == 0 {
                return Err(ObjErrorKind::ZeroIndex { what });
            }
            // `i > 0` means element `i - 1`; `i < 0` counts back from the latest.
            if index.unsigned_abs() > declared {
                return Err(ObjErrorKind::IndexOutOfRange {
                    what,
                    index,
                    declared,
                });
            }
        }
        count += 1;
    }
    Ok(count)
}

/// Empties the given lines (0-based, ascending), keeping line numbers.
fn blank_lines<'a>(text: &'a str, blanks: &[usize]) -> Cow<'a, str> {
    if blanks.is_empty() {
        return Cow::Borrowed(text);
    }
    let mut blanks = blanks.iter().peekable();
    let mut out = String::with_capacity(text.len());
    for (index, line) in text.split_inclusive('\n').enumerate() {
        if blanks.next_if_eq(&&index).is_some() {
            out.push('\n');
        } else {
            out.push_str(line);
        }
    }
    Cow::Owned(out)
}

/// Runs a tobj parse, turning a panic inside it into an error: tobj indexes
/// and unwraps input it has not validated. Whatever the closure touched is
/// dropped after a panic, so unwind safety does not matter.
fn contain<T>(parse: impl FnOnce() -> Result<T, tobj::LoadError>) -> Result<T, ObjErrorKind> {
    match panic::catch_unwind(AssertUnwindSafe(parse)) {
        Ok(result) => result.map_err(ObjErrorKind::Parser),
        Err(payload) => Err(ObjErrorKind::ParserPanicked(panic_message(
            payload.as_ref(),
        ))),
    }
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(message) = payload.downcast_ref::<&str>() {
        (*message).to_owned()
    } else if let Some(message) = payload.downcast_ref::<String>() {
        message.clone()
    } else {
        "unknown panic".to_owned()
    }
}

/// A parsed material library, as tobj's loader callback returns it.
type MaterialLibrary = (Vec<tobj::Material>, HashMap<String, usize>);

/// What the material libraries of one model may still take.
struct LibraryBudget {
    bytes: u64,
    materials: usize,
    /// The real paths of the libraries read so far.
    read: HashSet<PathBuf>,
}

impl Default for LibraryBudget {
    fn default() -> Self {
        Self {
            bytes: MAX_MTL_BYTES,
            materials: MAX_LIBRARY_MATERIALS,
            read: HashSet::new(),
        }
    }
}

/// Resolves `mtllib name` (on `line` of the OBJ at `obj_path`) inside the
/// OBJ's folder, reads, checks and parses it within `budget`. A library
/// already read under another name gives nothing more.
fn load_material_library(
    obj_path: &Path,
    line: usize,
    name: &str,
    budget: &mut LibraryBudget,
) -> Result<MaterialLibrary, ObjError> {
    let reject = |reason| {
        ObjError::new(
            obj_path,
            Some(line),
            ObjErrorKind::LibraryRejected {
                name: name.to_owned(),
                reason,
            },
        )
    };
    let relative = Path::new(name);
    if name.is_empty() {
        return Err(reject("no file name"));
    }
    if relative.has_root() || relative.is_absolute() {
        return Err(reject("absolute paths are not followed"));
    }
    if relative.components().any(|c| c == Component::ParentDir) {
        return Err(reject("`..` is not followed"));
    }
    let folder = obj_path
        .parent()
        .filter(|folder| !folder.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let full = folder.join(relative);
    // Symbolic links could still lead out of the folder.
    let real = |path: &Path| {
        fs::canonicalize(path).map_err(|e| ObjError::new(&full, None, ReadFailure::from(e).into()))
    };
    let real_path = real(&full)?;
    if !real_path.starts_with(real(folder)?) {
        return Err(reject("it leads out of the model's folder"));
    }
    if !budget.read.insert(real_path) {
        return Ok(MaterialLibrary::default());
    }
    let text = read_text(&full, budget.bytes).map_err(|e| match e.kind {
        ObjErrorKind::Read(ReadFailure::TooLarge { .. }) => ObjError::new(
            obj_path,
            Some(line),
            ObjErrorKind::LibraryOverBudget {
                name: name.to_owned(),
                left: budget.bytes,
            },
        ),
        _ => e,
    })?;
    budget.bytes -= text.len() as u64;
    let (library, materials) = parse_material_library(strip_bom(&text), budget.materials)
        .map_err(|(line, kind)| ObjError::new(&full, line, kind))?;
    budget.materials -= materials;
    Ok(library)
}

/// Reads a material library's text (from `path`, named in errors) by the
/// same checks and parser as an OBJ's `mtllib`, with the budget of one
/// model's libraries: its materials in file order.
pub fn parse_mtl(path: &Path, text: &str) -> Result<Vec<ObjMaterial>, ObjError> {
    let (library, _) = parse_material_library(strip_bom(text), MAX_LIBRARY_MATERIALS)
        .map_err(|(line, kind)| ObjError::new(path, line, kind))?;
    Ok(library.0.into_iter().map(ObjMaterial::from).collect())
}

/// Checks a material library, then has tobj parse it; with how many
/// materials it holds, at most `max_materials`.
fn parse_material_library(
    text: &str,
    max_materials: usize,
) -> Result<(MaterialLibrary, usize), (Option<usize>, ObjErrorKind)> {
    let materials =
        check_material_library(text, max_materials).map_err(|(line, kind)| (Some(line), kind))?;
    let library =
        contain(|| tobj::load_mtl_buf(&mut text.as_bytes())).map_err(|kind| (None, kind))?;
    Ok((library, materials))
}

/// Finds the first statement that tobj would fail on (or, for a color with
/// fewer than 3 numbers, panic on), by the same keyword rules as tobj, or
/// the `newmtl` past `max_materials`; returns how many `newmtl` there are.
fn check_material_library(
    text: &str,
    max_materials: usize,
) -> Result<usize, (usize, ObjErrorKind)> {
    let mut materials = 0;
    for (index, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let expected = match keyword {
            "Ka" | "Kd" | "Ks" | "Ke" | "Tf" => parse_numbers::<3>(&mut words)
                .is_none_or(|c| !Vec3::from(c).is_finite())
                .then_some("3 finite numbers"),
            "Ns" | "Ni" | "d" => parse_numbers::<1>(&mut words)
                .is_none_or(|[x]| !x.is_finite())
                .then_some("a finite number"),
            "illum" => words
                .next()
                .is_none_or(|w| w.parse::<u8>().is_err())
                .then_some("an integer from 0 to 255"),
            "newmtl" if words.next().is_none() => Some("a name"),
            "newmtl" if materials == max_materials => {
                return Err((index + 1, ObjErrorKind::TooManyMaterials));
            }
            "newmtl" => {
                materials += 1;
                None
            }
            "map_Ka" | "map_Kd" | "map_Ks" | "map_Bump" | "map_bump" | "map_Ns" | "map_ns"
            | "map_NS" | "bump" | "map_d" => words.next().is_none().then_some("a file name"),
            _ => None,
        };
        if let Some(expected) = expected {
            return Err((index + 1, malformed(keyword, expected)));
        }
    }
    Ok(materials)
}

/// tobj's models merged into one index space.
struct Merged {
    positions: Vec<Vec3>,
    /// `None` unless every face had normals.
    normals: Option<Vec<Vec3>>,
    /// `None` unless every vertex had a color.
    colors: Option<Vec<Vec3>>,
    triangles: Vec<[u32; 3]>,
    /// The material of each triangle, as tobj numbers them.
    triangle_materials: Vec<Option<usize>>,
    object_names: Vec<String>,
    /// Some faces had normals, but not all.
    partial_normals: bool,
}

fn merge(models: Vec<tobj::Model>) -> Result<Merged, ObjErrorKind> {
    let mut merged = Merged {
        positions: Vec::new(),
        normals: Some(Vec::new()),
        colors: Some(Vec::new()),
        triangles: Vec::new(),
        triangle_materials: Vec::new(),
        object_names: Vec::new(),
        partial_normals: false,
    };
    let mut any_normals = false;
    let mut names = HashSet::new();
    for model in models {
        let mesh = &model.mesh;
        if mesh.indices.is_empty() {
            continue;
        }
        let base = merged.positions.len();
        let to_index = |n: usize| u32::try_from(n).map_err(|_| ObjErrorKind::TooManyVertices);
        to_index(base + mesh.positions.len() / 3)?;
        let base = to_index(base)?;
        merged
            .positions
            .extend(mesh.positions.chunks_exact(3).map(Vec3::from_slice));
        // tobj leaves a model's normals short when some of its faces have none.
        any_normals |= !mesh.normals.is_empty();
        extend_if_complete(&mut merged.normals, &mesh.normals, mesh.positions.len());
        extend_if_complete(&mut merged.colors, &mesh.vertex_color, mesh.positions.len());
        // Saturating: should tobj ever give a bad index, Mesh::new rejects it.
        merged.triangles.extend(
            mesh.indices
                .chunks_exact(3)
                .map(|t| [0, 1, 2].map(|k| base.saturating_add(t[k]))),
        );
        merged
            .triangle_materials
            .resize(merged.triangles.len(), mesh.material_id);
        if names.insert(model.name.clone()) {
            merged.object_names.push(model.name);
        }
    }
    merged.partial_normals = any_normals && merged.normals.is_none();
    Ok(merged)
}

/// Appends `values` (xyz triples) when there is one per position, else
/// gives up on the attribute for the whole mesh.
fn extend_if_complete(target: &mut Option<Vec<Vec3>>, values: &[f32], position_floats: usize) {
    match target {
        Some(target) if values.len() == position_floats => {
            target.extend(values.chunks_exact(3).map(Vec3::from_slice));
        }
        _ => *target = None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_error(text: &str) -> (usize, String) {
        let (line, kind) = scan(text, MAX_SCENE_TRIANGLES).expect_err("the scan should fail");
        (line, kind.to_string())
    }

    #[test]
    fn scan_names_the_first_bad_vertex_line() {
        let good = "v 0 0 0\nv 1 0 0\n";
        let cases = [
            ("v 1 nan 0\n", "vertex position is not a finite number"),
            ("v inf 0 0\n", "vertex position is not a finite number"),
            ("v 1e39 0 0\n", "vertex position is not a finite number"),
            ("v 1 1 1 1e-45\n", "vertex position is not a finite number"),
            ("v 1 1 1 0\n", "vertex w is zero"),
            (
                "v 1 2\n",
                "`v` needs 3 numbers, optionally followed by w or by r g b",
            ),
            (
                "v 1 2 3 4 5\n",
                "`v` needs 3 numbers, optionally followed by w or by r g b",
            ),
            (
                "v 1 2 3 a b c\n",
                "`v` needs 3 numbers, optionally followed by w or by r g b",
            ),
            (
                "v 1 2 3 -1 0 0\n",
                "vertex color is not 3 finite, non-negative numbers",
            ),
            ("vn 0 nan 1\n", "normal is not a finite number"),
            ("vn 0 1\n", "`vn` needs 3 numbers"),
            ("vt 0.5\n", "`vt` needs 2 numbers"),
        ];
        for (bad, message) in cases {
            assert_eq!(
                scan_error(&format!("{good}# comment\n{bad}{good}")),
                (4, message.to_owned()),
                "{bad:?}"
            );
        }
    }

    #[test]
    fn colors_must_be_on_all_vertices_or_none() {
        let text = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0\nf 1 2 3\n";
        assert_eq!(
            scan_error(text),
            (3, "some vertices have a color and others do not".to_owned())
        );
        let colored = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n";
        assert!(scan(colored, MAX_SCENE_TRIANGLES).is_ok());
    }

    #[test]
    fn scan_checks_references_against_what_is_declared_so_far() {
        let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let cases = [
            ("f 0 1 2", "vertex index 0 is invalid (indices start at 1)"),
            (
                "f 1 2 4",
                "vertex index 4 is out of range: 3 declared so far",
            ),
            (
                "f -4 -2 -1",
                "vertex index -4 is out of range: 3 declared so far",
            ),
            (
                "f 1/1 2/1 3/1",
                "texture coordinate index 1 is out of range: 0 declared so far",
            ),
            (
                "f 1//-1 2//1 3//1",
                "normal index -1 is out of range: 0 declared so far",
            ),
            ("f 1 2 3/4/5/6", "`3/4/5/6` is not a valid vertex reference"),
            ("f 1 2 x", "`x` is not a valid vertex reference"),
            ("f 1 2 //3", "`//3` is not a valid vertex reference"),
            (
                "f 1 2 99999999999999999999",
                "`99999999999999999999` is not a valid vertex reference",
            ),
            ("f", "`f` needs at least one vertex"),
            ("l", "`l` needs at least one vertex"),
            ("l 1 9", "vertex index 9 is out of range: 3 declared so far"),
            ("usemtl", "`usemtl` needs a material name"),
            ("usemtl\tred", "`usemtl` needs a material name"),
        ];
        for (bad, message) in cases {
            assert_eq!(
                scan_error(&format!("{head}{bad}\nf 1 2 3\n")),
                (4, message.to_owned()),
                "{bad:?}"
            );
        }
        // A face may not refer to a vertex declared after it.
        assert_eq!(
            scan_error("v 0 0 0\nf 1 2 3\nv 1 0 0\nv 0 1 0\n"),
            (
                2,
                "vertex index 2 is out of range: 1 declared so far".to_owned()
            )
        );
        let good = format!("{head}vt 0 0\nvn 0 0 1\nf -3/1/1 -2//1 -1/-1/-1 1/1/1/\n");
        assert_eq!(scan(&good, MAX_SCENE_TRIANGLES).expect("valid").faces, 1);
    }

    #[test]
    fn scan_counts_what_is_skipped() {
        let text = "v 0 0 0\r\nv 1 0 0\nv 0 1 0\np 1\nf 1\nf 1 2\nl 1 2\nl 1 2 3\nf 1 2 3\n";
        assert_eq!(
            scan(text, MAX_SCENE_TRIANGLES).expect("valid"),
            Scan {
                faces: 1,
                skipped_points: 2,
                skipped_lines: 3,
                polylines: vec![7],
                ..Scan::default()
            }
        );
        assert_eq!(
            blank_lines(text, &[3, 7]),
            "v 0 0 0\r\nv 1 0 0\nv 0 1 0\n\nf 1\nf 1 2\nl 1 2\n\nf 1 2 3\n"
        );
    }

    #[test]
    fn scan_lists_distinct_libraries_up_to_the_limit() {
        let mut text = String::from("mtllib a b.mtl\nmtllib a b.mtl\n");
        for i in 0..MAX_MATERIAL_LIBRARIES + 5 {
            text.push_str(&format!("mtllib {i}.mtl\n"));
        }
        let scan = scan(&text, MAX_SCENE_TRIANGLES).expect("valid");
        assert_eq!(scan.libraries.len(), MAX_MATERIAL_LIBRARIES);
        assert_eq!(scan.libraries[0], (1, "a b.mtl".to_owned()));
        assert_eq!(scan.libraries[1], (3, "0.mtl".to_owned()));
        assert_eq!(scan.too_many_libraries, Some(MAX_MATERIAL_LIBRARIES + 2));
    }

    #[test]
    fn material_checks_name_the_line_tobj_would_panic_or_fail_on() {
        let cases = [
            ("Kd 1 0", "`Kd` needs 3 finite numbers"),
            ("Ka spectral sky.rfl", "`Ka` needs 3 finite numbers"),
            ("Ks 1 nan 1", "`Ks` needs 3 finite numbers"),
            ("Ke", "`Ke` needs 3 finite numbers"),
            ("Tf 1", "`Tf` needs 3 finite numbers"),
            ("Ns x", "`Ns` needs a finite number"),
            ("d", "`d` needs a finite number"),
            ("illum 300", "`illum` needs an integer from 0 to 255"),
            ("map_Kd   ", "`map_Kd` needs a file name"),
            ("newmtl", "`newmtl` needs a name"),
        ];
        for (bad, message) in cases {
            let text = format!("newmtl a\nKd 1 0 0 extra\n{bad}\n");
            let (line, kind) = check_material_library(&text, 1).expect_err(bad);
            assert_eq!((line, kind.to_string()), (3, message.to_owned()));
        }
        let ((materials, names), count) =
            parse_material_library("# x\nnewmtl red\nKd 1 0 0\nNs 32\nillum 2\n", 1)
                .expect("valid");
        assert_eq!(count, 1);
        assert_eq!(names.get("red"), Some(&0));
        assert_eq!(materials[0].diffuse, Some([1.0, 0.0, 0.0]));
    }

    #[test]
    fn a_tobj_panic_becomes_an_error() {
        let result = contain(|| tobj::load_mtl_buf(&mut "newmtl a\nKd 1 0\n".as_bytes()));
        assert!(
            matches!(result, Err(ObjErrorKind::ParserPanicked(_))),
            "{result:?}"
        );
    }

    #[test]
    fn errors_display_the_file_and_the_line() {
        let path = Path::new("models/x.obj");
        assert_eq!(
            ObjError::new(path, Some(12), ObjErrorKind::NonFinitePosition).to_string(),
            "models/x.obj:12: vertex position is not a finite number"
        );
        assert_eq!(
            ObjError::new(path, None, ObjErrorKind::Empty).to_string(),
            "models/x.obj: the file is empty"
        );
        assert_eq!(
            ObjError::new(
                path,
                None,
                ReadFailure::TooLarge {
                    limit: MAX_OBJ_BYTES
                }
                .into()
            )
            .to_string(),
            "models/x.obj: the file is over the 256 MiB limit"
        );
        let error = ObjError::new(
            path,
            Some(3),
            ObjErrorKind::LibraryRejected {
                name: "/dev/zero".to_owned(),
                reason: "absolute paths are not followed",
            },
        );
        assert_eq!(error.line(), Some(3));
        assert_eq!(error.path(), path);
        assert_eq!(
            error.to_string(),
            "models/x.obj:3: material library `/dev/zero` ignored: absolute paths are not followed"
        );
    }
}
