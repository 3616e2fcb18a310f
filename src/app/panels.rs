//! The side panel: every scene parameter, each with a tooltip naming the
//! term it drives and its formula.

use glam::Vec3;

use super::number::no_negative_zero;
use super::overlays::{DIAGNOSIS_COLORS, HEATMAP_SCALE, false_color};
use super::probe_panel::ProbeState;
use super::shared::{Compare, Shared};
use super::teaching::{BLINN_PHONG_PER_PHONG, plots_ui, rescaled_shininess};
use crate::scene::Method;
use crate::scene::subject::{Subject, set_subject};
use crate::scene::{
    Camera, Color, Light, LightKind, MAX_IOR, MAX_LIGHTS, MIN_IOR, Material, MeshSource, Normals,
    Object, Orbit, OutputEncoding, Scene, ShadingMode, SpecularModel, TermView, Transform,
};

mod color;
use color::{ColorSpace, color_edit};

/// Largest value the number fields offer (the validation limit).
const MAX_VALUE: f32 = 1e6;
pub const MAX_SHININESS_SLIDER: f32 = 1e4;
/// The smallest scale a field drags to: smaller ones (down to 1e-6) are typed
/// in files; at 0 the object would vanish and the scene be invalid.
const MIN_FIELD_SCALE: f32 = 1e-3;

pub fn shading_tooltip(mode: ShadingMode) -> &'static str {
    match mode {
        ShadingMode::Flat => {
            "Flat — one color per triangle, lit at its centroid with its face normal"
        }
        ShadingMode::Gouraud => {
            "Gouraud — lit at each vertex, clamped, colors interpolated across the triangle"
        }
        ShadingMode::Phong => "Phong — position and normal interpolated, lit at every pixel",
    }
}

pub fn term_tooltip(view: TermView) -> &'static str {
    match view {
        TermView::Full => "Ke + Σ [Ka×A + att·spot·(Kd×C·max(0,N·L) + Ks×C·spec)]",
        TermView::Emissive => "Ke — added once, not per light",
        TermView::Ambient => "Σ Ka×A — neither attenuated nor coned",
        TermView::Diffuse => "Σ att·spot·Kd×C·max(0, N·L)",
        TermView::Specular => "Σ att·spot·Ks×C·spec, zero where N·L ≤ 0",
    }
}

/// Width of a row's label, so that the fields of every row line up.
const LABEL_WIDTH: f32 = 84.0;
/// Width of every number field: `panel_number` writes at most seven
/// characters, so that typing a large value widens nothing.
const FIELD_WIDTH: f32 = 62.0;

/// The panel's number format: egui's, without `-0`, with at most five
/// significant digits (exponent notation from 10⁵), so that a field's width
/// does not depend on its value.
fn panel_number(x: f64, decimals: std::ops::RangeInclusive<usize>) -> String {
    if x.abs() >= 1e5 {
        return format!("{x:.1e}");
    }
    let integer_digits = if x.abs() < 1.0 {
        1
    } else {
        x.abs().log10().floor() as usize + 1
    };
    let most = (*decimals.end()).min(5 - integer_digits);
    let least = (*decimals.start()).min(most);
    no_negative_zero(egui::emath::format_with_decimals_in_range(x, least..=most))
}

/// A row: a label of fixed width (its tooltip says what it drives), then
/// the controls `add` puts there.
fn row<R>(
    ui: &mut egui::Ui,
    label: &str,
    tooltip: &str,
    add: impl FnOnce(&mut egui::Ui, egui::Id) -> R,
) -> R {
    ui.horizontal(|ui| {
        let size = egui::vec2(LABEL_WIDTH, ui.spacing().interact_size.y);
        let label = ui
            .allocate_ui_with_layout(
                size,
                egui::Layout::left_to_right(egui::Align::Center),
                |ui| {
                    ui.set_min_size(size);
                    ui.add(egui::Label::new(label).truncate())
                },
            )
            .inner
            .on_hover_text(tooltip);
        add(ui, label.id)
    })
    .inner
}

/// A number field of fixed width, called `name` by screen readers (and tests).
fn field(
    ui: &mut egui::Ui,
    value: &mut f32,
    range: std::ops::RangeInclusive<f32>,
    speed: f64,
    (prefix, name): (&str, &str),
    tooltip: &str,
) -> egui::Response {
    ui.add(
        egui::DragValue::new(value)
            .range(range)
            .speed(speed)
            .prefix(prefix)
            .clip_text(true)
            .min_size(egui::vec2(FIELD_WIDTH, ui.spacing().interact_size.y)),
    )
    .accessible_name(name)
    .on_hover_text(tooltip)
}

