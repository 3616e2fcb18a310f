//! The materials of the global methods (SPEC.md 8.1): mirror `Km`,
//! transmission `Kt` and `ior`, which the local modes ignore, and the
//! energy rule `Kd + Ks + Km + Kt <= 1`.

mod common;

use glam::Vec3;
use shadelab::scene::{Material, Scene, ShadingMode};

/// The lecture's scene with every object a mirror and glass at once.
fn mirrored(scene: &Scene) -> Scene {
    let mut scene = scene.clone();
    for object in &mut scene.objects {
        object.material.mirror = Vec3::new(0.9, 0.5, 0.1);
        object.material.transmission = Vec3::splat(0.7);
        object.material.ior = 2.4;
    }
    scene
}

#[test]
fn the_local_modes_ignore_mirror_transmission_and_ior() {
    let mut renderer = common::vulkan_renderer();
    for shading in ShadingMode::ALL {
        let scene = Scene {
            shading,
            ..Scene::default()
        };
        let glass = mirrored(&scene);
        assert_ne!(glass.objects[1].material, scene.objects[1].material);
        assert_eq!(
            common::cpu(&glass, 48).to_rgba8(),
            common::cpu(&scene, 48).to_rgba8(),
            "CPU reference, {shading:?}"
        );
        assert_eq!(
            common::gpu_rgba8(&mut renderer, &glass, 48),
            common::gpu_rgba8(&mut renderer, &scene, 48),
            "GPU, {shading:?}"
        );
    }
    // The defaults are SPEC.md 8.1's.
    let m = Material::default();
    assert_eq!(
        (m.mirror, m.transmission, m.ior),
        (Vec3::ZERO, Vec3::ZERO, 1.5)
    );
}

fn warning(diffuse: Vec3, specular: Vec3, mirror: Vec3, transmission: Vec3) -> Option<String> {
    Material {
        diffuse,
        specular,
        mirror,
        transmission,
        ..Material::default()
    }
    .energy_warning()
}

#[test]
fn a_material_that_sends_on_more_than_it_receives_is_named_in_words() {
    let zero = Vec3::ZERO;
    assert_eq!(
        warning(Vec3::splat(0.25), zero, Vec3::splat(0.25), Vec3::splat(0.5)),
        None
    );
    // Decimals that sum to 1 only within f32's rounding.
    assert_eq!(
        warning(Vec3::splat(0.6), Vec3::splat(0.4), zero, zero),
        None
    );
    assert_eq!(
        warning(
            Vec3::new(0.5, 0.5, 0.2),
            zero,
            Vec3::new(0.2, 0.7, 0.2),
            zero
        )
        .as_deref(),
        Some(
            "reflects more light than it receives: Kd + Ks + Km + Kt = (0.7, 1.2, 0.4), over 1 \
             in channel g"
        )
    );
    let two = warning(Vec3::new(0.8, 0.8, 0.1), Vec3::splat(0.3), zero, zero).expect("over");
    assert!(
        two.ends_with("(1.1, 1.1, 0.4), over 1 in channels r and g"),
        "{two}"
    );
    let glass = warning(zero, Vec3::splat(0.04), zero, Vec3::ONE).expect("over");
    assert!(
        glass.ends_with("(1.04, 1.04, 1.04), over 1 in every channel"),
        "{glass}"
    );
    // The lecture's cube: Kd + Ks = (1.8, 1.45, 1.2).
    let cube = &Scene::default().objects[1].material;
    assert!(
        cube.energy_warning()
            .is_some_and(|w| w.contains("(1.8, 1.45, 1.2)"))
    );
}

