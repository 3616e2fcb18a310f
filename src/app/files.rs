//! Files: opening and saving presets (File menu, Ctrl+N / Ctrl+O / Ctrl+S,
//! drag and drop, `--preset`), the built-in library, recent files, MTL
//! import and export, and PNG screenshots that carry their scene; the
//! question about unsaved changes before anything replaces the scene or
//! the window closes.

use std::path::{Path, PathBuf};

use super::recovery::Recovery;
use super::shared::Shared;
use crate::mesh::mtl::{load_mtl, save_mtl};
use crate::scene::Scene;
use crate::scene::preset::{
    Preset, builtin_presets, load_preset, load_preset_or_builtin, save_png_with_preset, save_preset,
};
use crate::scene::subject::{Subject, set_subject};

/// "Wrote WHAT to PATH": where an export went.
fn wrote(path: &Path, what: &str) -> String {
    format!("Wrote {what} to {}", path.display())
}

/// How many recent files the Presets panel lists.
const RECENT: usize = 8;

/// What a file dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileAction {
    OpenPreset,
    SavePresetAs,
    ImportMtl,
    ExportMtl,
    ExportPng,
}

impl FileAction {
    fn title(self) -> &'static str {
        match self {
            Self::OpenPreset => "Open a preset or a PNG made by shadelab",
            Self::SavePresetAs => "Save the scene as a preset",
            Self::ImportMtl => "Import a Wavefront MTL material",
            Self::ExportMtl => "Export the material as Wavefront MTL",
            Self::ExportPng => "Export the viewport as PNG (the scene is embedded)",
        }
    }

    fn extensions(self) -> &'static [&'static str] {
        match self {
            Self::OpenPreset => &["toml", "png"],
            Self::SavePresetAs => &["toml"],
            Self::ImportMtl | Self::ExportMtl => &["mtl"],
            Self::ExportPng => &["png"],
        }
    }

    fn saves(self) -> bool {
        matches!(self, Self::SavePresetAs | Self::ExportMtl | Self::ExportPng)
    }
}

/// The editor's files: the scene's file and whether it is saved, the
/// recent files, the file dialog, the question about unsaved changes and
/// the autosave.
#[derive(Default)]
pub struct Files {
    /// The preset file the scene was opened from or saved to.
    pub current_file: Option<PathBuf>,
    /// The scene as that file holds it, to tell unsaved changes.
    saved_scene: Option<Scene>,
    /// Recently opened or saved files, newest first, and where they are kept.
    pub recent: Vec<PathBuf>,
    recent_store: Option<PathBuf>,
    pub dialog: Option<FileDialog>,
    /// The question about unsaved changes, and notices of where files went.
    guard: Guard,
    /// The autosave, and the offer to restore the last session's.
    pub recovery: Recovery,
}

impl Files {
    /// A fresh scene's files: nothing is unsaved yet.
    pub fn new(scene: &Scene) -> Self {
        Self {
            saved_scene: Some(scene.clone()),
            ..Self::default()
        }
    }
}

/// The in-window file dialog: a typed path, the folder's matching files,
/// and the system's dialog where one is available.
pub struct FileDialog {
    pub action: FileAction,
    pub path: String,
    /// The path field has been given the keyboard (on the first frame).
    focused: bool,
}

/// The file dialog's size: fixed, so that nothing in it moves as the
/// folder's list grows or shrinks.
const DIALOG_WIDTH: f32 = 560.0;
const LIST_HEIGHT: f32 = 220.0;

/// What waits for the answer to "save the changes?".
enum Pending {
    Quit,
    /// Put `scene` in place of the scene; `opened` is the file it came
    /// from (remembered, and the current file when it is TOML), `None`
    /// for a new, default or built-in scene, which starts untitled.
    Replace {
        scene: Box<Scene>,
        opened: Option<PathBuf>,
    },
}

#[derive(Clone, Copy)]
enum Answer {
    Save,
    Discard,
    Cancel,
}

/// The question about unsaved changes and what it guards.
#[derive(Default)]
struct Guard {
    /// Asked now: the prompt is on screen.
    asking: Option<Pending>,
    /// Answered "Save" for an untitled scene: runs once the Save-as dialog
    /// has saved it; dropped if that dialog is cancelled or the save fails.
    after_save: Option<Pending>,
    /// The user agreed to close: the next close request goes through.
    quit_approved: bool,
    /// Where the last save or export went, shown in the menu bar.
    notice: Option<Notice>,
}

