//! The pixel probe in the editor: click a pixel, read its whole equation
//! with the numbers filled in, see N, L, V, R and H drawn at the point.

use glam::{DVec3, Vec3};

use super::number::fixed;
use super::shared::Shared;
use crate::reference::probe::{EvaluationPoint, LightProbe, Probe, probe};
use crate::scene::SpecularModel;
use crate::shading::Terms;

/// Length of the vector glyphs, in world units.
const GLYPH_LENGTH: f64 = 0.6;

/// N, V and each light's L, H, R at the probed point, as labelled arrows.
pub fn vector_glyphs(
    state: Option<&ProbeState>,
    camera: &crate::scene::Camera,
    ui: &egui::Ui,
    rect: egui::Rect,
) {
    let Some(Some(probe)) = state.map(|s| s.result.as_ref()) else {
        return;
    };
    // Gouraud mixes three corners: show the one that weighs most.
    let Some(point) = probe
        .points
        .iter()
        .max_by(|a, b| a.weight.total_cmp(&b.weight))
    else {
        return;
    };
    let to_screen = |p: DVec3| super::viewport::project(camera, rect, p);
    let painter = ui.painter_at(rect);
    let Some(origin) = to_screen(point.p) else {
        return;
    };
    let mut arrows: Vec<(DVec3, String, egui::Color32)> = Vec::new();
    if let Some(n) = point.n {
        arrows.push((n, "N".into(), egui::Color32::WHITE));
    }
    arrows.push((point.v, "V".into(), egui::Color32::LIGHT_GRAY));
    for light in &point.lights {
        let i = light.index + 1;
        arrows.push((light.l, format!("L{i}"), egui::Color32::YELLOW));
        match probe.specular_model {
            SpecularModel::BlinnPhong => {
                if let Some(h) = light.h {
                    arrows.push((h, format!("H{i}"), egui::Color32::LIGHT_BLUE));
                }
            }
            SpecularModel::Phong => arrows.push((
                light.r,
                format!("R{i}"),
                egui::Color32::from_rgb(255, 120, 220),
            )),
        }
    }
    let font = egui::FontId::proportional(13.0);
    let drawn: Vec<_> = arrows
        .into_iter()
        .filter_map(|(v, label, color)| {
            let tip = to_screen(point.p + v * GLYPH_LENGTH)?;
            painter.arrow(origin, tip - origin, egui::Stroke::new(2.0, color));
            let galley = painter.layout_no_wrap(label, font.clone(), color);
            Some((tip, tip - origin, galley))
        })
        .collect();
    let places = place_labels(
        origin,
        &drawn
            .iter()
            .map(|(tip, direction, galley)| (*tip, *direction, galley.size()))
            .collect::<Vec<_>>(),
    );
    for ((_, _, galley), place) in drawn.into_iter().zip(places) {
        // On a dark backing: legible over a bright floor or highlight.
        painter.rect_filled(place.expand(1.0), 2.0, egui::Color32::from_black_alpha(140));
        painter.galley(place.min, galley, egui::Color32::WHITE);
    }
    painter.circle_filled(origin, 3.0, egui::Color32::WHITE);
}

/// Where each arrow's label goes: just beyond its tip, on the side the
/// arrow points to, then moved until it overlaps no label placed before
/// it, no arrow and not the point at `origin` (arrows close in direction,
/// like L2 and H2 on the lecture's cube, would otherwise print their names
/// over each other's shafts): further out along its arrow, or to either
/// side of it, whichever is clear nearest the tip.
fn place_labels(
    origin: egui::Pos2,
    arrows: &[(egui::Pos2, egui::Vec2, egui::Vec2)],
) -> Vec<egui::Rect> {
    let mut placed: Vec<egui::Rect> = Vec::with_capacity(arrows.len());
    let dot = egui::Rect::from_center_size(origin, egui::Vec2::splat(8.0));
    let shafts: Vec<(egui::Pos2, egui::Pos2)> = arrows
        .iter()
        .map(|&(tip, direction, _)| (tip - direction, tip))
        .collect();
    for &(tip, direction, size) in arrows {
        let outward = direction.normalized();
        let outward = if outward.is_finite() && outward != egui::Vec2::ZERO {
            outward
        } else {
            egui::Vec2::X
        };
        let across = outward.rot90();
        // The label's center sits beyond the tip, far enough that its box
        // clears the tip in the arrow's direction.
        let clearance = (size.x * outward.x.abs() + size.y * outward.y.abs()) * 0.5 + 3.0;
        let step = size.y.max(size.x) * 0.5 + 1.0;
        let at = |out: f32, side: f32| {
            egui::Rect::from_center_size(tip + outward * (clearance + out) + across * side, size)
        };
        let clear = |rect: &egui::Rect| {
            !rect.intersects(dot)
                && placed.iter().all(|p| !p.intersects(*rect))
                && shafts.iter().all(|&(a, b)| !crosses(*rect, a, b))
        };
        // Nearest the tip first: out along the arrow, then to its sides.
        let candidates = (0..48).flat_map(|k| {
            let d = k as f32 * step;
            [at(d, 0.0), at(d * 0.5, d), at(d * 0.5, -d)]
        });
        let rect = candidates
            .into_iter()
            .find(|r| clear(r))
            .unwrap_or_else(|| at(48.0 * step, 0.0));
        placed.push(rect);
    }
    placed
}

