//! Recovery: while the scene has unsaved changes it is kept in the user's
//! data folder (atomically, as presets are saved), and a session that did
//! not close cleanly (a crash, a kill, a power cut) leaves it there for the
//! next start to offer back. A clean exit, a save, or discarding the
//! changes removes it.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::shared::Shared;
use crate::scene::Scene;
use crate::scene::preset::{Preset, load_preset, save_preset};

/// The least time between two autosaves: a slider drag is not a disk write
/// per frame.
const INTERVAL: Duration = Duration::from_secs(2);

#[derive(Default)]
pub struct Recovery {
    /// Where the autosave is kept; `None`: no recovery (tests, screenshots).
    store: Option<PathBuf>,
    /// Held while this session owns the autosave, so that a second editor
    /// neither offers the first one's scene nor writes over it.
    _lock: Option<File>,
    /// The scene a session that did not close cleanly left, until answered.
    offer: Option<Scene>,
    /// What the autosave holds, when this session wrote it.
    written: Option<Scene>,
    last_write: Option<Instant>,
    /// The last autosave failure, shown once.
    failure: Option<String>,
}

/// `autosave.toml` beside `store`'s lock and backup: every file recovery uses.
fn sidecar(store: &Path, suffix: &str) -> PathBuf {
    let mut name = store.as_os_str().to_os_string();
    name.push(suffix);
    PathBuf::from(name)
}

impl Recovery {
    /// Keeps an autosave of the scene at `store` (a preset), and offers the
    /// one a session that did not close cleanly left there. Returns the
    /// notice for the menu bar when another shadelab keeps it.
    pub fn keep_at(&mut self, store: PathBuf, errors: &mut Vec<String>) -> Option<String> {
        let lock = store
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| File::create(sidecar(&store, ".lock")));
        let lock = match lock.map(|file| file.try_lock().map(|()| file)) {
            Ok(Ok(lock)) => lock,
            Ok(Err(std::fs::TryLockError::WouldBlock)) => {
                return Some("No autosave in this window: another shadelab keeps it".to_owned());
            }
            Ok(Err(std::fs::TryLockError::Error(error))) | Err(error) => {
                errors.push(format!(
                    "no autosave of the scene: cannot use {}: {error}",
                    store.display()
                ));
                return None;
            }
        };
        if store.exists() {
            match load_preset(&store) {
                Ok(Preset::Scene(scene)) => self.offer = Some(scene),
                Ok(Preset::Material(_)) => {}
                Err(error) => errors.push(format!(
                    "the scene kept from the last session cannot be read: {error}"
                )),
            }
        }
        self.store = Some(store);
        self._lock = Some(lock);
        None
    }

    pub fn offered(&self) -> bool {
        self.offer.is_some()
    }

    /// Writes the scene to the autosave when it has `unsaved` changes that
    /// the autosave does not hold yet, at most every [`INTERVAL`]; removes
    /// the autosave once nothing is unsaved.
    pub fn autosave(&mut self, ctx: &egui::Context, shared: &mut Shared, unsaved: bool) {
        let Some(store) = self.store.clone() else {
            return;
        };
        if self.offer.is_some() {
            // Not a word over what may be restored, until the user answers.
            return;
        }
        if !unsaved {
            if self.written.is_some() {
                self.discard();
            }
            return;
        }
        if self.written.as_ref() == Some(&shared.scene) {
            return;
        }
        if let Some(since) = self.last_write.map(|t| t.elapsed())
            && since < INTERVAL
        {
            ctx.request_repaint_after(INTERVAL - since);
            return;
        }
        self.last_write = Some(Instant::now());
        match save_preset(&store, &Preset::Scene(shared.scene.clone())) {
            Ok(()) => {
                self.written = Some(shared.scene.clone());
                self.failure = None;
            }
            Err(error) => {
                let message = format!("cannot keep an autosave of the scene: {error}");
                if self.failure.as_ref() != Some(&message) {
                    shared.errors.push(message.clone());
                    self.failure = Some(message);
                }
            }
        }
    }

    /// Removes the autosave: nothing is left to recover. An offer not yet
    /// answered keeps it, for the next start to make again.
    pub fn discard(&mut self) {
        let Some(store) = &self.store else {
            return;
        };
        if self.offer.is_some() {
            return;
        }
        for path in [store.clone(), sidecar(store, ".bak")] {
            match std::fs::remove_file(&path) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => log::warn!("cannot remove the autosave {}: {e}", path.display()),
            }
        }
        self.written = None;
    }

    /// Restore / Discard, for the scene the last session left: the scene
    /// to restore (untitled and unsaved), once answered so.
    pub fn offer_ui(&mut self, ctx: &egui::Context) -> Option<Scene> {
        self.offer.as_ref()?;
        let (mut restore, mut discard) = (false, false);
        egui::Modal::new(egui::Id::unique("recovery")).show(ctx, |ui| {
            ui.set_max_width(560.0);
            ui.heading("Recover the last session?");
            ui.label(
                "shadelab did not close cleanly last time. The scene it had, with \
                 changes that were not saved, was kept.",
            );
            ui.horizontal(|ui| {
                restore = ui
                    .button("Restore")
                    .on_hover_text("Open the kept scene, untitled and unsaved")
                    .clicked();
                discard = ui
                    .button("Discard")
                    .on_hover_text("Lose the kept scene")
                    .clicked();
            });
        });
        if restore && let Some(scene) = self.offer.take() {
            // Saved nowhere but in the autosave, which holds it.
            self.written = Some(scene.clone());
            return Some(scene);
        }
        if discard {
            self.offer = None;
            self.discard();
        }
        None
    }
}
