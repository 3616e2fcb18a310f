//! What one light costs the local renderer (see README.md).

use std::time::Duration;

use shadelab::bench::sphere_scene;
use shadelab::mesh::SceneMeshes;
use shadelab::render::{Renderer, TargetFormat};
use shadelab::scene::{Scene, ShadingMode};

const SIZE: u32 = 256;
const RINGS: u32 = 64;
const LIGHTS: [usize; 5] = [0, 1, 2, 5, 16];
const WARM_UP: usize = 3;

/// Two timestamps around each frame, resolved and read back.
struct Clock {
    device: wgpu::Device,
    queue: wgpu::Queue,
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
}

impl Clock {
    fn stamp(&self, index: u32) {
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.write_timestamp(&self.queries, index);
        if index == 1 {
            encoder.resolve_query_set(&self.queries, 0..2, &self.resolve, 0);
            encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, 16);
        }
        self.queue.submit([encoder.finish()]);
    }

    fn read(&self) -> Duration {
        let (sender, receiver) = std::sync::mpsc::channel();
        self.readback
            .map_async(wgpu::MapMode::Read, .., move |r| drop(sender.send(r)));
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("the device answers");
        receiver.recv().expect("mapped").expect("mapped");
        let ticks: [u64; 2] = bytemuck::pod_read_unaligned(
            &self.readback.get_mapped_range(..).expect("mapped")[..16],
        );
        self.readback.unmap();
        let nanos =
            ticks[1].saturating_sub(ticks[0]) as f64 * f64::from(self.queue.get_timestamp_period());
        Duration::from_nanos(nanos as u64)
    }
}

/// Anonymous executable mappings: where a JIT keeps the code it compiled.
fn jit_mappings() -> usize {
    std::fs::read_to_string("/proc/self/maps")
        .unwrap_or_default()
        .lines()
        .filter(|l| {
            l.split_whitespace().nth(1) == Some("r-xp") && l.split_whitespace().count() == 5
        })
        .count()
}

fn main() {
    let frames: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(25);
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN),
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
        &instance, None,
    ))
    .expect("a wgpu adapter");
    let features =
        wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_features: features,
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .expect("a device with timestamp queries");
    let buffer = |usage| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: 16,
            usage,
            mapped_at_creation: false,
        })
    };
    let clock = Clock {
        queries: device.create_query_set(&wgpu::QuerySetDescriptor {
            label: None,
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        }),
        resolve: buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
        readback: buffer(wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ),
        device: device.clone(),
        queue: queue.clone(),
    };
    let mut renderer = Renderer::from_device(device, queue, adapter.get_info(), false);
    let target = renderer
        .create_target(SIZE, SIZE, TargetFormat::Rgba8)
        .expect("a target");
    let modes = [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong];
    let mut cases = Vec::new();
    for lights in LIGHTS {
        let base = sphere_scene(RINGS, 64.0, lights);
        let meshes = SceneMeshes::build(&base).expect("the sphere builds");
        for shading in modes {
            cases.push((
                Scene {
                    shading,
                    ..base.clone()
                },
                meshes.clone(),
                lights,
            ));
        }
    }
    let mut samples = vec![Vec::new(); cases.len()];
    let mut warm_mappings = 0;
    for frame in 0..WARM_UP + frames {
        if frame == WARM_UP {
            warm_mappings = jit_mappings();
        }
        for ((scene, meshes, _), samples) in cases.iter().zip(&mut samples) {
            clock.stamp(0);
            renderer
                .render(scene, meshes, frame as f32 * 0.01, &target)
                .expect("a frame");
            clock.stamp(1);
            let time = clock.read();
            if frame >= WARM_UP {
                samples.push(time);
            }
        }
    }
    let end_mappings = jit_mappings();
    let medians: Vec<f64> = samples
        .iter_mut()
        .map(|s| {
            s.sort_unstable();
            s[s.len() / 2].as_secs_f64() * 1e3
        })
        .collect();
    // Corners and covered pixels, the units of a light's cost.
    let (scene, meshes, _) = &cases[modes.len() + 2];
    renderer
        .render(scene, meshes, 0.0, &target)
        .expect("a frame");
    let image = renderer.read_rgba8(&target).expect("readback");
    let background = image.get_pixel(0, 0).0;
    let pixels = image.pixels().filter(|p| p.0 != background).count();
    let corners = meshes.triangle_count() * 3;
    println!("adapter: {}", renderer.adapter_description());
    println!(
        "sphere: {corners} corners, {pixels} covered pixels at {SIZE}x{SIZE}; {frames} frames a case\n"
    );
    println!(
        "| mode | {} | per light |",
        LIGHTS.map(|n| format!("{n} lights ms")).join(" | ")
    );
    println!("| --- |{}", " --- |".repeat(LIGHTS.len() + 1));
    for (m, mode) in modes.iter().enumerate() {
        let at = |i: usize| medians[i * modes.len() + m];
        let per_light = (at(LIGHTS.len() - 1) - at(0)) / LIGHTS[LIGHTS.len() - 1] as f64 * 1e6;
        let (count, unit) = match mode {
            ShadingMode::Phong => (pixels, "pixel·light"),
            _ => (corners, "vertex·light"),
        };
        let cells: Vec<String> = (0..LIGHTS.len()).map(|i| format!("{:.2}", at(i))).collect();
        println!(
            "| {mode:?} | {} | {:.1} ns per {unit} |",
            cells.join(" | "),
            per_light / count as f64
        );
    }
    println!("\nexecutable mappings: {warm_mappings} after warm-up, {end_mappings} at the end");
}
