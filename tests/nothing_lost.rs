//! Nothing the user made is lost: presets keep finding their models when
//! the folder moves, saves killed midway leave nothing behind, and the
//! editor explains why it cannot start.

use std::fs;
use std::path::Path;
use std::process::Command;

use shadelab::mesh::load_obj;
use shadelab::mesh::place_model;
use shadelab::scene::Scene;
use shadelab::scene::preset::{Preset, save_preset};
use shadelab::scene::subject::{Subject, set_subject};

fn text_of(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn without_a_display_the_editor_says_so_and_does_not_blame_the_gpu() {
    let output = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .expect("the binary runs");
    assert_eq!(output.status.code(), Some(1));
    let stderr = text_of(&output.stderr);
    for said in [
        "no display",
        "DISPLAY",
        "WAYLAND_DISPLAY",
        "shadelab render",
        "xvfb",
    ] {
        assert!(stderr.contains(said), "says {said:?}: {stderr}");
    }
    for blamed in ["adapter", "GPU", "Vulkan", "panicked"] {
        assert!(!stderr.contains(blamed), "blames {blamed:?}: {stderr}");
    }
}

fn copy_folder(from: &Path, to: &Path) {
    fs::create_dir_all(to).expect("folder");
    for entry in fs::read_dir(from).expect("readable") {
        let entry = entry.expect("entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("type").is_dir() {
            copy_folder(&entry.path(), &target);
        } else {
            fs::copy(entry.path(), &target).expect("copied");
        }
    }
}

/// A preset saved next to its model, and one written by hand, still find
/// the model after the folder moves, whatever folder the program runs in.
#[test]
fn a_preset_and_its_model_move_together() {
    let first = tempfile::tempdir().expect("tempdir");
    let models = first.path().join("models");
    copy_folder(
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/models")),
        &models,
    );
    let model = models.join("two_materials.obj");
    let mut scene = Scene::default();
    set_subject(&mut scene, &Subject::Obj(model.clone()));
    place_model(&mut scene, &load_obj(&model).expect("the model loads"));
    let scenes = first.path().join("scenes");
    fs::create_dir(&scenes).expect("folder");
    save_preset(&scenes.join("scene.toml"), &Preset::Scene(scene)).expect("saved");
    let text = fs::read_to_string(scenes.join("scene.toml")).expect("saved");
    assert!(
        text.contains("path = \"../models/two_materials.obj\""),
        "written relative to the preset's folder: {text}"
    );
    let beside = text.replace("../models/", "");
    fs::write(models.join("beside.toml"), beside).expect("written");

    let second = tempfile::tempdir().expect("tempdir");
    let moved = second.path().join("unzipped");
    copy_folder(first.path(), &moved);
    drop(first);
    let elsewhere = tempfile::tempdir().expect("tempdir");
    for preset in [
        moved.join("scenes/scene.toml"),
        moved.join("models/beside.toml"),
    ] {
        let output = Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(["render", "--cpu", "--width", "64", "--height", "48"])
            .arg("--preset")
            .arg(&preset)
            .args(["--out", "x.png"])
            .current_dir(elsewhere.path())
            .output()
            .expect("the binary runs");
        assert!(
            output.status.success(),
            "{}: {}",
            preset.display(),
            text_of(&output.stderr)
        );
    }
}

/// What a save killed midway leaves behind, a temporary file nobody holds,
/// goes at the next save of that file; a save in progress keeps its own.
#[test]
fn saving_removes_the_temporary_files_of_killed_saves() {
    let folder = tempfile::tempdir().expect("tempdir");
    let path = folder.path().join("scene.toml");
    save_preset(&path, &Preset::Scene(Scene::default())).expect("saved");
    let at = |name: &str| folder.path().join(name);
    let abandoned = at(".scene.toml.4000000-7.tmp");
    fs::write(&abandoned, "half a preset").expect("written");
    let running = at(".scene.toml.4000001-0.tmp");
    let held = fs::File::create(&running).expect("created");
    held.lock().expect("locked, as a save in progress holds it");
    let others = [at(".other.toml.4000000-0.tmp"), at(".scene.toml.notes.tmp")];
    for other in &others {
        fs::write(other, "not ours").expect("written");
    }
    save_preset(&path, &Preset::Scene(Scene::default())).expect("saved again");
    assert!(!abandoned.exists(), "the killed save's temporary is gone");
    assert!(running.exists(), "a save in progress keeps its temporary");
    for other in &others {
        assert!(
            other.exists(),
            "{} is not a temporary of this file",
            other.display()
        );
    }
    drop(held);
    for path in others.iter().chain([&running]) {
        fs::remove_file(path).expect("removed");
    }

    // A save killed between its two renames leaves the backup and the file
    // one file under two names; the next save leaves no temporary behind.
    let backup = at("scene.toml.bak");
    fs::remove_file(&backup).expect("removed");
    fs::hard_link(&path, &backup).expect("linked");
    save_preset(&path, &Preset::Scene(Scene::default())).expect("saved again");
    let temporaries: Vec<_> = fs::read_dir(folder.path())
        .expect("folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".tmp"))
        .collect();
    assert_eq!(temporaries, Vec::<String>::new());
}
