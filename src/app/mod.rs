//! The editor: an eframe window with the live viewport beside panels holding
//! every scene parameter. The viewport is the [`Renderer`]'s offscreen
//! target, shown as an egui image: the pixels `shadelab render` writes.

mod background;
mod clock;
mod escape;
mod files;
mod gizmos;
mod global_teaching;
mod global_view;
pub mod history;
mod number;
mod overlays;
mod panels;
mod photon_view;
mod probe_panel;
mod recovery;
mod shared;
mod teaching;
mod toolbar;
mod traced_view;
mod tracing;
mod viewport;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use crate::mesh::place_model;
use crate::mesh::{Mesh, SceneMeshes, build_mesh, load_obj};
use crate::render::{RenderStats, Renderer, TargetFormat};
use crate::scene::subject::SUBJECT;
use crate::scene::{MeshSource, Scene};
use escape::Escape;
pub use files::{FileAction, Files};
pub use global_teaching::GlobalTeaching;
pub use global_view::{Method, RadiosityView};
use history::History;
pub use overlays::{HEATMAP_SCALE, Overlays};
pub use panels::Panels;
pub use photon_view::{Dots, Maps};
pub use probe_panel::ProbeState;
pub use shared::{Compare, Shared, Stats};
pub use traced_view::{PathSettings, Traced, TracedView};
pub use tracing::{TraceKey, Tracer};
use viewport::{Viewport, camera_input, physical_size, unlit_note};

/// How many built meshes are kept for reuse (switching shapes back and forth).
const MESH_CACHE: usize = 64;

/// How often a background job's progress is repainted while it runs, with
/// or without input: a few times a second, and no more.
pub const PROGRESS_REPAINT: std::time::Duration = std::time::Duration::from_millis(250);

/// The side panel's width in points.
const PANEL_WIDTH: f32 = 400.0;

/// A request to save the window as a PNG after some frames, then close.
#[derive(Debug)]
pub struct ScreenshotRequest {
    pub path: PathBuf,
    pub frames: u32,
}

/// What undo and redo step through: the scene, the method that lights it
/// and the global methods' settings (a slider there is an edit too).
#[derive(Clone, PartialEq)]
struct Edit {
    scene: Scene,
    method: Method,
    radiosity: crate::global::radiosity::Settings,
    raytrace: crate::global::raytrace::Settings,
    path: PathSettings,
    photon: crate::global::photon::Settings,
}

impl history::Snapshot for Edit {
    fn navigate_as(&mut self, from: &Self) {
        self.scene.navigate_as(&from.scene);
    }
}

#[derive(Clone, Copy, Debug)]
enum HistoryRequest {
    Undo,
    Redo,
}

pub struct EditorApp {
    /// What the parts share: the scene, how it is shown, what draws it.
    pub shared: Shared,
    history_request: Option<HistoryRequest>,
    /// The mesh sources `shared.meshes` was built from.
    synced_sources: Vec<MeshSource>,
    mesh_cache: Vec<(MeshSource, Arc<Mesh>)>,
    history: History<Edit>,
    /// Whether the last frame played: its step belongs to the animation.
    was_playing: bool,
    frame_clock: clock::FrameClock,
    screenshot: Option<ScreenshotRequest>,
    /// When the screenshot's frames were done (it then waits for the overlays).
    screenshot_due: Option<Instant>,
    pub files: Files,
    pub panels: Panels,
    /// The pixel probe, once a pixel was clicked.
    pub probe: Option<ProbeState>,
    /// The heatmap and diagnostics images, computed in the background.
    pub overlays: Overlays,
    pub radiosity: RadiosityView,
    /// Radiosity's teaching views: the difference, F, residuals, patches.
    pub teaching: GlobalTeaching,
    pub traced: TracedView,
}

