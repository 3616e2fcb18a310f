//! The global methods in the editor (SPEC.md 8): View › Method picks the
//! local model (the GPU modes), radiosity, or a traced method (see
//! `traced_view`). Radiosity is solved on a
//! background [`LatestJob`] whenever the lit scene changes, never for a
//! camera move; its solution is uploaded once and drawn by the GPU from any
//! camera. Until the solve for the current scene finishes, the last
//! solution stays on screen, marked as computing, with the progress, the
//! time so far, an estimate of the time left, and Cancel (Escape).

use std::sync::Arc;
use std::time::Duration;

use super::background::in_background;
use super::shared::Shared;
use crate::global::radiosity::{
    self, LuFactors, RadianceDisplay, Reuse, Settings, Solved, Solver, radiance_vertices,
};
use crate::jobs::{JobStatus, LatestJob};
use crate::scene::Scene;

pub use crate::scene::Method;

impl Method {
    pub fn tooltip(self) -> &'static str {
        match self {
            Self::Local => {
                "The local model: each surface lit by the lights alone (SPEC 3), no shadows, \
                 no light from other surfaces; ambient stands in for it"
            }
            Self::Radiosity => {
                "Radiosity: light exchanged between every pair of patches, (I - ρF) B = E, \
                 solved once for the scene and drawn from any camera. Lambertian only: \
                 specular, mirror and transmission are ignored"
            }
            Self::RayTracing => {
                "Whitted ray tracing: the local model at each hit with hard shadows from \
                 every light and soft ones from the emitting surfaces (direct light only), plus \
                 Km times the mirrored ray and Kt times the refracted one, to a depth limit; \
                 traced on the CPU for the camera as it is"
            }
            Self::PathTracing => {
                "Path tracing: the rendering equation estimated by random light paths from the \
                 eye, bouncing off every surface (soft shadows, color bleeding, caustics); the \
                 image refines pass by pass, with its sample count and standard error"
            }
            Self::PhotonMapping => {
                "Photon mapping: photons shot from the lights and stored where they land \
                 (View › Show photons), then read back at each camera hit for the light from \
                 other surfaces; direct light by light sampling. The maps are built once for \
                 the lit scene, not for each camera"
            }
        }
    }
}

/// What a solution was computed for: the scene with what cannot change
/// the solution set to defaults (the camera, the shading mode, the term
/// view, the encoding), the animation time, the settings, and the meshes.
type SolveKey = (Scene, f32, Settings, u64);

/// The scene as the solve sees it (and the photon maps).
pub fn lit_scene(scene: &Scene) -> Scene {
    let defaults = Scene::default();
    Scene {
        camera: defaults.camera,
        shading: defaults.shading,
        specular_model: defaults.specular_model,
        encoding: defaults.encoding,
        background: defaults.background,
        view: defaults.view,
        method: defaults.method,
        ..scene.clone()
    }
}

type Solution = Result<Arc<Solved>, String>;

/// What the patch-area setting gives, computed on the UI thread (passes
/// over the triangles), for the panel.
#[derive(Clone, Debug)]
struct PatchCount {
    key: (Scene, Option<f64>, u64),
    /// What the scene allows, or why it has no patches.
    result: Result<PatchBudget, String>,
}

#[derive(Clone, Debug)]
struct PatchBudget {
    /// The scene's surface, in square world units.
    area: f64,
    /// The smallest patch area within [`radiosity::MAX_PATCHES`], where
    /// the slider ends; `None`: the triangles alone are more.
    smallest: Option<f64>,
    /// The patches the setting gives, or why the solve refuses it.
    count: Result<usize, String>,
}

/// Radiosity's settings, background solve, and what the GPU shows of it.
#[derive(Default)]
pub struct RadiosityView {
    pub settings: Settings,
    pub display: RadianceDisplay,
    job: Option<LatestJob<SolveKey, Solution>>,
    /// The solution on the GPU, as the key it was solved for and its display.
    uploaded: Option<(SolveKey, RadianceDisplay)>,
    /// Counts uploads: a view drawn from an older one redraws.
    pub generation: u64,
    /// The key the user cancelled: not asked again until something changes.
    cancelled: Option<SolveKey>,
    patch_count: Option<PatchCount>,
    /// The newest solve that succeeded: a refused or failed one after it
    /// leaves it on screen and in the teaching views.
    solved: Option<Arc<Solved>>,
}

impl RadiosityView {
    /// Whether a solve is in flight.
    pub fn is_running(&mut self) -> bool {
        self.job.as_mut().is_some_and(LatestJob::is_running)
    }

