//! What a teacher flips while talking: the toolbar under the menu bar
//! (method, shading mode, specular model, play, term view, compare), the View
//! and Help menus, and the keyboard shortcuts window (F1).

use super::panels::{shading_tooltip, term_tooltip};
use super::shared::{Compare, Shared};
use crate::scene::Method;
use crate::scene::{ShadingMode, SpecularModel, TermView};

/// Every key the editor answers, for the shortcuts window.
pub const SHORTCUTS: [(&str, &str); 16] = [
    (
        "Space",
        "next shading mode: Flat, Gouraud, Phong in turn (not while typing)",
    ),
    ("P", "play / pause the orbiting lights"),
    (
        "M",
        "next method: Local, Radiosity, Ray tracing, Path tracing, Photon mapping (View › Method)",
    ),
    ("Ctrl+Z", "undo: one step per gesture (a whole slider drag)"),
    ("Ctrl+Shift+Z, Ctrl+Y", "redo"),
    ("Ctrl+N", "new scene (the lecture's default)"),
    ("Ctrl+O", "open a preset"),
    ("Ctrl+S", "save (asks where, for a scene not yet saved)"),
    ("Ctrl+Shift+S", "save as"),
    (
        "Ctrl+=, Ctrl+-, Ctrl+0",
        "zoom the whole window in, out, back to 100 %",
    ),
    ("F1", "this list"),
    (
        "Escape",
        "close the innermost menu, dialog or window; else cancel a radiosity solve or stop tracing",
    ),
    (
        "Drag in the viewport",
        "orbit; Shift+drag or right-drag pans; the wheel zooms",
    ),
    (
        "Arrows, Page Up/Down, Home",
        "orbit, zoom, reset the camera (viewport hovered)",
    ),
    (
        "Click in the viewport",
        "probe the pixel: its whole equation with the numbers",
    ),
    (
        "Drag a light's gizmo",
        "move the light; drag a spot's tip to aim it",
    ),
];

/// The strip under the menu bar, the window's width: one row down to
/// an 800-point window, each choice a short label with its tooltip.
pub fn toolbar(ui: &mut egui::Ui, shared: &mut Shared) {
    egui::Panel::top("toolbar").show(ui, |ui| {
        ui.horizontal(|ui| toolbar_row(ui, shared));
    });
}

fn toolbar_row(ui: &mut egui::Ui, shared: &mut Shared) {
    egui::ComboBox::from_id_salt("toolbar method")
        .width(104.0)
        .selected_text(shared.method.name())
        .show_ui(ui, |ui| {
            for method in Method::ALL {
                ui.selectable_value(&mut shared.method, method, method.name())
                    .on_hover_text(method.tooltip());
            }
        })
        .response
        .on_hover_text("How the scene is lit: the local model or a global one (M)");
    ui.separator();
    for mode in ShadingMode::ALL {
        ui.selectable_value(&mut shared.scene.shading, mode, mode.name())
            .on_hover_text(format!("{} (Space cycles)", shading_tooltip(mode)));
    }
    ui.separator();
    for model in [SpecularModel::BlinnPhong, SpecularModel::Phong] {
        ui.selectable_value(&mut shared.scene.specular_model, model, model.name())
            .on_hover_text(match model {
                SpecularModel::BlinnPhong => "spec = max(0, N·H)^s, H = normalize(L + V)",
                SpecularModel::Phong => "spec = max(0, R·V)^s, R = 2(N·L)N - L",
            });
    }
    ui.separator();
    let (play, tooltip) = if shared.playing {
        ("Pause", "Pause the orbiting lights (P)")
    } else {
        ("Play", "Play: the lights orbit (P)")
    };
    if ui.button(play).on_hover_text(tooltip).clicked() {
        shared.playing = !shared.playing;
    }
    egui::ComboBox::from_id_salt("toolbar term view")
        .width(92.0)
        .selected_text(shared.scene.view.name())
        .show_ui(ui, |ui| {
            for view in TermView::ALL {
                ui.selectable_value(&mut shared.scene.view, view, view.name())
                    .on_hover_text(term_tooltip(view));
            }
        })
        .response
        .on_hover_text("Show the full color or one term alone");
    egui::ComboBox::from_id_salt("toolbar compare")
        .width(104.0)
        .truncate()
        .selected_text(compare_name(shared.compare))
        .show_ui(ui, |ui| {
            for compare in Compare::ALL {
                ui.selectable_value(&mut shared.compare, compare, compare_name(compare));
            }
        })
        .response
        .on_hover_text(format!(
            "Split the viewport: a variant of the scene on the right ({})",
            compare_name(shared.compare)
        ));
    if ui
        .button("?")
        .on_hover_text(
            "Keyboard shortcuts (F1). Click a pixel: probe it · Drag: orbit · Shift+drag or \
             right-drag: pan · Wheel: zoom · Space: next shading mode · P: play",
        )
        .clicked()
    {
        shared.show_shortcuts = !shared.show_shortcuts;
    }
}

/// The View and Help menus of the menu bar.
pub fn view_and_help_menus(
    ui: &mut egui::Ui,
    shared: &mut Shared,
    [form_factors, residuals, photons]: [&mut bool; 3],
) {
    ui.menu_button("View", |ui| {
        ui.menu_button("Method", |ui| {
            for method in Method::ALL {
                ui.radio_value(&mut shared.method, method, method.name())
                    .on_hover_text(method.tooltip());
            }
        });
        ui.checkbox(form_factors, "Form-factor matrix")
            .on_hover_text("Radiosity's F as an image, log scale, patches by object");
        ui.checkbox(residuals, "Solver residuals")
            .on_hover_text("Residual against sweep of the four solvers on the last solution");
        ui.checkbox(photons, "Show photons")
            .on_hover_text(super::photon_view::SHOW_PHOTONS_TOOLTIP);
        ui.separator();
        ui.checkbox(&mut shared.show_heatmap, "Error heatmap");
        ui.checkbox(&mut shared.show_diagnostics, "Diagnostics overlay");
        ui.separator();
        egui::gui_zoom::zoom_menu_buttons(ui);
    });
    ui.menu_button("Help", |ui| {
        if ui
            .add(egui::Button::new("Keyboard shortcuts").shortcut_text("F1"))
            .clicked()
        {
            shared.show_shortcuts = true;
            ui.close();
        }
    });
}

/// F1 opens the shortcuts window (Escape closes it: `escape.rs`).
pub fn shortcuts_window(ctx: &egui::Context, shared: &mut Shared) {
    if ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::F1)) {
        shared.show_shortcuts = !shared.show_shortcuts;
    }
    if !shared.show_shortcuts {
        return;
    }
    egui::Window::new("Keyboard shortcuts")
        .id(super::escape::window_id("Keyboard shortcuts"))
        .open(&mut shared.show_shortcuts)
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for (keys, what) in SHORTCUTS {
                    ui.strong(keys);
                    ui.label(what);
                    ui.end_row();
                }
            });
        });
}

/// How the compare menu names each choice, short enough for its box.
pub fn compare_name(compare: Compare) -> String {
    match compare {
        Compare::Off => "No compare".to_owned(),
        Compare::Shading(mode) => format!("vs {}", mode.name()),
        Compare::SpecularModels => "Phong vs Blinn".to_owned(),
        Compare::Methods => "Local vs global".to_owned(),
    }
}
