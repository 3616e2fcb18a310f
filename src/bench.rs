//! `shadelab bench`: what each shading mode costs and how far it is from
//! what it approximates, measured in one run:
//!
//! - GPU frame times per shading mode on the default scene at 1280×720, and
//!   the CPU reference's time at 512×512;
//! - the sweep: shading mode × tessellation × shininess × lights on a
//!   sphere at one resolution; per case the GPU frame time, the CPU
//!   reference's time and the error against the exact image
//!   ([`reference::render_exact`]), written as CSV, Markdown and a PNG plot;
//! - each mode's frame against a floor measured beside it (the same
//!   geometry with no lights), frames interleaved, so that the ratio
//!   survives a noisy machine.
//! - radiosity on the Cornell box from about 100 to 4,000 patches
//!   ([`radiosity`]), on the CPU;
//! - the ray caster's primary, incoherent and shadow rays per second on the
//!   Cornell box and the bunny ([`rays`]);
//! - every global method's error against time ([`global`], also alone as
//!   `shadelab bench --global`, which needs no GPU).
//!
//! GPU times come from timestamp queries written before and after each
//! frame's commands where the adapter has them (lavapipe does), otherwise
//! from submit-and-wait wall time; the report says which.

pub mod efficiency;
pub mod global;
pub mod radiosity;
pub mod rays;
mod report;

use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

use glam::Vec3;

use crate::mesh::SceneMeshes;
use crate::metrics::{self, ErrorMetrics, Mask};
use crate::reference;
use crate::render::{RenderOptions, RenderTarget, Renderer, TargetFormat};
use crate::scene::{
    Camera, Light, LightKind, Material, MeshSource, Object, Scene, ShadingMode, Transform,
};
use report::{draw_legend, machine, save_plot, significant};

/// The sweep's dimensions.
pub const TESSELLATIONS: [u32; 6] = [4, 8, 16, 32, 64, 128];
pub const SHININESS: [f32; 3] = [8.0, 64.0, 512.0];
pub const LIGHT_COUNTS: [usize; 4] = [1, 2, 5, 16];
/// The floor comparison's sphere.
const FLOOR_TESSELLATION: u32 = 64;
const FLOOR_SHININESS: f32 = 64.0;

/// The sweep's scene: a unit sphere of `tessellation` rings, alone on a dark
/// background, shininess `shininess`, under `lights` white-ish point lights
/// spread on a cone around the view direction, so that each puts a highlight
/// on the visible side. The total light stays about the same for any count.
pub fn sphere_scene(tessellation: u32, shininess: f32, lights: usize) -> Scene {
    let palette = [
        Vec3::new(1.0, 0.95, 0.85),
        Vec3::new(0.75, 0.85, 1.0),
        Vec3::new(1.0, 0.8, 0.8),
        Vec3::new(0.85, 1.0, 0.85),
    ];
    let strength = 1.0 / (lights.max(1) as f32).sqrt();
    let lights = (0..lights)
        .map(|i| {
            let angle = i as f32 * std::f32::consts::TAU / lights as f32 + 0.7;
            // 35° off the view axis (+Z), 4 units from the center.
            let (sin, cos) = 35f32.to_radians().sin_cos();
            let direction = Vec3::new(sin * angle.cos(), sin * angle.sin(), cos);
            let mut light = Light::point(4.0 * direction, palette[i % 4] * strength);
            light.ambient = Vec3::splat(0.04 * strength);
            light
        })
        .collect();
    Scene {
        objects: vec![Object {
            name: "sphere".into(),
            mesh: MeshSource::Sphere { tessellation },
            transform: Transform::default(),
            material: Material {
                ambient: Vec3::new(0.5, 0.3, 0.2),
                diffuse: Vec3::new(0.6, 0.35, 0.25),
                specular: Vec3::splat(0.8),
                shininess,
                ..Material::default()
            },
        }],
        lights,
        camera: Camera {
            target: Vec3::ZERO,
            yaw_deg: 0.0,
            pitch_deg: 10.0,
            distance: 3.2,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 20.0,
        },
        background: Vec3::new(0.08, 0.09, 0.11),
        ..Scene::default()
    }
}

/// Median and 95th percentile of a set of timings.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub median: Duration,
    pub p95: Duration,
}

