//! Radiosity as the user meets it: the solution drawn by the GPU agrees
//! with the CPU's image of it, a camera move re-solves nothing, the
//! comparison with the local model shows what it misses, a solve can be
//! cancelled, and a clicked patch shows its row of the system.

mod common;

use std::time::{Duration, Instant};

use common::{drag, editor, meshes, vulkan_renderer};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::DVec3;
use shadelab::app::{Compare, EditorApp, Method};
use shadelab::global::radiosity::{self, Settings};
use shadelab::global::radiosity::{RadianceDisplay, radiance_vertices};
use shadelab::jobs::{PROGRESS_DELAY, Progress};
use shadelab::render::TargetFormat;
use shadelab::scene::Scene;
use shadelab::shading::{encode_output, saturate};

#[test]
fn the_gpu_draws_the_solution_the_cpu_sees() {
    let scene = Scene::default();
    let size = 96;
    let done = radiosity::render(
        &scene,
        &meshes(&scene),
        0.0,
        Settings::default(),
        (size, size),
        &Progress::default(),
    )
    .expect("solves")
    .expect("not cancelled");
    let mut renderer = vulkan_renderer();
    renderer.set_radiance(&radiance_vertices(
        &done.solved.patches,
        &done.solved.solution.radiance,
        RadianceDisplay::Flat,
    ));
    let target = renderer
        .create_target(size, size, TargetFormat::Rgba32Float)
        .expect("float target");
    renderer.render_radiance(&scene, &target).expect("draws");
    let gpu = shadelab::metrics::rgb(&renderer.read_rgba32f(&target).expect("readback"));
    let background = scene.background.as_dvec3().clamp(DVec3::ZERO, DVec3::ONE);
    let (mut off, mut lit) = (0, 0);
    for (g, c) in gpu.iter().zip(&done.image) {
        let expected = encode_output(saturate(*c), scene.encoding);
        if (*g - expected).abs().max_element() > 1e-4 {
            off += 1;
        }
        if (expected - background).abs().max_element() > 1e-3 {
            lit += 1;
        }
    }
    let pixels = gpu.len();
    println!("{off} of {pixels} pixels differ, {lit} show a patch");
    assert!(lit > pixels / 4, "the scene covers the image: {lit}");
    // Where two patches meet at a pixel center the two may pick either.
    assert!(off * 100 < pixels * 2, "{off} of {pixels} pixels differ");
}

#[test]
fn smooth_display_averages_only_patches_facing_the_same_way() {
    let scene = Scene::default();
    let meshes = meshes(&scene);
    let surfaces = radiosity::surfaces(&scene, &meshes).expect("surfaces");
    let patches = radiosity::patches(&surfaces, 0.05).expect("patches");
    // Each object in its own radiance: nothing crosses an object's edge
    // where the faces turn (the cube's sides, the plane under it).
    let radiance: Vec<DVec3> = patches
        .iter()
        .map(|p| DVec3::splat(p.object as f64 + 1.0) + p.normal.abs() * 10.0)
        .collect();
    let vertices = radiance_vertices(&patches, &radiance, RadianceDisplay::Smooth);
    for (k, own) in radiance.iter().enumerate() {
        let own = own.as_vec3();
        for c in 0..3 {
            let shown = glam::Vec3::from(vertices[k * 3 + c].radiance);
            assert!(
                (shown - own).abs().max_element() < 1e-5 * own.max_element(),
                "patch {k} corner {c} mixes in another face: {shown} for {own}"
            );
        }
    }
    // And where they face the same way, corners meet in one value.
    let mut varying = radiance.clone();
    for (k, b) in varying.iter_mut().enumerate() {
        *b += DVec3::splat(k as f64 * 1e-3);
    }
    let smooth = radiance_vertices(&patches, &varying, RadianceDisplay::Smooth);
    let flat = radiance_vertices(&patches, &varying, RadianceDisplay::Flat);
    assert_ne!(smooth, flat);
    let plane = scene
        .objects
        .iter()
        .position(|o| o.name == "plane")
        .expect("the lecture's plane");
    let mut at_point: std::collections::HashMap<[u32; 3], [f32; 3]> = Default::default();
    for (v, p) in smooth.iter().zip(patches.iter().flat_map(|p| [p; 3])) {
        if p.object != plane || p.normal.y < 0.99 {
            continue; // the plane's top only
        }
        let key = v.position.map(f32::to_bits);
        let seen = at_point.entry(key).or_insert(v.radiance);
        assert_eq!(*seen, v.radiance, "two values at one corner of the plane");
    }
}

