//! The traced methods in the editor, ray tracing, path tracing and photon
//! mapping: the
//! image is made on the CPU on a background [`LatestJob`] for the scene and
//! camera as they are, and painted over the viewport. While the camera or
//! the scene changes, a quarter-resolution preview comes first, then the
//! full image: moving the camera shows a coarse frame, never a frozen one.
//!
//! Photon mapping (photon_view.rs) is made the same way, its photon maps
//! kept between images of the same lit scene.
//!
//! Path tracing is progressive (SPEC.md 8.4): each request of the job is
//! one pass, a sample a pixel (a few at small sizes) numbered on from the
//! samples so far and merged into their mean, so that the image refines
//! pass by pass until the target; any change of what the image shows
//! starts it again from the preview.

use std::sync::Arc;
use std::time::Instant;

use super::background::{in_background, tracing_in_background};
use super::photon_view::{self, Maps, MapsCache};
use super::shared::Shared;
use super::tracing::{TraceKey, Tracer, display_image, sampler_choice};
use crate::global::sampler::SamplerKind;
use crate::global::{self, MethodSettings, pathtrace, photon, raytrace};
use crate::jobs::{JobStatus, LatestJob, Progress};
use crate::mesh::SceneMeshes;
use crate::scene::Method;
use crate::scene::Scene;

/// Preview images are this many times smaller a side.
const PREVIEW_SCALE: u32 = 4;
/// A path-tracing pass traces at least this many paths (more than one a
/// pixel at small sizes, the preview's): a pass much shorter than a frame
/// spends its time waiting for the window to ask for the next.
const PASS_PATHS: u32 = 1 << 16;

/// Path tracing's settings in the editor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathSettings {
    /// The passes stop when every pixel has this many samples; `None`:
    /// they go on until stopped.
    pub target: Option<u32>,
    /// The most bounces a path takes ([`pathtrace::Settings::depth`]).
    pub depth: u32,
    /// Where the random numbers come from.
    pub seed: u64,
    /// [`pathtrace::Settings::nee`].
    pub nee: bool,
    /// [`pathtrace::Settings::mis`].
    pub mis: bool,
    /// [`pathtrace::Settings::sampler`].
    pub sampler: SamplerKind,
}

impl Default for PathSettings {
    fn default() -> Self {
        let defaults = pathtrace::Settings::default();
        Self {
            target: Some(256),
            depth: defaults.depth,
            seed: defaults.seed,
            nee: defaults.nee,
            mis: defaults.mis,
            sampler: defaults.sampler,
        }
    }
}

/// A request of the job: the image, and the samples a pixel it will hold.
type JobKey = (TraceKey, u32);

/// A finished image (for path tracing, the passes so far): what the
/// display shows, and what was spent on it.
pub struct Traced {
    pub display: egui::ColorImage,
    /// Samples a pixel.
    pub samples: u32,
    /// Rays cast, all passes together.
    pub rays: u64,
    /// Seconds spent tracing, all passes together.
    pub seconds: f64,
    /// Path tracing: the mean and variance so far, to go on from.
    accumulated: Option<Accumulated>,
    /// Photon mapping: the stored photons this image's eye sees.
    pub dots: Option<photon_view::Dots>,
}

impl Traced {
    /// An image made in one go, of `samples` a pixel.
    fn new(display: egui::ColorImage, samples: u32, rays: u64, seconds: f64) -> Self {
        Self {
            display,
            samples,
            rays,
            seconds,
            accumulated: None,
            dots: None,
        }
    }
}

struct Accumulated {
    image: crate::global::image::Image,
    /// The object each pixel center shows, for the encoding; traced once
    /// for the image's first pass.
    object_ids: Arc<Vec<u32>>,
}