    /// The newest solution that succeeded (for the current scene or not).
    pub fn latest(&mut self) -> Option<Arc<Solved>> {
        if let Some(Ok(solved)) = self
            .job
            .as_mut()
            .and_then(LatestJob::latest)
            .map(|f| &f.value)
            && self.solved.as_ref().is_none_or(|s| s.id != solved.id)
        {
            self.solved = Some(Arc::clone(solved));
        }
        self.solved.clone()
    }
}

impl RadiosityView {
    fn shown(&self, shared: &Shared) -> bool {
        (0..2).any(|slot| shared.slot_method(slot) == Method::Radiosity)
    }

    fn solve_key(&self, shared: &Shared) -> SolveKey {
        (
            lit_scene(&shared.scene),
            shared.time,
            self.settings,
            shared.mesh_generation,
        )
    }

    /// Asks for the solution of the scene as it is, takes in a finished
    /// one and uploads it. Runs every frame a radiosity view is shown.
    pub fn update(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        if !self.shown(shared) {
            return;
        }
        let key = self.solve_key(shared);
        let (Some(meshes), playing) = (shared.meshes.clone(), shared.playing) else {
            return;
        };
        let view = self;
        // What the last solve kept (F, the factors) serves the next where
        // the change leaves it valid: a light move is a back-substitution,
        // not a new solve.
        let previous = view.latest();
        let job = view.job.get_or_insert_with(|| {
            let ctx = ctx.clone();
            LatestJob::new("radiosity", move || ctx.request_repaint())
        });
        // While the lights orbit every frame is a new scene: ask only when
        // the worker is free, so that each solve finishes and is shown.
        if job.wants(&key) && view.cancelled.as_ref() != Some(&key) && !(playing && job.is_busy()) {
            let (scene, time, settings, _) = key.clone();
            job.request(key, move |progress| {
                let solved = in_background(|| {
                    let previous = previous.as_deref();
                    radiosity::solve_scene_after(
                        &scene, &meshes, time, settings, previous, progress,
                    )
                });
                match solved {
                    Ok(Some(solved)) => Some(Ok(Arc::new(solved))),
                    Ok(None) => None,
                    Err(error) => Some(Err(error.to_string())),
                }
            });
        }
        let display = view.display;
        let Some(finished) = job.latest() else {
            return;
        };
        let wanted = (finished.key.clone(), display);
        if view.uploaded.as_ref() == Some(&wanted) {
            return;
        }
        let vertices = match &finished.value {
            Ok(solved) => radiance_vertices(&solved.patches, &solved.solution.radiance, display),
            // A refused or failed solve leaves the last solution on screen;
            // the status over the viewport says why.
            Err(_) => return,
        };
        if let Some(renderer) = shared.renderer.as_mut() {
            renderer.set_radiance(&vertices);
            view.uploaded = Some(wanted);
            view.generation += 1;
        }
    }

    /// Stops the solve in flight; it is not asked again until the scene or
    /// the settings change.
    pub fn cancel(&mut self, shared: &Shared) {
        let key = self.solve_key(shared);
        if let Some(job) = self.job.as_mut() {
            job.cancel();
        }
        self.cancelled = Some(key);
    }

    /// Whether the radiosity view is on the GPU for the current scene (for
    /// any scene while playing, when none is current for long), or not shown.
    pub fn ready(&self, shared: &Shared) -> bool {
        if !self.shown(shared) {
            return true;
        }
        let key = self.solve_key(shared);
        self.uploaded
            .as_ref()
            .is_some_and(|(k, _)| shared.playing || *k == key)
    }

    /// The solve's state over the viewport's top left corner: progress,
    /// time so far and left, Cancel; or the error that stopped it.
    /// The status bar's words for radiosity: solving, or what is shown.
    pub fn state(&mut self, shared: &Shared) -> String {
        let name = Method::Radiosity.name();
        let wanted = self.solve_key(shared);
        let Some(job) = self.job.as_mut() else {
            return format!("{name} · waiting");
        };
        if let JobStatus::Running { fraction, .. } = job.status() {
            return format!("{name} · solving {:.0} %", fraction.unwrap_or(0.0) * 100.0);
        }
        match job.latest() {
            Some(finished) if finished.key != wanted => format!("{name} · waiting"),
            Some(finished) => match &finished.value {
                Ok(solved) => format!("{name} · {} patches · solved", solved.patches.len()),
                Err(_) => format!("{name} · refused: see Global illumination"),
            },
            None => format!("{name} · waiting"),
        }
    }

