//! The radiosity part of `shadelab bench` (issue 12 §5): the Cornell box at
//! patch counts from about 100 to 4,000; per count the form factors' time,
//! each solver's time to a residual of 1e-4, the memory, the ray caster's
//! speed, and the error of the image against the finest count's, the
//! converged reference. Needs no GPU.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use crate::geometry::PixelRays;
use crate::global::caster::Caster;
use crate::global::radiosity::{self, Patch, Settings, Solver};
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::metrics::{self, ErrorMetrics, Mask};
use crate::scene::Scene;

/// The patch counts aimed at (halving triangles gives about these).
pub const PATCH_COUNTS: [usize; 6] = [100, 250, 500, 1000, 2000, 4000];
/// `--quick`: a few seconds even in a debug build.
pub const QUICK_PATCH_COUNTS: [usize; 3] = [100, 200, 400];
/// The residual each solver runs to (see [`radiosity::residual`]).
pub const TOLERANCE: f64 = 1e-4;
/// Shadow rays cast for the caster's own speed, per case.
const CASTER_RAYS: usize = 400_000;

/// One solver's run to [`TOLERANCE`].
#[derive(Clone, Copy, Debug)]
pub struct SolverRun {
    pub solver: Solver,
    /// Wall time to the tolerance, residuals included; `None`: not reached.
    pub seconds: Option<f64>,
    pub sweeps: usize,
}

/// What one patch count measured, before its image is compared.
#[derive(Clone, Debug)]
pub struct Run {
    pub patches: usize,
    /// The largest patch, m².
    pub patch_area: f64,
    /// Caster, direct light and form factors.
    pub form_factor_seconds: f64,
    pub visibility_rays: u64,
    /// In [`Solver::ALL`]'s order.
    pub solvers: Vec<SolverRun>,
    /// The form-factor matrix (f32).
    pub matrix_bytes: u64,
    /// The most resident memory above what the process held before the
    /// case (Linux's `VmHWM`, reset per case); `None` elsewhere.
    pub peak_bytes: Option<u64>,
    /// Any-hit rays between patch centroids, on every thread.
    pub shadow_rays_per_second: f64,
    /// The image's nearest-hit rays, one a pixel, on every thread.
    pub primary_rays_per_second: f64,
}

/// One patch count.
#[derive(Clone, Debug)]
pub struct Case {
    pub run: Run,
    /// Of the LU solution's image against the finest count's.
    pub error: ErrorMetrics,
}

/// The largest patch area whose subdivision of `scene` comes closest to
/// `count` patches (the count halves in steps, so only about).
pub fn area_for(scene: &Scene, meshes: &SceneMeshes, count: usize) -> Result<(f64, usize), String> {
    let surfaces = radiosity::surfaces(scene, meshes).map_err(|e| e.to_string())?;
    let count_at = |area: f64| radiosity::patches(&surfaces, area).map_or(usize::MAX, |p| p.len());
    // `hi` gives at most `count` patches, a hair less than it more.
    let hi = radiosity::smallest_patch_area(&surfaces, count)
        .ok_or_else(|| format!("the scene has more than {count} triangles"))?;
    let lo = hi / (1.0 + 1e-8);
    let (above, below) = (count_at(lo), count_at(hi));
    Ok(if above.abs_diff(count) < below.abs_diff(count) {
        (lo, above)
    } else {
        (hi, below)
    })
}

/// Resident memory now and at its peak since the last reset, in bytes.
fn memory() -> Option<(u64, u64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map(|kb| kb * 1024)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// Resets the peak that [`memory`] reads (Linux: `echo 5 > clear_refs`).
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Any-hit rays from patch centroids to others', pairs spread by a
/// multiplicative hash, facing pairs only (the form factors' workload);
/// rays per second on every thread.
fn shadow_rays_per_second(patches: &[Patch], caster: &Caster) -> f64 {
    let n = patches.len();
    let started = Instant::now();
    let cast: usize = (0..CASTER_RAYS)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % n, (k.wrapping_mul(2_654_435_761) >> 7) % n);
            let (a, b) = (&patches[i], &patches[j]);
            let dir = b.centroid - a.centroid;
            if i == j || a.normal.dot(dir) <= 0.0 || b.normal.dot(dir) >= 0.0 {
                return 0;
            }
            let origin = a.centroid + a.normal * 1e-5;
            // The result is not wanted, only the work.
            std::hint::black_box(caster.occluded(origin.as_vec3(), dir.as_vec3(), 0.9999));
            1
        })
        .sum();
    cast as f64 / started.elapsed().as_secs_f64()
}