impl Traced {
    /// Path tracing: the estimated standard error of a pixel's mean (root
    /// mean square over the pixels) as a share of the image's mean
    /// radiance; `None` before there are two samples to estimate it from.
    pub fn relative_error(&self) -> Option<f64> {
        let image = &self.accumulated.as_ref()?.image;
        let count = 3 * image.pixels.len();
        let mean = image.pixels.iter().map(|p| p.element_sum()).sum::<f64>() / count as f64;
        (image.samples >= 2 && mean > 0.0).then(|| image.standard_error() / mean)
    }

    /// Path tracing: the mean linear radiance of each pixel so far.
    pub fn path_image(&self) -> Option<&crate::global::image::Image> {
        self.accumulated.as_ref().map(|a| &a.image)
    }
}

type TraceResult = Result<Arc<Traced>, String>;

/// The traced methods' settings, background job and texture.
#[derive(Default)]
pub struct TracedView {
    /// Ray tracing's.
    pub settings: raytrace::Settings,
    pub path: PathSettings,
    pub photon: photon::Settings,
    /// Draw the stored photons over the photon-mapped view.
    pub show_photons: bool,
    /// The last photon maps built.
    maps: MapsCache,
    restarts: u64,
    job: Option<LatestJob<JobKey, TraceResult>>,
    /// Whether the last request was for a full image.
    full_in_flight: bool,
    /// The image stopped by the user (Escape): no more passes until what
    /// it shows changes, or Resume.
    stopped: Option<TraceKey>,
    /// The one texture the view paints, and the request it shows.
    texture: Option<(JobKey, egui::TextureHandle)>,
    /// Images sent to the texture so far.
    uploads: u64,
}

impl TracedView {
    /// The last photon maps built (for any scene).
    pub fn photon_maps(&self) -> Option<Arc<Maps>> {
        self.maps.last()
    }

    /// The photon maps of the image in view, once built.
    pub fn maps_in_view(&self, shared: &Shared) -> Option<Arc<Maps>> {
        let key = self.wanted(shared)?;
        match key.tracer {
            Tracer::Photon(settings) => self.maps.of(&key, &settings),
            _ => None,
        }
    }

    /// Whether an image (or a pass, or photon maps) is being traced.
    pub(super) fn is_running(&mut self) -> bool {
        self.job.as_mut().is_some_and(LatestJob::is_running)
    }

    /// The newest finished image and what it was traced for.
    pub fn latest(&mut self) -> Option<(TraceKey, Arc<Traced>)> {
        let finished = self.job.as_mut()?.latest()?;
        let traced = finished.value.as_ref().ok()?;
        Some((finished.key.0.clone(), Arc::clone(traced)))
    }

    /// Starts path tracing's image again from its first sample.
    pub fn restart(&mut self) {
        self.restarts += 1;
        self.stopped = None;
    }

    /// How many images were sent to the view's texture: one a finished
    /// image or pass, none while nothing new is finished.
    pub fn uploads(&self) -> u64 {
        self.uploads
    }

    /// The samples a pixel path tracing stops at.
    fn target(&self) -> u32 {
        self.path.target.unwrap_or(u32::MAX)
    }
}

/// Whether `method` is drawn by this view.
fn is_traced(method: Method) -> bool {
    matches!(
        method,
        Method::RayTracing | Method::PathTracing | Method::PhotonMapping
    )
}

impl TracedView {
    /// The traced method the viewport shows, and the slot it is in.
    fn slot(&self, shared: &Shared) -> Option<(usize, Method)> {
        (0..2)
            .map(|slot| (slot, shared.slot_method(slot)))
            .find(|&(_, method)| is_traced(method))
    }

    fn key(&self, shared: &Shared, method: Method, size: [u32; 2]) -> TraceKey {
        let view = self;
        let tracer = match method {
            Method::PathTracing => Tracer::Path {
                settings: pathtrace::Settings {
                    depth: view.path.depth,
                    seed: view.path.seed,
                    nee: view.path.nee,
                    mis: view.path.mis,
                    sampler: view.path.sampler,
                    ..Default::default()
                },
                restarts: view.restarts,
            },
            Method::PhotonMapping => Tracer::Photon(view.photon),
            _ => Tracer::Ray(view.settings),
        };
        TraceKey {
            scene: shared.scene.clone(),
            time: shared.time,
            size,
            tracer,
            mesh_generation: shared.mesh_generation,
        }
    }

