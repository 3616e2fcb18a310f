//! Presets and interchange (docs/presets.md): round trips, corruption,
//! crash safety of saves, the built-in library (rendered on lavapipe against
//! the CPU reference), MTL and PNG.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use glam::Vec3;
use proptest::prelude::*;
use shadelab::files::ReadFailure;
use shadelab::mesh::mtl::{self, NamedMaterial};
use shadelab::scene::preset::{
    self, Preset, PresetError, PresetErrorKind, builtin_presets, load_preset, parse_preset_bytes,
    save_png_with_preset, save_preset, to_toml,
};
use shadelab::scene::subject::SUBJECT;
use shadelab::scene::{
    Camera, Light, LightKind, MAX_LIGHTS, Material, MeshSource, Method, Normals, Object, Orbit,
    OutputEncoding, Scene, ShadingMode, SpecularModel, TermView, Transform,
};

// ---------------------------------------------------------------------------
// Random valid scenes, within the limits of SPEC.md section 6. Floats are
// drawn uniformly over bit patterns, so that every binade (subnormals and
// values near f32::MAX included) is exercised, not just "nice" decimals.

/// Any f32 in `[0, hi]`.
fn up_to(hi: f32) -> impl Strategy<Value = f32> + Clone {
    (0..=hi.to_bits()).prop_map(f32::from_bits)
}

/// Any f32 in `(0, hi]`.
fn positive_up_to(hi: f32) -> impl Strategy<Value = f32> + Clone {
    (1..=hi.to_bits()).prop_map(f32::from_bits)
}

/// Any f32 in `[-hi, hi]`.
fn symmetric(hi: f32) -> impl Strategy<Value = f32> + Clone {
    (any::<bool>(), up_to(hi)).prop_map(|(negative, x)| if negative { -x } else { x })
}

fn finite() -> impl Strategy<Value = f32> + Clone {
    symmetric(f32::MAX)
}