/// A line in the menu bar, and the scene it speaks of: "Saved …" is no
/// longer true once the scene changes, and goes then.
#[derive(Debug)]
struct Notice {
    text: String,
    /// `None`: true of the window whatever the scene.
    scene: Option<Scene>,
}

/// The system file dialog (xdg-desktop-portal); `None` when cancelled or
/// when no portal answers, in which case the typed path remains.
fn native_dialog(action: FileAction, start: &Path) -> Option<PathBuf> {
    let dialog = rfd::FileDialog::new()
        .set_title(action.title())
        .add_filter(action.extensions().join(", "), action.extensions())
        .set_directory(start);
    if action.saves() {
        dialog.save_file()
    } else {
        dialog.pick_file()
    }
}

impl Files {
    pub fn open_dialog(&mut self, action: FileAction) {
        let path = match (&self.current_file, action) {
            (Some(file), FileAction::OpenPreset | FileAction::SavePresetAs) => {
                file.display().to_string()
            }
            _ => String::new(),
        };
        self.dialog = Some(FileDialog {
            action,
            path,
            focused: false,
        });
    }

    /// Shows `notice` in the menu bar, in place of the last one.
    pub fn show_notice(&mut self, notice: String) {
        self.guard.notice = Some(Notice {
            text: notice,
            scene: None,
        });
    }

    /// Shows `notice` in the menu bar while the scene stays as it is now.
    fn show_scene_notice(&mut self, shared: &Shared, notice: String) {
        self.guard.notice = Some(Notice {
            text: notice,
            scene: Some(shared.scene.clone()),
        });
    }

    /// The menu bar's notice, while it is still true.
    pub fn notice(&self, shared: &Shared) -> Option<&str> {
        let notice = self.guard.notice.as_ref()?;
        (notice.scene.as_ref())
            .is_none_or(|scene| *scene == shared.scene)
            .then_some(notice.text.as_str())
    }

    /// Whether a dialog or question holds the keyboard: the editor's
    /// shortcuts wait until it is answered.
    pub fn modal_open(&self) -> bool {
        self.dialog.is_some() || self.guard.asking.is_some() || self.recovery.offered()
    }

    /// Opens a preset (TOML, or a PNG made by shadelab): a scene replaces the
    /// scene (once unsaved changes are saved or discarded), a material goes
    /// to the selected object. Errors are shown and change nothing.
    pub fn open_preset(&mut self, shared: &mut Shared, path: &Path) {
        match load_preset(path) {
            Ok(Preset::Scene(scene)) => self.replace_scene(shared, scene, Some(path.to_owned())),
            Ok(Preset::Material(material)) => {
                self.apply_material(shared, material);
                self.remember(path);
            }
            Err(error) => shared.errors.push(error.to_string()),
        }
    }

    /// Puts a material on the selected object, leaving the lights alone.
    pub fn apply_material(&mut self, shared: &mut Shared, material: crate::scene::Material) {
        if let Some(object) = shared.scene.objects.get_mut(shared.selected_object) {
            object.material = material;
        }
    }

    /// The editor's `--preset`: a file, or where there is none, the
    /// built-in preset of that name, opened untitled as from the Presets
    /// section. Neither: said in words, the scene stays.
    pub fn open_preset_or_builtin(&mut self, shared: &mut Shared, path: &Path) {
        match load_preset_or_builtin(path) {
            Ok((Preset::Scene(scene), builtin)) => {
                self.replace_scene(shared, scene, (!builtin).then(|| path.to_owned()));
            }
            Ok((Preset::Material(material), builtin)) => {
                self.apply_material(shared, material);
                if !builtin {
                    self.remember(path);
                }
            }
            Err(error) => shared.errors.push(error.to_string()),
        }
    }

    /// Where Home and Reset camera go: the scene's own camera, as it was
    /// opened or last saved (a built-in's, for one from the library); the
    /// default view for a scene that came back from a crash unsaved.
    pub fn home_camera(&self) -> crate::scene::Camera {
        self.saved_scene
            .as_ref()
            .map_or_else(Default::default, |scene| scene.camera.clone())
    }