    /// The full-size key of the traced view, if one is shown.
    pub fn wanted(&self, shared: &Shared) -> Option<TraceKey> {
        let (slot, method) = self.slot(shared)?;
        Some(self.key(shared, method, shared.view_size(slot)?))
    }

    /// The full image of the current scene, if one is finished (for path
    /// tracing, the passes so far).
    pub fn current(&mut self, shared: &Shared) -> Option<(TraceKey, Arc<Traced>)> {
        let wanted = self.wanted(shared)?;
        self.latest().filter(|(key, _)| *key == wanted)
    }

    /// The status bar's words for a traced method: where its image of the
    /// scene as it is now stands ("Path tracing · 23/256 spp · ≤29 %").
    pub fn state(&mut self, shared: &Shared, method: Method) -> String {
        let name = method.name();
        let finished = self.finished(shared);
        let running = self.is_running();
        match (method, self.current(shared)) {
            (Method::PathTracing, Some((key, traced))) => {
                let target = (self.path.target).map_or("no limit".to_owned(), |t| t.to_string());
                let sign = error_sign(self.path.sampler);
                let error = (traced.relative_error())
                    .map_or(String::new(), |e| format!(" · {sign}{:.0} %", e * 100.0));
                let state = match (finished, self.stopped.as_ref() == Some(&key)) {
                    (_, true) => " · stopped",
                    (true, false) => " · done",
                    (false, false) => "",
                };
                format!("{name} · {}/{target} spp{error}{state}", traced.samples)
            }
            (_, Some((_, traced))) if finished => {
                format!("{name} · done in {:.1} s", traced.seconds)
            }
            _ if running => format!("{name} · tracing…"),
            _ => format!("{name} · waiting"),
        }
    }

    /// Whether the traced view shows the full image of the scene as it is
    /// now (for path tracing, its first pass at least; any full image while
    /// playing), or is not shown.
    pub fn ready(&mut self, shared: &Shared) -> bool {
        if self.slot(shared).is_none() {
            return true;
        }
        let Some(wanted) = self.wanted(shared) else {
            return false;
        };
        let playing = shared.playing;
        self.latest()
            .is_some_and(|(key, _)| key.size == wanted.size && (playing || key == wanted))
    }

    /// Whether the traced view is done: ready, and for path tracing at its
    /// target (or stopped). A screenshot waits for this.
    pub fn finished(&mut self, shared: &Shared) -> bool {
        if !self.ready(shared) {
            return false;
        }
        let Some(wanted) = self.wanted(shared) else {
            return true;
        };
        if !matches!(wanted.tracer, Tracer::Path { .. }) || self.stopped == Some(wanted) {
            return true;
        }
        let target = self.target();
        self.latest()
            .is_none_or(|(_, traced)| traced.samples >= target)
    }

    /// Asks for the image of the scene as it is at `size` (a preview first
    /// when the last finished image is of another scene or camera; for path
    /// tracing then pass after pass up to the target), and paints the
    /// newest finished one over `rect`, with a note of where it stands.
    pub fn paint(
        &mut self,
        shared: &Shared,
        ui: &egui::Ui,
        rect: egui::Rect,
        method: Method,
        size: [u32; 2],
    ) {
        let Some(meshes) = shared.meshes.clone() else {
            return;
        };
        let full = self.key(shared, method, size);
        let preview = self.key(shared, method, size.map(|s| (s / PREVIEW_SCALE).max(1)));
        let target = match full.tracer {
            Tracer::Path { .. } => self.target(),
            Tracer::Ray(_) | Tracer::Photon(_) => first(&full, 1),
        };
        let escape = shared.free_escape();
        let shown = self.request(ui, meshes, (&full, &preview), target, escape);
        self.upload(ui, rect);
        if let Some((_, texture)) = &self.texture {
            egui::Image::new((texture.id(), rect.size())).paint_at(ui, rect);
        }
        // The dots of the image shown, seen from its camera: while a new
        // view is traced, the last image and its dots stay together.
        if self.show_photons
            && let Some(finished) = self.job.as_mut().and_then(LatestJob::latest)
            && let Ok(traced) = &finished.value
            && let Some(dots) = &traced.dots
        {
            photon_view::paint_photons(ui, rect, &finished.key.0.scene.camera, dots);
        }
        if let Some(note) = self.note(&full, shown.as_ref(), target, method) {
            super::overlays::paint_note(ui, rect, 0, note);
        }
    }