fn vec3(component: impl Strategy<Value = f32> + Clone) -> impl Strategy<Value = Vec3> {
    (component.clone(), component.clone(), component).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn color() -> impl Strategy<Value = Vec3> {
    vec3(up_to(1e6))
}

fn direction() -> impl Strategy<Value = Vec3> {
    vec3(finite()).prop_filter("not zero", |d| d.length_squared() > 1e-12)
}

/// Two different positive floats, the smaller first.
fn ordered_pair() -> impl Strategy<Value = (f32, f32)> {
    (positive_up_to(f32::MAX), positive_up_to(f32::MAX))
        .prop_filter("different", |(a, b)| a != b)
        .prop_map(|(a, b)| (a.min(b), a.max(b)))
}

/// A color that is black half the time, as `mirror` and `transmission`
/// mostly are: both version-1 and version-2 files are drawn.
fn often_black() -> impl Strategy<Value = Vec3> {
    prop_oneof![Just(Vec3::ZERO), color()]
}

fn material() -> impl Strategy<Value = Material> {
    (
        (
            color(),
            color(),
            color(),
            color(),
            up_to(1e6),
            any::<bool>(),
        ),
        (
            often_black(),
            often_black(),
            prop_oneof![Just(1.5f32), between(0.1, 10.0)],
        ),
    )
        .prop_map(
            |(
                (ambient, diffuse, specular, emissive, shininess, use_vertex_colors),
                (mirror, transmission, ior),
            )| Material {
                ambient,
                diffuse,
                specular,
                emissive,
                shininess,
                use_vertex_colors,
                mirror,
                transmission,
                ior,
            },
        )
}

/// A material that MTL holds whole (see `mtl::mtl_loses`): a mirror only
/// as `Ks` and not on glass, an `ior` only on glass.
fn mtl_material() -> impl Strategy<Value = Material> {
    material().prop_map(|m| {
        let glass = m.transmission != Vec3::ZERO;
        let mirror = if m.mirror == Vec3::ZERO || glass {
            Vec3::ZERO
        } else {
            m.specular
        };
        let ior = if glass { m.ior } else { 1.5 };
        Material { mirror, ior, ..m }
    })
}

fn orbit() -> impl Strategy<Value = Orbit> {
    (
        vec3(finite()),
        up_to(1e6),
        symmetric(1e6),
        symmetric(1e3),
        symmetric(1e6),
    )
        .prop_map(|(center, radius, height, speed, phase)| Orbit {
            center,
            radius,
            height,
            speed,
            phase,
        })
}

fn light() -> impl Strategy<Value = Light> {
    let kind = prop_oneof![
        direction().prop_map(|direction| LightKind::Directional { direction }),
        vec3(finite()).prop_map(|position| LightKind::Point { position }),
        (
            vec3(finite()),
            direction(),
            up_to(90.0),
            up_to(90.0),
            up_to(1e3)
        )
            .prop_map(|(position, direction, inner_deg, outer_deg, falloff)| {
                LightKind::Spot {
                    position,
                    direction,
                    inner_deg,
                    outer_deg,
                    falloff,
                }
            }),
    ];
    (
        any::<bool>(),
        color(),
        color(),
        vec3(up_to(f32::MAX)).prop_filter("some attenuation", |k| *k != Vec3::ZERO),
        kind,
        proptest::option::of(orbit()),
    )
        .prop_map(|(enabled, color, ambient, k, kind, orbit)| Light {
            enabled,
            color,
            ambient,
            kc: k.x,
            kl: k.y,
            kq: k.z,
            // Only point and spot lights may orbit.
            orbit: orbit.filter(|_| !matches!(kind, LightKind::Directional { .. })),
            kind,
        })
}

/// Any f32 in `[lo, hi]`, both positive.
fn between(lo: f32, hi: f32) -> impl Strategy<Value = f32> + Clone {
    (lo.to_bits()..=hi.to_bits()).prop_map(f32::from_bits)
}

/// A torus's radii as validation allows them: the tube from
/// `max(0.001, major / 1000)` to below the major radius.
fn torus_radii() -> impl Strategy<Value = (f32, f32)> {
    between(1e-3f32.next_up(), 1e6).prop_flat_map(|major| {
        let thinnest = (major / 1e3).max(1e-3);
        (Just(major), between(thinnest, major.next_down()))
    })
}

fn mesh() -> impl Strategy<Value = MeshSource> {
    prop_oneof![
        (1..=512u32).prop_map(|tessellation| MeshSource::Cube { tessellation }),
        (between(1e-3, 1e6), 1..=512u32)
            .prop_map(|(size, tessellation)| MeshSource::Plane { size, tessellation }),
        (2..=512u32).prop_map(|tessellation| MeshSource::Sphere { tessellation }),
        (torus_radii(), 3..=512u32).prop_map(|((major_radius, minor_radius), tessellation)| {
            MeshSource::Torus {
                major_radius,
                minor_radius,
                tessellation,
            }
        }),
        (
            any::<String>().prop_filter("a file name", |p| !p.is_empty()),
            prop_oneof![
                Just(Normals::default()),
                (between(0.0, 180.0), any::<bool>()).prop_map(|(crease_deg, recompute)| {
                    Normals {
                        crease_deg,
                        recompute,
                    }
                }),
            ],
        )
            .prop_map(|(path, normals)| MeshSource::Obj {
                path: path.into(),
                part: None,
                normals,
            }),
    ]
}

fn object() -> impl Strategy<Value = Object> {
    (
        any::<String>(),
        mesh(),
        vec3(finite()),
        vec3(finite()),
        vec3((1e-6f32.to_bits()..=1e6f32.to_bits()).prop_map(f32::from_bits)),
        material(),
    )
        .prop_map(
            |(name, mesh, translation, rotation_deg, scale, material)| Object {
                name,
                mesh,
                transform: Transform {
                    translation,
                    rotation_deg,
                    scale,
                },
                material,
            },
        )
}

fn camera() -> impl Strategy<Value = Camera> {
    (
        vec3(finite()),
        symmetric(1e6),
        symmetric(89.9),
        positive_up_to(f32::MAX),
        (1.0f32.to_bits()..=170.0f32.to_bits()).prop_map(f32::from_bits),
        ordered_pair(),
    )
        .prop_map(
            |(target, yaw_deg, pitch_deg, distance, fov_y_deg, (near, far))| Camera {
                target,
                yaw_deg,
                pitch_deg,
                distance,
                fov_y_deg,
                near,
                far,
            },
        )
}

fn scene() -> impl Strategy<Value = Scene> {
    (
        prop::collection::vec(object(), 1..=4),
        prop::collection::vec(light(), 0..=MAX_LIGHTS),
        camera(),
        prop::sample::select(ShadingMode::ALL.to_vec()),
        prop::sample::select(vec![SpecularModel::BlinnPhong, SpecularModel::Phong]),
        prop::sample::select(vec![OutputEncoding::Classic, OutputEncoding::Srgb]),
        color(),
        prop::sample::select(TermView::ALL.to_vec()),
        prop::option::of(prop::sample::select(Method::ALL.to_vec())),
    )
        .prop_map(
            |(
                objects,
                lights,
                camera,
                shading,
                specular_model,
                encoding,
                background,
                view,
                method,
            )| {
                Scene {
                    objects,
                    lights,
                    camera,
                    shading,
                    specular_model,
                    encoding,
                    background,
                    view,
                    method,
                }
            },
        )
}

fn reread(preset: &Preset) -> Result<Preset, PresetError> {
    let text = to_toml(preset).expect("a valid preset serializes");
    parse_preset_bytes(text.as_bytes(), Path::new("roundtrip.toml"))
}

proptest! {
    // No regression files: this is an integration test, and a failure
    // prints its smallest failing input.
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(10_000)
    })]

    #[test]
    fn a_random_valid_scene_reads_back_equal(scene in scene()) {
        prop_assert_eq!(scene.validate(), Ok(()));
        let preset = Preset::Scene(scene);
        prop_assert_eq!(reread(&preset).map_err(fail)?, preset);
    }

    #[test]
    fn a_random_valid_material_reads_back_equal(material in material()) {
        let preset = Preset::Material(material);
        prop_assert_eq!(reread(&preset).map_err(fail)?, preset);
    }

    #[test]
    fn a_material_exported_to_mtl_imports_equal(material in mtl_material(), name in "[A-Za-z0-9_.-]{1,16}") {
        prop_assert_eq!(mtl::mtl_loses(&material), None);
        let text = mtl::to_mtl(&name, &material);
        let back = mtl::parse_mtl(&text, Path::new("export.mtl")).map_err(fail)?;
        // MTL has no statement for the vertex color switch.
        let expected = Material { use_vertex_colors: false, ..material };
        prop_assert_eq!(back, vec![NamedMaterial { name, material: expected }]);
    }
}

