//! The side panel: every scene parameter, each with a tooltip naming the
//! term it drives and its formula.

use glam::Vec3;

use super::probe_panel::{DIAGNOSIS_COLORS, HEATMAP_SCALE, false_color};
use super::teaching::{BLINN_PHONG_PER_PHONG, plots_ui, rescaled_shininess};
use super::{Compare, EditorApp};
use crate::scene::subject::{Subject, set_subject};
use crate::scene::{
    Color, Light, LightKind, MAX_LIGHTS, Material, MeshSource, Orbit, OutputEncoding, Scene,
    ShadingMode, SpecularModel, TermView,
};

/// Largest value the number fields offer (the validation limit).
const MAX_VALUE: f32 = 1e6;
pub const MAX_SHININESS_SLIDER: f32 = 1e4;

pub fn specular_name(model: SpecularModel) -> &'static str {
    match model {
        SpecularModel::BlinnPhong => "Blinn-Phong",
        SpecularModel::Phong => "Phong",
    }
}

fn shading_name(mode: ShadingMode) -> &'static str {
    match mode {
        ShadingMode::Flat => "Flat",
        ShadingMode::Gouraud => "Gouraud",
        ShadingMode::Phong => "Phong",
    }
}

fn shading_tooltip(mode: ShadingMode) -> &'static str {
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

fn term_name(view: TermView) -> &'static str {
    match view {
        TermView::Full => "Full color",
        TermView::Emissive => "Emissive only",
        TermView::Ambient => "Ambient only",
        TermView::Diffuse => "Diffuse only",
        TermView::Specular => "Specular only",
    }
}

fn term_tooltip(view: TermView) -> &'static str {
    match view {
        TermView::Full => "Ke + Σ [Ka×A + att·spot·(Kd×C·max(0,N·L) + Ks×C·spec)]",
        TermView::Emissive => "Ke — added once, not per light",
        TermView::Ambient => "Σ Ka×A — neither attenuated nor coned",
        TermView::Diffuse => "Σ att·spot·Kd×C·max(0, N·L)",
        TermView::Specular => "Σ att·spot·Ks×C·spec, zero where N·L ≤ 0",
    }
}

/// A color: a picker for display values in [0, 1] and typed channels that
/// may go past 1 (which saturates).
fn color_row(ui: &mut egui::Ui, label: &str, color: &mut Color, tooltip: &str) {
    ui.horizontal(|ui| {
        ui.label(label).on_hover_text(tooltip);
        let mut rgb = color.clamp(Vec3::ZERO, Vec3::ONE).to_array();
        if egui::color_picker::color_edit_button_rgb(ui, &mut rgb)
            .on_hover_text(tooltip)
            .changed()
        {
            *color = Vec3::from_array(rgb);
        }
        for (channel, value) in ["r", "g", "b"].iter().zip(color.as_mut()) {
            ui.add(
                egui::DragValue::new(value)
                    .speed(0.005)
                    .range(0.0..=MAX_VALUE)
                    .max_decimals(3)
                    .prefix(format!("{channel} ")),
            )
            .on_hover_text(format!("{label}, {channel} channel: {tooltip}"));
        }
    });
}

fn vec3_row(ui: &mut egui::Ui, label: &str, v: &mut Vec3, speed: f32, tooltip: &str) {
    ui.horizontal(|ui| {
        ui.label(label).on_hover_text(tooltip);
        for (axis, value) in ["x", "y", "z"].iter().zip(v.as_mut()) {
            ui.add(
                egui::DragValue::new(value)
                    .speed(speed)
                    .range(-MAX_VALUE..=MAX_VALUE)
                    .max_decimals(3)
                    .prefix(format!("{axis} ")),
            )
            .on_hover_text(format!("{label} {axis}: {tooltip}"));
        }
    });
}

fn number(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut f32,
    range: std::ops::RangeInclusive<f32>,
    speed: f32,
    suffix: &str,
    tooltip: &str,
) {
    ui.horizontal(|ui| {
        ui.label(label).on_hover_text(tooltip);
        ui.add(
            egui::DragValue::new(value)
                .speed(speed)
                .range(range)
                .max_decimals(4)
                .suffix(suffix),
        )
        .on_hover_text(tooltip);
    });
}