    pub fn status(&mut self, shared: &Shared, ui: &egui::Ui, rect: egui::Rect) {
        let ctx = ui.ctx().clone();
        let cancelled = self.cancelled.as_ref() == Some(&self.solve_key(shared));
        let Some(job) = self.job.as_mut() else {
            return;
        };
        let status = job.status();
        let error = job.latest().and_then(|f| f.value.as_ref().err().cloned());
        let stale = job.latest().is_some();
        let (mut cancel, mut restart) = (false, false);
        let running = matches!(status, JobStatus::Running { .. });
        let escape = running && shared.free_escape();
        // Solved, or solving too briefly for a box: the image says it all.
        let quiet = if running {
            !status.is_lasting()
        } else {
            !cancelled && error.is_none()
        };
        if quiet {
            if escape {
                self.cancel(shared);
            }
            return;
        }
        egui::Area::new(egui::Id::unique("radiosity status"))
            .order(egui::Order::Foreground)
            .fixed_pos(rect.left_top() + egui::vec2(8.0, 28.0))
            .show(&ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.set_max_width(rect.width().min(420.0) - 16.0);
                    match status {
                        JobStatus::Running { fraction, elapsed } => {
                            let fraction = fraction.unwrap_or(0.0);
                            let text = format!(
                                "Radiosity {:.0} % · {} · {}",
                                fraction * 100.0,
                                seconds(elapsed),
                                time_left(fraction, elapsed)
                            );
                            ui.add(egui::ProgressBar::new(fraction).text(text))
                                .on_hover_text(
                                    "Form factors (one step a patch), then the solve. \
                                     Until it ends the last solution is shown",
                                );
                            ui.horizontal(|ui| {
                                if stale {
                                    ui.weak("showing the last solution");
                                }
                                cancel |= ui
                                    .button("Cancel")
                                    .on_hover_text("Stop the solve (Escape)")
                                    .clicked();
                            });
                        }
                        JobStatus::Idle if cancelled => {
                            ui.horizontal(|ui| {
                                ui.label("Radiosity cancelled");
                                restart = ui.button("Solve").clicked();
                            });
                        }
                        JobStatus::Idle => {
                            let error = error.as_deref().unwrap_or_default();
                            ui.colored_label(ui.visuals().error_fg_color, error);
                        }
                    }
                });
            });
        if cancel || escape {
            self.cancel(shared);
        }
        if restart {
            self.cancelled = None;
            ctx.request_repaint();
        }
    }

    /// What the scene allows and the patch count of the current settings.
    fn patch_count(&mut self, shared: &Shared) -> Result<PatchBudget, String> {
        let setting = self.settings.max_patch_area;
        let key = (lit_scene(&shared.scene), setting, shared.mesh_generation);
        if let Some(count) = &self.patch_count
            && count.key == key
        {
            return count.result.clone();
        }
        // The range's end depends on the geometry only: kept across settings.
        let smallest = self.patch_count.as_ref().and_then(|old| {
            let (scene, _, generation) = &old.key;
            let same = *scene == key.0 && *generation == key.2;
            same.then(|| old.result.as_ref().ok().map(|b| b.smallest))
                .flatten()
        });
        let result = match &shared.meshes {
            None => Err("the scene's meshes did not build".to_owned()),
            Some(meshes) => radiosity::surfaces(&shared.scene, meshes)
                .map(|surfaces| {
                    let area: f64 = surfaces.iter().map(radiosity::Surface::area).sum();
                    let max = setting.unwrap_or(area / 1000.0);
                    PatchBudget {
                        area,
                        smallest: smallest.unwrap_or_else(|| {
                            radiosity::smallest_patch_area(&surfaces, radiosity::MAX_PATCHES)
                        }),
                        count: radiosity::patches(&surfaces, max)
                            .map(|p| p.len())
                            .map_err(|e| e.to_string()),
                    }
                })
                .map_err(|e| e.to_string()),
        };
        self.patch_count = Some(PatchCount {
            key,
            result: result.clone(),
        });
        result
    }

    pub fn panel(&mut self, shared: &Shared, ui: &mut egui::Ui) {
        let counted = self.patch_count(shared);
        let settings = &mut self.settings;
        match &counted {
            Ok(budget) => patch_area_ui(ui, settings, budget),
            Err(error) => {
                ui.colored_label(ui.visuals().error_fg_color, error);
            }
        }
        egui::ComboBox::from_label("Solver")
            .selected_text(settings.solver.name())
            .show_ui(ui, |ui| {
                for solver in Solver::ALL {
                    ui.selectable_value(&mut settings.solver, solver, solver.name())
                        .on_hover_text(solver_tooltip(solver));
                }
            })
            .response
            .on_hover_text("How (I - ρF) B = E is solved");
        ui.add(
            egui::Slider::new(&mut settings.tolerance, 1e-8..=1e-1)
                .logarithmic(true)
                .text("tolerance"),
        )
        .on_hover_text(
            "The iterative solvers stop when the largest residual |E - (I - ρF) B| is this \
             share of the brightest emission",
        );
        ui.add(
            egui::Slider::new(&mut settings.form_factors.point_levels, 0..=3)
                .text("points per patch (4^n)"),
        )
        .on_hover_text(
            "The form factor F_ij is integrated over 4^n stratified points of patch i, each \
             with the exact point-to-polygon factor to patch j",
        );
        ui.add(
            egui::Slider::new(&mut settings.form_factors.visibility_rays, 1..=16)
                .text("visibility rays per point"),
        )
        .on_hover_text(
            "Rays from each point towards patch j that decide how much of it is hidden; \
             more rays: softer, less noisy shadow edges",
        );
        ui.horizontal(|ui| {
            ui.label("Display");
            for (display, name, tip) in [
                (
                    RadianceDisplay::Flat,
                    "Per patch",
                    "Each patch in its own B, as solved",
                ),
                (
                    RadianceDisplay::Smooth,
                    "Per vertex",
                    "Each corner the area-weighted mean of the patches around it, interpolated",
                ),
            ] {
                ui.selectable_value(&mut self.display, display, name)
                    .on_hover_text(tip);
            }
        });
        if let Some(solved) = self.latest() {
            let last = solved.solution.history.last();
            let form_factors = match solved.reuse {
                Reuse::Nothing => format!(
                    "form factors {:.2} s ({} rays)",
                    solved.form_factor_seconds, solved.factors.rays
                ),
                _ => "form factors kept".to_owned(),
            };
            ui.label(format!(
                "Last solve: {} patches, {form_factors}, {} {:.2} s to residual {:.1e}",
                solved.patches.len(),
                self.settings.solver.name(),
                solved.solve_seconds,
                last.map_or(f64::NAN, |p| p.residual),
            ));
            ui.label(format!(
                "Last change: {}, {}",
                solved.reuse.describe(),
                duration(solved.seconds)
            ))
            .on_hover_text(
                "(I − ρF) depends on the geometry and the reflectances, not on the lights: a \
                 light or emission change keeps F and the LU factors and solves only the new \
                 E, a reflectance change keeps F, a geometry change redoes everything",
            );
            let (f, lu) = solved.kept_bytes();
            let mib = |bytes: usize| bytes as f64 / f64::from(1 << 20);
            let kept = match (lu, self.settings.solver) {
                (0, Solver::Lu) => format!(
                    "Kept for the next change: F {:.0} MiB and the solution (the LU factors, \
                     {:.0} MiB, pass the {} MiB budget: a change of light sweeps Gauss-Seidel \
                     from the last solution)",
                    mib(f),
                    mib(LuFactors::bytes_for(&solved.patches)),
                    self.settings.kept_factor_bytes >> 20
                ),
                (0, _) => format!(
                    "Kept for the next change: F {:.0} MiB and the solution",
                    mib(f)
                ),
                (lu, _) => format!(
                    "Kept for the next change: F {:.0} MiB, LU factors {:.0} MiB",
                    mib(f),
                    mib(lu)
                ),
            };
            ui.weak(kept);
            for warning in &solved.warnings {
                ui.colored_label(ui.visuals().warn_fg_color, warning);
            }
        }
        ui.weak("Radiosity is Lambertian: Ks, mirror and transmission are ignored.");
    }
}

