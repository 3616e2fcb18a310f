//! `shadelab render` end to end, through the built binary.

use std::path::Path;
use std::process::{Command, Output};

fn shadelab(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    command.args(args);
    for (key, value) in env {
        command.env(key, value);
    }
    command.output().expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// No Vulkan driver can be found: the machine has no adapter at all.
const NO_ADAPTER: &[(&str, &str)] = &[
    ("WGPU_BACKEND", "vulkan"),
    ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
];

fn distinct_colors(path: &Path) -> usize {
    let image = image::open(path).expect("a PNG").to_rgba8();
    let mut colors: Vec<[u8; 4]> = image.pixels().map(|p| p.0).collect();
    colors.sort_unstable();
    colors.dedup();
    colors.len()
}

#[test]
fn render_with_only_out_draws_the_default_scene() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("x.png");
    let output = shadelab(&["render", "--out", out.to_str().expect("utf-8")], &[]);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    let stdout = text(&output.stdout);
    assert!(
        stdout.contains("Gouraud") && stdout.contains(" on "),
        "{stdout}"
    );
    let image = image::open(&out).expect("PNG written").to_rgba8();
    assert_eq!(image.dimensions(), (800, 600));
    assert!(
        distinct_colors(&out) > 100,
        "a lit scene, not a blank image"
    );
}

#[test]
fn cpu_renders_without_any_adapter_and_gpu_says_what_to_install() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("cpu.png");
    let out = out.to_str().expect("utf-8");
    let args = [
        "render", "--cpu", "--width", "128", "--height", "96", "--out", out,
    ];
    let output = shadelab(&args, NO_ADAPTER);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    assert!(text(&output.stdout).contains("cpu reference"));
    assert!(distinct_colors(Path::new(out)) > 50);

    let gpu = shadelab(&["render", "--out", out], NO_ADAPTER);
    assert!(!gpu.status.success(), "no adapter must fail");
    let stderr = text(&gpu.stderr);
    assert!(
        stderr.contains("mesa-vulkan-drivers") && stderr.contains("--cpu"),
        "{stderr}"
    );
}

#[test]
fn flags_choose_shading_specular_size_and_time() {
    let dir = tempfile::tempdir().expect("tempdir");
    let render = |time: &str, name: &str| {
        let out = dir.path().join(name);
        let args = [
            "render",
            "--shading",
            "phong",
            "--specular",
            "phong",
            "--object",
            "sphere",
            "--width",
            "96",
            "--height",
            "64",
            "--time",
            time,
            "--out",
            out.to_str().expect("utf-8"),
        ];
        let output = shadelab(&args, &[]);
        assert!(output.status.success(), "stderr: {}", text(&output.stderr));
        assert!(text(&output.stdout).contains("Phong shading, Phong specular"));
        image::open(&out).expect("PNG").to_rgba8()
    };
    let early = render("0", "a.png");
    let late = render("2.5", "b.png");
    assert_eq!(early.dimensions(), (96, 64));
    assert_ne!(early, late, "the orbiting lights move with --time");
}

#[test]
fn an_obj_model_stands_on_the_plane() {
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/models/suzanne.obj");
    assert!(Path::new(models).is_file(), "test model missing: {models}");
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("suzanne.png");
    let args = [
        "render",
        "--cpu",
        "--object",
        models,
        "--width",
        "160",
        "--height",
        "120",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    let output = shadelab(&args, &[]);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    assert!(distinct_colors(&out) > 100);
}

#[test]
fn a_model_that_does_not_load_fails_with_the_loader_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let bad = dir.path().join("broken.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n").expect("write");
    let out = dir.path().join("never.png");
    for object in [bad.to_str().expect("utf-8"), "/nonexistent/model.obj"] {
        let output = shadelab(
            &[
                "render",
                "--object",
                object,
                "--out",
                out.to_str().expect("utf-8"),
            ],
            &[],
        );
        assert_eq!(output.status.code(), Some(1), "{object}");
        let stderr = text(&output.stderr);
        assert!(
            stderr.contains(object) && !stderr.contains("panicked"),
            "{stderr}"
        );
        assert!(!out.exists(), "nothing is written on failure");
    }
}