pub fn material_ui(ui: &mut egui::Ui, m: &mut Material) {
    color_row(
        ui,
        "Ambient Ka",
        &mut m.ambient,
        "Ka — ambient color, in Σ Ka×A (not attenuated)",
    );
    color_row(
        ui,
        "Diffuse Kd",
        &mut m.diffuse,
        "Kd — diffuse color, in att·spot·Kd×C·max(0, N·L)",
    );
    color_row(
        ui,
        "Specular Ks",
        &mut m.specular,
        "Ks — specular color, in att·spot·Ks×C·spec",
    );
    color_row(
        ui,
        "Emissive Ke",
        &mut m.emissive,
        "Ke — emissive color, added once: color = Ke + Σ …",
    );
    ui.add(
        egui::Slider::new(&mut m.shininess, 0.0..=MAX_SHININESS_SLIDER)
            .logarithmic(true)
            .smallest_positive(0.01)
            .clamping(egui::SliderClamping::Never)
            .text("Shininess s"),
    )
    .on_hover_text(
        "s — specular exponent, in max(0, N·H)^s (Blinn-Phong) or max(0, R·V)^s (Phong); \
         larger s, smaller highlight. Type a value to go past the slider (up to 10⁶).",
    );
    m.shininess = m.shininess.clamp(0.0, MAX_VALUE);
    ui.checkbox(&mut m.use_vertex_colors, "Use vertex colors")
        .on_hover_text("Kd and Ka are multiplied by the mesh's per-vertex color c: Kd×c, Ka×c");
}

fn light_kind_name(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Directional { .. } => "directional",
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
    }
}

/// Converts a light to another kind, keeping its position and direction.
fn set_kind(light: &mut Light, kind: &str) {
    let position = light.position_at(0.0).unwrap_or(Vec3::new(0.0, 3.0, 0.0));
    let direction = match light.kind {
        LightKind::Directional { direction } | LightKind::Spot { direction, .. } => direction,
        LightKind::Point { position } => -position,
    };
    let direction = if direction.length_squared() > 1e-12 {
        direction
    } else {
        -Vec3::Y
    };
    light.kind = match kind {
        "directional" => {
            light.orbit = None;
            LightKind::Directional { direction }
        }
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
        0.05,
        "Q — light position; L = normalize(Q - P), d = |Q - P|",
    );
}

fn light_ui(ui: &mut egui::Ui, light: &mut Light) {
    ui.checkbox(&mut light.enabled, "Enabled")
        .on_hover_text("A disabled light adds nothing, not even ambient");
    ui.horizontal(|ui| {
        ui.label("Kind").on_hover_text("Directional: L = -D, no attenuation; point: L = normalize(Q - P); spot: a point light with a cone");
        let current = light_kind_name(&light.kind);
        for kind in ["directional", "point", "spot"] {
            if ui.selectable_label(current == kind, kind).clicked() && current != kind {
                set_kind(light, kind);
            }
        }
    });
    color_row(
        ui,
        "Color C",
        &mut light.color,
        "C — light color (diffuse and specular intensity), in Kd×C and Ks×C",
    );
    color_row(
        ui,
        "Ambient A",
        &mut light.ambient,
        "A — light ambient color, in Ka×A",
    );
    match &mut light.kind {
        LightKind::Directional { direction } => {
            vec3_row(
                ui,
                "Direction D",
                direction,
                0.01,
                "D — the way the light travels; L = normalize(-D)",
            );
        }
        LightKind::Point { position } => {
            if light.orbit.is_none() {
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
            if light.orbit.is_none() {
                position_row(ui, position);
            }
            vec3_row(
                ui,
                "Axis D",
                direction,
                0.01,
                "D — the way the spot shines; cosα = -L·normalize(D)",
            );
            let cone = "spot = clamp((cosα - cos θout) / (cos θin - cos θout), 0, 1)^f";
            ui.add(
                egui::Slider::new(inner_deg, 0.0..=90.0)
                    .suffix("°")
                    .text("Inner angle θin"),
            )
            .on_hover_text(format!("θin — full light inside this half-angle; {cone}"));
            ui.add(
                egui::Slider::new(outer_deg, 0.0..=90.0)
                    .suffix("°")
                    .text("Outer angle θout"),
            )
            .on_hover_text(format!(
                "θout — no light outside this half-angle (θin ≥ θout: a hard edge); {cone}"
            ));
            number(
                ui,
                "Falloff f",
                falloff,
                0.0..=1e3,
                0.05,
                "",
                &format!("f — falloff exponent, in {cone}"),
            );
        }
    }
    if !matches!(light.kind, LightKind::Directional { .. }) {
        let att = "att = 1/(kc + kl·d + kq·d²)";
        number(
            ui,
            "kc",
            &mut light.kc,
            0.0..=MAX_VALUE,
            0.01,
            "",
            &format!("kc — constant attenuation, in {att}"),
        );
        number(
            ui,
            "kl",
            &mut light.kl,
            0.0..=MAX_VALUE,
            0.005,
            "",
            &format!("kl — linear attenuation, in {att}"),
        );
        number(
            ui,
            "kq",
            &mut light.kq,
            0.0..=MAX_VALUE,
            0.001,
            "",
            &format!("kq — quadratic attenuation, in {att}"),
        );
        if light.kc == 0.0 && light.kl == 0.0 && light.kq == 0.0 {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                "kc, kl and kq cannot all be 0; kc is set back to 1",
            );
            light.kc = 1.0;
        }
        let mut orbiting = light.orbit.is_some();
        if ui
            .checkbox(&mut orbiting, "Orbit")
            .on_hover_text("Moves the light on a circle around a center over time (Play)")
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
            number(
                ui,
                "Speed",
                &mut orbit.speed,
                -1e3..=1e3,
                0.01,
                " rad/s",
                "Angular speed; positive is counter-clockwise seen from above",
            );
            number(
                ui,
                "Radius",
                &mut orbit.radius,
                0.0..=MAX_VALUE,
                0.05,
                "",
                "Distance from the orbit's center, in the horizontal plane",
            );
            number(
                ui,
                "Height",
                &mut orbit.height,
                -MAX_VALUE..=MAX_VALUE,
                0.05,
                "",
                "Height above the orbit's center",
            );
            number(
                ui,
                "Phase",
                &mut orbit.phase,
                -1e6..=1e6,
                0.01,
                " rad",
                "Angle at time 0",
            );
        }
    }
}

