//! The editor's files: presets opened from the File menu and by drag and
//! drop, the built-in library, atomic saves, and errors that change nothing.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use egui::{Key, Modifiers};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable, by};
use shadelab::app::EditorApp;
use shadelab::scene::preset::{Preset, load_preset, save_preset};
use shadelab::scene::{Scene, ShadingMode};

fn editor() -> Harness<'static, EditorApp> {
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .wgpu()
        .build_eframe(|cc| EditorApp::new(cc, Scene::default()));
    harness.run();
    harness
}

/// Opens the File menu entry `entry` and answers its dialog with `path`.
fn file_dialog(harness: &mut Harness<'static, EditorApp>, entry: &str, path: &Path, verb: &str) {
    harness.get_by_label("File").click();
    harness.run();
    harness.get_by_label_contains(entry).click();
    harness.run();
    assert!(
        harness.state().file_dialog.is_some(),
        "{entry} opens a dialog"
    );
    let field = || by().role(egui::accesskit::Role::TextInput).label("Path");
    harness.get(field()).click();
    harness.run();
    harness.key_press_modifiers(Modifiers::COMMAND, Key::A);
    harness
        .get(field())
        .type_text(path.to_str().expect("utf-8"));
    harness.run();
    harness.get_by_label(verb).click();
    harness.run();
    assert!(harness.state().file_dialog.is_none(), "the dialog closes");
}

fn phong_scene() -> Scene {
    let mut scene = Scene {
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    scene.objects[1].material.shininess = 200.0;
    scene.lights.truncate(1);
    scene
}

#[test]
fn a_preset_opens_from_the_file_menu() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("phong.toml");
    save_preset(&path, &Preset::Scene(phong_scene())).expect("saved");
    let mut harness = editor();
    file_dialog(&mut harness, "Open preset…", &path, "Open");
    let app = harness.state();
    assert_eq!(app.scene, phong_scene());
    assert_eq!(app.current_file.as_deref(), Some(path.as_path()));
    assert!(app.errors.is_empty(), "{:?}", app.errors);
}

#[test]
fn a_broken_preset_is_reported_with_its_line_and_changes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("broken.toml");
    let text = save_text(&phong_scene()).replace("shininess = 200.0", "shininess = -3.0");
    std::fs::write(&path, text).expect("written");
    let mut harness = editor();
    file_dialog(&mut harness, "Open preset…", &path, "Open");
    let app = harness.state();
    assert_eq!(app.scene, Scene::default(), "nothing changed");
    let error = app.errors.first().expect("an error is shown");
    let location = format!("{}:", path.display());
    assert!(
        error.starts_with(&location) && error.contains("shininess"),
        "{error}"
    );
    let line: usize = error[location.len()..]
        .split(':')
        .next()
        .and_then(|l| l.parse().ok())
        .expect("a line number");
    assert!(line > 1, "{error}");
    harness.get_by_label_contains("shininess").rect(); // in the window
}

fn save_text(scene: &Scene) -> String {
    shadelab::scene::preset::to_toml(&Preset::Scene(scene.clone())).expect("serializes")
}

#[test]
fn save_as_then_save_keeps_the_previous_version_as_bak() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("mine.toml");
    let mut harness = editor();
    file_dialog(&mut harness, "Save as…", &path, "Save");
    assert_eq!(
        load_preset(&path).expect("saved"),
        Preset::Scene(Scene::default())
    );
    assert!(!harness.state().unsaved());

    harness.key_press(Key::Space); // Gouraud -> Phong
    harness.run();
    assert!(harness.state().unsaved());
    harness.key_press_modifiers(Modifiers::COMMAND, Key::S);
    harness.run();
    let Preset::Scene(saved) = load_preset(&path).expect("saved again") else {
        panic!("a scene")
    };
    assert_eq!(saved.shading, ShadingMode::Phong);
    let bak = PathBuf::from(format!("{}.bak", path.display()));
    assert_eq!(
        load_preset(&bak).expect("the previous version"),
        Preset::Scene(Scene::default())
    );
    assert!(!harness.state().unsaved());
}

#[test]
fn a_builtin_material_changes_the_selected_object_and_not_the_lights() {
    let mut harness = editor();
    harness.get_by_label("Presets").click();
    harness.run();
    harness.get_by_label("Gold").click();
    harness.run();
    let app = harness.state();
    let Some((_, Preset::Material(gold))) = shadelab::scene::preset::builtin_presets()
        .into_iter()
        .find(|(n, _)| *n == "Gold")
    else {
        panic!("Gold is built in")
    };
    assert_eq!(app.scene.objects[1].material, gold);
    assert_eq!(app.scene.lights, Scene::default().lights);
    assert_eq!(app.scene.objects[0], Scene::default().objects[0]);
}

#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn dropping_a_preset_and_a_model_on_the_window() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("dropped.toml");
    save_preset(&path, &Preset::Scene(phong_scene())).expect("saved");
    let mut harness = editor();
    harness
        .input_mut()
        .dropped_files
        .push(Arc::new(Dropped(path)));
    harness.run();
    assert_eq!(harness.state().scene, phong_scene());

    let teapot = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/models/teapot.obj"
    ));
    harness
        .input_mut()
        .dropped_files
        .push(Arc::new(Dropped(teapot)));
    harness.run();
    let meshes = harness.state().meshes().expect("meshes");
    assert_eq!(
        meshes.0[1].triangle_count(),
        6320,
        "the teapot stands on the plane"
    );
    assert!(
        !harness.get_by_label("Undo").accesskit_node().is_disabled(),
        "undoable"
    );
}

#[test]
fn a_model_with_materials_stands_as_one_object_per_material() {
    let model = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/models/two_materials.obj"
    ));
    let mut harness = editor();
    harness
        .input_mut()
        .dropped_files
        .push(Arc::new(Dropped(model)));
    harness.run();
    let app = harness.state();
    let names: Vec<&str> = app.scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        names,
        ["plane", "two_materials: red", "two_materials: blue"]
    );
    assert_eq!(app.meshes().expect("meshes").0.len(), 3);
    assert!(app.errors.is_empty(), "{:?}", app.errors);
}

/// The viewport draws the meshes of the scene just opened, not the ones it
/// had (a preset that replaces the cube with a sphere shows a sphere).
#[test]
fn an_opened_scene_is_drawn_with_its_own_meshes() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("sphere.toml");
    let mut scene = Scene::default();
    shadelab::scene::subject::set_subject(&mut scene, &shadelab::scene::subject::Subject::Sphere);
    save_preset(&path, &Preset::Scene(scene.clone())).expect("saved");
    let mut harness = editor();
    harness.state_mut().open_preset(&path);
    harness.run();
    let shown = harness.state().viewport_image().expect("rendered");
    let mut renderer =
        shadelab::render::Renderer::new_headless_on(wgpu::Backends::VULKAN).expect("lavapipe");
    let target = renderer
        .create_target(
            shown.width(),
            shown.height(),
            shadelab::render::TargetFormat::Rgba8,
        )
        .expect("target");
    let meshes = shadelab::mesh::SceneMeshes::build(&scene).expect("meshes");
    renderer
        .render(&scene, &meshes, 0.0, &target)
        .expect("render");
    assert_eq!(renderer.read_rgba8(&target).expect("readback"), shown);
}
