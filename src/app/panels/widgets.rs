//! The widgets every section draws with: rows whose fields line up, number
//! fields of fixed width in the panel's number format, and colors as the
//! viewport shows them.

use glam::Vec3;

use super::color::{ColorSpace, color_edit};
use crate::app::number::no_negative_zero;
use crate::scene::{Color, OutputEncoding};

/// Largest value the number fields offer (the validation limit).
pub const MAX_VALUE: f32 = 1e6;

/// Width of a row's label, so that the fields of every row line up.
const LABEL_WIDTH: f32 = 84.0;
/// Width of every number field: `panel_number` writes at most seven
/// characters, so that typing a large value widens nothing.
pub const FIELD_WIDTH: f32 = 62.0;

/// The panel's number format: egui's, without `-0`, with at most five
/// significant digits (exponent notation from 10⁵), so that a field's width
/// does not depend on its value.
pub fn panel_number(x: f64, decimals: std::ops::RangeInclusive<usize>) -> String {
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

/// The panel's number format ([`panel_number`]).
pub fn number_formatter() -> egui::style::NumberFormatter {
    egui::style::NumberFormatter::new(panel_number)
}

/// A row: a label of fixed width (its tooltip says what it drives), then
/// the controls `add` puts there.
pub fn row<R>(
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
pub fn field(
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
pub fn color_row(
    ui: &mut egui::Ui,
    label: &str,
    color: &mut Color,
    space: ColorSpace,
    tooltip: &str,
) {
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

pub fn vec3_row(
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

pub fn number(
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
pub const WORLD: (std::ops::RangeInclusive<f32>, f64) = (-MAX_VALUE..=MAX_VALUE, 0.05);

/// How the scene's colors reach the screen under `encoding`.
pub fn color_space(encoding: OutputEncoding) -> ColorSpace {
    match encoding {
        OutputEncoding::Classic => ColorSpace::Display,
        OutputEncoding::Srgb => ColorSpace::Linear,
    }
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
}
