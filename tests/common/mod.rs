//! Helpers shared by the integration tests.
#![allow(dead_code)] // each test binary uses its own subset

use shadelab::mesh::SceneMeshes;
use shadelab::reference::{self, ReferenceImage};
use shadelab::render::{Renderer, TargetFormat};
use shadelab::scene::Scene;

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

pub mod global;