/// Steps until the radiosity view shows the current scene's solution.
fn wait_for_radiosity(harness: &mut Harness<'_, EditorApp>) {
    let deadline = Instant::now() + Duration::from_secs(180);
    loop {
        harness.step();
        if harness.state().radiosity_ready() {
            break;
        }
        assert!(Instant::now() < deadline, "the solve never finished");
        std::thread::sleep(Duration::from_millis(20));
    }
    harness.run();
}

fn viewport_center(harness: &Harness<'_, EditorApp>) -> egui::Pos2 {
    harness.get_by_label("Viewport").rect().center()
}

#[test]
fn radiosity_is_drawn_and_a_camera_move_solves_nothing() {
    let mut harness = editor(Scene::default());
    let local = harness.state().viewport_image().expect("local image");
    harness.state_mut().shared.method = Method::Radiosity;
    wait_for_radiosity(&mut harness);
    let solved = harness.state_mut().radiosity.latest().expect("a solution");
    let first = harness.state().viewport_image().expect("radiosity image");
    let changed = local
        .pixels()
        .zip(first.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > (local.width() * local.height() / 10) as usize,
        "radiosity looks like the local model: {changed} pixels differ"
    );
    let center = viewport_center(&harness);
    drag(&mut harness, center, center + egui::vec2(120.0, 30.0));
    wait_for_radiosity(&mut harness);
    let after = harness.state_mut().radiosity.latest().expect("a solution");
    assert!(
        std::sync::Arc::ptr_eq(&solved, &after),
        "orbiting the camera solved again"
    );
    let moved = harness.state().viewport_image().expect("radiosity image");
    assert_ne!(first, moved, "the view did not follow the camera");
}

#[test]
fn compare_shows_what_the_local_model_misses() {
    let mut harness = editor(Scene::default());
    harness.state_mut().shared.compare = Compare::Methods;
    wait_for_radiosity(&mut harness);
    let image = harness.render().expect("the window renders");
    let viewport = harness.get_by_label("Viewport").rect();
    // The right third is the difference: blue where radiosity is brighter,
    // red where the local model is.
    let (x0, x1) = (
        (viewport.min.x + viewport.width() * 2.0 / 3.0 + 4.0) as u32,
        viewport.max.x as u32 - 2,
    );
    let (mut blue, mut red) = (0, 0);
    for y in viewport.min.y as u32 + 30..viewport.max.y as u32 - 40 {
        for x in x0..x1 {
            let [r, _, b, _] = image.get_pixel(x, y).0;
            // A tenth of the full color and more, of either hue.
            if b > 25 && r < b / 2 {
                blue += 1;
            }
            if r > 25 && b < r / 2 {
                red += 1;
            }
        }
    }
    println!("difference pane: {blue} blue pixels, {red} red");
    assert!(blue > 200, "no light from other surfaces shown: {blue}");
    assert!(red > 200, "no light the local model adds shown: {red}");
}

