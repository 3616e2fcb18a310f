//! The viewport: the renderer's offscreen target shown as an egui image,
//! sized to the panel in physical pixels, and the orbit-camera input on it.

use std::sync::Arc;

use egui::epaint::mutex::RwLock;

use super::{EditorApp, Method};
use crate::geometry::MAX_TARGET_SIZE;
use crate::render::{RenderError, RenderTarget, Renderer, TargetFormat};
use crate::scene::{Camera, LightKind, Scene};
use glam::Vec3;
use std::f32::consts::TAU;

pub struct Viewport {
    pub target: RenderTarget,
    texture: egui::TextureId,
}

/// Degrees of orbit per point dragged, and per arrow-key press.
const ORBIT_PER_POINT: f32 = 0.4;
const ORBIT_PER_KEY: f32 = 5.0;
const MAX_PITCH: f32 = 89.0;

impl Viewport {
    /// The viewport at `size`, reusing `existing` when its size already fits.
    pub fn ensure(
        existing: Option<Self>,
        renderer: &Renderer,
        egui_renderer: &Arc<RwLock<egui_wgpu::Renderer>>,
        size: [u32; 2],
    ) -> Result<Self, RenderError> {
        if let Some(viewport) = existing {
            if [viewport.target.width, viewport.target.height] == size {
                return Ok(viewport);
            }
            let target = renderer.create_target(size[0], size[1], TargetFormat::Rgba8)?;
            egui_renderer.write().update_egui_texture_from_wgpu_texture(
                renderer.device(),
                &target.color_view,
                wgpu::FilterMode::Nearest,
                viewport.texture,
            );
            return Ok(Self {
                target,
                texture: viewport.texture,
            });
        }
        let target = renderer.create_target(size[0], size[1], TargetFormat::Rgba8)?;
        let texture = egui_renderer.write().register_native_texture(
            renderer.device(),
            &target.color_view,
            wgpu::FilterMode::Nearest,
        );
        Ok(Self { target, texture })
    }
}

/// The physical pixel size for a panel of `points` at `pixels_per_point`,
/// clamped to what a target may be; `None` when there is nothing to draw.
pub fn physical_size(points: egui::Vec2, pixels_per_point: f32) -> Option<[u32; 2]> {
    let px = |v: f32| {
        (v * pixels_per_point)
            .round()
            .clamp(0.0, MAX_TARGET_SIZE as f32) as u32
    };
    let size = [px(points.x), px(points.y)];
    (size[0] > 0 && size[1] > 0).then_some(size)
}

/// Orbit with the primary button, pan with the secondary or middle button
/// (or shift + primary), zoom with the wheel; arrows orbit, Page Up/Down
/// zoom, Home resets.
fn camera_input(camera: &mut Camera, home: &Camera, response: &egui::Response, ui: &egui::Ui) {
    let pan = ui.input(|i| i.modifiers.shift);
    let delta = response.drag_delta();
    if response.dragged_by(egui::PointerButton::Primary) && !pan {
        camera.yaw_deg -= delta.x * ORBIT_PER_POINT;
        camera.pitch_deg =
            (camera.pitch_deg + delta.y * ORBIT_PER_POINT).clamp(-MAX_PITCH, MAX_PITCH);
    } else if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
        || (response.dragged_by(egui::PointerButton::Primary) && pan)
    {
        let view = camera.view_from_world();
        let right = view.row(0).truncate();
        let up = view.row(1).truncate();
        let scale = camera.distance * world_per_point(camera, response.rect);
        camera.target += (-delta.x * right + delta.y * up) * scale;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            camera.distance = (camera.distance * (-scroll * 0.002).exp()).clamp(1e-3, 1e5);
        }
    }
    if response.hovered() && !ui.ctx().text_edit_focused() {
        ui.input(|i| {
            use egui::Key;
            let pressed = |k| i.key_pressed(k);
            if pressed(Key::ArrowLeft) {
                camera.yaw_deg += ORBIT_PER_KEY;
            }
            if pressed(Key::ArrowRight) {
                camera.yaw_deg -= ORBIT_PER_KEY;
            }
            if pressed(Key::ArrowUp) {
                camera.pitch_deg = (camera.pitch_deg + ORBIT_PER_KEY).min(MAX_PITCH);
            }
            if pressed(Key::ArrowDown) {
                camera.pitch_deg = (camera.pitch_deg - ORBIT_PER_KEY).max(-MAX_PITCH);
            }
            if pressed(Key::PageUp) {
                camera.distance = (camera.distance / 1.1).max(1e-3);
            }
            if pressed(Key::PageDown) {
                camera.distance = (camera.distance * 1.1).min(1e5);
            }
            if pressed(Key::Home) {
                *camera = home.clone();
            }
        });
    }
}

