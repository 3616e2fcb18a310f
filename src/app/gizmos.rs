//! The lights' gizmos over the viewport: each light drawn where it is,
//! and dragged to move or aim it.

use std::f32::consts::TAU;

use glam::Vec3;

use super::viewport::{project, world_per_point};
use crate::scene::{Camera, Light, LightKind, Scene};

/// Length of a spot gizmo's axis and cone, in world units.
const SPOT_GLYPH_LENGTH: f32 = 0.75;

/// A directional light's gizmo stands this far from the camera's target,
/// up its light, with an arrow this long along the light.
const SUN_DISTANCE: f32 = 2.5;
const SUN_ARROW_LENGTH: f32 = 0.9;

/// Radius of a light's gizmo, and of a spot's aiming handle, in points.
const GIZMO_RADIUS: f32 = 7.0;
const TIP_RADIUS: f32 = 4.5;

/// Points sampled along an orbit's path.
const ORBIT_SAMPLES: usize = 72;

/// The world-space move of a point at `at` that follows a drag of `delta`
/// points in the view plane.
fn view_plane_move(camera: &Camera, rect: egui::Rect, at: Vec3, delta: egui::Vec2) -> Vec3 {
    let view = camera.view_from_world();
    let (right, up) = (view.row(0).truncate(), view.row(1).truncate());
    let eye = camera.eye();
    let depth = (at - eye).dot(camera.target - eye).abs() / camera.distance.max(1e-6);
    let scale = depth * world_per_point(camera, rect);
    (delta.x * right - delta.y * up) * scale
}

/// Where a light's gizmo stands: its position, or for a directional light
/// a point up the light from the camera's target.
fn gizmo_anchor(light: &Light, time: f32, target: Vec3) -> Vec3 {
    match light.kind {
        LightKind::Directional { direction } => {
            target - direction.normalize_or_zero() * SUN_DISTANCE
        }
        _ => light.position_at(time).unwrap_or(target),
    }
}

/// Every light of `scene` drawn where it is at `time`, over its orbit's
/// path: points and spots at their position (spots with their axis and
/// outer cone, and a handle at the axis' tip to aim them), directional
/// lights as an arrow along the light. Dragging a gizmo moves its light in
/// the view plane (an orbiting light moves its orbit's center; a
/// directional light turns to shine from where it is dropped).
pub fn light_gizmos(ui: &mut egui::Ui, rect: egui::Rect, scene: &mut Scene, time: f32) {
    let camera = scene.camera.clone();
    for (i, light) in scene.lights.iter_mut().enumerate() {
        light_gizmo(ui, rect, &camera, time, i, light);
    }
}

/// Light `i`'s gizmo: its orbit, its glyph, its name, and its drag.
fn light_gizmo(
    ui: &mut egui::Ui,
    rect: egui::Rect,
    camera: &Camera,
    time: f32,
    i: usize,
    light: &mut Light,
) {
    let to_screen = |p: Vec3| project(camera, rect, p.as_dvec3());
    let painter = ui.painter_at(rect);
    let c = (light.color.clamp(Vec3::ZERO, Vec3::ONE) * 255.0).as_uvec3();
    let fill = if light.enabled {
        egui::Color32::from_rgb(c.x as u8, c.y as u8, c.z as u8)
    } else {
        egui::Color32::DARK_GRAY
    };
    if let (Some(orbit), false) = (
        &light.orbit,
        matches!(light.kind, LightKind::Directional { .. }),
    ) {
        let path: Vec<egui::Pos2> = (0..=ORBIT_SAMPLES)
            .filter_map(|k| to_screen(orbit.at_angle(k as f32 / ORBIT_SAMPLES as f32 * TAU)))
            .collect();
        painter.add(egui::Shape::line(
            path,
            egui::Stroke::new(1.0, fill.gamma_multiply(0.55)),
        ));
    }
    let anchor = gizmo_anchor(light, time, camera.target);
    let Some(center) = to_screen(anchor).filter(|c| rect.contains(*c)) else {
        return;
    };
    let name = format!("Light {}", i + 1);
    let response = ui
        .interact(
            egui::Rect::from_center_size(center, egui::Vec2::splat(GIZMO_RADIUS * 2.0 + 4.0)),
            ui.scope_id().with(("light gizmo", i)),
            egui::Sense::drag(),
        )
        .on_hover_text(match light.kind {
            LightKind::Directional { .. } => {
                format!("{name}: drag to turn it; it shines from where you drop it")
            }
            _ => format!("{name}: drag to move it in the view plane"),
        });
    response.widget_info(|| {
        egui::WidgetInfo::labeled(egui::Role::Button, light.enabled, format!("{name} gizmo"))
    });
    let outline = if response.hovered() || response.dragged() {
        egui::Color32::YELLOW
    } else {
        egui::Color32::WHITE
    };
    match &mut light.kind {
        LightKind::Directional { direction } => {
            let along = direction.normalize_or_zero();
            if let Some(head) = to_screen(anchor + along * SUN_ARROW_LENGTH) {
                painter.arrow(center, head - center, egui::Stroke::new(2.0, outline));
            }
            sun_rays(&painter, center, outline);
        }
        LightKind::Spot {
            position,
            direction,
            outer_deg,
            ..
        } => {
            let spot = Spot {
                anchor,
                center,
                position: *position,
                outer_deg: *outer_deg,
                outline,
            };
            spot_glyph(ui, rect, camera, (i, &name), spot, direction);
        }
        LightKind::Point { .. } => {}
    }
    painter.circle(center, GIZMO_RADIUS, fill, egui::Stroke::new(1.5, outline));
    painter.text(
        center + egui::vec2(GIZMO_RADIUS + 2.0, -GIZMO_RADIUS),
        egui::Align2::LEFT_BOTTOM,
        format!("L{}", i + 1),
        egui::FontId::proportional(12.0),
        outline,
    );
    if response.dragged() {
        let moved = view_plane_move(camera, rect, anchor, response.drag_delta());
        drag_light(light, camera, anchor, moved);
    }
}

