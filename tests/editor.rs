//! The editor driven through its accessibility tree (egui_kittest on lavapipe).

mod common;

use common::{drag, editor};

use egui::{Key, Modifiers};
use egui_kittest::kittest::{NodeT, Queryable, by};
use egui_kittest::{Harness, SnapshotOptions};
use glam::Vec3;
use shadelab::app::EditorApp;
use shadelab::scene::{Light, LightKind, MAX_LIGHTS, Material, Scene, ShadingMode};

fn viewport(harness: &Harness<'_, EditorApp>) -> image::RgbaImage {
    harness
        .state()
        .viewport_image()
        .expect("the viewport has rendered")
}

/// [`common::lone_sphere`] in a plastic of `shininess`, its light with an
/// ambient part.
fn sphere_scene(shininess: f32) -> Scene {
    let mut scene = common::lone_sphere();
    scene.objects[0].material = Material {
        ambient: Vec3::splat(0.2),
        diffuse: Vec3::splat(0.5),
        specular: Vec3::ONE,
        emissive: Vec3::ZERO,
        shininess,
        use_vertex_colors: false,
        ..Material::default()
    };
    scene.lights[0].ambient = Vec3::splat(0.3);
    scene
}

fn bright_pixels(image: &image::RgbaImage) -> usize {
    image.pixels().filter(|p| p.0[0] > 200).count()
}

#[test]
fn space_cycles_the_shading_modes_and_the_viewport_follows() {
    let mut harness = editor(Scene::default());
    assert_eq!(harness.state().shared.scene.shading, ShadingMode::Gouraud);
    let mut previous = viewport(&harness);
    for expected in [ShadingMode::Phong, ShadingMode::Flat, ShadingMode::Gouraud] {
        harness.key_press(Key::Space);
        harness.run();
        assert_eq!(harness.state().shared.scene.shading, expected);
        let image = viewport(&harness);
        assert_ne!(image, previous, "{expected:?} must look different");
        previous = image;
    }
}

#[test]
fn space_types_into_a_field_instead_of_cycling() {
    let mut harness = editor(Scene::default());
    let field = || by().role(egui::accesskit::Role::TextInput);
    harness.get(field()).scroll_to_me();
    harness.run();
    harness.get(field()).click();
    harness.run();
    harness.key_press(Key::Space);
    harness.get(field()).type_text("a b");
    harness.run();
    assert_eq!(harness.state().shared.scene.shading, ShadingMode::Gouraud);
    assert_eq!(harness.get(field()).value().as_deref(), Some("a b"));
}

#[test]
fn dragging_shininess_shrinks_the_highlight_and_one_undo_restores_it() {
    let mut harness = editor(sphere_scene(4.0));
    let wide = bright_pixels(&viewport(&harness));
    let slider = harness
        .get(
            by().label("Shininess s")
                .role(egui::accesskit::Role::Slider),
        )
        .rect();
    drag(
        &mut harness,
        slider.left_center() + egui::vec2(2.0, 0.0),
        slider.right_center(),
    );
    let shininess = harness.state().shared.scene.objects[0].material.shininess;
    assert!(shininess > 1000.0, "dragged to the right end: {shininess}");
    let narrow = bright_pixels(&viewport(&harness));
    assert!(
        narrow * 4 < wide,
        "the highlight shrinks: {wide} -> {narrow} bright pixels"
    );

    harness.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    harness.run();
    assert_eq!(
        harness.state().shared.scene.objects[0].material.shininess,
        4.0,
        "one undo undoes the whole drag"
    );
    assert_eq!(bright_pixels(&viewport(&harness)), wide);
    harness.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    harness.run();
    assert_eq!(
        harness.state().shared.scene.objects[0].material.shininess,
        shininess,
        "redo"
    );
}

#[test]
fn adding_lights_stops_at_the_maximum_and_removing_works() {
    let mut harness = editor(Scene::default());
    for _ in 0..MAX_LIGHTS + 3 {
        harness.get_by_label("Add light").click();
        harness.run();
    }
    assert_eq!(harness.state().shared.scene.lights.len(), MAX_LIGHTS);
    assert!(
        harness
            .get_by_label("Add light")
            .accesskit_node()
            .is_disabled()
    );

    let second = harness.state().shared.scene.lights[1].clone();
    harness.get_by_label("Remove light 1").click();
    harness.run();
    assert_eq!(harness.state().shared.scene.lights.len(), MAX_LIGHTS - 1);
    assert_eq!(harness.state().shared.scene.lights[0], second);
    assert!(
        !harness
            .get_by_label("Add light")
            .accesskit_node()
            .is_disabled()
    );
}

