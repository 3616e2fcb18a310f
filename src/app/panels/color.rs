//! A color swatch and picker that show a color as the viewport shows it.
//!
//! egui's own picker treats values as linear and shows them sRGB-encoded,
//! but in the classic encoding the numbers are display values: Kd r = 0.31
//! is 79/255 on screen, not 151/255. It also writes back a value rounded
//! through its HSV round trip as soon as it opens, and shows a clipboard
//! glyph egui's fonts lack. This one edits the display value and writes
//! nothing until the user changes it.

use egui::ecolor::{gamma_from_linear, hsv_from_rgb, linear_from_gamma, rgb_from_hsv};
use egui::{Color32, Sense, Stroke, pos2, vec2};
use glam::Vec3;

use crate::scene::Color;

/// How a scene color's numbers reach the screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorSpace {
    /// The numbers are display values (classic encoding, the background).
    Display,
    /// The numbers are linear and encoded to sRGB on write (sRGB encoding).
    Linear,
}

impl ColorSpace {
    /// The value on screen, in `[0, 1]` per channel.
    pub fn shown(self, color: Color) -> [f32; 3] {
        let c = color.clamp(Vec3::ZERO, Vec3::ONE).to_array();
        match self {
            Self::Display => c,
            Self::Linear => c.map(gamma_from_linear),
        }
    }

    /// The scene value that shows as `shown`.
    fn value(self, shown: [f32; 3]) -> Color {
        let shown = shown.map(|c| c.clamp(0.0, 1.0));
        Vec3::from_array(match self {
            Self::Display => shown,
            Self::Linear => shown.map(linear_from_gamma),
        })
    }
}

/// The 8-bit pixel a color shows as.
pub fn shown_bytes(color: Color, space: ColorSpace) -> [u8; 3] {
    space.shown(color).map(|c| (c * 255.0).round() as u8)
}

pub fn hex(bytes: [u8; 3]) -> String {
    let [r, g, b] = bytes;
    format!("#{r:02X}{g:02X}{b:02X}")
}

/// `#RRGGBB` or `RRGGBB` (or the short `#RGB`), any case.
pub fn parse_hex(text: &str) -> Option<[u8; 3]> {
    let digits = text.trim().trim_start_matches('#');
    let channel = |s: &str| u8::from_str_radix(s, 16).ok();
    match digits.len() {
        6 if digits.is_ascii() => Some([
            channel(&digits[0..2])?,
            channel(&digits[2..4])?,
            channel(&digits[4..6])?,
        ]),
        3 if digits.is_ascii() => {
            let mut bytes = [0; 3];
            for (byte, i) in bytes.iter_mut().zip(0..3) {
                *byte = channel(&digits[i..=i])? * 17;
            }
            Some(bytes)
        }
        _ => None,
    }
}

/// The picker's state while open: the hue and saturation survive a grey or
/// black color, which has none of its own.
#[derive(Clone, Copy, Debug)]
struct PickerState {
    /// The shown color the HSV below was last in step with.
    shown: [u8; 3],
    hsv: (f32, f32, f32),
    /// The hex field has focus: its text is the one being typed.
    typing_hex: bool,
}

/// A swatch named `name` showing `color` as the viewport shows it; a click
/// opens a picker (hue, saturation and value, the 0–255 channels as shown,
/// hex). Returns whether the user changed the color.
pub fn color_edit(ui: &mut egui::Ui, name: &str, color: &mut Color, space: ColorSpace) -> bool {
    let bytes = shown_bytes(*color, space);
    let size = vec2(
        ui.spacing().interact_size.y * 1.6,
        ui.spacing().interact_size.y,
    );
    let (rect, button) = ui.allocate_exact_size(size, Sense::click());
    button.widget_info(|| {
        let mut info = egui::WidgetInfo::labeled(egui::accesskit::Role::ColorWell, true, name);
        info.current_text_value = Some(hex(bytes));
        info
    });
    if ui.is_rect_visible(rect) {
        let visuals = ui.style().interact(&button);
        let [r, g, b] = bytes;
        ui.painter()
            .rect_filled(rect, visuals.corner_radius, Color32::from_rgb(r, g, b));
        ui.painter().rect_stroke(
            rect,
            visuals.corner_radius,
            visuals.bg_stroke,
            egui::StrokeKind::Inside,
        );
    }
    let popup = egui::Popup::menu(&button)
        .id(button.id.with("picker"))
        .close_behavior(egui::PopupCloseBehavior::CloseOnClickOutside)
        .show(|ui| picker(ui, button.id, bytes, space));
    match popup.and_then(|p| p.inner) {
        Some(shown) => {
            *color = space.value(shown);
            true
        }
        None => false,
    }
}