impl Timing {
    pub fn of(mut samples: Vec<Duration>) -> Self {
        samples.sort_unstable();
        let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
        Self {
            median: at(0.5),
            p95: at(0.95),
        }
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// How many frames and runs, and the sweep's resolution.
struct Settings {
    warmup: usize,
    frames: usize,
    cpu_runs: usize,
    size: u32,
}

impl Settings {
    fn new(quick: bool) -> Self {
        if quick {
            Self {
                warmup: 2,
                frames: 15,
                cpu_runs: 1,
                size: 256,
            }
        } else {
            Self {
                warmup: 5,
                frames: 30,
                cpu_runs: 3,
                size: 512,
            }
        }
    }
}

/// Timestamps around each frame's commands: a query set of two, resolved
/// into a buffer and read back.
struct Timestamps {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// Nanoseconds per tick.
    period: f64,
}

/// The renderer under test and the clock that times it.
pub struct GpuBench {
    renderer: Renderer,
    device: wgpu::Device,
    queue: wgpu::Queue,
    timestamps: Option<Timestamps>,
}

/// One frame's GPU time (by timestamps, where the adapter has them) and
/// its submit-and-wait wall time.
#[derive(Clone, Copy, Debug)]
struct FrameTime {
    gpu: Option<Duration>,
    wall: Duration,
}

impl GpuBench {
    /// The adapter wgpu picks (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME`), with
    /// timestamp queries between commands when it offers them.
    pub fn new() -> Result<Self, String> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()),
            ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
        });
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
            &instance, None,
        ))
        .map_err(|e| crate::render::RenderError::NoAdapter(e.to_string()).to_string())?;
        let wanted =
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        let features = if adapter.features().contains(wanted) {
            wanted
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("shadelab bench device"),
            required_features: features,
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| e.to_string())?;
        let timestamps = (!features.is_empty()).then(|| {
            let buffer = |label, usage| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: 16,
                    usage,
                    mapped_at_creation: false,
                })
            };
            Timestamps {
                queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("frame timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: 2,
                }),
                resolve: buffer(
                    "timestamp resolve",
                    wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                ),
                readback: buffer(
                    "timestamp readback",
                    wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                ),
                period: f64::from(queue.get_timestamp_period()),
            }
        });
        // The renderer takes handles to the same device and queue: the
        // timestamps bracket its submissions on that queue.
        let renderer =
            Renderer::from_device(device.clone(), queue.clone(), adapter.get_info(), false);
        Ok(Self {
            renderer,
            device,
            queue,
            timestamps,
        })
    }

    /// What the GPU times are.
    pub fn clock(&self) -> &'static str {
        if self.timestamps.is_some() {
            "GPU timestamp queries around each frame's commands"
        } else {
            "submit-and-wait wall time (the adapter has no timestamp queries)"
        }
    }

    fn stamp(&self, index: u32, resolve: bool) {
        let Some(t) = &self.timestamps else { return };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("timestamp"),
            });
        encoder.write_timestamp(&t.queries, index);
        if resolve {
            encoder.resolve_query_set(&t.queries, 0..2, &t.resolve, 0);
            encoder.copy_buffer_to_buffer(&t.resolve, 0, &t.readback, 0, 16);
        }
        self.queue.submit([encoder.finish()]);
    }

    /// The ticks between the two timestamps of the last frame.
    fn read_timestamps(&self, t: &Timestamps) -> Result<Duration, String> {
        let (sender, receiver) = std::sync::mpsc::channel();
        t.readback
            .map_async(wgpu::MapMode::Read, .., move |result| {
                // The receiver waits below; a send can only fail if it is gone.
                let _ = sender.send(result);
            });
        self.renderer.wait_idle().map_err(|e| e.to_string())?;
        receiver
            .recv()
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())?;
        let ticks: [u64; 2] = {
            let mapped = t.readback.get_mapped_range(..).map_err(|e| e.to_string())?;
            bytemuck::pod_read_unaligned(&mapped[..16])
        };
        t.readback.unmap();
        let nanos = ticks[1].saturating_sub(ticks[0]) as f64 * t.period;
        Ok(Duration::from_nanos(nanos as u64))
    }

    fn frame(
        &mut self,
        scene: &Scene,
        meshes: &SceneMeshes,
        target: &RenderTarget,
        time: f32,
    ) -> Result<FrameTime, String> {
        let started = Instant::now();
        self.stamp(0, false);
        self.renderer
            .render(scene, meshes, time, target)
            .map_err(|e| e.to_string())?;
        self.stamp(1, true);
        self.renderer.wait_idle().map_err(|e| e.to_string())?;
        let wall = started.elapsed();
        let gpu = match &self.timestamps {
            Some(t) => Some(self.read_timestamps(t)?),
            None => None,
        };
        Ok(FrameTime { gpu, wall })
    }

    /// `frames` frames of each scene (drawn with its options) after
    /// `warmup` unmeasured ones, the runs taking turns frame by frame so
    /// that all see the same machine.
    fn time_interleaved(
        &mut self,
        runs: &[(&Scene, RenderOptions)],
        meshes: &SceneMeshes,
        target: &RenderTarget,
        settings: &Settings,
    ) -> Result<Vec<(Timing, Timing)>, String> {
        let mut samples = vec![(Vec::new(), Vec::new()); runs.len()];
        for i in 0..settings.warmup + settings.frames {
            for ((scene, options), (gpu, wall)) in runs.iter().zip(&mut samples) {
                self.renderer.options = *options;
                let t = self.frame(scene, meshes, target, i as f32 * 0.01)?;
                if i >= settings.warmup {
                    gpu.push(t.gpu.unwrap_or(t.wall));
                    wall.push(t.wall);
                }
            }
        }
        Ok(samples
            .into_iter()
            .map(|(gpu, wall)| (Timing::of(gpu), Timing::of(wall)))
            .collect())
    }

    fn time(
        &mut self,
        scene: &Scene,
        meshes: &SceneMeshes,
        target: &RenderTarget,
        settings: &Settings,
    ) -> Result<(Timing, Timing), String> {
        let timings = self.time_interleaved(
            &[(scene, RenderOptions::default())],
            meshes,
            target,
            settings,
        )?;
        timings
            .into_iter()
            .next()
            .ok_or_else(|| "no timings".into())
    }

    fn target(&self, width: u32, height: u32) -> Result<RenderTarget, String> {
        self.renderer
            .create_target(width, height, TargetFormat::Rgba8)
            .map_err(|e| e.to_string())
    }
}

