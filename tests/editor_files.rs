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
        harness.state().files.dialog.is_some(),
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
    assert!(harness.state().files.dialog.is_none(), "the dialog closes");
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
    assert_eq!(app.shared.scene, phong_scene());
    assert_eq!(app.files.current_file.as_deref(), Some(path.as_path()));
    assert!(app.shared.errors.is_empty(), "{:?}", app.shared.errors);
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
    assert_eq!(app.shared.scene, Scene::default(), "nothing changed");
    let error = app.shared.errors.first().expect("an error is shown");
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
    assert_eq!(app.shared.scene.objects[1].material, gold);
    assert_eq!(app.shared.scene.lights, Scene::default().lights);
    assert_eq!(app.shared.scene.objects[0], Scene::default().objects[0]);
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
    assert_eq!(harness.state().shared.scene, phong_scene());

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
    let names: Vec<&str> = app
        .shared
        .scene
        .objects
        .iter()
        .map(|o| o.name.as_str())
        .collect();
    assert_eq!(
        names,
        ["plane", "two_materials: red", "two_materials: blue"]
    );
    assert_eq!(app.meshes().expect("meshes").0.len(), 3);
    assert!(app.shared.errors.is_empty(), "{:?}", app.shared.errors);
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

/// Scrolls `label` into view and clicks it.
fn press(harness: &mut Harness<'static, EditorApp>, label: &str) {
    harness.get_by_label(label).scroll_to_me();
    harness.run();
    harness.get_by_label(label).click();
    harness.run();
}

fn open_menu_entry(harness: &mut Harness<'static, EditorApp>, entry: &str) {
    harness.get_by_label("File").click();
    harness.run();
    harness.get_by_label_contains(entry).click();
    harness.run();
}

/// A mouse click at `pos`, wherever it lands.
fn click_at(harness: &mut Harness<'static, EditorApp>, pos: egui::Pos2) {
    harness.hover_at(pos);
    for pressed in [true, false] {
        harness.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
    }
    harness.run();
}

/// Runs frames until the editor is idle, and returns the window commands
/// it sent on the way (kittest runs no real window to obey them).
fn run_collecting_commands(
    harness: &mut Harness<'static, EditorApp>,
) -> Vec<egui::ViewportCommand> {
    let mut commands = Vec::new();
    for _ in 0..50 {
        harness.step();
        let output = &harness.output().viewport_output[&egui::ViewportId::ROOT];
        commands.extend(output.commands.iter().cloned());
        if output.repaint_delay != std::time::Duration::ZERO {
            break;
        }
    }
    commands
}

/// What the window's close button does: a close request, as eframe sends it.
fn request_close(harness: &mut Harness<'static, EditorApp>) -> Vec<egui::ViewportCommand> {
    harness
        .input_mut()
        .viewports
        .entry(egui::ViewportId::ROOT)
        .or_default()
        .events
        .push(egui::ViewportEvent::Close);
    run_collecting_commands(harness)
}

/// Typed as a keyboard types: each key's press, its text, its release.
fn type_keys(harness: &mut Harness<'static, EditorApp>, keys: &[(Key, &str)]) {
    for &(key, text) in keys {
        harness.key_down(key);
        harness.event(egui::Event::Text(text.to_owned()));
        harness.key_up(key);
        harness.run();
    }
}

#[test]
fn the_file_dialog_takes_the_keyboard_when_it_opens() {
    let mut harness = editor();
    open_menu_entry(&mut harness, "Export material");
    type_keys(&mut harness, &[(Key::P, "p"), (Key::Space, " ")]);
    let app = harness.state();
    assert_eq!(
        app.files.dialog.as_ref().map(|d| d.path.as_str()),
        Some("p "),
        "the keys went into the path"
    );
    assert!(!app.shared.playing, "P typed into the path does not play");
    assert_eq!(
        app.shared.scene.shading,
        ShadingMode::Gouraud,
        "nor Space shade"
    );
}

#[test]
fn the_file_dialog_stays_in_place_and_closes_only_when_asked() {
    let empty = tempfile::tempdir().expect("tempdir");
    let mut harness = editor();
    // The crate's folder, full of entries, is listed first.
    open_menu_entry(&mut harness, "Save as…");
    let save = harness.get_by_label("Save").rect();
    let field = || by().role(egui::accesskit::Role::TextInput).label("Path");
    let typed = format!("{}/", empty.path().display());
    harness.get(field()).type_text(&typed);
    harness.run();
    assert_eq!(
        harness.get_by_label("Save").rect(),
        save,
        "an empty folder's list"
    );

    click_at(&mut harness, egui::pos2(8.0, 792.0));
    assert_eq!(
        harness
            .state()
            .files
            .dialog
            .as_ref()
            .map(|d| d.path.as_str()),
        Some(typed.as_str()),
        "a click beside the dialog loses nothing"
    );
    harness.key_press(Key::Escape);
    harness.run();
    assert!(harness.state().files.dialog.is_none(), "Escape cancels");
}

