//! The resource budgets of issue 11, each fed a file just over it: a clean
//! error (or, for a material library, a clean warning) naming the file, the
//! line where there is one, and the budget, in bounded time and memory.
//!
//! Each case runs in a child process (this test binary again, selected by
//! an environment variable), so that its peak resident memory (`VmHWM` in
//! `/proc/self/status`) is its own; the child's address space is capped, so
//! that a regression fails the test instead of exhausting the machine.

use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use shadelab::mesh::{MAX_LIBRARY_MATERIALS, MAX_MTL_BYTES, SceneMeshes, load_obj};
use shadelab::scene::preset::{MAX_PRESET_BYTES, Preset, load_preset, save_png_with_preset};
use shadelab::scene::validate::MAX_SCENE_TRIANGLES;
use shadelab::scene::{MeshSource, Object, Scene};

const CASE: &str = "SHADELAB_BUDGET_CASE";
const FOLDER: &str = "SHADELAB_BUDGET_FOLDER";
/// Generous bounds: the fixed code stays far below them, the code before
/// issue 11 went far past (gigabytes, tens of seconds).
const MEMORY_LIMIT_MB: f64 = 300.0;
const TIME_LIMIT: Duration = Duration::from_secs(20);
/// The child's address space: beyond the memory limit, below the machine.
const ADDRESS_SPACE_KB: u64 = 4 << 20;

/// What a child reported: its outcome line and its peak resident memory.
#[derive(Debug)]
struct Measured {
    outcome: String,
    peak_mb: f64,
}