/// The median time of `runs` CPU reference renders, and the last image.
fn cpu_reference(
    scene: &Scene,
    meshes: &SceneMeshes,
    size: u32,
    runs: usize,
) -> Result<(Timing, reference::ReferenceImage), String> {
    let mut samples = Vec::with_capacity(runs);
    let mut image = None;
    for _ in 0..runs.max(1) {
        let started = Instant::now();
        image = Some(reference::render(scene, meshes, 0.0, size, size).map_err(|e| e.to_string())?);
        samples.push(started.elapsed());
    }
    let image = image.ok_or("no reference image")?;
    Ok((Timing::of(samples), image))
}

/// One case of the sweep.
#[derive(Clone, Debug)]
pub struct Case {
    pub shading: ShadingMode,
    pub tessellation: u32,
    pub shininess: f32,
    pub lights: usize,
    pub triangles: usize,
    /// By the bench's clock (timestamps where available).
    pub gpu: Timing,
    pub wall: Timing,
    pub cpu: Timing,
    /// Of the CPU reference image (which the GPU matches, `tests/gpu_parity.rs`)
    /// against the exact image, off background and silhouettes.
    pub error: ErrorMetrics,
    /// Whether no case of the same mode and scene is at least as fast and
    /// at least as accurate, and better in one.
    pub pareto: bool,
}

impl Case {
    fn same_scene(&self, other: &Case) -> bool {
        self.shininess == other.shininess && self.lights == other.lights
    }
}

/// Marks each case on its mode's Pareto frontier (GPU median, RMSE) within
/// its scene.
fn mark_pareto(cases: &mut [Case]) {
    let flags: Vec<bool> = cases
        .iter()
        .map(|c| {
            !cases.iter().any(|o| {
                o.shading == c.shading
                    && o.same_scene(c)
                    && o.gpu.median <= c.gpu.median
                    && o.error.rmse <= c.error.rmse
                    && (o.gpu.median < c.gpu.median || o.error.rmse < c.error.rmse)
            })
        })
        .collect();
    for (case, pareto) in cases.iter_mut().zip(flags) {
        case.pareto = pareto;
    }
}

/// The sweep: every case's times and error.
fn sweep(gpu: &mut GpuBench, settings: &Settings) -> Result<Vec<Case>, String> {
    let target = gpu.target(settings.size, settings.size)?;
    let mut cases = Vec::new();
    for shininess in SHININESS {
        for lights in LIGHT_COUNTS {
            // The exact image does not depend on the mesh: one per scene.
            let exact_scene = sphere_scene(TESSELLATIONS[0], shininess, lights);
            let exact_meshes = SceneMeshes::build(&exact_scene).map_err(|e| e.to_string())?;
            let exact = reference::render_exact(
                &exact_scene,
                &exact_meshes,
                0.0,
                settings.size,
                settings.size,
            )
            .map_err(|e| e.to_string())?;
            for tessellation in TESSELLATIONS {
                let base = sphere_scene(tessellation, shininess, lights);
                let meshes = SceneMeshes::build(&base).map_err(|e| e.to_string())?;
                gpu.renderer.retain_meshes(&meshes);
                for shading in ShadingMode::ALL {
                    let scene = Scene {
                        shading,
                        ..base.clone()
                    };
                    let (gpu_time, wall) = gpu.time(&scene, &meshes, &target, settings)?;
                    let (cpu, image) =
                        cpu_reference(&scene, &meshes, settings.size, settings.cpu_runs)?;
                    let mask = Mask::interior(&exact, &image);
                    cases.push(Case {
                        shading,
                        tessellation,
                        shininess,
                        lights,
                        triangles: meshes.triangle_count(),
                        gpu: gpu_time,
                        wall,
                        cpu,
                        error: metrics::compare(&image.pixels, &exact.pixels, &mask),
                        pareto: false,
                    });
                }
            }
        }
    }
    mark_pareto(&mut cases);
    Ok(cases)
}

/// Each mode's lit frame over the same frame with no lights, per light count.
struct FloorRow {
    lights: usize,
    /// Per mode: (lit median, floor median).
    modes: Vec<(Duration, Duration)>,
}

fn floors(gpu: &mut GpuBench, settings: &Settings) -> Result<Vec<FloorRow>, String> {
    let target = gpu.target(settings.size, settings.size)?;
    let mut rows = Vec::new();
    for lights in LIGHT_COUNTS {
        let lit = sphere_scene(FLOOR_TESSELLATION, FLOOR_SHININESS, lights);
        let meshes = SceneMeshes::build(&lit).map_err(|e| e.to_string())?;
        gpu.renderer.retain_meshes(&meshes);
        let mut modes = Vec::new();
        for shading in ShadingMode::ALL {
            let lit = Scene {
                shading,
                ..lit.clone()
            };
            let unlit = Scene {
                lights: Vec::new(),
                ..lit.clone()
            };
            let runs = [
                (&lit, RenderOptions::default()),
                (&unlit, RenderOptions::default()),
            ];
            let t = gpu.time_interleaved(&runs, &meshes, &target, settings)?;
            modes.push((t[0].0.median, t[1].0.median));
        }
        rows.push(FloorRow { lights, modes });
    }
    Ok(rows)
}

