//! The viewport's column as a teacher uses it: the toolbar, the gizmos of
//! every light kind, the animation clock, the status bar, the shortcuts
//! window and the zoom menu (egui_kittest on lavapipe).

mod common;

use common::{click_at, drag, editor, editor_sized};

use egui::Key;
use egui_kittest::Harness;
use egui_kittest::kittest::{Queryable, by};
use glam::Vec3;
use shadelab::app::EditorApp;
use shadelab::scene::{Light, LightKind, Scene, ShadingMode, SpecularModel, TermView};

/// The toolbar's button of `label`: the one above the viewport (and the
/// side panel: the toolbar spans the window).
fn toolbar_button(harness: &Harness<'_, EditorApp>, label: &str) -> egui::Rect {
    let viewport = harness.get_by_label("Viewport").rect();
    harness
        .get_all(by().label(label).role(egui::accesskit::Role::Button))
        .map(|node| node.rect())
        .find(|r| r.max.y <= viewport.min.y)
        .unwrap_or_else(|| panic!("no toolbar button {label:?}"))
}

#[test]
fn the_toolbar_flips_shading_specular_play_view_and_compare() {
    let mut harness = editor(Scene::default());
    let phong = toolbar_button(&harness, "Phong");
    click_at(&mut harness, phong.center());
    assert_eq!(harness.state().shared.scene.shading, ShadingMode::Phong);
    // The specular model's Phong is the second "Phong" in the toolbar.
    let viewport = harness.get_by_label("Viewport").rect();
    let model = harness
        .get_all(by().label("Phong").role(egui::accesskit::Role::Button))
        .map(|n| n.rect())
        .filter(|r| r.max.y <= viewport.min.y)
        .max_by(|a, b| a.min.x.total_cmp(&b.min.x))
        .expect("two Phong buttons");
    click_at(&mut harness, model.center());
    assert_eq!(
        harness.state().shared.scene.specular_model,
        SpecularModel::Phong
    );
    assert!(
        harness.state().panels.rescale_offer.is_some(),
        "a model switch from the toolbar offers to rescale the shininess too"
    );
    let play = toolbar_button(&harness, "Play");
    click_at(&mut harness, play.center());
    assert!(harness.state().shared.playing);
    let pause = toolbar_button(&harness, "Pause");
    click_at(&mut harness, pause.center());
    assert!(!harness.state().shared.playing);

    // Its three menus: the method, the term view, then the compare.
    let combos: Vec<egui::Rect> = harness
        .get_all(by().role(egui::accesskit::Role::ComboBox))
        .map(|n| n.rect())
        .filter(|r| r.max.y <= viewport.min.y)
        .collect();
    assert_eq!(combos.len(), 3, "the method, term view and compare menus");
    let nearest = |harness: &Harness<'_, EditorApp>, label: &str, to: egui::Rect| {
        harness
            .get_all(by().label(label))
            .map(|n| n.rect())
            .min_by(|a, b| {
                let near = |r: &egui::Rect| r.center().distance(to.center());
                near(a).total_cmp(&near(b))
            })
            .unwrap_or_else(|| panic!("the popup lists {label:?}"))
    };
    click_at(&mut harness, combos[0].center());
    let radiosity = nearest(&harness, "Radiosity", combos[0]);
    click_at(&mut harness, radiosity.center());
    assert_eq!(
        harness.state().shared.method,
        shadelab::app::Method::Radiosity
    );
    click_at(&mut harness, combos[0].center());
    let local = nearest(&harness, "Local", combos[0]);
    click_at(&mut harness, local.center());
    assert_eq!(harness.state().shared.method, shadelab::app::Method::Local);
    click_at(&mut harness, combos[1].center());
    // The popup's entry, not the side panel's button of that name.
    let entry = nearest(&harness, "Specular only", combos[1]);
    click_at(&mut harness, entry.center());
    assert_eq!(harness.state().shared.scene.view, TermView::Specular);
    click_at(&mut harness, combos[2].center());
    harness.get_by_label("vs Flat").click();
    for _ in 0..3 {
        harness.step();
    }
    assert_eq!(
        harness.state().shared.compare,
        shadelab::app::Compare::Shading(ShadingMode::Flat)
    );
}

