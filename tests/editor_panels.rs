//! The side panel and the probe's read-outs, through the accessibility tree
//! (egui_kittest on lavapipe): what an artist and a student read and touch.

mod common;

use common::{drag, editor};

use egui::{Key, Modifiers, Pos2, Rect};
use egui_kittest::Harness;
use egui_kittest::kittest::{Queryable, by};
use glam::Vec3;
use shadelab::app::EditorApp;
use shadelab::scene::{Camera, Light, LightKind, Scene, SpecularModel};

fn viewport_rect(harness: &Harness<'_, EditorApp>) -> Rect {
    harness.get_by_label("Viewport").rect()
}

/// The widget labelled `label` in the side panel (the toolbar above the
/// viewport may have one of the same name).
fn in_panel(harness: &Harness<'_, EditorApp>, label: &str) -> Rect {
    let panel_right = viewport_rect(harness).left();
    let panel_top = harness.get_by_label("Undo").rect().top();
    let rects: Vec<Rect> = harness
        .get_all_by_label(label)
        .map(|n| n.rect())
        .filter(|r| r.right() <= panel_right && r.top() >= panel_top)
        .collect();
    assert_eq!(rects.len(), 1, "one {label:?} in the side panel");
    rects[0]
}

fn click_at(harness: &mut Harness<'_, EditorApp>, at: Pos2) {
    harness.hover_at(at);
    harness.step();
    harness.drag_at(at);
    harness.step();
    harness.drop_at(at);
    harness.run();
}

#[test]
fn only_the_selected_light_starts_open_and_view_compare_plots_are_in_reach() {
    let harness = editor(Scene::default());
    assert!(harness.query_by_label("Remove light 1").is_some());
    assert!(
        harness.query_by_label("Remove light 2").is_none(),
        "light 2 starts collapsed"
    );
    // In reach: above the bottom of the panel's visible area, no scrolling.
    let bottom = viewport_rect(&harness).bottom();
    for label in ["View", "with Flat", "Plots"] {
        let rect = in_panel(&harness, label);
        assert!(
            rect.bottom() <= bottom,
            "{label} at {rect:?}, panel ends at {bottom}"
        );
    }
}

#[test]
fn clicking_a_lights_header_selects_it_for_the_plots() {
    let mut harness = editor(Scene::default());
    harness.get_by_label_contains("Light 2 (").click();
    harness.run();
    assert_eq!(harness.state().panels.plot_light, 1);
    assert!(harness.query_by_label("Remove light 2").is_some());
}

#[test]
fn a_new_light_is_in_view_and_does_not_burn_the_floor_white() {
    // Looking away from the origin, where an old default put new lights.
    let camera = Camera {
        target: Vec3::new(5.0, 0.5, -5.0),
        yaw_deg: 200.0,
        ..Camera::default()
    };
    let scene = Scene {
        camera: camera.clone(),
        ..Scene::default()
    };
    let mut harness = editor(scene);
    let saturated_before = saturated_share(&harness);
    harness.get_by_label("Add light").click();
    harness.run();
    let app = harness.state();
    assert_eq!(app.shared.scene.lights.len(), 3);
    assert_eq!(app.panels.plot_light, 2, "the new light is selected");
    let position = app.shared.scene.lights[2]
        .position_at(0.0)
        .expect("a point light");
    let view = viewport_rect(&harness);
    let clip = camera.clip_from_world(view.width() / view.height()) * position.extend(1.0);
    assert!(clip.w > 0.0, "in front of the camera: {position}");
    let ndc = clip.truncate() / clip.w;
    assert!(
        ndc.x.abs() < 0.9 && ndc.y.abs() < 0.9,
        "inside the view: {position} at {ndc}"
    );
    let saturated_after = saturated_share(&harness);
    assert!(
        saturated_after < saturated_before + 0.02,
        "the new light burns {saturated_before} -> {saturated_after} of the pixels white"
    );
}

/// The share of the viewport's pixels whose sum is clamped (the probe's
/// diagnosis, at a quarter of the size).
fn saturated_share(harness: &Harness<'_, EditorApp>) -> f64 {
    let app = harness.state();
    let found = shadelab::reference::probe::diagnose(
        &app.shared.scene,
        app.meshes().expect("meshes"),
        app.shared.time,
        (160, 120),
    );
    let saturated = found.iter().flatten().filter(|d| d.saturated).count();
    saturated as f64 / found.len() as f64
}

