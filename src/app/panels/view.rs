//! The View section: which terms are shown, the output encoding, the
//! background, and the split viewport.

use super::color::ColorSpace;
use super::names::term_tooltip;
use super::widgets::color_row;
use crate::app::shared::{Compare, Shared};
use crate::scene::{OutputEncoding, Scene, ShadingMode, TermView};

pub fn view_ui(ui: &mut egui::Ui, scene: &mut Scene) {
    ui.horizontal_wrapped(|ui| {
        for view in TermView::ALL {
            ui.selectable_value(&mut scene.view, view, view.name())
                .on_hover_text(term_tooltip(view));
        }
    });
    ui.horizontal(|ui| {
        ui.label("Output")
            .on_hover_text("How the clamped color is written");
        ui.selectable_value(&mut scene.encoding, OutputEncoding::Classic, "Classic")
            .on_hover_text(
                "Written as it is, as OpenGL's and Direct3D 9's fixed-function pipelines did",
            );
        ui.selectable_value(&mut scene.encoding, OutputEncoding::Srgb, "sRGB")
            .on_hover_text("Treated as linear and encoded to sRGB on write");
    });
    // The background is cleared as it is, in either encoding.
    color_row(
        ui,
        "Background",
        &mut scene.background,
        ColorSpace::Display,
        "The color where no object is (written as it is in either encoding)",
    );
}

/// The split viewport: off, against another shading mode, or against the
/// other specular model.
pub fn compare_ui(ui: &mut egui::Ui, shared: &mut Shared) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Compare").on_hover_text(
            "Split the viewport: the scene on the left, a variant on the right, one camera",
        );
        ui.selectable_value(&mut shared.compare, Compare::Off, "Off");
        for mode in ShadingMode::ALL {
            ui.selectable_value(
                &mut shared.compare,
                Compare::Shading(mode),
                format!("with {}", mode.name()),
            )
            .on_hover_text(format!("The right half in {} shading", mode.name()));
        }
        ui.selectable_value(
            &mut shared.compare,
            Compare::SpecularModels,
            "Phong vs Blinn-Phong",
        )
        .on_hover_text("The right half with the other specular model");
        ui.selectable_value(&mut shared.compare, Compare::Methods, "Local vs global")
            .on_hover_text(
                "Three panes: the local model, the global method (radiosity when the method \
                 is Local), and their difference: what the local model misses",
            );
    });
}
