//! Long use: the editor plays its animation, the camera orbits and a slider
//! is dragged for thousands of frames (egui_kittest with its wgpu renderer,
//! a small window to keep it quick). After warm-up, resident memory holds
//! and no pipeline or shader module is built.

mod common;

use common::{jit_code_mappings, resident_kib, trim_heap};

use egui_kittest::Harness;
use egui_kittest::kittest::{Queryable, by};
use shadelab::app::EditorApp;
use shadelab::bench::mixed_lights_scene;
use shadelab::render::{RenderOptions, TargetFormat};
use shadelab::scene::{OutputEncoding, Scene, ShadingMode, TermView};

const WARM_UP_FRAMES: usize = 300;
const SOAK_FRAMES: usize = 2_100;

/// The GPU objects alive on the editor's device, and the pipelines its
/// renderer has built.
#[derive(Debug, PartialEq)]
struct GpuObjects {
    shader_modules: isize,
    render_pipelines: isize,
    buffers: isize,
    bind_groups: isize,
    pipelines_built: usize,
}

fn gpu_objects(harness: &Harness<'_, EditorApp>) -> GpuObjects {
    let app = harness.state();
    let counters = app.gpu_counters().expect("a wgpu device").hal;
    GpuObjects {
        shader_modules: counters.shader_modules.read(),
        render_pipelines: counters.render_pipelines.read(),
        buffers: counters.buffers.read(),
        bind_groups: counters.bind_groups.read(),
        pipelines_built: app.render_stats().expect("a renderer").pipelines_built,
    }
}

/// One frame of use: the lights orbit throughout; in turn the camera is
/// dragged around, a slider is dragged back and forth, nothing is touched,
/// and Space moves on to the next shading mode. Every tenth frame the
/// window is composited, as a screen would.
fn use_for_a_frame(
    harness: &mut Harness<'_, EditorApp>,
    frame: usize,
    viewport: egui::Rect,
    slider: egui::Rect,
) {
    let phase = frame % 240;
    let sweep = (frame % 80) as f32 / 80.0;
    let back_and_forth = if sweep < 0.5 {
        sweep * 2.0
    } else {
        2.0 - sweep * 2.0
    };
    match phase {
        0 => harness.drag_at(viewport.center()),
        1..80 => {
            harness.hover_at(viewport.center() + egui::vec2(back_and_forth * 200.0 - 100.0, 0.0))
        }
        80 => harness.drop_at(viewport.center()),
        81 => harness.drag_at(slider.left_center() + egui::vec2(4.0, 0.0)),
        82..160 => harness.hover_at(
            slider.left_center() + egui::vec2(4.0 + back_and_forth * (slider.width() - 8.0), 0.0),
        ),
        160 => harness.drop_at(slider.center()),
        200 => harness.key_press(egui::Key::Space),
        _ => {}
    }
    harness.step();
    if frame.is_multiple_of(10) {
        harness.render().expect("the window renders");
    }
}