impl EditorApp {
    pub(super) fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        let points = ui.available_size();
        let (rect, response) = ui.allocate_exact_size(points, egui::Sense::click_and_drag());
        self.teaching.viewport = Some(rect);
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, "Viewport"));
        let home = self.home_camera();
        camera_input(&mut self.scene.camera, &home, &response, ui);
        self.update_radiosity(ui.ctx());
        let variant = self.compare.variant(&self.scene);
        // Two halves side by side (three panes when comparing methods: the
        // difference on the right), or the whole panel.
        let panes = match (&variant, self.compare) {
            (None, _) => 1,
            (Some(_), super::Compare::Methods) => 3,
            (Some(_), _) => 2,
        };
        let halves: Vec<egui::Rect> = (0..panes)
            .map(|k| {
                let width = rect.width() / panes as f32;
                let pane = egui::Rect::from_min_size(
                    rect.min + egui::vec2(width * k as f32, 0.0),
                    egui::vec2(width, rect.height()),
                );
                if panes > 1 {
                    pane.shrink2(egui::vec2(1.0, 0.0))
                } else {
                    pane
                }
            })
            .collect();
        let scenes: Vec<Scene> = std::iter::once(self.scene.clone()).chain(variant).collect();
        for (slot, (half, scene)) in halves.iter().zip(&scenes).enumerate() {
            let Some(size) = physical_size(half.size(), ui.ctx().pixels_per_point()) else {
                return;
            };
            self.render_if_changed(slot, scene, size);
            if slot == 0 {
                if response.clicked()
                    && let Some(pos) = response.interact_pointer_pos()
                    && half.contains(pos)
                {
                    let ppp = ui.ctx().pixels_per_point();
                    let at = (pos - half.min) * ppp;
                    let pixel = (at.x as u32, at.y as u32);
                    match self.slot_method(0) {
                        Method::Local => self.probe_pixel(pixel),
                        Method::Radiosity => self.teaching.probed = Some(pixel),
                        // The traced images have no probe yet.
                        Method::RayTracing | Method::PathTracing | Method::PhotonMapping => {}
                    }
                }
                self.update_probe(size);
            }
            if let Some(viewport) = &self.views[slot].viewport {
                egui::Image::new((viewport.texture, half.size())).paint_at(ui, *half);
            }
            let method = self.slot_method(slot);
            if matches!(
                method,
                Method::RayTracing | Method::PathTracing | Method::PhotonMapping
            ) {
                self.traced_view(ui, *half, method, size);
            }
            if slot == 0 && method == Method::Local {
                // Over the image: painted before it, they were covered.
                self.overlays(ui, *half, size);
            }
            if method == Method::Local
                && let Some(note) = unlit_note(scene)
            {
                super::overlays::paint_banner(ui, *half, note);
            }
            if method == Method::Radiosity {
                if slot == 0 {
                    self.paint_patch_highlight(ui, *half);
                }
                self.radiosity_status(ui, *half);
            }
            if scenes.len() > 1 {
                let label = match method {
                    Method::Local => format!(
                        "{:?} shading, {}",
                        scene.shading,
                        scene.specular_model.name()
                    ),
                    _ => method.name().to_owned(),
                };
                ui.painter().text(
                    half.left_top() + egui::vec2(8.0, 6.0),
                    egui::Align2::LEFT_TOP,
                    label,
                    egui::FontId::proportional(14.0),
                    egui::Color32::WHITE,
                );
            }
        }
        if let Some(&pane) = halves.get(2) {
            self.difference_pane(ui, pane);
        }
        self.light_gizmos(ui, halves[0]);
        super::probe_panel::vector_glyphs(self, ui, halves[0]);
    }
}

/// Why the local model shows `scene` dark, where it does: it has no light
/// on, the only kind of light the local model sees; an emitting surface
/// shows its own color but lights nothing else.
pub(super) fn unlit_note(scene: &Scene) -> Option<&'static str> {
    if scene.lights.iter().any(|l| l.enabled) {
        return None;
    }
    let emits = (scene.objects.iter()).any(|o| o.material.emissive.max_element() > 0.0);
    Some(if emits {
        "No point, spot or directional light is on, and the local model sees no other: \
         this scene is lit by its emitting surfaces, which light other surfaces only in \
         Ray tracing, Radiosity, Path tracing and Photon mapping (View › Method, or M)"
    } else {
        "No light is on: add or enable one in Lights"
    })
}