/// The sweep's sphere under `lights` lights of mixed kinds (attenuated point,
/// spot, directional in turn), and `far` more attenuated point lights too far
/// away to reach it.
pub fn mixed_lights_scene(lights: usize, far: usize) -> Scene {
    let mut scene = sphere_scene(FLOOR_TESSELLATION, FLOOR_SHININESS, lights);
    for (i, light) in scene.lights.iter_mut().enumerate() {
        let position = light.position_at(0.0).unwrap_or(Vec3::Z);
        match i % 3 {
            0 => light.kq = 0.05,
            1 => {
                light.kind = LightKind::Spot {
                    position,
                    direction: -position,
                    inner_deg: 15.0,
                    outer_deg: 30.0,
                    falloff: 1.0,
                };
                light.kl = 0.05;
            }
            _ => {
                light.kind = LightKind::Directional {
                    direction: -position,
                }
            }
        }
    }
    for i in 0..far {
        let angle = i as f32 / far.max(1) as f32 * std::f32::consts::TAU;
        let mut light = Light::point(Vec3::new(angle.cos(), 0.2, angle.sin()) * 2000.0, Vec3::ONE);
        light.kq = 1.0;
        scene.lights.push(light);
    }
    scene
}

/// One row of the variants comparison: the median times of two ways of
/// drawing one scene, frames interleaved.
struct VariantRow {
    label: String,
    slow: Duration,
    fast: Duration,
}

/// Specialised pipelines against the generic one (culling off in both), and
/// culling on against off (specialised in both), Phong shading.
fn variants(gpu: &mut GpuBench, settings: &Settings) -> Result<Vec<VariantRow>, String> {
    let target = gpu.target(settings.size, settings.size)?;
    let generic = RenderOptions {
        specialize: false,
        cull_lights: false,
    };
    let specialised = RenderOptions {
        specialize: true,
        cull_lights: false,
    };
    let mut cases: Vec<(String, Scene, RenderOptions, RenderOptions)> = LIGHT_COUNTS
        .iter()
        .map(|&n| {
            let scene = mixed_lights_scene(n, 0);
            (
                format!("{n} mixed lights: generic / specialised"),
                scene,
                generic,
                specialised,
            )
        })
        .collect();
    cases.push((
        "16 lights, 12 out of range: culling off / on".to_owned(),
        mixed_lights_scene(4, 12),
        specialised,
        RenderOptions::default(),
    ));
    let mut rows = Vec::new();
    for (label, scene, slow, fast) in cases {
        let scene = Scene {
            shading: ShadingMode::Phong,
            ..scene
        };
        let meshes = SceneMeshes::build(&scene).map_err(|e| e.to_string())?;
        gpu.renderer.retain_meshes(&meshes);
        let t = gpu.time_interleaved(
            &[(&scene, slow), (&scene, fast)],
            &meshes,
            &target,
            settings,
        )?;
        rows.push(VariantRow {
            label,
            slow: t[0].0.median,
            fast: t[1].0.median,
        });
    }
    gpu.renderer.options = RenderOptions::default();
    Ok(rows)
}

/// Which sections of the benchmark to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sections {
    /// Everything.
    All,
    /// The local renderer's: the default scene, the sweep, the floors and
    /// the variants (on the GPU).
    Local,
}

/// Writes `text` to the report (a String: writing cannot fail).
fn say(report: &mut String, text: std::fmt::Arguments) {
    let _ = report.write_fmt(text);
}

/// Runs the benchmark's `sections`, writes their CSVs, tables and plots
/// into `out`, and returns the report as Markdown.
pub fn run(quick: bool, sections: Sections, out: &Path) -> Result<String, String> {
    let settings = Settings::new(quick);
    let mut gpu = GpuBench::new()?;
    let mut report = String::new();
    say(
        &mut report,
        format_args!(
            "machine: {}\nadapter: {}\nGPU times: {}\n\n",
            machine(),
            gpu.renderer.adapter_description(),
            gpu.clock()
        ),
    );
    default_scene_times(&mut gpu, &settings, quick, &mut report)?;
    let cases = sweep(&mut gpu, &settings)?;
    sweep_report(&cases, &settings, &mut report);
    let floor_rows = floors(&mut gpu, &settings)?;
    floors_report(&floor_rows, settings.size, &mut report);
    let variant_rows = variants(&mut gpu, &settings)?;
    variants_report(&variant_rows, settings.size, &mut report);

    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let write = |name: &str, bytes: &[u8]| {
        let path = out.join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))
    };
    write("sweep.csv", csv(&cases).as_bytes())?;
    write("sweep.md", sweep_table(&cases).as_bytes())?;
    plot(&cases, &out.join("sweep.png"))?;
    let mut written = vec!["sweep.csv", "sweep.md", "sweep.png"];
    if sections == Sections::All {
        written.extend(radiosity_files(quick, out, &mut report)?);
        let ray_rows = rays_section(quick, &mut report)?;
        write("rays.csv", rays::csv(&ray_rows).as_bytes())?;
        written.push("rays.csv");
        report.push_str(&global::run(quick, out)?);
    }
    say_written(&mut report, out, &written);
    Ok(report)
}

