//! What radiosity shows a student beyond its image: the difference from
//! the local model (what the local model misses), the form-factor matrix
//! as an image, the four solvers' residuals against iteration, and each
//! patch's row of the system with its numbers.

use std::sync::Arc;

use egui_plot::{Legend, Line, Plot, PlotPoints};
use glam::DVec3;

use super::traced_view::TraceKey;
use super::{EditorApp, ViewKey};
use crate::global::radiosity::{self, ResidualPoint, Solved, Solver};
use crate::jobs::LatestJob;

/// Differences of this size (in displayed values, 0 to 1) and above take
/// the full color.
pub const DIFFERENCE_SCALE: f32 = 0.25;

/// Radiosity's image minus the local one, per pixel, in displayed
/// luminance: blue where the global method is brighter (light from other
/// surfaces), red where the local model is (no shadows, ambient).
pub fn difference_image(local: &image::RgbaImage, global: &image::RgbaImage) -> egui::ColorImage {
    let luminance = |p: &image::Rgba<u8>| {
        (0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2])) / 255.0
    };
    let (w, h) = (
        local.width().min(global.width()),
        local.height().min(global.height()),
    );
    let pixels = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let d = luminance(global.get_pixel(x, y)) - luminance(local.get_pixel(x, y));
            diverging(d / DIFFERENCE_SCALE)
        })
        .collect();
    egui::ColorImage::new([w as usize, h as usize], pixels)
}

fn rgba(image: &egui::ColorImage) -> image::RgbaImage {
    let bytes = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    image::RgbaImage::from_raw(image.size[0] as u32, image.size[1] as u32, bytes)
        .unwrap_or_default()
}

/// Black at 0, to blue at 1, to red at -1.
pub fn diverging(t: f32) -> egui::Color32 {
    let t = t.clamp(-1.0, 1.0);
    let (r, g, b) = if t >= 0.0 {
        (60.0 * t, 150.0 * t, 255.0 * t)
    } else {
        (-255.0 * t, -70.0 * t, -50.0 * t)
    };
    egui::Color32::from_rgb(r as u8, g as u8, b as u8)
}

/// The two views, and the traced image over the right one with its
/// samples (path tracing's grow pass by pass).
type DifferenceKey = (ViewKey, ViewKey, Option<(TraceKey, u32)>);

/// The residual histories of the four solvers on one set of form factors.
type Histories = Vec<(Solver, Vec<ResidualPoint>)>;

/// The teaching views' state.
#[derive(Default)]
pub struct GlobalTeaching {
    /// The difference pane's texture and what it was made from.
    difference: Option<(DifferenceKey, egui::TextureHandle)>,
    pub show_form_factors: bool,
    form_factor_texture: Option<(u64, egui::TextureHandle)>,
    pub show_residuals: bool,
    /// Keyed by the solution's id.
    residuals: Option<LatestJob<u64, Histories>>,
    /// The probed patch: the pixel clicked, and the patch under it.
    pub probed: Option<(u32, u32)>,
}

impl GlobalTeaching {
    /// Whether the solver residuals are being computed.
    pub(super) fn is_running(&mut self) -> bool {
        self.residuals.as_mut().is_some_and(LatestJob::is_running)
    }
}

