//! The viewport's teaching overlays: the error heatmap (|this mode's image
//! − the exact image| in false color) and the diagnostics (why a pixel is
//! black or burnt white). Both are CPU images at half the viewport's
//! resolution, computed on a background [`LatestJob`] so that a frame never
//! waits for them, and painted over the viewport's image: until the image
//! for the current scene is ready, the last finished one is shown, marked
//! as computing.

use std::sync::Arc;

use super::shared::Shared;
use crate::jobs::{JobStatus, LatestJob, Progress};
use crate::mesh::SceneMeshes;
use crate::scene::Scene;

/// The heatmap's scale: errors from 0 to this (and above) span the colors.
pub const HEATMAP_SCALE: f64 = 16.0 / 255.0;

/// The overlay's colors: what each answer to "why is it black or white" looks like.
pub const DIAGNOSIS_COLORS: [(&str, [u8; 4]); 4] = [
    ("saturated: the sum is clamped at 1", [255, 40, 40, 150]),
    ("N·L <= 0 for every light", [40, 90, 255, 120]),
    ("outside every spot cone", [180, 60, 255, 120]),
    (
        "attenuation below 1/256 for every light",
        [40, 200, 90, 120],
    ),
];

/// A false color for `t` in `[0, 1]`: black, blue, green, yellow, red.
pub fn false_color(t: f64) -> egui::Color32 {
    const STOPS: [[f64; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [0.1, 0.2, 0.9],
        [0.1, 0.8, 0.3],
        [0.95, 0.9, 0.1],
        [0.9, 0.1, 0.1],
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let [r, g, b] =
        [0, 1, 2].map(|c| ((STOPS[i][c] * (1.0 - f) + STOPS[i + 1][c] * f) * 255.0).round() as u8);
    egui::Color32::from_rgb(r, g, b)
}

/// A line of white text on a dark box at the foot of `rect`, `row` lines
/// up: what background work is doing, over the image it will replace.
pub fn paint_note(ui: &egui::Ui, rect: egui::Rect, row: usize, text: String) {
    let painter = ui.painter_at(rect);
    let at = rect.left_bottom() + egui::vec2(8.0, -8.0 - 20.0 * row as f32);
    let galley =
        painter.layout_no_wrap(text, egui::FontId::proportional(13.0), egui::Color32::WHITE);
    let frame =
        egui::Rect::from_min_size(at - egui::vec2(0.0, galley.size().y), galley.size()).expand(3.0);
    painter.rect_filled(frame, 3.0, egui::Color32::from_black_alpha(170));
    painter.galley(
        frame.min + egui::vec2(3.0, 3.0),
        galley,
        egui::Color32::WHITE,
    );
}

/// A paragraph of white text on a dark box at the top of `rect`, wrapped
/// to its width: why the image looks as it does. A label in an area of its
/// own, so that a screen reader reads it, that lets the pointer through.
pub fn paint_banner(ui: &egui::Ui, rect: egui::Rect, text: &str) {
    egui::Area::new(egui::Id::unique(("banner", rect.min.x as i32)))
        .fixed_pos(rect.left_top() + egui::vec2(8.0, 8.0))
        .interactable(false)
        .show(ui.ctx(), |ui| {
            egui::Frame::new()
                .fill(egui::Color32::from_black_alpha(170))
                .corner_radius(3.0)
                .inner_margin(4.0)
                .show(ui, |ui| {
                    ui.set_max_width((rect.width() - 24.0).max(40.0));
                    ui.add(
                        egui::Label::new(
                            egui::RichText::new(text)
                                .size(13.0)
                                .color(egui::Color32::WHITE),
                        )
                        .wrap(),
                    );
                });
        });
}

/// What an overlay image was computed for: the scene, the time and the
/// image's size in pixels.
type OverlayKey = (Scene, f32, [u32; 2]);

/// One overlay: its background job and the texture of its last finished image.
pub struct OverlayLayer {
    name: &'static str,
    job: LatestJob<OverlayKey, Arc<egui::ColorImage>>,
    texture: Option<(OverlayKey, egui::TextureHandle)>,
}

impl OverlayLayer {
    fn new(name: &'static str, ctx: &egui::Context) -> Self {
        let ctx = ctx.clone();
        Self {
            name,
            job: LatestJob::new(name, move || ctx.request_repaint()),
            texture: None,
        }
    }

    /// Uploads the newest finished image, if it is not the one shown.
    fn take_finished(&mut self, ctx: &egui::Context) {
        let Some(finished) = self.job.latest() else {
            return;
        };
        if self
            .texture
            .as_ref()
            .is_some_and(|(key, _)| *key == finished.key)
        {
            return;
        }
        let image = Arc::clone(&finished.value);
        let key = finished.key.clone();
        match &mut self.texture {
            // One texture per overlay, rewritten: nothing accumulates.
            Some((shown, texture)) => {
                texture.set(image, egui::TextureOptions::NEAREST);
                *shown = key;
            }
            None => {
                let texture = ctx.load_texture(self.name, image, egui::TextureOptions::NEAREST);
                self.texture = Some((key, texture));
            }
        }
    }

    /// Paints the last finished image over `rect`, with a note while a
    /// newer one is being computed.
    fn paint(&mut self, ui: &egui::Ui, rect: egui::Rect, note_row: usize) {
        self.take_finished(ui.ctx());
        if let Some((_, texture)) = &self.texture {
            egui::Image::new((texture.id(), rect.size())).paint_at(ui, rect);
        }
        let status = self.job.status();
        if let JobStatus::Running { fraction, .. } = status
            && status.is_lasting()
        {
            let text = match fraction {
                Some(f) => format!("{}: computing… {:.0} %", self.name, f * 100.0),
                None => format!("{}: computing…", self.name),
            };
            paint_note(ui, rect, note_row, text);
        }
    }

    /// Whether to ask for `key` now: it is not what was asked for last, and
    /// the worker is free. While it is busy (the scene changes every frame
    /// when the lights orbit) nothing is gathered in vain; the frame after
    /// it finishes asks for the scene of that moment.
    fn wants(&self, key: &OverlayKey) -> bool {
        self.job.wants(key) && !self.job.is_busy()
    }

    /// Stops computing and forgets the image: the overlay is off.
    fn clear(&mut self) {
        self.job.cancel();
        self.texture = None;
    }

    /// Whether the image shown is the one for the key last asked for.
    fn is_current(&mut self) -> bool {
        self.job.is_current()
    }
}

/// The heatmap's pixels: the error of each pixel of `shown` (the viewport,
/// twice the size) against the exact image, transparent where there is no
/// exact surface.
fn heatmap_image(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    size: [u32; 2],
    shown: &image::RgbaImage,
    progress: &Progress,
) -> Option<egui::ColorImage> {
    let exact = crate::reference::render_exact(scene, meshes, time, size[0], size[1]).ok()?;
    if progress.is_cancelled() {
        return None;
    }
    let pixels = crate::metrics::error_map(shown, &exact)
        .into_iter()
        .map(|e| {
            e.map_or(egui::Color32::TRANSPARENT, |e| {
                false_color(e / HEATMAP_SCALE)
            })
        })
        .collect();
    Some(egui::ColorImage::new(
        [size[0] as usize, size[1] as usize],
        pixels,
    ))
}

/// The diagnostics' pixels: each pixel's first reason in [`DIAGNOSIS_COLORS`].
fn diagnostics_image(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    size: [u32; 2],
) -> Option<egui::ColorImage> {
    let found = crate::reference::probe::diagnose(scene, meshes, time, (size[0], size[1]));
    if found.len() != (size[0] * size[1]) as usize {
        return None;
    }
    let pixels = found
        .iter()
        .map(|d| {
            let Some(d) = d else {
                return egui::Color32::TRANSPARENT;
            };
            let flags = [d.saturated, d.facing_away, d.outside_cones, d.dim];
            flags
                .iter()
                .zip(DIAGNOSIS_COLORS)
                .find(|(on, _)| **on)
                .map_or(egui::Color32::TRANSPARENT, |(_, (_, [r, g, b, a]))| {
                    egui::Color32::from_rgba_unmultiplied(r, g, b, a)
                })
        })
        .collect();
    Some(egui::ColorImage::new(
        [size[0] as usize, size[1] as usize],
        pixels,
    ))
}

/// Both overlays of the viewport, created when first shown.
#[derive(Default)]
pub struct Overlays {
    heatmap: Option<OverlayLayer>,
    diagnostics: Option<OverlayLayer>,
}

impl Overlays {
    /// Whether an overlay is being computed.
    pub(super) fn is_running(&mut self) -> bool {
        [&mut self.heatmap, &mut self.diagnostics]
            .into_iter()
            .flatten()
            .any(|layer| layer.job.is_running())
    }

    /// Asks for the overlays that are on at the viewport's current image and
    /// paints the latest of each over `rect`. Called after the viewport's
    /// image is painted, so that they lie on top of it.
    pub fn paint(&mut self, ui: &egui::Ui, rect: egui::Rect, size: [u32; 2], shared: &Shared) {
        let ctx = ui.ctx().clone();
        let Some(meshes) = shared.meshes.clone() else {
            return;
        };
        if shared.show_heatmap {
            // Exactly half, so that each exact pixel covers 2×2 shown ones.
            let half = [(size[0] / 2).max(1), (size[1] / 2).max(1)];
            let key = (shared.scene.clone(), shared.time, half);
            let layer = self
                .heatmap
                .get_or_insert_with(|| OverlayLayer::new("error heatmap", &ctx));
            let wanted = layer.wants(&key);
            // The image the user sees, read back once per change.
            if wanted
                && let Some(shown) = shared.viewport_image()
                && let Some(layer) = &mut self.heatmap
            {
                let (scene, time, meshes) = (key.0.clone(), key.1, meshes.clone());
                layer.job.request(key, move |progress| {
                    heatmap_image(&scene, &meshes, time, half, &shown, progress).map(Arc::new)
                });
            }
        } else if let Some(layer) = &mut self.heatmap {
            layer.clear();
        }
        if shared.show_diagnostics {
            let half = [size[0].div_ceil(2).max(1), size[1].div_ceil(2).max(1)];
            let key = (shared.scene.clone(), shared.time, half);
            let layer = self
                .diagnostics
                .get_or_insert_with(|| OverlayLayer::new("diagnostics", &ctx));
            if layer.wants(&key) {
                let (scene, time) = (key.0.clone(), key.1);
                layer.job.request(key, move |_| {
                    diagnostics_image(&scene, &meshes, time, half).map(Arc::new)
                });
            }
        } else if let Some(layer) = &mut self.diagnostics {
            layer.clear();
        }
        let mut row = 0;
        for (on, layer) in [
            (shared.show_heatmap, &mut self.heatmap),
            (shared.show_diagnostics, &mut self.diagnostics),
        ] {
            if let (true, Some(layer)) = (on, layer) {
                layer.paint(ui, rect, row);
                row += 1;
            }
        }
    }

    /// Whether every overlay that is on shows the image of the current
    /// scene (not a stale one while the next is computed).
    pub fn current(&mut self, shared: &Shared) -> bool {
        self.every_overlay_on(shared, OverlayLayer::is_current)
    }

    /// Whether every overlay that is on shows some image: while the lights
    /// orbit none is ever current, but each finished one is shown.
    fn shown(&mut self, shared: &Shared) -> bool {
        self.every_overlay_on(shared, |layer| {
            layer.texture.is_some() || layer.job.latest().is_some()
        })
    }

    /// The screenshot's wait: for the current images, or while playing for
    /// any.
    pub fn ready(&mut self, shared: &Shared) -> bool {
        if shared.playing {
            self.shown(shared)
        } else {
            self.current(shared)
        }
    }

    fn every_overlay_on(
        &mut self,
        shared: &Shared,
        mut holds: impl FnMut(&mut OverlayLayer) -> bool,
    ) -> bool {
        [
            (shared.show_heatmap, &mut self.heatmap),
            (shared.show_diagnostics, &mut self.diagnostics),
        ]
        .into_iter()
        .all(|(on, layer)| !on || layer.as_mut().is_some_and(&mut holds))
    }
}