#[test]
fn the_animation_follows_wall_time_when_frames_are_slow() {
    // Frames half a second apart: a busy machine.
    let scene = Scene::default();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(800.0, 600.0))
        .with_step_dt(0.5)
        .wgpu()
        .build_eframe(move |cc| EditorApp::new(cc, scene));
    harness.run();
    harness.state_mut().shared.playing = true;
    for _ in 0..5 {
        harness.step();
    }
    // The first frame follows the pause; the next four are 0.5 s each.
    let time = harness.state().shared.time;
    assert!(
        (time - 2.0).abs() < 1e-3,
        "2 s of wall time moved the lights by {time} s"
    );
}

#[test]
fn the_status_bar_fits_at_800_by_600_with_time_frame_rate_and_gpu_time() {
    let mut harness = editor_sized(Scene::default(), egui::vec2(800.0, 600.0));
    harness.state_mut().shared.playing = true;
    for _ in 0..6 {
        harness.step();
    }
    for part in ["t = ", " fps", "GPU ", " tris", " lights, "] {
        // The panels may hold the same words ("Kt = " in a warning).
        let shown = harness
            .get_all(by().label_contains(part))
            .map(|n| n.rect())
            .any(|rect| rect.max.x <= 800.0 && rect.min.y >= 560.0);
        assert!(shown, "{part:?} shows in the status bar at 800×600");
    }
    // Kittest's frames are 0.25 s apart: the window runs at 4 frames a second.
    harness.get_by_label("4 fps");
}

/// Issue 17 §2: the toolbar keeps to one row from an 800-point window up,
/// whatever the compare menu shows (at 800×600 it wrapped onto three rows,
/// and at 1280 "Compare Local vs global" pushed Help onto a second).
#[test]
fn the_toolbar_keeps_to_one_row_at_800_by_600_and_in_every_compare() {
    for (size, compare) in [
        (egui::vec2(800.0, 600.0), shadelab::app::Compare::Off),
        (
            egui::vec2(800.0, 600.0),
            shadelab::app::Compare::SpecularModels,
        ),
        (egui::vec2(1280.0, 800.0), shadelab::app::Compare::Methods),
    ] {
        let mut harness = editor_sized(Scene::default(), size);
        harness.state_mut().shared.compare = compare;
        harness.run();
        let viewport = harness.get_by_label("Viewport").rect();
        let menu_bottom = harness.get_by_label("File").rect().max.y;
        let items: Vec<egui::Rect> = [
            egui::accesskit::Role::Button,
            egui::accesskit::Role::ComboBox,
        ]
        .into_iter()
        .flat_map(|role| harness.get_all(by().role(role)).map(|n| n.rect()))
        .filter(|r| r.min.y >= menu_bottom && r.max.y <= viewport.min.y)
        .collect();
        // Method, 3 shading modes, 2 specular models, play, view, compare, help.
        assert_eq!(items.len(), 10, "{size:?} {compare:?}: {items:?}");
        let top = items.iter().map(|r| r.min.y).fold(f32::INFINITY, f32::min);
        for r in &items {
            assert!(
                (r.min.y - top).abs() < 2.0 && r.max.x <= size.x,
                "{size:?} {compare:?}: {r:?} is off the row at {top}"
            );
        }
    }
}

#[test]
fn f1_lists_every_key_and_escape_closes_the_list() {
    let mut harness = editor(Scene::default());
    harness.key_press(Key::F1);
    harness.run();
    for key in [
        "Space",
        "Ctrl+Z",
        "Ctrl+O",
        "Ctrl+S",
        "F1",
        "Ctrl+=, Ctrl+-, Ctrl+0",
    ] {
        assert!(harness.query_by_label(key).is_some(), "{key} is listed");
    }
    assert!(harness.state().shared.show_shortcuts);
    harness.key_press(Key::Escape);
    harness.run();
    assert!(!harness.state().shared.show_shortcuts);
    assert!(harness.query_by_label("Ctrl+O").is_none());
    // And from the Help menu.
    harness.get_by_label("Help").click();
    harness.run();
    harness.get_by_label_contains("Keyboard shortcuts").click();
    harness.run();
    assert!(harness.state().shared.show_shortcuts);
}

