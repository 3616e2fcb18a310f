//! Ray tracing as the user meets it in the editor: the composited window
//! shows the ray tracer's image, a camera move shows a coarse preview
//! before the full image, and the comparison with the local model shows
//! the shadows it misses.

mod common;

use std::time::{Duration, Instant};

use common::{difference_pane_pixels, editor, meshes, pixels_off};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use shadelab::app::{Compare, EditorApp, Method};
use shadelab::global::raytrace;
use shadelab::jobs::Progress;
use shadelab::scene::Scene;

/// [`common::wait_until`], then until the editor settles.
fn wait_until(harness: &mut Harness<'_, EditorApp>, what: &str, done: fn(&mut EditorApp) -> bool) {
    common::wait_until(harness, what, done);
    harness.run();
}

#[test]
fn the_window_shows_the_ray_traced_image() {
    let mut harness = editor(Scene::default());
    harness.state_mut().shared.method = Method::RayTracing;
    wait_until(&mut harness, "the trace", EditorApp::traced_ready);
    let viewport = harness.get_by_label("Viewport").rect();
    let frame = harness.render().expect("the window renders");
    let app = harness.state();
    let (w, h) = (viewport.width() as u32, viewport.height() as u32);
    let expected = raytrace::render(
        &app.shared.scene,
        &meshes(&app.shared.scene),
        app.shared.time,
        app.traced.settings,
        (w, h),
        &Progress::default(),
    )
    .expect("traces")
    .expect("not cancelled");
    let encoded = expected.encoded(app.shared.scene.encoding);
    // Inside the viewport, away from the corner notes and the gizmos' rings
    // (drawn over it): the bottom half.
    let (off, total) = pixels_off(&frame, viewport, &encoded, h / 2..h - 30);
    println!("{off} of {total} pixels differ from the ray tracer's image");
    assert!(off * 100 < total, "{off} of {total} pixels differ");
}

#[test]
fn a_camera_move_shows_a_preview_then_the_full_image() {
    let mut harness = editor(Scene::default());
    harness.state_mut().shared.method = Method::RayTracing;
    wait_until(&mut harness, "the trace", EditorApp::traced_ready);
    let size = |app: &mut EditorApp| app.traced.latest().map(|(key, _)| key.size);
    let full = size(harness.state_mut()).expect("an image");
    // Orbit by hand, in steps: nothing settles before the check.
    let center = harness.get_by_label("Viewport").rect().center();
    harness.drag_at(center);
    harness.step();
    harness.hover_at(center + egui::vec2(80.0, 0.0));
    harness.step();
    harness.drop_at(center + egui::vec2(80.0, 0.0));
    // The first image after the move is the coarse one.
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut preview = None;
    while Instant::now() < deadline && !harness.state_mut().traced_ready() {
        harness.step();
        let now = size(harness.state_mut());
        if now.is_some_and(|s| s[0] < full[0]) {
            preview = now;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let preview = preview.expect("no preview was shown while the full image was traced");
    assert_eq!(preview[0], full[0] / 4, "a quarter-resolution preview");
    assert!(harness.state_mut().traced_ready(), "the full image follows");
}

#[test]
fn compare_shows_the_shadows_the_local_model_misses() {
    let mut harness = editor(Scene::default());
    {
        let app = harness.state_mut();
        app.shared.method = Method::RayTracing;
        app.shared.compare = Compare::Methods;
    }
    wait_until(&mut harness, "the trace", EditorApp::traced_ready);
    for _ in 0..3 {
        harness.step();
    }
    let red = difference_pane_pixels(&mut harness, 40, |[r, _, b, _]| r > 25 && b < r / 2);
    println!("difference pane: {red} red pixels (local brighter: the shadows)");
    assert!(red > 500, "the cube's shadows are not shown: {red}");
}