#[test]
fn escape_cancels_a_solve_and_it_is_not_asked_again() {
    let scene = Scene::default();
    let surface: f64 = radiosity::surfaces(&scene, &meshes(&scene))
        .expect("surfaces")
        .iter()
        .map(radiosity::Surface::area)
        .sum();
    let mut harness = editor(scene);
    // Many patches: a solve that takes long enough to cancel.
    harness.state_mut().radiosity.settings.max_patch_area = Some(surface / 6000.0);
    harness.state_mut().shared.method = Method::Radiosity;
    // A solve shows its box once it lasts: a brief one would flash it.
    // (Frames are a millisecond each here; ones slower than the delay, on a
    // loaded machine, may show it.)
    let asked = Instant::now();
    for _ in 0..4 {
        harness.step();
    }
    if asked.elapsed() < PROGRESS_DELAY {
        assert!(
            harness.query_by_label("Cancel").is_none(),
            "a box from the solve's first frames"
        );
    }
    let shown = Instant::now() + Duration::from_secs(60);
    while harness.query_by_label("Cancel").is_none() {
        assert!(Instant::now() < shown, "no Cancel while solving");
        std::thread::sleep(Duration::from_millis(20));
        harness.step();
    }
    harness.key_press(egui::Key::Escape);
    for _ in 0..5 {
        harness.step();
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(
        harness.query_by_label("Radiosity cancelled").is_some(),
        "the cancel is not said"
    );
    assert!(!harness.state().radiosity_ready());
    assert!(harness.state_mut().radiosity.latest().is_none());
}

#[test]
fn a_clicked_patch_shows_its_row_of_the_system() {
    let mut harness = editor(Scene::default());
    harness.state_mut().shared.method = Method::Radiosity;
    wait_for_radiosity(&mut harness);
    let viewport = harness.get_by_label("Viewport").rect();
    // The plane in front of the cube, below the viewport's middle.
    let at = viewport.center() + egui::vec2(0.0, viewport.height() * 0.3);
    harness.hover_at(at);
    harness.step();
    harness.drag_at(at);
    harness.step();
    harness.drop_at(at);
    harness.run();
    assert!(
        harness
            .query_by_label("B_i = E_i + ρ_i Σ_j F_ij B_j")
            .is_some(),
        "no patch window"
    );
    assert!(
        harness.query_by_label_contains(", on plane").is_some(),
        "the patch is not named on the plane"
    );
}

/// Issue 17 §3: a clicked patch is outlined in the composited window, with
/// its largest contributors, its row's window stands on the viewport's other
/// side, and (in an 800×600 window too) inside the viewport: clear of the
/// toolbar and the status bar.
#[test]
fn a_clicked_patch_is_outlined_and_its_window_covers_no_bar() {
    for size in [egui::vec2(1280.0, 800.0), egui::vec2(800.0, 600.0)] {
        let mut harness = common::editor_sized(Scene::default(), size);
        harness.state_mut().shared.method = Method::Radiosity;
        wait_for_radiosity(&mut harness);
        let viewport = harness.get_by_label("Viewport").rect();
        // The plane, left of the cube.
        let at = viewport.center() + egui::vec2(-0.3 * viewport.width(), 0.3 * viewport.height());
        let before = harness.render().expect("a frame");
        common::click_at(&mut harness, at);
        harness.run();
        let (_, contributors) =
            (harness.state_mut().highlighted_patches()).expect("a patch outlined");
        assert!(!contributors.is_empty(), "and its largest terms");
        if size.x > 1000.0 {
            let after = harness.render().expect("a frame");
            let pixel = |image: &image::RgbaImage| *image.get_pixel(at.x as u32, at.y as u32);
            let (was, is) = (pixel(&before), pixel(&after));
            assert!(
                (0..3).all(|c| is[c] > was[c]),
                "the clicked patch is lit white in the window: {was:?} -> {is:?}"
            );
        }
        for label in ["B_i = E_i + ρ_i Σ_j F_ij B_j", "F_ij B_j"] {
            let rect = harness.get_by_label(label).rect();
            assert!(
                rect.min.y >= viewport.min.y && rect.max.y <= viewport.max.y,
                "{size:?}: {label:?} at {rect:?} is outside the viewport {viewport:?}"
            );
        }
    }
}
