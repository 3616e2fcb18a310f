//! Photon mapping in the editor (SPEC.md 8.5). The image is made by the
//! traced view (a preview while the view changes, then the full image);
//! the photon maps do not depend on the camera, so the worker keeps the
//! last ones built and every image of the same lit scene (the scene but
//! its camera and display, the time, the photon count, depth and seed)
//! reuses them: orbiting traces only the camera rays. View › Show photons
//! draws the stored photons the eye sees over the view, where the light
//! went; which it sees is found on the worker with each image, so a camera
//! move costs a shadow ray a dot once, not every frame.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use super::tracing::{TraceKey, display_image, sampler_choice};
use crate::global::photon::{self, PhotonMaps};
use crate::global::sampler::SamplerKind;
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::scene::Scene;

/// The most photons drawn over the view: more would hide the image and
/// cost the frame; past it every n-th photon of each map is drawn.
const MAX_DOTS: usize = 30_000;
/// Each dot's side, in points.
const DOT: f32 = 2.0;
const GLOBAL_COLOR: egui::Color32 = egui::Color32::from_rgb(255, 170, 60);
const CAUSTIC_COLOR: egui::Color32 = egui::Color32::from_rgb(80, 220, 255);

/// What photon maps were built for: the lit scene, the time,
/// [`photon::Settings::maps_key`] and the meshes.
type MapsKey = (Scene, f32, (u32, u32, u64, SamplerKind), u64);

/// Photon maps, what they were built for and how long they took.
pub struct Maps {
    key: MapsKey,
    pub maps: PhotonMaps,
    pub seconds: f64,
}

/// The photons drawn over one image: of every n-th stored photon (at most
/// [`MAX_DOTS`]), those the image's eye sees.
pub struct Dots {
    /// Where each lies, and its map's color.
    points: Vec<(Vec3, egui::Color32)>,
    global: usize,
    caustic: usize,
    every: usize,
    /// Of the photons taken, those behind a surface.
    hidden: usize,
}

impl Dots {
    /// Every n-th photon of `maps`, kept where nothing lies between `eye`
    /// and it: one any-hit ray each, stopped just short of its surface.
    fn seen_from(maps: &Maps, eye: Vec3) -> Self {
        let (global, caustic) = (maps.maps.len_global(), maps.maps.len_caustic());
        let every = (global + caustic).div_ceil(MAX_DOTS).max(1);
        let taken: Vec<_> = (maps.maps.global_positions().step_by(every))
            .map(|(p, _)| (p, GLOBAL_COLOR))
            .chain((maps.maps.caustic_positions().step_by(every)).map(|(p, _)| (p, CAUSTIC_COLOR)))
            .collect();
        let points: Vec<_> = taken
            .par_iter()
            .filter(|(p, _)| maps.maps.visible_from(eye, *p))
            .copied()
            .collect();
        Self {
            hidden: taken.len() - points.len(),
            points,
            global,
            caustic,
            every,
        }
    }

    /// The photons drawn.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The photons taken that a surface hides from the eye.
    pub fn hidden(&self) -> usize {
        self.hidden
    }
}

/// The last maps built, shared by the window and the worker.
#[derive(Clone, Default)]
pub struct MapsCache(Arc<Mutex<Option<Arc<Maps>>>>);

impl MapsCache {
    /// The maps built for `key`, if they are the last built.
    fn get(&self, key: &MapsKey) -> Option<Arc<Maps>> {
        let last = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        last.as_ref().filter(|m| m.key == *key).cloned()
    }

    /// The maps an image traced for `key` with `settings` is lit by, if
    /// they are the last built.
    pub fn of(&self, key: &TraceKey, settings: &photon::Settings) -> Option<Arc<Maps>> {
        self.get(&maps_key(key, settings))
    }

    /// The last maps built (for any scene).
    pub fn last(&self) -> Option<Arc<Maps>> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    fn set(&self, maps: Arc<Maps>) {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner) = Some(maps);
    }
}