impl EditorApp {
    /// The editor on `scene`, rendering with eframe's wgpu device.
    pub fn new(cc: &eframe::CreationContext<'_>, scene: Scene) -> Self {
        let mut errors = Vec::new();
        let renderer = match cc.wgpu_render_state.as_ref() {
            Some(state) => {
                let float_targets = state
                    .adapter
                    .get_texture_format_features(wgpu::TextureFormat::Rgba32Float)
                    .allowed_usages
                    .contains(wgpu::TextureUsages::RENDER_ATTACHMENT);
                Some(Renderer::from_device(
                    state.device.clone(),
                    state.queue.clone(),
                    state.adapter.get_info(),
                    float_targets,
                ))
            }
            None => {
                errors.push(
                    "no wgpu device: the viewport cannot render. Install a Vulkan driver \
                     (apt-get install mesa-vulkan-drivers)."
                        .to_owned(),
                );
                None
            }
        };
        let egui_renderer = (cc.wgpu_render_state.as_ref()).map(|s| Arc::clone(&s.renderer));
        let mut app = Self {
            shared: Shared::new(scene.clone(), renderer, egui_renderer, errors),
            history_request: None,
            synced_sources: Vec::new(),
            mesh_cache: Vec::new(),
            history: History::default(),
            was_playing: false,
            frame_clock: clock::FrameClock::default(),
            screenshot: None,
            screenshot_due: None,
            files: Files::new(&scene),
            panels: Panels::default(),
            probe: None,
            overlays: Overlays::default(),
            radiosity: RadiosityView::default(),
            teaching: GlobalTeaching::default(),
            traced: TracedView::default(),
        };
        app.sync_meshes(&Scene::default());
        app
    }

    /// Saves the window to `request.path` after `request.frames` frames, then closes it.
    pub fn with_screenshot(mut self, request: ScreenshotRequest) -> Self {
        self.screenshot = Some(request);
        self
    }

    /// What the renderer's last render did (lights drawn, pipelines built).
    pub fn render_stats(&self) -> Option<&RenderStats> {
        self.shared.render_stats()
    }

    /// Builds the pipelines of every shading mode before the next render.
    pub fn request_warm_up(&mut self) {
        self.shared.warm_up_pending = true;
    }

    /// Keeps the recent-files list in `store` (one path a line).
    pub fn with_recent_files(mut self, store: PathBuf) -> Self {
        self.files.keep_recent_in(store);
        self
    }

    /// Keeps an autosave of the scene at `store` (a preset), and offers the
    /// one a session that did not close cleanly left there.
    pub fn with_recovery(mut self, store: PathBuf) -> Self {
        if let Some(notice) = (self.files.recovery).keep_at(store, &mut self.shared.errors) {
            self.files.show_notice(notice);
        }
        self
    }

    /// Opens a preset (TOML, or a PNG made by shadelab): see [`Files::open_preset`].
    pub fn open_preset(&mut self, path: &Path) {
        self.files.open_preset(&mut self.shared, path);
    }

    /// The editor's `--preset`: see [`Files::open_preset_or_builtin`].
    pub fn open_preset_or_builtin(&mut self, path: &Path) {
        self.files.open_preset_or_builtin(&mut self.shared, path);
    }

    /// Whether the scene differs from the file it was opened from or saved to.
    pub fn unsaved(&self) -> bool {
        self.files.unsaved(&self.shared)
    }

    /// Starts probing the pixel at `pixel` of the viewport's target.
    pub fn probe_pixel(&mut self, pixel: (u32, u32)) {
        self.probe = Some(ProbeState::at(pixel));
    }

    /// Stops the radiosity solve in flight: see [`RadiosityView::cancel`].
    pub fn cancel_radiosity(&mut self) {
        self.radiosity.cancel(&self.shared);
    }

    /// Whether the radiosity view is on the GPU for the current scene, or not shown.
    pub fn radiosity_ready(&self) -> bool {
        self.radiosity.ready(&self.shared)
    }

    /// The full traced image of the current scene, if one is finished.
    pub fn traced_current(&mut self) -> Option<(TraceKey, Arc<Traced>)> {
        self.traced.current(&self.shared)
    }

    /// Whether the traced view shows the full image of the scene as it is now.
    pub fn traced_ready(&mut self) -> bool {
        self.traced.ready(&self.shared)
    }

    /// Whether the traced view is done (a screenshot waits for this).
    pub fn traced_finished(&mut self) -> bool {
        self.traced.finished(&self.shared)
    }

    /// Whether every overlay that is on shows the image of the current scene.
    pub fn overlays_current(&mut self) -> bool {
        self.overlays.current(&self.shared)
    }

    /// The clicked patch and its largest contributors, as the viewport outlines them.
    pub fn highlighted_patches(&mut self) -> Option<(usize, Vec<usize>)> {
        (self.teaching).highlighted_patches(&self.shared, &mut self.radiosity)
    }

    /// Whether a dialog or question holds the keyboard.
    pub fn modal_open(&self) -> bool {
        self.files.modal_open()
    }

    /// Live object counts of the editor's wgpu device (shared with egui).
    pub fn gpu_counters(&self) -> Option<wgpu::InternalCounters> {
        self.shared
            .renderer
            .as_ref()
            .map(|r| r.device().get_internal_counters())
    }

    pub fn adapter_description(&self) -> Option<String> {
        self.shared.adapter_description()
    }

