//! The built-in presets for the global methods (docs/presets.md): the
//! Cornell box, the Cornell box with spheres and the lecture's scene under
//! an area light. They are built in, lit by their emitters alone, solve by
//! radiosity, and the Cornell box bleeds its walls' colors onto its floor.

mod common;

use std::path::Path;

use egui_kittest::kittest::Queryable;
use glam::DVec3;
use shadelab::global::radiosity::{self, Settings, Solved};
use shadelab::jobs::Progress;
use shadelab::mesh::SceneMeshes;
use shadelab::scene::Scene;
use shadelab::scene::preset::{Preset, builtin_presets, load_preset, save_preset};

const GLOBAL: [&str; 3] = [
    "Cornell box",
    "Cornell box with spheres",
    "Lecture scene, area light",
];

/// The published box's inner width, x (the red wall is at its far end).
const BOX_WIDTH: f64 = 0.556;

fn builtin(name: &str) -> Scene {
    match builtin_presets().into_iter().find(|(n, _)| *n == name) {
        Some((_, Preset::Scene(scene))) => scene,
        other => panic!("{name}: not a built-in scene: {other:?}"),
    }
}

fn from_file(path: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    match load_preset(&path) {
        Ok(Preset::Scene(scene)) => scene,
        other => panic!("{}: {other:?}", path.display()),
    }
}

fn solve(scene: &Scene, max_patch_area: f64) -> Solved {
    let meshes = SceneMeshes::build(scene).expect("meshes build");
    let settings = Settings {
        max_patch_area: Some(max_patch_area),
        ..Settings::default()
    };
    radiosity::solve_scene(scene, &meshes, 0.0, settings, &Progress::default())
        .expect("solves")
        .expect("not cancelled")
}

#[test]
fn the_global_presets_are_built_in_and_lit_by_their_emitters_alone() {
    for name in GLOBAL {
        let scene = builtin(name);
        assert_eq!(scene.lights, vec![], "{name}: no delta lights");
        assert!(
            scene
                .objects
                .iter()
                .any(|o| o.material.emissive.min_element() > 0.0),
            "{name}: an area light"
        );
    }
    // The box's model on disk, too: without `lights = []` it got the
    // lecture's two orbiting point lights.
    assert_eq!(
        from_file("presets/cornell-box/cornell-box.toml").lights,
        vec![]
    );
    let spheres = builtin("Cornell box with spheres");
    let material = |name: &str| {
        &spheres
            .objects
            .iter()
            .find(|o| o.name == name)
            .unwrap_or_else(|| panic!("{name}"))
            .material
    };
    let (mirror, glass) = (material("mirror sphere"), material("glass sphere"));
    assert!(mirror.mirror.min_element() > 0.99 && mirror.diffuse.max_element() == 0.0);
    assert!(glass.transmission.min_element() > 0.99 && glass.ior == 1.5);
}

#[test]
fn the_editor_lists_and_loads_each_global_preset() {
    let mut harness = common::editor(Scene::default());
    harness.get_by_label("Presets").click();
    harness.run();
    for name in GLOBAL {
        harness.get_by_label(name).click();
        harness.run();
        assert_eq!(harness.state().shared.scene, builtin(name), "{name}");
        // The status bar: none of the default's two lights came along.
        harness.get_by_label_contains("0 lights");
    }
}

#[test]
fn an_empty_light_list_is_saved_and_read_back() {
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("box.toml");
    let preset = Preset::Scene(builtin("Cornell box"));
    save_preset(&path, &preset).expect("saves");
    let text = std::fs::read_to_string(&path).expect("reads");
    assert!(text.contains("lights = []"), "{text}");
    assert_eq!(load_preset(&path).expect("loads"), preset);
    // The key is what keeps the default's lights out.
    std::fs::write(&path, text.replace("lights = []", "")).expect("writes");
    let Preset::Scene(scene) = load_preset(&path).expect("loads") else {
        panic!("a scene");
    };
    assert_eq!(scene.lights, Scene::default().lights);
}