/// `shadelab bench --radiosity`: the radiosity section alone, on the CPU.
pub fn run_radiosity(quick: bool, out: &Path) -> Result<String, String> {
    let mut report = String::new();
    say(&mut report, format_args!("machine: {}\n", machine()));
    let written = radiosity_files(quick, out, &mut report)?;
    say_written(&mut report, out, &written);
    Ok(report)
}

/// The report's last line: the files written into `out`.
fn say_written(report: &mut String, out: &Path, names: &[&str]) {
    let paths: Vec<String> = (names.iter())
        .map(|name| out.join(name).display().to_string())
        .collect();
    say(report, format_args!("\nWrote {}.\n", paths.join(", ")));
}

/// The radiosity section into `report`, its CSV and plot into `out`.
fn radiosity_files(
    quick: bool,
    out: &Path,
    report: &mut String,
) -> Result<[&'static str; 2], String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let box_cases = radiosity_section(quick, report)?;
    let path = out.join("radiosity.csv");
    std::fs::write(&path, radiosity::csv(&box_cases))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    radiosity::plot(&box_cases, &out.join("radiosity.png"))?;
    Ok(["radiosity.csv", "radiosity.png"])
}

/// The default scene's GPU frame time per mode, and the CPU reference's.
fn default_scene_times(
    gpu: &mut GpuBench,
    settings: &Settings,
    quick: bool,
    report: &mut String,
) -> Result<(), String> {
    let scene = Scene::default();
    let meshes = SceneMeshes::build(&scene).map_err(|e| e.to_string())?;
    let target = gpu.target(1280, 720)?;
    say(
        report,
        format_args!(
            "Default scene ({} triangles, 2 point lights), GPU frame time at 1280×720, \
             {} frames after {} warm-up (submit-and-wait wall time beside it):\n\n\
             | shading | median ms | p95 ms | wall median ms |\n| --- | --- | --- | --- |\n",
            meshes.triangle_count(),
            settings.frames,
            settings.warmup
        ),
    );
    for shading in ShadingMode::ALL {
        let scene = Scene {
            shading,
            ..scene.clone()
        };
        let (t, wall) = gpu.time(&scene, &meshes, &target, settings)?;
        say(
            report,
            format_args!(
                "| {shading:?} | {:.2} | {:.2} | {:.2} |\n",
                ms(t.median),
                ms(t.p95),
                ms(wall.median)
            ),
        );
    }
    let cpu_runs = if quick { 3 } else { 7 };
    say(
        report,
        format_args!(
            "\nCPU reference, default scene at 512×512, {cpu_runs} runs on {} threads:\n\n\
             | shading | median ms | p95 ms |\n| --- | --- | --- |\n",
            rayon::current_num_threads()
        ),
    );
    for shading in ShadingMode::ALL {
        let scene = Scene {
            shading,
            ..scene.clone()
        };
        let (t, _) = cpu_reference(&scene, &meshes, 512, cpu_runs)?;
        say(
            report,
            format_args!("| {shading:?} | {:.1} | {:.1} |\n", ms(t.median), ms(t.p95)),
        );
    }
    Ok(())
}

fn sweep_report(cases: &[Case], settings: &Settings, report: &mut String) {
    let size = settings.size;
    say(
        report,
        format_args!(
            "\nSweep: a unit sphere at {size}×{size}, {} tessellations (rings) × shininess {:?} × \
             {:?} point lights × 3 shading modes = {} cases; GPU {} frames after {} warm-up, \
             CPU reference {} run(s) on {} threads; error of the mode's image against the exact \
             sphere, off background and silhouettes.\n",
            TESSELLATIONS.len(),
            SHININESS,
            LIGHT_COUNTS,
            cases.len(),
            settings.frames,
            settings.warmup,
            settings.cpu_runs,
            rayon::current_num_threads()
        ),
    );
    report.push_str(&cheapest_table(cases));
    report.push_str(&equal_time_table(cases));
}

fn floors_report(rows: &[FloorRow], size: u32, report: &mut String) {
    say(
        report,
        format_args!(
            "\nEach mode's frame over its floor, the same {size}×{size} sphere (tessellation \
             {FLOOR_TESSELLATION}, shininess {FLOOR_SHININESS}) drawn with no lights, frames \
             interleaved (median ms in brackets, lit / floor):\n\n\
             | lights | Flat | Gouraud | Phong |\n| --- | --- | --- | --- |\n"
        ),
    );
    for row in rows {
        let cells: Vec<String> = row
            .modes
            .iter()
            .map(|&(lit, floor)| {
                format!(
                    "{:.2}× ({:.2} / {:.2})",
                    lit.as_secs_f64() / floor.as_secs_f64().max(1e-9),
                    ms(lit),
                    ms(floor)
                )
            })
            .collect();
        say(
            report,
            format_args!("| {} | {} |\n", row.lights, cells.join(" | ")),
        );
    }
}

