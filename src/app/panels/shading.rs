//! The Shading section: the shading mode, the specular model, and the
//! offer to rescale shininess when the model changes.

use super::names::shading_tooltip;
use crate::app::shared::Shared;
use crate::app::teaching::{BLINN_PHONG_PER_PHONG, rescaled_shininess};
use crate::scene::{ShadingMode, SpecularModel};

/// The shading mode and the specular model on one row, and the offer to
/// rescale shininess when the model changes.
pub fn shading_ui(
    ui: &mut egui::Ui,
    shared: &mut Shared,
    offer: &mut Option<(SpecularModel, SpecularModel)>,
) {
    let modes = ui.horizontal(|ui| {
        for mode in ShadingMode::ALL {
            ui.selectable_value(&mut shared.scene.shading, mode, mode.name())
                .on_hover_text(format!(
                    "{} (Space cycles the modes)",
                    shading_tooltip(mode)
                ));
        }
        ui.separator();
        ui.selectable_value(
            &mut shared.scene.specular_model,
            SpecularModel::BlinnPhong,
            "Blinn-Phong",
        )
        .on_hover_text("Specular term: spec = max(0, N·H)^s, H = normalize(L + V)");
        ui.selectable_value(
            &mut shared.scene.specular_model,
            SpecularModel::Phong,
            "Phong",
        )
        .on_hover_text("Specular term: spec = max(0, R·V)^s, R = 2(N·L)N - L");
    });
    rescale_offer_ui(ui, modes.response.rect, shared, offer);
}

/// After a change of specular model: offer to rescale the selected
/// object's shininess (or every object's) so that its highlight keeps its
/// size. The offer floats below `anchor`, the specular row, so that the
/// controls under it do not move.
fn rescale_offer_ui(
    ui: &egui::Ui,
    anchor: egui::Rect,
    shared: &mut Shared,
    offer: &mut Option<(SpecularModel, SpecularModel)>,
) {
    let Some((from, to)) = *offer else {
        return;
    };
    let factor = match to {
        SpecularModel::BlinnPhong => format!("×{BLINN_PHONG_PER_PHONG}"),
        SpecularModel::Phong => format!("÷{BLINN_PHONG_PER_PHONG}"),
    };
    let selected = shared
        .selected_object
        .min(shared.scene.objects.len().saturating_sub(1));
    let name = shared
        .scene
        .objects
        .get(selected)
        .map_or_else(String::new, |o| o.name.clone());
    let mut answered = false;
    egui::Area::new(egui::Id::unique("rescale offer"))
        .order(egui::Order::Foreground)
        .fixed_pos(anchor.left_bottom() + egui::vec2(0.0, 2.0))
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_max_width(anchor.width().max(260.0));
                ui.label(format!(
                    "At the same s, {}'s highlight is {} than {}'s.",
                    to.name(),
                    if to == SpecularModel::BlinnPhong {
                        "wider"
                    } else {
                        "narrower"
                    },
                    from.name()
                ));
                let why = "N·H's angle is about half R·V's: s about 4× as large keeps the \
                           highlight's size";
                ui.horizontal_wrapped(|ui| {
                    if ui
                        .button(format!("Rescale {name}'s shininess {factor}"))
                        .on_hover_text(format!("{why}; the other objects keep theirs"))
                        .clicked()
                    {
                        if let Some(object) = shared.scene.objects.get_mut(selected) {
                            let m = &mut object.material;
                            m.shininess = rescaled_shininess(m.shininess, from, to);
                        }
                        answered = true;
                    }
                    if ui
                        .button(format!("Every object {factor}"))
                        .on_hover_text(why)
                        .clicked()
                    {
                        for object in &mut shared.scene.objects {
                            let m = &mut object.material;
                            m.shininess = rescaled_shininess(m.shininess, from, to);
                        }
                        answered = true;
                    }
                    answered |= ui.button("Keep shininess").clicked();
                });
            });
        });
    if answered {
        *offer = None;
    }
}
