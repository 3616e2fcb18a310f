//! The command line: `shadelab render` draws one frame headlessly.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand, ValueEnum};
use glam::DVec3;
use indicatif::{ProgressBar, ProgressStyle};

use crate::app::{Compare, EditorApp, Method, ScreenshotRequest};

use crate::geometry::InputError;
use crate::global::sampler::SamplerKind;
use crate::global::{MethodError, MethodSettings, pathtrace, photon, radiosity, raytrace};
use crate::jobs::Progress;
use crate::mesh::{SceneMeshError, SceneMeshes, with_object};
use crate::reference;
use crate::render::{RenderError, Renderer, TargetFormat};
use crate::scene::preset::{
    Preset, PresetError, builtin_preset, builtin_preset_names, load_preset_or_builtin,
};
use crate::scene::subject::SUBJECT;
use crate::scene::{Scene, ShadingMode, SpecularModel};

#[derive(Debug, Parser)]
#[command(
    name = "shadelab",
    version,
    about = "An editor for the Phong and Blinn-Phong lighting models"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Editor: render some frames in the real window, save it to this PNG, and exit.
    #[arg(long, value_name = "FILE.png")]
    pub screenshot: Option<PathBuf>,
    /// Editor: how many frames to render before the screenshot.
    #[arg(long, default_value_t = 5, requires = "screenshot")]
    pub frames: u32,
    /// Editor: open this preset (TOML, or a PNG exported by shadelab), or a
    /// built-in one by name (`shadelab presets` lists them).
    #[arg(long, value_name = "FILE|NAME")]
    pub preset: Option<PathBuf>,
    /// Editor: start with the viewport split, the right half in this shading
    /// mode, or with the other specular model; `methods`: local, radiosity
    /// and their difference.
    #[arg(long, value_enum, value_name = "flat|gouraud|phong|specular|methods")]
    pub compare: Option<CompareArg>,
    /// Editor: how the viewport lights the scene (default: the method the
    /// preset names, else local).
    #[arg(long, value_enum, value_name = "local|radiosity|raytrace|path|photon")]
    pub method: Option<MethodArg>,
    /// Editor: start probing this pixel of the viewport (physical pixels).
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel)]
    pub probe: Option<(u32, u32)>,
    /// Editor: start with the animation playing (the lights orbit).
    #[arg(long)]
    pub play: bool,
    /// Editor: start with the error heatmap over the viewport.
    #[arg(long)]
    pub heatmap: bool,
    /// Editor: start with the diagnostics overlay over the viewport.
    #[arg(long)]
    pub diagnostics: bool,
    /// Editor: start with View › Show photons on: photon mapping draws the
    /// stored photons the eye sees as dots over its image.
    #[arg(long)]
    pub show_photons: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum CompareArg {
    Flat,
    Gouraud,
    Phong,
    Specular,
    Methods,
}

impl From<CompareArg> for Compare {
    fn from(arg: CompareArg) -> Self {
        match arg {
            CompareArg::Flat => Self::Shading(ShadingMode::Flat),
            CompareArg::Gouraud => Self::Shading(ShadingMode::Gouraud),
            CompareArg::Phong => Self::Shading(ShadingMode::Phong),
            CompareArg::Specular => Self::SpecularModels,
            CompareArg::Methods => Self::Methods,
        }
    }
}

fn parse_pixel(text: &str) -> Result<(u32, u32), String> {
    let (x, y) = text.split_once(',').ok_or("expected X,Y")?;
    let number = |v: &str| v.trim().parse::<u32>().map_err(|e| format!("{v:?}: {e}"));
    Ok((number(x)?, number(y)?))
}