impl EditorApp {
    /// The third pane of Compare › Local and a global method.
    pub(super) fn difference_pane(&mut self, ui: &egui::Ui, rect: egui::Rect) {
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::BLACK);
        let global = self.slot_method(1);
        let traced = match global {
            super::Method::Local | super::Method::Radiosity => None,
            _ => self.traced_current(),
        };
        if let (Some(local), Some(right)) = (
            self.views[0].last_rendered.clone(),
            self.views[1].last_rendered.clone(),
        ) {
            // The right view is drawn by its method (radiosity's upload, or
            // the finished ray-traced image), not the local stand-in.
            let drawn = right.3 == super::Method::Radiosity || traced.is_some();
            let key = (
                local,
                right,
                traced.as_ref().map(|(k, t)| (k.clone(), t.samples)),
            );
            let stale = self
                .teaching
                .difference
                .as_ref()
                .is_none_or(|(k, _)| *k != key);
            let right_image = match &traced {
                Some((_, traced)) => Some(rgba(&traced.display)),
                None => self.compared_image(),
            };
            if drawn
                && stale
                && let (Some(a), Some(b)) = (self.viewport_image(), right_image)
            {
                let texture = ui.ctx().load_texture(
                    "local and global difference",
                    difference_image(&a, &b),
                    egui::TextureOptions::NEAREST,
                );
                self.teaching.difference = Some((key, texture));
            }
        }
        if let Some((_, texture)) = &self.teaching.difference {
            egui::Image::new((texture.id(), rect.size())).paint_at(ui, rect);
        }
        painter.text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            format!("{} − Local", global.name()),
            egui::FontId::proportional(14.0),
            egui::Color32::WHITE,
        );
        // The legend: what each color means, at the pane's foot, wrapped
        // to the pane's width.
        let rows = [
            (
                1.0,
                format!("{} brighter: light from other surfaces", global.name()),
            ),
            (-1.0, "Local brighter: no shadows, ambient".to_owned()),
            (
                0.0,
                format!("full color at a difference of {DIFFERENCE_SCALE} and more"),
            ),
        ];
        let mut bottom = rect.bottom() - 8.0;
        for (t, text) in rows.into_iter().rev() {
            let galley = painter.layout(
                text,
                egui::FontId::proportional(12.0),
                egui::Color32::WHITE,
                (rect.width() - 34.0).max(40.0),
            );
            let top = bottom - galley.size().y;
            if t != 0.0 {
                painter.rect_filled(
                    egui::Rect::from_min_size(
                        egui::pos2(rect.left() + 8.0, top + 1.0),
                        egui::vec2(12.0, 12.0),
                    ),
                    2.0,
                    diverging(t),
                );
            }
            painter.galley(
                egui::pos2(rect.left() + 26.0, top),
                galley,
                egui::Color32::WHITE,
            );
            bottom = top - 4.0;
        }
    }

    /// The radiosity windows: form factors, residuals, the probed patch.
    pub(super) fn radiosity_windows(&mut self, ctx: &egui::Context) {
        let Some(solved) = self.radiosity.latest() else {
            return;
        };
        self.form_factor_window(ctx, &solved);
        self.residual_window(ctx, &solved);
        self.patch_window(ctx, &solved);
    }

    fn form_factor_window(&mut self, ctx: &egui::Context, solved: &Arc<Solved>) {
        let mut open = self.teaching.show_form_factors;
        if !open {
            return;
        }
        let id = solved.id;
        if self.teaching.form_factor_texture.as_ref().map(|(k, _)| *k) != Some(id) {
            let texture = ctx.load_texture(
                "form factors",
                form_factor_image(solved),
                egui::TextureOptions::NEAREST,
            );
            self.teaching.form_factor_texture = Some((id, texture));
        }
        let names: Vec<String> = self.scene.objects.iter().map(|o| o.name.clone()).collect();
        egui::Window::new("Form factors")
            .id(super::escape::window_id("Form factors"))
            .open(&mut open)
            .default_pos([400.0, 80.0])
            .default_width(420.0)
            .show(ctx, |ui| {
                ui.label(format!(
                    "F_ij for {0} × {0} patches, row i gives, column j receives; log scale \
                     from 1e-6 (black) to 1 (red); patches ordered by object.",
                    solved.patches.len()
                ));
                if let Some((_, texture)) = &self.teaching.form_factor_texture {
                    let side = ui.available_width().min(400.0);
                    ui.image((texture.id(), egui::vec2(side, side)));
                }
                let mut spans = Vec::new();
                for (object, range) in object_ranges(solved) {
                    let name = names.get(object).cloned().unwrap_or_default();
                    spans.push(format!("{name}: patches {}–{}", range.start, range.end - 1));
                }
                ui.weak(spans.join(" · "));
                let n = solved.factors.n;
                let sums: Vec<f64> = (0..n)
                    .map(|i| solved.factors.row(i).iter().map(|&f| f64::from(f)).sum())
                    .collect();
                let (min, max) = sums
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
                ui.label(format!(
                    "Row sums Σ_j F_ij from {min:.3} to {max:.3}: 1 where a patch sees only \
                     other patches, less where light escapes."
                ));
            });
        self.teaching.show_form_factors = open;
    }

    fn residual_window(&mut self, ctx: &egui::Context, solved: &Arc<Solved>) {
        let mut open = self.teaching.show_residuals;
        if !open {
            return;
        }
        let id = solved.id;
        let job = self.teaching.residuals.get_or_insert_with(|| {
            let ctx = ctx.clone();
            LatestJob::new("solver residuals", move || ctx.request_repaint())
        });
        if job.wants(&id) {
            let solved = Arc::clone(solved);
            let tolerance = self.radiosity.settings.tolerance.min(1e-6);
            job.request(id, move |progress| {
                let out = super::global_view::in_background(|| {
                    Solver::ALL.map(|solver| {
                        let solution = radiosity::solve(
                            &solved.patches,
                            &solved.factors,
                            solver,
                            tolerance,
                            200,
                            progress,
                        );
                        (solver, solution.history)
                    })
                });
                (!progress.is_cancelled()).then(|| out.to_vec())
            });
        }
        let current = job.is_current();
        let histories = job.latest().map(|f| f.value.clone());
        egui::Window::new("Solver residuals")
            .id(super::escape::window_id("Solver residuals"))
            .open(&mut open)
            .default_pos([840.0, 80.0])
            .default_width(420.0)
            .show(ctx, |ui| {
                ui.label(
                    "The residual max |E - (I - ρF) B| over the brightest emission, after each \
                     sweep (progressive refinement: n shots make one), for each solver on \
                     this solution's form factors.",
                );
                if !current {
                    ui.weak("computing…");
                }
                let Some(histories) = histories else {
                    return;
                };
                for (solver, history) in &histories {
                    if let Some(last) = history.last() {
                        ui.label(format!(
                            "{}: {:.1e} after {} sweeps, {:.3} s",
                            solver.name(),
                            last.residual,
                            last.iteration,
                            last.seconds
                        ));
                    }
                }
                Plot::new("residual plot")
                    .legend(Legend::default())
                    .height(240.0)
                    .x_axis_label("sweep")
                    .y_axis_label("log10 residual")
                    .show(ui, |plot| {
                        for (solver, history) in &histories {
                            let points: PlotPoints = history
                                .iter()
                                .filter(|p| p.residual > 0.0)
                                .map(|p| [p.iteration as f64, p.residual.log10()])
                                .collect();
                            plot.line(Line::new(solver.name(), points));
                        }
                    });
            });
        self.teaching.show_residuals = open;
    }

    fn patch_window(&mut self, ctx: &egui::Context, solved: &Arc<Solved>) {
        let Some(pixel) = self.teaching.probed else {
            return;
        };
        let Some(size) = self.views[0]
            .viewport
            .as_ref()
            .map(|v| [v.target.width, v.target.height])
        else {
            return;
        };
        let rays = crate::reference::PixelRays::new(&self.scene.camera, size[0], size[1]);
        let (origin, dir) = rays.ray(pixel.0.min(size[0] - 1), pixel.1.min(size[1] - 1));
        let hit = solved.caster.nearest(origin.as_vec3(), dir.as_vec3(), 1.0);
        let names: Vec<String> = self.scene.objects.iter().map(|o| o.name.clone()).collect();
        let mut open = true;
        egui::Window::new("Patch")
            .id(super::escape::window_id("Patch"))
            .open(&mut open)
            .default_pos([840.0, 420.0])
            .default_width(420.0)
            .show(ctx, |ui| {
                let Some(hit) = hit else {
                    ui.label("This pixel sees the background: no patch.");
                    return;
                };
                let i = hit.triangle as usize;
                patch_row_ui(ui, solved, i, &names);
            });
        if !open {
            self.teaching.probed = None;
        }
    }
}

