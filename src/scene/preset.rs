//! Presets: a whole [`Scene`] or one [`Material`] as a TOML file, read and
//! written so that no preset is ever lost or half-loaded. The format is
//! documented for users in `docs/presets.md`.
//!
//! - The `[shadelab]` table (`kind`, `version`) is written last: a copy cut
//!   short anywhere lacks it, and is refused rather than loaded in part.
//! - Missing fields take the serde defaults of the scene model; unknown ones
//!   are errors (`deny_unknown_fields`); every value is validated.
//! - Every error found in a file carries its `line:column`: TOML and field
//!   errors from toml's spans, validation errors by mapping the field path
//!   (`lights[1].kc`) back to where that value, or its nearest enclosing
//!   table, is written.
//! - Saves are atomic and keep the previous file as `FILE.bak`.
//! - A model's path is relative to the preset's folder (absolute where the
//!   two share nothing but the root), so a preset moves with its model.
//! - A PNG screenshot can carry a preset in an `iTXt` chunk.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Cursor, Read, Seek, SeekFrom, Write};
use std::ops::{ControlFlow, Range};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};
use toml::Spanned;
use toml::de::{DeTable, DeValue, Deserializer, ValueDeserializer};

use super::validate::ValidationError;
use super::{Material, MeshSource, Scene};
use crate::files::{self, ReadFailure};

/// The newest format version this shadelab reads. It reads every version
/// from 1 and writes the oldest that holds the preset: 3 only where a scene
/// names the `method` it opens in, 2 where a material uses `mirror`,
/// `transmission` or `ior`, or a model's `normals` are not the default
/// ([`Preset::version`]), so that other presets still open in an older
/// shadelab.
pub const VERSION: i64 = 3;
/// Largest preset text read, from a file or a PNG, checked before it is
/// parsed: real presets are a few KiB, and a TOML document costs tens of
/// times its size in memory once parsed.
pub const MAX_PRESET_BYTES: u64 = 1 << 20;
/// The keyword of the PNG text chunk that holds an embedded preset.
pub const PNG_KEYWORD: &str = "shadelab-preset";

/// The table that says what a file holds and in which version.
const HEADER: &str = "shadelab";
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// What a preset file holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Preset {
    Scene(Scene),
    /// A material alone, to apply to an object without touching the lights.
    Material(Material),
}

impl Preset {
    /// `scene` or `material`, as the file's `kind` says it.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Scene(_) => "scene",
            Self::Material(_) => "material",
        }
    }

    /// The format version it is written as: the oldest whose fields hold it.
    pub fn version(&self) -> i64 {
        let newer = match self {
            Self::Scene(scene) => scene.objects.iter().any(|o| {
                let normals =
                    matches!(&o.mesh, MeshSource::Obj { normals, .. } if !normals.is_default());
                o.material.needs_version_2() || normals
            }),
            Self::Material(material) => material.needs_version_2(),
        };
        match self {
            Self::Scene(scene) if scene.method.is_some() => 3,
            _ if newer => 2,
            _ => 1,
        }
    }

    /// The checks of SPEC.md section 6; a material's fields are named
    /// `material.…` as in its file.
    pub fn validate(&self) -> Result<(), ValidationError> {
        match self {
            Self::Scene(scene) => scene.validate(),
            Self::Material(material) => material.validate("material"),
        }
    }
}

/// Where in a file an error is: 1-based line, and column in characters
/// where one is known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Position {
    pub line: usize,
    pub column: Option<usize>,
}

impl Position {
    /// The position of byte `offset` of `text`.
    pub(crate) fn of(text: &str, offset: usize) -> Self {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Self {
            line: before.bytes().filter(|&b| b == b'\n').count() + 1,
            column: Some(before[line_start..].chars().count() + 1),
        }
    }

    pub(crate) fn line(line: usize) -> Self {
        Self { line, column: None }
    }
}

/// Why a preset (or MTL file) could not be read or saved.
///
/// Displays as `path:line:column: what`, `path:line: what` or, when no
/// place in the file is to blame (a missing file, a failed write), `path: what`.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", location(.path, *.position))]
pub struct PresetError {
    path: PathBuf,
    position: Option<Position>,
    kind: PresetErrorKind,
}

impl PresetError {
    pub(crate) fn new(path: &Path, position: Option<Position>, kind: PresetErrorKind) -> Self {
        Self {
            path: path.to_path_buf(),
            position,
            kind,
        }
    }

    /// An error at byte `offset` of `text`, the file at `path`.
    fn at(path: &Path, text: &str, offset: usize, kind: PresetErrorKind) -> Self {
        Self::new(path, Some(Position::of(text, offset)), kind)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The 1-based line at fault, where one is.
    pub fn line(&self) -> Option<usize> {
        self.position.map(|p| p.line)
    }

    /// The 1-based column (in characters) at fault, where one is.
    pub fn column(&self) -> Option<usize> {
        self.position.and_then(|p| p.column)
    }

    pub fn kind(&self) -> &PresetErrorKind {
        &self.kind
    }
}

fn location(path: &Path, position: Option<Position>) -> String {
    match position {
        Some(Position {
            line,
            column: Some(column),
        }) => format!("{}:{line}:{column}", path.display()),
        Some(Position { line, column: None }) => format!("{}:{line}", path.display()),
        None => path.display().to_string(),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum PresetErrorKind {
    #[error(transparent)]
    Read(#[from] ReadFailure),
    #[error(
        "no such file, and no built-in preset of that name. The built-in presets \
         (`shadelab presets` describes them): {}",
        builtin_preset_names().map(|(name, _)| name).collect::<Vec<_>>().join(", ")
    )]
    NoSuchPreset,
    #[error(
        "the preset is {size} bytes, over the limit of {} MiB for a preset \
         (real presets are a few KiB)",
        MAX_PRESET_BYTES >> 20
    )]
    PresetTooLarge { size: usize },
    #[error(
        "the file is empty: a preset ends with a [shadelab] table holding `kind` and `version`"
    )]
    Empty,
    #[error("{0}")]
    Syntax(String),
    #[error(
        "no [shadelab] table: this is not a shadelab preset, or the file was cut short \
         (shadelab writes [shadelab] last)"
    )]
    MissingHeader,
    #[error("[shadelab] must be a table holding `kind` and `version`")]
    HeaderNotTable,
    #[error("[shadelab] has no `version` (this shadelab reads versions 1 to {VERSION})")]
    MissingVersion,
    #[error(
        "`version` must be a whole number, and this shadelab reads versions 1 to {VERSION}: \
         found {0}"
    )]
    BadVersion(String),
    #[error(
        "made by a newer shadelab: preset version {0}, but this shadelab reads versions 1 to \
         {VERSION} (update shadelab to open it)"
    )]
    NewerVersion(i64),
    #[error("[shadelab] has no `kind`: \"scene\" or \"material\"")]
    MissingKind,
    #[error("`kind` must be \"scene\" or \"material\", not {0}")]
    BadKind(String),
    #[error(
        "unknown field `{0}` in [shadelab], which holds only `kind` and `version` \
         (top-level settings go before the first [table])"
    )]
    UnknownHeaderField(String),
    #[error("the scene preset holds nothing but its [shadelab] table")]
    EmptyScene,
    /// A field the scene model rejects: unknown, missing, or of the wrong type.
    #[error("{0}")]
    Field(String),
    #[error("{0}")]
    Invalid(ValidationError),
    #[error("the PNG holds no shadelab preset (no `{PNG_KEYWORD}` text chunk)")]
    NoPresetInPng,
    #[error("not a readable PNG: {0}")]
    Png(String),
    #[error("the preset cannot be written as TOML: {0}")]
    Serialize(String),
    #[error("cannot save the file: {0}")]
    Write(io::Error),
    #[error("cannot keep the previous version as {}: {source}", .backup.display())]
    Backup { backup: PathBuf, source: io::Error },
    /// A statement of an MTL file that the OBJ loader's checks reject.
    #[error("{0}")]
    Mtl(String),
    #[error("no `newmtl` material in the file")]
    NoMaterials,
}