fn maps_key(key: &TraceKey, settings: &photon::Settings) -> MapsKey {
    (
        super::global_view::lit_scene(&key.scene),
        key.time,
        settings.maps_key(),
        key.mesh_generation,
    )
}

/// A photon-mapped image: what the display shows, what it cost, and the
/// stored photons its eye sees.
pub struct PhotonImage {
    pub display: egui::ColorImage,
    pub rays: u64,
    pub seconds: f64,
    pub dots: Dots,
}

/// The photon-mapped image `key` asks for, with the maps of its lit scene:
/// the cached ones, or new ones, then cached. `None` once cancelled.
pub fn photon_image(
    key: &TraceKey,
    settings: photon::Settings,
    meshes: &SceneMeshes,
    cache: &MapsCache,
    progress: &Progress,
) -> Result<Option<PhotonImage>, String> {
    let TraceKey {
        scene, time, size, ..
    } = key;
    let wanted = maps_key(key, &settings);
    let maps = match cache.get(&wanted) {
        Some(maps) => maps,
        None => {
            let started = Instant::now();
            let built = PhotonMaps::build(scene, meshes, *time, &settings, progress)
                .map_err(|e| e.to_string())?;
            let Some(maps) = built else {
                return Ok(None);
            };
            let seconds = started.elapsed().as_secs_f64();
            let maps = Arc::new(Maps {
                key: wanted,
                maps,
                seconds,
            });
            cache.set(Arc::clone(&maps));
            maps
        }
    };
    let started = Instant::now();
    let size = (size[0], size[1]);
    let image = photon::render_with(&maps.maps, scene, meshes, *time, &settings, size, progress)
        .map_err(|e| e.to_string())?;
    Ok(image.map(|image| PhotonImage {
        display: display_image(&image.encoded(scene.encoding), size),
        rays: image.rays,
        seconds: started.elapsed().as_secs_f64(),
        dots: Dots::seen_from(&maps, scene.camera.eye()),
    }))
}

/// `dots` over `rect`, projected with the `camera` their image was traced
/// for, global and caustic in their colors, with a note saying how many
/// are drawn.
pub fn paint_photons(ui: &egui::Ui, rect: egui::Rect, camera: &crate::scene::Camera, dots: &Dots) {
    let mut mesh = egui::Mesh::default();
    for &(p, color) in &dots.points {
        if let Some(at) = super::viewport::project(camera, rect, p.as_dvec3())
            && rect.contains(at)
        {
            mesh.add_colored_rect(
                egui::Rect::from_center_size(at, egui::vec2(DOT, DOT)),
                color,
            );
        }
    }
    ui.painter_at(rect).add(mesh);
    let taken = if dots.every == 1 {
        String::new()
    } else {
        format!("1 in {}: ", dots.every)
    };
    super::overlays::paint_note(
        ui,
        rect,
        1,
        format!(
            "Photons: {} global (orange), {} caustic (cyan), {taken}{} drawn, {} hidden",
            dots.global,
            dots.caustic,
            dots.len(),
            dots.hidden
        ),
    );
}

/// A maximum radius in metres, 0 for automatic (`share` of the scene's
/// bounding-box diagonal; `manual` is where the slider starts once
/// unticked).
fn radius_choice(
    ui: &mut egui::Ui,
    radius: &mut f32,
    (share, manual): (f64, f32),
    label: &str,
    tooltip: &str,
) {
    ui.horizontal(|ui| {
        let mut auto = *radius == 0.0;
        ui.checkbox(&mut auto, "auto").on_hover_text(format!(
            "{} % of the diagonal of the scene's bounding box",
            (share * 1e4).round() / 1e2
        ));
        let mut chosen = if auto { manual } else { *radius };
        ui.add_enabled(
            !auto,
            egui::Slider::new(&mut chosen, 0.001..=2.0)
                .logarithmic(true)
                .text(label),
        )
        .on_hover_text(tooltip);
        *radius = if auto { 0.0 } else { chosen };
    });
}

