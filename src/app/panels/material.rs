//! The Material section: which object, its local and global material, and
//! where it stands.

use super::color::ColorSpace;
use super::widgets::{
    FIELD_WIDTH, MAX_VALUE, WORLD, color_row, color_space, field, number, panel_number, row,
    vec3_row,
};
use crate::app::shared::Shared;
use crate::scene::{MAX_IOR, MIN_IOR, Material, Method, Object, Transform};

/// The shininess slider's top: larger values are typed.
const MAX_SHININESS_SLIDER: f32 = 1e4;
/// The smallest scale a field drags to: smaller ones (down to 1e-6) are typed
/// in files; at 0 the object would vanish and the scene be invalid.
const MIN_FIELD_SCALE: f32 = 1e-3;

/// The Material section: which object, and its material.
pub fn material_section(ui: &mut egui::Ui, shared: &mut Shared) {
    let names = shared.scene.object_names();
    shared.selected_object = shared.selected_object.min(names.len().saturating_sub(1));
    egui::ComboBox::from_label("Object to edit")
        .selected_text(
            names
                .get(shared.selected_object)
                .cloned()
                .unwrap_or_default(),
        )
        .show_ui(ui, |ui| {
            for (i, name) in names.iter().enumerate() {
                ui.selectable_value(&mut shared.selected_object, i, name);
            }
        });
    let space = color_space(shared.scene.encoding);
    let global = (0..2).any(|slot| shared.slot_method(slot) != Method::Local);
    if let Some(object) = shared.scene.objects.get_mut(shared.selected_object) {
        object_ui(ui, object, space, global);
    }
}

/// The slider's shininess at `t` in `[0, 1]` (and past 1 for typed values):
/// 0 to 1 over the first tenth, 1 to 256 (the useful range) logarithmic over
/// the next eight tenths, 256 to 10⁴ over the last tenth.
fn shininess_at(t: f64) -> f64 {
    if t <= 0.1 {
        (t / 0.1).max(0.0)
    } else if t <= 0.9 {
        256f64.powf((t - 0.1) / 0.8)
    } else {
        256.0 * (f64::from(MAX_SHININESS_SLIDER) / 256.0).powf((t - 0.9) / 0.1)
    }
}

/// The inverse of [`shininess_at`].
fn shininess_position(s: f64) -> f64 {
    if s <= 1.0 {
        0.1 * s.max(0.0)
    } else if s <= 256.0 {
        0.1 + 0.8 * s.log(256.0)
    } else {
        0.9 + 0.1 * (s / 256.0).ln() / (f64::from(MAX_SHININESS_SLIDER) / 256.0).ln()
    }
}

fn shininess_row(ui: &mut egui::Ui, shininess: &mut f32) {
    let tooltip = "s — specular exponent, in max(0, N·H)^s (Blinn-Phong) or max(0, R·V)^s \
                   (Phong); larger s, smaller highlight. The slider gives 1 to 256 most of its \
                   length and reaches 10⁴; type a value to go up to 10⁶.";
    row(ui, "Shininess s", tooltip, |ui, label| {
        let spacing = ui.spacing().item_spacing.x;
        ui.spacing_mut().slider_width = (ui.available_width() - FIELD_WIDTH - spacing).max(60.0);
        let mut position = shininess_position(f64::from(*shininess));
        let slider = ui
            .add(
                egui::Slider::new(&mut position, 0.0..=1.0)
                    .show_value(false)
                    .clamping(egui::SliderClamping::Never),
            )
            .labelled_by(label)
            .on_hover_text(tooltip);
        if slider.changed() {
            // Round to what the field shows, so that a drag gives round values.
            let s = shininess_at(position.clamp(0.0, 1.0));
            *shininess = panel_number(s, 0..=2).parse().unwrap_or(s as f32);
        }
        let speed = (f64::from(*shininess) * 0.01).max(0.01);
        field(
            ui,
            shininess,
            0.0..=MAX_VALUE,
            speed,
            ("", "Shininess s"),
            tooltip,
        );
    });
}

/// The local model's terms of one material; `space` is how its colors reach the screen.
pub fn material_ui(ui: &mut egui::Ui, m: &mut Material, space: ColorSpace) {
    color_row(
        ui,
        "Ambient Ka",
        &mut m.ambient,
        space,
        "Ka — ambient color, in Σ Ka×A (not attenuated)",
    );
    color_row(
        ui,
        "Diffuse Kd",
        &mut m.diffuse,
        space,
        "Kd — diffuse color, in att·spot·Kd×C·max(0, N·L)",
    );
    color_row(
        ui,
        "Specular Ks",
        &mut m.specular,
        space,
        "Ks — specular color, in att·spot·Ks×C·spec",
    );
    color_row(
        ui,
        "Emissive Ke",
        &mut m.emissive,
        space,
        "Ke — emissive color, added once: color = Ke + Σ …",
    );
    shininess_row(ui, &mut m.shininess);
}

