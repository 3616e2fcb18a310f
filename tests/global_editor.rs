//! The global methods as a user meets them in the editor (issue 17 §1):
//! one Escape does one thing, and a running job repaints its progress by
//! itself, a few times a second and no more.

mod common;

use std::time::Duration;

use common::{cornell_box_editor, wait_until};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};

use shadelab::app::{EditorApp, Method, PROGRESS_REPAINT};

/// The Cornell box path traced until stopped.
fn tracing() -> Harness<'static, EditorApp> {
    let mut harness = cornell_box_editor();
    harness.state_mut().method = Method::PathTracing;
    harness.state_mut().traced.path.target = None;
    wait_until(&mut harness, "a pass", |app| app.traced_current().is_some());
    harness
}

fn stopped(harness: &mut Harness<'_, EditorApp>) -> bool {
    harness.step();
    harness.state_mut().traced_finished()
}

#[test]
fn escape_closes_a_menu_or_a_window_before_it_stops_the_passes() {
    let mut harness = tracing();
    let menu = harness
        .get_all_by_label("View")
        .min_by(|a, b| a.rect().top().total_cmp(&b.rect().top()))
        .expect("the View menu's button");
    menu.click();
    harness.step();
    harness.step();
    assert!(
        egui::Popup::is_any_open(&harness.ctx),
        "the View menu is open"
    );
    harness.key_press(egui::Key::Escape);
    harness.step();
    harness.step();
    assert!(
        !egui::Popup::is_any_open(&harness.ctx),
        "Escape closed the menu"
    );
    assert!(
        !stopped(&mut harness),
        "and only the menu: the passes go on"
    );

    harness.key_press(egui::Key::F1);
    harness.step();
    harness.step();
    assert!(harness.query_by_label("Keyboard shortcuts").is_some());
    harness.key_press(egui::Key::Escape);
    harness.step();
    harness.step();
    assert!(!harness.state().show_shortcuts, "Escape closed the window");
    assert!(!stopped(&mut harness), "and only the window");

    harness.key_press(egui::Key::Escape);
    assert!(stopped(&mut harness), "a free Escape stops the passes");
}

/// The delay before the next repaint that the last frame asked for.
fn repaint_delay(harness: &Harness<'_, EditorApp>) -> Duration {
    harness.output().viewport_output[&egui::ViewportId::ROOT].repaint_delay
}

#[test]
fn a_running_job_repaints_its_progress_without_input() {
    let mut harness = cornell_box_editor();
    {
        let app = harness.state_mut();
        app.method = Method::Radiosity;
        // About 4,000 patches: seconds of form factors.
        app.radiosity.settings.max_patch_area = Some(0.0006);
    }
    wait_until(&mut harness, "the solve to start", |app| {
        app.radiosity.is_running()
    });
    // Its progress note fades in over the first frames.
    for _ in 0..20 {
        harness.step();
    }
    for _ in 0..3 {
        harness.step();
        let delay = repaint_delay(&harness);
        assert!(
            delay > Duration::ZERO && delay <= PROGRESS_REPAINT,
            "a solve in flight asks for its next frame in {delay:?}: {:?}",
            harness.ctx.repaint_causes()
        );
    }
    harness.state_mut().cancel_radiosity();
    harness.step();

    let mut harness = tracing();
    for _ in 0..20 {
        harness.step();
    }
    let delay = repaint_delay(&harness);
    assert!(
        delay > Duration::ZERO && delay <= PROGRESS_REPAINT,
        "the tracing passes ask for their next frame in {delay:?}"
    );
}