/// A color: a swatch showing it as the viewport does (a click opens a
/// picker), and typed channels that may go past 1 (which saturates).
fn color_row(ui: &mut egui::Ui, label: &str, color: &mut Color, space: ColorSpace, tooltip: &str) {
    row(ui, label, tooltip, |ui, _| {
        color_edit(ui, &format!("{label} color"), color, space);
        for (channel, value) in ["r", "g", "b"].iter().zip(color.as_mut()) {
            field(
                ui,
                value,
                0.0..=MAX_VALUE,
                0.005,
                (&format!("{channel} "), &format!("{label} {channel}")),
                &format!("{label}, {channel} channel: {tooltip}"),
            );
        }
    });
}

fn vec3_row(
    ui: &mut egui::Ui,
    label: &str,
    v: &mut Vec3,
    (range, speed): (std::ops::RangeInclusive<f32>, f64),
    tooltip: &str,
) {
    row(ui, label, tooltip, |ui, _| {
        for (axis, value) in ["x", "y", "z"].iter().zip(v.as_mut()) {
            field(
                ui,
                value,
                range.clone(),
                speed,
                (&format!("{axis} "), &format!("{label} {axis}")),
                &format!("{label} {axis}: {tooltip}"),
            );
        }
    });
}

fn number(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut f32,
    range: std::ops::RangeInclusive<f32>,
    speed: f64,
    tooltip: &str,
) {
    row(ui, label, tooltip, |ui, _| {
        field(ui, value, range, speed, ("", label), tooltip);
    });
}

/// World lengths and positions.
const WORLD: (std::ops::RangeInclusive<f32>, f64) = (-MAX_VALUE..=MAX_VALUE, 0.05);

/// The slider's shininess at `t` in `[0, 1]` (and past 1 for typed values):
/// 0 to 1 over the first tenth, 1 to 256 (the useful range) logarithmic over
/// the next eight tenths, 256 to 10⁴ over the last tenth.
pub fn shininess_at(t: f64) -> f64 {
    if t <= 0.1 {
        (t / 0.1).max(0.0)
    } else if t <= 0.9 {
        256f64.powf((t - 0.1) / 0.8)
    } else {
        256.0 * (f64::from(MAX_SHININESS_SLIDER) / 256.0).powf((t - 0.9) / 0.1)
    }
}

/// The inverse of [`shininess_at`].
pub fn shininess_position(s: f64) -> f64 {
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

fn light_kind_name(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Directional { .. } => "directional",
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
    }
}

/// Converts a light to another kind, keeping its position, direction and
/// orbit. A directional light cannot orbit: its orbit waits in `parked`
/// until the light has a position again.
fn set_kind(light: &mut Light, kind: &str, parked: &mut Option<Orbit>) {
    let position = match light.kind {
        LightKind::Point { position } | LightKind::Spot { position, .. } => position,
        LightKind::Directional { direction } => -direction.normalize_or_zero() * 3.0,
    };
    let direction = match light.kind {
        LightKind::Directional { direction } | LightKind::Spot { direction, .. } => direction,
        LightKind::Point { .. } => -light.position_at(0.0).unwrap_or(position),
    };
    let direction = if direction.length_squared() > 1e-12 {
        direction
    } else {
        -Vec3::Y
    };
    if kind == "directional" {
        *parked = light.orbit.take().or(parked.take());
    } else if light.orbit.is_none() {
        light.orbit = parked.take();
    }
    light.kind = match kind {
        "directional" => LightKind::Directional { direction },
        "point" => LightKind::Point { position },
        _ => LightKind::Spot {
            position,
            direction,
            inner_deg: 20.0,
            outer_deg: 30.0,
            falloff: 1.0,
        },
    };
}

/// A point or spot light's position (an orbiting one is placed by its orbit).
fn position_row(ui: &mut egui::Ui, position: &mut Vec3) {
    vec3_row(
        ui,
        "Position Q",
        position,
        WORLD,
        "Q — light position in world units; L = normalize(Q - P), d = |Q - P|",
    );
}