#[test]
fn the_panel_edits_mirror_glass_and_ior_and_warns_beside_the_material() {
    use egui::{Key, Modifiers};
    use egui_kittest::kittest::{Queryable, by};

    let mut scene = Scene::default();
    scene.objects[1].material = Material {
        diffuse: Vec3::splat(0.3),
        specular: Vec3::ZERO,
        ..Material::default()
    };
    let mut harness = common::editor(scene);
    // The rule is said where a global method is shown.
    harness.state_mut().shared.method = shadelab::app::Method::RayTracing;
    harness.run();
    let warned = |h: &egui_kittest::Harness<'_, shadelab::app::EditorApp>| {
        h.query_by_label_contains("reflects more light than it receives")
            .is_some()
    };
    assert!(
        !warned(&harness),
        "the cube (selected) with Kd 0.3 conserves energy"
    );
    harness.get_by_label("Mirror and glass").click();
    harness.run();
    let type_into =
        |h: &mut egui_kittest::Harness<'_, shadelab::app::EditorApp>, label: &str, text: &str| {
            let field = || by().label(label).role(egui::accesskit::Role::SpinButton);
            h.get(field()).click();
            h.run();
            h.key_press_modifiers(Modifiers::COMMAND, Key::A);
            h.get(field()).type_text(text);
            h.key_press(Key::Enter);
            h.run();
        };
    type_into(&mut harness, "Mirror Km g", "0.9");
    type_into(&mut harness, "Transmission Kt b", "0.25");
    type_into(&mut harness, "Index of refraction", "1.33");
    let m = harness.state().shared.scene.objects[1].material.clone();
    assert_eq!(
        (m.mirror, m.transmission, m.ior),
        (Vec3::new(0.0, 0.9, 0.0), Vec3::new(0.0, 0.0, 0.25), 1.33)
    );
    // Kd 0.3 + Km 0.9 = 1.2 in g.
    assert!(warned(&harness));
    assert!(
        harness
            .query_by_label_contains("(0.3, 1.2, 0.55), over 1 in channel g")
            .is_some()
    );
    // The local model shows any material as it is, without the warning.
    harness.state_mut().shared.method = shadelab::app::Method::Local;
    harness.run();
    assert!(!warned(&harness), "the local model warns of no energy rule");
    // Out of range is held to the range.
    type_into(&mut harness, "Index of refraction", "50");
    assert_eq!(harness.state().shared.scene.objects[1].material.ior, 10.0);
}

#[test]
fn the_crease_angle_is_set_for_every_part_of_a_model_in_the_panel() {
    use egui_kittest::kittest::Queryable;
    use shadelab::scene::preset::{Preset, load_preset};
    use shadelab::scene::{MeshSource, Normals};

    let Preset::Scene(scene) =
        load_preset(std::path::Path::new("presets/cornell-box/cornell-box.toml")).expect("loads")
    else {
        panic!("a scene");
    };
    // Tall enough that the Scene section is on screen.
    let mut harness = common::editor_sized(scene, egui::vec2(1280.0, 2000.0));
    let normals = |h: &egui_kittest::Harness<'_, shadelab::app::EditorApp>| -> Vec<Normals> {
        h.state()
            .shared
            .scene
            .objects
            .iter()
            .filter_map(|o| match &o.mesh {
                MeshSource::Obj { normals, .. } => Some(*normals),
                _ => None,
            })
            .collect()
    };
    assert_eq!(normals(&harness), vec![Normals::default(); 6]);
    harness.get_by_label("Recompute").click();
    harness.run();
    let slider = harness
        .get(
            egui_kittest::kittest::by()
                .label("cornell-box.obj crease")
                .role(egui::accesskit::Role::Slider),
        )
        .rect();
    harness.drag_at(slider.right_center() - egui::vec2(2.0, 0.0));
    harness.step();
    harness.drop_at(slider.right_center() - egui::vec2(2.0, 0.0));
    harness.run();
    let set = normals(&harness);
    assert!(
        set.iter().all(|n| *n == set[0]),
        "one setting for the model: {set:?}"
    );
    assert!(
        set[0].recompute && set[0].crease_deg > 170.0,
        "{:?}",
        set[0]
    );
}
