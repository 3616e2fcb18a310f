//! The Overlays section: the error heatmap and the diagnostics overlay,
//! each with its legend.

use crate::app::overlays::{DIAGNOSIS_COLORS, HEATMAP_SCALE, false_color};
use crate::app::shared::Shared;

/// The overlay that answers "why is it black, why is it white", and its legend.
pub fn diagnostics_ui(ui: &mut egui::Ui, shared: &mut Shared) {
    ui.checkbox(&mut shared.show_heatmap, "Error heatmap").on_hover_text(
        "|this shading mode's image - the exact image| in false color, the exact image lit with the \
         true surface of each procedural shape (models have none and stay clear)",
    );
    if shared.show_heatmap {
        ui.horizontal(|ui| {
            ui.label("0");
            let (rect, _) = ui.allocate_exact_size(egui::vec2(160.0, 12.0), egui::Sense::hover());
            for i in 0..32 {
                let t = f64::from(i) / 31.0;
                let x = rect.left() + rect.width() * i as f32 / 32.0;
                let cell = egui::Rect::from_min_size(
                    egui::pos2(x, rect.top()),
                    egui::vec2(rect.width() / 32.0 + 0.5, rect.height()),
                );
                ui.painter().rect_filled(cell, 0.0, false_color(t));
            }
            ui.label(format!("{:.0}/255 and more", HEATMAP_SCALE * 255.0));
        });
    }
    ui.checkbox(&mut shared.show_diagnostics, "Diagnostics overlay").on_hover_text(
        "Marks, at each pixel's surface point with the interpolated normal, why it is dark or clamped",
    );
    if shared.show_diagnostics {
        for (meaning, [r, g, b, _]) in DIAGNOSIS_COLORS {
            ui.horizontal(|ui| {
                let (rect, _) =
                    ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
                ui.painter()
                    .rect_filled(rect, 2.0, egui::Color32::from_rgb(r, g, b));
                ui.label(meaning);
            });
        }
    }
}