#[test]
fn changing_a_lights_kind_keeps_its_orbit() {
    let mut harness = editor(Scene::default());
    let orbit = harness.state().shared.scene.lights[0].orbit.clone();
    assert!(orbit.is_some());
    for kind in ["spot", "directional", "point"] {
        harness.get_by_label(kind).click();
        harness.run();
        let light = &harness.state().shared.scene.lights[0];
        match light.kind {
            LightKind::Directional { .. } => assert_eq!(light.orbit, None),
            _ => assert_eq!(light.orbit, orbit, "as {kind}"),
        }
    }
    assert!(matches!(
        harness.state().shared.scene.lights[0].kind,
        LightKind::Point { .. }
    ));
}

#[test]
fn rescaling_shininess_on_a_model_switch_changes_the_selected_object_only() {
    let scene = Scene {
        specular_model: SpecularModel::Phong,
        ..Scene::default()
    };
    let mut harness = editor(scene);
    let before = harness.state().shared.scene.clone();
    let kd = harness.get_by_label("Diffuse Kd").rect();
    let blinn_phong = in_panel(&harness, "Blinn-Phong").center();
    click_at(&mut harness, blinn_phong);
    assert!(harness.state().panels.rescale_offer.is_some());
    assert_eq!(
        harness.get_by_label("Diffuse Kd").rect(),
        kd,
        "the offer floats: the controls under it do not move"
    );
    harness
        .get_by_label_contains("Rescale cube's shininess ×4")
        .click();
    harness.run();
    let app = harness.state();
    assert_eq!(app.shared.scene.specular_model, SpecularModel::BlinnPhong);
    let shininess = |s: &Scene, i: usize| s.objects[i].material.shininess;
    assert_eq!(
        shininess(&app.shared.scene, 1),
        shininess(&before, 1) * 4.0,
        "the cube"
    );
    assert_eq!(
        shininess(&app.shared.scene, 0),
        shininess(&before, 0),
        "the plane keeps its"
    );
    assert!(app.panels.rescale_offer.is_none());
}

#[test]
fn the_object_transform_is_edited_in_the_panel_and_undone_in_one_step() {
    let mut harness = editor(Scene::default());
    harness.get_by_label("Transform").click();
    harness.run();
    let before = harness.state().shared.scene.clone();
    let field = harness.get_by_label("Translation x").rect();
    drag(
        &mut harness,
        field.center(),
        field.center() + egui::vec2(40.0, 0.0),
    );
    let moved = harness.state().shared.scene.objects[1]
        .transform
        .translation;
    assert!(moved.x > 0.5, "dragged right: {moved}");
    let was = before.objects[1].transform.translation;
    assert_eq!((moved.y, moved.z), (was.y, was.z));
    for label in ["Rotation ° y", "Scale z"] {
        harness.get_by_label(label).rect(); // all three are there
    }
    harness.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    harness.run();
    assert_eq!(harness.state().shared.scene, before, "one undo step");
}

#[test]
fn the_shininess_slider_spans_the_panel_and_gives_1_to_256_most_of_it() {
    let mut harness = editor(Scene::default());
    let panel_width = viewport_rect(&harness).left();
    let slider = harness
        .get(
            by().label("Shininess s")
                .role(egui::accesskit::Role::Slider),
        )
        .rect();
    // From the label column to the number field.
    assert!(
        slider.width() > panel_width * 0.45,
        "{} of a {panel_width} panel",
        slider.width()
    );
    // Its middle is 16, geometric middle of 1 and 256.
    click_at(&mut harness, slider.center());
    let s = harness.state().shared.scene.objects[1].material.shininess;
    assert!((8.0..=32.0).contains(&s), "middle: {s}");
    // Typing reaches 10⁶.
    let field = || {
        by().label("Shininess s")
            .role(egui::accesskit::Role::SpinButton)
    };
    harness.get(field()).click();
    harness.run();
    harness.key_press_modifiers(Modifiers::COMMAND, Key::A);
    harness.get(field()).type_text("1000000");
    harness.key_press(Key::Enter);
    harness.run();
    assert_eq!(
        harness.state().shared.scene.objects[1].material.shininess,
        1e6
    );
}

/// The 8-bit color the window shows at `at`.
fn pixel_at(harness: &mut Harness<'_, EditorApp>, at: Pos2) -> [u8; 3] {
    let image = harness.render().expect("rendered");
    let ppp = harness.ctx.pixels_per_point();
    let p = image.get_pixel((at.x * ppp) as u32, (at.y * ppp) as u32).0;
    [p[0], p[1], p[2]]
}

