//! Helpers shared by the integration tests.
#![allow(dead_code)] // each test binary uses its own subset

use shadelab::mesh::SceneMeshes;
use shadelab::reference::{self, ReferenceImage};
use shadelab::render::{Renderer, TargetFormat};
use shadelab::scene::{Camera, Light, MeshSource, Object, Scene, ShadingMode, Transform};

/// A unit sphere alone on black, lit by one white directional light from
/// +X, seen from +Z: its left half has N·L < 0.
pub fn lone_sphere() -> Scene {
    Scene {
        objects: vec![Object {
            name: "sphere".into(),
            mesh: MeshSource::Sphere { tessellation: 48 },
            transform: Transform::default(),
            material: Default::default(),
        }],
        lights: vec![Light::directional(
            glam::Vec3::new(-1.0, 0.0, 0.0),
            glam::Vec3::ONE,
        )],
        camera: Camera {
            target: glam::Vec3::ZERO,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            distance: 4.0,
            ..Camera::default()
        },
        shading: ShadingMode::Phong,
        background: glam::Vec3::ZERO,
        ..Scene::default()
    }
}

/// The Vulkan renderer (lavapipe on machines without a GPU). A missing
/// adapter fails the test: a skipped GPU test would look like a pass.
pub fn vulkan_renderer() -> Renderer {
    Renderer::new_headless_on(wgpu::Backends::VULKAN).unwrap_or_else(|e| {
        panic!(
            "GPU tests need a Vulkan adapter; on Debian `apt-get install mesa-vulkan-drivers`: {e}"
        )
    })
}

pub fn meshes(scene: &Scene) -> SceneMeshes {
    SceneMeshes::build(scene).expect("scene meshes build")
}

pub fn gpu_rgba8(renderer: &mut Renderer, scene: &Scene, size: u32) -> image::RgbaImage {
    let target = renderer
        .create_target(size, size, TargetFormat::Rgba8)
        .expect("target");
    renderer
        .render(scene, &meshes(scene), 0.0, &target)
        .expect("render");
    renderer.read_rgba8(&target).expect("readback")
}

/// The float target's colors (alpha dropped), for comparisons finer than 8 bits.
pub fn gpu_rgb32f(renderer: &mut Renderer, scene: &Scene, size: u32) -> Vec<glam::DVec3> {
    let target = renderer
        .create_target(size, size, TargetFormat::Rgba32Float)
        .expect("float target (Vulkan)");
    renderer
        .render(scene, &meshes(scene), 0.0, &target)
        .expect("render");
    shadelab::metrics::rgb(&renderer.read_rgba32f(&target).expect("readback"))
}

pub fn cpu(scene: &Scene, size: u32) -> ReferenceImage {
    reference::render(scene, &meshes(scene), 0.0, size, size).expect("reference render")
}

/// How a GPU image compares with the reference, channel by channel in 8 bits.
#[derive(Debug)]
pub struct Comparison {
    pub pixels: usize,
    /// Pixels with a channel off by more than the tolerance.
    pub mismatched: usize,
    /// Of those, the ones not on a triangle edge or silhouette.
    pub mismatched_interior: Vec<(u32, u32, [u8; 4], [u8; 4])>,
    pub max_difference: u8,
}

pub fn compare(gpu: &image::RgbaImage, cpu: &ReferenceImage, tolerance: u8) -> Comparison {
    let expected = cpu.to_rgba8();
    let mut comparison = Comparison {
        pixels: (gpu.width() * gpu.height()) as usize,
        mismatched: 0,
        mismatched_interior: Vec::new(),
        max_difference: 0,
    };
    for (x, y, g) in gpu.enumerate_pixels() {
        let c = expected.get_pixel(x, y);
        let diff = (0..3).map(|i| g.0[i].abs_diff(c.0[i])).max().unwrap_or(0);
        comparison.max_difference = comparison.max_difference.max(diff);
        if diff > tolerance {
            comparison.mismatched += 1;
            if !cpu.on_edge(x, y) {
                comparison.mismatched_interior.push((x, y, g.0, c.0));
            }
        }
    }
    comparison
}

/// The editor on `scene` in a `size` window, drawn by egui_kittest's wgpu
/// renderer. A missing adapter fails the test, as for every GPU test.
pub fn editor_sized(
    scene: Scene,
    size: egui::Vec2,
) -> egui_kittest::Harness<'static, shadelab::app::EditorApp> {
    let mut harness = egui_kittest::Harness::builder()
        .with_size(size)
        .wgpu()
        .build_eframe(move |cc| shadelab::app::EditorApp::new(cc, scene));
    harness.run();
    assert!(
        harness.state().adapter_description().is_some(),
        "the editor needs a wgpu adapter (apt-get install mesa-vulkan-drivers)"
    );
    harness
}

/// The editor on `scene` at its default window size, 1280×800.
pub fn editor(scene: Scene) -> egui_kittest::Harness<'static, shadelab::app::EditorApp> {
    editor_sized(scene, egui::vec2(1280.0, 800.0))
}