/// How the editor starts.
#[derive(Debug, Default)]
pub struct EditorStart {
    pub preset: Option<PathBuf>,
    pub screenshot: Option<ScreenshotRequest>,
    pub compare: Option<Compare>,
    /// `None`: the preset's method, else the local model.
    pub method: Option<Method>,
    pub probe: Option<(u32, u32)>,
    pub play: bool,
    pub heatmap: bool,
    pub diagnostics: bool,
    pub show_photons: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render one frame headlessly to a PNG.
    Render(RenderArgs),
    /// List the built-in presets: the names `--preset` takes besides files.
    Presets,
    /// Measure frame times and the error against the exact image per shading
    /// mode, tessellation, shininess and light count, radiosity's cost and
    /// error per patch count on the Cornell box, the ray caster's rays per
    /// second, and every global method's error against time.
    Bench {
        /// Fewer frames, a smaller sweep image, at most 400 patches, a
        /// smaller global comparison.
        #[arg(long)]
        quick: bool,
        /// Only the global methods' error against time (no GPU needed).
        #[arg(long, conflicts_with_all = ["local", "radiosity"])]
        global: bool,
        /// Only radiosity: the Cornell box per patch count, and what each
        /// kind of change costs a re-solve (no GPU needed).
        #[arg(long, conflicts_with = "local")]
        radiosity: bool,
        /// Only the local renderer's sections: the default scene, the
        /// sweep, the floors and the variants (on the GPU).
        #[arg(long)]
        local: bool,
        /// Only the path tracer's efficiency 1/(MSE × time) on the Cornell
        /// box at 256×256 and 256 samples a pixel, per sampler, each a
        /// whole `render` process (no GPU needed).
        #[arg(long, conflicts_with_all = ["local", "radiosity", "global"])]
        efficiency: bool,
        /// With --efficiency: another build's shadelab binary, run the same
        /// way, round by round beside this one.
        #[arg(long, value_name = "BINARY", requires = "efficiency")]
        baseline: Option<PathBuf>,
        /// Where the sweeps' CSVs, Markdown table and plots go.
        #[arg(long, value_name = "DIR", default_value = "target/bench")]
        out: PathBuf,
    },
}

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The scene to render: a preset (TOML, or a PNG exported by shadelab),
    /// or a built-in one by name (`shadelab presets` lists them); a material
    /// preset is put on the default scene's cube.
    #[arg(long, value_name = "FILE|NAME")]
    pub preset: Option<PathBuf>,
    /// What stands on the plane: the lecture's cube, a sphere, a torus, or an
    /// OBJ file (default: what the scene has).
    #[arg(long, value_name = "cube-on-plane|sphere|torus|FILE.obj")]
    pub object: Option<String>,
    /// Where the lighting model is evaluated.
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// The specular term.
    #[arg(long, value_enum)]
    pub specular: Option<SpecularArg>,
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Animation time in seconds: where the orbiting lights are.
    #[arg(long, default_value_t = 0.0)]
    pub time: f32,
    /// Render on the CPU reference instead of the GPU (local method).
    #[arg(long)]
    pub cpu: bool,
    /// How the image is lit: the local model, or a global one, radiosity,
    /// Whitted ray tracing, path tracing or photon mapping (SPEC.md 8.2 to
    /// 8.5; on the CPU, no GPU needed). Default: the method the preset
    /// names, else local.
    #[arg(long, value_enum, value_name = "local|radiosity|raytrace|path|photon")]
    pub method: Option<MethodArg>,
    /// Radiosity: the largest patch in square world units (default: a
    /// thousandth of the scene's surface).
    #[arg(long, value_name = "A")]
    pub patch_area: Option<f64>,
    /// Radiosity: how the full matrix is solved.
    #[arg(long, value_enum, default_value = "lu")]
    pub solver: SolverArg,
    /// Ray tracing: mirror and refraction bounces after the first hit
    /// (default 5); path tracing: the most bounces of a path (default 16);
    /// photon mapping: of a photon, and of a camera ray through mirrors and
    /// glass (default 16).
    #[arg(long)]
    pub depth: Option<u32>,
    /// Ray tracing and photon mapping: samples per pixel (default 1, the
    /// pixel center; more: jittered); path tracing: paths per pixel
    /// (default 64).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Photon mapping: photons emitted from the lights.
    #[arg(long, default_value_t = photon::DEFAULT_PHOTONS)]
    pub photons: u32,
    /// Photon mapping: the nearest photons each radiance estimate takes.
    #[arg(long, default_value_t = photon::DEFAULT_K)]
    pub k: u32,
    /// Photon mapping: the largest radius an estimate searches, in metres
    /// (0: 5 % of the scene's bounding-box diagonal).
    #[arg(long, value_name = "METRES", default_value_t = 0.0)]
    pub radius: f32,
    /// Photon mapping: the nearest photons each caustic-map estimate takes
    /// (fewer than the global map's: a caustic is sharp).
    #[arg(long, default_value_t = photon::DEFAULT_CAUSTIC_K)]
    pub caustic_k: u32,
    /// Photon mapping: the largest radius a caustic-map estimate searches,
    /// in metres (0: 0.25 % of the scene's bounding-box diagonal).
    #[arg(long, value_name = "METRES", default_value_t = 0.0)]
    pub caustic_radius: f32,
    /// Photon mapping: gather rays per camera hit (0: read the global map
    /// at the hit).
    #[arg(long, value_name = "RAYS", default_value_t = photon::DEFAULT_FINAL_GATHER)]
    pub final_gather: u32,
    /// Ray tracing and photon mapping: shadow rays to the area lights
    /// (emitting surfaces) averaged for the direct light at each hit
    /// (default 16 for ray tracing, where 0 leaves them out; 8 for photon
    /// mapping).
    #[arg(long, value_name = "N")]
    pub light_samples: Option<u32>,
    /// Ray tracing, path tracing, photon mapping: where the random numbers
    /// come from (the same seed gives the same image on any number of
    /// threads).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Ray tracing (its jitter), path tracing, photon mapping: Owen-scrambled
    /// Sobol points, each decision of a path stratified over a pixel's
    /// samples, or independent random numbers (plain Monte Carlo, to show
    /// what stratification buys).
    #[arg(long, value_enum, default_value_t = SamplerArg::Sobol)]
    pub sampler: SamplerArg,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// A global method: also write the linear radiance, before clamping, as
    /// OpenEXR (for comparing with other renderers).
    #[arg(long, value_name = "FILE.exr")]
    pub out_exr: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    Local,
    Radiosity,
    Raytrace,
    Path,
    Photon,
}