    /// File › New: the default scene, untitled.
    pub fn new_scene(&mut self, shared: &mut Shared) {
        self.replace_scene(shared, Scene::default(), None);
    }

    /// Puts `scene` in place of the scene, first asking about unsaved changes.
    fn replace_scene(&mut self, shared: &mut Shared, scene: Scene, opened: Option<PathBuf>) {
        let replace = Pending::Replace {
            scene: Box::new(scene),
            opened,
        };
        if self.unsaved(shared) {
            self.guard.asking = Some(replace);
        } else {
            self.proceed(shared, replace, None);
        }
    }

    /// File › Quit: closes the window, first asking about unsaved changes.
    fn quit(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        if self.unsaved(shared) {
            self.guard.asking = Some(Pending::Quit);
        } else {
            self.proceed(shared, Pending::Quit, Some(ctx));
        }
    }

    /// Does what waited for the question (or needed none).
    fn proceed(&mut self, shared: &mut Shared, pending: Pending, ctx: Option<&egui::Context>) {
        match pending {
            Pending::Quit => {
                self.guard.quit_approved = true;
                if let Some(ctx) = ctx {
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            Pending::Replace { scene, opened } => {
                if let Some(method) = scene.method {
                    shared.method = method;
                }
                shared.put_scene(*scene);
                // A scene from a PNG or the library has no file to save to:
                // Ctrl+S asks where, instead of overwriting the last file.
                self.current_file = opened
                    .clone()
                    .filter(|p| p.extension().is_some_and(|e| e == "toml"));
                // Whatever it came from still holds it: nothing is unsaved.
                self.saved_scene = Some(shared.scene.clone());
                if let Some(path) = opened {
                    self.remember(&path);
                }
            }
        }
    }

    /// A close request (the window's close button, or Quit): cancelled
    /// while there are unsaved changes, which are asked about; otherwise a
    /// clean exit, which leaves nothing to recover.
    pub fn close_requests(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        if !ctx.input(|i| i.viewport().close_requested()) {
            return;
        }
        if self.guard.quit_approved || !self.unsaved(shared) {
            self.recovery.discard();
        } else {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.guard.asking = Some(Pending::Quit);
        }
    }

    /// Saves to the current file, or asks where when there is none.
    pub fn save(&mut self, shared: &mut Shared) {
        match self.current_file.clone() {
            Some(path) => self.save_as(shared, &path),
            None => self.open_dialog(FileAction::SavePresetAs),
        }
    }

    /// Saves the scene atomically (the previous file is kept as FILE.bak).
    pub fn save_as(&mut self, shared: &mut Shared, path: &Path) {
        match save_preset(path, &Preset::Scene(shared.scene.clone())) {
            Ok(()) => {
                self.current_file = Some(path.to_owned());
                self.saved_scene = Some(shared.scene.clone());
                self.show_scene_notice(shared, format!("Saved {}", path.display()));
                self.remember(path);
            }
            Err(error) => shared.errors.push(error.to_string()),
        }
    }

    /// Whether the scene differs from the file it was opened from or saved to.
    pub fn unsaved(&self, shared: &Shared) -> bool {
        self.saved_scene.as_ref() != Some(&shared.scene)
    }

    fn remember(&mut self, path: &Path) {
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_owned());
        self.recent.retain(|p| *p != path);
        self.recent.insert(0, path);
        self.recent.truncate(RECENT);
        if let Some(store) = &self.recent_store {
            let text: String = self
                .recent
                .iter()
                .map(|p| format!("{}\n", p.display()))
                .collect();
            let written = store
                .parent()
                .map_or(Ok(()), std::fs::create_dir_all)
                .and_then(|()| std::fs::write(store, text));
            if let Err(error) = written {
                log::warn!(
                    "cannot keep the recent files in {}: {error}",
                    store.display()
                );
            }
        }
    }

    /// Keeps the recent-files list in `store` (one path a line).
    pub fn keep_recent_in(&mut self, store: PathBuf) {
        self.recent = std::fs::read_to_string(&store)
            .map(|text| {
                text.lines()
                    .filter(|l| !l.is_empty())
                    .map(PathBuf::from)
                    .take(RECENT)
                    .collect()
            })
            .unwrap_or_default();
        self.recent_store = Some(store);
    }

    fn run_file_action(&mut self, shared: &mut Shared, action: FileAction, path: &Path) {
        match action {
            FileAction::OpenPreset => self.open_preset(shared, path),
            FileAction::SavePresetAs => self.save_as(shared, path),
            FileAction::ImportMtl => match load_mtl(path) {
                Ok(materials) => match materials.into_iter().next() {
                    Some(named) => self.apply_material(shared, named.material),
                    None => shared.errors.push(format!(
                        "{}: no newmtl material in the file",
                        path.display()
                    )),
                },
                Err(error) => shared.errors.push(error.to_string()),
            },
            FileAction::ExportMtl => {
                let Some(object) = shared.scene.objects.get(shared.selected_object) else {
                    return;
                };
                match save_mtl(path, &object.name, &object.material) {
                    Ok(()) => self.show_scene_notice(shared, wrote(path, "the material")),
                    Err(error) => shared.errors.push(error.to_string()),
                }
            }
            FileAction::ExportPng => match shared.viewport_image() {
                Some(image) => {
                    match save_png_with_preset(path, &image, &Preset::Scene(shared.scene.clone())) {
                        Ok(()) => self.show_scene_notice(shared, wrote(path, "the viewport")),
                        Err(error) => shared.errors.push(error.to_string()),
                    }
                }
                None => shared
                    .errors
                    .push("the viewport has not rendered yet".to_owned()),
            },
        }
    }

    /// Files dropped on the window: models go on the plane, MTL materials
    /// onto the selected object, anything else is opened as a preset.
    pub fn dropped_files(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_owned())
                .collect()
        });
        for path in dropped {
            match path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
                .as_deref()
            {
                Some("obj") => set_subject(&mut shared.scene, &Subject::Obj(path)),
                Some("mtl") => self.run_file_action(shared, FileAction::ImportMtl, &path),
                _ => self.open_preset(shared, &path),
            }
        }
    }

    pub fn file_shortcuts(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        if self.modal_open() {
            return;
        }
        let (new, open, save_as, save) = ctx.input_mut(|i| {
            (
                i.consume_key(egui::Modifiers::COMMAND, egui::Key::N),
                i.consume_key(egui::Modifiers::COMMAND, egui::Key::O),
                i.consume_key(
                    egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
                    egui::Key::S,
                ),
                i.consume_key(egui::Modifiers::COMMAND, egui::Key::S),
            )
        });
        if new {
            self.new_scene(shared);
        }
        if open {
            self.open_dialog(FileAction::OpenPreset);
        }
        if save_as {
            self.open_dialog(FileAction::SavePresetAs);
        } else if save {
            self.save(shared);
        }
    }

    /// The menu bar: File, then the menus `more_menus` adds, then the
    /// file's name and the last notice.
    pub fn menu_bar(
        &mut self,
        shared: &mut Shared,
        ui: &mut egui::Ui,
        more_menus: impl FnOnce(&mut egui::Ui, &mut Shared),
    ) {
        egui::Panel::top("menu").show(ui, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| {
                    let entries = [
                        ("Open preset…", "Ctrl+O", FileAction::OpenPreset),
                        ("Save as…", "Ctrl+Shift+S", FileAction::SavePresetAs),
                        ("Import MTL material…", "", FileAction::ImportMtl),
                        ("Export material as MTL…", "", FileAction::ExportMtl),
                        ("Export PNG with the scene…", "", FileAction::ExportPng),
                    ];
                    if ui
                        .add(egui::Button::new("New").shortcut_text("Ctrl+N"))
                        .on_hover_text("The default scene, untitled")
                        .clicked()
                    {
                        self.new_scene(shared);
                    }
                    if ui
                        .add(egui::Button::new("Save").shortcut_text("Ctrl+S"))
                        .clicked()
                    {
                        self.save(shared);
                    }
                    for (label, shortcut, action) in entries {
                        if ui
                            .add(egui::Button::new(label).shortcut_text(shortcut))
                            .on_hover_text(action.title())
                            .clicked()
                        {
                            self.open_dialog(action);
                        }
                    }
                    ui.separator();
                    if ui.button("Quit").clicked() {
                        self.quit(shared, ui.ctx());
                    }
                });
                more_menus(ui, shared);
                let name = self
                    .current_file
                    .as_ref()
                    .and_then(|p| p.file_name())
                    .map_or_else(
                        || "unsaved scene".to_owned(),
                        |n| n.to_string_lossy().into_owned(),
                    );
                let marker = if self.unsaved(shared) {
                    " (modified)"
                } else {
                    ""
                };
                ui.label(format!("{name}{marker}"));
                if let Some(notice) = self.notice(shared) {
                    ui.separator();
                    ui.label(notice);
                }
            });
        });
    }

    /// The dialogs and questions of files, top one last: the file dialog,
    /// the question about unsaved changes, the offer to recover.
    pub fn file_modals(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        self.file_dialog_ui(shared, ctx);
        self.unsaved_prompt_ui(shared, ctx);
        if let Some(scene) = self.recovery.offer_ui(ctx) {
            shared.put_scene(scene);
            self.current_file = None;
            // Unsaved: saved nowhere but in the autosave.
            self.saved_scene = None;
        }
    }

    fn file_dialog_ui(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        // Escape answers the question above the dialog, when one is asked.
        let on_top = self.guard.asking.is_none() && !self.recovery.offered();
        let Some(dialog) = &mut self.dialog else {
            return;
        };
        let action = dialog.action;
        let mut chosen = None;
        let mut close = false;
        egui::Modal::new(egui::Id::unique("file dialog")).show(ctx, |ui| {
            ui.set_width(DIALOG_WIDTH);
            ui.heading(action.title());
            ui.horizontal(|ui| {
                let label = ui.label("Path");
                let field = ui
                    .add(egui::TextEdit::singleline(&mut dialog.path).desired_width(420.0))
                    .labelled_by(label.id);
                if !std::mem::replace(&mut dialog.focused, true) {
                    // Typing goes to the path at once, not to the editor's keys.
                    field.request_focus();
                }
                if field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                    chosen = Some(PathBuf::from(dialog.path.trim()));
                }
            });
            let typed = PathBuf::from(dialog.path.trim());
            let folder = if typed.is_dir() {
                typed.clone()
            } else {
                typed
                    .parent()
                    .filter(|p| p.is_dir())
                    .map_or_else(|| PathBuf::from("."), Path::to_owned)
            };
            // Named in full: "." says nothing of where that is.
            let shown = std::path::absolute(&folder).unwrap_or_else(|_| folder.clone());
            ui.add(egui::Label::new(format!("In {}:", shown.display())).truncate());
            egui::ScrollArea::vertical()
                .min_scrolled_height(LIST_HEIGHT)
                .max_height(LIST_HEIGHT)
                .auto_shrink(false)
                .show(ui, |ui| {
                    let mut entries: Vec<PathBuf> = std::fs::read_dir(&folder)
                        .map(|dir| dir.filter_map(|e| e.ok().map(|e| e.path())).collect())
                        .unwrap_or_default();
                    entries.sort();
                    if let Some(parent) = folder.parent()
                        && ui.selectable_label(false, "..").clicked()
                    {
                        dialog.path = format!("{}/", parent.display());
                    }
                    for entry in entries {
                        let name = entry
                            .file_name()
                            .map(|n| n.to_string_lossy().into_owned())
                            .unwrap_or_default();
                        if entry.is_dir() {
                            if ui.selectable_label(false, format!("{name}/")).clicked() {
                                dialog.path = format!("{}/", entry.display());
                            }
                        } else if entry.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                            action
                                .extensions()
                                .contains(&e.to_ascii_lowercase().as_str())
                        }) && ui.selectable_label(false, &name).clicked()
                        {
                            dialog.path = entry.display().to_string();
                        }
                    }
                });
            ui.horizontal(|ui| {
                let verb = if action.saves() { "Save" } else { "Open" };
                if ui.button(verb).clicked() && !dialog.path.trim().is_empty() {
                    chosen = Some(PathBuf::from(dialog.path.trim()));
                }
                if ui
                    .button("System dialog…")
                    .on_hover_text("The desktop's own file dialog, where one runs")
                    .clicked()
                {
                    match native_dialog(action, &folder) {
                        Some(path) => chosen = Some(path),
                        None => {
                            log::info!("no path from the system dialog; the typed path remains")
                        }
                    }
                }
                if ui.button("Cancel").on_hover_text("Escape").clicked() {
                    close = true;
                }
            });
        });
        // A click beside the dialog does not throw away what was typed.
        if on_top && ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Escape)) {
            close = true;
        }
        if let Some(path) = chosen {
            self.dialog = None;
            self.run_file_action(shared, action, &path);
            let saved = action == FileAction::SavePresetAs && !self.unsaved(shared);
            if let Some(pending) = self.guard.after_save.take()
                && saved
            {
                self.proceed(shared, pending, Some(ctx));
            }
        } else if close {
            self.dialog = None;
            self.guard.after_save = None;
        }
    }

    /// Save / Discard / Cancel, before unsaved changes would be lost.
    fn unsaved_prompt_ui(&mut self, shared: &mut Shared, ctx: &egui::Context) {
        let Some(pending) = &self.guard.asking else {
            return;
        };
        let name = self
            .current_file
            .as_ref()
            .and_then(|p| p.file_name())
            .map_or_else(
                || "The scene".to_owned(),
                |n| n.to_string_lossy().into_owned(),
            );
        let then = match pending {
            Pending::Quit => "before quitting".to_owned(),
            Pending::Replace {
                opened: Some(path), ..
            } => format!("before opening {}", path.display()),
            Pending::Replace { opened: None, .. } => "before replacing the scene".to_owned(),
        };
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("unsaved changes")).show(ctx, |ui| {
            ui.set_max_width(DIALOG_WIDTH);
            ui.heading("Unsaved changes");
            ui.label(format!(
                "{name} has changes that are not saved. Save them {then}?"
            ));
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    answer = Some(Answer::Save);
                }
                if ui
                    .button("Discard")
                    .on_hover_text("Lose the changes")
                    .clicked()
                {
                    answer = Some(Answer::Discard);
                }
                if ui.button("Cancel").on_hover_text("Escape").clicked() {
                    answer = Some(Answer::Cancel);
                }
            });
        });
        if ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Escape)) {
            answer = Some(Answer::Cancel);
        }
        let Some(answer) = answer else {
            return;
        };
        let Some(pending) = self.guard.asking.take() else {
            return;
        };
        match answer {
            Answer::Cancel => {}
            Answer::Discard => self.proceed(shared, pending, Some(ctx)),
            Answer::Save => match self.current_file.clone() {
                Some(path) => {
                    self.save_as(shared, &path);
                    if !self.unsaved(shared) {
                        self.proceed(shared, pending, Some(ctx));
                    }
                }
                None => {
                    self.guard.after_save = Some(pending);
                    self.open_dialog(FileAction::SavePresetAs);
                }
            },
        }
    }

    pub fn presets_ui(&mut self, shared: &mut Shared, ui: &mut egui::Ui) {
        let target = shared
            .scene
            .objects
            .get(shared.selected_object)
            .map(|o| o.name.clone())
            .unwrap_or_default();
        ui.label("Built-in").on_hover_text(
            "The lecture's scene, the scenes for the global methods (the Cornell box, \
             with spheres, the lecture's scene under an area light) and the classic \
             fixed-function material table",
        );
        ui.horizontal_wrapped(|ui| {
            for (name, preset) in builtin_presets() {
                let tooltip = match &preset {
                    Preset::Scene(_) => "Replaces the whole scene".to_owned(),
                    Preset::Material(_) => {
                        format!("Applies this material to {target}; the lights stay")
                    }
                };
                if ui.button(name).on_hover_text(tooltip).clicked() {
                    match preset {
                        Preset::Scene(scene) => self.replace_scene(shared, scene, None),
                        Preset::Material(material) => self.apply_material(shared, material),
                    }
                }
            }
        });
        if !self.recent.is_empty() {
            ui.label("Recent");
            let mut open = None;
            for path in &self.recent {
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if ui
                    .link(name)
                    .on_hover_text(path.display().to_string())
                    .clicked()
                {
                    open = Some(path.clone());
                }
            }
            if let Some(path) = open {
                self.open_preset(shared, &path);
            }
        }
        if ui
            .button("Default scene")
            .on_hover_text("Back to the lecture's scene, untitled (Ctrl+Z undoes it)")
            .clicked()
        {
            self.new_scene(shared);
        }
    }
}