#[test]
fn every_global_preset_solves_by_radiosity_at_coarse_patches() {
    for name in GLOBAL {
        let scene = builtin(name);
        let meshes = SceneMeshes::build(&scene).expect("meshes build");
        let surface: f64 = radiosity::surfaces(&scene, &meshes)
            .expect("surfaces")
            .iter()
            .map(|s| s.area())
            .sum();
        let solved = solve(&scene, surface / 100.0);
        let radiance = &solved.solution.radiance;
        let residual = radiosity::residual(&solved.patches, &solved.factors, radiance);
        println!(
            "{name}: {} patches, residual {residual:.1e}",
            radiance.len()
        );
        assert_eq!(solved.warnings, Vec::<String>::new(), "{name}");
        assert!(
            radiance
                .iter()
                .all(|b| b.is_finite() && b.min_element() >= 0.0),
            "{name}"
        );
        assert!(residual < 1e-6, "{name}");
        // Most patches that reflect are lit: the light reaches the scene
        // (the spheres' mirror and glass reflect nothing here, Kd = 0).
        let reflecting: Vec<_> = solved
            .patches
            .iter()
            .zip(radiance)
            .filter(|(p, _)| p.emission == DVec3::ZERO && p.reflectance.max_element() > 0.0)
            .collect();
        let lit = reflecting
            .iter()
            .filter(|(_, b)| b.max_element() > 1e-3)
            .count();
        assert!(
            lit * 4 > reflecting.len() * 3,
            "{name}: {lit} of {} patches lit",
            reflecting.len()
        );
    }
}

/// The floor's patches within 0.12 m of the red wall (x near the width)
/// and of the green wall (x near 0): their radiance summed, and the mean
/// radiance of the whole floor.
fn floor_near_walls(solved: &Solved) -> (DVec3, DVec3, DVec3) {
    let (mut red, mut green, mut all, mut area) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 0.0);
    for (patch, b) in solved.patches.iter().zip(&solved.solution.radiance) {
        if patch.normal.y < 0.99 || patch.centroid.y.abs() > 1e-6 {
            continue;
        }
        all += *b * patch.area;
        area += patch.area;
        if patch.centroid.x > BOX_WIDTH - 0.12 {
            red += *b * patch.area;
        } else if patch.centroid.x < 0.12 {
            green += *b * patch.area;
        }
    }
    assert!(area > 0.3, "the floor is found: {area} m²");
    (red, green, all / area)
}

#[test]
fn the_cornell_box_bleeds_its_red_wall_onto_the_floor() {
    let ratio = |c: DVec3| c.x / c.y;
    let mut means = Vec::new();
    for (what, scene) in [
        ("built in", builtin("Cornell box")),
        (
            "OBJ model",
            from_file("presets/cornell-box/cornell-box.toml"),
        ),
    ] {
        let (red, green, mean) = floor_near_walls(&solve(&scene, 0.004));
        println!(
            "{what}: floor R/G by the red wall {:.3}, by the green wall {:.3}, mean {mean:.4}",
            ratio(red),
            ratio(green)
        );
        // The light on the white floor alone gives R/G = 0.725 / 0.71 of
        // 17 / 12 = 1.45 on both sides: the red wall raises it (measured
        // 2.07, and 1.39 with that wall turned outwards), the green lowers it
        // (1.26).
        let direct = ratio(DVec3::new(0.725 * 17.0, 0.71 * 12.0, 0.0));
        assert!(ratio(red) > 1.25 * direct, "{what}");
        assert!(ratio(green) < direct, "{what}");
        assert!(ratio(red) > 1.5 * ratio(green), "{what}");
        means.push(mean);
    }
    // The fitted planes and cubes light the floor as the published model does.
    let difference = (means[0] - means[1]).abs() / means[1];
    assert!(difference.max_element() < 0.03, "{difference}");
}
