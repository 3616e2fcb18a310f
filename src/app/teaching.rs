//! The teaching views: plots of the terms' shapes (attenuation against
//! distance, the spot profile, the specular lobes) and the offer to keep a
//! highlight's size when the specular model changes.

use egui_plot::{Legend, Line, Plot, VLine};

use crate::render::lights::cutoff_distance;
use crate::scene::{Light, LightKind, Scene, SpecularModel};
use crate::shading::{attenuation, cone_cosine, specular_power, spot_factor};

/// Blinn-Phong's N·H angle is about half Phong's R·V angle, so `s` about
/// four times as large gives a highlight of about the same size.
pub const BLINN_PHONG_PER_PHONG: f32 = 4.0;

/// Samples of a curve `f` over `[0, end]`.
fn curve(end: f64, f: impl Fn(f64) -> f64) -> Vec<[f64; 2]> {
    (0..=200)
        .map(|i| end * f64::from(i) / 200.0)
        .map(|x| [x, f(x)])
        .collect()
}

/// The half-width at half height of the lobe `cos(θ)^s`: `acos(0.5^(1/s))`.
pub fn half_width_deg(s: f64) -> Option<f64> {
    (s > 0.0).then(|| 0.5f64.powf(1.0 / s).acos().to_degrees())
}

fn attenuation_plot(ui: &mut egui::Ui, light: &Light, probed_distance: Option<f64>) {
    let (kc, kl, kq) = (
        f64::from(light.kc),
        f64::from(light.kl),
        f64::from(light.kq),
    );
    let peak = f64::from(light.color.max_element());
    let cutoff = cutoff_distance(kc, kl, kq, peak);
    let end = cutoff.map_or(20.0, |d| (d * 1.2).max(1.0)).min(1e4);
    ui.label(match cutoff {
        Some(d) => format!(
            "att = 1/(kc + kl·d + kq·d²); below 1/512 of full past d = {d:.2} (not drawn there)"
        ),
        None => "att = 1/(kc + kl·d + kq·d²) never falls below 1/512 of full".to_owned(),
    });
    Plot::new("attenuation")
        .height(140.0)
        .x_axis_label("distance d")
        .y_axis_label("att")
        .legend(Legend::default())
        .show(ui, |plot| {
            plot.line(Line::new(
                "att(d)",
                curve(end, |d| attenuation(kc, kl, kq, d)),
            ));
            if let Some(d) = cutoff {
                plot.vline(VLine::new("cut-off", d));
            }
            if let Some(d) = probed_distance {
                plot.vline(VLine::new("probed d", d));
            }
        });
}

fn spot_plot(ui: &mut egui::Ui, inner_deg: f32, outer_deg: f32, falloff: f32) {
    let (inner, outer) = (cone_cosine(inner_deg), cone_cosine(outer_deg));
    ui.label("spot = clamp((cosα - cos θout) / (cos θin - cos θout), 0, 1)^f");
    Plot::new("spot profile")
        .height(120.0)
        .x_axis_label("angle α from the axis, degrees")
        .y_axis_label("spot")
        .show(ui, |plot| {
            plot.line(Line::new(
                "spot(α)",
                curve(90.0, |a| {
                    spot_factor(a.to_radians().cos(), inner, outer, f64::from(falloff))
                }),
            ));
        });
}

fn lobe_plot(ui: &mut egui::Ui, shininess: f32) {
    let s = f64::from(shininess);
    let width =
        half_width_deg(s).map_or_else(|| "the whole hemisphere".to_owned(), |w| format!("{w:.2}°"));
    ui.label(format!(
        "At s = {shininess}: half-width acos(0.5^(1/s)) = {width} of R·V's angle for Phong, \
         of N·H's for Blinn-Phong (about twice that from the mirror direction)"
    ));
    Plot::new("specular lobe")
        .height(140.0)
        .x_axis_label("angle φ between V and the mirror direction R, degrees")
        .y_axis_label("spec")
        .legend(Legend::default())
        .show(ui, |plot| {
            let lobe = |angle_deg: f64| specular_power(angle_deg.to_radians().cos(), s);
            plot.line(Line::new("Phong: cos(φ)^s", curve(90.0, lobe)));
            // In the plane of incidence the angle between N and H is φ / 2.
            plot.line(Line::new(
                "Blinn-Phong: cos(φ/2)^s",
                curve(90.0, |a| lobe(a / 2.0)),
            ));
        });
}

/// The three plots, for `light` (when it has an attenuation or a cone)
/// and the shininess of the selected object.
pub fn plots_ui(
    ui: &mut egui::Ui,
    scene: &Scene,
    light: Option<usize>,
    shininess: f32,
    probed_distance: Option<f64>,
) {
    lobe_plot(ui, shininess);
    let Some(light) = light.and_then(|i| scene.lights.get(i)) else {
        ui.label("Add a point or spot light to plot its attenuation.");
        return;
    };
    match light.kind {
        LightKind::Directional { .. } => {
            ui.label("A directional light does not attenuate and has no cone.");
        }
        LightKind::Point { .. } => attenuation_plot(ui, light, probed_distance),
        LightKind::Spot {
            inner_deg,
            outer_deg,
            falloff,
            ..
        } => {
            attenuation_plot(ui, light, probed_distance);
            spot_plot(ui, inner_deg, outer_deg, falloff);
        }
    }
}

/// The shininess that keeps a highlight's size when going `from` one
/// specular model `to` the other.
pub fn rescaled_shininess(shininess: f32, from: SpecularModel, to: SpecularModel) -> f32 {
    match (from, to) {
        (SpecularModel::Phong, SpecularModel::BlinnPhong) => shininess * BLINN_PHONG_PER_PHONG,
        (SpecularModel::BlinnPhong, SpecularModel::Phong) => shininess / BLINN_PHONG_PER_PHONG,
        _ => shininess,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_widths_shrink_with_shininess() {
        assert!((half_width_deg(1.0).expect("s > 0") - 60.0).abs() < 1e-9);
        assert!(half_width_deg(100.0).expect("s > 0") < half_width_deg(10.0).expect("s > 0"));
        assert_eq!(half_width_deg(0.0), None);
    }

    #[test]
    fn four_times_the_shininess_keeps_the_highlight_about_the_same() {
        // Blinn-Phong at 4s against Phong at s: half-widths in φ within 10%.
        for s in [8.0f32, 64.0, 512.0] {
            let phong = half_width_deg(f64::from(s)).expect("s > 0");
            let blinn = rescaled_shininess(s, SpecularModel::Phong, SpecularModel::BlinnPhong);
            let blinn_phi = 2.0 * half_width_deg(f64::from(blinn)).expect("s > 0");
            assert!(
                (blinn_phi / phong - 1.0).abs() < 0.1,
                "s = {s}: {phong} vs {blinn_phi}"
            );
        }
        assert_eq!(
            rescaled_shininess(40.0, SpecularModel::BlinnPhong, SpecularModel::Phong),
            10.0
        );
    }
}