    /// Requests what comes next for the view `full`, unless stopped: the
    /// next pass once its full image is shown, its full image once a
    /// preview of it is, else a `preview`. Escape stops the job. Returns
    /// the newest finished image and its key.
    fn request(
        &mut self,
        ui: &egui::Ui,
        meshes: SceneMeshes,
        (full, preview): (&TraceKey, &TraceKey),
        target: u32,
        escape: bool,
    ) -> Option<(TraceKey, Arc<Traced>)> {
        let size = full.size;
        let stopped = self.stopped.as_ref() == Some(full);
        let job = self.job.get_or_insert_with(|| {
            let ctx = ui.ctx().clone();
            LatestJob::new("tracing", move || ctx.request_repaint())
        });
        let shown = job
            .latest()
            .and_then(|f| Some((f.key.0.clone(), Arc::clone(f.value.as_ref().ok()?))));
        // The full image (path tracing: its passes so far) is shown: go on
        // to the target. A preview of this view is: the full image (its
        // first pass). Otherwise a preview.
        let (key, previous) = match &shown {
            Some((key, traced)) if key == full => {
                let more = matches!(full.tracer, Tracer::Path { .. }) && traced.samples < target;
                let samples = traced.samples + pass_samples(size, target - traced.samples);
                let next = more.then(|| (full.clone(), samples));
                (next, Some(Arc::clone(traced)))
            }
            Some((key, _)) if key.same_view(full) => {
                (Some((full.clone(), first(full, target))), None)
            }
            _ => (Some((preview.clone(), first(preview, target))), None),
        };
        if let Some(key) = key.filter(|k| !stopped && job.wants(k)) {
            // A full image of a view left behind is worth nothing and slow:
            // stopped. A preview in flight finishes (stopping each one as
            // the camera moves would never show any).
            let is_full = key.0.size == size;
            if !is_full && std::mem::take(&mut self.full_in_flight) {
                job.cancel();
            }
            self.full_in_flight = is_full;
            let maps = self.maps.clone();
            let progressive = matches!(key.0.tracer, Tracer::Path { .. });
            job.request(key.clone(), move |progress| {
                let work = || trace(&key, &meshes, previous, &maps, progress);
                if progressive {
                    tracing_in_background(work)
                } else {
                    in_background(work)
                }
            });
        }
        if escape && matches!(job.status(), JobStatus::Running { .. }) {
            job.cancel();
            self.stopped = Some(full.clone());
        }
        shown
    }

