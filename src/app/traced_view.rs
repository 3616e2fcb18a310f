//! The ray-traced methods in the editor: the image is made on the CPU on a
//! background [`LatestJob`] for the scene and camera as they are, and
//! painted over the viewport. While the camera or the scene changes, a
//! quarter-resolution preview comes first, then the full image: moving the
//! camera shows a coarse frame, never a frozen one.

use std::sync::Arc;

use super::{EditorApp, Method};
use crate::global::raytrace::{self, Settings};
use crate::jobs::LatestJob;
use crate::scene::Scene;

/// Preview images are this many times smaller a side.
const PREVIEW_SCALE: u32 = 4;

/// What an image was traced for: the scene (camera included), the time,
/// the image's size, the settings and the meshes.
pub(super) type TraceKey = (Scene, f32, [u32; 2], Settings, u64);

/// A finished image: what the display shows, and its linear radiance.
pub struct Traced {
    pub display: egui::ColorImage,
    pub image: raytrace::Image,
}

type TraceResult = Result<Arc<Traced>, String>;

/// Ray tracing's settings, background job and texture.
#[derive(Default)]
pub struct TracedView {
    pub settings: Settings,
    job: Option<LatestJob<TraceKey, TraceResult>>,
    /// Whether the last request was for a full image.
    full_in_flight: bool,
    texture: Option<(TraceKey, egui::TextureHandle)>,
}

impl TracedView {
    /// The newest finished image and what it was traced for.
    pub fn latest(&mut self) -> Option<(TraceKey, Arc<Traced>)> {
        let finished = self.job.as_mut()?.latest()?;
        let traced = finished.value.as_ref().ok()?;
        Some((finished.key.clone(), Arc::clone(traced)))
    }
}

impl EditorApp {
    fn trace_key(&self, size: [u32; 2]) -> TraceKey {
        (
            self.scene.clone(),
            self.time,
            size,
            self.traced.settings,
            self.mesh_generation,
        )
    }

    /// The size of the view that shows ray tracing, if one does.
    fn traced_size(&self) -> Option<[u32; 2]> {
        let slot = (0..2).find(|&slot| self.slot_method(slot) == Method::RayTracing)?;
        let viewport = self.views[slot].viewport.as_ref()?;
        Some([viewport.target.width, viewport.target.height])
    }

    /// The full image of the current scene, if it is finished.
    pub(super) fn traced_current(&mut self) -> Option<(TraceKey, Arc<Traced>)> {
        let wanted = self.trace_key(self.traced_size()?);
        self.traced.latest().filter(|(key, _)| *key == wanted)
    }

    /// Whether the ray-traced view shows the full image of the scene as it
    /// is now (any full image while playing), or is not shown.
    pub fn traced_ready(&mut self) -> bool {
        if !(0..2).any(|slot| self.slot_method(slot) == Method::RayTracing) {
            return true;
        }
        let Some(size) = self.traced_size() else {
            return false;
        };
        let wanted = self.trace_key(size);
        let playing = self.playing;
        self.traced
            .latest()
            .is_some_and(|(key, _)| key.2 == size && (playing || key == wanted))
    }

    /// Asks for the image of the scene as it is at `size` (a preview first
    /// when the last finished image is of another scene or camera), and
    /// paints the newest finished one over `rect`.
    pub(super) fn traced_view(&mut self, ui: &egui::Ui, rect: egui::Rect, size: [u32; 2]) {
        let Some(meshes) = self.meshes.clone() else {
            return;
        };
        let full = self.trace_key(size);
        let preview_size = size.map(|s| (s / PREVIEW_SCALE).max(1));
        let preview = self.trace_key(preview_size);
        let view = &mut self.traced;
        let job = view.job.get_or_insert_with(|| {
            let ctx = ui.ctx().clone();
            LatestJob::new("ray tracing", move || ctx.request_repaint())
        });
        let shown = job.latest().map(|f| f.key.clone());
        let same_view = |k: &TraceKey| k.0 == full.0 && k.1 == full.1 && k.3 == full.3;
        // The preview of this view is done (or the full image is): ask for
        // the full one; otherwise for a preview.
        let key = if shown.as_ref().is_some_and(same_view) {
            full
        } else {
            preview
        };
        if job.wants(&key) {
            // A full image of a view left behind is worth nothing and slow:
            // stopped. A preview in flight finishes (stopping each one as
            // the camera moves would never show any).
            let is_full = key.2 == size;
            if !is_full && std::mem::take(&mut view.full_in_flight) {
                job.cancel();
            }
            view.full_in_flight = is_full;
            let (scene, time, key_size, settings, _) = key.clone();
            job.request(key, move |progress| {
                let traced = super::global_view::in_background(|| {
                    raytrace::render(&scene, &meshes, time, settings, key_size.into(), progress)
                });
                match traced {
                    Ok(Some(image)) => Some(Ok(Arc::new(Traced {
                        display: display_image(&image, scene.encoding),
                        image,
                    }))),
                    Ok(None) => None,
                    Err(error) => Some(Err(error.to_string())),
                }
            });
        }
        if let Some(finished) = job.latest() {
            let stale = view
                .texture
                .as_ref()
                .is_none_or(|(k, _)| *k != finished.key);
            match &finished.value {
                Ok(traced) if stale => {
                    let texture = ui.ctx().load_texture(
                        "ray traced",
                        traced.display.clone(),
                        egui::TextureOptions::LINEAR,
                    );
                    view.texture = Some((finished.key.clone(), texture));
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
        if let Some((_, texture)) = &view.texture {
            egui::Image::new((texture.id(), rect.size())).paint_at(ui, rect);
        }
        let status = job.status();
        if let crate::jobs::JobStatus::Running { fraction, elapsed } = status {
            let fraction = fraction.unwrap_or(0.0);
            let text = format!(
                "Ray tracing {:.0} % · {:.1} s",
                fraction * 100.0,
                elapsed.as_secs_f64()
            );
            super::overlays::paint_note(ui, rect, 0, text);
        }
    }

    /// The Ray tracing settings of the side panel.
    pub fn traced_panel(&mut self, ui: &mut egui::Ui) {
        let settings = &mut self.traced.settings;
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
    }
}

/// The display's pixels (SPEC.md section 5) as an egui image.
fn display_image(
    image: &raytrace::Image,
    encoding: crate::scene::OutputEncoding,
) -> egui::ColorImage {
    let pixels = image
        .encoded(encoding)
        .iter()
        .map(|c| {
            let [r, g, b] = [c.x, c.y, c.z].map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8);
            egui::Color32::from_rgb(r, g, b)
        })
        .collect();
    egui::ColorImage::new([image.width as usize, image.height as usize], pixels)
}