fn fail(e: PresetError) -> TestCaseError {
    TestCaseError::fail(e.to_string())
}

proptest! {
    // Through real files: fewer cases, as each save syncs to disk.
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(64)
    })]

    #[test]
    fn a_random_valid_scene_saved_and_loaded_is_equal(mut scene in scene()) {
        // A model's path is written relative to the preset's folder where it
        // can be: here the models are in a folder of their own that no
        // preset is in, so their paths are written as they are.
        for object in &mut scene.objects {
            if let MeshSource::Obj { path, .. } = &mut object.mesh {
                *path = PathBuf::from(format!("/nonexistent/{}", path.display()));
            }
        }
        let folder = tempfile::tempdir().expect("temporary folder");
        let path = folder.path().join("scene.toml");
        let preset = Preset::Scene(scene);
        save_preset(&path, &preset).map_err(fail)?;
        prop_assert_eq!(load_preset(&path).map_err(fail)?, preset);
    }
}

// ---------------------------------------------------------------------------
// Corruption

/// A scene that uses every kind of table the format has.
fn rich_scene() -> Scene {
    let mut scene = Scene::default();
    scene.objects.push(Object {
        name: "Würfel «torus»".into(),
        mesh: MeshSource::Torus {
            major_radius: 1.0,
            minor_radius: 0.25,
            tessellation: 24,
        },
        transform: Transform {
            translation: Vec3::new(2.0, 0.25, -1.5),
            rotation_deg: Vec3::new(90.0, 0.0, 12.5),
            scale: Vec3::splat(0.75),
        },
        material: Material {
            emissive: Vec3::new(0.1, 0.0, 0.0),
            use_vertex_colors: true,
            ..Material::default()
        },
    });
    let mut spot = Light::spot(Vec3::new(1.0, 4.0, 1.0), -Vec3::Y, 10.0, 25.0, Vec3::ONE);
    spot.kq = 0.01;
    scene.lights.push(spot);
    scene.lights.push(Light::directional(
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::splat(0.3),
    ));
    scene.shading = ShadingMode::Phong;
    scene
}

fn line_count(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count() + 1
}

/// Every error found in a file's contents names a line within it.
fn assert_located(error: &PresetError, bytes: &[u8], what: &str) {
    let line = error
        .line()
        .unwrap_or_else(|| panic!("{what}: no line in `{error}`"));
    assert!(
        (1..=line_count(bytes)).contains(&line),
        "{what}: line {line} outside the file: {error}"
    );
}

#[test]
fn a_preset_cut_short_anywhere_is_refused() {
    let preset = Preset::Scene(rich_scene());
    let text = to_toml(&preset).expect("serializes");
    let bytes = text.as_bytes();
    let complete = text.trim_end().len();
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    for cut in 0..=bytes.len() {
        let prefix = &bytes[..cut];
        match parse_preset_bytes(prefix, Path::new("cut.toml")) {
            // Only the trailing newline may go: the header is the last line.
            Ok(loaded) => {
                assert!(cut >= complete, "cut at {cut} of {} loaded", bytes.len());
                assert_eq!(loaded, preset);
            }
            Err(error) => {
                assert!(cut < complete, "the whole file was refused: {error}");
                assert_located(&error, prefix, &format!("cut at {cut}"));
                let kind = match error.kind() {
                    PresetErrorKind::Empty => "empty",
                    PresetErrorKind::MissingHeader => "no [shadelab]",
                    PresetErrorKind::Syntax(_) => "syntax",
                    PresetErrorKind::Read(ReadFailure::InvalidUtf8 { .. }) => "utf-8",
                    PresetErrorKind::MissingVersion | PresetErrorKind::MissingKind => {
                        "header incomplete"
                    }
                    PresetErrorKind::HeaderNotTable => "header not a table",
                    other => panic!("cut at {cut}: unexpected {other:?}: {error}"),
                };
                *kinds.entry(kind).or_default() += 1;
            }
        }
    }
    println!("{} cuts: {kinds:?}", bytes.len() + 1);
    // The cuts inside the comment lines leave an empty file.
    assert!(kinds["empty"] > 0 && kinds["no [shadelab]"] > 0 && kinds["utf-8"] > 0);
}