/// The patch-area slider, which ends where the patches reach the budget;
/// the patch count and the memory the setting will cost, before a solve.
fn patch_area_ui(ui: &mut egui::Ui, settings: &mut Settings, budget: &PatchBudget) {
    let auto = budget.area / 1000.0;
    let largest = budget.area / 10.0;
    let smallest = budget.smallest.unwrap_or(largest).min(largest);
    let mut max_area = settings.max_patch_area.unwrap_or(auto);
    ui.horizontal(|ui| {
        let slider = egui::Slider::new(&mut max_area, smallest..=largest)
            .logarithmic(true)
            // Three significant digits: neighbouring positions that give
            // other patch counts read differently.
            .custom_formatter(|v, _| significant(v, 3))
            // A typed value applies on Enter or when the field loses
            // focus, not at its first keystroke.
            .update_while_editing(false)
            .text("max patch area (m²)");
        if ui
            .add(slider)
            .on_hover_text(format!(
                "Triangles are cut in half along their longest edge until none is larger than \
                 this. Smaller: more patches, finer shadows and bleeding, and n² form factors \
                 to compute. The range ends at {}, where the patches reach the budget of {}",
                significant(smallest, 3),
                grouped(radiosity::MAX_PATCHES)
            ))
            .changed()
        {
            settings.max_patch_area = Some(max_area);
        }
        if ui
            .add_enabled(settings.max_patch_area.is_some(), egui::Button::new("Auto"))
            .on_hover_text("A thousandth of the scene's surface")
            .clicked()
        {
            settings.max_patch_area = None;
        }
    });
    match &budget.count {
        Ok(count) => {
            let n = *count as f64;
            let matrix = n * n * 4.0;
            let lu = n * n * 8.0;
            let budget_bytes = settings.kept_factor_bytes as f64;
            let kept = if 3.0 * lu <= budget_bytes {
                "kept"
            } else if lu <= budget_bytes {
                "kept where they fit"
            } else {
                "freed once solved"
            };
            let cost = match settings.solver {
                Solver::Lu => format!(
                    "F {} kept, LU {} a channel, {kept}",
                    mebibytes(matrix),
                    mebibytes(lu)
                ),
                _ => format!("F {} kept", mebibytes(matrix)),
            };
            ui.label(format!(
                "{} patches, {:.2} m² of surface · {cost}",
                grouped(*count),
                budget.area
            ))
            .on_hover_text(format!(
                "The form-factor matrix holds {count}² values in f32, kept with the solution \
                 for the teaching views and the next change; the LU factors of (I − ρF), n² \
                 values in f64 for each group of channels whose reflectances differ, are kept \
                 too while they fit {} MiB, so that a light change is a back-substitution. The \
                 iterative solvers need only vectors beside F",
                settings.kept_factor_bytes >> 20
            ));
        }
        Err(refused) => {
            ui.colored_label(
                ui.visuals().error_fg_color,
                format!("{refused}: the last solution stays on screen"),
            );
        }
    }
}