#[test]
fn the_view_menu_zooms_the_window_for_projecting() {
    let mut harness = editor(Scene::default());
    // The menu bar's View, above the side panel's section of that name.
    let menu = harness
        .get_all(by().label("View"))
        .map(|n| n.rect())
        .min_by(|a, b| a.min.y.total_cmp(&b.min.y))
        .expect("a View menu");
    click_at(&mut harness, menu.center());
    harness.get_by_label_contains("Zoom In").click();
    harness.run();
    let zoom = harness.ctx.zoom_factor();
    assert!(zoom > 1.05, "zoomed in: {zoom}");
}

#[test]
fn hovering_the_viewport_shows_no_tooltip_over_the_status_bar() {
    let mut harness = editor(Scene::default());
    let viewport = harness.get_by_label("Viewport").rect();
    harness.hover_at(viewport.center_bottom() - egui::vec2(0.0, 4.0));
    for _ in 0..8 {
        harness.step();
    }
    assert!(
        harness
            .query_by_label_contains("Click: probe the pixel")
            .is_none(),
        "the viewport's hints live in the toolbar's Help"
    );
}

fn one_light_scene(light: Light) -> Scene {
    Scene {
        lights: vec![light],
        ..Scene::default()
    }
}

#[test]
fn a_spot_is_aimed_by_dragging_its_tip_and_undo_puts_it_back() {
    let spot = Light::spot(
        Vec3::new(0.0, 2.5, 0.0),
        Vec3::new(0.0, -1.0, 0.0),
        15.0,
        25.0,
        Vec3::ONE,
    );
    let mut harness = editor(one_light_scene(spot));
    let tip = harness.get_by_label("Light 1 aim").rect().center();
    drag(&mut harness, tip, tip + egui::vec2(60.0, 0.0));
    let LightKind::Spot { direction, .. } = harness.state().shared.scene.lights[0].kind else {
        panic!("still a spot");
    };
    assert!(
        direction.angle_between(Vec3::NEG_Y) > 0.2,
        "the spot turned: {direction}"
    );
    harness.key_press_modifiers(egui::Modifiers::COMMAND, Key::Z);
    harness.run();
    let LightKind::Spot { direction, .. } = harness.state().shared.scene.lights[0].kind else {
        panic!("still a spot");
    };
    assert!(
        direction.angle_between(Vec3::NEG_Y) < 1e-4,
        "one undo: {direction}"
    );
}

#[test]
fn a_directional_light_has_an_arrow_gizmo_that_turns_it() {
    let sun = Light::directional(Vec3::new(-0.3, -1.0, -0.2), Vec3::ONE);
    let mut harness = editor(one_light_scene(sun));
    let gizmo = harness.get_by_label("Light 1 gizmo").rect().center();
    drag(&mut harness, gizmo, gizmo + egui::vec2(-120.0, 40.0));
    let LightKind::Directional { direction } = harness.state().shared.scene.lights[0].kind else {
        panic!("still directional");
    };
    let before = Vec3::new(-0.3, -1.0, -0.2).normalize();
    assert!(
        direction.angle_between(before) > 0.2 && (direction.length() - 1.0).abs() < 1e-4,
        "the light turned: {direction}"
    );
}

#[test]
fn an_error_floats_over_the_viewport_and_moves_no_control() {
    let mut harness = editor(Scene::default());
    let viewport = harness.get_by_label("Viewport").rect();
    let add_light = harness.get_by_label("Add light").rect();
    harness
        .state_mut()
        .shared
        .errors
        .push("model.obj:3: a face needs three vertices".to_owned());
    harness.run();
    let note = harness
        .get_by_label_contains("a face needs three vertices")
        .rect();
    assert!(
        viewport.contains_rect(note),
        "the error stands over the viewport"
    );
    assert_eq!(harness.get_by_label("Viewport").rect(), viewport);
    assert_eq!(harness.get_by_label("Add light").rect(), add_light);
    harness.get_by_label("Dismiss").click();
    harness.run();
    assert!(harness.state().shared.errors.is_empty());
}