#[test]
fn specular_only_is_black_where_n_dot_l_is_not_positive() {
    let mut harness = editor(sphere_scene(16.0));
    harness.get_by_label("Specular only").click();
    harness.run();
    let image = viewport(&harness);
    let (w, h) = image.dimensions();
    // Screen x left of the centre is world x < 0 on the sphere: N·L = N.x < 0.
    let margin = w / 100 + 2;
    let lit_left = (0..h)
        .flat_map(|y| (0..w / 2 - margin).map(move |x| (x, y)))
        .filter(|&(x, y)| image.get_pixel(x, y).0[..3] != [0, 0, 0])
        .count();
    assert_eq!(lit_left, 0, "no specular where N·L <= 0");
    let highlight = image.pixels().filter(|p| p.0[0] > 128).count();
    assert!(
        highlight > 50,
        "the highlight is there on the lit side ({highlight} pixels)"
    );
}

#[test]
fn an_idle_editor_renders_no_frames_and_a_playing_one_does() {
    let mut harness = editor(Scene::default());
    let settled = harness.state().shared.stats.rendered_frames;
    assert!(settled >= 1);
    harness.run_steps(30);
    assert_eq!(
        harness.state().shared.stats.rendered_frames,
        settled,
        "paused, no input: no frames"
    );

    harness.key_press(Key::P);
    harness.run_steps(10);
    assert!(harness.state().shared.playing);
    let playing = harness.state().shared.stats.rendered_frames - settled;
    assert!(
        playing >= 9,
        "playing renders every frame ({playing} of 10)"
    );
}

#[test]
fn the_window_matches_its_snapshot() {
    let mut harness = editor(Scene::default());
    // The frame time changes from run to run.
    let timing = harness.get(by().label_contains(" ms")).rect();
    harness.mask(timing);
    harness.snapshot_options(
        "editor_default",
        &SnapshotOptions::new().threshold(0.6).max_failed_pixels(0),
    );
}

#[test]
fn a_model_that_fails_to_load_is_reported_and_the_scene_kept() {
    let mut harness = editor(Scene::default());
    let field = || by().role(egui::accesskit::Role::TextInput);
    harness.get(field()).scroll_to_me();
    harness.run();
    harness.get(field()).click();
    harness.run();
    harness.get(field()).type_text("/nonexistent/model.obj");
    harness.run();
    harness.get_by_label("Load OBJ").click();
    harness.run();
    let app = harness.state();
    assert_eq!(app.shared.scene, Scene::default(), "the scene is kept");
    assert!(
        app.shared
            .errors
            .iter()
            .any(|e| e.contains("/nonexistent/model.obj") && e.contains("no such file")),
        "{:?}",
        app.shared.errors
    );
    harness
        .get_by_label_contains("/nonexistent/model.obj")
        .rect(); // shown in the window

    let suzanne = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/models/suzanne.obj");
    harness.get(field()).click();
    harness.run();
    harness.key_press_modifiers(Modifiers::COMMAND, Key::A);
    harness.get(field()).type_text(suzanne);
    harness.run();
    harness.get_by_label("Load OBJ").click();
    harness.run();
    let app = harness.state();
    assert_eq!(app.meshes().expect("meshes").0[1].triangle_count(), 968);
    assert_ne!(
        app.shared.scene.camera,
        Scene::default().camera,
        "framed on the model"
    );
}

#[test]
fn switching_shading_modes_builds_no_pipeline_after_warm_up() {
    let mut harness = editor(Scene::default());
    let built = harness
        .state()
        .render_stats()
        .expect("a renderer")
        .pipelines_built;
    assert!(built >= 3, "every mode was built at start ({built})");
    for _ in 0..3 {
        harness.key_press(Key::Space);
        harness.run();
    }
    assert_eq!(
        harness
            .state()
            .render_stats()
            .expect("a renderer")
            .pipelines_built,
        built
    );
}

#[test]
fn dragging_a_light_gizmo_moves_the_light_and_undo_puts_it_back() {
    let scene = Scene {
        lights: vec![Light::point(Vec3::new(1.5, 2.0, 1.0), Vec3::ONE)],
        ..Scene::default()
    };
    let mut harness = editor(scene);
    let before = harness.state().shared.scene.clone();
    let gizmo = harness.get_by_label("Light 1 gizmo").rect();
    drag(
        &mut harness,
        gizmo.center(),
        gizmo.center() + egui::vec2(80.0, -40.0),
    );
    let after = harness.state().shared.scene.clone();
    let LightKind::Point { position } = after.lights[0].kind else {
        panic!("still a point light")
    };
    let LightKind::Point { position: old } = before.lights[0].kind else {
        panic!("a point light")
    };
    assert!(
        (position - old).length() > 0.2,
        "moved from {old} to {position}"
    );
    assert!(
        position.y > old.y,
        "dragged up on screen: {old} -> {position}"
    );
    assert_eq!(
        after.camera, before.camera,
        "the drag moved the light, not the camera"
    );
    assert_ne!(viewport(&harness), {
        harness.key_press_modifiers(Modifiers::COMMAND, Key::Z);
        harness.run();
        viewport(&harness)
    });
    assert_eq!(
        harness.state().shared.scene,
        before,
        "one undo puts it back"
    );
}