/// Runs `case` on the files in `folder` in a child process and checks the
/// bounds.
fn measure(case: &str, folder: &Path) -> Measured {
    let exe = env::current_exe().expect("the test binary");
    let started = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {ADDRESS_SPACE_KB} && exec \"$0\" \"$@\""
        ))
        .arg(&exe)
        .args(["--exact", "budget_child", "--ignored", "--nocapture"])
        .args(["--test-threads", "1"])
        .env(CASE, case)
        .env(FOLDER, folder)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("child starts");
    while child.try_wait().expect("child status").is_none() {
        if started.elapsed() > TIME_LIMIT {
            child.kill().expect("kill");
            child.wait().expect("reaped");
            panic!("{case}: still running after {TIME_LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let seconds = started.elapsed().as_secs_f64();
    let output = child.wait_with_output().expect("child output");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let field = |name: &str| {
        stdout
            .lines()
            // The harness may print the test's name first on the same line.
            .find_map(|l| l.split_once(name).map(|(_, rest)| rest))
            .unwrap_or_else(|| {
                panic!(
                    "{case}: the child did not report {name:?} (killed for memory?)\n{stdout}\n{}",
                    String::from_utf8_lossy(&output.stderr)
                )
            })
            .to_owned()
    };
    let measured = Measured {
        outcome: field("OUTCOME "),
        peak_mb: field("PEAK_KB ").trim().parse::<f64>().expect("a number") / 1024.0,
    };
    println!("{case}: {seconds:.2} s, {measured:?}");
    assert!(
        measured.peak_mb < MEMORY_LIMIT_MB,
        "{case}: peak {:.0} MB",
        measured.peak_mb
    );
    measured
}

/// The child: runs the case its environment names. Without it, nothing.
#[test]
#[ignore = "run by the budget tests as their child process"]
fn budget_child() {
    let (Ok(case), Some(folder)) = (env::var(CASE), env::var_os(FOLDER)) else {
        return;
    };
    let folder = PathBuf::from(folder);
    let outcome = match case.as_str() {
        "preset" => open_scene(&folder.join("scene.toml")),
        "png" => open_scene(&folder.join("scene.png")),
        "obj" => open_model(&folder.join("model.obj")),
        "scene with obj" => {
            let mut scene = scene_of(near_budget());
            scene
                .objects
                .push(object(MeshSource::obj(folder.join("model.obj"), None)));
            outcome_of_build(&scene)
        }
        other => panic!("unknown case {other}"),
    };
    println!("OUTCOME {}", outcome.replace('\n', " | "));
    let status = fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let peak = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .expect("VmHWM");
    println!("PEAK_KB {}", peak.trim().trim_end_matches("kB").trim());
}

/// What `shadelab render --preset` does: load, then build the meshes.
fn open_scene(path: &Path) -> String {
    match load_preset(path) {
        Ok(Preset::Scene(scene)) => outcome_of_build(&scene),
        Ok(Preset::Material(_)) => "a material".to_owned(),
        Err(e) => format!("error: {e}"),
    }
}

fn outcome_of_build(scene: &Scene) -> String {
    match SceneMeshes::build(scene) {
        Ok(meshes) => format!("built {} triangles", meshes.triangle_count()),
        Err(e) => format!("error: {e}"),
    }
}

fn open_model(path: &Path) -> String {
    match load_obj(path) {
        Ok(loaded) => {
            let warnings: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
            let largest = loaded.parts.iter().map(|p| p.mesh.positions.len()).max();
            format!(
                "loaded {} triangles, {} parts (the largest with {largest:?} vertices), \
                 warnings: {warnings:?}",
                loaded.mesh.triangle_count(),
                loaded.parts.len(),
            )
        }
        Err(e) => format!("error: {e}"),
    }
}

fn object(mesh: MeshSource) -> Object {
    Object {
        name: "object".to_owned(),
        mesh,
        transform: Default::default(),
        material: Default::default(),
    }
}

fn scene_of(meshes: Vec<MeshSource>) -> Scene {
    Scene {
        objects: meshes.into_iter().map(object).collect(),
        ..Scene::default()
    }
}

/// Six cubes and a sphere at the finest tessellation: 19,920,896 triangles,
/// 79,104 short of the budget.
fn near_budget() -> Vec<MeshSource> {
    let mut meshes = vec![MeshSource::Cube { tessellation: 512 }; 6];
    meshes.push(MeshSource::Sphere { tessellation: 512 });
    meshes
}
const NEAR_BUDGET_LEFT: u64 = 79_104;

/// A preset that toml parses into one value per 2 bytes, each 78 arrays
/// deep (toml allows 80): `bytes` long, give or take a few.
fn nested_preset(bytes: u64) -> String {
    const DEPTH: usize = 78;
    let header = "\n[shadelab]\nkind = \"scene\"\nversion = 1\n";
    let frame = "x = ".len() + 2 * DEPTH + header.len();
    let elements = (bytes as usize).saturating_sub(frame) / 2;
    let mut text = String::with_capacity(bytes as usize + 2);
    text.push_str("x = ");
    text.push_str(&"[".repeat(DEPTH));
    text.push_str(&"0,".repeat(elements));
    text.push_str(&"]".repeat(DEPTH));
    text.push_str(header);
    text
}

#[test]
fn a_preset_over_the_size_cap_is_refused_before_it_is_parsed() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("scene.toml");
    let expected = format!(
        "error: {}: the file is over the {} MiB limit",
        path.display(),
        MAX_PRESET_BYTES >> 20
    );
    // Just over the cap, and the 16 MiB of issue 11 (5.2 GB and 20 s before).
    for size in [MAX_PRESET_BYTES + 1, 16 << 20] {
        let text = nested_preset(size);
        assert!(text.len() as u64 > MAX_PRESET_BYTES);
        fs::write(&path, text).expect("written");
        assert_eq!(measure("preset", folder.path()).outcome, expected);
    }
}

/// A preset whose values each have a long path: `depth` tables of keys
/// `key_length` long, holding one-digit values up to `bytes`.
fn long_paths_preset(bytes: u64, depth: usize, key_length: usize) -> String {
    let keys: Vec<String> = (0..depth).map(|i| format!("{i:0key_length$}")).collect();
    let mut text = format!("[{}]\n", keys.join("."));
    let header = "\n[shadelab]\nkind = \"scene\"\nversion = 1\n";
    let mut i = 0;
    while (text.len() + header.len() + 16) as u64 <= bytes {
        let _ = writeln!(text, "v{i} = 0");
        i += 1;
    }
    text.push_str(header);
    text
}

#[test]
fn presets_under_the_cap_are_located_in_bounded_memory() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("scene.toml");
    // Half a million values 78 arrays deep: the most values a preset can
    // hold, at ~90 bytes each in toml's tree.
    let nested = nested_preset(MAX_PRESET_BYTES - 64);
    // 90,000 values whose paths are 8 KB each: 700 MB of paths, were they
    // built for every value rather than for the one in the error.
    let long_paths = long_paths_preset(MAX_PRESET_BYTES, 40, 200);
    for (text, error, memory_mb) in [
        (nested, "1:1: unknown field `x`", MEMORY_LIMIT_MB),
        (long_paths, "1:2: unknown field `0000", 100.0),
    ] {
        assert!(text.len() as u64 <= MAX_PRESET_BYTES);
        fs::write(&path, text).expect("written");
        let measured = measure("preset", folder.path());
        let expected = format!("error: {}:{error}", path.display());
        assert!(measured.outcome.starts_with(&expected), "{measured:?}");
        assert!(measured.peak_mb < memory_mb, "{measured:?}");
    }
}