/// Patch `i`'s row of the system with its numbers, the largest terms first.
fn patch_row_ui(ui: &mut egui::Ui, solved: &Solved, i: usize, names: &[String]) {
    let patch = &solved.patches[i];
    let b = &solved.solution.radiance;
    let object = |p: &radiosity::Patch| {
        names
            .get(p.object)
            .cloned()
            .unwrap_or_else(|| format!("object {}", p.object))
    };
    let rgb = |c: DVec3| format!("({}, {}, {})", number(c.x), number(c.y), number(c.z));
    ui.strong(format!(
        "Patch {i} of {}, on {}",
        solved.patches.len(),
        object(patch)
    ));
    ui.label(format!("area A_i = {:.4} m²", patch.area));
    ui.monospace("B_i = E_i + ρ_i Σ_j F_ij B_j");
    let gathered: DVec3 = solved
        .factors
        .row(i)
        .iter()
        .zip(b)
        .map(|(&f, &bj)| bj * f64::from(f))
        .sum();
    egui::Grid::new("patch row").striped(true).show(ui, |ui| {
        for (name, value) in [
            ("E_i (emission + delta lights)", patch.emission),
            ("ρ_i (Kd)", patch.reflectance),
            ("Σ_j F_ij B_j (gathered)", gathered),
            (
                "E_i + ρ_i Σ F_ij B_j",
                patch.emission + patch.reflectance * gathered,
            ),
            ("B_i (solved)", b[i]),
        ] {
            ui.label(name);
            ui.monospace(rgb(value));
            ui.end_row();
        }
    });
    let mut terms: Vec<(usize, f64)> = solved
        .factors
        .row(i)
        .iter()
        .enumerate()
        .filter(|(_, f)| **f > 0.0)
        .map(|(j, &f)| (j, f64::from(f)))
        .collect();
    let weight = |&(j, f): &(usize, f64)| f * b[j].element_sum();
    terms.sort_by(|x, y| weight(y).total_cmp(&weight(x)));
    ui.label(format!(
        "Σ_j F_ij = {:.4} over {} patches it sees; the largest terms F_ij B_j:",
        terms.iter().map(|(_, f)| f).sum::<f64>(),
        terms.len()
    ));
    egui::Grid::new("patch terms").striped(true).show(ui, |ui| {
        ui.strong("j");
        ui.strong("on");
        ui.strong("F_ij");
        ui.strong("F_ij B_j");
        ui.end_row();
        for &(j, f) in terms.iter().take(6) {
            ui.label(j.to_string());
            ui.label(object(&solved.patches[j]));
            ui.monospace(number(f));
            ui.monospace(rgb(b[j] * f));
            ui.end_row();
        }
    });
}