/// Reads a preset from text; `origin` names it in errors.
pub fn parse_preset(text: &str, origin: &Path) -> Result<Preset, PresetError> {
    check_size(text.len(), origin)?;
    // An editor's byte order mark is no part of the TOML.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let at = |offset: usize, kind| PresetError::at(origin, text, offset, kind);
    let document = DeTable::parse(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let mut message = e.message().trim().to_owned();
        // toml's messages do not quote what they are about ("duplicate key").
        if let Some(quoted) = text.get(span.clone())
            && !quoted.trim().is_empty()
            && quoted.len() <= 40
            && !quoted.contains('\n')
        {
            message = format!("{message}: `{quoted}`");
        }
        at(span.start, PresetErrorKind::Syntax(message))
    })?;
    let document_span = document.span();
    let mut root = document.into_inner();
    if root.is_empty() {
        return Err(at(0, PresetErrorKind::Empty));
    }
    let Some(header) = root.remove(HEADER) else {
        // Where it should be: after the last thing in the file.
        return Err(at(text.trim_end().len(), PresetErrorKind::MissingHeader));
    };
    let header_span = header.span();
    let kind = read_header(header, text).map_err(|(span, kind)| at(span.start, kind))?;
    let body = Spanned::new(document_span, root);
    let preset = match kind {
        Kind::Scene if body.get_ref().is_empty() => {
            return Err(at(header_span.start, PresetErrorKind::EmptyScene));
        }
        Kind::Scene => Scene::deserialize(Deserializer::from(body)).map(Preset::Scene),
        Kind::Material => MaterialFile::deserialize(Deserializer::from(body))
            .map(|f| Preset::Material(f.material)),
    }
    .map_err(|e| {
        let (offset, message) = Locations::of(text).describe(&e);
        at(offset, PresetErrorKind::Field(message))
    })?;
    preset.validate().map_err(|e| {
        // A value the file leaves out takes its default, which can clash
        // with one it sets: then the nearest enclosing table is to blame.
        let offset = Locations::of(text).span_of(&e.field).map_or(0, |s| s.start);
        at(offset, PresetErrorKind::Invalid(e))
    })?;
    Ok(resolve_mesh_paths(preset, origin))
}

/// Reads a preset from a file's bytes: TOML text, or a PNG with an embedded
/// preset. `origin` names it in errors.
pub fn parse_preset_bytes(bytes: &[u8], origin: &Path) -> Result<Preset, PresetError> {
    if bytes.starts_with(&PNG_SIGNATURE) {
        let text = embedded_preset(Cursor::new(bytes), origin)?;
        return parse_preset(&text, origin);
    }
    check_size(bytes.len(), origin)?;
    parse_preset(&utf8(bytes, origin)?, origin)
}

/// Refuses a preset of `size` bytes over [`MAX_PRESET_BYTES`].
fn check_size(size: usize, origin: &Path) -> Result<(), PresetError> {
    if size as u64 > MAX_PRESET_BYTES {
        return Err(PresetError::new(
            origin,
            None,
            PresetErrorKind::PresetTooLarge { size },
        ));
    }
    Ok(())
}

/// Reads a preset file: TOML, or a PNG saved with [`save_png_with_preset`].
/// Only regular files are read, TOML ones up to [`MAX_PRESET_BYTES`].
pub fn load_preset(path: &Path) -> Result<Preset, PresetError> {
    let (mut file, _) = files::open_regular(path).map_err(|f| read_error(path, f))?;
    let read_error = |e| read_error(path, ReadFailure::Io(e));
    let mut signature = Vec::with_capacity(PNG_SIGNATURE.len());
    (&mut file)
        .take(PNG_SIGNATURE.len() as u64)
        .read_to_end(&mut signature)
        .map_err(read_error)?;
    if signature == PNG_SIGNATURE {
        // Read as a stream: a screenshot may be large, its text chunk is not.
        file.seek(SeekFrom::Start(0)).map_err(read_error)?;
        let text = embedded_preset(BufReader::new(file), path)?;
        return parse_preset(&text, path);
    }
    let bytes = files::read_capped(file, signature, MAX_PRESET_BYTES)
        .map_err(|f| self::read_error(path, f))?;
    parse_preset(&utf8(&bytes, path)?, path)
}

/// The preset as TOML, `[shadelab]` last. Every `f32` is written so that it
/// reads back as exactly the same `f32`, even the one value whose shortest
/// decimal would not.
///
/// Fails only where TOML cannot hold a value: a path that is not UTF-8.
pub fn to_toml(preset: &Preset) -> Result<String, toml::ser::Error> {
    let mut table = match preset {
        Preset::Scene(scene) => toml::Table::try_from(scene),
        Preset::Material(material) => toml::Table::try_from(MaterialFileRef { material }),
    }?;
    for (_, value) in table.iter_mut() {
        tidy_floats(value);
    }
    let header = Header {
        kind: preset.kind(),
        version: preset.version(),
    };
    table.insert(HEADER.to_owned(), toml::Value::try_from(header)?);
    let body = toml::to_string(&table)?;
    Ok(format!(
        "# A shadelab preset ({}). [shadelab] comes last, so that a copy cut short\n\
         # is refused instead of loading in part.\n\n{body}",
        preset.kind()
    ))
}

/// Validates `preset` and saves it to `path` atomically, keeping the file it
/// replaces as `PATH.bak`: see docs/presets.md, "Saving".
pub fn save_preset(path: &Path, preset: &Preset) -> Result<(), PresetError> {
    let text = checked_toml(path, preset)?;
    write_atomically(path, text.as_bytes())
}