/// The Photon mapping settings of the side panel, and the `maps` of the
/// image in view.
pub fn photon_panel(
    ui: &mut egui::Ui,
    settings: &mut photon::Settings,
    show_photons: &mut bool,
    maps: Option<Arc<Maps>>,
) {
    ui.add(
        egui::Slider::new(&mut settings.photons, 1_000..=5_000_000)
            .logarithmic(true)
            // A count, not 2.0e5.
            .custom_formatter(|v, _| format!("{v:.0}"))
            .text("photons"),
    )
    .on_hover_text(
        "Photons shot from the lights, each light's share in proportion to its power; \
         more photons: less blotchy indirect light, longer to build (the maps are built \
         once for the lit scene, not for each camera)",
    );
    ui.add(
        egui::Slider::new(&mut settings.k, 2..=500)
            .logarithmic(true)
            .text("k nearest"),
    )
    .on_hover_text(
        "Photons each radiance estimate takes: the k nearest within the maximum \
             radius. More: smoother but blurrier light",
    );
    radius_choice(
        ui,
        &mut settings.max_radius,
        (photon::AUTO_RADIUS_SHARE, 0.1),
        "max radius (m)",
        "The farthest an estimate looks for its k photons: smaller is sharper and \
         less biased, but noisier where photons are few",
    );
    ui.add(
        egui::Slider::new(&mut settings.caustic_k, 2..=500)
            .logarithmic(true)
            .text("caustic k nearest"),
    )
    .on_hover_text(
        "Photons each caustic-map estimate takes (light focused by mirrors and glass): \
         fewer than the global map's, so that a caustic keeps its sharp edge. More: \
         smoother caustics with softer edges",
    );
    radius_choice(
        ui,
        &mut settings.caustic_radius,
        (photon::AUTO_CAUSTIC_RADIUS_SHARE, 0.02),
        "caustic max radius (m)",
        "The farthest a caustic-map estimate looks: a caustic spreads by about this \
         much onto the surface around it",
    );
    ui.add(egui::Slider::new(&mut settings.final_gather, 0..=256).text("final gather rays"))
        .on_hover_text(
            "What the settings trade. 0 reads the global map at each camera hit: fast and \
             smooth, but its disc blurs light across edges (on the Cornell box a block's \
             face comes out up to 10 % dark). More casts that many rays from the hit and \
             reads the maps where they land: the default 8 puts every face within 2 % of \
             path tracing in about 2.5 times the time of 0, with more grain; more rays, \
             less grain, proportionally slower",
        );
    ui.add(
        egui::Slider::new(&mut settings.light_samples, 1..=64)
            .logarithmic(true)
            .text("light samples"),
    )
    .on_hover_text(
        "Shadow rays (each with one BRDF ray, weighed by MIS) averaged for the direct \
         light at each camera hit: more gives smoother soft shadows for little time",
    );
    ui.add(egui::Slider::new(&mut settings.samples, 1..=16).text("samples per pixel"))
        .on_hover_text("Camera rays a pixel: 1 is the pixel center; more are jittered");
    ui.horizontal(|ui| {
        ui.add(egui::DragValue::new(&mut settings.seed))
            .on_hover_text("Where the photons' random numbers come from");
        ui.label("seed");
    });
    sampler_choice(ui, "photon", &mut settings.sampler);
    ui.checkbox(show_photons, "Show photons")
        .on_hover_text(SHOW_PHOTONS_TOOLTIP);
    if let Some(maps) = maps {
        ui.label(format!(
            "Maps: {} photons emitted, {} stored in the global map, {} in the caustic \
             map, built in {:.2} s",
            maps.maps.emitted(),
            maps.maps.len_global(),
            maps.maps.len_caustic(),
            maps.seconds
        ));
    }
}

pub const SHOW_PHOTONS_TOOLTIP: &str = "Photon mapping: draw the stored photons the eye sees \
    as dots where they landed, the global map orange and the caustic map (light through mirrors \
    or glass) cyan";