/// kc, kl and kq on one row; none may reach 0 while the other two are 0
/// (SPEC.md section 6), so the field stops just above it.
fn attenuation_row(ui: &mut egui::Ui, light: &mut Light) {
    let att = "att = 1/(kc + kl·d + kq·d²), d in world units; kc, kl and kq cannot all be 0";
    row(ui, "Attenuation", att, |ui, _| {
        let least = 1e-3;
        let floor = |others: f32| if others > 0.0 { 0.0 } else { least };
        let (kc, kl, kq) = (light.kc, light.kl, light.kq);
        field(
            ui,
            &mut light.kc,
            floor(kl + kq)..=MAX_VALUE,
            0.01,
            ("kc ", "kc"),
            &format!("kc — constant attenuation, in {att}"),
        );
        field(
            ui,
            &mut light.kl,
            floor(kc + kq)..=MAX_VALUE,
            0.005,
            ("kl ", "kl"),
            &format!("kl — linear attenuation, in {att}"),
        );
        field(
            ui,
            &mut light.kq,
            floor(kc + kl)..=MAX_VALUE,
            0.001,
            ("kq ", "kq"),
            &format!("kq — quadratic attenuation, in {att}"),
        );
    });
}

fn orbit_ui(ui: &mut egui::Ui, light: &mut Light) {
    let tooltip = "Moves the light on a circle of radius r, h above its center, over time (Play); \
                   world units";
    row(ui, "Orbit", tooltip, |ui, _| {
        let mut orbiting = light.orbit.is_some();
        if ui
            .checkbox(&mut orbiting, "")
            .accessible_name("Orbit")
            .on_hover_text(tooltip)
            .changed()
        {
            light.orbit = orbiting.then(|| {
                let p = light.position_at(0.0).unwrap_or(Vec3::Y);
                Orbit {
                    radius: Vec3::new(p.x, 0.0, p.z).length().max(0.5),
                    height: p.y,
                    phase: (-p.z).atan2(p.x),
                    ..Orbit::default()
                }
            });
        }
        if let Some(orbit) = &mut light.orbit {
            field(
                ui,
                &mut orbit.radius,
                0.0..=MAX_VALUE,
                0.05,
                ("r ", "Orbit radius"),
                "Radius: distance from the orbit's center in the horizontal plane, world units",
            );
            field(
                ui,
                &mut orbit.height,
                -MAX_VALUE..=MAX_VALUE,
                0.05,
                ("h ", "Orbit height"),
                "Height above the orbit's center, world units",
            );
        }
    });
    let Some(orbit) = &mut light.orbit else {
        return;
    };
    row(
        ui,
        "Motion °",
        "ω: how fast it goes round, in degrees per second (positive: counter-clockwise seen \
         from above); φ: where it is at time 0, in degrees (0 is +x, 90 is -z)",
        |ui, _| {
            let mut speed = orbit.speed.to_degrees();
            if field(
                ui,
                &mut speed,
                -1e3f32.to_degrees()..=1e3f32.to_degrees(),
                0.5,
                ("ω ", "Orbit speed"),
                "Angular speed in degrees per second; positive is counter-clockwise seen from above",
            )
            .changed()
            {
                orbit.speed = speed.to_radians();
            }
            let mut phase = orbit.phase.to_degrees();
            if field(
                ui,
                &mut phase,
                -1e6f32.to_degrees()..=1e6f32.to_degrees(),
                0.5,
                ("φ ", "Orbit phase"),
                "Angle at time 0, in degrees (0 is +x, 90 is -z)",
            )
            .changed()
            {
                orbit.phase = phase.to_radians();
            }
        },
    );
}