    /// The viewport's last image (the left half when comparing), read back from the GPU.
    pub fn viewport_image(&self) -> Option<image::RgbaImage> {
        self.shared.viewport_image()
    }

    pub fn meshes(&self) -> Option<&SceneMeshes> {
        self.shared.meshes.as_ref()
    }

    fn mesh_for(&mut self, source: &MeshSource) -> Result<Arc<Mesh>, String> {
        if let Some((_, mesh)) = self.mesh_cache.iter().find(|(s, _)| s == source) {
            return Ok(Arc::clone(mesh));
        }
        let mesh = build_mesh(source).map_err(|e| e.to_string())?;
        Ok(self.cache_mesh(source.clone(), mesh))
    }

    fn cache_mesh(&mut self, source: MeshSource, mesh: Mesh) -> Arc<Mesh> {
        if self.mesh_cache.len() >= MESH_CACHE {
            self.mesh_cache.remove(0);
        }
        let mesh = Arc::new(mesh);
        self.mesh_cache.push((source, Arc::clone(&mesh)));
        mesh
    }

    /// A model just put on the plane: read once, split by the materials of
    /// its MTL, set on the plane and framed. A model that does not load is
    /// reported and the objects stay as they were in `before`.
    fn place_new_model(&mut self, before: &Scene) {
        let Some(object) = self.shared.scene.objects.get(SUBJECT) else {
            return;
        };
        let MeshSource::Obj {
            path, part: None, ..
        } = &object.mesh
        else {
            return;
        };
        if self.mesh_cache.iter().any(|(s, _)| *s == object.mesh) {
            return;
        }
        let path = path.clone();
        match load_obj(&path) {
            Ok(loaded) => {
                for part in &loaded.parts {
                    let source = MeshSource::obj(path.clone(), Some(part.material.name.clone()));
                    self.cache_mesh(source, part.mesh.clone());
                }
                let whole = MeshSource::obj(path, None);
                self.cache_mesh(whole, loaded.mesh.clone());
                place_model(&mut self.shared.scene, &loaded);
            }
            Err(error) => {
                self.shared.errors.push(error.to_string());
                self.shared.scene.objects = before.objects.clone();
            }
        }
    }

    /// Builds meshes for sources that changed. A mesh that fails to build
    /// is reported and its object keeps the source it had in `before`, so
    /// nothing is lost and the scene stays drawable.
    fn sync_meshes(&mut self, before: &Scene) {
        self.place_new_model(before);
        let mut sources = self.mesh_sources();
        if sources == self.synced_sources && self.shared.meshes.is_some() {
            return;
        }
        // Before any mesh is built: a change (a tessellation slider) that
        // would take the scene over its triangle budget is undone.
        let over_budget = self.shared.scene.check_triangle_budget(|source| {
            let cached = self.mesh_cache.iter().find(|(s, _)| s == source);
            cached.map_or(0, |(_, mesh)| mesh.triangle_count() as u64)
        });
        if let Err((_, error)) = over_budget {
            self.shared.errors.push(error.to_string());
            self.shared.scene.objects = before.objects.clone();
            sources = self.mesh_sources();
        }
        let mut meshes = Vec::with_capacity(sources.len());
        for (index, source) in sources.iter().enumerate() {
            match self.mesh_for(source) {
                Ok(mesh) => meshes.push(mesh),
                Err(error) => {
                    self.shared.errors.push(error);
                    let fallback = before.objects.get(index).cloned();
                    match fallback.and_then(|o| self.mesh_for(&o.mesh).ok().map(|m| (o, m))) {
                        Some((object, mesh)) => {
                            self.shared.scene.objects[index] = object;
                            meshes.push(mesh);
                        }
                        None => {
                            self.shared.meshes = None;
                            return;
                        }
                    }
                }
            }
        }
        self.shared.meshes = Some(SceneMeshes(meshes));
        self.shared.mesh_generation += 1;
        self.synced_sources = self.mesh_sources();
    }

    /// Whether a background job is working: a solve, a traced image or
    /// pass, photon maps, an overlay, the solver residuals.
    fn background_work(&mut self) -> bool {
        self.radiosity.is_running()
            || self.traced.is_running()
            || self.overlays.is_running()
            || self.teaching.is_running()
    }

