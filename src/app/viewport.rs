//! The viewport: the renderer's offscreen target shown as an egui image,
//! sized to the panel in physical pixels, and the orbit-camera input on it.

use std::sync::Arc;

use egui::epaint::mutex::RwLock;

use crate::geometry::MAX_TARGET_SIZE;
use crate::render::{RenderError, RenderTarget, Renderer, TargetFormat};
use crate::scene::{Camera, Scene};

pub struct Viewport {
    pub target: RenderTarget,
    pub texture: egui::TextureId,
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
pub fn camera_input(camera: &mut Camera, home: &Camera, response: &egui::Response, ui: &egui::Ui) {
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

/// Why the local model shows `scene` dark, where it does: it has no light
/// on, the only kind of light the local model sees; an emitting surface
/// shows its own color but lights nothing else.
pub fn unlit_note(scene: &Scene) -> Option<&'static str> {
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

/// The world length one point of `rect` spans in the view plane one unit
/// from the eye.
pub fn world_per_point(camera: &Camera, rect: egui::Rect) -> f32 {
    let aspect = rect.width() / rect.height().max(1.0);
    (camera.vertical_fov(aspect) * 0.5).tan() * 2.0 / rect.height().max(1.0)
}

/// Where a world point appears in the viewport `rect` seen by `camera`, or
/// `None` behind the eye.
pub fn project(camera: &Camera, rect: egui::Rect, p: glam::DVec3) -> Option<egui::Pos2> {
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