/// The sweep over `counts` (ascending: the last is the reference), images
/// `size × size`.
pub fn sweep(
    scene: &Scene,
    meshes: &SceneMeshes,
    counts: &[usize],
    size: u32,
) -> Result<Vec<Case>, String> {
    let rays = PixelRays::new(&scene.camera, size, size);
    let mut runs = Vec::new();
    let mut images = Vec::new();
    for &count in counts {
        let (area, _) = area_for(scene, meshes, count)?;
        let before = memory().filter(|_| reset_peak());
        let settings = Settings {
            max_patch_area: Some(area),
            solver: Solver::Lu,
            tolerance: TOLERANCE,
            ..Settings::default()
        };
        let solved = radiosity::solve_scene(scene, meshes, 0.0, settings, &Progress::default())
            .map_err(|e| e.to_string())?
            .ok_or("the solve was cancelled")?;
        let mut solvers = Vec::new();
        for solver in Solver::ALL {
            let solution = if solver == Solver::Lu {
                solved.solution.clone()
            } else {
                radiosity::solve(
                    &solved.patches,
                    &solved.factors,
                    solver,
                    TOLERANCE,
                    settings.max_iterations,
                    &Progress::default(),
                )
            };
            let last = solution.history.last();
            solvers.push(SolverRun {
                solver,
                seconds: last.filter(|p| p.residual <= TOLERANCE).map(|p| p.seconds),
                sweeps: last.map_or(0, |p| p.iteration),
            });
        }
        let peak_bytes = before.and_then(|(rss, _)| Some(memory()?.1.saturating_sub(rss)));
        let started = Instant::now();
        let image = radiosity::image(
            &solved.patches,
            &solved.caster,
            &solved.solution.radiance,
            &rays,
            scene.background.as_dvec3(),
        );
        let primary_rays_per_second = image.len() as f64 / started.elapsed().as_secs_f64();
        images.push(radiosity::encoded(&image, scene.encoding));
        let n = solved.patches.len();
        runs.push(Run {
            patches: n,
            patch_area: area,
            form_factor_seconds: solved.form_factor_seconds,
            visibility_rays: solved.factors.rays,
            solvers,
            matrix_bytes: (n * n * std::mem::size_of::<f32>()) as u64,
            peak_bytes,
            shadow_rays_per_second: shadow_rays_per_second(&solved.patches, &solved.caster),
            primary_rays_per_second,
        });
    }
    let reference = images.last().ok_or("no patch counts")?;
    let mask = Mask::all(size, size);
    Ok(runs
        .into_iter()
        .zip(&images)
        .map(|(run, image)| Case {
            run,
            error: metrics::compare(image, reference, &mask),
        })
        .collect())
}

const CSV_HEADER: &str = "patches,max_patch_area_m2,form_factor_s,visibility_rays,\
lu_s,jacobi_s,jacobi_sweeps,gauss_seidel_s,gauss_seidel_sweeps,progressive_s,progressive_sweeps,\
matrix_bytes,peak_bytes,shadow_rays_per_s,primary_rays_per_s,rmse,psnr_db,mean_abs,flip";

fn seconds(run: &SolverRun) -> String {
    run.seconds.map_or(String::new(), |s| format!("{s:.4}"))
}

