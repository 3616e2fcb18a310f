//! Path tracing as the user meets it in the editor (SPEC.md 8.4, issue 13
//! §2): the window shows the mean of the passes so far, which is the path
//! tracer's image of that many samples; the count grows pass by pass and
//! the standard error falls; a change restarts it and raising the target
//! goes on; a camera move shows a noisy preview, then refines; Escape
//! stops it; Compare shows what the local model misses (a finished image
//! sent once and memory while orbiting: tests/pathtrace_soak.rs).
//!
//! On the Cornell box in a small window (a viewport of about 500 × 500),
//! so that each pass of one sample a pixel takes a fraction of a second.

mod common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{cornell_box_editor, difference_pane_pixels, meshes, wait_until};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable, by};
use shadelab::app::{Compare, EditorApp, Method};
use shadelab::global::{pathtrace, raytrace};
use shadelab::jobs::Progress;

fn cornell_box() -> Harness<'static, EditorApp> {
    let mut harness = cornell_box_editor();
    harness.state_mut().shared.method = Method::PathTracing;
    harness
}

/// The samples a pixel of the full image of the current view, if one is shown.
fn samples(app: &mut EditorApp) -> Option<u32> {
    app.traced_ready()
        .then(|| app.traced.latest().map(|(_, traced)| traced.samples))
        .flatten()
}

fn latest(app: &mut EditorApp) -> Arc<shadelab::app::Traced> {
    app.traced.latest().expect("an image").1
}

#[test]
fn the_window_shows_the_mean_of_the_passes_and_it_is_the_path_tracers_image() {
    let mut harness = cornell_box();
    harness.state_mut().traced.path.target = Some(4);
    wait_until(&mut harness, "4 samples", EditorApp::traced_finished);
    for _ in 0..3 {
        harness.step();
    }
    let viewport = harness.get_by_label("Viewport").rect();
    let frame = harness.render().expect("the window renders");
    let app = harness.state_mut();
    assert_eq!(latest(app).samples, 4);
    let local = app.viewport_image().expect("the local image under it");
    let (w, h) = (viewport.width() as u32, viewport.height() as u32);
    let (scene, meshes, time) = (
        app.shared.scene.clone(),
        meshes(&app.shared.scene),
        app.shared.time,
    );
    // The four passes of one sample are the image of four samples at once.
    let settings = pathtrace::Settings {
        samples: 4,
        depth: app.traced.path.depth,
        seed: app.traced.path.seed,
        ..Default::default()
    };
    let progress = Progress::default();
    let traced = pathtrace::render(&scene, &meshes, time, settings, (w, h), &progress)
        .expect("traces")
        .expect("not cancelled");
    let ids = raytrace::coverage(&scene, &meshes, time, (w, h), &progress)
        .expect("casts")
        .expect("not cancelled");
    let encoded = shadelab::global::image::encoded(&traced.pixels, &ids, scene.encoding);
    let (x0, y0) = (viewport.min.x as u32, viewport.min.y as u32);
    let (mut off, mut unlike_local, mut total) = (0, 0, 0);
    // Away from the note at the viewport's foot.
    for y in 0..h - 30 {
        for x in 0..w {
            let shown = frame.get_pixel(x0 + x, y0 + y).0;
            let c = encoded[(y * w + x) as usize];
            let want = [c.x, c.y, c.z].map(|v| (v * 255.0).round() as i32);
            let local = local.get_pixel(x, y).0;
            total += 1;
            if (0..3).any(|k| (i32::from(shown[k]) - want[k]).abs() > 1) {
                off += 1;
            }
            if (0..3).any(|k| (i32::from(shown[k]) - i32::from(local[k])).abs() > 20) {
                unlike_local += 1;
            }
        }
    }
    println!(
        "{off} of {total} pixels differ from the path tracer's 4-sample image, \
         {unlike_local} from the local model's"
    );
    assert!(off * 100 < total, "{off} of {total} pixels differ");
    // Lit by the area light alone, the local model shows the walls black.
    assert!(
        unlike_local * 2 > total,
        "{unlike_local} of {total} differ from local"
    );
}