#[test]
fn a_swatch_shows_the_color_as_the_viewport_does() {
    let mut scene = Scene::default();
    scene.objects[1].material.diffuse = Vec3::new(0.31, 0.31, 0.31);
    let mut harness = editor(scene);
    let swatch = harness.get_by_label("Diffuse Kd color");
    let center = swatch.rect().center();
    // Classic encoding: the numbers are display values, 0.31 × 255 = 79.
    assert_eq!(swatch.value().as_deref(), Some("#4F4F4F"));
    let shown = pixel_at(&mut harness, center);
    assert!(
        shown.iter().all(|c| c.abs_diff(79) <= 1),
        "classic: {shown:?}"
    );
    // sRGB encoding: the viewport encodes 0.31 to 151.
    harness.state_mut().shared.scene.encoding = shadelab::scene::OutputEncoding::Srgb;
    harness.run();
    assert_eq!(
        harness.get_by_label("Diffuse Kd color").value().as_deref(),
        Some("#979797")
    );
    let shown = pixel_at(&mut harness, center);
    assert!(
        shown.iter().all(|c| c.abs_diff(151) <= 1),
        "sRGB: {shown:?}"
    );
}

#[test]
fn opening_a_color_picker_changes_nothing_and_hex_sets_the_color() {
    let mut scene = Scene::default();
    scene.objects[1].material.diffuse = Vec3::new(0.31, 0.57, 0.93);
    let mut harness = editor(scene);
    let before = harness.state().shared.scene.clone();
    harness.get_by_label("Diffuse Kd color").click();
    harness.run();
    // The picker is open (and drew its text: a missing glyph panics here).
    harness.get_by_label("hue").rect();
    assert_eq!(
        harness.state().shared.scene,
        before,
        "opening is not a change"
    );
    assert!(!harness.state().can_undo(), "and no undo step");

    let hex = || by().role(egui::accesskit::Role::TextInput).value("#4F91ED");
    harness.get(hex()).click();
    harness.run();
    harness.key_press_modifiers(Modifiers::COMMAND, Key::A);
    harness
        .get(by().role(egui::accesskit::Role::TextInput).value("#4F91ED"))
        .type_text("#FF8000");
    harness.key_press(Key::Enter);
    harness.run();
    let kd = harness.state().shared.scene.objects[1].material.diffuse;
    assert!(
        (kd - Vec3::new(1.0, 128.0 / 255.0, 0.0))
            .abs()
            .max_element()
            < 1e-6,
        "{kd}"
    );
}

#[test]
fn number_fields_keep_the_panel_width() {
    let mut harness = editor(Scene {
        lights: vec![Light::point(Vec3::new(1.0, 3.0, 2.0), Vec3::ONE)],
        ..Scene::default()
    });
    let before = viewport_rect(&harness);
    {
        let scene = &mut harness.state_mut().shared.scene;
        scene.lights[0].kind = LightKind::Point {
            position: Vec3::new(-999_999.9, -123_456.8, -98_765.43),
        };
        scene.objects[1].material.diffuse = Vec3::new(654_321.0, 0.001_25, 99_999.99);
    }
    harness.run();
    assert_eq!(viewport_rect(&harness), before, "the viewport did not move");
}

#[test]
fn the_wheel_over_a_plot_scrolls_the_panel_and_leaves_the_plot() {
    let mut harness = editor(Scene::default());
    harness.get_by_label("Plots").click();
    harness.run();
    harness
        .get_by_label_contains("half-width acos")
        .scroll_to_me();
    harness.run();
    let lobe = harness.get_by_label_contains("half-width acos").rect();
    let away = viewport_rect(&harness).center();
    // The lobe plot lies just below its caption.
    let plot = Rect::from_min_size(
        lobe.left_bottom() + egui::vec2(0.0, 8.0),
        egui::vec2(lobe.width(), 120.0),
    );
    harness.hover_at(away);
    harness.run();
    let image_before = harness.render().expect("rendered");
    harness.hover_at(plot.center());
    harness.step();
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, -60.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: Modifiers::NONE,
    });
    harness.run();
    harness.hover_at(away);
    harness.run();
    let scrolled = harness.get_by_label_contains("half-width acos").rect();
    let dy = lobe.top() - scrolled.top();
    assert!(dy > 10.0, "the panel scrolled ({dy})");
    // The plot moved with the panel and shows what it showed.
    let image_after = harness.render().expect("rendered");
    let ppp = harness.ctx.pixels_per_point();
    let crop = |image: &image::RgbaImage, rect: Rect| {
        image::imageops::crop_imm(
            image,
            (rect.left() * ppp) as u32,
            (rect.top() * ppp) as u32,
            (rect.width() * ppp) as u32,
            (rect.height() * ppp) as u32,
        )
        .to_image()
    };
    let moved = plot.translate(egui::vec2(0.0, -dy));
    let (before, after) = (crop(&image_before, plot), crop(&image_after, moved));
    let differing = before
        .pixels()
        .zip(after.pixels())
        .filter(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 16))
        .count();
    assert!(
        differing * 100 < before.len() / 4,
        "the plot did not pan: {differing} pixels differ"
    );
}