impl From<MethodArg> for Method {
    fn from(arg: MethodArg) -> Self {
        match arg {
            MethodArg::Local => Self::Local,
            MethodArg::Radiosity => Self::Radiosity,
            MethodArg::Raytrace => Self::RayTracing,
            MethodArg::Path => Self::PathTracing,
            MethodArg::Photon => Self::PhotonMapping,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SamplerArg {
    Sobol,
    Independent,
}

impl From<SamplerArg> for SamplerKind {
    fn from(arg: SamplerArg) -> Self {
        match arg {
            SamplerArg::Sobol => Self::Sobol,
            SamplerArg::Independent => Self::Independent,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SolverArg {
    Lu,
    Jacobi,
    GaussSeidel,
    Progressive,
}

impl From<SolverArg> for radiosity::Solver {
    fn from(arg: SolverArg) -> Self {
        match arg {
            SolverArg::Lu => Self::Lu,
            SolverArg::Jacobi => Self::Jacobi,
            SolverArg::GaussSeidel => Self::GaussSeidel,
            SolverArg::Progressive => Self::Progressive,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SpecularArg {
    BlinnPhong,
    Phong,
}

impl From<ShadingArg> for ShadingMode {
    fn from(arg: ShadingArg) -> Self {
        match arg {
            ShadingArg::Flat => Self::Flat,
            ShadingArg::Gouraud => Self::Gouraud,
            ShadingArg::Phong => Self::Phong,
        }
    }
}

impl From<SpecularArg> for SpecularModel {
    fn from(arg: SpecularArg) -> Self {
        match arg {
            SpecularArg::BlinnPhong => Self::BlinnPhong,
            SpecularArg::Phong => Self::Phong,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Preset(#[from] PresetError),
    #[error(transparent)]
    Mesh(#[from] SceneMeshError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Reference(#[from] InputError),
    #[error(transparent)]
    Global(#[from] MethodError),
    #[error("the render was cancelled before it finished")]
    Cancelled,
    #[error(
        "--out-exr writes linear radiance, which only the global methods compute: --method \
         radiosity, raytrace, path or photon"
    )]
    ExrNeedsGlobal,
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: image::ImageError,
    },
}

/// The built-in presets, one a line: the name `--preset` takes, what it
/// is, and its display name.
pub fn presets_listing() -> String {
    builtin_preset_names()
        .map(|(name, display)| {
            let kind = match builtin_preset(name) {
                Some((_, Preset::Scene(_))) => "scene",
                _ => "material",
            };
            format!("{name:<28} {kind:<9} {display}\n")
        })
        .collect()
}

/// The scene a preset describes (a file, or a built-in by name): a scene as
/// it is, a material on the default scene's subject.
pub fn scene_from_preset(path: &Path) -> Result<Scene, PresetError> {
    Ok(match load_preset_or_builtin(path)?.0 {
        Preset::Scene(scene) => scene,
        Preset::Material(material) => {
            let mut scene = Scene::default();
            scene.objects[SUBJECT].material = material;
            scene
        }
    })
}

/// How often the progress is looked at.
const PROGRESS_TICK: Duration = Duration::from_millis(100);

/// Runs `work`, showing its progress on stderr: a bar with the time left
/// where stderr is a terminal; otherwise (a log, a pipe) a plain line at
/// each quarter passed, `shadelab: LABEL: 50 % after 1.2 s`, and one when
/// it succeeds, so that a log stays short and parseable.
pub fn with_progress<T, E>(
    label: &str,
    work: impl FnOnce(&Progress) -> Result<T, E>,
) -> Result<T, E> {
    let progress = Progress::default();
    let (finish, finished) = mpsc::channel::<bool>();
    std::thread::scope(|scope| {
        let progress = &progress;
        scope.spawn(move || {
            let started = Instant::now();
            let bar = std::io::stderr().is_terminal().then(|| {
                let bar = ProgressBar::new(1000);
                bar.set_style(
                    ProgressStyle::with_template(
                        "{prefix}: [{bar:30}] {percent:>3} % {elapsed} elapsed, about {eta} left",
                    )
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
                );
                bar.set_prefix(label.to_owned());
                bar
            });
            let mut quarters_shown = 0;
            let succeeded = loop {
                match finished.recv_timeout(PROGRESS_TICK) {
                    Ok(succeeded) => break succeeded,
                    // The work panicked.
                    Err(RecvTimeoutError::Disconnected) => break false,
                    Err(RecvTimeoutError::Timeout) => {}
                }
                let fraction = progress.fraction().unwrap_or(0.0);
                match &bar {
                    Some(bar) => bar.set_position((fraction * 1000.0) as u64),
                    None => {
                        let quarters = (fraction * 4.0).floor() as u32;
                        if (1..4).contains(&quarters) && quarters > quarters_shown {
                            quarters_shown = quarters;
                            eprintln!(
                                "shadelab: {label}: {} % after {:.1} s",
                                quarters * 25,
                                started.elapsed().as_secs_f64()
                            );
                        }
                    }
                }
            };
            if let Some(bar) = bar {
                bar.finish_and_clear();
            }
            if succeeded {
                eprintln!(
                    "shadelab: {label}: done after {:.1} s",
                    started.elapsed().as_secs_f64()
                );
            }
        });
        let result = work(progress);
        // The receiver lives until it has this.
        let _ = finish.send(result.is_ok());
        result
    })
}

/// A global method's output: `shown` (clamped and encoded) as the PNG,
/// and, if asked, the `linear` radiance as OpenEXR.
fn write_images(args: &RenderArgs, shown: &[DVec3], linear: &[DVec3]) -> Result<(), CliError> {
    let write_error = |path: &Path| {
        let path = path.to_owned();
        move |source| CliError::Write { path, source }
    };
    let display = image::RgbaImage::from_fn(args.width, args.height, |x, y| {
        let c = shown[(y * args.width + x) as usize];
        let [r, g, b] = [c.x, c.y, c.z].map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8);
        image::Rgba([r, g, b, 255])
    });
    display.save(&args.out).map_err(write_error(&args.out))?;
    if let Some(exr) = &args.out_exr {
        let linear: Vec<f32> = linear
            .iter()
            .flat_map(|c| [c.x as f32, c.y as f32, c.z as f32])
            .collect();
        image::Rgb32FImage::from_raw(args.width, args.height, linear)
            .ok_or_else(|| CliError::Write {
                path: exr.clone(),
                source: image::ImageError::Parameter(image::error::ParameterError::from_kind(
                    image::error::ParameterErrorKind::DimensionMismatch,
                )),
            })?
            .save_with_format(exr, image::ImageFormat::OpenExr)
            .map_err(write_error(exr))?;
    }
    Ok(())
}

/// Path tracing's paths per pixel when `--spp` is not given.
const PATH_SPP: u32 = 64;

/// The settings `args` give `method`; `None` for the local model.
fn method_settings(args: &RenderArgs, method: Method) -> Option<MethodSettings> {
    Some(match method {
        Method::Local => return None,
        Method::Radiosity => MethodSettings::Radiosity(radiosity::Settings {
            max_patch_area: args.patch_area,
            solver: args.solver.into(),
            ..radiosity::Settings::default()
        }),
        Method::RayTracing => MethodSettings::RayTracing(raytrace::Settings {
            depth: args.depth.unwrap_or(raytrace::DEFAULT_DEPTH),
            samples: args.spp.unwrap_or(1),
            light_samples: (args.light_samples).unwrap_or(raytrace::DEFAULT_LIGHT_SAMPLES),
            seed: args.seed,
            sampler: args.sampler.into(),
        }),
        Method::PathTracing => MethodSettings::PathTracing(pathtrace::Settings {
            samples: args.spp.unwrap_or(PATH_SPP),
            depth: args.depth.unwrap_or(pathtrace::DEFAULT_DEPTH),
            seed: args.seed,
            sampler: args.sampler.into(),
            ..Default::default()
        }),
        Method::PhotonMapping => MethodSettings::PhotonMapping(photon::Settings {
            photons: args.photons,
            k: args.k,
            max_radius: args.radius,
            caustic_k: args.caustic_k,
            caustic_radius: args.caustic_radius,
            final_gather: args.final_gather,
            light_samples: (args.light_samples).unwrap_or(photon::DEFAULT_LIGHT_SAMPLES),
            depth: args.depth.unwrap_or(photon::DEFAULT_DEPTH),
            seed: args.seed,
            sampler: args.sampler.into(),
            samples: args.spp.unwrap_or(1),
        }),
    })
}

/// `shadelab render --method radiosity|raytrace|path|photon` (SPEC.md 8.2
/// to 8.5): the PNG (clamped and encoded as the method's display rule
/// says) and, if asked, the linear EXR; says what the method did, the rays
/// and the time.
fn render_global(
    args: &RenderArgs,
    scene: &Scene,
    meshes: &SceneMeshes,
    settings: &MethodSettings,
) -> Result<String, CliError> {
    let name = settings.method().name().to_lowercase();
    let started = Instant::now();
    let rendered = with_progress(&name, |progress| {
        crate::global::render(
            scene,
            meshes,
            args.time,
            settings,
            (args.width, args.height),
            progress,
        )
    })?
    .ok_or(CliError::Cancelled)?;
    let seconds = started.elapsed().as_secs_f64();
    for warning in &rendered.warnings {
        eprintln!("shadelab: warning: {warning}");
    }
    write_images(args, &rendered.shown, &rendered.image.pixels)?;
    let rays = rendered.image.rays;
    Ok(format!(
        "rendered {}×{} by {name}: {}, {rays} rays in {seconds:.2} s ({:.2} Mrays/s on {} \
         threads) -> {}",
        args.width,
        args.height,
        rendered.account,
        rays as f64 / seconds / 1e6,
        rayon::current_num_threads(),
        args.out.display()
    ))
}

/// Where the editor keeps its recent files: `$XDG_CONFIG_HOME/shadelab/recent.txt`,
/// or under `~/.config`.
fn recent_files_store() -> Option<PathBuf> {
    let config = std::env::var_os("XDG_CONFIG_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".config")))?;
    Some(config.join("shadelab").join("recent.txt"))
}

/// Where the editor keeps its autosave: `$XDG_DATA_HOME/shadelab/autosave.toml`,
/// or under `~/.local/share`.
fn recovery_store() -> Option<PathBuf> {
    let data = std::env::var_os("XDG_DATA_HOME")
        .map(PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".local/share"))
        })?;
    Some(data.join("shadelab").join("autosave.toml"))
}

/// Opens the editor window on `scene` (blocks until it closes).
/// A preset that does not load is reported in the window, on the default scene.
pub fn run_editor(start: EditorStart) -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("shadelab")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([480.0, 320.0]),
        ..Default::default()
    };
    eframe::run_native(
        "shadelab",
        options,
        Box::new(move |cc| {
            let mut app = EditorApp::new(cc, Scene::default());
            if let Some(store) = recent_files_store() {
                app = app.with_recent_files(store);
            }
            // A scripted screenshot neither shows nor keeps a recovery.
            if start.screenshot.is_none()
                && let Some(store) = recovery_store()
            {
                app = app.with_recovery(store);
            }
            if let Some(path) = &start.preset {
                app.open_preset_or_builtin(path);
            }
            if let Some(compare) = start.compare {
                app.shared.compare = compare;
            }
            if let Some(pixel) = start.probe {
                app.probe_pixel(pixel);
            }
            if let Some(method) = start.method {
                app.shared.method = method;
            }
            app.shared.playing = start.play;
            app.shared.show_heatmap = start.heatmap;
            app.shared.show_diagnostics = start.diagnostics;
            app.traced.show_photons = start.show_photons;
            Ok(Box::new(match start.screenshot {
                Some(request) => app.with_screenshot(request),
                None => app,
            }))
        }),
    )
    .map_err(|e| window_error(&e))
}

/// Why the window did not open, in words: a missing display is not the
/// GPU's fault, and says so.
fn window_error(error: &eframe::Error) -> String {
    let windowing = matches!(
        error,
        eframe::Error::Winit(_) | eframe::Error::WinitEventLoop(_)
    );
    let display = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|name| std::env::var_os(name).is_some_and(|v| !v.is_empty()));
    if windowing && !display && cfg!(all(unix, not(target_os = "macos"))) {
        return "no display: neither DISPLAY nor WAYLAND_DISPLAY is set, so the editor has \
                no window to open. `shadelab render` works headless; `xvfb-run shadelab` \
                (apt-get install xvfb) gives the editor a virtual display"
            .to_owned();
    }
    if windowing {
        return format!("cannot open the editor window: {error}");
    }
    format!(
        "cannot open the editor window: {error}. The editor needs a GPU adapter: install a \
         Vulkan driver (apt-get install mesa-vulkan-drivers for the software one); \
         `shadelab render --cpu` renders without any"
    )
}

/// Runs `shadelab render`; returns a line saying what was used.
pub fn render(args: &RenderArgs) -> Result<String, CliError> {
    let base = match &args.preset {
        Some(path) => scene_from_preset(path)?,
        None => Scene::default(),
    };
    let (mut scene, meshes) = with_object(base, args.object.as_deref())?;
    if let Some(shading) = args.shading {
        scene.shading = shading.into();
    }
    if let Some(specular) = args.specular {
        scene.specular_model = specular.into();
    }
    let method = (args.method.map(Method::from))
        .or(scene.method)
        .unwrap_or_default();
    if let Some(settings) = method_settings(args, method) {
        return render_global(args, &scene, &meshes, &settings);
    }
    if args.out_exr.is_some() {
        return Err(CliError::ExrNeedsGlobal);
    }
    let (image, used) = if args.cpu {
        let image = reference::render(&scene, &meshes, args.time, args.width, args.height)?;
        (image.to_rgba8(), "cpu reference".to_owned())
    } else {
        let mut renderer = Renderer::new_headless()?;
        let target = renderer.create_target(args.width, args.height, TargetFormat::Rgba8)?;
        renderer.render(&scene, &meshes, args.time, &target)?;
        (
            renderer.read_rgba8(&target)?,
            renderer.adapter_description(),
        )
    };
    image.save(&args.out).map_err(|source| CliError::Write {
        path: args.out.clone(),
        source,
    })?;
    Ok(format!(
        "rendered {}×{} {} shading, {} specular, {} triangles at t = {} s on {used} -> {}",
        args.width,
        args.height,
        scene.shading.name(),
        scene.specular_model.name(),
        meshes.triangle_count(),
        args.time,
        args.out.display()
    ))
}