#[test]
fn the_sample_count_grows_pass_by_pass_and_the_standard_error_falls() {
    let mut harness = cornell_box();
    harness.state_mut().traced.path.target = Some(8);
    let mut seen: Vec<(u32, Option<f64>)> = Vec::new();
    wait_until(&mut harness, "8 samples", |app| {
        let Some(n) = samples(app) else {
            return false;
        };
        if seen.last().is_none_or(|s| s.0 != n) {
            seen.push((n, latest(app).relative_error()));
        }
        app.traced_finished()
    });
    harness.step();
    println!("samples and relative standard error: {seen:?}");
    assert!(seen.len() >= 4, "passes shown: {seen:?}");
    for pair in seen.windows(2) {
        assert_eq!(pair[1].0, pair[0].0 + 1, "one sample a pass: {seen:?}");
    }
    assert_eq!(seen.last().map(|s| s.0), Some(8), "stopped at the target");
    // The preview, then each of the 8 passes, once.
    assert_eq!(harness.state().traced.uploads(), 9);
    assert_eq!(seen[0].1, None, "no error from one sample");
    let error_at = |n: u32| {
        seen.iter()
            .find(|s| s.0 == n)
            .and_then(|s| s.1)
            .expect("an error estimate")
    };
    let (e2, e8) = (error_at(2), error_at(8));
    // 1/√N: from 2 to 8 samples the error halves.
    assert!(e8 < 0.7 * e2, "the error fell from {e2} to {e8}");
    assert!(
        e8 > 0.3 * e2,
        "the error fell from {e2} to {e8}, faster than 1/√N"
    );
}

#[test]
fn a_slider_change_restarts_the_count_and_a_higher_target_goes_on() {
    let mut harness = cornell_box();
    harness.state_mut().traced.path.target = Some(3);
    wait_until(&mut harness, "3 samples", EditorApp::traced_finished);
    assert_eq!(samples(harness.state_mut()), Some(3));
    // Raising the target goes on from the samples so far.
    harness.state_mut().traced.path.target = Some(5);
    let mut counts = Vec::new();
    wait_until(&mut harness, "5 samples", |app| {
        counts.extend(samples(app));
        app.traced_finished()
    });
    counts.dedup();
    assert_eq!(counts, [3, 4, 5], "went on from 3");
    // The depth slider of the Global illumination section restarts it.
    harness
        .get_by_label("Global illumination")
        .click_accesskit();
    harness.run();
    harness
        .get(
            by().label("depth (bounces)")
                .role(egui::accesskit::Role::Slider),
        )
        .set_value_accesskit(4.0);
    harness.step();
    assert_eq!(harness.state().traced.path.depth, 4, "the slider moved");
    assert!(
        !harness.state_mut().traced_ready(),
        "the old image is not current"
    );
    let mut first = None;
    wait_until(&mut harness, "the new image", |app| {
        first = samples(app);
        first.is_some()
    });
    assert_eq!(first, Some(1), "the count starts again");
    let latest = harness.state_mut().traced.latest().expect("an image").0;
    assert!(matches!(
        latest.tracer,
        shadelab::app::Tracer::Path {
            settings: pathtrace::Settings { depth: 4, .. },
            ..
        }
    ));
}