    fn mesh_sources(&self) -> Vec<MeshSource> {
        self.shared
            .scene
            .objects
            .iter()
            .map(|o| o.mesh.clone())
            .collect()
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        // Typing in a field owns the keyboard: space is a character there;
        // a dialog or question holds it until answered.
        if ctx.text_edit_focused() || self.modal_open() {
            return;
        }
        let (space, undo, redo, play, method) = ctx.input_mut(|i| {
            let redo = i.consume_key(
                egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
                egui::Key::Z,
            ) || i.consume_key(egui::Modifiers::COMMAND, egui::Key::Y);
            (
                i.consume_key(egui::Modifiers::NONE, egui::Key::Space),
                i.consume_key(egui::Modifiers::COMMAND, egui::Key::Z),
                redo,
                i.consume_key(egui::Modifiers::NONE, egui::Key::P),
                i.consume_key(egui::Modifiers::NONE, egui::Key::M),
            )
        });
        if method {
            self.shared.method = self.shared.method.next();
        }
        if space {
            self.shared.scene.shading = self.shared.scene.shading.next();
        }
        if undo {
            self.request_undo();
        }
        if redo {
            self.request_redo();
        }
        if play {
            self.shared.playing = !self.shared.playing;
        }
    }

    /// Undo or redo now. Called outside the frame's edit tracking, so the
    /// step itself is not recorded as an edit.
    fn apply_history(&mut self) {
        let mut edit = self.edit();
        let stepped = match self.history_request.take() {
            Some(HistoryRequest::Undo) => self.history.undo(&mut edit),
            Some(HistoryRequest::Redo) => self.history.redo(&mut edit),
            None => false,
        };
        if stepped {
            self.set_edit(edit);
        }
    }

    fn edit(&self) -> Edit {
        Edit {
            scene: self.shared.scene.clone(),
            method: self.shared.method,
            radiosity: self.radiosity.settings,
            raytrace: self.traced.settings,
            path: self.traced.path,
            photon: self.traced.photon,
        }
    }

    fn set_edit(&mut self, edit: Edit) {
        self.shared.scene = edit.scene;
        self.shared.method = edit.method;
        self.radiosity.settings = edit.radiosity;
        self.traced.settings = edit.raytrace;
        self.traced.path = edit.path;
        self.traced.photon = edit.photon;
    }

    pub fn request_undo(&mut self) {
        self.history_request = Some(HistoryRequest::Undo);
    }

    pub fn request_redo(&mut self) {
        self.history_request = Some(HistoryRequest::Redo);
    }

    pub fn can_undo(&self) -> bool {
        self.history.can_undo()
    }

    pub fn can_redo(&self) -> bool {
        self.history.can_redo()
    }