/// A scene from the library has no file: Ctrl+S asks where instead of
/// writing it over the file opened before.
#[test]
fn ctrl_s_after_a_builtin_scene_asks_where_to_save() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mine = dir.path().join("my.toml");
    save_preset(&mine, &Preset::Scene(phong_scene())).expect("saved");
    let mut harness = editor();
    harness.state_mut().open_preset(&mine);
    harness.run();
    press(&mut harness, "Presets");
    press(&mut harness, "Lecture scene");
    assert_eq!(harness.state().files.current_file, None, "untitled");
    harness.key_press_modifiers(Modifiers::COMMAND, Key::S);
    harness.run();
    assert_eq!(
        load_preset(&mine).expect("still there"),
        Preset::Scene(phong_scene())
    );
    assert_eq!(
        harness.state().files.dialog.as_ref().map(|d| d.action),
        Some(shadelab::app::FileAction::SavePresetAs)
    );
}

type Trigger = fn(&mut Harness<'static, EditorApp>, &Path);

/// New, the default scene, a built-in scene, Open, a dropped preset: each
/// asks before unsaved changes go; Cancel and Escape keep them.
#[test]
fn unsaved_changes_are_asked_about_before_the_scene_is_replaced() {
    let dir = tempfile::tempdir().expect("tempdir");
    let other = dir.path().join("other.toml");
    save_preset(&other, &Preset::Scene(phong_scene())).expect("saved");
    let mut harness = editor();
    press(&mut harness, "Presets");
    let triggers: [(&str, Trigger); 6] = [
        ("File › New", |h, _| open_menu_entry(h, "New")),
        ("Ctrl+N", |h, _| {
            h.key_press_modifiers(Modifiers::COMMAND, Key::N);
            h.run();
        }),
        ("Default scene", |h, _| press(h, "Default scene")),
        ("a built-in scene", |h, _| press(h, "Lecture scene")),
        ("Open", |h, path| {
            file_dialog(h, "Open preset…", path, "Open")
        }),
        ("a dropped preset", |h, path| {
            h.input_mut()
                .dropped_files
                .push(Arc::new(Dropped(path.to_owned())));
            h.run();
        }),
    ];
    for (what, trigger) in triggers {
        harness.state_mut().shared.scene.shading = ShadingMode::Flat;
        harness.run();
        assert!(harness.state().unsaved(), "{what}: a change");
        trigger(&mut harness, &other);
        assert!(harness.query_by_label("Discard").is_some(), "{what} asks");
        harness.get_by_label("Cancel").click();
        harness.run();
        trigger(&mut harness, &other);
        harness.key_press(Key::Escape);
        harness.run();
        assert!(
            harness.query_by_label("Discard").is_none(),
            "{what}: answered"
        );
        assert_eq!(
            harness.state().shared.scene.shading,
            ShadingMode::Flat,
            "{what}: Cancel and Escape keep the changes"
        );
        trigger(&mut harness, &other);
        harness.get_by_label("Discard").click();
        harness.run();
        assert_ne!(
            harness.state().shared.scene.shading,
            ShadingMode::Flat,
            "{what}: Discard replaces the scene"
        );
        assert!(!harness.state().unsaved(), "{what}");
    }
}

/// The window's close button with unsaved changes: held open, asked;
/// Save on an untitled scene asks where, saves, then closes.
#[test]
fn closing_the_window_asks_about_unsaved_changes_and_saves_them() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("kept.toml");
    let mut harness = editor();
    harness.state_mut().shared.scene.shading = ShadingMode::Flat;
    harness.run();
    let commands = request_close(&mut harness);
    assert!(
        commands.contains(&egui::ViewportCommand::CancelClose),
        "unsaved changes hold the window open: {commands:?}"
    );
    harness.run();
    harness.get_by_label("Save").click();
    harness.run();
    let field = || by().role(egui::accesskit::Role::TextInput).label("Path");
    harness
        .get(field())
        .type_text(path.to_str().expect("utf-8"));
    harness.run();
    harness.get_by_label("Save").click();
    let commands = run_collecting_commands(&mut harness);
    assert!(
        commands.contains(&egui::ViewportCommand::Close),
        "saved, then closed: {commands:?}"
    );
    let Preset::Scene(saved) = load_preset(&path).expect("saved") else {
        panic!("a scene")
    };
    assert_eq!(saved.shading, ShadingMode::Flat);
    let commands = request_close(&mut harness);
    assert!(!commands.contains(&egui::ViewportCommand::CancelClose));
}

#[test]
fn quit_asks_about_unsaved_changes_and_cancel_keeps_the_window() {
    let mut harness = editor();
    harness.state_mut().shared.scene.shading = ShadingMode::Flat;
    harness.run();
    open_menu_entry(&mut harness, "Quit");
    harness.get_by_label("Cancel").click();
    let commands = run_collecting_commands(&mut harness);
    assert!(
        !commands.contains(&egui::ViewportCommand::Close),
        "{commands:?}"
    );
    open_menu_entry(&mut harness, "Quit");
    harness.get_by_label("Discard").click();
    let commands = run_collecting_commands(&mut harness);
    assert!(
        commands.contains(&egui::ViewportCommand::Close),
        "{commands:?}"
    );
    let commands = request_close(&mut harness);
    assert!(!commands.contains(&egui::ViewportCommand::CancelClose));
}

