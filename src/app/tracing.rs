//! What the traced methods (traced_view.rs, photon_view.rs) share: what an
//! image is traced for, and how its pixels are shown.

use crate::global::sampler::SamplerKind;
use crate::global::{pathtrace, photon, raytrace};
use crate::scene::Scene;

/// Which tracer makes the image, with what changes it: a new value starts
/// the image again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tracer {
    Ray(raytrace::Settings),
    /// Path tracing's settings but the target, and how many times Restart
    /// was pressed. The target is left out: raising it goes on from the
    /// samples so far.
    Path {
        settings: pathtrace::Settings,
        restarts: u64,
    },
    Photon(photon::Settings),
}

/// What an image was traced for: a change of any field is a new image.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceKey {
    /// The scene, camera included.
    pub scene: Scene,
    pub time: f32,
    /// The image's size in pixels.
    pub size: [u32; 2],
    pub tracer: Tracer,
    /// The generation of the meshes it was traced with.
    pub mesh_generation: u64,
}

impl TraceKey {
    /// Whether `other` is an image of the same view, at any size.
    pub fn same_view(&self, other: &Self) -> bool {
        self.scene == other.scene
            && self.time == other.time
            && self.tracer == other.tracer
            && self.mesh_generation == other.mesh_generation
    }
}

/// The display's pixels (SPEC.md section 5, already encoded) as an egui
/// image.
pub fn display_image(encoded: &[glam::DVec3], (width, height): (u32, u32)) -> egui::ColorImage {
    let pixels = encoded
        .iter()
        .map(|c| {
            let [r, g, b] = [c.x, c.y, c.z].map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8);
            egui::Color32::from_rgb(r, g, b)
        })
        .collect();
    egui::ColorImage::new([width as usize, height as usize], pixels)
}

/// The panels' choice of sampler (ray tracing's jitter, path tracing,
/// photon mapping), with what each is for.
pub fn sampler_choice(ui: &mut egui::Ui, id: &str, sampler: &mut SamplerKind) {
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt(("sampler", id))
            .selected_text(sampler.name())
            .show_ui(ui, |ui| {
                for kind in SamplerKind::ALL {
                    ui.selectable_value(sampler, kind, kind.name());
                }
            })
            .response
            .on_hover_text(
                "Sobol (Owen-scrambled): each decision of a sample (the point in the pixel, \
                 the light sample, each bounce's direction) is spread evenly over a pixel's \
                 samples, so the same samples give less noise. Independent: plain random \
                 numbers, to see what that buys. Both give the same image on any thread count",
            );
        ui.label("sampler");
    });
}