fn light_ui(ui: &mut egui::Ui, light: &mut Light, space: ColorSpace, parked: &mut Option<Orbit>) {
    row(
        ui,
        "Kind",
        "Directional: L = -D, no attenuation; point: L = normalize(Q - P); spot: a point light \
         with a cone",
        |ui, _| {
            let current = light_kind_name(&light.kind);
            for kind in ["directional", "point", "spot"] {
                if ui.selectable_label(current == kind, kind).clicked() && current != kind {
                    set_kind(light, kind, parked);
                }
            }
        },
    );
    color_row(
        ui,
        "Color C",
        &mut light.color,
        space,
        "C — light color (diffuse and specular intensity), in Kd×C and Ks×C",
    );
    color_row(
        ui,
        "Ambient A",
        &mut light.ambient,
        space,
        "A — light ambient color, in Ka×A",
    );
    let orbiting = light.orbit.is_some();
    match &mut light.kind {
        LightKind::Directional { direction } => {
            vec3_row(
                ui,
                "Direction D",
                direction,
                (-MAX_VALUE..=MAX_VALUE, 0.01),
                "D — the way the light travels; L = normalize(-D)",
            );
        }
        LightKind::Point { position } => {
            if !orbiting {
                position_row(ui, position);
            }
        }
        LightKind::Spot {
            position,
            direction,
            inner_deg,
            outer_deg,
            falloff,
        } => {
            if !orbiting {
                position_row(ui, position);
            }
            vec3_row(
                ui,
                "Axis D",
                direction,
                (-MAX_VALUE..=MAX_VALUE, 0.01),
                "D — the way the spot shines; cosα = -L·normalize(D)",
            );
            let cone = "spot = clamp((cosα - cos θout) / (cos θin - cos θout), 0, 1)^f";
            row(
                ui,
                "Cone °",
                &format!(
                    "Half-angles in degrees: full light inside θin, none outside θout; {cone}"
                ),
                |ui, _| {
                    field(
                        ui,
                        inner_deg,
                        0.0..=90.0,
                        0.25,
                        ("in ", "Inner angle θin"),
                        &format!("θin — full light inside this half-angle, degrees; {cone}"),
                    );
                    field(
                        ui,
                        outer_deg,
                        0.0..=90.0,
                        0.25,
                        ("out ", "Outer angle θout"),
                        &format!(
                            "θout — no light outside this half-angle, degrees (θin ≥ θout: a \
                             hard edge); {cone}"
                        ),
                    );
                },
            );
            number(
                ui,
                "Falloff f",
                falloff,
                0.0..=1e3,
                0.05,
                &format!("f — falloff exponent, in {cone}"),
            );
        }
    }
    if !matches!(light.kind, LightKind::Directional { .. }) {
        attenuation_row(ui, light);
        orbit_ui(ui, light);
    }
}

/// A new light where the camera sees it: above and to the right of the
/// middle of the view, a little nearer than what the camera looks at. Its
/// color is a 60% white: the scene's lights already light it, and a full
/// white one more burns the floor under it white.
pub fn new_light(camera: &Camera) -> Light {
    let depth = camera.distance * 0.6;
    let half_height = (camera.fov_y_deg.to_radians() * 0.5).tan() * depth;
    let in_view = Vec3::new(0.3 * half_height, 0.45 * half_height, -depth);
    let position = camera.view_from_world().inverse().transform_point3(in_view);
    let mut light = Light::point(position, Vec3::splat(0.6));
    light.kl = 0.05;
    light.kq = 0.02;
    light
}

/// The panel's number format ([`panel_number`]).
pub fn number_formatter() -> egui::style::NumberFormatter {
    egui::style::NumberFormatter::new(panel_number)
}

