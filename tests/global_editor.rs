//! The global methods as a user meets them in the editor (issue 17): one
//! Escape does one thing, a running job repaints its progress by itself, a
//! few times a second and no more, and a scene says how it is lit.

mod common;

use std::time::Duration;

use common::{cornell_box_editor, wait_until};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable, by};

use shadelab::app::{EditorApp, Method, PROGRESS_REPAINT};
use shadelab::scene::{Camera, Light, Scene};

/// The Cornell box path traced until stopped.
fn tracing() -> Harness<'static, EditorApp> {
    let mut harness = cornell_box_editor();
    harness.state_mut().shared.method = Method::PathTracing;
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
    assert!(
        !harness.state().shared.show_shortcuts,
        "Escape closed the window"
    );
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
        app.shared.method = Method::Radiosity;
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

/// The patch-area slider of the Radiosity section.
fn patch_area() -> egui_kittest::kittest::By<'static> {
    by().label("max patch area (m²)")
        .role(egui::accesskit::Role::Slider)
}

/// The patch count the panel says the setting gives.
fn patches_said(harness: &Harness<'_, EditorApp>) -> usize {
    let node = harness.get(by().label_contains("m² of surface"));
    let label = node
        .accesskit_node()
        .label()
        .or_else(|| node.value())
        .unwrap_or_default();
    let count = label.split(" patches").next().unwrap_or_default();
    count.replace(',', "").parse().expect("a patch count")
}

/// Viewport pixels that are not black.
fn lit_pixels(harness: &Harness<'_, EditorApp>) -> usize {
    let image = harness.state().viewport_image().expect("the viewport");
    image.pixels().filter(|p| p.0[..3] != [0, 0, 0]).count()
}

/// Switches to radiosity with the Global illumination section open, and
/// waits for the first solution.
fn show_radiosity(harness: &mut Harness<'_, EditorApp>) {
    harness.state_mut().shared.method = Method::Radiosity;
    harness
        .get_by_label("Global illumination")
        .click_accesskit();
    harness.run();
    wait_until(harness, "the first solution", |app| app.radiosity_ready());
}

#[test]
fn the_patch_area_ends_at_the_budget_and_nothing_is_lost_at_its_edge() {
    let mut harness = cornell_box_editor();
    show_radiosity(&mut harness);
    let lit = lit_pixels(&harness);
    assert!(lit > 1000, "the box is lit: {lit} pixels");

    // The slider's own minimum is within the budget (it was 8,194 patches).
    harness.get(patch_area()).scroll_to_me();
    harness.run();
    let slider = harness.get(patch_area()).rect();
    common::drag(
        &mut harness,
        slider.center(),
        slider.left_center() - egui::vec2(20.0, 0.0),
    );
    let at_minimum = patches_said(&harness);
    assert!(
        (4_096..=8_192).contains(&at_minimum),
        "the range ends at the budget: {at_minimum} patches"
    );
    assert!(harness.query_by_label_contains("at most 8192").is_none());
    harness.key_press(egui::Key::Escape);
    harness.step();

    // One undo brings the automatic area back.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.step();
    harness.step();
    assert_eq!(harness.state().radiosity.settings.max_patch_area, None);

    // A typed value applies on Enter, not at its first keystroke.
    harness
        .get_all(by().role(egui::accesskit::Role::SpinButton))
        .find(|n| {
            let r = n.rect();
            r.left() >= slider.right() - 1.0 && (r.center().y - slider.center().y).abs() < 4.0
        })
        .expect("the slider's value field")
        .click();
    harness.step();
    harness
        .get(by().role(egui::accesskit::Role::TextInput))
        .type_text("0");
    harness.step();
    assert_eq!(
        harness.state().radiosity.settings.max_patch_area,
        None,
        "not applied while typing"
    );
    harness.key_press(egui::Key::Enter);
    harness.step();
    harness.step();
    let typed = harness.state().radiosity.settings.max_patch_area;
    assert!(
        typed.is_some_and(|a| a > 0.0),
        "0 is clamped to the range: {typed:?}"
    );
    assert!(patches_said(&harness) <= 8_192);
    harness.key_press(egui::Key::Escape);
    harness.step();

    // A setting past the budget (from a file, say) is refused, and the
    // last solution, the slider and Undo stay.
    harness.state_mut().radiosity.settings.max_patch_area = Some(1e-6);
    wait_until(&mut harness, "the refusal", |app| {
        !app.radiosity.is_running()
    });
    for _ in 0..3 {
        harness.step();
    }
    assert!(
        harness
            .query_by_label_contains("the last solution stays on screen")
            .is_some(),
        "the panel says why"
    );
    assert!(harness.query(patch_area()).is_some(), "the slider stays");
    assert!(harness.state().can_undo(), "Undo stays");
    assert!(
        lit_pixels(&harness) * 10 > lit * 9,
        "the last solution stays on screen"
    );
}