/// Whether the segment from `a` to `b` passes through `rect`.
fn crosses(rect: egui::Rect, a: egui::Pos2, b: egui::Pos2) -> bool {
    let length = (b - a).length();
    let samples = (length / 2.0).ceil().max(1.0) as usize;
    (0..=samples).any(|k| rect.contains(a + (b - a) * (k as f32 / samples as f32)))
}

fn v3(v: DVec3) -> String {
    format!("({}, {}, {})", fixed(v.x, 3), fixed(v.y, 3), fixed(v.z, 3))
}

/// Where the probe looks, and what it found there.
pub struct ProbeState {
    /// Physical pixel in the viewport's target.
    pub pixel: (u32, u32),
    pub result: Option<Probe>,
    /// The GPU's value of that pixel, 0..255 per channel.
    pub gpu: Option<[u8; 3]>,
    /// What the result was computed for, to recompute on change.
    key: Option<(crate::scene::Scene, f32, [u32; 2])>,
    /// Whether its window was placed off the pixel yet.
    placed: bool,
}

impl ProbeState {
    /// Probing the pixel at `pixel` of the viewport's target.
    pub fn at(pixel: (u32, u32)) -> Self {
        Self {
            pixel,
            result: None,
            gpu: None,
            key: None,
            placed: false,
        }
    }

    /// Recomputes the probe when the scene, the time or the size changed.
    pub fn update(&mut self, shared: &Shared, size: [u32; 2]) {
        let Some(meshes) = &shared.meshes else { return };
        let key = (shared.scene.clone(), shared.time, size);
        if self.key.as_ref() == Some(&key) {
            return;
        }
        // Read back only when the probed image changed: a readback is a
        // GPU round trip.
        let image = shared.viewport_image();
        let state = self;
        state.result = probe(
            &shared.scene,
            meshes,
            shared.time,
            (size[0], size[1]),
            state.pixel,
        );
        state.gpu = image
            .filter(|i| state.pixel.0 < i.width() && state.pixel.1 < i.height())
            .map(|i| {
                let p = i.get_pixel(state.pixel.0, state.pixel.1).0;
                [p[0], p[1], p[2]]
            });
        state.key = Some(key);
    }
}

fn terms_bar(ui: &mut egui::Ui, terms: &Terms) {
    let parts = [
        (
            "emissive",
            terms.emissive,
            egui::Color32::from_rgb(200, 120, 255),
        ),
        (
            "ambient",
            terms.ambient,
            egui::Color32::from_rgb(90, 130, 220),
        ),
        (
            "diffuse",
            terms.diffuse,
            egui::Color32::from_rgb(90, 200, 110),
        ),
        (
            "specular",
            terms.specular,
            egui::Color32::from_rgb(240, 220, 90),
        ),
    ];
    let total: f64 = parts
        .iter()
        .map(|(_, t, _)| t.element_sum())
        .sum::<f64>()
        .max(1e-9);
    let (rect, _) = ui.allocate_exact_size(
        egui::vec2(ui.available_width().min(320.0), 14.0),
        egui::Sense::hover(),
    );
    let mut x = rect.left();
    for (name, term, color) in parts {
        let width = (term.element_sum() / total) as f32 * rect.width();
        let segment =
            egui::Rect::from_min_size(egui::pos2(x, rect.top()), egui::vec2(width, rect.height()));
        ui.painter().rect_filled(segment, 0.0, color);
        x += width;
        if width > 0.0 {
            ui.interact(segment, ui.scope_id().with(name), egui::Sense::hover())
                .on_hover_text(format!("{name}: {}", v3(term)));
        }
    }
    ui.label("Stacked: emissive, ambient, diffuse, specular (share of the channel sum)");
}

