//! `shadelab bench`: frame times of the GPU renderer per shading mode, and
//! the CPU reference's time, measured side by side in one run.

use std::time::{Duration, Instant};

use crate::mesh::SceneMeshes;
use crate::reference;
use crate::render::{Renderer, TargetFormat};
use crate::scene::{Scene, ShadingMode};

/// Median and 95th percentile of a set of timings.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub median: Duration,
    pub p95: Duration,
}

impl Timing {
    pub fn of(mut samples: Vec<Duration>) -> Self {
        samples.sort_unstable();
        let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
        Self {
            median: at(0.5),
            p95: at(0.95),
        }
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Times `frames` renders (submit and wait) after `warmup` unmeasured ones.
pub fn gpu_frame_time(
    renderer: &mut Renderer,
    scene: &Scene,
    meshes: &SceneMeshes,
    size: [u32; 2],
    warmup: usize,
    frames: usize,
) -> Result<Timing, String> {
    let target = renderer
        .create_target(size[0], size[1], TargetFormat::Rgba8)
        .map_err(|e| e.to_string())?;
    let mut samples = Vec::with_capacity(frames);
    for i in 0..warmup + frames {
        let started = Instant::now();
        renderer
            .render(scene, meshes, i as f32 * 0.01, &target)
            .and_then(|()| renderer.wait_idle())
            .map_err(|e| e.to_string())?;
        if i >= warmup {
            samples.push(started.elapsed());
        }
    }
    Ok(Timing::of(samples))
}

/// Runs the benchmark and returns its report as Markdown.
pub fn run(quick: bool) -> Result<String, String> {
    let (warmup, frames, cpu_runs) = if quick { (3, 15, 3) } else { (5, 30, 7) };
    let scene = Scene::default();
    let meshes = SceneMeshes::build(&scene).map_err(|e| e.to_string())?;
    let mut renderer = Renderer::new_headless().map_err(|e| e.to_string())?;
    let mut out = String::new();
    out.push_str(&format!(
        "machine: {} cores, {}\nadapter: {}\n\n",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        std::env::consts::ARCH,
        renderer.adapter_description()
    ));
    out.push_str(&format!(
        "Default scene ({} triangles, 2 point lights), GPU frame time at 1280×720, \
         submit-and-wait wall time, {frames} frames after {warmup} warm-up:\n\n",
        meshes.triangle_count()
    ));
    out.push_str("| shading | median ms | p95 ms |\n| --- | --- | --- |\n");
    for shading in ShadingMode::ALL {
        let scene = Scene {
            shading,
            ..scene.clone()
        };
        let t = gpu_frame_time(&mut renderer, &scene, &meshes, [1280, 720], warmup, frames)?;
        out.push_str(&format!(
            "| {shading:?} | {:.2} | {:.2} |\n",
            ms(t.median),
            ms(t.p95)
        ));
    }
    out.push_str(&format!(
        "\nCPU reference, default scene at 512×512, {cpu_runs} runs on {} threads:\n\n\
         | shading | median ms | p95 ms |\n| --- | --- | --- |\n",
        rayon::current_num_threads()
    ));
    for shading in ShadingMode::ALL {
        let scene = Scene {
            shading,
            ..scene.clone()
        };
        let mut samples = Vec::with_capacity(cpu_runs);
        for _ in 0..cpu_runs {
            let started = Instant::now();
            reference::render(&scene, &meshes, 0.0, 512, 512).map_err(|e| e.to_string())?;
            samples.push(started.elapsed());
        }
        let t = Timing::of(samples);
        out.push_str(&format!(
            "| {shading:?} | {:.1} | {:.1} |\n",
            ms(t.median),
            ms(t.p95)
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_pick_the_right_samples() {
        let samples: Vec<Duration> = (1..=20).rev().map(Duration::from_millis).collect();
        let t = Timing::of(samples);
        assert_eq!(t.median, Duration::from_millis(11));
        assert_eq!(t.p95, Duration::from_millis(19));
    }
}