/// splitmix64: a fixed seed gives the same corruptions on every run.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// The leaves of a preset as TOML values, by path.
fn leaves(preset: &Preset) -> BTreeMap<String, String> {
    fn walk(path: String, value: &toml::Value, out: &mut BTreeMap<String, String>) {
        match value {
            toml::Value::Table(table) => {
                for (key, value) in table {
                    walk(format!("{path}.{key}"), value, out);
                }
            }
            toml::Value::Array(array) => {
                for (i, value) in array.iter().enumerate() {
                    walk(format!("{path}[{i}]"), value, out);
                }
            }
            leaf => {
                out.insert(path, leaf.to_string());
            }
        }
    }
    let Preset::Scene(scene) = preset else {
        panic!("a scene");
    };
    let mut out = BTreeMap::new();
    walk(
        String::new(),
        &toml::Value::try_from(scene).expect("serializes"),
        &mut out,
    );
    out
}

#[test]
fn a_preset_with_a_flipped_byte_is_refused_or_changed_in_one_value_only() {
    let preset = Preset::Scene(rich_scene());
    let text = to_toml(&preset).expect("serializes");
    let original = leaves(&preset);
    let mut random = Random(0x5eed_f11b);
    let (mut refused, mut unchanged, mut one_value) = (0, 0, 0);
    for case in 0..4000 {
        let mut bytes = text.clone().into_bytes();
        let at = random.below(bytes.len() as u64) as usize;
        let old = bytes[at];
        bytes[at] = (old as u64 + 1 + random.below(255)) as u8;
        let what = format!(
            "case {case}: byte {at} {:?} -> {:?}",
            old as char, bytes[at] as char
        );
        match parse_preset_bytes(&bytes, Path::new("flipped.toml")) {
            Err(error) => {
                assert_located(&error, &bytes, &what);
                refused += 1;
            }
            Ok(loaded) if loaded == preset => unchanged += 1,
            Ok(loaded) => {
                // TOML cannot see a digit or a letter of a name change, nor a
                // `#` that turns the rest of a line into a comment (that one
                // value then takes its default): exactly one value differs.
                let now = leaves(&loaded);
                let changed: Vec<_> = now
                    .iter()
                    .filter(|(path, value)| original.get(*path) != Some(*value))
                    .map(|(path, _)| path)
                    .chain(original.keys().filter(|path| !now.contains_key(*path)))
                    .collect();
                assert_eq!(changed.len(), 1, "{what}: {changed:?}");
                assert_ne!(loaded, Preset::Scene(Scene::default()), "{what}");
                one_value += 1;
            }
        }
    }
    println!(
        "4000 flips: {refused} refused, {unchanged} without effect, {one_value} changed one value"
    );
    assert!(refused > 3000, "{refused}");
}

// ---------------------------------------------------------------------------
// Crash safety: a child process saves in a loop and is killed at random.

const CHILD: &str = "SHADELAB_PRESET_CRASH_CHILD";
const SAVING: &str = "crash child: saving";

fn crash_presets() -> (Preset, Preset) {
    let a = rich_scene();
    let mut b = Scene::default();
    b.objects[SUBJECT].name = "the other preset".into();
    b.lights.truncate(1);
    (Preset::Scene(a), Preset::Scene(b))
}

/// The child: saves A and B in turn over the file `$SHADELAB_PRESET_CRASH_CHILD`
/// until it is killed. Without the variable it does nothing.
#[test]
#[ignore = "run by saves_survive_sigkill as its child process"]
fn crash_child() {
    let Some(path) = std::env::var_os(CHILD) else {
        return;
    };
    let path = PathBuf::from(path);
    let (a, b) = crash_presets();
    for i in 0u64.. {
        save_preset(&path, if i % 2 == 0 { &a } else { &b }).expect("save");
        if i == 0 {
            println!("{SAVING}");
        }
    }
}