pub fn csv(cases: &[Case]) -> String {
    let mut out = format!("{CSV_HEADER}\n");
    for Case { run: c, error } in cases {
        let [lu, jacobi, gauss_seidel, progressive] = [0, 1, 2, 3].map(|k| &c.solvers[k]);
        out.push_str(&format!(
            "{},{:.6e},{:.4},{},{},{},{},{},{},{},{},{},{},{:.0},{:.0},{:.6e},{:.3},{:.6e},{:.6}\n",
            c.patches,
            c.patch_area,
            c.form_factor_seconds,
            c.visibility_rays,
            seconds(lu),
            seconds(jacobi),
            jacobi.sweeps,
            seconds(gauss_seidel),
            gauss_seidel.sweeps,
            seconds(progressive),
            progressive.sweeps,
            c.matrix_bytes,
            c.peak_bytes.map_or(String::new(), |b| b.to_string()),
            c.shadow_rays_per_second,
            c.primary_rays_per_second,
            error.rmse,
            error.psnr,
            error.mean_abs,
            error.flip,
        ));
    }
    out
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// The report's table.
pub fn table(cases: &[Case]) -> String {
    let mut out = String::from(
        "| patches | form factors s | LU s | Jacobi s (sweeps) | Gauss-Seidel s (sweeps) | \
         progressive s (sweeps) | matrix MiB | peak MiB | shadow Mrays/s | RMSE | PSNR dB | FLIP |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for Case { run: c, error } in cases {
        let cell = |run: &SolverRun| match run.seconds {
            Some(s) if run.solver == Solver::Lu => format!("{s:.2}"),
            Some(s) => format!("{s:.2} ({})", run.sweeps),
            None => format!("— ({})", run.sweeps),
        };
        let solvers: Vec<String> = c.solvers.iter().map(cell).collect();
        out.push_str(&format!(
            "| {} | {:.2} | {} | {:.1} | {} | {:.1} | {:.5} | {} | {:.4} |\n",
            c.patches,
            c.form_factor_seconds,
            solvers.join(" | "),
            mib(c.matrix_bytes),
            c.peak_bytes
                .map_or("—".into(), |b| format!("{:.0}", mib(b))),
            c.shadow_rays_per_second / 1e6,
            error.rmse,
            if error.psnr.is_finite() {
                format!("{:.1}", error.psnr)
            } else {
                "(reference)".into()
            },
            error.flip
        ));
    }
    out
}

/// The time plot's series: the form factors', then each solver's, per
/// patch count.
fn time_series(cases: &[Case]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut series = vec![(
        "form factors".into(),
        (cases.iter())
            .map(|c| (c.run.patches as f64, c.run.form_factor_seconds))
            .collect(),
    )];
    for (k, solver) in Solver::ALL.iter().enumerate() {
        series.push((
            format!("{} to {TOLERANCE:.0e}", solver.name()),
            (cases.iter())
                .filter_map(|c| Some((c.run.patches as f64, c.run.solvers[k].seconds?)))
                .collect(),
        ));
    }
    series
}

/// Two panels against the patch count (log-log): each step's time, and
/// the image's error against the reference.
pub fn plot(cases: &[Case], path: &Path) -> Result<(), String> {
    use plotters::prelude::*;

    super::report::save_plot(
        path,
        (1600u32, 700u32),
        "Radiosity on the Cornell box against the patch count",
        |root| {
            let err = |e: DrawingAreaErrorKind<_>| e.to_string();
            let panels = root.split_evenly((1, 2));
            let counts = || cases.iter().map(|c| c.run.patches as f64);
            let x = (counts().fold(f64::INFINITY, f64::min) / 1.3)
                ..(counts().fold(0.0, f64::max) * 1.3);

            let colors = [
                RGBColor(0, 0, 0),
                RGBColor(230, 120, 20),
                RGBColor(30, 110, 200),
                RGBColor(30, 160, 70),
                RGBColor(170, 40, 160),
            ];
            let series = time_series(cases);
            let times: Vec<f64> = series
                .iter()
                .flat_map(|(_, s)| s.iter().map(|p| p.1.max(1e-4)))
                .collect();
            let y = (times.iter().copied().fold(f64::INFINITY, f64::min) / 1.5)
                ..(times.iter().copied().fold(0.0, f64::max) * 1.5);
            let mut chart = ChartBuilder::on(&panels[0])
                .caption("time (s)", ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x.clone().log_scale(), y.log_scale())
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("patches")
                .x_labels(6)
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("seconds")
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .light_line_style(WHITE)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(err)?;
            for ((label, points), color) in series.iter().zip(colors) {
                let shown: Vec<(f64, f64)> =
                    points.iter().map(|&(n, t)| (n, t.max(1e-4))).collect();
                chart
                    .draw_series(LineSeries::new(shown.clone(), color.stroke_width(2)))
                    .map_err(err)?
                    .label(label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                    });
                chart
                    .draw_series(shown.iter().map(|&p| Circle::new(p, 4, color.filled())))
                    .map_err(err)?;
            }
            super::report::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;

            // The reference has no error: the panel shows the others.
            let errors: Vec<(f64, f64)> = cases
                .iter()
                .filter(|c| c.error.rmse > 0.0)
                .map(|c| (c.run.patches as f64, c.error.rmse))
                .collect();
            let y = (errors.iter().map(|e| e.1).fold(f64::INFINITY, f64::min) / 1.5).max(1e-6)
                ..(errors.iter().map(|e| e.1).fold(0.0, f64::max) * 1.5).max(1e-5);
            let mut chart = ChartBuilder::on(&panels[1])
                .caption(
                    "image RMSE against the finest count (LU)",
                    ("sans-serif", 20),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x.log_scale(), y.log_scale())
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("patches")
                .x_labels(6)
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("RMSE (encoded, 1 = full scale)")
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .light_line_style(WHITE)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(err)?;
            let color = colors[2];
            chart
                .draw_series(LineSeries::new(errors.clone(), color.stroke_width(2)))
                .map_err(err)?;
            chart
                .draw_series(errors.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(err)?;
            Ok(())
        },
    )
}
/// What each kind of change costs radiosity at one patch count (issue 20):
/// a full solve, a re-solve after the lights move (the animation's next
/// thirtieth of a second), after a reflectance changes, and what a solve
/// keeps for the next.
#[derive(Clone, Debug)]
pub struct ReuseRow {
    pub patches: usize,
    pub full_seconds: f64,
    pub light_seconds: f64,
    pub reflectance_seconds: f64,
    /// F (f32) and the LU factors (f64) kept.
    pub kept_bytes: (usize, usize),
}

/// [`ReuseRow`]s of `scene` at `counts` patches, by LU.
pub fn reuse(
    scene: &Scene,
    meshes: &SceneMeshes,
    counts: &[usize],
) -> Result<Vec<ReuseRow>, String> {
    let mut rows = Vec::new();
    for &count in counts {
        let (area, _) = area_for(scene, meshes, count)?;
        let settings = Settings {
            max_patch_area: Some(area),
            ..Settings::default()
        };
        let solve = |scene: &Scene, time: f32, previous: Option<&radiosity::Solved>| {
            radiosity::solve_scene_after(
                scene,
                meshes,
                time,
                settings,
                previous,
                &Progress::default(),
            )
            .map_err(|e| e.to_string())?
            .ok_or_else(|| "the solve was cancelled".to_owned())
        };
        let full = solve(scene, 0.0, None)?;
        let moved = solve(scene, 1.0 / 30.0, Some(&full))?;
        let mut repainted = scene.clone();
        for object in &mut repainted.objects {
            object.material.diffuse *= 0.9;
        }
        let recoloured = solve(&repainted, 0.0, Some(&full))?;
        rows.push(ReuseRow {
            patches: full.patches.len(),
            full_seconds: full.seconds,
            light_seconds: moved.seconds,
            reflectance_seconds: recoloured.seconds,
            kept_bytes: full.kept_bytes(),
        });
    }
    Ok(rows)
}

/// The rows as Markdown, the re-solves also as a share of the full solve.
pub fn reuse_table(rows: &[ReuseRow]) -> String {
    let mut out = String::from(
        "| patches | full solve s | light moved s (share) | reflectance changed s (share) | \
         kept: F MiB + LU MiB |\n| --- | --- | --- | --- | --- |\n",
    );
    for row in rows {
        let share = |s: f64| 100.0 * s / row.full_seconds.max(1e-9);
        out.push_str(&format!(
            "| {} | {:.3} | {:.3} ({:.1} %) | {:.3} ({:.0} %) | {:.0} + {:.0} |\n",
            row.patches,
            row.full_seconds,
            row.light_seconds,
            share(row.light_seconds),
            row.reflectance_seconds,
            share(row.reflectance_seconds),
            mib(row.kept_bytes.0 as u64),
            mib(row.kept_bytes.1 as u64),
        ));
    }
    out
}