#[test]
fn memory_and_gpu_objects_hold_over_two_thousand_frames_of_use() {
    let mut harness = Harness::builder()
        .with_size(egui::vec2(640.0, 420.0))
        .wgpu()
        .build_eframe(|cc| EditorApp::new(cc, Scene::default()));
    harness.run();
    assert!(
        harness.state().adapter_description().is_some(),
        "the soak test needs a wgpu adapter (apt-get install mesa-vulkan-drivers)"
    );
    harness.state_mut().shared.playing = true;
    let viewport = harness.get_by_label("Viewport").rect();
    let slider = harness
        .get_all(by().role(egui::accesskit::Role::Slider))
        .next()
        .expect("a slider in the side panel")
        .rect();
    let started_at = harness.state().shared.time;
    let clock = std::time::Instant::now();
    for frame in 0..WARM_UP_FRAMES {
        use_for_a_frame(&mut harness, frame, viewport, slider);
    }
    trim_heap();
    let warm_memory = resident_kib();
    let warm_objects = gpu_objects(&harness);
    let warm_code = jit_code_mappings();
    let rendered_before = harness.state().shared.stats.rendered_frames;
    let mut modes = Vec::new();
    for frame in WARM_UP_FRAMES..WARM_UP_FRAMES + SOAK_FRAMES {
        use_for_a_frame(&mut harness, frame, viewport, slider);
        let shading = harness.state().shared.scene.shading;
        if !modes.contains(&shading) {
            modes.push(shading);
        }
    }
    trim_heap();
    let end_memory = resident_kib();
    let end_objects = gpu_objects(&harness);
    let end_code = jit_code_mappings();
    let rendered = harness.state().shared.stats.rendered_frames - rendered_before;
    let growth = (end_memory as f64 / warm_memory as f64 - 1.0) * 100.0;
    println!(
        "soak: {SOAK_FRAMES} frames after {WARM_UP_FRAMES} of warm-up ({rendered} viewport renders, \
         {:.1} s, modes {modes:?}): resident memory {:.1} MiB -> {:.1} MiB ({growth:+.2} %); \
         executable mappings {warm_code} -> {end_code}; GPU objects {warm_objects:?} -> \
         {end_objects:?}",
        clock.elapsed().as_secs_f64(),
        warm_memory as f64 / 1024.0,
        end_memory as f64 / 1024.0,
    );
    assert!(
        rendered as usize >= SOAK_FRAMES * 9 / 10,
        "the viewport re-rendered nearly every frame ({rendered})"
    );
    assert!(
        harness.state().shared.time > started_at,
        "the animation played"
    );
    assert_eq!(modes.len(), 3, "every shading mode was drawn: {modes:?}");
    assert!(
        growth <= 5.0,
        "resident memory grew {growth:.2} % after warm-up"
    );
    assert_eq!(
        (
            end_objects.shader_modules,
            end_objects.render_pipelines,
            end_objects.pipelines_built
        ),
        (
            warm_objects.shader_modules,
            warm_objects.render_pipelines,
            warm_objects.pipelines_built
        ),
        "no shader module or pipeline is built after warm-up"
    );
    assert!(
        end_code <= warm_code + 2,
        "the driver compiles no code after warm-up: {warm_code} -> {end_code} executable mappings"
    );
    assert!(
        end_objects.buffers <= warm_objects.buffers + 4
            && end_objects.bind_groups <= warm_objects.bind_groups + 4,
        "GPU objects do not accumulate: {warm_objects:?} -> {end_objects:?}"
    );
}

