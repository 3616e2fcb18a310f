//! The Camera section: the orbit camera's numbers, and the way home.

use super::widgets::number;
use crate::scene::{Camera, Scene};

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