#[test]
fn exports_say_where_they_wrote() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut harness = editor();
    for (entry, name) in [("Export material", "look.mtl"), ("Export PNG", "view.png")] {
        let path = dir.path().join(name);
        file_dialog(&mut harness, entry, &path, "Save");
        assert!(path.is_file(), "{entry} wrote {}", path.display());
        harness.get_by_label_contains(&path.display().to_string());
    }
}

fn editor_keeping(store: &Path) -> Harness<'static, EditorApp> {
    let store = store.to_owned();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .wgpu()
        .build_eframe(move |cc| EditorApp::new(cc, Scene::default()).with_recovery(store));
    harness.run();
    harness
}

/// A session killed with unsaved changes leaves them for the next start to
/// offer back; the offer answered with Restore brings the scene back.
#[test]
fn after_a_crash_the_next_start_offers_the_unsaved_scene() {
    let data = tempfile::tempdir().expect("tempdir");
    let store = data.path().join("shadelab/autosave.toml");
    let mut harness = editor_keeping(&store);
    harness.key_press(Key::Space); // Gouraud -> Phong
    harness.run();
    assert!(store.is_file(), "an autosave is kept");
    drop(harness); // killed: no close request
    let mut harness = editor_keeping(&store);
    assert!(harness.query_by_label("Restore").is_some(), "offered");
    request_close(&mut harness);
    assert!(store.is_file(), "an offer not answered is made again");
    drop(harness);
    let mut harness = editor_keeping(&store);
    assert_eq!(harness.state().shared.scene.shading, ShadingMode::Gouraud);
    harness.key_press(Key::Space);
    harness.run();
    assert_eq!(
        harness.state().shared.scene.shading,
        ShadingMode::Gouraud,
        "the offer holds the keyboard"
    );
    harness.get_by_label("Restore").click();
    harness.run();
    let app = harness.state();
    assert_eq!(app.shared.scene.shading, ShadingMode::Phong, "restored");
    assert!(
        app.unsaved() && app.files.current_file.is_none(),
        "untitled, unsaved"
    );
}

/// Quitting cleanly, or saving, leaves nothing to recover.
#[test]
fn a_clean_quit_leaves_nothing_to_recover() {
    let data = tempfile::tempdir().expect("tempdir");
    let store = data.path().join("autosave.toml");
    let mut harness = editor_keeping(&store);
    harness.key_press(Key::Space);
    harness.run();
    assert!(store.is_file(), "an autosave is kept");
    file_dialog(
        &mut harness,
        "Save as…",
        &data.path().join("mine.toml"),
        "Save",
    );
    assert!(!store.exists(), "saved: nothing to recover");
    harness.key_press(Key::Space);
    harness.run();
    open_menu_entry(&mut harness, "Quit");
    harness.get_by_label("Discard").click();
    run_collecting_commands(&mut harness);
    request_close(&mut harness);
    assert!(!store.exists(), "quit: nothing to recover");
    drop(harness);
    let harness = editor_keeping(&store);
    assert!(
        harness.query_by_label("Restore").is_none(),
        "nothing offered"
    );
}

/// Issue 17 §3: "Saved …" says where the scene as it is went, so it goes
/// with the first edit (and with File › New); the dialog names its folder
/// in full, not ".".
#[test]
fn the_saved_notice_goes_with_the_next_edit_and_the_dialog_names_its_folder() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("mine.toml");
    let mut harness = editor();
    file_dialog(&mut harness, "Save as…", &path, "Save");
    let saved = format!("Saved {}", path.display());
    assert!(harness.query_by_label(&saved).is_some(), "{saved}");
    harness.key_press(Key::Space);
    harness.run();
    assert!(
        harness.query_by_label(&saved).is_none(),
        "an edit: not saved"
    );
    // Put back as saved, the scene is the one saved again, and so says the notice.
    harness.key_press(Key::Space);
    harness.key_press(Key::Space);
    harness.run();
    assert_eq!(harness.state().shared.scene, Scene::default());
    assert!(harness.query_by_label(&saved).is_some());

    harness.get_by_label("File").click();
    harness.run();
    harness.get_by_label_contains("Open preset").click();
    harness.run();
    // It starts where the scene was saved, named in full.
    assert!(
        (harness.query_by_label(&format!("In {}:", dir.path().display()))).is_some(),
        "the folder named in full"
    );
    // A bare file name is in the working folder: named, not ".".
    let field = || by().role(egui::accesskit::Role::TextInput).label("Path");
    harness.get(field()).click();
    harness.run();
    harness.key_press_modifiers(Modifiers::COMMAND, Key::A);
    harness.get(field()).type_text("scene.toml");
    harness.run();
    let here = std::env::current_dir().expect("a working folder");
    assert!(
        (harness.query_by_label(&format!("In {}:", here.display()))).is_some(),
        "the working folder named"
    );
    assert!(harness.query_by_label("In .:").is_none());
}