#[test]
fn saves_survive_sigkill() {
    const KILLS: usize = 250;
    let started = Instant::now();
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("scene.toml");
    let backup = folder.path().join("scene.toml.bak");
    let (a, b) = crash_presets();
    save_preset(&path, &b).expect("first save");
    let exe = std::env::current_exe().expect("the test binary");
    let mut random = Random(0xdead_10cc);
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    for kill in 0..KILLS {
        let mut child = Command::new(&exe)
            .args(["--exact", "crash_child", "--ignored", "--nocapture"])
            .args(["--test-threads", "1"])
            .env(CHILD, &path)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("child starts");
        // Wait until it has saved once, then kill it at a random moment of
        // the saves that follow (each takes about a millisecond).
        let mut stdout = BufReader::new(child.stdout.take().expect("piped"));
        let mut line = String::new();
        while !line.contains(SAVING) {
            line.clear();
            let read = stdout.read_line(&mut line).expect("child output");
            assert!(read > 0, "the child ended before saving");
        }
        std::thread::sleep(Duration::from_micros(random.below(4000)));
        child.kill().expect("SIGKILL");
        child.wait().expect("child reaped");

        for (file, name) in [(&path, "file"), (&backup, "backup")] {
            let loaded = load_preset(file)
                .unwrap_or_else(|e| panic!("after kill {kill} the {name} does not load: {e}"));
            let which = if loaded == a {
                "A"
            } else if loaded == b {
                "B"
            } else {
                panic!("after kill {kill} the {name} is neither preset");
            };
            *seen
                .entry(if name == "file" { which } else { "backup" })
                .or_default() += 1;
        }
    }
    let leftovers = fs::read_dir(folder.path())
        .expect("folder")
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        })
        .count();
    println!(
        "{KILLS} kills in {:.1} s: file held {seen:?}; {leftovers} temporary files left by kills mid-save",
        started.elapsed().as_secs_f64()
    );
    assert!(seen["A"] > 0 && seen["B"] > 0, "{seen:?}");
    save_preset(&path, &a).expect("a save after the kills");
    assert_eq!(
        temporary_files(folder.path()),
        Vec::<String>::new(),
        "the next save removes what the killed ones left"
    );
}

// ---------------------------------------------------------------------------
// Atomic save

fn temporary_files(folder: &Path) -> Vec<String> {
    fs::read_dir(folder)
        .expect("folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".tmp"))
        .collect()
}

#[test]
fn saving_keeps_the_previous_file_as_bak() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("look.toml");
    let backup = folder.path().join("look.toml.bak");
    let first = Preset::Material(Material::default());
    let second = Preset::Material(Material {
        shininess: 90.0,
        ..Material::default()
    });
    let third = Preset::Scene(Scene::default());

    save_preset(&path, &first).expect("save");
    assert!(!backup.exists(), "nothing to back up on the first save");
    let first_bytes = fs::read(&path).expect("saved");

    save_preset(&path, &second).expect("save over it");
    assert_eq!(fs::read(&backup).expect("backup"), first_bytes);
    assert_eq!(load_preset(&path).expect("loads"), second);
    let second_bytes = fs::read(&path).expect("saved");

    save_preset(&path, &third).expect("save again");
    assert_eq!(fs::read(&backup).expect("backup"), second_bytes);
    assert_eq!(load_preset(&path).expect("loads"), third);
    assert_eq!(temporary_files(folder.path()), Vec::<String>::new());
}

#[test]
fn saving_an_invalid_preset_leaves_the_file_untouched() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("scene.toml");
    save_preset(&path, &Preset::Scene(Scene::default())).expect("save");
    let before = fs::read(&path).expect("saved");

    let mut invalid = Scene::default();
    invalid.lights[1].kc = -1.0;
    let error = save_preset(&path, &Preset::Scene(invalid)).expect_err("invalid");
    assert!(
        matches!(error.kind(), PresetErrorKind::Invalid(e) if e.field == "lights[1].kc"),
        "{error}"
    );
    assert!(error.to_string().starts_with(&format!(
        "{}: lights[1].kc = -1.0: must be a number from 0",
        path.display()
    )));
    assert_eq!(fs::read(&path).expect("still there"), before);
    assert!(!folder.path().join("scene.toml.bak").exists());
    assert_eq!(temporary_files(folder.path()), Vec::<String>::new());

    let error = save_preset(folder.path(), &Preset::Scene(Scene::default()))
        .expect_err("a folder is not a file");
    assert!(
        matches!(
            error.kind(),
            PresetErrorKind::Read(ReadFailure::IsDirectory)
        ),
        "{error}"
    );
}

#[cfg(unix)]
#[test]
fn saving_keeps_permissions_and_symbolic_links() {
    use std::os::unix::fs::PermissionsExt;

    let folder = tempfile::tempdir().expect("temporary folder");
    let real = folder.path().join("real.toml");
    let link = folder.path().join("link.toml");
    save_preset(&real, &Preset::Material(Material::default())).expect("save");
    fs::set_permissions(&real, fs::Permissions::from_mode(0o600)).expect("chmod");
    std::os::unix::fs::symlink(&real, &link).expect("symlink");

    let new = Preset::Material(Material {
        shininess: 7.0,
        ..Material::default()
    });
    save_preset(&link, &new).expect("save through the link");
    assert!(fs::symlink_metadata(&link).expect("link").is_symlink());
    assert_eq!(load_preset(&real).expect("loads"), new);
    assert!(folder.path().join("real.toml.bak").exists());
    let mode = fs::metadata(&real).expect("real").permissions().mode();
    assert_eq!(mode & 0o777, 0o600);
}

// ---------------------------------------------------------------------------
// Loading