    /// Sends the newest finished image to the texture unless it is there
    /// already, or writes over `rect` why tracing failed.
    fn upload(&mut self, ui: &egui::Ui, rect: egui::Rect) {
        let Some(finished) = self.job.as_mut().and_then(LatestJob::latest) else {
            return;
        };
        let stale = self
            .texture
            .as_ref()
            .is_none_or(|(k, _)| *k != finished.key);
        match &finished.value {
            Ok(traced) if stale => {
                self.uploads += 1;
                let (image, options) = (traced.display.clone(), egui::TextureOptions::LINEAR);
                match &mut self.texture {
                    Some((key, texture)) => {
                        texture.set(image, options);
                        *key = finished.key.clone();
                    }
                    None => {
                        let texture = ui.ctx().load_texture("traced", image, options);
                        self.texture = Some((finished.key.clone(), texture));
                    }
                }
            }
            Err(error) => {
                ui.painter().text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    error,
                    egui::FontId::proportional(14.0),
                    ui.visuals().error_fg_color,
                );
            }
            Ok(_) => {}
        }
    }

    /// Where the view `full` stands: for path tracing, the passes of the
    /// image shown (a preview, stopped or done); else the job's progress.
    fn note(
        &mut self,
        full: &TraceKey,
        shown: Option<&(TraceKey, Arc<Traced>)>,
        target: u32,
        method: Method,
    ) -> Option<String> {
        let status = self.job.as_mut().map_or(JobStatus::Idle, LatestJob::status);
        match (&full.tracer, shown) {
            (Tracer::Path { .. }, Some((key, traced))) if key.same_view(full) => {
                let state = if key.size != full.size {
                    "preview: "
                } else if self.stopped.as_ref() == Some(full) {
                    "stopped: "
                } else if traced.samples >= target {
                    "done: "
                } else {
                    ""
                };
                Some(path_note(traced, state, &self.path, false))
            }
            _ => match status {
                JobStatus::Running { fraction, elapsed } => Some(format!(
                    "{} {:.0} % · {:.1} s",
                    method.name(),
                    fraction.unwrap_or(0.0) * 100.0,
                    elapsed.as_secs_f64()
                )),
                JobStatus::Idle => None,
            },
        }
    }

    /// The Ray tracing settings of the side panel.
    pub fn ray_panel(&mut self, ui: &mut egui::Ui) {
        let settings = &mut self.settings;
        ui.add(egui::Slider::new(&mut settings.depth, 0..=raytrace::MAX_DEPTH).text("depth"))
            .on_hover_text(
                "Mirror and refraction bounces after the first hit (SPEC 8.3): 0 shows no \
                 reflections; each bounce adds Km times the reflected color and Kt times the refracted",
            );
        ui.add(egui::Slider::new(&mut settings.samples, 1..=16).text("samples per pixel"))
            .on_hover_text(
                "Anti-aliasing: 1 traces the pixel center exactly; more are jittered over the \
                 pixel and averaged",
            );
        ui.add(
            egui::Slider::new(&mut settings.light_samples, 0..=256)
                .logarithmic(true)
                .text("area light samples"),
        )
        .on_hover_text(
            "Shadow rays at each hit to points on the emitting surfaces (distribution ray \
             tracing): soft shadows, direct light only; 0 leaves the area lights out, as in \
             Whitted's tracer, so only point, spot and directional lights light the scene",
        );
        ui.add_enabled_ui(settings.samples > 1, |ui| {
            sampler_choice(ui, "ray", &mut settings.sampler);
        });
    }

    /// The Path tracing settings of the side panel, and where the image
    /// stands.
    pub fn path_panel(&mut self, ui: &mut egui::Ui, shared: &Shared) {
        let wanted = self.wanted(shared);
        let view = self;
        let path = &mut view.path;
        ui.horizontal(|ui| {
            let mut limited = path.target.is_some();
            let mut target = path.target.unwrap_or(256);
            ui.checkbox(&mut limited, "stop at")
                .on_hover_text("Off: the passes go on until stopped (Escape)");
            ui.add_enabled(
                limited,
                egui::Slider::new(&mut target, 1..=pathtrace::MAX_SAMPLES)
                    .logarithmic(true)
                    .text("samples per pixel"),
            )
            .on_hover_text(
                "Each pass adds one sample (a path through a point of the pixel) to every \
                 pixel; the error falls as 1/√samples, or faster with Sobol points. Raising the \
                 target goes on from the samples so far",
            );
            path.target = limited.then_some(target);
        });
        ui.add(
            egui::Slider::new(&mut path.depth, 0..=pathtrace::MAX_DEPTH)
                .logarithmic(true)
                .text("depth (bounces)"),
        )
        .on_hover_text(
            "The most bounces after the camera ray's hit: 0 is emission and direct light \
             only. Russian roulette ends nearly every path after a few bounces, so past \
             about 10 this changes little",
        );
        ui.checkbox(&mut path.nee, "Next-event estimation")
            .on_hover_text(
                "At every diffuse or glossy hit, a shadow ray to each point light and to a \
                 point on an emitter: much less noise at the same samples. Unbiased on or off; \
                 off, light is only found by bounces that happen to hit an emitter, so point, \
                 spot and directional lights (which no bounce can hit) give nothing",
            );
        let mis = "Area lights (emitters) reached both by the shadow ray and by the bounce, \
                   each weighted by the power heuristic: the shadow ray is good for small \
                   emitters, the bounce for glossy surfaces facing large ones, and MIS keeps \
                   whichever is better. Unbiased on or off; it only matters for area lights";
        ui.add_enabled(
            path.nee,
            egui::Checkbox::new(&mut path.mis, "Multiple importance sampling"),
        )
        .on_hover_text(mis)
        .on_disabled_hover_text(format!("{mis}. Greyed out: it needs next-event estimation"));
        sampler_choice(ui, "path", &mut view.path.sampler);
        ui.horizontal(|ui| {
            ui.add(egui::DragValue::new(&mut view.path.seed))
                .on_hover_text("Where the random numbers come from: another seed, other noise");
            ui.label("seed");
            if ui
                .button("Restart")
                .on_hover_text("Start the image again from its first sample")
                .clicked()
            {
                view.restart();
            }
            if ui
                .add_enabled(view.stopped.is_some(), egui::Button::new("Resume"))
                .on_hover_text("Go on from the samples so far after Escape stopped the passes")
                .clicked()
            {
                view.stopped = None;
            }
        });
        let shown = view.latest().filter(|(key, _)| {
            matches!(key.tracer, Tracer::Path { .. }) && Some(key) == wanted.as_ref()
        });
        if let Some((_, traced)) = shown {
            ui.label(path_note(&traced, "", &view.path, true))
                .on_hover_text(
                    "Samples a pixel so far; tracing time; the estimated standard error of a \
                     pixel's mean (root mean square over the pixels) over the mean radiance, \
                     from the samples' variance: exact for independent numbers, an upper bound \
                     for Sobol points, whose error is lower; rays (camera, bounce and shadow) a \
                     second",
                );
        }
    }
}