/// The Material section: which object, and its material.
pub fn material_section(ui: &mut egui::Ui, shared: &mut Shared) {
    let names: Vec<String> = shared
        .scene
        .objects
        .iter()
        .map(|o| o.name.clone())
        .collect();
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

/// The side panel's own state: what its sections show and offer.
#[derive(Default)]
pub struct Panels {
    /// The specular model just changed (from, to): offer to rescale shininess.
    pub rescale_offer: Option<(SpecularModel, SpecularModel)>,
    /// Which light the plots show.
    pub plot_light: usize,
    /// The OBJ path typed in the scene panel.
    obj_path: String,
}

pub fn lights_ui(ui: &mut egui::Ui, shared: &mut Shared, panels: &mut Panels) {
    let space = color_space(shared.scene.encoding);
    let scene = &mut shared.scene;
    ui.horizontal(|ui| {
        let room = scene.lights.len() < MAX_LIGHTS;
        if ui
            .add_enabled(room, egui::Button::new("Add light"))
            .on_hover_text(
                "Adds a point light in front of the camera, above and right of what it looks \
                 at, at 60% white so that the floor does not burn out",
            )
            .on_disabled_hover_text(format!(
                "At most {MAX_LIGHTS} lights: the renderer's light array holds {MAX_LIGHTS}"
            ))
            .clicked()
        {
            scene.lights.push(new_light(&scene.camera));
            panels.plot_light = scene.lights.len() - 1;
        }
        ui.label(format!("{} of {MAX_LIGHTS}", scene.lights.len()));
    });
    let mut duplicate = None;
    let mut remove = None;
    for (i, light) in scene.lights.iter_mut().enumerate() {
        let title = format!("Light {} ({})", i + 1, light_kind_name(&light.kind));
        let parked_id = egui::Id::unique(("parked orbit", i));
        let mut parked = ui
            .data(|d| d.get_temp::<Option<Orbit>>(parked_id))
            .flatten();
        // Only the selected light starts open: the sections below stay in reach.
        let section = egui::CollapsingHeader::new(title)
            .id_salt(("light", i))
            .default_open(i == panels.plot_light)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.checkbox(&mut light.enabled, "Enabled")
                        .on_hover_text("A disabled light adds nothing, not even ambient");
                    if ui
                        .button(format!("Duplicate light {}", i + 1))
                        .on_hover_text("Adds a copy of this light")
                        .clicked()
                    {
                        duplicate = Some(i);
                    }
                    if ui
                        .button(format!("Remove light {}", i + 1))
                        .on_hover_text("Deletes this light (Ctrl+Z brings it back)")
                        .clicked()
                    {
                        remove = Some(i);
                    }
                });
                light_ui(ui, light, space, &mut parked);
            });
        ui.data_mut(|d| d.insert_temp(parked_id, parked));
        if section.header_response.clicked() {
            panels.plot_light = i;
        }
    }
    if let Some(i) = duplicate
        && scene.lights.len() < MAX_LIGHTS
    {
        let copy = scene.lights[i].clone();
        scene.lights.insert(i + 1, copy);
    }
    if let Some(i) = remove {
        scene.lights.remove(i);
    }
}

/// How the scene's colors reach the screen under `encoding`.
fn color_space(encoding: OutputEncoding) -> ColorSpace {
    match encoding {
        OutputEncoding::Classic => ColorSpace::Display,
        OutputEncoding::Srgb => ColorSpace::Linear,
    }
}

fn subject_name(subject: &Option<Subject>) -> &'static str {
    match subject {
        Some(Subject::Cube) => "Cube on plane",
        Some(Subject::Sphere) => "Sphere",
        Some(Subject::Torus) => "Torus",
        Some(Subject::Obj(_)) => "OBJ file",
        None => "Custom",
    }
}

pub fn scene_ui(ui: &mut egui::Ui, shared: &mut Shared, panels: &mut Panels) {
    let current = Subject::of(&shared.scene);
    ui.horizontal(|ui| {
        ui.label("Object").on_hover_text("What stands on the plane");
        for subject in [Subject::Cube, Subject::Sphere, Subject::Torus] {
            let selected = current.as_ref() == Some(&subject);
            if ui
                .selectable_label(selected, subject_name(&Some(subject.clone())))
                .clicked()
                && !selected
            {
                set_subject(&mut shared.scene, &subject);
            }
        }
    });
    ui.horizontal(|ui| {
        let field = ui
            .add(
                egui::TextEdit::singleline(&mut panels.obj_path)
                    .hint_text("path/to/model.obj")
                    .desired_width(180.0),
            )
            .on_hover_text(
                "A Wavefront OBJ file to put on the plane, scaled to 2 units and framed",
            );
        let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui
            .button("Load OBJ")
            .on_hover_text("Loads the model typed on the left")
            .clicked()
            || entered)
            && !panels.obj_path.trim().is_empty()
        {
            set_subject(
                &mut shared.scene,
                &Subject::Obj(panels.obj_path.trim().into()),
            );
        }
    });
    for object in &mut shared.scene.objects {
        let tooltip = "Subdivisions: more triangles approximate the surface better, and cost more";
        match &mut object.mesh {
            MeshSource::Cube { tessellation } | MeshSource::Plane { tessellation, .. } => {
                ui.add(
                    egui::Slider::new(tessellation, 1..=128)
                        .text(format!("{} tessellation", object.name)),
                )
                .on_hover_text(tooltip);
            }
            MeshSource::Sphere { tessellation } => {
                ui.add(
                    egui::Slider::new(tessellation, 2..=256)
                        .text(format!("{} tessellation", object.name)),
                )
                .on_hover_text(tooltip);
            }
            MeshSource::Torus { tessellation, .. } => {
                ui.add(
                    egui::Slider::new(tessellation, 3..=256)
                        .text(format!("{} tessellation", object.name)),
                )
                .on_hover_text(tooltip);
            }
            MeshSource::Obj { path, .. } => {
                ui.label(format!("{}: {}", object.name, path.display()));
            }
        }
    }
    normals_ui(ui, &mut shared.scene);
}