/// The picker's contents; the new shown color when the user changed it.
fn picker(ui: &mut egui::Ui, id: egui::Id, bytes: [u8; 3], space: ColorSpace) -> Option<[f32; 3]> {
    let state_id = id.with("picker state");
    let shown = bytes.map(|b| f32::from(b) / 255.0);
    let mut state = ui
        .data(|d| d.get_temp::<PickerState>(state_id))
        .filter(|s| s.shown == bytes)
        .unwrap_or(PickerState {
            shown: bytes,
            hsv: hsv_from_rgb(shown),
            typing_hex: false,
        });
    let mut changed = None;
    let side = 180.0;
    let (h, s, v) = &mut state.hsv;
    if sv_square(ui, side, *h, s, v) | hue_strip(ui, side, h) {
        changed = Some(rgb_from_hsv((*h, *s, *v)));
    }
    ui.horizontal(|ui| {
        let mut channels = bytes;
        for (name, channel) in ["R", "G", "B"].iter().zip(&mut channels) {
            ui.add(
                egui::DragValue::new(channel)
                    .speed(0.5)
                    .prefix(format!("{name} ")),
            )
            .on_hover_text(format!("{name} as the viewport shows it, 0–255"));
        }
        if channels != bytes {
            changed = Some(channels.map(|c| f32::from(c) / 255.0));
        }
    });
    ui.horizontal(|ui| {
        let text_id = id.with("hex text");
        let mut text = ui
            .data(|d| d.get_temp::<String>(text_id))
            .filter(|_| state.typing_hex)
            .unwrap_or_else(|| hex(bytes));
        let field = ui
            .add(egui::TextEdit::singleline(&mut text).desired_width(80.0))
            .on_hover_text("The shown color as #RRGGBB; Enter applies it");
        ui.label("hex");
        state.typing_hex = field.has_focus();
        if state.typing_hex {
            ui.data_mut(|d| d.insert_temp(text_id, text.clone()));
        }
        if field.lost_focus()
            && let Some(typed) = parse_hex(&text)
            && typed != bytes
        {
            changed = Some(typed.map(|c| f32::from(c) / 255.0));
        }
    });
    ui.label(match space {
        ColorSpace::Display => "Display values: the numbers are what the screen shows",
        ColorSpace::Linear => "Linear values, shown sRGB-encoded as the viewport writes them",
    });
    if let Some(new) = changed {
        state.shown = new.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8);
        let (nh, ns, nv) = hsv_from_rgb(new);
        // A grey has no hue and black no saturation: keep the picker's.
        state.hsv = (
            if ns > 0.0 { nh } else { state.hsv.0 },
            if nv > 0.0 { ns } else { state.hsv.1 },
            nv,
        );
    }
    ui.data_mut(|d| d.insert_temp(state_id, state));
    changed
}

