//! The Plots section: which light is plotted, and the plots of its terms.

use glam::Vec3;

use crate::app::probe_panel::ProbeState;
use crate::app::shared::Shared;
use crate::app::teaching::plots_ui;

pub fn plots_panel(
    ui: &mut egui::Ui,
    shared: &Shared,
    plot_light: &mut usize,
    probe: Option<&ProbeState>,
) {
    let count = shared.scene.lights.len();
    if count > 0 {
        *plot_light = (*plot_light).min(count - 1);
        egui::ComboBox::from_label("Light to plot")
            .selected_text(format!("Light {}", *plot_light + 1))
            .show_ui(ui, |ui| {
                for i in 0..count {
                    ui.selectable_value(plot_light, i, format!("Light {}", i + 1));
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
        .and_then(|point| point.lights.iter().find(|l| l.index == *plot_light))
        .map(|light| light.d);
    plots_ui(
        ui,
        &shared.scene,
        (count > 0).then_some(*plot_light),
        shininess,
        scene_reach(shared, *plot_light),
        probed_distance,
    );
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
