//! What radiosity shows a student beyond its image: the difference from
//! the local model (what the local model misses), the form-factor matrix
//! as an image, the four solvers' residuals against iteration, and each
//! patch's row of the system with its numbers.

use std::sync::Arc;

use egui_plot::{Line, Plot, PlotPoint, Points, Text};
use glam::DVec3;

use super::global_view::RadiosityView;
use super::shared::{Shared, ViewKey};
use super::traced_view::Traced;
use super::tracing::TraceKey;
use crate::global::radiosity::{self, ResidualPoint, Solved, Solver};
use crate::jobs::LatestJob;
use crate::scene::Method;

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
    /// The click the Patch window was last placed for: a new one puts it
    /// on the viewport's other side, off the patch.
    placed_for: Option<(u32, u32)>,
}

impl GlobalTeaching {
    /// Whether the solver residuals are being computed.
    pub fn is_running(&mut self) -> bool {
        self.residuals.as_mut().is_some_and(LatestJob::is_running)
    }
}

impl GlobalTeaching {
    /// The third pane of Compare › Local and a global method.
    pub fn difference_pane(
        &mut self,
        ui: &egui::Ui,
        rect: egui::Rect,
        shared: &Shared,
        traced: Option<(TraceKey, Arc<Traced>)>,
    ) {
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::BLACK);
        let global = shared.slot_method(1);
        if let (Some(local), Some(right)) = (
            shared.views[0].last_rendered.clone(),
            shared.views[1].last_rendered.clone(),
        ) {
            // The right view is drawn by its method (radiosity's upload, or
            // the finished ray-traced image), not the local stand-in.
            let drawn = right.3 == Method::Radiosity || traced.is_some();
            let key = (
                local,
                right,
                traced.as_ref().map(|(k, t)| (k.clone(), t.samples)),
            );
            let stale = self.difference.as_ref().is_none_or(|(k, _)| *k != key);
            let right_image = match &traced {
                Some((_, traced)) => Some(rgba(&traced.display)),
                None => shared.compared_image(),
            };
            if drawn
                && stale
                && let (Some(a), Some(b)) = (shared.viewport_image(), right_image)
            {
                let texture = ui.ctx().load_texture(
                    "local and global difference",
                    difference_image(&a, &b),
                    egui::TextureOptions::NEAREST,
                );
                self.difference = Some((key, texture));
            }
        }
        if let Some((_, texture)) = &self.difference {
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
    pub fn windows(&mut self, ctx: &egui::Context, shared: &Shared, radiosity: &mut RadiosityView) {
        let Some(solved) = radiosity.latest() else {
            return;
        };
        self.form_factor_window(ctx, shared, &solved);
        self.residual_window(ctx, shared, &solved, radiosity.settings.tolerance);
        self.patch_window(ctx, shared, &solved);
    }

    fn form_factor_window(&mut self, ctx: &egui::Context, shared: &Shared, solved: &Arc<Solved>) {
        let mut open = self.show_form_factors;
        if !open {
            return;
        }
        let id = solved.id;
        if self.form_factor_texture.as_ref().map(|(k, _)| *k) != Some(id) {
            let texture = ctx.load_texture(
                "form factors",
                form_factor_image(solved),
                egui::TextureOptions::NEAREST,
            );
            self.form_factor_texture = Some((id, texture));
        }
        let names = shared.scene.object_names();
        let area = shared.window_area;
        kept_in(egui::Window::new("Form factors"), area)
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
                if let Some((_, texture)) = &self.form_factor_texture {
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
        self.show_form_factors = open;
    }

    fn residual_window(
        &mut self,
        ctx: &egui::Context,
        shared: &Shared,
        solved: &Arc<Solved>,
        tolerance: f64,
    ) {
        let mut open = self.show_residuals;
        if !open {
            return;
        }
        let id = solved.id;
        let job = self.residuals.get_or_insert_with(|| {
            let ctx = ctx.clone();
            LatestJob::new("solver residuals", move || ctx.request_repaint())
        });
        if job.wants(&id) {
            let solved = Arc::clone(solved);
            let tolerance = tolerance.min(1e-6);
            job.request(id, move |progress| {
                let out = super::background::in_background(|| {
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
        kept_in(egui::Window::new("Solver residuals"), shared.window_area)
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
                // The legend above the plot, off the curves, in their colors.
                ui.horizontal_wrapped(|ui| {
                    for (solver, _) in &histories {
                        let color = solver_color(*solver);
                        ui.label(egui::RichText::new(format!("— {}", solver.name())).color(color));
                    }
                });
                Plot::new("residual plot")
                    .height(240.0)
                    .x_axis_label("sweep")
                    .y_axis_label("residual")
                    .y_grid_spacer(egui_plot::uniform_grid_spacer(|_| [1.0, 2.0, 10.0]))
                    .y_axis_formatter(|mark, _| decade_label(mark.value))
                    .show(ui, |plot| {
                        for (solver, history) in &histories {
                            let points: Vec<[f64; 2]> = history
                                .iter()
                                .filter(|p| p.residual > 0.0)
                                .map(|p| [p.iteration as f64, p.residual.log10()])
                                .collect();
                            let color = solver_color(*solver);
                            if let [only] = points.as_slice() {
                                // A direct solve is one point: marked and named.
                                plot.points(
                                    Points::new(solver.name(), vec![*only])
                                        .radius(5.0)
                                        .color(color),
                                );
                                plot.text(
                                    Text::new(
                                        solver.name(),
                                        PlotPoint::new(only[0], only[1]),
                                        format!("  {}: one direct solve", solver.name()),
                                    )
                                    .anchor(egui::Align2::LEFT_CENTER)
                                    .color(color),
                                );
                            } else {
                                plot.line(Line::new(solver.name(), points).color(color));
                            }
                        }
                    });
            });
        self.show_residuals = open;
    }

    /// The patch under the clicked pixel: `None` with no click (or no
    /// image yet), `Some(None)` where the pixel sees the background.
    fn probed_patch(&self, shared: &Shared, solved: &Solved) -> Option<Option<usize>> {
        let pixel = self.probed?;
        let size = shared.view_size(0)?;
        let rays = crate::geometry::PixelRays::new(&shared.scene.camera, size[0], size[1]);
        let (origin, dir) = rays.ray(pixel.0.min(size[0] - 1), pixel.1.min(size[1] - 1));
        let hit = solved.caster.nearest(origin.as_vec3(), dir.as_vec3(), 1.0);
        Some(hit.map(|hit| hit.triangle as usize))
    }

    /// The clicked patch and its largest contributors, as the viewport
    /// outlines them; `None` when no patch is clicked.
    pub fn highlighted_patches(
        &self,
        shared: &Shared,
        radiosity: &mut RadiosityView,
    ) -> Option<(usize, Vec<usize>)> {
        let solved = radiosity.latest()?;
        let i = self.probed_patch(shared, &solved)??;
        let contributors = largest_terms(&solved, i).into_iter().take(SHOWN_TERMS);
        Some((i, contributors.map(|(j, _)| j).collect()))
    }

    /// Outlines over the viewport `rect`: the clicked patch filled white,
    /// its largest contributors (the rows of the Patch window) in amber.
    pub fn paint_patch_highlight(
        &self,
        ui: &egui::Ui,
        rect: egui::Rect,
        shared: &Shared,
        radiosity: &mut RadiosityView,
    ) {
        let Some((i, contributors)) = self.highlighted_patches(shared, radiosity) else {
            return;
        };
        let Some(solved) = radiosity.latest() else {
            return;
        };
        let painter = ui.painter_at(rect);
        let outline = |j: usize, fill: egui::Color32, stroke: egui::Stroke| {
            let corners = solved.patches[j].corners;
            let points: Option<Vec<egui::Pos2>> = (corners.iter())
                .map(|&c| super::viewport::project(&shared.scene.camera, rect, c))
                .collect();
            if let Some(points) = points {
                painter.add(egui::Shape::convex_polygon(points, fill, stroke));
            }
        };
        let amber = egui::Color32::from_rgb(255, 190, 40);
        for &j in contributors.iter().rev() {
            outline(
                j,
                egui::Color32::from_rgba_unmultiplied(255, 190, 40, 70),
                egui::Stroke::new(1.5, amber),
            );
        }
        outline(
            i,
            egui::Color32::from_white_alpha(110),
            egui::Stroke::new(2.0, egui::Color32::WHITE),
        );
    }

    fn patch_window(&mut self, ctx: &egui::Context, shared: &Shared, solved: &Arc<Solved>) {
        let Some(hit) = self.probed_patch(shared, solved) else {
            return;
        };
        let names = shared.scene.object_names();
        let mut open = true;
        let mut window = kept_in(egui::Window::new("Patch"), shared.window_area)
            .id(super::escape::window_id("Patch"))
            .open(&mut open)
            .default_width(PATCH_WINDOW_WIDTH);
        if self.placed_for != self.probed
            && let Some(pixel) = self.probed
        {
            let places = (shared.window_area, shared.viewport_rect);
            window = off_the_click(window, places, ctx, pixel, PATCH_WINDOW_WIDTH);
            self.placed_for = self.probed;
        }
        window.show(ctx, |ui| {
            let Some(i) = hit else {
                ui.label("This pixel sees the background: no patch.");
                return;
            };
            ui.weak("Outlined in the viewport: white, this patch; amber, its largest terms.");
            patch_row_ui(ui, solved, i, &names);
        });
        if !open {
            self.probed = None;
        }
    }
}

/// `window` kept inside `area` (between the bars, once drawn): clear of the
/// toolbar and the status bar.
pub fn kept_in(window: egui::Window<'_>, area: Option<egui::Rect>) -> egui::Window<'_> {
    match area {
        Some(area) => window.constrain_to(area),
        None => window,
    }
}

/// `window`, `width` points wide, opened for a click at `pixel` (physical
/// pixels of the viewport, which ends at the right of `area`): at the top
/// of the other half of the window, off what was clicked.
pub fn off_the_click<'a>(
    window: egui::Window<'a>,
    (area, viewport): (Option<egui::Rect>, Option<egui::Rect>),
    ctx: &egui::Context,
    pixel: (u32, u32),
    width: f32,
) -> egui::Window<'a> {
    let (Some(area), Some(viewport)) = (area, viewport) else {
        return window;
    };
    let x = viewport.min.x + pixel.0 as f32 / ctx.pixels_per_point();
    let left = if x < area.center().x {
        (area.max.x - width - 24.0).max(area.min.x)
    } else {
        area.min.x + 8.0
    };
    window.current_pos([left, area.min.y + 8.0])
}

/// The Patch window's width in points.
const PATCH_WINDOW_WIDTH: f32 = 420.0;

/// How many of a patch's largest terms the Patch window lists and the
/// viewport outlines.
const SHOWN_TERMS: usize = 6;

/// The patches patch `i` sees and `F_ij`, the largest `F_ij B_j` first.
fn largest_terms(solved: &Solved, i: usize) -> Vec<(usize, f64)> {
    let b = &solved.solution.radiance;
    let mut terms: Vec<(usize, f64)> = (solved.factors.row(i).iter().enumerate())
        .filter(|(_, f)| **f > 0.0)
        .map(|(j, &f)| (j, f64::from(f)))
        .collect();
    let weight = |&(j, f): &(usize, f64)| f * b[j].element_sum();
    terms.sort_by(|x, y| weight(y).total_cmp(&weight(x)));
    terms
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
    let terms = largest_terms(solved, i);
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
        for &(j, f) in terms.iter().take(SHOWN_TERMS) {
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

/// Each solver's color in the residual plot and its legend.
fn solver_color(solver: Solver) -> egui::Color32 {
    match solver {
        Solver::Lu => egui::Color32::from_rgb(250, 200, 60),
        Solver::Jacobi => egui::Color32::from_rgb(90, 170, 250),
        Solver::GaussSeidel => egui::Color32::from_rgb(110, 210, 120),
        Solver::Progressive => egui::Color32::from_rgb(240, 110, 100),
    }
}

/// The residual plot's y tick at `log10`: "1e-4" at each decade (the
/// notation of the solvers' lines above it), nothing between.
fn decade_label(log10: f64) -> String {
    if (log10 - log10.round()).abs() > 1e-9 {
        return String::new();
    }
    format!("1e{}", log10.round() as i64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_residual_axis_names_every_decade_and_nothing_between() {
        assert_eq!(decade_label(-4.0), "1e-4");
        assert_eq!(decade_label(-12.0), "1e-12");
        assert_eq!(decade_label(0.0), "1e0");
        assert_eq!(decade_label(1.0), "1e1");
        assert_eq!(decade_label(-2.5), "");
    }
}