#[test]
fn a_png_with_a_preset_over_the_size_cap_is_refused() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("scene.png");
    // A valid preset padded with a comment to 16 MiB.
    let mut text =
        shadelab::scene::preset::to_toml(&Preset::Scene(Scene::default())).expect("serializable");
    text.insert_str(0, &format!("#{}\n", "x".repeat(16 << 20)));
    let image = image::RgbaImage::new(2, 2);
    write_png_with_text(&path, &image, &text);
    let measured = measure("png", folder.path());
    assert_eq!(
        measured.outcome,
        format!(
            "error: {}: the preset is {} bytes, over the limit of 1 MiB for a preset \
             (real presets are a few KiB)",
            path.display(),
            text.len()
        )
    );
    // The same preset small enough is embedded and opens.
    save_png_with_preset(&path, &image, &Preset::Scene(Scene::default())).expect("saved");
    assert!(measure("png", folder.path()).outcome.starts_with("built "));
}

/// A PNG holding `text` as its preset, as a tool other than shadelab may write it.
fn write_png_with_text(path: &Path, image: &image::RgbaImage, text: &str) {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, image.width(), image.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .add_itxt_chunk(
            shadelab::scene::preset::PNG_KEYWORD.to_owned(),
            text.to_owned(),
        )
        .expect("text chunk");
    let mut writer = encoder.write_header().expect("header");
    writer.write_image_data(image.as_raw()).expect("image");
    writer.finish().expect("finished");
    fs::write(path, bytes).expect("written");
}

#[test]
fn a_scene_over_the_triangle_budget_is_refused_before_any_mesh_is_built() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("scene.toml");
    // 19,920,896 + 2 × 199² = 20,000,098 triangles: 98 too many.
    let mut text = String::new();
    let mut meshes = vec!["type = \"cube\", tessellation = 512"; 6];
    meshes.push("type = \"sphere\", tessellation = 512");
    meshes.push("type = \"plane\", size = 12.0, tessellation = 199");
    for mesh in meshes {
        let _ = writeln!(text, "[[objects]]\nname = \"o\"\nmesh = {{ {mesh} }}");
    }
    text.push_str("\n[shadelab]\nkind = \"scene\"\nversion = 1\n");
    fs::write(&path, &text).expect("written");
    let column = text
        .lines()
        .nth(23)
        .and_then(|l| l.find("tessellation = 199"));
    let measured = measure("preset", folder.path());
    assert_eq!(
        measured.outcome,
        format!(
            "error: {}:24:{}: objects[7].mesh.tessellation = 199: brings the scene to \
             20000098 triangles, over its budget of {MAX_SCENE_TRIANGLES} (procedural shapes \
             and OBJ models together)",
            path.display(),
            column.expect("the plane's tessellation") + 1
        )
    );
}

/// An OBJ of one face fanned into `triangles` triangles.
fn write_fan(path: &Path, triangles: u64) {
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2");
    text.reserve(2 * triangles as usize + 1);
    for _ in 0..triangles {
        text.push_str(" 3");
    }
    text.push('\n');
    fs::write(path, text).expect("written");
}

#[test]
fn a_model_over_the_triangle_budget_is_refused_before_it_is_built() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("model.obj");
    // Alone: the whole budget, and one triangle more.
    write_fan(&path, MAX_SCENE_TRIANGLES + 1);
    assert_eq!(
        measure("obj", folder.path()).outcome,
        format!(
            "error: {}:4: more triangles than the {MAX_SCENE_TRIANGLES} left for this model \
             by the scene's budget of {MAX_SCENE_TRIANGLES} (procedural shapes and OBJ models \
             together)",
            path.display()
        )
    );
    // With procedural shapes that leave 79,104 triangles: one more.
    write_fan(&path, NEAR_BUDGET_LEFT + 1);
    assert_eq!(
        measure("scene with obj", folder.path()).outcome,
        format!(
            "error: object 7 (\"object\"): {}:4: more triangles than the {NEAR_BUDGET_LEFT} \
             left for this model by the scene's budget of {MAX_SCENE_TRIANGLES} (procedural \
             shapes and OBJ models together)",
            path.display()
        )
    );
}