fn lights_ui(ui: &mut egui::Ui, scene: &mut Scene) {
    ui.horizontal(|ui| {
        let room = scene.lights.len() < MAX_LIGHTS;
        if ui
            .add_enabled(room, egui::Button::new("Add light"))
            .on_hover_text("Adds a white point light above the scene")
            .on_disabled_hover_text(format!(
                "At most {MAX_LIGHTS} lights: the renderer's light array holds {MAX_LIGHTS}"
            ))
            .clicked()
        {
            let mut light = Light::point(Vec3::new(0.0, 3.0, 2.0), Vec3::ONE);
            light.kq = 0.02;
            scene.lights.push(light);
        }
        ui.label(format!("{} of {MAX_LIGHTS}", scene.lights.len()));
    });
    let mut duplicate = None;
    let mut remove = None;
    for (i, light) in scene.lights.iter_mut().enumerate() {
        let title = format!("Light {} ({})", i + 1, light_kind_name(&light.kind));
        egui::CollapsingHeader::new(title)
            .id_salt(("light", i))
            .default_open(i < 2)
            .show(ui, |ui| {
                light_ui(ui, light);
                ui.horizontal(|ui| {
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
            });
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

fn subject_name(subject: &Option<Subject>) -> &'static str {
    match subject {
        Some(Subject::Cube) => "Cube on plane",
        Some(Subject::Sphere) => "Sphere",
        Some(Subject::Torus) => "Torus",
        Some(Subject::Obj(_)) => "OBJ file",
        None => "Custom",
    }
}

fn scene_ui(ui: &mut egui::Ui, app: &mut EditorApp) {
    let current = Subject::of(&app.scene);
    ui.horizontal(|ui| {
        ui.label("Object").on_hover_text("What stands on the plane");
        for subject in [Subject::Cube, Subject::Sphere, Subject::Torus] {
            let selected = current.as_ref() == Some(&subject);
            if ui
                .selectable_label(selected, subject_name(&Some(subject.clone())))
                .clicked()
                && !selected
            {
                set_subject(&mut app.scene, &subject);
            }
        }
    });
    ui.horizontal(|ui| {
        let field = ui
            .add(
                egui::TextEdit::singleline(&mut app.obj_path)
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
            && !app.obj_path.trim().is_empty()
        {
            set_subject(&mut app.scene, &Subject::Obj(app.obj_path.trim().into()));
        }
    });
    for object in &mut app.scene.objects {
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
}

fn view_ui(ui: &mut egui::Ui, scene: &mut Scene) {
    ui.horizontal_wrapped(|ui| {
        for view in TermView::ALL {
            ui.selectable_value(&mut scene.view, view, term_name(view))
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
    color_row(
        ui,
        "Background",
        &mut scene.background,
        "The color where no object is",
    );
}

fn camera_ui(ui: &mut egui::Ui, scene: &mut Scene) {
    let camera = &mut scene.camera;
    number(
        ui,
        "Yaw",
        &mut camera.yaw_deg,
        -1e6..=1e6,
        0.5,
        "°",
        "Rotation about +Y; drag in the viewport or use Left/Right",
    );
    number(
        ui,
        "Pitch",
        &mut camera.pitch_deg,
        -89.0..=89.0,
        0.5,
        "°",
        "Elevation above the target; drag in the viewport or use Up/Down",
    );
    number(
        ui,
        "Distance",
        &mut camera.distance,
        1e-3..=1e5,
        0.05,
        "",
        "From the eye to the target; the mouse wheel or Page Up/Down",
    );
    number(
        ui,
        "Field of view",
        &mut camera.fov_y_deg,
        1.0..=170.0,
        0.5,
        "°",
        "Vertical field of view",
    );
    if ui
        .button("Reset camera")
        .on_hover_text("Back to the default view (Home)")
        .clicked()
    {
        scene.camera = Scene::default().camera;
    }
}

fn animation_ui(ui: &mut egui::Ui, app: &mut EditorApp) {
    ui.horizontal(|ui| {
        let label = if app.playing { "Pause" } else { "Play" };
        if ui
            .button(label)
            .on_hover_text("Moves the orbiting lights (P)")
            .clicked()
        {
            app.playing = !app.playing;
        }
        let end = app.time.max(60.0);
        ui.add(
            egui::Slider::new(&mut app.time, 0.0..=end)
                .suffix(" s")
                .text("Time"),
        )
        .on_hover_text("Animation time: where the orbiting lights are");
    });
}

/// After a change of specular model: offer to rescale every shininess so
/// that highlights keep their size.
fn rescale_offer_ui(ui: &mut egui::Ui, app: &mut EditorApp) {
    let Some((from, to)) = app.rescale_offer else {
        return;
    };
    let factor = match to {
        SpecularModel::BlinnPhong => format!("×{BLINN_PHONG_PER_PHONG}"),
        SpecularModel::Phong => format!("÷{BLINN_PHONG_PER_PHONG}"),
    };
    ui.label(format!(
        "At the same s, {}'s highlight is {} than {}'s.",
        specular_name(to),
        if to == SpecularModel::BlinnPhong {
            "wider"
        } else {
            "narrower"
        },
        specular_name(from)
    ));
    ui.horizontal(|ui| {
        if ui
            .button(format!("Rescale shininess {factor}"))
            .on_hover_text(
                "N·H's angle is about half R·V's: s about 4× as large keeps the highlight's size",
            )
            .clicked()
        {
            for object in &mut app.scene.objects {
                object.material.shininess = rescaled_shininess(object.material.shininess, from, to);
            }
            app.rescale_offer = None;
        }
        if ui.button("Keep shininess").clicked() {
            app.rescale_offer = None;
        }
    });
}

/// The split viewport: off, against another shading mode, or against the
/// other specular model.
fn compare_ui(ui: &mut egui::Ui, app: &mut EditorApp) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Compare").on_hover_text(
            "Split the viewport: the scene on the left, a variant on the right, one camera",
        );
        ui.selectable_value(&mut app.compare, Compare::Off, "Off");
        for mode in ShadingMode::ALL {
            ui.selectable_value(
                &mut app.compare,
                Compare::Shading(mode),
                format!("with {}", shading_name(mode)),
            )
            .on_hover_text(format!("The right half in {} shading", shading_name(mode)));
        }
        ui.selectable_value(
            &mut app.compare,
            Compare::SpecularModels,
            "Phong vs Blinn-Phong",
        )
        .on_hover_text("The right half with the other specular model");
    });
}

/// The overlay that answers "why is it black, why is it white", and its legend.
fn diagnostics_ui(ui: &mut egui::Ui, app: &mut EditorApp) {
    ui.checkbox(&mut app.show_heatmap, "Error heatmap").on_hover_text(
        "|this shading mode's image - the exact image| in false color, the exact image lit with the \
         true surface of each procedural shape (models have none and stay clear)",
    );
    if app.show_heatmap {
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
    ui.checkbox(&mut app.show_diagnostics, "Diagnostics overlay").on_hover_text(
        "Marks, at each pixel's surface point with the interpolated normal, why it is dark or clamped",
    );
    if app.show_diagnostics {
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

fn plots_panel(ui: &mut egui::Ui, app: &mut EditorApp) {
    let count = app.scene.lights.len();
    if count > 0 {
        app.plot_light = app.plot_light.min(count - 1);
        egui::ComboBox::from_label("Light to plot")
            .selected_text(format!("Light {}", app.plot_light + 1))
            .show_ui(ui, |ui| {
                for i in 0..count {
                    ui.selectable_value(&mut app.plot_light, i, format!("Light {}", i + 1));
                }
            });
    }
    let shininess = app
        .scene
        .objects
        .get(app.selected_object)
        .map_or(0.0, |o| o.material.shininess);
    // The probed point's distance to the plotted light, when probing.
    let probed_distance = app
        .probe
        .as_ref()
        .and_then(|state| state.result.as_ref())
        .and_then(|probe| probe.points.first())
        .and_then(|point| point.lights.iter().find(|l| l.index == app.plot_light))
        .map(|light| light.d);
    plots_ui(
        ui,
        &app.scene,
        (count > 0).then_some(app.plot_light),
        shininess,
        probed_distance,
    );
}

pub fn side_panel(app: &mut EditorApp, ui: &mut egui::Ui) {
    egui::Panel::left("controls")
        .resizable(true)
        .default_size(380.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.horizontal(|ui| {
                    if ui
                        .add_enabled(app.can_undo(), egui::Button::new("Undo"))
                        .on_hover_text("Ctrl+Z")
                        .clicked()
                    {
                        app.request_undo();
                    }
                    if ui
                        .add_enabled(app.can_redo(), egui::Button::new("Redo"))
                        .on_hover_text("Ctrl+Shift+Z")
                        .clicked()
                    {
                        app.request_redo();
                    }
                });
                egui::CollapsingHeader::new("Presets").show(ui, |ui| app.presets_ui(ui));
                egui::CollapsingHeader::new("Shading")
                    .default_open(true)
                    .show(ui, |ui| {
                        ui.horizontal(|ui| {
                            for mode in ShadingMode::ALL {
                                ui.selectable_value(
                                    &mut app.scene.shading,
                                    mode,
                                    shading_name(mode),
                                )
                                .on_hover_text(format!(
                                    "{} (Space cycles the modes)",
                                    shading_tooltip(mode)
                                ));
                            }
                        });
                        let model_before = app.scene.specular_model;
                        ui.horizontal(|ui| {
                            ui.label("Specular")
                                .on_hover_text("The lighting model's specular term");
                            ui.selectable_value(
                                &mut app.scene.specular_model,
                                SpecularModel::BlinnPhong,
                                "Blinn-Phong",
                            )
                            .on_hover_text("spec = max(0, N·H)^s, H = normalize(L + V)");
                            ui.selectable_value(
                                &mut app.scene.specular_model,
                                SpecularModel::Phong,
                                "Phong",
                            )
                            .on_hover_text("spec = max(0, R·V)^s, R = 2(N·L)N - L");
                        });
                        if app.scene.specular_model != model_before {
                            app.rescale_offer = Some((model_before, app.scene.specular_model));
                        }
                        rescale_offer_ui(ui, app);
                    });
                egui::CollapsingHeader::new("Material")
                    .default_open(true)
                    .show(ui, |ui| {
                        let names: Vec<String> =
                            app.scene.objects.iter().map(|o| o.name.clone()).collect();
                        app.selected_object =
                            app.selected_object.min(names.len().saturating_sub(1));
                        egui::ComboBox::from_label("Object to edit")
                            .selected_text(
                                names.get(app.selected_object).cloned().unwrap_or_default(),
                            )
                            .show_ui(ui, |ui| {
                                for (i, name) in names.iter().enumerate() {
                                    ui.selectable_value(&mut app.selected_object, i, name);
                                }
                            });
                        if let Some(object) = app.scene.objects.get_mut(app.selected_object) {
                            material_ui(ui, &mut object.material);
                        }
                    });
                egui::CollapsingHeader::new("Lights")
                    .default_open(true)
                    .show(ui, |ui| {
                        lights_ui(ui, &mut app.scene);
                    });
                egui::CollapsingHeader::new("Scene")
                    .default_open(true)
                    .show(ui, |ui| scene_ui(ui, app));
                egui::CollapsingHeader::new("View")
                    .default_open(true)
                    .show(ui, |ui| {
                        view_ui(ui, &mut app.scene);
                        compare_ui(ui, app);
                        diagnostics_ui(ui, app);
                    });
                egui::CollapsingHeader::new("Plots").show(ui, |ui| plots_panel(ui, app));
                egui::CollapsingHeader::new("Camera").show(ui, |ui| camera_ui(ui, &mut app.scene));
                egui::CollapsingHeader::new("Animation")
                    .default_open(true)
                    .show(ui, |ui| animation_ui(ui, app));
            });
        });
}