/// Saves `image` as a PNG at `path` with `preset` (validated first) in an
/// `iTXt` chunk named [`PNG_KEYWORD`], atomically like [`save_preset`].
pub fn save_png_with_preset(
    path: &Path,
    image: &image::RgbaImage,
    preset: &Preset,
) -> Result<(), PresetError> {
    let text = checked_toml(path, preset)?;
    let png_error =
        |e: png::EncodingError| PresetError::new(path, None, PresetErrorKind::Png(e.to_string()));
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, image.width(), image.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .add_itxt_chunk(PNG_KEYWORD.to_owned(), text)
        .map_err(png_error)?;
    let mut writer = encoder.write_header().map_err(png_error)?;
    writer.write_image_data(image.as_raw()).map_err(png_error)?;
    writer.finish().map_err(png_error)?;
    write_atomically(path, &bytes)
}

/// The presets shipped in `presets/`: the lecture's scene, the scenes for
/// the global methods (the Cornell box, with spheres, and the lecture's
/// scene under an area light), then the classic fixed-function material
/// table (see `presets/README.md` and `docs/presets.md` for their sources).
pub fn builtin_presets() -> Vec<(&'static str, Preset)> {
    BUILTIN
        .iter()
        .map(|builtin| (builtin.0, parse_builtin(builtin)))
        .collect()
}

/// The built-in preset the command line names: its file's name with or
/// without `.toml` (`cornell-box`), or its display name (`Cornell box`), in
/// any case. Returns its display name too.
pub fn builtin_preset(name: &str) -> Option<(&'static str, Preset)> {
    let wanted = name.trim().to_lowercase();
    BUILTIN
        .iter()
        .find(|(display, file, _)| {
            wanted == *file || wanted == builtin_name(file) || wanted == display.to_lowercase()
        })
        .map(|builtin| (builtin.0, parse_builtin(builtin)))
}

/// The preset `path` names: the file, or where there is none, the built-in
/// preset of that name ([`builtin_preset`]); whether it is a built-in.
pub fn load_preset_or_builtin(path: &Path) -> Result<(Preset, bool), PresetError> {
    match load_preset(path) {
        Err(error) if matches!(error.kind(), PresetErrorKind::Read(ReadFailure::NotFound)) => path
            .to_str()
            .and_then(builtin_preset)
            .map(|(_, preset)| (preset, true))
            .ok_or_else(|| PresetError::new(path, None, PresetErrorKind::NoSuchPreset)),
        loaded => loaded.map(|preset| (preset, false)),
    }
}

/// Every built-in preset as (the name the command line takes, the display
/// name), in the editor's order.
pub fn builtin_preset_names() -> impl Iterator<Item = (&'static str, &'static str)> {
    BUILTIN
        .iter()
        .map(|(display, file, _)| (builtin_name(file), *display))
}

/// A built-in's command-line name: its file's name without `.toml`.
fn builtin_name(file: &'static str) -> &'static str {
    file.strip_suffix(".toml").unwrap_or(file)
}

fn parse_builtin(&(name, file, text): &(&str, &str, &str)) -> Preset {
    let origin = Path::new("presets").join(file);
    // Compiled in and loaded by the tests: a failure is a build defect.
    parse_preset(text, &origin)
        .unwrap_or_else(|e| panic!("built-in preset {name} does not load: {e}"))
}

macro_rules! builtin {
    ($name:literal, $file:literal) => {
        ($name, $file, include_str!(concat!("../../presets/", $file)))
    };
}

/// Display name, file name in `presets/`, contents.
///
/// A compiled-in preset has no folder to find a model file in, so the
/// global methods' scenes are procedural planes, cubes and spheres.
const BUILTIN: [(&str, &str, &str); 28] = [
    builtin!("Lecture scene", "lecture-scene.toml"),
    builtin!("Cornell box", "cornell-box.toml"),
    builtin!("Cornell box with spheres", "cornell-box-spheres.toml"),
    builtin!("Lecture scene, area light", "lecture-area-light.toml"),
    builtin!("Emerald", "emerald.toml"),
    builtin!("Jade", "jade.toml"),
    builtin!("Obsidian", "obsidian.toml"),
    builtin!("Pearl", "pearl.toml"),
    builtin!("Ruby", "ruby.toml"),
    builtin!("Turquoise", "turquoise.toml"),
    builtin!("Brass", "brass.toml"),
    builtin!("Bronze", "bronze.toml"),
    builtin!("Chrome", "chrome.toml"),
    builtin!("Copper", "copper.toml"),
    builtin!("Gold", "gold.toml"),
    builtin!("Silver", "silver.toml"),
    builtin!("Black plastic", "black-plastic.toml"),
    builtin!("Cyan plastic", "cyan-plastic.toml"),
    builtin!("Green plastic", "green-plastic.toml"),
    builtin!("Red plastic", "red-plastic.toml"),
    builtin!("White plastic", "white-plastic.toml"),
    builtin!("Yellow plastic", "yellow-plastic.toml"),
    builtin!("Black rubber", "black-rubber.toml"),
    builtin!("Cyan rubber", "cyan-rubber.toml"),
    builtin!("Green rubber", "green-rubber.toml"),
    builtin!("Red rubber", "red-rubber.toml"),
    builtin!("White rubber", "white-rubber.toml"),
    builtin!("Yellow rubber", "yellow-rubber.toml"),
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    material: Material,
}

#[derive(Serialize)]
struct MaterialFileRef<'a> {
    material: &'a Material,
}

#[derive(Serialize)]
struct Header {
    kind: &'static str,
    version: i64,
}

#[derive(Clone, Copy)]
enum Kind {
    Scene,
    Material,
}

/// Checks the `[shadelab]` table: `version` first, since a newer shadelab may
/// have changed everything else, then `kind`, then that nothing else is there.
fn read_header(
    header: Spanned<DeValue<'_>>,
    text: &str,
) -> Result<Kind, (Range<usize>, PresetErrorKind)> {
    let written = |span: &Range<usize>| text.get(span.clone()).unwrap_or_default().to_owned();
    let span = header.span();
    let DeValue::Table(mut table) = header.into_inner() else {
        return Err((span, PresetErrorKind::HeaderNotTable));
    };
    let version = table
        .remove("version")
        .ok_or((span.clone(), PresetErrorKind::MissingVersion))?;
    let version_span = version.span();
    match i64::deserialize(ValueDeserializer::from(version)) {
        Ok(1..=VERSION) => {}
        Ok(newer) if newer > VERSION => {
            return Err((version_span, PresetErrorKind::NewerVersion(newer)));
        }
        _ => {
            let found = written(&version_span);
            return Err((version_span, PresetErrorKind::BadVersion(found)));
        }
    }
    let kind = table
        .remove("kind")
        .ok_or((span, PresetErrorKind::MissingKind))?;
    let kind_span = kind.span();
    let kind = match kind.get_ref().as_str() {
        Some("scene") => Kind::Scene,
        Some("material") => Kind::Material,
        _ => {
            let found = written(&kind_span);
            return Err((kind_span, PresetErrorKind::BadKind(found)));
        }
    };
    if let Some((key, _)) = table.iter().next() {
        return Err((
            key.span(),
            PresetErrorKind::UnknownHeaderField(key.get_ref().to_string()),
        ));
    }
    Ok(kind)
}