    /// Errors float over the viewport's lower right corner, above the
    /// status bar: they push no control down, and stay until dismissed.
    fn error_notes(&mut self, ctx: &egui::Context) {
        if self.shared.errors.is_empty() {
            return;
        }
        let mut dismiss = None;
        egui::Area::new(egui::Id::unique("errors"))
            .order(egui::Order::Foreground)
            .anchor(egui::Align2::RIGHT_BOTTOM, egui::vec2(-12.0, -40.0))
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.set_max_width(560.0);
                    for (i, error) in self.shared.errors.iter().enumerate() {
                        ui.horizontal(|ui| {
                            if ui.small_button("Dismiss").clicked() {
                                dismiss = Some(i);
                            }
                            ui.add(
                                egui::Label::new(
                                    egui::RichText::new(error).color(ui.visuals().error_fg_color),
                                )
                                .wrap(),
                            );
                        });
                    }
                });
            });
        if let Some(i) = dismiss {
            self.shared.errors.remove(i);
        }
    }

    /// What is shown and how fast, most important first: at 800 points
    /// wide everything but the adapter's name fits, and that is shortened.
    fn status_bar(&mut self, ui: &mut egui::Ui) {
        let method = match self.shared.slot_method(0) {
            Method::Local => None,
            Method::Radiosity => Some(self.radiosity.state(&self.shared)),
            traced => Some(self.traced.state(&self.shared, traced)),
        };
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| {
                // Changing numbers get fixed widths: nothing moves as they tick.
                let fixed = |ui: &mut egui::Ui, width: f32, text: String| {
                    ui.add_sized(
                        [width, ui.spacing().interact_size.y],
                        egui::Label::new(text),
                    )
                };
                match method {
                    // What the global method's image stands at; the local
                    // model's shading and specular model do not light it.
                    Some(state) => {
                        ui.label(state).on_hover_text(
                            "The method lighting the viewport (M: next) and where its image stands",
                        );
                    }
                    None => {
                        ui.label(self.shared.scene.shading.name())
                            .on_hover_text("Shading mode (Space: next)");
                        ui.separator();
                        ui.label(self.shared.scene.specular_model.name())
                            .on_hover_text("Specular model");
                    }
                }
                ui.separator();
                fixed(ui, 74.0, format!("t = {:.2} s", self.shared.time))
                    .on_hover_text("Animation time: the orbiting lights follow wall time");
                ui.separator();
                let fps = self
                    .frame_clock
                    .fps()
                    .map_or_else(|| "idle".to_owned(), |f| format!("{f:.0} fps"));
                fixed(ui, 52.0, fps).on_hover_text(
                    "Frames per second of the window over the last second; \
                     idle: it renders only on input or animation",
                );
                ui.separator();
                fixed(
                    ui,
                    84.0,
                    format!("GPU {:.1} ms", self.shared.stats.last_render_ms),
                )
                .on_hover_text("GPU time of the last viewport render, submit to completion");
                ui.separator();
                let triangles = self
                    .shared
                    .meshes
                    .as_ref()
                    .map_or(0, SceneMeshes::triangle_count);
                ui.label(format!("{triangles} tris"))
                    .on_hover_text("Triangles in the scene");
                ui.separator();
                let lights = self
                    .shared
                    .scene
                    .lights
                    .iter()
                    .filter(|l| l.enabled)
                    .count();
                let drawn = self.shared.render_stats().map_or(0, |s| s.lights_uploaded);
                ui.label(format!("{lights} lights, {drawn} drawn"))
                    .on_hover_text(
                        "Lights enabled, and those drawn: a light whose contribution cannot \
                     reach any object (below 1/512) is not drawn",
                    );
                ui.separator();
                let adapter = self
                    .adapter_description()
                    .unwrap_or_else(|| "no adapter".into());
                ui.add(egui::Label::new(adapter.clone()).truncate())
                    .on_hover_text(format!("wgpu adapter and backend: {adapter}"));
            });
        });
    }

    fn take_screenshot_when_due(&mut self, ctx: &egui::Context) {
        let Some(request) = &mut self.screenshot else {
            return;
        };
        ctx.request_repaint();
        if request.frames > 0 {
            request.frames -= 1;
            return;
        }
        // The overlays are computed in the background: the picture waits
        // for them (for any image while playing), up to a minute.
        let started = *self.screenshot_due.get_or_insert_with(Instant::now);
        let overlays_ready =
            self.shared.slot_method(0) != Method::Local || self.overlays.ready(&self.shared);
        if !(overlays_ready && self.radiosity_ready() && self.traced_finished())
            && started.elapsed().as_secs() < 60
        {
            return;
        }
        let Some(request) = &self.screenshot else {
            return;
        };
        let path = request.path.clone();
        self.screenshot = None;
        let ctx2 = ctx.clone();
        ctx.request_screenshot(move |image| {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            let saved = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
                .ok_or_else(|| "the screenshot has the wrong size".to_owned())
                .and_then(|img| img.save(&path).map_err(|e| e.to_string()));
            match saved {
                Ok(()) => println!("saved {}", path.display()),
                Err(e) => eprintln!("shadelab: cannot save {}: {e}", path.display()),
            }
            ctx2.send_viewport_cmd(egui::ViewportCommand::Close);
        });
    }
}

impl eframe::App for EditorApp {
    /// Runs even while the window is minimised: closing it from the task
    /// bar still asks about unsaved changes.
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        self.files.close_requests(&mut self.shared, ctx);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let input =
            ctx.input(|i| i.pointer.is_moving() || i.pointer.any_down() || !i.events.is_empty());
        if input {
            // The path tracer's passes leave a core to the window.
            background::note_input();
        }
        self.route_escape(&ctx);
        self.shortcuts(&ctx);
        self.apply_history();
        let before = self.shared.scene.clone();
        let before_edit = self.edit();
        self.files.file_shortcuts(&mut self.shared, &ctx);
        self.files.dropped_files(&mut self.shared, &ctx);
        let switches = [
            &mut self.teaching.show_form_factors,
            &mut self.teaching.show_residuals,
            &mut self.traced.show_photons,
        ];
        (self.files).menu_bar(&mut self.shared, ui, |ui, shared| {
            toolbar::view_and_help_menus(ui, shared, switches);
        });
        toolbar::toolbar(ui, &mut self.shared);
        self.status_bar(ui);
        // Between the bars: where the floating windows may stand.
        self.shared.window_area = Some(ui.available_rect_before_wrap());
        self.side_panel(ui);
        // The viewport draws this frame's meshes: a shape or tessellation
        // changed in the panels (or a scene opened) is built first.
        self.sync_meshes(&before);
        egui::CentralPanel::default().show(ui, |ui| self.viewport_ui(ui));
        self.files.file_modals(&mut self.shared, &ctx);
        toolbar::shortcuts_window(&ctx, &mut self.shared);
        self.error_notes(&ctx);
        probe_panel::probe_window(&ctx, &mut self.probe, &self.shared);
        (self.teaching).windows(&ctx, &self.shared, &mut self.radiosity);