/// How the short notes mark the error: "≤" a bound, "±" a standard error
/// ([`SamplerKind::error_is_bound`]).
fn error_sign(sampler: SamplerKind) -> &'static str {
    if sampler.error_is_bound() {
        "≤"
    } else {
        "±"
    }
}

/// Where a path-traced image stands: in a short line over the viewport
/// (a pane may be narrow), or in full in the panel.
fn path_note(traced: &Traced, state: &str, path: &PathSettings, full: bool) -> String {
    let target = path.target.map_or("no limit".to_owned(), |t| t.to_string());
    let samples = format!("{state}{} / {target}", traced.samples);
    let (error, seconds) = (traced.relative_error(), traced.seconds);
    if !full {
        let sign = error_sign(path.sampler);
        let error = error.map_or(String::new(), |e| format!(" · {sign}{:.1} %", e * 100.0));
        return format!("{samples} spp · {seconds:.1} s{error}");
    }
    let error = error.map_or("error: 2 samples needed".to_owned(), |e| {
        match path.sampler.error_is_bound() {
            true => format!("error at most {:.2} % of the mean", e * 100.0),
            false => format!("standard error {:.2} % of the mean", e * 100.0),
        }
    });
    format!(
        "{samples} samples per pixel · {seconds:.1} s · {error} · {:.2} Mrays/s",
        traced.rays as f64 / seconds.max(1e-9) / 1e6
    )
}

/// The samples a pixel of `key`'s first image: ray tracing's setting; path
/// tracing's first pass.
fn first(key: &TraceKey, target: u32) -> u32 {
    match key.tracer {
        Tracer::Ray(settings) => settings.samples,
        Tracer::Photon(settings) => settings.samples,
        Tracer::Path { .. } => pass_samples(key.size, target),
    }
}