/// One crease-angle control per model file, for all the objects cut from
/// it: a model's parts share its normals, which are made over the whole.
fn normals_ui(ui: &mut egui::Ui, scene: &mut Scene) {
    let mut models: Vec<(std::path::PathBuf, Normals)> = Vec::new();
    for object in &scene.objects {
        if let MeshSource::Obj { path, normals, .. } = &object.mesh
            && !models.iter().any(|(p, _)| p == path)
        {
            models.push((path.clone(), *normals));
        }
    }
    for (path, mut normals) in models {
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let tooltip = "Crease angle, in degrees (0 to 180): smooth normals are made where the \
                       file has none (or with Recompute), averaged across every edge whose two \
                       faces meet at no more than this angle; past it the edge stays sharp. 0 \
                       shows every face flat, 180 smooths everywhere; 30 keeps a machined \
                       part's edges.";
        let before = normals;
        row(ui, &format!("{name} crease"), tooltip, |ui, label| {
            ui.add(
                egui::Slider::new(&mut normals.crease_deg, 0.0..=180.0)
                    .suffix("°")
                    .step_by(1.0),
            )
            .labelled_by(label)
            .on_hover_text(tooltip);
            ui.checkbox(&mut normals.recompute, "Recompute")
                .on_hover_text("Make the normals from the faces even where the file has its own");
        });
        if normals != before {
            for object in &mut scene.objects {
                if let MeshSource::Obj {
                    path: p,
                    normals: n,
                    ..
                } = &mut object.mesh
                    && *p == path
                {
                    *n = normals;
                }
            }
        }
    }
}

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

pub fn camera_ui(ui: &mut egui::Ui, scene: &mut Scene, home: Camera) {
    let camera = &mut scene.camera;
    number(
        ui,
        "Yaw °",
        &mut camera.yaw_deg,
        -1e6..=1e6,
        0.5,
        "Rotation about +Y in degrees; drag in the viewport or use Left/Right",
    );
    number(
        ui,
        "Pitch °",
        &mut camera.pitch_deg,
        -89.0..=89.0,
        0.5,
        "Elevation above the target in degrees; drag in the viewport or use Up/Down",
    );
    number(
        ui,
        "Distance",
        &mut camera.distance,
        1e-3..=1e5,
        0.05,
        "From the eye to the target, in world units; the mouse wheel or Page Up/Down",
    );
    number(
        ui,
        "Field of view °",
        &mut camera.fov_y_deg,
        1.0..=170.0,
        0.5,
        "Vertical field of view in degrees",
    );
    if ui
        .button("Reset camera")
        .on_hover_text("Back to the scene's own view, as it was opened or last saved (Home)")
        .clicked()
    {
        scene.camera = home;
    }
}

pub fn animation_ui(ui: &mut egui::Ui, shared: &mut Shared) {
    ui.horizontal(|ui| {
        let label = if shared.playing { "Pause" } else { "Play" };
        if ui
            .button(label)
            .on_hover_text("Moves the orbiting lights (P)")
            .clicked()
        {
            shared.playing = !shared.playing;
        }
        let end = shared.time.max(60.0);
        ui.add(
            egui::Slider::new(&mut shared.time, 0.0..=end)
                .suffix(" s")
                .text("Time"),
        )
        .on_hover_text("Animation time: where the orbiting lights are");
    });
}