fn variants_report(rows: &[VariantRow], size: u32, report: &mut String) {
    say(
        report,
        format_args!(
            "\nSkipping what a scene does not need: the {size}×{size} sphere in Phong shading, \
             median GPU ms of interleaved frames:\n\n\
             | case | before ms | after ms | before / after |\n| --- | --- | --- | --- |\n"
        ),
    );
    for row in rows {
        say(
            report,
            format_args!(
                "| {} | {:.2} | {:.2} | {:.2}× |\n",
                row.label,
                ms(row.slow),
                ms(row.fast),
                row.slow.as_secs_f64() / row.fast.as_secs_f64().max(1e-9)
            ),
        );
    }
}

/// Radiosity on the Cornell box per patch count (on the CPU).
fn radiosity_section(quick: bool, report: &mut String) -> Result<Vec<radiosity::Case>, String> {
    let (counts, image_size) = if quick {
        (&radiosity::QUICK_PATCH_COUNTS[..], 96)
    } else {
        (&radiosity::PATCH_COUNTS[..], 256)
    };
    let (box_scene, box_meshes) = rays::cornell_box()?;
    let box_cases = radiosity::sweep(&box_scene, &box_meshes, counts, image_size)?;
    say(
        report,
        format_args!(
            "\nRadiosity on the Cornell box, on the CPU ({} threads): per patch count the form \
             factors (the caster, the delta lights and the matrix), each solver's time to a \
             residual of {:.0e} (residuals included), the form-factor matrix and the peak \
             resident memory above the case's start, the caster's any-hit rays per second \
             between patch centroids, and the error of the LU solution's {image_size}×{image_size} \
             image (encoded, flat per patch) against the finest count's:\n\n",
            rayon::current_num_threads(),
            radiosity::TOLERANCE
        ),
    );
    report.push_str(&radiosity::table(&box_cases));
    reuse_report(quick, report, &box_scene, &box_meshes)?;
    Ok(box_cases)
}

/// What each change costs radiosity (what it keeps), on the lecture's scene
/// and the Cornell box.
fn reuse_report(
    quick: bool,
    report: &mut String,
    box_scene: &Scene,
    box_meshes: &SceneMeshes,
) -> Result<(), String> {
    // The lecture's scene has 2,816 triangles: its default patch count.
    let (lecture_counts, box_counts): (&[usize], &[usize]) = if quick {
        (&[2816], &[400])
    } else {
        (&[2816, 5632], &[1000, 2000, 4000])
    };
    let lecture = Scene::default();
    let lecture_meshes = SceneMeshes::build(&lecture).map_err(|e| e.to_string())?;
    for (name, scene, meshes, counts) in [
        (
            "the lecture's scene",
            &lecture,
            &lecture_meshes,
            lecture_counts,
        ),
        ("the Cornell box", box_scene, box_meshes, box_counts),
    ] {
        say(
            report,
            format_args!(
                "\nRadiosity re-solves on {name} (LU): a full solve, then from it the solve \
                 after the lights move by the animation's next thirtieth of a second (E and a \
                 back-substitution with the kept factors) and after every reflectance is \
                 scaled by 0.9 (F kept, a new factorization), and what a solve keeps:\n\n"
            ),
        );
        report.push_str(&radiosity::reuse_table(&radiosity::reuse(
            scene, meshes, counts,
        )?));
    }
    Ok(())
}

/// The ray caster's rays per second (on the CPU).
fn rays_section(quick: bool, report: &mut String) -> Result<Vec<rays::Row>, String> {
    let (ray_size, ray_seconds) = if quick { (256, 0.2) } else { (512, 1.0) };
    let ray_rows = rays::measure(&rays::workloads(ray_size)?, ray_seconds)?;
    say(
        report,
        format_args!(
            "\nThe ray caster (f32 BVH, 4 wide), rays made beforehand at {ray_size}×{ray_size} \
             (one camera ray a pixel center; from each primary hit a cosine-distributed bounce \
             and a shadow ray to a point on a light), each set cast for at least {ray_seconds} s \
             on {} threads and on 1:\n\n",
            rayon::current_num_threads()
        ),
    );
    report.push_str(&rays::table(&ray_rows));
    if !ray_rows.iter().any(|row| row.scene == "bunny") {
        say(
            report,
            format_args!("\n(No bunny: {} is not on this machine.)\n", rays::BUNNY),
        );
    }
    Ok(ray_rows)
}

/// The cheapest case of each mode whose RMSE is at most one 8-bit step.
fn cheapest_table(cases: &[Case]) -> String {
    let mut table = String::from(
        "\nCheapest tessellation (GPU median ms) with RMSE ≤ 1/255, per scene:\n\n\
         | shininess | lights | Flat | Gouraud | Phong |\n| --- | --- | --- | --- | --- |\n",
    );
    for shininess in SHININESS {
        for lights in LIGHT_COUNTS {
            let cells: Vec<String> = ShadingMode::ALL
                .iter()
                .map(|&shading| {
                    cases
                        .iter()
                        .filter(|c| {
                            c.shading == shading
                                && c.shininess == shininess
                                && c.lights == lights
                                && c.error.rmse <= 1.0 / 255.0
                        })
                        .min_by_key(|c| c.gpu.median)
                        .map_or("—".into(), |c| {
                            format!("{} ({:.2} ms)", c.tessellation, ms(c.gpu.median))
                        })
                })
                .collect();
            table.push_str(&format!(
                "| {shininess} | {lights} | {} |\n",
                cells.join(" | ")
            ));
        }
    }
    table
}