/// The Cornell box by radiosity, with no GPU at all: the PNG and the
/// linear EXR agree, the walls bleed their colors, nothing is NaN.
#[test]
fn render_by_radiosity_writes_the_cornell_box_as_png_and_linear_exr() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (png, exr) = (dir.path().join("box.png"), dir.path().join("box.exr"));
    let preset = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/cornell-box/cornell-box.toml");
    let output = shadelab(
        &[
            "render",
            "--preset",
            preset.to_str().expect("utf-8"),
            "--method",
            "radiosity",
            "--patch-area",
            "0.002",
            "--width",
            "96",
            "--height",
            "96",
            "--out",
            png.to_str().expect("utf-8"),
            "--out-exr",
            exr.to_str().expect("utf-8"),
        ],
        NO_ADAPTER,
    );
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    assert!(
        text(&output.stdout).contains("by radiosity"),
        "{}",
        text(&output.stdout)
    );
    // Stderr is a pipe here: no bar, no control characters, only whole
    // lines a log can keep, ending with the one that says it is done.
    let stderr = text(&output.stderr);
    assert!(!stderr.contains(['\r', '\x1b']), "{stderr:?}");
    let progress: Vec<&str> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("shadelab: radiosity: "))
        .collect();
    assert_eq!(
        progress.len(),
        stderr.lines().count(),
        "only progress lines: {stderr}"
    );
    let seconds = |rest: &str| {
        rest.strip_suffix(" s")
            .is_some_and(|t| t.parse::<f64>().is_ok_and(|t| t >= 0.0))
    };
    let (last, quarters) = progress.split_last().expect("a progress line");
    assert!(
        last.strip_prefix("done after ").is_some_and(seconds),
        "{last:?}"
    );
    // A quarter passed between two looks at the progress may be skipped.
    let mut shown = 0;
    for line in quarters {
        let (percent, rest) = line.split_once(" % after ").expect("N % after T s");
        let percent: u32 = percent.parse().expect("a percentage");
        assert!(
            [25, 50, 75].contains(&percent) && percent > shown && seconds(rest),
            "{line:?} in {stderr}"
        );
        shown = percent;
    }
    let linear = image::open(&exr).expect("an EXR").to_rgb32f();
    assert_eq!(linear.dimensions(), (96, 96));
    assert!(
        linear
            .pixels()
            .all(|p| p.0.iter().all(|c| c.is_finite() && *c >= 0.0))
    );
    // The camera looks down +z with +x to its left: the red wall on the
    // left of the image, the green one on the right.
    let row = 60;
    let left = linear.get_pixel(4, row).0;
    let right = linear.get_pixel(91, row).0;
    assert!(left[0] > 2.0 * left[1], "the left wall is red: {left:?}");
    assert!(
        right[1] > 2.0 * right[0],
        "the right wall is green: {right:?}"
    );
    let display = image::open(&png).expect("a PNG").to_rgba8();
    let shown = display.get_pixel(4, row).0;
    assert!(
        shown[0] > shown[1],
        "the PNG shows the same wall: {shown:?}"
    );
}

/// Ray tracing from the command line: the EXR holds the ray tracer's own
/// linear image, a seed fixes the jitter, a bad depth is refused in words.
#[test]
fn render_by_ray_tracing_writes_the_traced_image_and_follows_its_seed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let trace = |name: &str, extra: &[&str]| {
        let (png, exr) = (
            dir.path().join(format!("{name}.png")),
            dir.path().join(format!("{name}.exr")),
        );
        let mut args = vec![
            "render", "--method", "raytrace", "--width", "64", "--height", "48",
        ];
        args.extend_from_slice(extra);
        let (png_arg, exr_arg) = (
            png.to_str().expect("utf-8").to_owned(),
            exr.to_str().expect("utf-8").to_owned(),
        );
        args.extend_from_slice(&["--out", &png_arg, "--out-exr", &exr_arg]);
        let output = shadelab(&args, NO_ADAPTER);
        assert!(output.status.success(), "stderr: {}", text(&output.stderr));
        assert!(text(&output.stdout).contains("by ray tracing"));
        image::open(&exr).expect("an EXR").to_rgb32f()
    };
    let linear = trace("center", &[]);
    let scene = shadelab::scene::Scene::default();
    let meshes = shadelab::mesh::SceneMeshes::build(&scene).expect("meshes");
    let expected = shadelab::global::raytrace::render(
        &scene,
        &meshes,
        0.0,
        shadelab::global::raytrace::Settings::default(),
        (64, 48),
        &shadelab::jobs::Progress::default(),
    )
    .expect("traces")
    .expect("not cancelled");
    for (shown, want) in linear.pixels().zip(&expected.pixels) {
        let want = [want.x, want.y, want.z].map(|c| c as f32);
        assert_eq!(shown.0, want, "the EXR is the ray tracer's linear image");
    }
    let one = trace("one", &["--spp", "4", "--seed", "1"]);
    let again = trace("again", &["--spp", "4", "--seed", "1"]);
    let two = trace("two", &["--spp", "4", "--seed", "2"]);
    assert_eq!(one, again, "the same seed, the same image");
    assert_ne!(one, two, "another seed, other jitter");

    let output = shadelab(
        &[
            "render",
            "--method",
            "raytrace",
            "--depth",
            "99",
            "--out",
            dir.path().join("bad.png").to_str().expect("utf-8"),
        ],
        NO_ADAPTER,
    );
    assert!(!output.status.success());
    assert!(
        text(&output.stderr).contains("depth limit"),
        "{}",
        text(&output.stderr)
    );
}