fn light_ui(ui: &mut egui::Ui, light: &LightProbe, point: &EvaluationPoint, model: SpecularModel) {
    let m = &point.material;
    ui.label(format!(
        "L = {}  d = {}  N·L = {}  att·spot = {}",
        v3(light.l),
        fixed(light.d, 3),
        fixed(light.n_dot_l, 4),
        fixed(light.falloff, 4)
    ));
    match model {
        SpecularModel::BlinnPhong => ui.label(format!(
            "H = {}  N·H = {}  spec = max(0, N·H)^{} = {}",
            light
                .h
                .map_or_else(|| "undefined (L + V ≈ 0)".to_owned(), v3),
            light
                .n_dot_h
                .map_or_else(|| "-".to_owned(), |x| fixed(x, 4)),
            m.s,
            fixed(light.spec, 4)
        )),
        SpecularModel::Phong => ui.label(format!(
            "R = {}  R·V = {}  spec = max(0, R·V)^{} = {}",
            v3(light.r),
            fixed(light.r_dot_v, 4),
            m.s,
            fixed(light.spec, 4)
        )),
    };
    ui.label(format!("ambient  Ka×A = {}", v3(light.terms.ambient)));
    if light.n_dot_l <= 0.0 {
        ui.label(format!(
            "diffuse = specular = 0: N·L = {} ≤ 0, the light is behind the surface \
             (whatever att·spot = {} is)",
            fixed(light.n_dot_l, 4),
            fixed(light.falloff, 4)
        ));
        return;
    }
    ui.label(format!(
        "diffuse  att·spot·Kd×C·max(0, N·L) = {} × {} × {} = {}",
        fixed(light.falloff, 4),
        v3(m.kd),
        fixed(light.n_dot_l, 4),
        v3(light.terms.diffuse)
    ));
    ui.label(format!(
        "specular  att·spot·Ks×C·spec = {} × {} × {} = {}",
        fixed(light.falloff, 4),
        v3(m.ks),
        fixed(light.spec, 4),
        v3(light.terms.specular)
    ));
}

/// The pixel probe window's width in points.
const PROBE_WINDOW_WIDTH: f32 = 420.0;