/// Where Gouraud beats Phong at equal time: the Gouraud cases with less
/// error than every Phong case that is as fast or faster (and there is one:
/// below Phong's cheapest frame only Gouraud fits, which proves nothing).
fn equal_time_table(cases: &[Case]) -> String {
    let mut table = String::from(
        "\nGouraud tessellations with less error than every Phong case that is as fast or \
         faster (— : none):\n\n\
         | shininess | lights | Phong's cheapest frame ms | Gouraud wins at |\n\
         | --- | --- | --- | --- |\n",
    );
    for shininess in SHININESS {
        for lights in LIGHT_COUNTS {
            let scene = |shading| {
                cases.iter().filter(move |c| {
                    c.shading == shading && c.shininess == shininess && c.lights == lights
                })
            };
            let Some(cheapest) = scene(ShadingMode::Phong).map(|p| p.gpu.median).min() else {
                continue;
            };
            let wins: Vec<String> = scene(ShadingMode::Gouraud)
                .filter(|g| {
                    g.gpu.median >= cheapest
                        && scene(ShadingMode::Phong)
                            .filter(|p| p.gpu.median <= g.gpu.median)
                            .all(|p| g.error.rmse < p.error.rmse)
                })
                .map(|g| g.tessellation.to_string())
                .collect();
            let wins = if wins.is_empty() {
                "—".to_owned()
            } else {
                wins.join(", ")
            };
            table.push_str(&format!(
                "| {shininess} | {lights} | {:.2} | {wins} |\n",
                ms(cheapest)
            ));
        }
    }
    table
}

const CSV_HEADER: &str = "shading,tessellation,triangles,shininess,lights,gpu_median_ms,gpu_p95_ms,\
wall_median_ms,cpu_median_ms,rmse,psnr_db,max_abs,mean_abs,share_over_1,share_over_4,flip,pixels,pareto";

fn csv(cases: &[Case]) -> String {
    let mut out = format!("{CSV_HEADER}\n");
    for c in cases {
        let e = &c.error;
        out.push_str(&format!(
            "{:?},{},{},{},{},{:.4},{:.4},{:.4},{:.3},{:.6e},{:.3},{:.6e},{:.6e},{:.6},{:.6},{:.6},{},{}\n",
            c.shading,
            c.tessellation,
            c.triangles,
            c.shininess,
            c.lights,
            ms(c.gpu.median),
            ms(c.gpu.p95),
            ms(c.wall.median),
            ms(c.cpu.median),
            e.rmse,
            e.psnr,
            e.max_abs,
            e.mean_abs,
            e.share_over_1,
            e.share_over_4,
            e.flip,
            e.pixels,
            c.pareto
        ));
    }
    out
}