/// Rays around a directional light's disc: a sun, not a bulb.
fn sun_rays(painter: &egui::Painter, center: egui::Pos2, outline: egui::Color32) {
    for k in 0..8 {
        let a = k as f32 / 8.0 * TAU;
        let dir = egui::vec2(a.cos(), a.sin());
        painter.line_segment(
            [
                center + dir * (GIZMO_RADIUS + 2.0),
                center + dir * (GIZMO_RADIUS + 5.0),
            ],
            egui::Stroke::new(1.5, outline),
        );
    }
}

/// A spot light's gizmo as drawn: where it stands (world and screen),
/// its position and outer cone, and the outline's color.
struct Spot {
    anchor: Vec3,
    center: egui::Pos2,
    position: Vec3,
    outer_deg: f32,
    outline: egui::Color32,
}

/// A spot's axis and outer cone, and the handle at the axis' tip that aims
/// it: dragging the handle turns `direction` towards it.
fn spot_glyph(
    ui: &mut egui::Ui,
    rect: egui::Rect,
    camera: &Camera,
    (i, name): (usize, &str),
    spot: Spot,
    direction: &mut Vec3,
) {
    let to_screen = |p: Vec3| project(camera, rect, p.as_dvec3());
    let painter = ui.painter_at(rect);
    let Spot {
        anchor,
        center,
        outline,
        ..
    } = spot;
    let axis = direction.normalize_or_zero();
    let tip_world = anchor + axis * SPOT_GLYPH_LENGTH;
    // The outer cone: its rim at the axis' tip, and two sides.
    let (u, v) = axis.any_orthonormal_pair();
    let radius = SPOT_GLYPH_LENGTH * spot.outer_deg.clamp(0.0, 89.0).to_radians().tan();
    let rim: Vec<egui::Pos2> = (0..=24)
        .filter_map(|k| {
            let a = k as f32 / 24.0 * TAU;
            to_screen(tip_world + (u * a.cos() + v * a.sin()) * radius)
        })
        .collect();
    let cone = egui::Stroke::new(1.0, outline.gamma_multiply(0.6));
    for side in [0, 12] {
        if let Some(&p) = rim.get(side) {
            painter.line_segment([center, p], cone);
        }
    }
    painter.add(egui::Shape::line(rim, cone));
    let Some(tip) = to_screen(tip_world) else {
        return;
    };
    painter.arrow(center, tip - center, egui::Stroke::new(1.5, outline));
    let aim = ui
        .interact(
            egui::Rect::from_center_size(tip, egui::Vec2::splat(TIP_RADIUS * 2.0 + 4.0)),
            ui.scope_id().with(("spot aim", i)),
            egui::Sense::drag(),
        )
        .on_hover_text(format!("{name}: drag the tip to aim the spot"));
    aim.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, format!("{name} aim")));
    let active = aim.hovered() || aim.dragged();
    painter.circle(
        tip,
        TIP_RADIUS,
        if active {
            egui::Color32::YELLOW
        } else {
            egui::Color32::TRANSPARENT
        },
        egui::Stroke::new(1.5, outline),
    );
    if aim.dragged() {
        let moved = view_plane_move(camera, rect, tip_world, aim.drag_delta());
        let aimed = (tip_world + moved - spot.position).normalize_or_zero();
        if aimed != Vec3::ZERO {
            *direction = aimed;
        }
    }
}

/// A light's gizmo at `anchor` dragged by `moved` (world units): a
/// directional light turns to shine from there, an orbiting light moves
/// its orbit's center, any other light its position.
fn drag_light(light: &mut Light, camera: &Camera, anchor: Vec3, moved: Vec3) {
    match (&mut light.orbit, &mut light.kind) {
        (_, LightKind::Directional { direction }) => {
            let turned = (camera.target - (anchor + moved)).normalize_or_zero();
            if turned != Vec3::ZERO {
                *direction = turned;
            }
        }
        (Some(orbit), _) => orbit.center += moved,
        (None, LightKind::Point { position } | LightKind::Spot { position, .. }) => {
            *position += moved
        }
    }
}