/// A built-in Cornell box opens in path tracing (its preset names the
/// method), the status bar names the method and where its image stands,
/// Home goes back to the box's own camera, and the local model says why it
/// shows the box dark until a light is on.
#[test]
fn the_cornell_box_opens_in_path_tracing_and_says_how_it_is_lit() {
    let mut harness = common::editor_sized(Scene::default(), egui::vec2(900.0, 560.0));
    harness
        .state_mut()
        .open_preset_or_builtin(std::path::Path::new("cornell-box"));
    harness.step();
    assert_eq!(harness.state().shared.method, Method::PathTracing);
    wait_until(&mut harness, "a pass", |app| app.traced_current().is_some());
    harness.step();
    assert!(
        harness.query_by_label_contains("Path tracing · ").is_some()
            && harness.query_by_label_contains("/256 spp").is_some(),
        "the status bar names the method and its samples"
    );

    let own = harness.state().shared.scene.camera.clone();
    assert_ne!(own, Camera::default());
    harness.get_by_label("Viewport").hover();
    harness.step();
    harness.key_press(egui::Key::ArrowLeft);
    harness.step();
    assert_ne!(harness.state().shared.scene.camera, own, "the arrow orbits");
    harness.key_press(egui::Key::Home);
    harness.step();
    assert_eq!(
        harness.state().shared.scene.camera,
        own,
        "Home: the box's camera"
    );

    let why = "lit by its emitting surfaces";
    assert!(harness.query_by_label_contains(why).is_none());
    harness.state_mut().shared.method = Method::Local;
    harness.step();
    harness.step();
    assert!(
        harness.query_by_label_contains(why).is_some(),
        "the local model says why"
    );
    harness.state_mut().shared.scene.lights.push(Light::point(
        glam::Vec3::new(0.28, 0.5, 0.28),
        glam::Vec3::ONE,
    ));
    harness.step();
    harness.step();
    assert!(
        harness.query_by_label_contains(why).is_none(),
        "lit: no note"
    );
}

/// The energy warning of a material a global method is shown with reads
/// whole, wrapped in the side panel (it was cut off, and its truncation
/// added a second tooltip over the first).
#[test]
fn the_energy_warning_wraps_whole_in_the_side_panel() {
    let mut harness = common::editor(Scene::default());
    harness.state_mut().shared.method = Method::Radiosity;
    harness.run();
    let warning = harness
        .get_by_label_contains("Warning: this material")
        .rect();
    let viewport = harness.get_by_label("Viewport").rect();
    assert!(
        warning.max.x <= viewport.min.x,
        "{warning:?} inside the panel"
    );
    assert!(
        warning.height() > 24.0,
        "wrapped onto more than one line: {warning:?}"
    );
}

/// The lecture's scene in radiosity: a light's change keeps F and the LU
/// factors, and the panel says so and what it cost (issue 20).
#[test]
fn the_panel_says_a_light_change_was_a_back_substitution() {
    let mut harness = common::editor(Scene::default());
    show_radiosity(&mut harness);
    harness.run();
    assert!(
        harness
            .query_by_label_contains("Last change: full solve")
            .is_some()
    );
    harness.state_mut().shared.scene.lights[0].color = glam::Vec3::new(0.2, 0.4, 1.0);
    wait_until(&mut harness, "the relit solution", |app| {
        app.radiosity_ready()
    });
    harness.run();
    let said = "Last change: light changed: E + back-substitution (F and LU kept)";
    assert!(harness.query_by_label_contains(said).is_some());
    assert!(harness.query_by_label_contains("LU factors").is_some());
}