#[test]
fn only_regular_files_of_sane_size_are_read() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let missing = load_preset(&folder.path().join("none.toml")).expect_err("missing");
    assert!(
        matches!(missing.kind(), PresetErrorKind::Read(ReadFailure::NotFound)),
        "{missing}"
    );
    let folder_error = load_preset(folder.path()).expect_err("a folder");
    assert!(matches!(
        folder_error.kind(),
        PresetErrorKind::Read(ReadFailure::IsDirectory)
    ));
    #[cfg(unix)]
    {
        let device = load_preset(Path::new("/dev/zero")).expect_err("a device");
        assert!(matches!(
            device.kind(),
            PresetErrorKind::Read(ReadFailure::NotRegularFile)
        ));
    }
    let huge = folder.path().join("huge.toml");
    fs::File::create(&huge)
        .and_then(|f| f.set_len(preset::MAX_PRESET_BYTES + 1))
        .expect("sparse file");
    let error = load_preset(&huge).expect_err("too large");
    assert_eq!(
        error.to_string(),
        format!("{}: the file is over the 1 MiB limit", huge.display())
    );
}

#[test]
fn errors_read_file_line_column() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("bad.toml");
    fs::write(
        &path,
        "[material]\ndiffuse = [0.5, 0.5, 0.5]\nshininess = -2\n\n\
         [shadelab]\nkind = \"material\"\nversion = 1\n",
    )
    .expect("written");
    let error = load_preset(&path).expect_err("negative shininess");
    assert_eq!(
        error.to_string(),
        format!(
            "{}:3:1: material.shininess = -2.0: must be a number from 0 to 1000000",
            path.display()
        )
    );
    fs::write(&path, "[shadelab]\nkind = \"scene\"\nversion = 4\n").expect("written");
    let error = load_preset(&path).expect_err("newer");
    assert_eq!(
        error.to_string(),
        format!(
            "{}:3:11: made by a newer shadelab: preset version 4, but this shadelab reads \
             versions 1 to 3 (update shadelab to open it)",
            path.display()
        )
    );
}

// ---------------------------------------------------------------------------
// The built-in library

fn presets_folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("presets")
}

/// `presets/lecture-scene.toml` is `Scene::default()`. After the default
/// changes, `UPDATE_PRESETS=1 cargo test --test presets lecture` rewrites
/// it, keeping its opening comment.
#[test]
fn the_lecture_preset_is_the_default_scene() {
    let path = presets_folder().join("lecture-scene.toml");
    let expected = Preset::Scene(Scene::default());
    if std::env::var_os("UPDATE_PRESETS").is_some() {
        let old = fs::read_to_string(&path).unwrap_or_default();
        let comment: String = old
            .lines()
            .take_while(|line| line.starts_with('#'))
            .map(|line| format!("{line}\n"))
            .collect();
        let generated = to_toml(&expected).expect("serializes");
        let (_, body) = generated
            .split_once("\n\n")
            .expect("a comment, then the body");
        fs::write(&path, format!("{comment}\n{body}")).expect("rewritten");
    }
    assert_eq!(
        load_preset(&path).unwrap_or_else(|e| panic!("{e}")),
        expected,
        "the default scene changed: rewrite the preset with \
         `UPDATE_PRESETS=1 cargo test --test presets lecture`"
    );
}

#[test]
fn every_builtin_preset_loads_validates_and_reads_back() {
    let builtins = builtin_presets();
    let mut files: Vec<_> = fs::read_dir(presets_folder())
        .expect("presets/")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert_eq!(
        files.len(),
        builtins.len(),
        "every file in presets/ is built in"
    );
    for file in &files {
        let preset = load_preset(file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(preset.validate(), Ok(()));
        assert!(
            builtins.iter().any(|(_, p)| *p == preset),
            "{} is not among the built-in presets",
            file.display()
        );
        assert_eq!(reread(&preset).expect("reads back"), preset);
    }
    let mut names: Vec<_> = builtins.iter().map(|(name, _)| *name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), builtins.len(), "names are distinct");
    assert_eq!(
        builtins[0],
        ("Lecture scene", Preset::Scene(Scene::default()))
    );
    let materials = builtins
        .iter()
        .filter(|(_, p)| matches!(p, Preset::Material(_)))
        .count();
    assert_eq!(materials, 24);
}