/// Runs `shadelab render` with `args` on the Cornell box at 48×40 with
/// the PNG and the EXR in `dir` under `name`; the output and the EXR.
fn render_cornell(dir: &Path, name: &str, args: &[&str]) -> (Output, Option<image::Rgb32FImage>) {
    let (png, exr) = (
        dir.join(format!("{name}.png")),
        dir.join(format!("{name}.exr")),
    );
    let mut all = vec![
        "render",
        "--preset",
        "presets/cornell-box.toml",
        "--width",
        "48",
        "--height",
        "40",
    ];
    all.extend_from_slice(args);
    let (png_arg, exr_arg) = (
        png.to_str().expect("utf-8").to_owned(),
        exr.to_str().expect("utf-8").to_owned(),
    );
    all.extend_from_slice(&["--out", &png_arg, "--out-exr", &exr_arg]);
    let output = shadelab(&all, NO_ADAPTER);
    let linear = output.status.success().then(|| {
        assert!(png.exists(), "the PNG is written");
        image::open(&exr).expect("an EXR").to_rgb32f()
    });
    (output, linear)
}

/// Path tracing from the command line: the EXR is the path tracer's own
/// image of that many paths, finite; the seed fixes it; a bad --spp is
/// refused in words.
#[test]
fn render_by_path_tracing_writes_the_path_tracers_image() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (output, linear) = render_cornell(
        dir.path(),
        "path",
        &[
            "--method", "path", "--spp", "4", "--depth", "8", "--seed", "3",
        ],
    );
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    let stdout = text(&output.stdout);
    assert!(
        stdout.contains("by path tracing: 4 paths a pixel, depth 8"),
        "{stdout}"
    );
    assert!(stdout.contains("error at most"), "{stdout}");
    let linear = linear.expect("an EXR");
    let scene = shadelab::cli::scene_from_preset(Path::new("presets/cornell-box.toml"))
        .expect("the preset");
    let meshes = shadelab::mesh::SceneMeshes::build(&scene).expect("meshes");
    let settings = shadelab::global::pathtrace::Settings {
        samples: 4,
        depth: 8,
        seed: 3,
        ..Default::default()
    };
    let expected = shadelab::global::pathtrace::render(
        &scene,
        &meshes,
        0.0,
        settings,
        (48, 40),
        &shadelab::jobs::Progress::default(),
    )
    .expect("traces")
    .expect("not cancelled");
    for (shown, want) in linear.pixels().zip(&expected.pixels) {
        assert!(shown.0.iter().all(|c| c.is_finite()));
        let want = [want.x, want.y, want.z].map(|c| c as f32);
        assert_eq!(shown.0, want, "the EXR is the path tracer's linear image");
    }
    let (_, other) = render_cornell(dir.path(), "other", &["--method", "path", "--spp", "4"]);
    assert_ne!(Some(linear), other, "another seed, other noise");

    for bad in ["0", "70000"] {
        let (output, _) = render_cornell(dir.path(), "bad", &["--method", "path", "--spp", bad]);
        assert!(!output.status.success());
        let stderr = text(&output.stderr);
        assert!(
            stderr.contains(&format!("samples per pixel must be 1 to 65536, not {bad}")),
            "{stderr}"
        );
    }
}

/// Photon mapping from the command line: the EXR is the photon mapper's
/// image for those photons and k, finite; a bad k is refused in words.
#[test]
fn render_by_photon_mapping_writes_the_photon_mappers_image() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (output, linear) = render_cornell(
        dir.path(),
        "photon",
        &["--method", "photon", "--photons", "5000", "--k", "20"],
    );
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    let stdout = text(&output.stdout);
    assert!(
        stdout.contains("by photon mapping: 5000 photons emitted"),
        "{stdout}"
    );
    let linear = linear.expect("an EXR");
    let scene = shadelab::cli::scene_from_preset(Path::new("presets/cornell-box.toml"))
        .expect("the preset");
    let meshes = shadelab::mesh::SceneMeshes::build(&scene).expect("meshes");
    let settings = shadelab::global::photon::Settings {
        photons: 5000,
        k: 20,
        ..Default::default()
    };
    let expected = shadelab::global::photon::render(
        &scene,
        &meshes,
        0.0,
        &settings,
        (48, 40),
        &shadelab::jobs::Progress::default(),
    )
    .expect("renders")
    .expect("not cancelled");
    for (shown, want) in linear.pixels().zip(&expected.pixels) {
        assert!(shown.0.iter().all(|c| c.is_finite()));
        let want = [want.x, want.y, want.z].map(|c| c as f32);
        assert_eq!(shown.0, want, "the EXR is the photon mapper's linear image");
    }
    let (output, _) = render_cornell(dir.path(), "bad", &["--method", "photon", "--k", "1"]);
    assert!(!output.status.success());
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("global-map estimate takes (k) must be 2 to"),
        "{stderr}"
    );
    let (output, _) = render_cornell(
        dir.path(),
        "bad",
        &["--method", "photon", "--caustic-k", "0"],
    );
    assert!(!output.status.success());
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("caustic-map estimate takes (caustic k)"),
        "{stderr}"
    );
    let (output, _) = render_cornell(
        dir.path(),
        "bad",
        &["--method", "photon", "--caustic-radius=-1"],
    );
    assert!(!output.status.success());
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("the caustic map's maximum radius must be"),
        "{stderr}"
    );
}