/// Where a world point appears in the viewport `rect` seen by `camera`, or
/// `None` behind the eye.
pub(super) fn project(camera: &Camera, rect: egui::Rect, p: glam::DVec3) -> Option<egui::Pos2> {
    let clip_from_world = camera
        .clip_from_world(rect.width() / rect.height().max(1.0))
        .as_dmat4();
    let clip = clip_from_world * p.extend(1.0);
    (clip.w > 1e-9).then(|| {
        let ndc = clip.truncate() / clip.w;
        rect.min
            + egui::vec2(
                ((ndc.x + 1.0) * 0.5) as f32 * rect.width(),
                ((1.0 - ndc.y) * 0.5) as f32 * rect.height(),
            )
    })
}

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

/// The world length one point of `rect` spans in the view plane one unit
/// from the eye.
fn world_per_point(camera: &Camera, rect: egui::Rect) -> f32 {
    let aspect = rect.width() / rect.height().max(1.0);
    (camera.vertical_fov(aspect) * 0.5).tan() * 2.0 / rect.height().max(1.0)
}

/// Where a light's gizmo stands: its position, or for a directional light
/// a point up the light from the camera's target.
fn gizmo_anchor(light: &crate::scene::Light, time: f32, target: Vec3) -> Vec3 {
    match light.kind {
        LightKind::Directional { direction } => {
            target - direction.normalize_or_zero() * SUN_DISTANCE
        }
        _ => light.position_at(time).unwrap_or(target),
    }
}

impl EditorApp {
    /// Every light drawn where it is, over its orbit's path: points and
    /// spots at their position (spots with their axis and outer cone, and a
    /// handle at the axis' tip to aim them), directional lights as an arrow
    /// along the light. Dragging a gizmo moves its light in the view plane
    /// (an orbiting light moves its orbit's center; a directional light
    /// turns to shine from where it is dropped).
    fn light_gizmos(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        let camera = self.scene.camera.clone();
        let to_screen = |p: Vec3| project(&camera, rect, p.as_dvec3());
        let painter = ui.painter_at(rect);
        let time = self.time;
        for (i, light) in self.scene.lights.iter_mut().enumerate() {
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
                    .filter_map(|k| {
                        to_screen(orbit.at_angle(k as f32 / ORBIT_SAMPLES as f32 * TAU))
                    })
                    .collect();
                painter.add(egui::Shape::line(
                    path,
                    egui::Stroke::new(1.0, fill.gamma_multiply(0.55)),
                ));
            }
            let anchor = gizmo_anchor(light, time, camera.target);
            let Some(center) = to_screen(anchor).filter(|c| rect.contains(*c)) else {
                continue;
            };
            let name = format!("Light {}", i + 1);
            let response = ui
                .interact(
                    egui::Rect::from_center_size(
                        center,
                        egui::Vec2::splat(GIZMO_RADIUS * 2.0 + 4.0),
                    ),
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
                egui::WidgetInfo::labeled(
                    egui::Role::Button,
                    light.enabled,
                    format!("{name} gizmo"),
                )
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
                    // Rays around the disc: a sun, not a bulb.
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
                LightKind::Spot {
                    position,
                    direction,
                    outer_deg,
                    ..
                } => {
                    let axis = direction.normalize_or_zero();
                    let tip_world = anchor + axis * SPOT_GLYPH_LENGTH;
                    // The outer cone: its rim at the axis' tip, and two sides.
                    let (u, v) = axis.any_orthonormal_pair();
                    let radius = SPOT_GLYPH_LENGTH * outer_deg.clamp(0.0, 89.0).to_radians().tan();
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
                    if let Some(tip) = to_screen(tip_world) {
                        painter.arrow(center, tip - center, egui::Stroke::new(1.5, outline));
                        let aim = ui
                            .interact(
                                egui::Rect::from_center_size(
                                    tip,
                                    egui::Vec2::splat(TIP_RADIUS * 2.0 + 4.0),
                                ),
                                ui.scope_id().with(("spot aim", i)),
                                egui::Sense::drag(),
                            )
                            .on_hover_text(format!("{name}: drag the tip to aim the spot"));
                        aim.widget_info(|| {
                            egui::WidgetInfo::labeled(
                                egui::Role::Button,
                                true,
                                format!("{name} aim"),
                            )
                        });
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
                            let moved = view_plane_move(&camera, rect, tip_world, aim.drag_delta());
                            let aimed = (tip_world + moved - *position).normalize_or_zero();
                            if aimed != Vec3::ZERO {
                                *direction = aimed;
                            }
                        }
                    }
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
                let moved = view_plane_move(&camera, rect, anchor, response.drag_delta());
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
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_physical_and_guarded() {
        assert_eq!(
            physical_size(egui::vec2(400.0, 300.0), 2.0),
            Some([800, 600])
        );
        assert_eq!(physical_size(egui::vec2(0.0, 300.0), 1.0), None);
        assert_eq!(
            physical_size(egui::vec2(1e6, 10.0), 1.0),
            Some([MAX_TARGET_SIZE, 10])
        );
    }
}