#[test]
fn the_plots_show_the_lobe_half_width_and_the_cut_off() {
    let mut harness = editor(Scene::default());
    harness.get_by_label("Plots").scroll_to_me();
    harness.run();
    harness.get_by_label("Plots").click();
    harness.run();
    // The cube's shininess, 32: the half-width of SPEC's lobe cos^s.
    let half_width = 0.5f64.powf(1.0 / 32.0).acos().to_degrees();
    harness
        .get_by_label_contains(&format!("half-width acos(0.5^(1/s)) = {half_width:.2}°"))
        .rect();
    harness
        .get_by_label_contains("below 1/512 of full past d =")
        .rect();
}

#[test]
fn the_compare_view_splits_the_viewport_by_shading_mode() {
    let mut harness = editor(Scene::default());
    let whole = viewport(&harness);
    harness.get_by_label("with Flat").scroll_to_me();
    harness.run();
    harness.get_by_label("with Flat").click();
    harness.run();
    let left = viewport(&harness);
    let right = harness
        .state()
        .shared
        .compared_image()
        .expect("the right half rendered");
    assert_eq!(left.dimensions(), right.dimensions());
    assert!(left.width() * 2 <= whole.width() && left.width() * 2 + 8 >= whole.width());
    assert_ne!(left, right, "Gouraud on the left, Flat on the right");
    // The right half is the scene in Flat shading, from the same camera.
    let flat = Scene {
        shading: ShadingMode::Flat,
        ..Scene::default()
    };
    let mut renderer =
        shadelab::render::Renderer::new_headless_on(wgpu::Backends::VULKAN).expect("lavapipe");
    let target = renderer
        .create_target(
            right.width(),
            right.height(),
            shadelab::render::TargetFormat::Rgba8,
        )
        .expect("target");
    let meshes = shadelab::mesh::SceneMeshes::build(&flat).expect("meshes");
    renderer
        .render(&flat, &meshes, 0.0, &target)
        .expect("render");
    assert_eq!(renderer.read_rgba8(&target).expect("readback"), right);
}

#[test]
fn clicking_a_pixel_probes_it_and_its_total_matches_the_viewport() {
    let mut harness = editor(Scene::default());
    let rect = harness.get_by_label("Viewport").rect();
    let at = rect.center() + egui::vec2(0.0, rect.height() * 0.25); // the lit plane
    harness.hover_at(at);
    harness.step();
    harness.drag_at(at);
    harness.step();
    harness.drop_at(at);
    harness.run();
    let app = harness.state();
    let state = app.probe.as_ref().expect("a probe");
    let probe = state.result.as_ref().expect("the plane is there");
    let gpu = state.gpu.expect("the GPU pixel");
    let image = viewport(&harness);
    assert_eq!(image.get_pixel(state.pixel.0, state.pixel.1).0[..3], gpu);
    for (c, g) in probe.pixel.to_array().iter().zip(gpu) {
        assert!(
            (c * 255.0 - f64::from(g)).abs() <= 1.0,
            "{} vs {gpu:?}",
            probe.pixel
        );
    }
    let lights: Vec<_> = app
        .shared
        .scene
        .lights
        .iter()
        .filter_map(|l| shadelab::shading::ShadingLight::from_light(l, app.shared.time))
        .collect();
    for point in &probe.points {
        let expected = shadelab::shading::shade(
            point.p,
            point.n,
            app.shared.scene.camera.eye().as_dvec3(),
            &point.material,
            &lights,
            app.shared.scene.specular_model,
        );
        assert_eq!(
            point.terms, expected,
            "the probe's numbers are shading.rs's"
        );
    }
    harness.get_by_label_contains("GPU pixel =").rect(); // shown in the window
}

#[test]
fn the_diagnostics_overlay_turns_on_with_its_legend() {
    let mut harness = editor(Scene::default());
    harness.get_by_label("Diagnostics overlay").scroll_to_me();
    harness.run();
    harness.get_by_label("Diagnostics overlay").click();
    harness.run();
    assert!(harness.state().shared.show_diagnostics);
    harness
        .get_by_label_contains("N·L <= 0 for every light")
        .rect();
    harness.get_by_label_contains("saturated").rect();
}

#[test]
fn the_error_heatmap_turns_on_with_its_scale() {
    let mut harness = editor(Scene::default());
    harness.get_by_label("Error heatmap").scroll_to_me();
    harness.run();
    harness.get_by_label("Error heatmap").click();
    harness.run();
    assert!(harness.state().shared.show_heatmap);
    harness.get_by_label_contains("16/255 and more").rect();
}
