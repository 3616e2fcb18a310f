//! The Lights section: add, duplicate and remove lights, and each light's
//! kind, colors, placement, attenuation and orbit.

use glam::Vec3;

use super::color::ColorSpace;
use super::names::light_kind_name;
use super::widgets::{MAX_VALUE, WORLD, color_row, color_space, field, number, row, vec3_row};
use crate::app::shared::Shared;
use crate::scene::{Camera, Light, LightKind, MAX_LIGHTS, Orbit};

pub fn lights_ui(ui: &mut egui::Ui, shared: &mut Shared, plot_light: &mut usize) {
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
            *plot_light = scene.lights.len() - 1;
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
            .default_open(i == *plot_light)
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
            *plot_light = i;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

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