fn sweep_table(cases: &[Case]) -> String {
    let mut out = String::from(
        "| shininess | lights | shading | tessellation | triangles | GPU median ms | GPU p95 ms | \
         CPU ms | RMSE | PSNR dB | > 1/255 | > 4/255 | FLIP | Pareto |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for c in cases {
        let e = &c.error;
        out.push_str(&format!(
            "| {} | {} | {:?} | {} | {} | {:.2} | {:.2} | {:.1} | {:.5} | {:.1} | {:.1}% | {:.1}% | {:.4} | {} |\n",
            c.shininess,
            c.lights,
            c.shading,
            c.tessellation,
            c.triangles,
            ms(c.gpu.median),
            ms(c.gpu.p95),
            ms(c.cpu.median),
            e.rmse,
            e.psnr,
            e.share_over_1 * 100.0,
            e.share_over_4 * 100.0,
            e.flip,
            if c.pareto { "✓" } else { "" }
        ));
    }
    out
}
/// Error (RMSE, log) against GPU frame time (log), one panel per scene, each
/// mode's Pareto frontier drawn as a line through its frontier points.
fn plot(cases: &[Case], path: &Path) -> Result<(), String> {
    use plotters::prelude::*;

    save_plot(
        path,
        (1800u32, 1250u32),
        "Error against the exact sphere vs GPU frame time (lines: each mode's Pareto frontier; labels: tessellation)",
        |root| {
            let err = |e: DrawingAreaErrorKind<_>| e.to_string();
            let colors = [
                RGBColor(230, 120, 20),
                RGBColor(30, 110, 200),
                RGBColor(30, 160, 70),
            ];
            let panels = root.split_evenly((SHININESS.len(), LIGHT_COUNTS.len()));
            for (panel, (shininess, lights)) in panels.iter().zip(
                SHININESS
                    .iter()
                    .flat_map(|&s| LIGHT_COUNTS.iter().map(move |&l| (s, l))),
            ) {
                let scene: Vec<&Case> = cases
                    .iter()
                    .filter(|c| c.shininess == shininess && c.lights == lights)
                    .collect();
                let time = |c: &Case| ms(c.gpu.median).max(1e-3);
                let error = |c: &Case| c.error.rmse.max(1e-7);
                let range = |values: Vec<f64>| {
                    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = values.iter().copied().fold(0.0, f64::max);
                    (lo / 1.3)..(hi * 1.3)
                };
                let x = range(scene.iter().map(|c| time(c)).collect());
                let y = range(scene.iter().map(|c| error(c)).collect());
                let mut chart = ChartBuilder::on(panel)
                    .caption(
                        format!("shininess {shininess}, {lights} light(s)"),
                        ("sans-serif", 20),
                    )
                    .margin(8)
                    .x_label_area_size(36)
                    .y_label_area_size(60)
                    .build_cartesian_2d(x.log_scale(), y.log_scale())
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc("GPU frame ms")
                    .y_desc("RMSE")
                    .x_labels(6)
                    .y_labels(6)
                    .x_label_formatter(&|&v| significant(v))
                    .y_label_formatter(&|v| format!("{v:.0e}"))
                    .light_line_style(WHITE)
                    .label_style(("sans-serif", 13))
                    .draw()
                    .map_err(err)?;
                for (mode, color) in ShadingMode::ALL.iter().zip(colors) {
                    let of_mode: Vec<&&Case> =
                        scene.iter().filter(|c| c.shading == *mode).collect();
                    let mut frontier: Vec<(f64, f64, u32)> = of_mode
                        .iter()
                        .filter(|c| c.pareto)
                        .map(|c| (time(c), error(c), c.tessellation))
                        .collect();
                    frontier.sort_by(|a, b| a.0.total_cmp(&b.0));
                    chart
                        .draw_series(LineSeries::new(
                            frontier.iter().map(|&(t, e, _)| (t, e)),
                            color.stroke_width(2),
                        ))
                        .map_err(err)?
                        .label(format!("{mode:?}"))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                        });
                    chart
                        .draw_series(of_mode.iter().map(|c| {
                            let style = if c.pareto {
                                color.filled()
                            } else {
                                color.stroke_width(1)
                            };
                            Circle::new((time(c), error(c)), 4, style)
                        }))
                        .map_err(err)?;
                    // Labels beside the points, not under them.
                    chart
                        .draw_series(frontier.iter().map(|&(t, e, n)| {
                            EmptyElement::at((t, e))
                                + Text::new(
                                    n.to_string(),
                                    (5, -14),
                                    ("sans-serif", 12).into_font().color(&color),
                                )
                        }))
                        .map_err(err)?;
                }
                draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
            }
            Ok(())
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_labels_have_two_significant_digits() {
        assert_eq!(significant(2.54), "2.5");
        assert_eq!(significant(25.4), "25");
        assert_eq!(significant(0.254), "0.25");
    }

    #[test]
    fn percentiles_pick_the_right_samples() {
        let samples: Vec<Duration> = (1..=20).rev().map(Duration::from_millis).collect();
        let t = Timing::of(samples);
        assert_eq!(t.median, Duration::from_millis(11));
        assert_eq!(t.p95, Duration::from_millis(19));
    }

    fn case(shading: ShadingMode, gpu_ms: u64, rmse: f64) -> Case {
        let t = Timing::of(vec![Duration::from_millis(gpu_ms)]);
        let error = metrics::compare(&[glam::DVec3::ZERO], &[glam::DVec3::ZERO], &Mask::all(1, 1));
        Case {
            shading,
            tessellation: gpu_ms as u32,
            shininess: 64.0,
            lights: 1,
            triangles: 0,
            gpu: t,
            wall: t,
            cpu: t,
            error: ErrorMetrics { rmse, ..error },
            pareto: false,
        }
    }

    #[test]
    fn the_frontier_keeps_only_undominated_cases_of_each_mode() {
        let mut cases = vec![
            case(ShadingMode::Phong, 1, 0.1),
            case(ShadingMode::Phong, 2, 0.05),
            case(ShadingMode::Phong, 3, 0.07),
            case(ShadingMode::Phong, 4, 0.01),
            case(ShadingMode::Gouraud, 5, 0.2),
        ];
        mark_pareto(&mut cases);
        let flags: Vec<bool> = cases.iter().map(|c| c.pareto).collect();
        // (3 ms, 0.07) is dominated by (2 ms, 0.05); Gouraud is judged alone.
        assert_eq!(flags, [true, true, false, true, true]);
        // Gouraud at 5 ms has more error than Phong at 4 ms: no win.
        assert!(equal_time_table(&cases).contains("| 64 | 1 | 1.00 | — |"));
        // Faster than Phong's cheapest frame proves nothing; at 2 ms it beats
        // every Phong case that fits.
        let early = case(ShadingMode::Gouraud, 0, 0.001);
        let mut fast = case(ShadingMode::Gouraud, 2, 0.001);
        fast.tessellation = 7;
        let table = equal_time_table(&[cases, vec![early, fast]].concat());
        assert!(table.contains("| 64 | 1 | 1.00 | 7 |"), "{table}");
    }
}

#[cfg(test)]
mod variant_tests {
    use super::*;

    #[test]
    fn the_mixed_scene_has_every_kind_and_far_lights() {
        let scene = mixed_lights_scene(4, 12);
        assert_eq!(scene.lights.len(), 16);
        assert_eq!(scene.validate(), Ok(()));
        let kinds = |f: fn(&LightKind) -> bool| scene.lights.iter().filter(|l| f(&l.kind)).count();
        assert_eq!(kinds(|k| matches!(k, LightKind::Spot { .. })), 1);
        assert_eq!(kinds(|k| matches!(k, LightKind::Directional { .. })), 1);
        assert_eq!(kinds(|k| matches!(k, LightKind::Point { .. })), 14);
    }
}