#[test]
fn builtin_materials_have_the_published_coefficients() {
    let builtins: BTreeMap<_, _> = builtin_presets().into_iter().collect();
    let material = |name: &str| match &builtins[name] {
        Preset::Material(m) => m.clone(),
        Preset::Scene(_) => panic!("{name} is a material"),
    };
    assert_eq!(
        material("Emerald"),
        Material {
            ambient: Vec3::new(0.0215, 0.1745, 0.0215),
            diffuse: Vec3::new(0.07568, 0.61424, 0.07568),
            specular: Vec3::new(0.633, 0.727811, 0.633),
            emissive: Vec3::ZERO,
            shininess: 76.8,
            use_vertex_colors: false,
            ..Material::default()
        }
    );
    assert_eq!(material("Brass").shininess, 0.217_948_72 * 128.0);
    assert_eq!(material("Pearl").shininess, 0.088 * 128.0);
    assert_eq!(material("Cyan plastic").shininess, 32.0);
    assert_eq!(material("Yellow rubber").shininess, 10.0);
    assert_eq!(
        material("Yellow rubber").specular,
        Vec3::new(0.7, 0.7, 0.04)
    );
}

#[test]
fn every_builtin_preset_renders_like_the_reference() {
    const SIZE: u32 = 128;
    let mut renderer = common::vulkan_renderer();
    println!("adapter: {}", renderer.adapter_description());
    for (name, preset) in builtin_presets() {
        let scene = match preset {
            Preset::Scene(scene) => scene,
            Preset::Material(material) => {
                let mut scene = Scene::default();
                scene.objects[SUBJECT].material = material;
                scene
            }
        };
        let gpu = common::gpu_rgba8(&mut renderer, &scene, SIZE);
        let reference = common::cpu(&scene, SIZE);
        let c = common::compare(&gpu, &reference, 2);
        let agreeing = 1.0 - c.mismatched as f64 / c.pixels as f64;
        println!(
            "{name}: {:.3}% within 2/255, {} off, max difference {}",
            agreeing * 100.0,
            c.mismatched,
            c.max_difference
        );
        assert!(
            agreeing >= 0.999,
            "{name}: only {:.3}% agree",
            agreeing * 100.0
        );
        assert!(
            c.mismatched_interior.is_empty(),
            "{name}: pixels off inside triangles: {:?}",
            &c.mismatched_interior[..c.mismatched_interior.len().min(10)]
        );
    }
}

#[test]
fn the_documented_examples_load() {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/presets.md");
    let text = fs::read_to_string(&docs).expect("docs/presets.md");
    let examples: Vec<_> = text
        .split("```toml\n")
        .skip(1)
        .filter_map(|block| block.split_once("```").map(|(toml, _)| toml))
        .collect();
    assert_eq!(examples.len(), 3);
    let scene = parse_preset_bytes(examples[0].as_bytes(), &docs).unwrap_or_else(|e| panic!("{e}"));
    let Preset::Scene(scene) = scene else {
        panic!("the first example is a scene");
    };
    assert_eq!((scene.objects.len(), scene.lights.len()), (2, 3));
    assert!(matches!(
        parse_preset_bytes(examples[1].as_bytes(), &docs),
        Ok(Preset::Material(_))
    ));
    // The global methods' glass, a version 2 material.
    match parse_preset_bytes(examples[2].as_bytes(), &docs) {
        Ok(Preset::Material(glass)) => {
            assert_eq!((glass.transmission, glass.ior), (Vec3::ONE, 1.5));
        }
        other => panic!("the third example is a material: {other:?}"),
    }

    let readme = Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let text = fs::read_to_string(&readme).expect("README.md");
    let example = text
        .split("```toml\n")
        .nth(1)
        .and_then(|block| block.split_once("```"))
        .map(|(toml, _)| toml)
        .expect("the README has a TOML example");
    match parse_preset_bytes(example.as_bytes(), &readme) {
        Ok(Preset::Scene(scene)) => assert_eq!((scene.objects.len(), scene.lights.len()), (2, 2)),
        other => panic!("the README's example is a scene: {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// MTL

const BLENDER_MTL: &str = "# Blender MTL File: 'None'
# Material Count: 1

newmtl Material
Ns 250.000000
Ka 1.000000 1.000000 1.000000
Kd 0.800000 0.800000 0.800000
Ks 0.500000 0.500000 0.500000
Ke 0.000000 0.000000 0.000000
Ni 1.450000
d 1.000000
illum 2
";

#[test]
fn a_blender_mtl_imports() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("blender.mtl");
    fs::write(&path, BLENDER_MTL).expect("written");
    let materials = mtl::load_mtl(&path).expect("imports");
    assert_eq!(
        materials,
        vec![NamedMaterial {
            name: "Material".into(),
            material: Material {
                ambient: Vec3::ONE,
                diffuse: Vec3::splat(0.8),
                specular: Vec3::splat(0.5),
                emissive: Vec3::ZERO,
                shininess: 250.0,
                use_vertex_colors: false,
                ..Material::default()
            },
        }]
    );
}

#[test]
fn mtl_export_saves_atomically_and_imports_back() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("gold.mtl");
    let builtins: BTreeMap<_, _> = builtin_presets().into_iter().collect();
    let Preset::Material(gold) = builtins["Gold"].clone() else {
        panic!("gold is a material");
    };
    mtl::save_mtl(&path, "gold", &gold).expect("exports");
    mtl::save_mtl(&path, "gold", &gold).expect("exports again");
    assert!(folder.path().join("gold.mtl.bak").exists());
    let back = mtl::load_mtl(&path).expect("imports");
    assert_eq!(
        back,
        vec![NamedMaterial {
            name: "gold".into(),
            material: gold
        }]
    );
    let error = mtl::save_mtl(
        &path,
        "bad",
        &Material {
            shininess: f32::NAN,
            ..Material::default()
        },
    )
    .expect_err("invalid");
    assert!(
        matches!(error.kind(), PresetErrorKind::Invalid(_)),
        "{error}"
    );
}

// ---------------------------------------------------------------------------
// PNG with an embedded preset

fn gradient(width: u32, height: u32) -> image::RgbaImage {
    image::RgbaImage::from_fn(width, height, |x, y| {
        image::Rgba([(x * 8) as u8, (y * 8) as u8, 128, 255])
    })
}

#[test]
fn a_png_with_an_embedded_preset_restores_it() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("shot.png");
    let preset = Preset::Scene(rich_scene());
    let image = gradient(24, 16);
    save_png_with_preset(&path, &image, &preset).expect("saves");
    // An ordinary PNG to everything else.
    let decoded = image::open(&path).expect("decodes").into_rgba8();
    assert_eq!(decoded, image);
    assert_eq!(load_preset(&path).expect("restores"), preset);
    let bytes = fs::read(&path).expect("read");
    assert_eq!(parse_preset_bytes(&bytes, &path).expect("restores"), preset);
    // Saved over: the previous screenshot is kept.
    save_png_with_preset(&path, &image, &Preset::Scene(Scene::default())).expect("saves");
    assert_eq!(
        fs::read(folder.path().join("shot.png.bak")).expect("bak"),
        bytes
    );
}