/// Where the values of a document are written, by the path that validation
/// uses for them (`lights[1].kind.outer_deg`). Only an error needs this, so
/// the text is parsed again then, and only the paths that error is about
/// are built: a path for every value up front costs O(values × depth),
/// gigabytes for a deeply nested array.
struct Locations<'i>(DeValue<'i>);

/// One step of a path into a document: a key, or an index into an array.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// A value of the document.
struct Location<'a> {
    path: Vec<Step<'a>>,
    /// The key (for an element of an array of tables, its `[[header]]`).
    key: Range<usize>,
    value: Range<usize>,
}

/// A path written as validation and serde errors write it.
fn path_string(path: &[Step<'_>]) -> String {
    let mut out = String::new();
    for step in path {
        match step {
            Step::Key(key) if out.is_empty() => out.push_str(key),
            Step::Key(key) => {
                out.push('.');
                out.push_str(key);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// The steps of a validation path; keys hold no `.` or `[`.
fn steps(path: &str) -> Vec<Step<'_>> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let mut pieces = part.split('[');
        steps.extend(pieces.next().filter(|k| !k.is_empty()).map(Step::Key));
        steps.extend(pieces.filter_map(|i| i.strip_suffix(']')?.parse().ok().map(Step::Index)));
    }
    steps
}

/// The value that `step` leads to from `value`, with its key's span.
fn child<'a, 'i>(
    value: &'a DeValue<'i>,
    step: Step<'_>,
) -> Option<(Range<usize>, &'a Spanned<DeValue<'i>>)> {
    match (value, step) {
        (DeValue::Table(table), Step::Key(key)) => table
            .iter()
            .find(|(k, _)| k.get_ref() == key)
            .map(|(k, v)| (k.span(), v)),
        (DeValue::Array(array), Step::Index(i)) => array.get(i).map(|v| (v.span(), v)),
        _ => None,
    }
}

/// Called with a value's path, the span of its key and that of the value.
type Visit<'a, 'f> = dyn FnMut(&[Step<'a>], &Range<usize>, &Range<usize>) -> ControlFlow<()> + 'f;

/// Visits the values under `value` (at `path`), each after those inside
/// it, and `value` itself last, until `visit` breaks.
fn walk<'a>(
    path: &mut Vec<Step<'a>>,
    key: Range<usize>,
    value: &'a Spanned<DeValue<'_>>,
    visit: &mut Visit<'a, '_>,
) -> ControlFlow<()> {
    match value.get_ref() {
        DeValue::Table(table) => {
            for (k, v) in table.iter() {
                path.push(Step::Key(k.get_ref()));
                walk(path, k.span(), v, visit)?;
                path.pop();
            }
        }
        DeValue::Array(array) => {
            for (i, v) in array.iter().enumerate() {
                path.push(Step::Index(i));
                walk(path, v.span(), v, visit)?;
                path.pop();
            }
        }
        _ => {}
    }
    visit(path, &key, &value.span())
}

impl<'i> Locations<'i> {
    /// `text`, which parsed before, parsed again.
    fn of(text: &'i str) -> Self {
        Self(DeValue::Table(
            DeTable::parse(text)
                .map(Spanned::into_inner)
                .unwrap_or_default(),
        ))
    }

    /// Visits every value as [`walk`] does; the root is not visited.
    fn visit<'a>(&'a self, visit: &mut Visit<'a, '_>) {
        let DeValue::Table(root) = &self.0 else {
            return;
        };
        let mut path = Vec::new();
        for (k, v) in root.iter() {
            path.push(Step::Key(k.get_ref()));
            if walk(&mut path, k.span(), v, visit).is_break() {
                return;
            }
            path.pop();
        }
    }

    /// The keys along `path` from the root, as far as the document has it.
    fn along(&self, path: &[Step<'_>]) -> Vec<Range<usize>> {
        let mut keys = Vec::new();
        let mut value = &self.0;
        for &step in path {
            let Some((key, next)) = child(value, step) else {
                break;
            };
            keys.push(key);
            value = next.get_ref();
        }
        keys
    }

    /// The key of `path`, or of the nearest enclosing value the file has.
    fn span_of(&self, path: &str) -> Option<Range<usize>> {
        self.along(&steps(path)).pop()
    }

    /// The innermost value whose key is at `span`, else the innermost value
    /// that holds `span`.
    fn at(&self, span: &Range<usize>) -> Option<Location<'_>> {
        let mut found = None;
        self.visit(&mut |path, key, value| {
            if key != span {
                return ControlFlow::Continue(());
            }
            found = Some(Location {
                path: path.to_vec(),
                key: key.clone(),
                value: value.clone(),
            });
            ControlFlow::Break(())
        });
        if found.is_some() {
            return found;
        }
        self.visit(&mut |path, key, value| {
            let inner = found
                .as_ref()
                .is_none_or(|f: &Location<'_>| value.len() < f.value.len());
            if contains(value, span) && inner {
                found = Some(Location {
                    path: path.to_vec(),
                    key: key.clone(),
                    value: value.clone(),
                });
            }
            ControlFlow::Continue(())
        });
        found
    }

    /// Where a deserialization error is, and its message prefixed with the
    /// path of the value it is about.
    fn describe(&self, error: &toml::de::Error) -> (usize, String) {
        let message = error.message().trim();
        let Some(span) = error.span() else {
            return (0, message.to_owned());
        };
        let Some(found) = self.at(&span) else {
            return (span.start, message.to_owned());
        };
        let found_path = path_string(&found.path);
        if let Some(name) = unknown_field(message) {
            // Inside a tagged enum (a light's `kind`, an object's `mesh`) the
            // span is the whole table: look for the field in it.
            let field = if found_path == name || found_path.ends_with(&format!(".{name}")) {
                Some((found_path.clone(), found.key.clone()))
            } else {
                let mut inner = found.path.clone();
                inner.push(Step::Key(name));
                let keys = self.along(&inner);
                (keys.len() == inner.len())
                    .then(|| keys.last().cloned())
                    .flatten()
                    .map(|key| (path_string(&inner), key))
            };
            if let Some((path, key)) = field {
                let named = message.replacen(&format!("`{name}`"), &format!("`{path}`"), 1);
                return (key.start, named);
            }
        }
        (span.start, format!("{found_path}: {message}"))
    }
}

fn contains(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end
}

/// The field named by serde's "unknown field `x`, expected …".
fn unknown_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(&rest[..rest.find('`')?])
}

/// Rewrites every float (all `f32` in the scene model, widened exactly) as
/// the shortest decimal that reads back as the same `f32`. toml writes an
/// `f32`'s own shortest decimal, but reads it as `f64` and then narrows it,
/// and that double rounding lands on a neighbouring `f32` for one pair of
/// values (±7.038531e-26, by a check of every `f32`); for those the exact
/// `f64` is kept.
fn tidy_floats(value: &mut toml::Value) {
    match value {
        toml::Value::Float(x) => {
            let single = *x as f32;
            if let Ok(short) = single.to_string().parse::<f64>()
                && short as f32 == single
            {
                *x = short;
            }
        }
        toml::Value::Array(array) => array.iter_mut().for_each(tidy_floats),
        toml::Value::Table(table) => table.iter_mut().for_each(|(_, v)| tidy_floats(v)),
        _ => {}
    }
}

fn checked_toml(path: &Path, preset: &Preset) -> Result<String, PresetError> {
    preset
        .validate()
        .map_err(|e| PresetError::new(path, None, PresetErrorKind::Invalid(e)))?;
    to_toml(&portable_mesh_paths(preset, path))
        .map_err(|e| PresetError::new(path, None, PresetErrorKind::Serialize(e.to_string())))
}

/// A model's path in a file is relative to the file's folder, as in every
/// scene format, so that a folder holding a preset and its model can move;
/// in memory it is relative to the current folder, or absolute.
fn resolve_mesh_paths(mut preset: Preset, origin: &Path) -> Preset {
    let folder = origin.parent().unwrap_or(Path::new(""));
    for path in obj_paths(&mut preset) {
        if path.is_relative() {
            *path = folder.join(&*path);
        }
    }
    preset
}

/// `preset` as written to `file`: each model's path relative to the file's
/// folder where one leads there without going through the root, else absolute.
fn portable_mesh_paths(preset: &Preset, file: &Path) -> Preset {
    let mut preset = preset.clone();
    let folder = match file.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder,
        _ => Path::new("."),
    };
    // Real locations (symbolic links followed), so that `..` in the written
    // path means the parent that the file system will find.
    let folder = fs::canonicalize(folder).ok();
    for path in obj_paths(&mut preset) {
        let Ok(model) = std::path::absolute(&*path) else {
            continue;
        };
        let real = model
            .parent()
            .and_then(|parent| fs::canonicalize(parent).ok())
            .zip(model.file_name())
            .map(|(parent, name)| parent.join(name));
        *path = match (&folder, real) {
            (Some(folder), Some(real)) => relative_path(folder, &real).unwrap_or(real),
            _ => model,
        };
    }
    preset
}

fn obj_paths(preset: &mut Preset) -> impl Iterator<Item = &mut PathBuf> {
    let objects = match preset {
        Preset::Scene(scene) => scene.objects.as_mut_slice(),
        Preset::Material(_) => &mut [],
    };
    objects
        .iter_mut()
        .filter_map(|object| match &mut object.mesh {
            MeshSource::Obj { path, .. } => Some(path),
            _ => None,
        })
}

/// The path from the folder `from` to `to`, both absolute and free of `.`
/// and `..`; `None` when they share nothing but the root.
fn relative_path(from: &Path, to: &Path) -> Option<PathBuf> {
    let from: Vec<Component<'_>> = from.components().collect();
    let to: Vec<Component<'_>> = to.components().collect();
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    let shared_folder = to[..common]
        .iter()
        .any(|c| matches!(c, Component::Normal(_)));
    if !shared_folder {
        return None;
    }
    let mut relative: PathBuf = from[common..]
        .iter()
        .map(|_| Component::ParentDir)
        .collect();
    relative.extend(&to[common..]);
    Some(relative)
}

/// The text of a preset embedded in a PNG: from the chunks before the image
/// data, or, should another tool have moved it, from those after.
fn embedded_preset(reader: impl BufRead + Seek, origin: &Path) -> Result<String, PresetError> {
    let png_error =
        |e: png::DecodingError| PresetError::new(origin, None, PresetErrorKind::Png(e.to_string()));
    let mut reader = png::Decoder::new(reader).read_info().map_err(png_error)?;
    if let Some(text) = find_text_chunk(reader.info()) {
        return text.map_err(png_error);
    }
    reader.finish().map_err(png_error)?;
    find_text_chunk(reader.info())
        .ok_or_else(|| PresetError::new(origin, None, PresetErrorKind::NoPresetInPng))?
        .map_err(png_error)
}

fn find_text_chunk(info: &png::Info<'_>) -> Option<Result<String, png::DecodingError>> {
    if let Some(chunk) = info.utf8_text.iter().find(|c| c.keyword == PNG_KEYWORD) {
        return Some(chunk.get_text());
    }
    info.uncompressed_latin1_text
        .iter()
        .find(|c| c.keyword == PNG_KEYWORD)
        .map(|c| Ok(c.text.clone()))
}

/// A failure to read `path` as a preset error about it.
fn read_error(path: &Path, failure: ReadFailure) -> PresetError {
    let line = failure.line().map(Position::line);
    PresetError::new(path, line, failure.into())
}

/// The bytes as UTF-8, or an error naming the line of the first bad byte.
pub(crate) fn utf8(bytes: &[u8], origin: &Path) -> Result<String, PresetError> {
    files::utf8(bytes.to_vec()).map_err(|f| read_error(origin, f))
}

/// Reads a whole regular text file of at most `limit` bytes.
pub(crate) fn read_text(path: &Path, limit: u64) -> Result<String, PresetError> {
    files::read_text(path, limit).map_err(|f| read_error(path, f))
}

/// Tells apart the temporary files of saves running at once in one process.
static TEMPORARY_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Replaces the file at `path` with `bytes` so that, whenever the process
/// dies, `path` holds either the old contents or the new ones, whole:
///
/// 1. write a temporary file in the same folder (a rename across file
///    systems would not be atomic), flush it and sync it to disk;
/// 2. if `path` exists, hard-link it (or, where links are not supported,
///    copy it) to a temporary name and rename that over `PATH.bak`, so the
///    backup too is always a whole file;
/// 3. rename the temporary file over `path`, then sync the folder so the
///    renames themselves are on disk.
///
/// The old file is never opened for writing. A symbolic link at `path` is
/// followed, so the link stays and its target is replaced. Temporary files
/// of earlier saves of `path` that were killed midway are removed.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), PresetError> {
    let fail = |e| PresetError::new(path, None, PresetErrorKind::Write(e));
    let target = match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => fs::canonicalize(path).map_err(fail)?,
        _ => path.to_path_buf(),
    };
    let existing = match fs::metadata(&target) {
        Ok(m) if m.is_dir() => {
            return Err(read_error(path, ReadFailure::IsDirectory));
        }
        Ok(m) if !m.is_file() => {
            return Err(read_error(path, ReadFailure::NotRegularFile));
        }
        Ok(m) => Some(m),
        Err(e) if e.kind() == io::ErrorKind::NotFound => None,
        Err(e) => return Err(fail(e)),
    };
    let folder = match target.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder,
        _ => Path::new("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| fail(io::Error::new(io::ErrorKind::InvalidInput, "no file name")))?;

    let mut temporary = Temporary::create(folder, name).map_err(fail)?;
    remove_abandoned_temporaries(folder, name);
    let file = &mut temporary.file;
    file.write_all(bytes).map_err(fail)?;
    file.flush().map_err(fail)?;
    if let Some(metadata) = &existing {
        // A new file gets default permissions; keep the old file's.
        fs::set_permissions(&temporary.path, metadata.permissions()).map_err(fail)?;
    }
    file.sync_all().map_err(fail)?;

    if existing.is_some() {
        let mut backup = name.to_os_string();
        backup.push(".bak");
        let backup = folder.join(backup);
        keep_backup(&target, folder, name, &backup).map_err(|source| {
            PresetError::new(path, None, PresetErrorKind::Backup { backup, source })
        })?;
    }
    fs::rename(&temporary.path, &target).map_err(fail)?;
    temporary.renamed = true;
    sync_folder(folder).map_err(fail)
}

/// Puts a whole copy of `target` at `backup`: a hard link (no copying, and
/// the old file is never touched again) or, where the file system has no
/// links, a synced copy; made under a temporary name and renamed into place.
fn keep_backup(
    target: &Path,
    folder: &Path,
    name: &std::ffi::OsStr,
    backup: &Path,
) -> io::Result<()> {
    let mut copy = loop {
        let path = temporary_path(folder, name);
        match fs::hard_link(target, &path) {
            Ok(()) => match Temporary::lock(path, |p: &Path| File::open(p))? {
                Some(link) => break link,
                None => continue,
            },
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(_) => {
                let mut copy = Temporary::create(folder, name)?;
                io::copy(&mut File::open(target)?, &mut copy.file)?;
                fs::set_permissions(&copy.path, fs::metadata(target)?.permissions())?;
                copy.file.sync_all()?;
                break copy;
            }
        }
    };
    fs::rename(&copy.path, backup)?;
    // Renaming a link over another link to the same file does nothing (a
    // save killed between its two renames leaves `PATH.bak` linked to
    // `PATH`): then the temporary name is still there, and drop removes it.
    copy.renamed = !copy.path.exists();
    Ok(())
}

#[cfg(unix)]
fn sync_folder(folder: &Path) -> io::Result<()> {
    File::open(folder)?.sync_all()
}

/// Folders cannot be opened for syncing here; the rename is still atomic.
#[cfg(not(unix))]
fn sync_folder(_folder: &Path) -> io::Result<()> {
    Ok(())
}

/// `.NAME.PID-N.tmp` in `folder`: hidden, next to the target.
fn temporary_path(folder: &Path, name: &std::ffi::OsStr) -> PathBuf {
    let mut temporary = std::ffi::OsString::from(".");
    temporary.push(name);
    temporary.push(format!(
        ".{}-{}.tmp",
        std::process::id(),
        TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    folder.join(temporary)
}

/// A temporary file, removed on drop unless renamed away (on an error, and
/// on unwinding). It stays locked while the save runs: a process that is
/// killed leaves it behind unlocked, for the next save to remove.
struct Temporary {
    path: PathBuf,
    /// Open and locked until the temporary is renamed or removed.
    file: File,
    renamed: bool,
}

impl Temporary {
    /// Creates a new temporary file, never reusing an existing one.
    fn create(folder: &Path, name: &std::ffi::OsStr) -> io::Result<Self> {
        loop {
            let path = temporary_path(folder, name);
            let create = |path: &Path| OpenOptions::new().write(true).create_new(true).open(path);
            match Self::lock(path, create) {
                Ok(Some(temporary)) => return Ok(temporary),
                Ok(None) => continue,
                // Left by a killed process that had the same id.
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// Opens `path` with `open` and locks it; `None` when another save
    /// removed it as abandoned before the lock was taken.
    fn lock(path: PathBuf, open: impl Fn(&Path) -> io::Result<File>) -> io::Result<Option<Self>> {
        let file = open(&path)?;
        file.lock()?;
        let temporary = Self {
            path,
            file,
            renamed: false,
        };
        Ok(temporary.path.exists().then_some(temporary))
    }
}

/// Removes the temporary files that earlier saves of `name` in `folder`
/// left when they were killed: those nobody holds locked. A failure here
/// costs only a stray file, so it is not reported.
fn remove_abandoned_temporaries(folder: &Path, name: &std::ffi::OsStr) {
    let Ok(entries) = fs::read_dir(folder) else {
        return;
    };
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(name);
    prefix.push(".");
    let prefix = prefix.to_string_lossy().into_owned();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(counter) = file_name
            .to_str()
            .and_then(|n| n.strip_prefix(prefix.as_str()))
            .and_then(|n| n.strip_suffix(".tmp"))
        else {
            continue;
        };
        let ours = counter
            .split_once('-')
            .is_some_and(|(pid, n)| is_number(pid) && is_number(n));
        if ours
            && let Ok(file) = File::open(entry.path())
            && file.try_lock().is_ok()
        {
            let _ = fs::remove_file(entry.path());
        }
    }
}

fn is_number(text: &str) -> bool {
    !text.is_empty() && text.bytes().all(|b| b.is_ascii_digit())
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.renamed {
            // Nothing to report to: the save has already failed.
            let _ = fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::scene::{Light, LightKind, ShadingMode};

    const SCENE: &str = "\n[shadelab]\nkind = \"scene\"\nversion = 1\n";
    const MATERIAL: &str = "\n[shadelab]\nkind = \"material\"\nversion = 1\n";

    fn parse(text: &str) -> Result<Preset, PresetError> {
        parse_preset(text, Path::new("p.toml"))
    }

    fn error(text: &str) -> String {
        let error = parse(text).expect_err("must be refused");
        assert!(
            error.line().is_some() && error.column().is_some(),
            "{error}"
        );
        error.to_string()
    }

    #[test]
    fn empty_files_and_files_without_a_header_are_refused() {
        let empty = "p.toml:1:1: the file is empty: a preset ends with a [shadelab] table \
                     holding `kind` and `version`";
        assert_eq!(error(""), empty);
        assert_eq!(error("  \n# only a comment\n\n"), empty);
        let message = error("shading = \"flat\"\n\n");
        assert!(
            message.starts_with("p.toml:1:17: no [shadelab] table"),
            "{message}"
        );
        assert_eq!(
            error("[shadelab]\nkind = \"scene\"\nversion = 1\n"),
            "p.toml:1:1: the scene preset holds nothing but its [shadelab] table"
        );
    }

    #[test]
    fn the_header_is_checked_version_first() {
        let cases = [
            (
                "[shadelab]\nkind = \"scene\"\n",
                "p.toml:1:1: [shadelab] has no `version` (this shadelab reads versions 1 to 3)",
            ),
            (
                "[shadelab]\nkind = \"hologram\"\nversion = 4\nnew = 1\n",
                "p.toml:3:11: made by a newer shadelab: preset version 4, but this \
                 shadelab reads versions 1 to 3 (update shadelab to open it)",
            ),
            (
                "[shadelab]\nversion = 0\nkind = \"scene\"\n",
                "p.toml:2:11: `version` must be a whole number, and this shadelab reads \
                 versions 1 to 3: found 0",
            ),
            (
                "[shadelab]\nversion = 1.0\nkind = \"scene\"\n",
                "p.toml:2:11: `version` must be a whole number, and this shadelab reads \
                 versions 1 to 3: found 1.0",
            ),
            (
                "[shadelab]\nversion = \"1\"\nkind = \"scene\"\n",
                "p.toml:2:11: `version` must be a whole number, and this shadelab reads \
                 versions 1 to 3: found \"1\"",
            ),
            (
                "[shadelab]\nversion = 1\n",
                "p.toml:1:1: [shadelab] has no `kind`: \"scene\" or \"material\"",
            ),
            (
                "[shadelab]\nversion = 1\nkind = \"light\"\n",
                "p.toml:3:8: `kind` must be \"scene\" or \"material\", not \"light\"",
            ),
            (
                "shadelab = 1\n",
                "p.toml:1:12: [shadelab] must be a table holding `kind` and `version`",
            ),
        ];
        for (text, expected) in cases {
            assert_eq!(error(text), expected, "{text}");
        }
        // Top-level settings written after the header land in it.
        let message = error("[shadelab]\nversion = 1\nkind = \"scene\"\nshading = \"flat\"\n");
        assert!(
            message.starts_with("p.toml:4:1: unknown field `shading` in [shadelab]"),
            "{message}"
        );
    }

    #[test]
    fn field_errors_name_the_path_and_the_place() {
        let cases = [
            (
                format!("colour = [1, 1, 1]\n{SCENE}"),
                "p.toml:1:1: unknown field `colour`, expected one of `objects`,",
            ),
            (
                format!("[camera]\nnear = 0.1\nfoo = 2\n{SCENE}"),
                "p.toml:3:1: unknown field `camera.foo`, expected one of `target`,",
            ),
            // Inside a tagged enum serde reports on the whole table.
            (
                format!(
                    "[[lights]]\n[lights.kind]\ntype = \"point\"\nposition = [0, 1, 0]\n\
                     foo = 1\n{SCENE}"
                ),
                "p.toml:5:1: unknown field `lights[0].kind.foo`, expected `position`",
            ),
            (
                format!("[camera]\nnear = \"a\"\n{SCENE}"),
                "p.toml:2:8: camera.near: invalid type: string \"a\", expected f32",
            ),
            (
                format!("[[objects]]\nname = \"a\"\n[objects.mesh]\ntype = \"cube\"\n{SCENE}"),
                "p.toml:3:1: objects[0].mesh: missing field `tessellation`",
            ),
            (
                format!("shading = \"smooth\"\n{SCENE}"),
                "p.toml:1:11: shading: unknown variant `smooth`, expected one of `flat`,",
            ),
            (
                format!("background = [1, 2]\n{SCENE}"),
                "p.toml:1:14: background: invalid length 2,",
            ),
            (
                format!("[material]\nshine = 3\n{MATERIAL}"),
                "p.toml:2:1: unknown field `material.shine`, expected one of `ambient`,",
            ),
            (
                format!("[[lights]]\n{MATERIAL}"),
                "p.toml:1:3: unknown field `lights`, expected `material`",
            ),
            (
                format!("a = 1\na = 2\n{SCENE}"),
                "p.toml:2:1: duplicate key: `a`",
            ),
            (
                format!("shading = \n{SCENE}"),
                "p.toml:1:11: string values must be quoted",
            ),
        ];
        for (text, expected) in cases {
            let message = error(&text);
            assert!(
                message.starts_with(expected),
                "{message}\n  expected {expected}"
            );
        }
    }

    #[test]
    fn validation_errors_point_at_the_value_or_its_table() {
        let text = format!(
            "[[objects]]\nname = \"cube\"\nmesh = {{ type = \"cube\", tessellation = 1 }}\n\
             [[lights]]\nkc = 1\n[lights.kind]\ntype = \"point\"\nposition = [0, 1, 0]\n\
             [[lights]]\nkc = -1\nkind = {{ type = \"point\", position = [0, 1, 0] }}\n{SCENE}"
        );
        assert_eq!(
            error(&text),
            "p.toml:10:1: lights[1].kc = -1.0: must be a number from 0 to \
             340282350000000000000000000000000000000"
        );
        let text = format!(
            "[[objects]]\nname = \"cube\"\nmesh = {{ type = \"cube\", tessellation = 1 }}\n\
             [[lights]]\nkind = {{ type = \"spot\", position = [0, 1, 0], \
             direction = [0, -1, 0], inner_deg = 1, outer_deg = 100 }}\n{SCENE}"
        );
        assert_eq!(
            error(&text),
            "p.toml:5:86: lights[0].kind.outer_deg = 100.0: must be a number from 0 to 90"
        );
        // `far` is left at its default, 200, below the `near` the file sets.
        let message = error(&format!("[camera]\nnear = 300\n{SCENE}"));
        assert!(
            message.starts_with("p.toml:1:2: camera.far = 200.0: must be a finite number above"),
            "{message}"
        );
        let message = error(&format!("objects = []\n{SCENE}"));
        assert!(message.starts_with("p.toml:1:1: objects = "), "{message}");
        let message = error(&format!("[material]\ndiffuse = [0.5, -1, 0]\n{MATERIAL}"));
        assert!(
            message.starts_with("p.toml:2:1: material.diffuse = Vec3(0.5, -1.0, 0.0)"),
            "{message}"
        );
    }

    #[test]
    fn missing_fields_take_the_defaults() {
        let text = format!("[material]\ndiffuse = [0.5, 0.25, 1]\n{MATERIAL}");
        let expected = Material {
            diffuse: Vec3::new(0.5, 0.25, 1.0),
            ..Material::default()
        };
        assert_eq!(parse(&text).expect("valid"), Preset::Material(expected));
        // In a hand-written file the header may come first, and integers
        // are read as floats.
        let text = "[shadelab]\nversion = 1\nkind = \"scene\"\n\n[[lights]]\n\
                    kind = { type = \"point\", position = [0, 4, 0] }\n";
        let expected = Scene {
            lights: vec![Light::point(Vec3::new(0.0, 4.0, 0.0), Vec3::ONE)],
            ..Scene::default()
        };
        assert_eq!(parse(text).expect("valid"), Preset::Scene(expected));
        // A byte order mark is skipped.
        let text = format!("\u{feff}shading = \"phong\"\n{SCENE}");
        let Preset::Scene(scene) = parse(&text).expect("valid") else {
            panic!("a scene");
        };
        assert_eq!(scene.shading, ShadingMode::Phong);
    }

    #[test]
    fn floats_read_back_exactly() {
        // The one f32 pair (found by checking them all) whose shortest
        // decimal reads back, through f64, as its neighbour.
        let tricky = f32::from_bits(0x15ae_43fd);
        assert_ne!(
            tricky.to_string().parse::<f64>().map(|x| x as f32),
            Ok(tricky)
        );
        let values = [
            tricky,
            -tricky,
            0.1,
            1.0 / 3.0,
            f32::MAX,
            -f32::MAX,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            -0.0,
            16_777_216.0,
        ];
        for value in values {
            let mut scene = Scene::default();
            scene.lights[0].kind = LightKind::Point {
                position: Vec3::splat(value),
            };
            let preset = Preset::Scene(scene);
            let text = to_toml(&preset).expect("serializable");
            let Preset::Scene(back) = parse(&text).expect("valid") else {
                panic!("a scene");
            };
            let LightKind::Point { position } = back.lights[0].kind else {
                panic!("a point light");
            };
            assert_eq!(position.x.to_bits(), value.to_bits(), "{value:e}");
        }
        // Ordinary values stay short.
        let text = to_toml(&Preset::Material(Material::default())).expect("serializable");
        assert!(text.contains("\ndiffuse = [0.8, 0.8, 0.8]\n"), "{text}");
    }

    /// The fields of a version-1 material, which a version-1 shadelab
    /// (`deny_unknown_fields`) reads and nothing else.
    const VERSION_1_MATERIAL: [&str; 6] = [
        "ambient",
        "diffuse",
        "specular",
        "emissive",
        "shininess",
        "use_vertex_colors",
    ];

    fn written(preset: &Preset) -> (toml::Table, i64) {
        let text = to_toml(preset).expect("serializable");
        let mut table: toml::Table = text.parse().expect("TOML");
        let header = table.remove(HEADER).expect("header");
        let version = header["version"].as_integer().expect("a version");
        (table, version)
    }

    #[test]
    fn only_presets_that_use_mirror_or_glass_are_version_2() {
        let plain = Preset::Material(Material::default());
        let (table, version) = written(&plain);
        assert_eq!(version, 1);
        let keys: Vec<&str> = table["material"]
            .as_table()
            .expect("a table")
            .keys()
            .map(String::as_str)
            .collect();
        assert!(
            keys.iter().all(|k| VERSION_1_MATERIAL.contains(k)),
            "a version-1 file holds version-1 fields only: {keys:?}"
        );
        for (field, material) in [
            (
                "mirror",
                Material {
                    mirror: Vec3::new(0.0, 0.0, 0.1),
                    ..Material::default()
                },
            ),
            (
                "transmission",
                Material {
                    transmission: Vec3::splat(0.9),
                    ..Material::default()
                },
            ),
            (
                "ior",
                Material {
                    ior: 1.33,
                    ..Material::default()
                },
            ),
        ] {
            let preset = Preset::Material(material);
            let (table, version) = written(&preset);
            assert_eq!(version, 2, "{field}");
            assert!(table["material"].get(field).is_some(), "{field} is written");
            let text = to_toml(&preset).expect("serializable");
            assert_eq!(parse(&text).expect("reads back"), preset, "{field}");
        }
        // In a scene, one object's material is enough.
        let mut scene = Scene::default();
        assert_eq!(written(&Preset::Scene(scene.clone())).1, 1);
        scene.objects[1].material.mirror = Vec3::ONE;
        assert_eq!(written(&Preset::Scene(scene.clone())).1, 2);
        // The method a scene opens in is version 3, written by its CLI name.
        scene.method = Some(crate::scene::Method::PathTracing);
        let (table, version) = written(&Preset::Scene(scene.clone()));
        assert_eq!((table["method"].as_str(), version), (Some("path"), 3));
        let text = to_toml(&Preset::Scene(scene.clone())).expect("serializable");
        assert_eq!(parse(&text).expect("reads back"), Preset::Scene(scene));
        // So does a model's crease angle other than the default; the
        // default is not written.
        let mut scene = Scene::default();
        scene.objects[1].mesh = MeshSource::obj("model.obj", None);
        let (table, version) = written(&Preset::Scene(scene.clone()));
        assert_eq!(version, 1);
        assert!(table["objects"][1]["mesh"].get("normals").is_none());
        let MeshSource::Obj { normals, .. } = &mut scene.objects[1].mesh else {
            panic!("a model");
        };
        normals.crease_deg = 60.0;
        let preset = Preset::Scene(scene);
        assert_eq!(written(&preset).1, 2);
        let text = to_toml(&preset).expect("serializable");
        assert!(
            text.contains("[objects.mesh.normals]\ncrease_deg = 60.0\n"),
            "{text}"
        );
    }

    #[test]
    fn version_1_files_load_with_the_defaults_and_newer_ones_are_refused() {
        let old = format!("[material]\ndiffuse = [0.5, 0.5, 0.5]\n{MATERIAL}");
        let Preset::Material(material) = parse(&old).expect("a version-1 file") else {
            panic!("a material");
        };
        assert_eq!(
            (material.mirror, material.transmission, material.ior),
            (Vec3::ZERO, Vec3::ZERO, 1.5)
        );
        let glass = "[material]\ntransmission = [1, 1, 1]\nior = 1.5\ndiffuse = [0, 0, 0]\n\
                     [shadelab]\nkind = \"material\"\nversion = 2\n";
        let Preset::Material(material) = parse(glass).expect("a version-2 file") else {
            panic!("a material");
        };
        assert_eq!(material.transmission, Vec3::ONE);
        let message = error(&glass.replace("version = 2", "version = 4"));
        assert!(
            message.contains("made by a newer shadelab: preset version 4"),
            "{message}"
        );
        let message = error(&glass.replace("ior = 1.5", "ior = 0"));
        assert!(
            message.starts_with("p.toml:3:1: material.ior = 0.0: must be a number from 0.1 to 10"),
            "{message}"
        );
    }

    #[test]
    fn bytes_that_are_not_utf8_name_their_line() {
        let error = parse_preset_bytes(b"[material]\n\xff = 1\n", Path::new("p.toml"))
            .expect_err("not UTF-8");
        assert_eq!(
            error.to_string(),
            "p.toml:2: not UTF-8 text (a binary file?)"
        );
    }
}