#[test]
fn next_event_estimation_off_restarts_and_is_noisier() {
    let mut harness = cornell_box();
    harness.state_mut().traced.path.target = Some(4);
    wait_until(&mut harness, "4 samples", EditorApp::traced_finished);
    let with_nee = latest(harness.state_mut());
    harness
        .get_by_label("Global illumination")
        .click_accesskit();
    harness.run();
    let mis = |harness: &Harness<'_, EditorApp>| {
        harness
            .get_by_label("Multiple importance sampling")
            .accesskit_node()
            .is_disabled()
    };
    assert!(!mis(&harness), "MIS is offered with NEE");
    harness
        .get_by_label("Next-event estimation")
        .click_accesskit();
    harness.step();
    assert!(!harness.state().traced.path.nee, "the checkbox is bound");
    assert!(mis(&harness), "MIS is greyed out without NEE");
    assert!(
        !harness.state_mut().traced_ready(),
        "the image with NEE is not current"
    );
    let mut counts = Vec::new();
    wait_until(&mut harness, "4 samples without NEE", |app| {
        counts.extend(samples(app));
        app.traced_finished()
    });
    counts.dedup();
    assert_eq!(counts, [1, 2, 3, 4], "the count starts again");
    let without = latest(harness.state_mut());
    let [e_on, e_off] = [&with_nee, &without].map(|t| t.relative_error().expect("an error"));
    let changed = (with_nee.display.pixels.iter())
        .zip(&without.display.pixels)
        .filter(|(a, b)| a != b)
        .count();
    println!(
        "4 samples: standard error {:.1} % with NEE, {:.1} % without; {changed} of {} \
         pixels changed",
        e_on * 100.0,
        e_off * 100.0,
        without.display.pixels.len()
    );
    // The light is a small quad: bounces alone seldom find it.
    assert!(e_off > 2.0 * e_on, "{e_off} is not noisier than {e_on}");
    assert!(
        changed * 2 > without.display.pixels.len(),
        "{changed} pixels changed"
    );
}

#[test]
fn a_camera_move_shows_a_noisy_preview_then_refines() {
    let mut harness = cornell_box();
    wait_until(&mut harness, "a first pass", |app| samples(app).is_some());
    let size = |app: &mut EditorApp| app.traced.latest().map(|(key, t)| (key.size, t.samples));
    let (full, _) = size(harness.state_mut()).expect("an image");
    let center = harness.get_by_label("Viewport").rect().center();
    harness.drag_at(center);
    harness.step();
    harness.hover_at(center + egui::vec2(60.0, 0.0));
    harness.step();
    harness.drop_at(center + egui::vec2(60.0, 0.0));
    let mut shown = Vec::new();
    wait_until(&mut harness, "3 samples after the move", |app| {
        shown.extend(size(app));
        shown.dedup();
        samples(app).is_some_and(|n| n >= 3)
    });
    println!("after the move: {shown:?}");
    let preview = shown
        .iter()
        .position(|(s, _)| s[0] == full[0] / 4)
        .expect("no preview was shown while the full image was traced");
    let refined: Vec<u32> = shown[preview..]
        .iter()
        .filter(|(s, _)| *s == full)
        .map(|(_, n)| *n)
        .collect();
    assert!(
        refined.starts_with(&[1, 2, 3]),
        "the full image refines from its first sample: {shown:?}"
    );
}

#[test]
fn escape_stops_the_passes_and_resume_goes_on() {
    let mut harness = cornell_box();
    harness.state_mut().traced.path.target = None;
    wait_until(&mut harness, "2 samples", |app| {
        samples(app).is_some_and(|n| n >= 2)
    });
    harness.key_press(egui::Key::Escape);
    harness.step();
    assert!(
        harness.state_mut().traced_finished(),
        "stopped counts as done"
    );
    let stopped = samples(harness.state_mut()).expect("an image");
    let until = Instant::now() + Duration::from_secs(3);
    while Instant::now() < until {
        harness.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        samples(harness.state_mut()).expect("an image") <= stopped + 1,
        "no pass after the one in flight"
    );
    let now = samples(harness.state_mut()).expect("an image");
    harness
        .get_by_label("Global illumination")
        .click_accesskit();
    harness.run();
    harness.get_by_label("Resume").click_accesskit();
    wait_until(&mut harness, "a pass after Resume", |app| {
        samples(app).is_some_and(|n| n > now)
    });
}

#[test]
fn compare_shows_the_light_the_local_model_misses() {
    let mut harness = cornell_box();
    {
        let app = harness.state_mut();
        app.shared.compare = Compare::Methods;
        app.traced.path.target = Some(2);
    }
    wait_until(&mut harness, "2 samples", EditorApp::traced_finished);
    for _ in 0..3 {
        harness.step();
    }
    let blue = difference_pane_pixels(&mut harness, 60, |[r, _, b, _]| b > 40 && r < b / 2);
    println!("difference pane: {blue} blue pixels (path tracing brighter)");
    assert!(
        blue > 5000,
        "the walls lit by the area light are not shown: {blue}"
    );
}