/// The samples a pixel of one path-tracing pass at `size`: one, more where
/// the image is small (see [`PASS_PATHS`]), at most `left`.
fn pass_samples(size: [u32; 2], left: u32) -> u32 {
    let pixels = (size[0] * size[1]).max(1);
    (PASS_PATHS / pixels).clamp(1, left.max(1))
}

/// Traces what `key` asks for: ray tracing's image, path tracing's
/// `previous` passes (none for the first) and one more, merged, or photon
/// mapping's image with the `maps` of its lit scene. `None` once cancelled.
fn trace(
    (key, samples): &JobKey,
    meshes: &SceneMeshes,
    previous: Option<Arc<Traced>>,
    maps: &MapsCache,
    progress: &Progress,
) -> Option<TraceResult> {
    let TraceKey {
        scene,
        time,
        size,
        tracer,
        ..
    } = key;
    let size = (size[0], size[1]);
    let started = Instant::now();
    let traced = match *tracer {
        Tracer::Ray(settings) => {
            let method = MethodSettings::RayTracing(settings);
            (global::render(scene, meshes, *time, &method, size, progress))
                .map_err(|e| e.to_string())
                .map(|rendered| {
                    rendered.map(|rendered| {
                        Traced::new(
                            display_image(&rendered.shown, size),
                            settings.samples,
                            rendered.image.rays,
                            started.elapsed().as_secs_f64(),
                        )
                    })
                })
        }
        Tracer::Photon(settings) => {
            photon_view::photon_image(key, settings, meshes, maps, progress).map(|image| {
                image.map(|image| {
                    let mut traced =
                        Traced::new(image.display, settings.samples, image.rays, image.seconds);
                    traced.dots = Some(image.dots);
                    traced
                })
            })
        }
        Tracer::Path { settings, .. } => {
            let previous = previous.as_deref();
            path_pass(
                scene, meshes, *time, settings, size, *samples, previous, progress,
            )
        }
    };
    match traced {
        Ok(Some(traced)) => Some(Ok(Arc::new(traced))),
        Ok(None) => None,
        Err(error) => Some(Err(error)),
    }
}

/// One pass of path tracing with `settings` (their samples and first
/// sample set here): `previous` (or, for the first pass, nothing and the
/// pixel centers' objects) and the samples up to `samples` a pixel.
#[allow(clippy::too_many_arguments)]
fn path_pass(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: pathtrace::Settings,
    size: (u32, u32),
    samples: u32,
    previous: Option<&Traced>,
    progress: &Progress,
) -> Result<Option<Traced>, String> {
    let started = Instant::now();
    let previous = previous.and_then(|t| Some((t, t.accumulated.as_ref()?)));
    let object_ids = match previous {
        Some((_, accumulated)) => Arc::clone(&accumulated.object_ids),
        None => match raytrace::coverage(scene, meshes, time, size, progress) {
            Ok(Some(ids)) => Arc::new(ids),
            Ok(None) => return Ok(None),
            Err(error) => return Err(error.to_string()),
        },
    };
    let first_sample = previous.map_or(0, |(_, a)| a.image.samples);
    let settings = pathtrace::Settings {
        samples: samples - first_sample,
        first_sample,
        ..settings
    };
    let Some(pass) = pathtrace::render(scene, meshes, time, settings, size, progress)
        .map_err(|e| e.to_string())?
    else {
        return Ok(None);
    };
    let image = match previous {
        Some((_, accumulated)) => {
            let mut image = accumulated.image.clone();
            image.merge(&pass);
            image
        }
        None => pass,
    };
    let display = display_image(
        &crate::global::image::encoded(&image.pixels, &object_ids, scene.encoding),
        size,
    );
    Ok(Some(Traced {
        display,
        samples: image.samples,
        rays: image.rays,
        seconds: previous.map_or(0.0, |(t, _)| t.seconds) + started.elapsed().as_secs_f64(),
        accumulated: Some(Accumulated { image, object_ids }),
        dots: None,
    }))
}