        self.sync_meshes(&before);
        if self.shared.scene.specular_model != before.specular_model {
            // From the panel or the toolbar: offer to keep the highlight's size.
            self.panels.rescale_offer =
                Some((before.specular_model, self.shared.scene.specular_model));
        }
        let gesture = ctx.input(|i| i.pointer.any_down()) || ctx.dragged_id().is_some();
        self.history.track(&before_edit, &self.edit(), gesture);
        if self.history_request.is_some() {
            // An Undo or Redo button: applied after tracking, shown next frame.
            self.apply_history();
            self.sync_meshes(&before);
            ctx.request_repaint();
        }
        let since_last_frame = self.frame_clock.tick(ctx.input(|i| i.time));
        if self.shared.playing {
            // Wall time, not frame time: a slow frame drops frames, it
            // does not slow the lights. The frame that starts playing
            // follows a pause and adds nothing.
            if self.was_playing {
                self.shared.time += since_last_frame;
            }
            ctx.request_repaint();
        } else if self.shared.scene != before {
            // The change shows in the next frame.
            ctx.request_repaint();
        }
        self.was_playing = self.shared.playing;
        if self.background_work() {
            ctx.request_repaint_after(PROGRESS_REPAINT);
        }
        // Left alone, the status bar's frame rate turns to "idle".
        if let Some(after) = self.frame_clock.refresh_after() {
            ctx.request_repaint_after(after);
        }
        let unsaved = self.unsaved();
        (self.files.recovery).autosave(&ctx, &mut self.shared, unsaved);
        self.take_screenshot_when_due(&ctx);
    }
}

impl EditorApp {
    /// Renders view `slot` of `scene` when it, the time or its size changed.
    fn render_if_changed(&mut self, slot: usize, scene: &Scene, size: [u32; 2]) {
        let wanted = self.shared.slot_method(slot);
        let (Some(renderer), Some(egui_renderer), Some(meshes)) = (
            self.shared.renderer.as_mut(),
            self.shared.egui_renderer.as_ref(),
            self.shared.meshes.as_ref(),
        ) else {
            return;
        };
        // Radiosity draws its last upload; before the first, the local model,
        // which is also under the ray-traced image until it comes.
        let method = match wanted {
            Method::Radiosity if renderer.has_radiance() => Method::Radiosity,
            _ => Method::Local,
        };
        let view = &mut self.shared.views[slot];
        let key = match method {
            Method::Radiosity => (scene.clone(), 0.0, size, method, self.radiosity.generation),
            _ => (
                scene.clone(),
                self.shared.time,
                size,
                method,
                self.shared.mesh_generation,
            ),
        };
        if view.last_rendered.as_ref() == Some(&key) {
            return;
        }
        let viewport = match Viewport::ensure(view.viewport.take(), renderer, egui_renderer, size) {
            Ok(viewport) => viewport,
            Err(e) => {
                self.shared.errors.push(e.to_string());
                return;
            }
        };
        if std::mem::take(&mut self.shared.warm_up_pending) {
            // Build every shading mode's pipelines now: a later switch
            // (the space bar) then costs no frame.
            renderer.warm_up(scene, meshes, self.shared.time, TargetFormat::Rgba8);
        }
        let started = Instant::now();
        let result = match method {
            Method::Radiosity => renderer.render_radiance(scene, &viewport.target),
            _ => renderer.render(scene, meshes, self.shared.time, &viewport.target),
        }
        .and_then(|()| renderer.wait_idle());
        view.viewport = Some(viewport);
        view.last_rendered = Some(key);
        match result {
            Ok(()) => {
                self.shared.stats.rendered_frames += 1;
                self.shared.stats.last_render_ms = started.elapsed().as_secs_f32() * 1e3;
                renderer.retain_meshes(meshes);
            }
            Err(e) => {
                let message = e.to_string();
                if !self.shared.errors.contains(&message) {
                    self.shared.errors.push(message);
                }
            }
        }
    }
}

impl EditorApp {
    /// What this frame's Escape is for, decided before anything is drawn:
    /// it closes the topmost window here, or it is left free for a job.
    fn route_escape(&mut self, ctx: &egui::Context) {
        self.shared.escape_free = false;
        match escape::route(ctx, self.modal_open(), |title| self.window_open(title)) {
            Escape::Taken => {}
            Escape::Close(title) => self.close_window(title),
            Escape::Free => self.shared.escape_free = true,
        }
    }