#[test]
fn the_plots_name_the_cone_the_half_width_and_a_far_cut_off() {
    let mut scene = Scene::default();
    scene.lights[0] = Light::spot(Vec3::new(0.0, 4.0, 0.0), -Vec3::Y, 12.0, 24.0, Vec3::ONE);
    // Reaches below 1/512 only some 2 km away.
    scene.lights[0].kq = 1e-4;
    let mut harness = editor(scene);
    harness.get_by_label("Plots").scroll_to_me();
    harness.run();
    harness.get_by_label("Plots").click();
    harness.run();
    harness
        .get_by_label_contains("none outside θout")
        .scroll_to_me();
    harness.run();
    for label in [
        "θin = 12°, none outside θout = 24°",
        "half-width acos(0.5^(1/s))",
        "far beyond the scene",
    ] {
        harness.get_by_label_contains(label).rect();
    }
}

#[test]
fn the_probe_shows_att_spot_where_n_dot_l_is_not_positive() {
    let mut harness = editor(common::lone_sphere());
    let view = viewport_rect(&harness);
    // Left of the sphere's centre: N·L < 0 for the light from +X.
    click_at(
        &mut harness,
        view.center() - egui::vec2(view.height() * 0.08, 0.0),
    );
    let probe = harness.state().probe.as_ref().expect("a probe");
    let light = &probe.result.as_ref().expect("the sphere").points[0].lights[0];
    assert!(light.n_dot_l < 0.0, "{}", light.n_dot_l);
    assert!(
        harness
            .query_all(by().label_contains("att·spot = 1.0000"))
            .next()
            .is_some(),
        "att·spot of a directional light is 1"
    );
    harness
        .get_by_label_contains("diffuse = specular = 0: N·L")
        .rect();
    assert!(
        harness
            .query_all(by().label_contains("-0.000"))
            .next()
            .is_none(),
        "no negative zero"
    );
}

/// Every character of the editor's own text has a glyph in egui's fonts:
/// every source file of the app, not a list that misses new ones.
#[test]
fn every_character_of_the_app_sources_has_a_glyph() {
    let mut text = std::collections::BTreeSet::new();
    let mut folders = vec![std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/src/app"
    ))];
    let mut files = 0;
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).expect("src/app") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files += 1;
                let source = std::fs::read_to_string(&path).expect("source");
                text.extend(source.chars().filter(|c| !c.is_ascii()));
            }
        }
    }
    assert!(files >= 8 && text.contains(&'θ'), "read {files} files");
    let text: String = text.into_iter().collect();
    // kittest panics on a character no font has.
    let mut harness = Harness::builder().build_ui(move |ui| {
        ui.label(&text);
    });
    harness.run();
}

/// Issue 17 §3: the side panel keeps its width as sections open and close
/// and as the method changes (it jumped 387 → 380 → 392), and no control
/// in it reaches past its edge (the shininess field and Auto were clipped).
#[test]
fn the_side_panel_keeps_its_width_and_clips_no_control() {
    use egui::accesskit::Role;
    use shadelab::app::Method;
    let mut harness = editor(Scene::default());
    let edge = |harness: &Harness<'_, EditorApp>| harness.get_by_label("Viewport").rect().min.x;
    let width = edge(&harness);
    let headers = [
        "Presets",
        "Plots",
        "Global illumination",
        "Camera",
        "Shading",
        "Material",
        "Lights",
        "View",
        "Overlays",
        "Scene",
        "Animation",
    ];
    let mut seen = Vec::new();
    for header in headers {
        let at = (harness.get_all_by_label(header).map(|n| n.rect()))
            .min_by(|a, b| a.min.x.total_cmp(&b.min.x))
            .expect("a section header")
            .center();
        common::click_at(&mut harness, at);
        harness.run();
        seen.push((header, edge(&harness)));
    }
    for method in Method::ALL {
        harness.state_mut().shared.method = method;
        for _ in 0..4 {
            harness.step();
        }
        seen.push((method.name(), edge(&harness)));
        let (top, bottom) = (
            harness.get_by_label("Undo").rect().min.y,
            harness.get_by_label("Viewport").rect().max.y,
        );
        for role in [
            Role::Button,
            Role::TextInput,
            Role::SpinButton,
            Role::Slider,
            Role::CheckBox,
            Role::ComboBox,
        ] {
            for node in harness.query_all(by().role(role)) {
                let rect = node.rect();
                if rect.min.x < width && rect.min.y >= top && rect.max.y <= bottom {
                    assert!(
                        rect.max.x <= width,
                        "{}: a {role:?} at {rect:?} reaches past the panel's edge at {width}",
                        method.name()
                    );
                }
            }
        }
    }
    assert!(
        seen.iter().all(|&(_, x)| x == width),
        "the panel's edge moved: {width} then {seen:?}"
    );
}
