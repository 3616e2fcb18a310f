//! The teaching views: plots of the terms' shapes (attenuation against
//! distance, the spot profile, the specular lobes) and the offer to keep a
//! highlight's size when the specular model changes.

use egui_plot::{GridInput, GridMark, Legend, Line, Plot, VLine};

use super::number::fixed;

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

/// A small plot that stays put: the wheel over it scrolls the side panel,
/// and a drag does not pan it away from the range chosen for it.
fn plot(id: &str, height: f32, x_label: &str, y_label: &str) -> Plot<'static> {
    Plot::new(id)
        .height(height)
        .x_axis_label(x_label.to_owned())
        .y_axis_label(y_label.to_owned())
        .allow_scroll(false)
        .allow_zoom(false)
        .allow_drag(false)
        .allow_boxed_zoom(false)
        .allow_double_click_reset(false)
        .include_y(0.0)
        .include_y(1.0)
}

/// Ticks of one round step in degrees, four or fewer over the axis:
/// egui_plot labels only ticks 60 points apart, and its own spacer left a
/// side panel's angle axis with its 0 alone.
fn degree_marks(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let step = [1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0]
        .into_iter()
        .find(|step| (hi - lo) / step <= 4.0)
        .unwrap_or(45.0);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| GridMark {
            value: k as f64 * step,
            step_size: step,
        })
        .collect()
}

/// An angle axis from 0 to `end` degrees, with degree tick labels.
fn angle_plot(plot: Plot<'static>, end: f64) -> Plot<'static> {
    plot.include_x(0.0)
        .include_x(end)
        .x_grid_spacer(degree_marks)
        .x_axis_formatter(|mark, _| format!("{}°", mark.value))
        .auto_bounds(egui::Vec2b::new(false, false))
        .default_x_bounds(0.0, end)
        .default_y_bounds(0.0, 1.05)
}

/// The cut-off past `reach` by more than this factor is told, not drawn.
const FAR_BEYOND: f64 = 3.0;

/// `reach`: the distance from the light to the farthest point of the scene.
fn attenuation_plot(ui: &mut egui::Ui, light: &Light, reach: f64, probed_distance: Option<f64>) {
    let (kc, kl, kq) = (
        f64::from(light.kc),
        f64::from(light.kl),
        f64::from(light.kq),
    );
    let peak = f64::from(light.color.max_element());
    let cutoff = cutoff_distance(kc, kl, kq, peak);
    let reach = reach.max(1.0);
    let far = cutoff.is_some_and(|d| d > reach * FAR_BEYOND);
    let end = match cutoff {
        Some(d) if !far => (d * 1.1).max(reach),
        _ => reach,
    };
    ui.label(match cutoff {
        Some(d) if far => format!(
            "att = 1/(kc + kl·d + kq·d²); below 1/512 of full past d = {}, far beyond the scene \
             (its farthest point is {} away): the plot stops there",
            fixed(d, 2),
            fixed(reach, 2)
        ),
        Some(d) => format!(
            "att = 1/(kc + kl·d + kq·d²); below 1/512 of full past d = {} (not drawn there)",
            fixed(d, 2)
        ),
        None => "att = 1/(kc + kl·d + kq·d²) never falls below 1/512 of full".to_owned(),
    });
    plot("attenuation", 140.0, "distance d, world units", "att")
        .legend(Legend::default())
        .default_x_bounds(0.0, end)
        .default_y_bounds(0.0, 1.05)
        .auto_bounds(egui::Vec2b::new(false, false))
        .show(ui, |plot| {
            plot.line(Line::new(
                "att(d)",
                curve(end, |d| attenuation(kc, kl, kq, d)),
            ));
            plot.vline(VLine::new("farthest point of the scene", reach));
            if let Some(d) = cutoff.filter(|_| !far) {
                plot.vline(VLine::new("cut-off", d));
            }
            if let Some(d) = probed_distance {
                plot.vline(VLine::new("probed d", d));
            }
        });
}

fn spot_plot(ui: &mut egui::Ui, inner_deg: f32, outer_deg: f32, falloff: f32) {
    let (inner, outer) = (cone_cosine(inner_deg), cone_cosine(outer_deg));
    ui.label(format!(
        "spot = clamp((cosα - cos θout) / (cos θin - cos θout), 0, 1)^f: full inside \
         θin = {inner_deg}°, none outside θout = {outer_deg}° (the two lines)"
    ));
    let end = (f64::from(inner_deg.max(outer_deg)) * 1.5).clamp(10.0, 90.0);
    angle_plot(
        plot("spot profile", 120.0, "angle α from the axis", "spot"),
        end,
    )
    .legend(Legend::default())
    .show(ui, |plot| {
        plot.line(Line::new(
            "spot(α)",
            curve(end, |a| {
                spot_factor(a.to_radians().cos(), inner, outer, f64::from(falloff))
            }),
        ));
        plot.vline(VLine::new(
            format!("θin = {inner_deg}°"),
            f64::from(inner_deg),
        ));
        plot.vline(VLine::new(
            format!("θout = {outer_deg}°"),
            f64::from(outer_deg),
        ));
    });
}

fn lobe_plot(ui: &mut egui::Ui, shininess: f32) {
    let s = f64::from(shininess);
    let width = half_width_deg(s);
    let shown = width.map_or_else(|| "the whole hemisphere".to_owned(), |w| format!("{w:.2}°"));
    ui.label(format!(
        "At s = {shininess}: half-width acos(0.5^(1/s)) = {shown} of R·V's angle for Phong, \
         of N·H's for Blinn-Phong (about twice that from the mirror direction)"
    ));
    // Wide enough for Blinn-Phong's lobe, twice Phong's, to fall to near 0.
    let end = width.map_or(90.0, |w| (w * 5.0).clamp(5.0, 90.0));
    angle_plot(
        plot(
            "specular lobe",
            140.0,
            "angle φ between V and the mirror direction R",
            "spec",
        ),
        end,
    )
    .legend(Legend::default())
    .show(ui, |plot| {
        let lobe = |angle_deg: f64| specular_power(angle_deg.to_radians().cos(), s);
        plot.line(Line::new("Phong: cos(φ)^s", curve(end, lobe)));
        // In the plane of incidence the angle between N and H is φ / 2.
        plot.line(Line::new(
            "Blinn-Phong: cos(φ/2)^s",
            curve(end, |a| lobe(a / 2.0)),
        ));
        if let Some(w) = width {
            plot.vline(VLine::new(format!("Phong half-width {w:.1}°"), w));
            plot.vline(VLine::new(
                format!("Blinn-Phong half-width {:.1}°", 2.0 * w),
                2.0 * w,
            ));
        }
    });
}

/// The three plots, for `light` (when it has an attenuation or a cone)
/// and the shininess of the selected object; `reach` is the distance from
/// the light to the farthest point of the scene.
pub fn plots_ui(
    ui: &mut egui::Ui,
    scene: &Scene,
    light: Option<usize>,
    shininess: f32,
    reach: f64,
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
        LightKind::Point { .. } => attenuation_plot(ui, light, reach, probed_distance),
        LightKind::Spot {
            inner_deg,
            outer_deg,
            falloff,
            ..
        } => {
            attenuation_plot(ui, light, reach, probed_distance);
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