/// The probe's window: the equation at each evaluation point, the sum, and
/// the GPU's pixel beside it.
pub fn probe_window(ctx: &egui::Context, probe: &mut Option<ProbeState>, shared: &Shared) {
    let (area, viewport) = (shared.window_area, shared.viewport_rect);
    let Some(state) = probe else { return };
    let mut open = true;
    let mut window = super::global_teaching::kept_in(egui::Window::new("Pixel probe"), area)
        .id(super::escape::window_id("Pixel probe"))
        .open(&mut open)
        .default_width(PROBE_WINDOW_WIDTH);
    if !std::mem::replace(&mut state.placed, true) {
        window = super::global_teaching::off_the_click(
            window,
            (area, viewport),
            ctx,
            state.pixel,
            PROBE_WINDOW_WIDTH,
        );
    }
    let state = &*state;
    window.show(ctx, |ui| {
        let (x, y) = state.pixel;
        let Some(probe) = &state.result else {
            ui.label(format!("Pixel ({x}, {y}) shows the background."));
            return;
        };
        let name = shared
            .scene
            .objects
            .get(probe.object)
            .map_or("", |o| o.name.as_str());
        ui.label(format!(
            "Pixel ({x}, {y}): {name}, {:?} shading",
            probe.shading
        ));
        let where_ = match probe.shading {
            crate::scene::ShadingMode::Flat => {
                "evaluated once at the triangle's centroid with its face normal"
            }
            crate::scene::ShadingMode::Gouraud => {
                "evaluated at the three corners, clamped, mixed by the barycentric weights"
            }
            crate::scene::ShadingMode::Phong => "evaluated here, with the interpolated normal",
        };
        ui.label(where_);
        egui::ScrollArea::vertical()
            .max_height(420.0)
            .show(ui, |ui| {
                for (k, point) in probe.points.iter().enumerate() {
                    egui::CollapsingHeader::new(format!(
                        "Point {} (weight {})",
                        k + 1,
                        fixed(point.weight, 4)
                    ))
                    .default_open(k == 0)
                    .show(ui, |ui| {
                        ui.label(format!("P = {}", v3(point.p)));
                        ui.label(format!(
                            "N = {}",
                            point.n.map_or_else(
                                || "degenerate: ambient and emissive only".to_owned(),
                                v3
                            )
                        ));
                        ui.label(format!("V = {}", v3(point.v)));
                        ui.label(format!("emissive  Ke = {}", v3(point.material.ke)));
                        for light in &point.lights {
                            ui.separator();
                            ui.strong(format!("Light {}", light.index + 1));
                            light_ui(ui, light, point, probe.specular_model);
                        }
                        ui.separator();
                        ui.label(format!(
                            "sum = Ke + Σ(ambient + diffuse + specular) = {}",
                            v3(point.terms.sum())
                        ));
                        ui.label(format!("clamped = {}", v3(point.color)));
                        terms_bar(ui, &point.terms);
                    });
                }
            });
        ui.separator();
        let cpu = probe.pixel;
        let c = cpu * 255.0;
        ui.label(format!(
            "pixel (shading.rs) = ({:.1}, {:.1}, {:.1}) / 255",
            c.x, c.y, c.z
        ));
        if let Some(gpu) = state.gpu {
            let g = Vec3::new(f32::from(gpu[0]), f32::from(gpu[1]), f32::from(gpu[2])).as_dvec3();
            let diff = (g - c).abs().max_element();
            ui.label(format!(
                "GPU pixel = ({}, {}, {}) / 255  difference {diff:.2}/255",
                gpu[0], gpu[1], gpu[2]
            ));
        }
    });
    if !open {
        *probe = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_beside_a_longer_arrow_moves_off_its_shaft() {
        // L2 short, H2 longer and nearly along it (the lecture's cube).
        let origin = egui::pos2(100.0, 100.0);
        let size = egui::vec2(16.0, 14.0);
        let arrows = [
            (egui::pos2(70.0, 90.0), egui::vec2(-30.0, -10.0), size),
            (egui::pos2(40.0, 84.0), egui::vec2(-60.0, -16.0), size),
        ];
        let places = place_labels(origin, &arrows);
        for place in &places {
            for &(tip, direction, _) in &arrows {
                assert!(
                    !crosses(*place, tip - direction, tip),
                    "{place:?} on {tip:?}'s arrow"
                );
            }
        }
        assert!(!places[0].intersects(places[1]));
    }

    #[test]
    fn labels_of_arrows_that_point_alike_do_not_overlap() {
        let origin = egui::pos2(100.0, 100.0);
        let size = egui::vec2(16.0, 14.0);
        // N, H1 and L1 nearly along each other, V elsewhere, R from the origin's side.
        let arrows = [
            (egui::pos2(100.0, 40.0), egui::vec2(0.0, -60.0), size),
            (egui::pos2(102.0, 41.0), egui::vec2(2.0, -59.0), size),
            (egui::pos2(101.0, 42.0), egui::vec2(1.0, -58.0), size),
            (egui::pos2(160.0, 100.0), egui::vec2(60.0, 0.0), size),
            (origin, egui::Vec2::ZERO, size),
        ];
        let places = place_labels(origin, &arrows);
        for (i, a) in places.iter().enumerate() {
            for b in &places[i + 1..] {
                assert!(!a.intersects(*b), "{a:?} and {b:?} overlap");
            }
            assert!(!a.contains(origin), "{a:?} covers the point");
        }
        // No label lies over an arrow.
        for place in &places {
            for &(tip, direction, _) in &arrows {
                assert!(
                    !crosses(*place, tip - direction, tip),
                    "{place:?} covers the arrow to {tip:?}"
                );
            }
        }
        // Each label stays by its own arrow's tip.
        for ((tip, _, _), place) in arrows.iter().zip(&places) {
            assert!(
                place.center().distance(*tip) < 80.0,
                "{place:?} far from {tip:?}"
            );
        }
    }
}