#[test]
fn out_exr_without_radiosity_is_refused_in_words() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (png, exr) = (dir.path().join("x.png"), dir.path().join("x.exr"));
    let output = shadelab(
        &[
            "render",
            "--cpu",
            "--out",
            png.to_str().expect("utf-8"),
            "--out-exr",
            exr.to_str().expect("utf-8"),
        ],
        &[],
    );
    assert!(!output.status.success());
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("--method radiosity, raytrace, path or photon"),
        "{stderr}"
    );
}

/// The binary run from `dir`, with the variables a desktop session sets
/// (and a user may have set to steer the device-select layer) taken away:
/// as cron, CI or a plain ssh session run it.
fn shadelab_headless(dir: &Path, args: &[&str]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    command.current_dir(dir).args(args);
    for name in [
        "XDG_RUNTIME_DIR",
        "WAYLAND_DISPLAY",
        "DISPLAY",
        "NODEVICE_SELECT",
        "MESA_VK_DEVICE_SELECT",
        "DRI_PRIME",
    ] {
        command.env_remove(name);
    }
    command.output().expect("the binary runs")
}

#[test]
fn a_headless_render_says_nothing_on_stderr_and_names_the_model_in_words() {
    let dir = tempfile::tempdir().expect("tempdir");
    let output = shadelab_headless(dir.path(), &["render", "--out", "x.png"]);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    assert_eq!(
        text(&output.stderr),
        "",
        "no window system is looked for (XDG_RUNTIME_DIR unset)"
    );
    let stdout = text(&output.stdout);
    assert!(
        stdout.contains("Gouraud shading, Blinn-Phong specular"),
        "{stdout}"
    );
}

#[test]
fn built_in_presets_are_listed_and_rendered_by_name_from_any_folder() {
    let dir = tempfile::tempdir().expect("tempdir");
    let listing = shadelab_headless(dir.path(), &["presets"]);
    assert!(listing.status.success(), "{}", text(&listing.stderr));
    let listing = text(&listing.stdout);
    for line in [
        "cornell-box ",
        "cornell-box-spheres ",
        "lecture-scene ",
        "emerald ",
    ] {
        assert!(
            listing.lines().any(|l| l.starts_with(line)),
            "{line} in\n{listing}"
        );
    }
    assert!(
        listing.contains("scene") && listing.contains("material"),
        "{listing}"
    );

    let args = [
        "render",
        "--preset",
        "cornell-box",
        "--method",
        "path",
        "--spp",
        "1",
        "--width",
        "24",
        "--height",
        "24",
        "--out",
        "box.png",
    ];
    let output = shadelab_headless(dir.path(), &args);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    assert!(dir.path().join("box.png").is_file());

    // Without --method, the preset's own: the Cornell box names path tracing.
    let args = [
        "render",
        "--preset",
        "cornell-box",
        "--spp",
        "1",
        "--width",
        "16",
        "--height",
        "16",
        "--out",
        "own.png",
    ];
    let output = shadelab_headless(dir.path(), &args);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));
    assert!(
        text(&output.stdout).contains("by path tracing"),
        "{}",
        text(&output.stdout)
    );

    // A material by its display name goes on the default scene's cube.
    let args = [
        "render", "--preset", "Emerald", "--cpu", "--width", "16", "--height", "16", "--out",
        "e.png",
    ];
    let output = shadelab_headless(dir.path(), &args);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));

    let output = shadelab_headless(
        dir.path(),
        &["render", "--preset", "cornel-box", "--out", "y.png"],
    );
    assert!(!output.status.success());
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("cornel-box: no such file, and no built-in preset of that name")
            && stderr.contains("cornell-box, cornell-box-spheres"),
        "{stderr}"
    );
}
