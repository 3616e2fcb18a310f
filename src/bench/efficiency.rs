//! `shadelab bench --efficiency [--baseline BINARY]` (issue 19): the path
//! tracer's efficiency `1 / (MSE × time)` on the Cornell box at 256×256 and
//! 256 samples a pixel, per sampler, and, given another build's binary,
//! that build's beside it, measured in one run.
//!
//! Every contender is a whole `render` process (start-up, scene, world,
//! tracing and writing the EXR: what a user waits for), timed by the wall
//! clock, run in turn round after round so that the machine's load falls on
//! all alike. Each round has its own seed, so the rounds' errors are
//! independent. The error is the relative RMSE of the EXR's linear
//! radiance against a converged reference (path tracing with independent
//! numbers, whose variance estimate is exact, taken off the error), over
//! the interior pixels of [`super::global::interior`].

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use glam::DVec3;

use super::global::{Point, SamplerCase, shading_share};
use super::report::machine;
use crate::global::sampler::SamplerKind;

/// The measured case and how hard to measure it.
pub struct Plan {
    pub case: SamplerCase,
    pub rounds: u32,
}

impl Plan {
    pub fn new(quick: bool) -> Self {
        Self {
            case: SamplerCase::new(quick),
            rounds: if quick { 2 } else { 3 },
        }
    }
}

/// One program rendering the case.
struct Contender {
    label: String,
    program: PathBuf,
    /// `--sampler`, for builds that have it.
    sampler: Option<SamplerKind>,
    seconds: Vec<f64>,
    /// Each round's error, whole and per object.
    points: Vec<Point>,
}

impl Contender {
    fn new(label: String, program: &Path, sampler: Option<SamplerKind>) -> Self {
        Self {
            label,
            program: program.to_owned(),
            sampler,
            seconds: Vec::new(),
            points: Vec::new(),
        }
    }

    fn median_seconds(&self) -> f64 {
        let mut s = self.seconds.clone();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    }

    /// The mean over the rounds of the relative MSE.
    fn mse(&self) -> f64 {
        self.points.iter().map(|p| p.error * p.error).sum::<f64>() / self.points.len() as f64
    }

    /// Per object, the root of the mean over the rounds of the squared
    /// relative RMSE.
    fn per_object(&self) -> Vec<f64> {
        let objects = self.points[0].per_object.len();
        (0..objects)
            .map(|o| {
                let squares: f64 = self.points.iter().map(|p| p.per_object[o].powi(2)).sum();
                (squares / self.points.len() as f64).sqrt()
            })
            .collect()
    }

    fn efficiency(&self) -> f64 {
        1.0 / (self.mse() * self.median_seconds())
    }
}

/// The built-in Cornell box's name, as `render --preset` takes it.
const SCENE: &str = "cornell-box";

/// Runs the comparison and returns its report as Markdown (also written to
/// `out/efficiency.md`).
pub fn run(quick: bool, baseline: Option<&Path>, out: &Path) -> Result<String, String> {
    let plan = Plan::new(quick);
    let case = &plan.case;
    let (scene, meshes) = super::rays::cornell_box()?;
    let size = case.dimensions();
    let subject = case.subject(&scene, &meshes)?;
    let this = std::env::current_exe().map_err(|e| format!("this program's path: {e}"))?;
    let baseline = baseline.map(|p| Contender::new(format!("baseline ({})", p.display()), p, None));
    let mut contenders: Vec<Contender> = baseline.into_iter().collect();
    for sampler in SamplerKind::ALL {
        let label = format!("this build, {}", sampler.name());
        contenders.push(Contender::new(label, &this, Some(sampler)));
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let exr = out.join("efficiency-render.exr");
    for round in 0..plan.rounds {
        for c in &mut contenders {
            let seconds = render(c, &plan, u64::from(round), out, &exr)?;
            let pixels = read_exr(&exr, size)?;
            c.seconds.push(seconds);
            c.points
                .push(subject.point(format!("round {round}"), seconds, &pixels));
        }
    }
    let mut report = format!(
        "## Path tracing's efficiency (bench --efficiency)\n\nmachine: {}\n\n\
         Cornell box {}×{}, {} samples a pixel, `render` as a whole process, {} rounds \
         (a seed each), against path tracing at {} samples a pixel with independent \
         numbers; interior pixels (no light, edges or creases).\n\n\
         | program | median time | relative RMSE (mean of rounds) | efficiency 1/(MSE·t) | \
         against the first |\n| --- | --- | --- | --- | --- |\n",
        machine(),
        case.size,
        case.size,
        case.spp,
        plan.rounds,
        case.reference_spp,
    );
    let first = contenders[0].efficiency();
    for c in &contenders {
        report.push_str(&format!(
            "| {} | {:.2} s | {:.2} % | {:.1} | {:.2}× |\n",
            c.label,
            c.median_seconds(),
            c.mse().sqrt() * 100.0,
            c.efficiency(),
            c.efficiency() / first,
        ));
    }
    let per_object: Vec<(String, Vec<f64>)> = (contenders.iter())
        .map(|c| (c.label.clone(), c.per_object()))
        .collect();
    report.push_str("\nPer object (relative RMSE, over the rounds):\n\n");
    report.push_str(&subject.per_object_table(&per_object));
    report.push_str(&shading_share(&scene, &meshes, size)?);
    let path = out.join("efficiency.md");
    std::fs::write(&path, &report).map_err(|e| format!("{}: {e}", path.display()))?;
    let _ = std::fs::remove_file(&exr);
    report.push_str(&format!("\nWrote {}.\n", path.display()));
    Ok(report)
}

/// Runs `c`'s program on the case with seed `round`, writing `exr`; the
/// wall time of the whole process.
fn render(c: &Contender, plan: &Plan, round: u64, out: &Path, exr: &Path) -> Result<f64, String> {
    let (size, spp) = (plan.case.size.to_string(), plan.case.spp.to_string());
    let mut command = Command::new(&c.program);
    command.args(["render", "--preset", SCENE, "--method", "path"]);
    command.args(["--width", &size, "--height", &size, "--spp", &spp]);
    command.args(["--seed", &(1000 + round).to_string()]);
    if let Some(sampler) = c.sampler {
        let name = match sampler {
            SamplerKind::Sobol => "sobol",
            SamplerKind::Independent => "independent",
        };
        command.args(["--sampler", name]);
    }
    command.arg("--out").arg(out.join("efficiency-render.png"));
    command.arg("--out-exr").arg(exr);
    let started = Instant::now();
    let output = (command.output()).map_err(|e| format!("{}: {e}", c.program.display()))?;
    let seconds = started.elapsed().as_secs_f64();
    if !output.status.success() {
        return Err(format!(
            "{} failed: {}",
            c.program.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        ));
    }
    let _ = std::fs::remove_file(out.join("efficiency-render.png"));
    Ok(seconds)
}

/// The linear radiance of an EXR of `size`.
fn read_exr(path: &Path, (w, h): (u32, u32)) -> Result<Vec<DVec3>, String> {
    let image = image::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let rgb = image.to_rgb32f();
    if rgb.dimensions() != (w, h) {
        return Err(format!(
            "{}: {:?}, not {w}×{h}",
            path.display(),
            rgb.dimensions()
        ));
    }
    Ok(rgb
        .pixels()
        .map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into()))
        .collect())
}