/// Saturation across, value up, at hue `h`.
fn sv_square(ui: &mut egui::Ui, side: f32, h: f32, s: &mut f32, v: &mut f32) -> bool {
    let (rect, response) = ui.allocate_exact_size(vec2(side, side), Sense::click_and_drag());
    response.widget_info(|| {
        egui::WidgetInfo::labeled(egui::accesskit::Role::Slider, true, "saturation and value")
    });
    let mut changed = false;
    if let Some(p) = response.interact_pointer_pos() {
        *s = ((p.x - rect.left()) / rect.width()).clamp(0.0, 1.0);
        *v = ((rect.bottom() - p.y) / rect.height()).clamp(0.0, 1.0);
        changed = true;
    }
    const CELLS: usize = 16;
    let mut mesh = egui::Mesh::default();
    for j in 0..=CELLS {
        for i in 0..=CELLS {
            let (x, y) = (i as f32 / CELLS as f32, j as f32 / CELLS as f32);
            let [r, g, b] = rgb_from_hsv((h, x, 1.0 - y)).map(|c| (c * 255.0).round() as u8);
            mesh.colored_vertex(
                pos2(rect.left() + x * side, rect.top() + y * side),
                Color32::from_rgb(r, g, b),
            );
        }
    }
    grid_indices(&mut mesh, CELLS, CELLS);
    ui.painter().add(mesh);
    let marker = pos2(rect.left() + *s * side, rect.bottom() - *v * side);
    let contrast = if *v > 0.5 {
        Color32::BLACK
    } else {
        Color32::WHITE
    };
    ui.painter()
        .circle_stroke(marker, 5.0, Stroke::new(1.5, contrast));
    changed
}

/// The hues at full saturation and value.
fn hue_strip(ui: &mut egui::Ui, width: f32, h: &mut f32) -> bool {
    let (rect, response) = ui.allocate_exact_size(vec2(width, 16.0), Sense::click_and_drag());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::accesskit::Role::Slider, true, "hue"));
    let mut changed = false;
    if let Some(p) = response.interact_pointer_pos() {
        *h = ((p.x - rect.left()) / rect.width()).clamp(0.0, 0.9999);
        changed = true;
    }
    const CELLS: usize = 36;
    let mut mesh = egui::Mesh::default();
    for j in 0..=1 {
        for i in 0..=CELLS {
            let x = i as f32 / CELLS as f32;
            let [r, g, b] = rgb_from_hsv((x, 1.0, 1.0)).map(|c| (c * 255.0).round() as u8);
            mesh.colored_vertex(
                pos2(
                    rect.left() + x * width,
                    rect.top() + j as f32 * rect.height(),
                ),
                Color32::from_rgb(r, g, b),
            );
        }
    }
    grid_indices(&mut mesh, CELLS, 1);
    ui.painter().add(mesh);
    let x = rect.left() + *h * width;
    ui.painter().line_segment(
        [pos2(x, rect.top()), pos2(x, rect.bottom())],
        Stroke::new(2.0, Color32::BLACK),
    );
    changed
}

/// Two triangles per cell of a `columns × rows` grid of vertices laid out
/// row by row.
fn grid_indices(mesh: &mut egui::Mesh, columns: usize, rows: usize) {
    let stride = columns as u32 + 1;
    for j in 0..rows as u32 {
        for i in 0..columns as u32 {
            let a = j * stride + i;
            mesh.add_triangle(a, a + 1, a + stride);
            mesh.add_triangle(a + 1, a + stride + 1, a + stride);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classic_values_show_as_they_are_and_srgb_values_encoded() {
        let kd = Vec3::new(0.31, 0.0, 1.0);
        assert_eq!(shown_bytes(kd, ColorSpace::Display), [79, 0, 255]);
        // 0.31 linear is 151/255 in sRGB: what the sRGB-encoded viewport shows.
        assert_eq!(shown_bytes(kd, ColorSpace::Linear), [151, 0, 255]);
        // Past 1 saturates.
        assert_eq!(shown_bytes(Vec3::splat(3.0), ColorSpace::Display), [255; 3]);
    }

    #[test]
    fn hex_round_trips_and_rejects_garbage() {
        assert_eq!(hex([79, 140, 255]), "#4F8CFF");
        assert_eq!(parse_hex("#4f8cff"), Some([79, 140, 255]));
        assert_eq!(parse_hex(" 4F8CFF "), Some([79, 140, 255]));
        assert_eq!(parse_hex("#fff"), Some([255; 3]));
        for bad in ["", "#12345", "#GG0000", "#1234567", "#éé0000"] {
            assert_eq!(parse_hex(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_shown_value_maps_back_to_the_scene_value() {
        for space in [ColorSpace::Display, ColorSpace::Linear] {
            let c = Vec3::new(0.31, 0.5, 0.9);
            let back = space.value(space.shown(c));
            assert!((back - c).abs().max_element() < 1e-5, "{space:?}: {back}");
        }
    }
}