/// `v` to `digits` significant digits, without an exponent.
fn significant(v: f64, digits: i32) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let decimals = (digits - 1 - v.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// `n` with its thousands apart: 7,232.
fn grouped(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Bytes in MiB (GiB from 1 GiB), for the panel.
fn mebibytes(bytes: f64) -> String {
    let mib = bytes / f64::from(1u32 << 20);
    if mib >= 1024.0 {
        format!("{:.1} GiB", mib / 1024.0)
    } else {
        format!("{mib:.0} MiB")
    }
}

fn solver_tooltip(solver: Solver) -> &'static str {
    match solver {
        Solver::Lu => "LU with partial pivoting of the full matrix: exact up to rounding, n³",
        Solver::Jacobi => "Every B_i from the previous sweep's B: B = E + ρ F B, repeated",
        Solver::GaussSeidel => "Like Jacobi, but each B_i uses the values already updated",
        Solver::Progressive => {
            "Shooting: the patch with the most unshot power sends it to all others"
        }
    }
}

fn seconds(d: Duration) -> String {
    format!("{:.1} s", d.as_secs_f64())
}

/// "about N s left" from the share done so far.
fn time_left(fraction: f32, elapsed: Duration) -> String {
    if fraction < 0.02 {
        return "estimating the time left".to_owned();
    }
    let left = elapsed.as_secs_f64() * f64::from((1.0 - fraction) / fraction);
    format!("about {left:.0} s left")
}

/// A time as the panel shows it: milliseconds below a second.
fn duration(seconds: f64) -> String {
    if seconds < 1.0 {
        format!("{:.0} ms", seconds * 1e3)
    } else {
        format!("{seconds:.2} s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patch_areas_read_apart_and_counts_group_their_thousands() {
        // One slider pixel apart, 8,194 and 7,232 patches: once both "0.0003".
        assert_eq!(significant(0.000243, 3), "0.000243");
        assert_eq!(significant(0.0003, 3), "0.000300");
        assert_eq!(significant(0.337, 3), "0.337");
        assert_eq!(grouped(7232), "7,232");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1_000_000), "1,000,000");
        assert_eq!(mebibytes(7232.0 * 7232.0 * 8.0), "399 MiB");
    }
}