/// Presses and releases the pointer at `at`, a click as a hand makes it.
pub fn click_at(harness: &mut egui_kittest::Harness<'_, shadelab::app::EditorApp>, at: egui::Pos2) {
    harness.hover_at(at);
    harness.step();
    harness.drag_at(at);
    harness.step();
    harness.drop_at(at);
    // Steps, not run(): a playing animation never settles.
    for _ in 0..3 {
        harness.step();
    }
}

/// Drags the pointer from `from` to `to` in several moves, one gesture.
pub fn drag(
    harness: &mut egui_kittest::Harness<'_, shadelab::app::EditorApp>,
    from: egui::Pos2,
    to: egui::Pos2,
) {
    harness.hover_at(from);
    harness.step();
    harness.drag_at(from);
    harness.step();
    for i in 1..=8 {
        harness.hover_at(from + (to - from) * (i as f32 / 8.0));
        harness.step();
    }
    harness.drop_at(to);
    harness.run();
}

/// The Cornell box preset in the editor, in a small window (a viewport of
/// about 500 × 500) so that the traced methods' images come quickly.
pub fn cornell_box_editor() -> egui_kittest::Harness<'static, shadelab::app::EditorApp> {
    let scene = shadelab::cli::scene_from_preset(std::path::Path::new("presets/cornell-box.toml"))
        .expect("the Cornell box preset loads");
    editor_sized(scene, egui::vec2(900.0, 560.0))
}

/// Steps the editor until `done` holds, at least once (a change made just
/// before is seen first); fails the test after four minutes.
pub fn wait_until(
    harness: &mut egui_kittest::Harness<'_, shadelab::app::EditorApp>,
    what: &str,
    mut done: impl FnMut(&mut shadelab::app::EditorApp) -> bool,
) {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(240);
    loop {
        harness.step();
        if done(harness.state_mut()) {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "{what} never happened"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Of the viewport's pixels in `rows` (from its top), how many the window
/// shows more than one 8-bit step off `encoded` (the viewport's size,
/// row-major), and how many were compared.
pub fn pixels_off(
    frame: &image::RgbaImage,
    viewport: egui::Rect,
    encoded: &[glam::DVec3],
    rows: std::ops::Range<u32>,
) -> (usize, usize) {
    let w = viewport.width() as u32;
    let (x0, y0) = (viewport.min.x as u32, viewport.min.y as u32);
    let (mut off, mut total) = (0, 0);
    for y in rows {
        for x in 0..w {
            let shown = frame.get_pixel(x0 + x, y0 + y).0;
            let c = encoded[(y * w + x) as usize];
            let want = [c.x, c.y, c.z].map(|v| (v * 255.0).round() as i32);
            total += 1;
            if (0..3).any(|k| (i32::from(shown[k]) - want[k]).abs() > 1) {
                off += 1;
            }
        }
    }
    (off, total)
}

/// The pixels of Compare's difference pane (the viewport's right third,
/// 30 pixels below its top and `foot` above its bottom) that `tint` picks.
pub fn difference_pane_pixels(
    harness: &mut egui_kittest::Harness<'_, shadelab::app::EditorApp>,
    foot: u32,
    tint: impl Fn([u8; 4]) -> bool,
) -> usize {
    use egui_kittest::kittest::Queryable;
    let image = harness.render().expect("the window renders");
    let viewport = harness.get_by_label("Viewport").rect();
    let x0 = (viewport.min.x + viewport.width() * 2.0 / 3.0 + 4.0) as u32;
    (viewport.min.y as u32 + 30..viewport.max.y as u32 - foot)
        .flat_map(|y| (x0..viewport.max.x as u32 - 2).map(move |x| (x, y)))
        .filter(|&(x, y)| tint(image.get_pixel(x, y).0))
        .count()
}

/// Hands the heap glibc holds free back to the system, so that the next
/// [`resident_kib`] counts memory in use, not what a thread's arena happens
/// to keep (which swung the editor's soak by ±7 % between two runs of one
/// build).
#[allow(unsafe_code)]
pub fn trim_heap() {
    unsafe extern "C" {
        fn malloc_trim(pad: usize) -> i32;
    }
    // SAFETY: malloc_trim only returns free heap pages to the system.
    unsafe {
        malloc_trim(0);
    }
}

/// Resident memory of this process, in KiB.
pub fn resident_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status")
}

pub mod global;

/// Anonymous executable mappings: where a JIT (llvmpipe's) puts the code it
/// compiles. A GPU driver compiles elsewhere; there the count stays put.
pub fn jit_code_mappings() -> usize {
    std::fs::read_to_string("/proc/self/maps")
        .expect("/proc/self/maps")
        .lines()
        .filter(|l| {
            l.split_whitespace().nth(1) == Some("r-xp") && l.split_whitespace().count() == 5
        })
        .count()
}