#[test]
fn a_png_without_a_preset_or_cut_short_is_a_clear_error() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("plain.png");
    gradient(8, 8).save(&path).expect("plain PNG");
    let error = load_preset(&path).expect_err("no preset");
    assert_eq!(
        error.to_string(),
        format!(
            "{}: the PNG holds no shadelab preset (no `shadelab-preset` text chunk)",
            path.display()
        )
    );

    let shot = folder.path().join("shot.png");
    save_png_with_preset(&shot, &gradient(8, 8), &Preset::Scene(Scene::default())).expect("saves");
    let bytes = fs::read(&shot).expect("read");
    for cut in [8, 20, 40, 100, bytes.len() / 2] {
        let error = parse_preset_bytes(&bytes[..cut], &shot).expect_err("cut short");
        assert!(
            matches!(
                error.kind(),
                PresetErrorKind::Png(_) | PresetErrorKind::NoPresetInPng
            ),
            "cut at {cut}: {error}"
        );
    }
}

#[test]
fn an_invalid_preset_is_not_embedded() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("shot.png");
    let mut scene = Scene::default();
    scene.camera.fov_y_deg = 0.0;
    let error =
        save_png_with_preset(&path, &gradient(4, 4), &Preset::Scene(scene)).expect_err("invalid");
    assert!(
        matches!(error.kind(), PresetErrorKind::Invalid(_)),
        "{error}"
    );
    assert!(!path.exists());
}

#[test]
fn shapes_the_mesh_builder_cannot_build_are_refused_where_they_are_written() {
    // Each of these loaded before and crashed the mesh builder (issue 11).
    let cases = [
        (
            "mesh = { type = \"plane\", size = 1e-6, tessellation = 1 }",
            "objects[0].mesh.size = 1e-6: must be a number from 0.001 to 1000000",
        ),
        (
            "mesh = { type = \"torus\", major_radius = 1e-20, minor_radius = 1e-21, tessellation = 3 }",
            "objects[0].mesh.major_radius = 1e-20: must be a number from 0.001 to 1000000",
        ),
        (
            "mesh = { type = \"torus\", major_radius = 3e38, minor_radius = 1e38, tessellation = 3 }",
            "objects[0].mesh.major_radius = 3e38: must be a number from 0.001 to 1000000",
        ),
        (
            "mesh = { type = \"torus\", major_radius = 1000, minor_radius = 0.5, tessellation = 3 }",
            "objects[0].mesh.minor_radius = 0.5: must be from major_radius / 1000 (and at least \
             0.001) to below major_radius: here from 1 to below 1000",
        ),
    ];
    for (mesh, message) in cases {
        let text = format!(
            "[[objects]]\nname = \"o\"\n{mesh}\n\n[shadelab]\nkind = \"scene\"\nversion = 1\n"
        );
        let error = parse_preset_bytes(text.as_bytes(), Path::new("p.toml")).expect_err(mesh);
        let field = message
            .split(" = ")
            .next()
            .and_then(|f| f.rsplit('.').next());
        let column = mesh.find(field.expect("a field")).expect("written") + 1;
        assert_eq!(error.to_string(), format!("p.toml:3:{column}: {message}"));
    }
}