/// An OBJ with one triangle per `usemtl` line given, after `vertices`
/// vertices, naming `libraries`.
fn write_model(path: &Path, libraries: &[&str], vertices: usize, materials: &[String]) {
    let mut text = String::new();
    for library in libraries {
        let _ = writeln!(text, "mtllib {library}");
    }
    for i in 0..vertices.max(3) {
        let _ = writeln!(text, "v {i} {} 0", i * i % 7);
    }
    if materials.is_empty() {
        text.push_str("f 1 2 3\n");
    }
    for material in materials {
        let _ = writeln!(text, "usemtl {material}\nf 1 2 3");
    }
    fs::write(path, text).expect("written");
}

#[cfg(unix)]
#[test]
fn material_libraries_over_their_material_budget_are_ignored_with_a_warning() {
    let folder = tempfile::tempdir().expect("temporary folder");
    // Issue 11: 16 MiB of `newmtl a`, reached by its name and three links
    // (3.1 GB and 21 s before).
    let line = "newmtl a\n";
    let library = folder.path().join("a.mtl");
    fs::write(
        &library,
        line.repeat((MAX_MTL_BYTES as usize - 1) / line.len()),
    )
    .expect("written");
    for link in ["b.mtl", "c.mtl", "d.mtl"] {
        std::os::unix::fs::symlink("a.mtl", folder.path().join(link)).expect("link");
    }
    let model = folder.path().join("model.obj");
    write_model(
        &model,
        &["a.mtl", "b.mtl", "c.mtl", "d.mtl"],
        3,
        &["a".to_owned()],
    );
    let measured = measure("obj", folder.path());
    assert_eq!(
        measured.outcome,
        format!(
            "loaded 1 triangles, 0 parts (the largest with None vertices), warnings: [\"{}:{}: \
             library ignored: this `newmtl` is one more than the {MAX_LIBRARY_MATERIALS} \
             materials that the libraries of one model (or one MTL file) may hold together\"]",
            library.display(),
            MAX_LIBRARY_MATERIALS + 1
        )
    );
}

#[test]
fn material_libraries_over_their_byte_budget_are_ignored_with_a_warning() {
    let folder = tempfile::tempdir().expect("temporary folder");
    // Two libraries 100 bytes over the budget together.
    let first = format!(
        "newmtl a\nKd 1 0 0\n#{}\n",
        "x".repeat(MAX_MTL_BYTES as usize - 200)
    );
    fs::write(folder.path().join("a.mtl"), &first).expect("written");
    let second = format!("newmtl b\nKd 0 1 0\n#{}\n", "x".repeat(200 - 21 + 100));
    fs::write(folder.path().join("b.mtl"), &second).expect("written");
    let model = folder.path().join("model.obj");
    write_model(
        &model,
        &["a.mtl", "b.mtl"],
        3,
        &["a".to_owned(), "b".to_owned()],
    );
    let left = MAX_MTL_BYTES - first.len() as u64;
    assert!(second.len() as u64 > left);
    assert_eq!(
        measure("obj", folder.path()).outcome,
        format!(
            "loaded 2 triangles, 2 parts (the largest with Some(3) vertices), warnings: \
             [\"{}:2: material library `b.mtl` ignored: the libraries of one model may hold \
             16 MiB together, and {left} bytes of that budget were left for this one\"]",
            model.display()
        )
    );
}

#[test]
fn each_material_part_holds_only_its_own_vertices() {
    let folder = tempfile::tempdir().expect("temporary folder");
    // As many materials as the budget allows, each on one triangle of a
    // model with 100,000 vertices: one copy of every vertex per material
    // would take 10 GB.
    let names: Vec<String> = (0..MAX_LIBRARY_MATERIALS)
        .map(|i| format!("m{i}"))
        .collect();
    let mut library = String::new();
    for name in &names {
        let _ = writeln!(library, "newmtl {name}\nKd 0.5 0.5 0.5");
    }
    fs::write(folder.path().join("m.mtl"), library).expect("written");
    write_model(
        &folder.path().join("model.obj"),
        &["m.mtl"],
        100_000,
        &names,
    );
    assert_eq!(
        measure("obj", folder.path()).outcome,
        format!(
            "loaded {MAX_LIBRARY_MATERIALS} triangles, {MAX_LIBRARY_MATERIALS} parts (the \
             largest with Some(3) vertices), warnings: []"
        )
    );
}