/// After a change of specular model: offer to rescale the selected
/// object's shininess (or every object's) so that its highlight keeps its
/// size. The offer floats below `anchor`, the specular row, so that the
/// controls under it do not move.
fn rescale_offer_ui(ui: &egui::Ui, anchor: egui::Rect, shared: &mut Shared, panels: &mut Panels) {
    let Some((from, to)) = panels.rescale_offer else {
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
        panels.rescale_offer = None;
    }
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

pub fn plots_panel(
    ui: &mut egui::Ui,
    shared: &Shared,
    panels: &mut Panels,
    probe: Option<&ProbeState>,
) {
    let count = shared.scene.lights.len();
    if count > 0 {
        panels.plot_light = panels.plot_light.min(count - 1);
        egui::ComboBox::from_label("Light to plot")
            .selected_text(format!("Light {}", panels.plot_light + 1))
            .show_ui(ui, |ui| {
                for i in 0..count {
                    ui.selectable_value(&mut panels.plot_light, i, format!("Light {}", i + 1));
                }
            });
    }
    let shininess = shared
        .scene
        .objects
        .get(shared.selected_object)
        .map_or(0.0, |o| o.material.shininess);
    // The probed point's distance to the plotted light, when probing.
    let probed_distance = probe
        .and_then(|state| state.result.as_ref())
        .and_then(|probe| probe.points.first())
        .and_then(|point| point.lights.iter().find(|l| l.index == panels.plot_light))
        .map(|light| light.d);
    plots_ui(
        ui,
        &shared.scene,
        (count > 0).then_some(panels.plot_light),
        shininess,
        scene_reach(shared, panels.plot_light),
        probed_distance,
    );
}

/// The shading mode and the specular model on one row, and the offer to
/// rescale shininess when the model changes.
pub fn shading_ui(ui: &mut egui::Ui, shared: &mut Shared, panels: &mut Panels) {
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
    rescale_offer_ui(ui, modes.response.rect, shared, panels);
}

/// The distance from the plotted light to the farthest corner of the
/// scene's bounds (0 without meshes or a positioned light).
fn scene_reach(shared: &Shared, plot_light: usize) -> f64 {
    let light = shared.scene.lights.get(plot_light);
    let (Some(position), Some(meshes)) = (
        light.and_then(|l| l.position_at(shared.time)),
        shared.meshes.as_ref(),
    ) else {
        return 0.0;
    };
    let corners = shared
        .scene
        .objects
        .iter()
        .zip(&meshes.0)
        .flat_map(|(object, mesh)| {
            let (lo, hi) = mesh.bounds();
            let world_from_local = object.transform.world_from_local();
            (0..8).map(move |i| {
                let pick = |bit: u32, a: f32, b: f32| if i & bit == 0 { a } else { b };
                world_from_local.transform_point3(Vec3::new(
                    pick(1, lo.x, hi.x),
                    pick(2, lo.y, hi.y),
                    pick(4, lo.z, hi.z),
                ))
            })
        });
    corners
        .map(|c| f64::from(c.distance(position)))
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::number::fixed;

    #[test]
    fn numbers_never_read_negative_zero_and_keep_their_width() {
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.0, 1), "0.0");
        assert_eq!(fixed(-0.25, 1), "-0.2");
        assert_eq!(panel_number(-0.0001, 0..=3), "0.000");
        assert_eq!(panel_number(-1e-9, 3..=3), "0.000");
        assert_eq!(panel_number(0.31, 0..=3), "0.31");
        for x in [
            -999_999.9,
            123_456.8,
            -99_999.99,
            0.001_25,
            -1.0 / 3.0,
            12_345.678,
        ] {
            let text = panel_number(x, 0..=6);
            assert!(text.len() <= 7, "{x}: {text}");
            let back: f64 = text.parse().expect("parses back");
            assert!((back - x).abs() <= x.abs() * 0.05 + 1e-3, "{x}: {text}");
        }
    }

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

    #[test]
    fn a_new_light_stands_in_front_of_the_camera_off_its_axis() {
        let camera = Camera {
            target: Vec3::new(4.0, 0.0, -7.0),
            yaw_deg: 123.0,
            pitch_deg: -10.0,
            ..Camera::default()
        };
        let LightKind::Point { position } = new_light(&camera).kind else {
            panic!("a point light");
        };
        let clip = camera.clip_from_world(1.0) * position.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        assert!(clip.w > 0.0 && ndc.x > 0.1 && ndc.x < 0.5, "{ndc}");
        assert!(ndc.y > 0.2 && ndc.y < 0.7, "above the middle: {ndc}");
    }

    #[test]
    fn switching_to_directional_and_back_keeps_the_orbit() {
        let mut light = Scene::default().lights[0].clone();
        let orbit = light.orbit.clone();
        let mut parked = None;
        set_kind(&mut light, "directional", &mut parked);
        assert!(light.orbit.is_none(), "a directional light cannot orbit");
        set_kind(&mut light, "spot", &mut parked);
        assert_eq!(light.orbit, orbit);
        assert!(light.validate("light").is_ok());
    }
}