/// Whether the section `name` below an object's material is open, kept in
/// egui's memory like a collapsing header's state.
fn toggle(ui: &mut egui::Ui, name: &str, tooltip: &str) -> bool {
    let id = ui.scope_id().with(name);
    let mut open = ui.data(|d| d.get_temp::<bool>(id)).unwrap_or(false);
    ui.toggle_value(&mut open, name).on_hover_text(tooltip);
    ui.data_mut(|d| d.insert_temp(id, open));
    open
}

/// One object: its material, then one row of switches for the rest, then
/// SPEC.md 8.1's energy warning on one line (its hover holds the whole
/// text), so that the View, Compare and Plots sections stay in reach at
/// 1280×800.
/// `global`: a global method is shown, and the energy rule matters.
fn object_ui(ui: &mut egui::Ui, object: &mut Object, space: ColorSpace, global: bool) {
    let m = &mut object.material;
    material_ui(ui, m, space);
    let (glass, transform) = ui
        .horizontal(|ui| {
            ui.checkbox(&mut m.use_vertex_colors, "Use vertex colors")
                .on_hover_text(
                    "Kd and Ka are multiplied by the mesh's per-vertex color c: Kd×c, Ka×c",
                );
            (
                toggle(
                    ui,
                    "Mirror and glass",
                    "Mirror Km, transmission Kt and index of refraction: for the global methods",
                ),
                toggle(
                    ui,
                    "Transform",
                    "Where the object stands: scale, rotation, translation",
                ),
            )
        })
        .inner;
    if glass {
        global_material_ui(ui, m, space);
    }
    if transform {
        transform_ui(ui, &mut object.transform);
    }
    // The local model shows any material as it is (the lecture's cube has
    // Kd + Ks = 1.8): the rule is said where a global method is shown.
    if let Some(warning) = object.material.energy_warning().filter(|_| global) {
        // Wrapped, whole: a truncated label would add its own tooltip of
        // the full text under this one.
        let text = format!("Warning: this material {warning}");
        ui.add(
            egui::Label::new(egui::RichText::new(&text).color(ui.visuals().warn_fg_color)).wrap(),
        )
        .on_hover_text(
            "SPEC.md 8.1: a material conserves energy when Kd + Ks + Km + Kt <= 1 in every \
             channel. The local modes show it as it is; the global methods would add light \
             that no emitter gave.",
        );
    }
}

/// What the global methods add to a material (SPEC.md 8.1).
fn global_material_ui(ui: &mut egui::Ui, m: &mut Material, space: ColorSpace) {
    const GLOBAL_ONLY: &str = "Local modes ignore it; ray/path tracing and photon mapping use it (radiosity is \
         Lambertian and ignores it too).";
    color_row(
        ui,
        "Mirror Km",
        &mut m.mirror,
        space,
        &format!(
            "Km — perfect mirror reflection: the share of the light arriving that leaves along \
             the mirror direction, per channel, no unit, 0 to 1. {GLOBAL_ONLY}"
        ),
    );
    color_row(
        ui,
        "Transmission Kt",
        &mut m.transmission,
        space,
        &format!(
            "Kt — perfect refraction (Snell's law; total internal reflection reflects): the \
             share of the light arriving that passes through, per channel, no unit, 0 to 1. \
             {GLOBAL_ONLY}"
        ),
    );
    number(
        ui,
        "Index of refraction",
        &mut m.ior,
        MIN_IOR..=MAX_IOR,
        0.005,
        &format!(
            "ior — index of refraction, inside over outside: no unit, {MIN_IOR} to {MAX_IOR} \
             (air 1, water 1.33, glass 1.5, diamond 2.42; below 1 for a bubble). Bends the \
             rays that Kt lets through. {GLOBAL_ONLY}"
        ),
    );
}

/// Where an object stands: scale, then rotate, then translate.
fn transform_ui(ui: &mut egui::Ui, t: &mut Transform) {
    vec3_row(
        ui,
        "Translation",
        &mut t.translation,
        WORLD,
        "Where the object's origin is, in world units",
    );
    vec3_row(
        ui,
        "Rotation °",
        &mut t.rotation_deg,
        (-MAX_VALUE..=MAX_VALUE, 0.5),
        "Rotation about x, then y, then z, in degrees (after scaling, before translation)",
    );
    vec3_row(
        ui,
        "Scale",
        &mut t.scale,
        (MIN_FIELD_SCALE..=MAX_VALUE, 0.01),
        "Size along the object's own x, y and z (1 = as built); normals follow",
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shininess_slider_gives_1_to_256_eight_tenths_of_its_length() {
        assert_eq!(shininess_at(0.0), 0.0);
        assert!((shininess_at(0.1) - 1.0).abs() < 1e-12);
        assert!((shininess_at(0.5) - 16.0).abs() < 1e-9);
        assert!((shininess_at(0.9) - 256.0).abs() < 1e-9);
        assert!((shininess_at(1.0) - f64::from(MAX_SHININESS_SLIDER)).abs() < 1e-6);
        for s in [0.0, 0.5, 1.0, 7.0, 64.0, 256.0, 1000.0, 1e4, 1e6] {
            let back = shininess_at(shininess_position(s));
            assert!((back - s).abs() <= s * 1e-9 + 1e-12, "{s} -> {back}");
        }
    }
}