    fn window_open(&self, title: &str) -> bool {
        match title {
            "Keyboard shortcuts" => self.shared.show_shortcuts,
            "Pixel probe" => self.probe.is_some(),
            "Form factors" => self.teaching.show_form_factors,
            "Solver residuals" => self.teaching.show_residuals,
            "Patch" => self.teaching.probed.is_some(),
            _ => false,
        }
    }

    fn close_window(&mut self, title: &str) {
        match title {
            "Keyboard shortcuts" => self.shared.show_shortcuts = false,
            "Pixel probe" => self.probe = None,
            "Form factors" => self.teaching.show_form_factors = false,
            "Solver residuals" => self.teaching.show_residuals = false,
            "Patch" => self.teaching.probed = None,
            _ => {}
        }
    }

    /// The Global illumination section of the side panel: the method, and
    /// each global method's settings.
    fn global_panel(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label("Method");
            for method in Method::ALL {
                ui.selectable_value(&mut self.shared.method, method, method.name())
                    .on_hover_text(method.tooltip());
            }
        });
        for method in [
            Method::Radiosity,
            Method::RayTracing,
            Method::PathTracing,
            Method::PhotonMapping,
        ] {
            egui::CollapsingHeader::new(method.name())
                .id_salt(("global settings", method))
                .open(self.shared.method.eq(&method).then_some(true))
                .show(ui, |ui| match method {
                    Method::Radiosity => self.radiosity.panel(&self.shared, ui),
                    Method::RayTracing => self.traced.ray_panel(ui),
                    Method::PathTracing => self.traced.path_panel(ui, &self.shared),
                    _ => {
                        let maps = self.traced.maps_in_view(&self.shared);
                        let traced = &mut self.traced;
                        let settings = (&mut traced.photon, &mut traced.show_photons);
                        photon_view::photon_panel(ui, settings.0, settings.1, maps);
                    }
                });
        }
    }

    /// The viewport: its image or images, what is painted over them, and
    /// the camera input and clicks on it.
    fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        let points = ui.available_size();
        let (rect, response) = ui.allocate_exact_size(points, egui::Sense::click_and_drag());
        self.shared.viewport_rect = Some(rect);
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, "Viewport"));
        let home = self.files.home_camera();
        camera_input(&mut self.shared.scene.camera, &home, &response, ui);
        self.radiosity.update(&mut self.shared, ui.ctx());
        let variant = self.shared.compare.variant(&self.shared.scene);
        // Two halves side by side (three panes when comparing methods: the
        // difference on the right), or the whole panel.
        let panes = match (&variant, self.shared.compare) {
            (None, _) => 1,
            (Some(_), Compare::Methods) => 3,
            (Some(_), _) => 2,
        };
        let halves: Vec<egui::Rect> = (0..panes)
            .map(|k| {
                let width = rect.width() / panes as f32;
                let pane = egui::Rect::from_min_size(
                    rect.min + egui::vec2(width * k as f32, 0.0),
                    egui::vec2(width, rect.height()),
                );
                if panes > 1 {
                    pane.shrink2(egui::vec2(1.0, 0.0))
                } else {
                    pane
                }
            })
            .collect();
        let scenes: Vec<Scene> = std::iter::once(self.shared.scene.clone())
            .chain(variant)
            .collect();
        for (slot, (half, scene)) in halves.iter().zip(&scenes).enumerate() {
            let Some(size) = physical_size(half.size(), ui.ctx().pixels_per_point()) else {
                return;
            };
            self.render_if_changed(slot, scene, size);
            if slot == 0 {
                if response.clicked()
                    && let Some(pos) = response.interact_pointer_pos()
                    && half.contains(pos)
                {
                    let ppp = ui.ctx().pixels_per_point();
                    let at = (pos - half.min) * ppp;
                    let pixel = (at.x as u32, at.y as u32);
                    match self.shared.slot_method(0) {
                        Method::Local => self.probe_pixel(pixel),
                        Method::Radiosity => self.teaching.probed = Some(pixel),
                        // The traced images have no probe yet.
                        Method::RayTracing | Method::PathTracing | Method::PhotonMapping => {}
                    }
                }
                if let Some(probe) = &mut self.probe {
                    probe.update(&self.shared, size);
                }
            }
            if let Some(viewport) = &self.shared.views[slot].viewport {
                egui::Image::new((viewport.texture, half.size())).paint_at(ui, *half);
            }
            let method = self.shared.slot_method(slot);
            if matches!(
                method,
                Method::RayTracing | Method::PathTracing | Method::PhotonMapping
            ) {
                (self.traced).paint(&self.shared, ui, *half, method, size);
            }
            if slot == 0 && method == Method::Local {
                // Over the image: painted before it, they were covered.
                self.overlays.paint(ui, *half, size, &self.shared);
            }
            if method == Method::Local
                && let Some(note) = unlit_note(scene)
            {
                overlays::paint_banner(ui, *half, note);
            }
            if method == Method::Radiosity {
                if slot == 0 {
                    (self.teaching).paint_patch_highlight(
                        ui,
                        *half,
                        &self.shared,
                        &mut self.radiosity,
                    );
                }
                self.radiosity.status(&self.shared, ui, *half);
            }
            if scenes.len() > 1 {
                let label = match method {
                    Method::Local => format!(
                        "{:?} shading, {}",
                        scene.shading,
                        scene.specular_model.name()
                    ),
                    _ => method.name().to_owned(),
                };
                ui.painter().text(
                    half.left_top() + egui::vec2(8.0, 6.0),
                    egui::Align2::LEFT_TOP,
                    label,
                    egui::FontId::proportional(14.0),
                    egui::Color32::WHITE,
                );
            }
        }
        if let Some(&pane) = halves.get(2) {
            let traced = match self.shared.slot_method(1) {
                Method::Local | Method::Radiosity => None,
                _ => self.traced.current(&self.shared),
            };
            (self.teaching).difference_pane(ui, pane, &self.shared, traced);
        }
        gizmos::light_gizmos(ui, halves[0], &mut self.shared.scene, self.shared.time);
        let camera = &self.shared.scene.camera;
        probe_panel::vector_glyphs(self.probe.as_ref(), camera, ui, halves[0]);
    }

    /// The side panel: every section of the scene's parameters.
    fn side_panel(&mut self, ui: &mut egui::Ui) {
        // The panel keeps its width as sections open and close (the scroll
        // area does not shrink to its content), wide enough for the widest row.
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(PANEL_WIDTH)
            .min_size(PANEL_WIDTH)
            .show(ui, |ui| {
                ui.style_mut().number_formatter = panels::number_formatter();
                egui::ScrollArea::vertical()
                    .auto_shrink([false, true])
                    .show(ui, |ui| {
                        ui.horizontal(|ui| {
                            if ui
                                .add_enabled(self.can_undo(), egui::Button::new("Undo"))
                                .on_hover_text("Ctrl+Z")
                                .clicked()
                            {
                                self.request_undo();
                            }
                            if ui
                                .add_enabled(self.can_redo(), egui::Button::new("Redo"))
                                .on_hover_text("Ctrl+Shift+Z")
                                .clicked()
                            {
                                self.request_redo();
                            }
                        });
                        egui::CollapsingHeader::new("Presets")
                            .show(ui, |ui| self.files.presets_ui(&mut self.shared, ui));
                        egui::CollapsingHeader::new("Shading")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::shading_ui(
                                    ui,
                                    &mut self.shared,
                                    &mut self.panels.rescale_offer,
                                )
                            });
                        egui::CollapsingHeader::new("Material")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::material_section(ui, &mut self.shared);
                            });
                        egui::CollapsingHeader::new("Lights")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::lights_ui(ui, &mut self.shared, &mut self.panels.plot_light)
                            });
                        // View, Compare and Plots come before the Scene: in reach
                        // without scrolling at 1280×800.
                        egui::CollapsingHeader::new("View")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::view_ui(ui, &mut self.shared.scene);
                                panels::compare_ui(ui, &mut self.shared);
                            });
                        egui::CollapsingHeader::new("Plots").show(ui, |ui| {
                            let probe = self.probe.as_ref();
                            panels::plots_panel(
                                ui,
                                &self.shared,
                                &mut self.panels.plot_light,
                                probe,
                            );
                        });
                        egui::CollapsingHeader::new("Global illumination")
                            .default_open(self.shared.method != Method::Local)
                            .show(ui, |ui| self.global_panel(ui));
                        egui::CollapsingHeader::new("Overlays")
                            .default_open(true)
                            .show(ui, |ui| panels::diagnostics_ui(ui, &mut self.shared));
                        egui::CollapsingHeader::new("Scene")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::scene_ui(ui, &mut self.shared, &mut self.panels.obj_path)
                            });
                        let home = self.files.home_camera();
                        egui::CollapsingHeader::new("Camera")
                            .show(ui, |ui| panels::camera_ui(ui, &mut self.shared.scene, home));
                        egui::CollapsingHeader::new("Animation")
                            .default_open(true)
                            .show(ui, |ui| panels::animation_ui(ui, &mut self.shared));
                    });
            });
    }
}