/// Four significant digits, small values in scientific notation: the
/// terms of a dark patch are not all `0.000`.
fn number(v: f64) -> String {
    if v != 0.0 && v.abs() < 0.01 {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// The patches of each object, in order (patches are cut object by object).
fn object_ranges(solved: &Solved) -> Vec<(usize, std::ops::Range<usize>)> {
    let mut ranges: Vec<(usize, std::ops::Range<usize>)> = Vec::new();
    for (i, p) in solved.patches.iter().enumerate() {
        match ranges.last_mut() {
            Some((object, range)) if *object == p.object => range.end = i + 1,
            _ => ranges.push((p.object, i..i + 1)),
        }
    }
    ranges
}

/// The most pixels a side of the form-factor image has: larger matrices
/// are shown by the largest value of each block.
const FORM_FACTOR_IMAGE: usize = 512;

/// `F` as an image, `log10` from -6 to 0 in false color, objects' borders
/// in gray.
pub fn form_factor_image(solved: &Solved) -> egui::ColorImage {
    let n = solved.factors.n.max(1);
    let side = n.min(FORM_FACTOR_IMAGE);
    let mut block = vec![0.0f32; side * side];
    for i in 0..solved.factors.n {
        let row = solved.factors.row(i);
        let y = i * side / n;
        for (j, &f) in row.iter().enumerate() {
            let cell = &mut block[y * side + j * side / n];
            *cell = cell.max(f);
        }
    }
    let borders: Vec<usize> = object_ranges(solved)
        .iter()
        .skip(1)
        .map(|(_, r)| r.start * side / n)
        .collect();
    let pixels = block
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let (x, y) = (k % side, k / side);
            if borders.contains(&x) || borders.contains(&y) {
                return egui::Color32::from_gray(90);
            }
            if f <= 0.0 {
                return egui::Color32::BLACK;
            }
            super::overlays::false_color((f64::from(f).log10() + 6.0) / 6.0)
        })
        .collect();
    egui::ColorImage::new([side, side], pixels)
}