/// Radiosity while the lights orbit and the camera moves: each finished
/// solve is uploaded in place of the last, and neither memory nor the GPU's
/// buffers pile up. The lecture's scene on a coarse plane keeps each solve
/// (about 150 patches) quick, so that hundreds finish during the soak (at
/// 500 patches, 6,000 frames held 148 MiB within ±4 MiB, the solve in flight).
#[test]
fn radiosity_holds_memory_and_buffers_over_two_thousand_frames() {
    let mut scene = Scene::default();
    for object in &mut scene.objects {
        match &mut object.mesh {
            shadelab::scene::MeshSource::Plane { tessellation, .. } => *tessellation = 4,
            shadelab::scene::MeshSource::Cube { tessellation } => *tessellation = 2,
            _ => {}
        }
    }
    let mut harness = Harness::builder()
        .with_size(egui::vec2(640.0, 420.0))
        .wgpu()
        .build_eframe(move |cc| EditorApp::new(cc, scene));
    harness.run();
    {
        let app = harness.state_mut();
        app.shared.method = shadelab::app::Method::Radiosity;
        app.radiosity.settings.max_patch_area = Some(2.0);
        app.shared.playing = true;
    }
    let viewport = harness.get_by_label("Viewport").rect();
    let slider = harness
        .get_all(by().role(egui::accesskit::Role::Slider))
        .next()
        .expect("a slider in the side panel")
        .rect();
    let solutions =
        |harness: &mut Harness<'_, EditorApp>| harness.state_mut().radiosity.latest().map(|s| s.id);
    // Each change of the solution shown counts.
    let (mut shown, mut changes) = (None, 0);
    let mut count = |harness: &mut Harness<'_, EditorApp>| {
        let now = solutions(harness);
        if now != shown {
            shown = now;
            changes += 1;
        }
        changes
    };
    let clock = std::time::Instant::now();
    for frame in 0..WARM_UP_FRAMES {
        use_for_a_frame(&mut harness, frame, viewport, slider);
        count(&mut harness);
    }
    let warm_memory = resident_kib();
    let warm_objects = gpu_objects(&harness);
    let solved_in_warm_up = count(&mut harness);
    let mut solved_in_all = solved_in_warm_up;
    for frame in WARM_UP_FRAMES..WARM_UP_FRAMES + SOAK_FRAMES {
        use_for_a_frame(&mut harness, frame, viewport, slider);
        solved_in_all = count(&mut harness);
    }
    let end_memory = resident_kib();
    let end_objects = gpu_objects(&harness);
    let growth = (end_memory as f64 / warm_memory as f64 - 1.0) * 100.0;
    let solved = solved_in_all - solved_in_warm_up;
    println!(
        "radiosity soak: {SOAK_FRAMES} frames ({:.1} s), {solved} solutions shown after \
         warm-up: resident memory {:.1} MiB -> {:.1} MiB ({growth:+.2} %); GPU objects \
         {warm_objects:?} -> {end_objects:?}",
        clock.elapsed().as_secs_f64(),
        warm_memory as f64 / 1024.0,
        end_memory as f64 / 1024.0,
    );
    assert!(
        solved >= 5,
        "the orbiting lights were solved again: {solved}"
    );
    assert!(
        growth <= 5.0,
        "resident memory grew {growth:.2} % after warm-up"
    );
    assert_eq!(
        end_objects.render_pipelines, warm_objects.render_pipelines,
        "no pipeline is built after warm-up"
    );
    assert!(
        end_objects.buffers <= warm_objects.buffers + 4,
        "radiance buffers do not accumulate: {warm_objects:?} -> {end_objects:?}"
    );
}

/// The cause of the editor's growth: lavapipe compiled the vertex-lit
/// shaders (Flat, Gouraud) again at every draw, for a uniform that decided a
/// branch. After warm-up, rendering frame after frame compiles nothing, in
/// every mode, on the specialised and the generic path, for the lecture's
/// scene and for sixteen lights of every kind, whatever the term view and
/// the encoding.
#[test]
fn rendering_again_compiles_no_shader_code() {
    let mut renderer = common::vulkan_renderer();
    let target = renderer
        .create_target(320, 240, TargetFormat::Rgba8)
        .expect("target");
    let mut cases = Vec::new();
    for (base, view, encoding) in [
        (Scene::default(), TermView::Full, OutputEncoding::Classic),
        (
            mixed_lights_scene(12, 4),
            TermView::Specular,
            OutputEncoding::Srgb,
        ),
    ] {
        let meshes = common::meshes(&base);
        for shading in ShadingMode::ALL {
            for options in [
                RenderOptions::default(),
                RenderOptions {
                    specialize: false,
                    cull_lights: false,
                },
            ] {
                let scene = Scene {
                    shading,
                    view,
                    encoding,
                    ..base.clone()
                };
                cases.push((scene, meshes.clone(), options));
            }
        }
    }
    let mut render = |frames: usize| {
        for (scene, meshes, options) in &cases {
            for frame in 0..frames {
                renderer.options = *options;
                renderer
                    .render(scene, meshes, frame as f32 / 30.0, &target)
                    .and_then(|()| renderer.wait_idle())
                    .expect("render");
            }
        }
    };
    render(2);
    let warm = jit_code_mappings();
    render(15);
    let after = jit_code_mappings();
    println!(
        "anonymous executable mappings: {warm} after warm-up, {after} after {} more frames",
        cases.len() * 15
    );
    assert!(
        after <= warm + 2,
        "code is compiled at every draw: {warm} -> {after} mappings"
    );
}
