//! The editor: an eframe window with the live viewport beside panels holding
//! every scene parameter. The viewport is the [`Renderer`]'s offscreen
//! target, shown as an egui image: the pixels `shadelab render` writes.

mod clock;
mod escape;
mod files;
mod global_teaching;
mod global_view;
pub mod history;
mod overlays;
mod panels;
mod photon_view;
mod probe_panel;
mod recovery;
mod teaching;
mod toolbar;
mod traced_view;
mod viewport;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use egui::epaint::mutex::RwLock;

use crate::mesh::{Mesh, SceneMeshes, build_mesh, load_obj};
use crate::render::{RenderStats, Renderer, TargetFormat};
use crate::mesh::place_model;
use crate::scene::subject::SUBJECT;
use crate::scene::{MeshSource, Scene};
pub use files::FileAction;
use files::FileDialog;
pub use global_view::{Method, RadiosityView};
use history::History;
pub use overlays::HEATMAP_SCALE;
pub use photon_view::{Dots, Maps};
pub use traced_view::{PathSettings, Traced, TracedView, Tracer};
use viewport::Viewport;

/// How many built meshes are kept for reuse (switching shapes back and forth).
const MESH_CACHE: usize = 64;

/// How often a background job's progress is repainted while it runs, with
/// or without input: a few times a second, and no more.
pub const PROGRESS_REPAINT: std::time::Duration = std::time::Duration::from_millis(250);

/// A request to save the window as a PNG after some frames, then close.
#[derive(Debug)]
pub struct ScreenshotRequest {
    pub path: PathBuf,
    pub frames: u32,
}

/// Counters for the status bar and the tests.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    /// Viewport images rendered since start.
    pub rendered_frames: u64,
    /// GPU time of the last viewport render, submit to completion.
    pub last_render_ms: f32,
}

/// One rendered image in the viewport.
#[derive(Default)]
struct View {
    viewport: Option<Viewport>,
    /// What was last rendered: rendering happens only when it changed.
    last_rendered: Option<ViewKey>,
}

/// The scene, the time, the target size, the method, and the generation
/// of what the method draws from (the meshes, or radiosity's upload).
type ViewKey = (Scene, f32, [u32; 2], Method, u64);

/// A split viewport: the scene on the left, a variant of it on the right,
/// from the same camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compare {
    Off,
    /// The right half in this shading mode.
    Shading(crate::scene::ShadingMode),
    /// The right half with the other specular model.
    SpecularModels,
    /// The local model on the left, radiosity on the right, and their
    /// difference: what the local model misses.
    Methods,
}

impl Compare {
    pub const ALL: [Self; 6] = [
        Self::Off,
        Self::Shading(crate::scene::ShadingMode::Flat),
        Self::Shading(crate::scene::ShadingMode::Gouraud),
        Self::Shading(crate::scene::ShadingMode::Phong),
        Self::SpecularModels,
        Self::Methods,
    ];

    /// The right half's scene, or `None` when not comparing.
    pub fn variant(self, scene: &Scene) -> Option<Scene> {
        use crate::scene::SpecularModel;
        let mut other = scene.clone();
        match self {
            Self::Off => return None,
            Self::Methods => {}
            Self::Shading(mode) => other.shading = mode,
            Self::SpecularModels => {
                other.specular_model = match scene.specular_model {
                    SpecularModel::BlinnPhong => SpecularModel::Phong,
                    SpecularModel::Phong => SpecularModel::BlinnPhong,
                }
            }
        }
        Some(other)
    }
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
    pub scene: Scene,
    history_request: Option<HistoryRequest>,
    /// The mesh sources `meshes` was built from.
    synced_sources: Vec<MeshSource>,
    /// Counts rebuilds of `meshes`, so that views drawn with older ones redraw.
    mesh_generation: u64,
    meshes: Option<SceneMeshes>,
    mesh_cache: Vec<(MeshSource, Arc<Mesh>)>,
    renderer: Option<Renderer>,
    /// egui's renderer, where the viewport's texture is registered.
    egui_renderer: Option<Arc<RwLock<egui_wgpu::Renderer>>>,
    /// The viewport, and the second half of a comparison.
    views: [View; 2],
    /// What the viewport compares, side by side.
    pub compare: Compare,
    history: History<Edit>,
    /// Messages shown in the window until dismissed, newest last.
    pub errors: Vec<String>,
    pub playing: bool,
    /// Whether the last frame played: its step belongs to the animation.
    was_playing: bool,
    frame_clock: clock::FrameClock,
    /// Animation time in seconds.
    pub time: f32,
    pub stats: Stats,
    /// Which object the material panel edits.
    pub selected_object: usize,
    /// The OBJ path typed in the scene panel.
    obj_path: String,
    screenshot: Option<ScreenshotRequest>,
    /// When the screenshot's frames were done (it then waits for the overlays).
    screenshot_due: Option<Instant>,
    /// The preset file the scene was opened from or saved to.
    pub current_file: Option<PathBuf>,
    /// The scene as that file holds it, to tell unsaved changes.
    saved_scene: Option<Scene>,
    /// Recently opened or saved files, newest first, and where they are kept.
    pub recent: Vec<PathBuf>,
    recent_store: Option<PathBuf>,
    pub file_dialog: Option<FileDialog>,
    /// The question about unsaved changes, and notices of where files went.
    guard: files::Guard,
    /// The autosave, and the offer to restore the last session's.
    recovery: recovery::Recovery,
    /// Build the pipelines of every shading mode before the next render.
    warm_up_pending: bool,
    /// The specular model just changed (from, to): offer to rescale shininess.
    pub rescale_offer: Option<(crate::scene::SpecularModel, crate::scene::SpecularModel)>,
    /// Which light the plots show.
    pub plot_light: usize,
    /// The pixel probe, once a pixel was clicked.
    pub probe: Option<probe_panel::ProbeState>,
    /// Mark the pixels that are black or white for a reason.
    pub show_diagnostics: bool,
    /// Show |this mode's image - the exact image| in false color.
    pub show_heatmap: bool,
    /// The keyboard shortcuts window (F1) is open.
    pub show_shortcuts: bool,
    /// This frame's Escape is taken by nothing else: it stops the job in view.
    escape_free: bool,
    /// The heatmap and diagnostics images, computed in the background.
    overlays: overlays::Overlays,
    /// How the viewport lights the scene.
    pub method: Method,
    pub radiosity: RadiosityView,
    /// Radiosity's teaching views: the difference, F, residuals, patches.
    pub teaching: global_teaching::GlobalTeaching,
    pub traced: traced_view::TracedView,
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
        let mut app = Self {
            scene: scene.clone(),
            history_request: None,
            synced_sources: Vec::new(),
            mesh_generation: 0,
            meshes: None,
            mesh_cache: Vec::new(),
            renderer,
            egui_renderer: cc
                .wgpu_render_state
                .as_ref()
                .map(|s| Arc::clone(&s.renderer)),
            views: Default::default(),
            compare: Compare::Off,
            history: History::default(),
            errors,
            playing: false,
            was_playing: false,
            frame_clock: clock::FrameClock::default(),
            time: 0.0,
            stats: Stats::default(),
            selected_object: SUBJECT,
            obj_path: String::new(),
            screenshot: None,
            screenshot_due: None,
            current_file: None,
            // A fresh scene has nothing unsaved yet.
            saved_scene: Some(scene.clone()),
            recent: Vec::new(),
            recent_store: None,
            file_dialog: None,
            guard: files::Guard::default(),
            recovery: recovery::Recovery::default(),
            warm_up_pending: true,
            rescale_offer: None,
            plot_light: 0,
            probe: None,
            show_diagnostics: false,
            show_heatmap: false,
            show_shortcuts: false,
            escape_free: false,
            overlays: overlays::Overlays::default(),
            method: Method::Local,
            radiosity: RadiosityView::default(),
            teaching: global_teaching::GlobalTeaching::default(),
            traced: traced_view::TracedView::default(),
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
        self.renderer.as_ref().map(Renderer::last_stats)
    }

    /// Builds the pipelines of every shading mode before the next render.
    pub fn request_warm_up(&mut self) {
        self.warm_up_pending = true;
    }

    /// Live object counts of the editor's wgpu device (shared with egui).
    pub fn gpu_counters(&self) -> Option<wgpu::InternalCounters> {
        self.renderer
            .as_ref()
            .map(|r| r.device().get_internal_counters())
    }

    pub fn adapter_description(&self) -> Option<String> {
        self.renderer.as_ref().map(Renderer::adapter_description)
    }

    /// The right half of a comparison, read back from the GPU.
    pub fn compared_image(&self) -> Option<image::RgbaImage> {
        let (renderer, viewport) = (self.renderer.as_ref()?, self.views[1].viewport.as_ref()?);
        renderer.read_rgba8(&viewport.target).ok()
    }

    /// The viewport's last image (the left half when comparing), read back from the GPU.
    pub fn viewport_image(&self) -> Option<image::RgbaImage> {
        let (renderer, viewport) = (self.renderer.as_ref()?, self.views[0].viewport.as_ref()?);
        renderer.read_rgba8(&viewport.target).ok()
    }

    pub fn meshes(&self) -> Option<&SceneMeshes> {
        self.meshes.as_ref()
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
        let Some(object) = self.scene.objects.get(SUBJECT) else {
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
                place_model(&mut self.scene, &loaded);
            }
            Err(error) => {
                self.errors.push(error.to_string());
                self.scene.objects = before.objects.clone();
            }
        }
    }

    /// Builds meshes for sources that changed. A mesh that fails to build
    /// is reported and its object keeps the source it had in `before`, so
    /// nothing is lost and the scene stays drawable.
    fn sync_meshes(&mut self, before: &Scene) {
        self.place_new_model(before);
        let mut sources = self.mesh_sources();
        if sources == self.synced_sources && self.meshes.is_some() {
            return;
        }
        // Before any mesh is built: a change (a tessellation slider) that
        // would take the scene over its triangle budget is undone.
        let over_budget = self.scene.check_triangle_budget(|source| {
            let cached = self.mesh_cache.iter().find(|(s, _)| s == source);
            cached.map_or(0, |(_, mesh)| mesh.triangle_count() as u64)
        });
        if let Err((_, error)) = over_budget {
            self.errors.push(error.to_string());
            self.scene.objects = before.objects.clone();
            sources = self.mesh_sources();
        }
        let mut meshes = Vec::with_capacity(sources.len());
        for (index, source) in sources.iter().enumerate() {
            match self.mesh_for(source) {
                Ok(mesh) => meshes.push(mesh),
                Err(error) => {
                    self.errors.push(error);
                    let fallback = before.objects.get(index).cloned();
                    match fallback.and_then(|o| self.mesh_for(&o.mesh).ok().map(|m| (o, m))) {
                        Some((object, mesh)) => {
                            self.scene.objects[index] = object;
                            meshes.push(mesh);
                        }
                        None => {
                            self.meshes = None;
                            return;
                        }
                    }
                }
            }
        }
        self.meshes = Some(SceneMeshes(meshes));
        self.mesh_generation += 1;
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
        self.scene.objects.iter().map(|o| o.mesh.clone()).collect()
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
            self.method = self.method.next();
        }
        if space {
            self.scene.shading = self.scene.shading.next();
        }
        if undo {
            self.request_undo();
        }
        if redo {
            self.request_redo();
        }
        if play {
            self.playing = !self.playing;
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
            scene: self.scene.clone(),
            method: self.method,
            radiosity: self.radiosity.settings,
            raytrace: self.traced.settings,
            path: self.traced.path,
            photon: self.traced.photon,
        }
    }

    fn set_edit(&mut self, edit: Edit) {
        self.scene = edit.scene;
        self.method = edit.method;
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
        if self.errors.is_empty() {
            return;
        }
        let mut dismiss = None;
        egui::Area::new(egui::Id::unique("errors"))
            .order(egui::Order::Foreground)
            .anchor(egui::Align2::RIGHT_BOTTOM, egui::vec2(-12.0, -40.0))
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.set_max_width(560.0);
                    for (i, error) in self.errors.iter().enumerate() {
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
            self.errors.remove(i);
        }
    }

    /// What is shown and how fast, most important first: at 800 points
    /// wide everything but the adapter's name fits, and that is shortened.
    fn status_bar(&mut self, ui: &mut egui::Ui) {
        let method = match self.slot_method(0) {
            Method::Local => None,
            Method::Radiosity => Some(self.radiosity_state()),
            traced => Some(self.traced_state(traced)),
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
                        ui.label(self.scene.shading.name())
                            .on_hover_text("Shading mode (Space: next)");
                        ui.separator();
                        ui.label(self.scene.specular_model.name())
                            .on_hover_text("Specular model");
                    }
                }
                ui.separator();
                fixed(ui, 74.0, format!("t = {:.2} s", self.time))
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
                fixed(ui, 84.0, format!("GPU {:.1} ms", self.stats.last_render_ms))
                    .on_hover_text("GPU time of the last viewport render, submit to completion");
                ui.separator();
                let triangles = self.meshes.as_ref().map_or(0, SceneMeshes::triangle_count);
                ui.label(format!("{triangles} tris"))
                    .on_hover_text("Triangles in the scene");
                ui.separator();
                let lights = self.scene.lights.iter().filter(|l| l.enabled).count();
                let drawn = self.render_stats().map_or(0, |s| s.lights_uploaded);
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
        let overlays_ready = self.slot_method(0) != Method::Local || self.overlays_ready();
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
        self.close_requests(ctx);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.route_escape(&ctx);
        self.shortcuts(&ctx);
        self.apply_history();
        let before = self.scene.clone();
        let before_edit = self.edit();
        self.file_shortcuts(&ctx);
        self.dropped_files(&ctx);
        self.menu_bar(ui);
        self.toolbar(ui);
        self.status_bar(ui);
        // Between the bars: where the floating windows may stand.
        self.teaching.area = Some(ui.available_rect_before_wrap());
        panels::side_panel(self, ui);
        // The viewport draws this frame's meshes: a shape or tessellation
        // changed in the panels (or a scene opened) is built first.
        self.sync_meshes(&before);
        egui::CentralPanel::default().show(ui, |ui| self.viewport_ui(ui));
        self.file_modals(&ctx);
        self.shortcuts_window(&ctx);
        self.error_notes(&ctx);
        probe_panel::probe_window(&ctx, self);
        self.radiosity_windows(&ctx);

        self.sync_meshes(&before);
        if self.scene.specular_model != before.specular_model {
            // From the panel or the toolbar: offer to keep the highlight's size.
            self.rescale_offer = Some((before.specular_model, self.scene.specular_model));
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
        if self.playing {
            // Wall time, not frame time: a slow frame drops frames, it
            // does not slow the lights. The frame that starts playing
            // follows a pause and adds nothing.
            if self.was_playing {
                self.time += since_last_frame;
            }
            ctx.request_repaint();
        } else if self.scene != before {
            // The change shows in the next frame.
            ctx.request_repaint();
        }
        self.was_playing = self.playing;
        if self.background_work() {
            ctx.request_repaint_after(PROGRESS_REPAINT);
        }
        // Left alone, the status bar's frame rate turns to "idle".
        if let Some(after) = self.frame_clock.refresh_after() {
            ctx.request_repaint_after(after);
        }
        self.autosave(&ctx);
        self.take_screenshot_when_due(&ctx);
    }
}

impl EditorApp {
    /// Renders view `slot` of `scene` when it, the time or its size changed.
    fn render_if_changed(&mut self, slot: usize, scene: &Scene, size: [u32; 2]) {
        let wanted = self.slot_method(slot);
        let (Some(renderer), Some(egui_renderer), Some(meshes)) = (
            self.renderer.as_mut(),
            self.egui_renderer.as_ref(),
            self.meshes.as_ref(),
        ) else {
            return;
        };
        // Radiosity draws its last upload; before the first, the local model,
        // which is also under the ray-traced image until it comes.
        let method = match wanted {
            Method::Radiosity if renderer.has_radiance() => Method::Radiosity,
            _ => Method::Local,
        };
        let view = &mut self.views[slot];
        let key = match method {
            Method::Radiosity => (scene.clone(), 0.0, size, method, self.radiosity.generation),
            _ => (scene.clone(), self.time, size, method, self.mesh_generation),
        };
        if view.last_rendered.as_ref() == Some(&key) {
            return;
        }
        let viewport = match Viewport::ensure(view.viewport.take(), renderer, egui_renderer, size) {
            Ok(viewport) => viewport,
            Err(e) => {
                self.errors.push(e.to_string());
                return;
            }
        };
        if std::mem::take(&mut self.warm_up_pending) {
            // Build every shading mode's pipelines now: a later switch
            // (the space bar) then costs no frame.
            renderer.warm_up(scene, meshes, self.time, TargetFormat::Rgba8);
        }
        let started = Instant::now();
        let result = match method {
            Method::Radiosity => renderer.render_radiance(scene, &viewport.target),
            _ => renderer.render(scene, meshes, self.time, &viewport.target),
        }
        .and_then(|()| renderer.wait_idle());
        view.viewport = Some(viewport);
        view.last_rendered = Some(key);
        match result {
            Ok(()) => {
                self.stats.rendered_frames += 1;
                self.stats.last_render_ms = started.elapsed().as_secs_f32() * 1e3;
                renderer.retain_meshes(meshes);
            }
            Err(e) => {
                let message = e.to_string();
                if !self.errors.contains(&message) {
                    self.errors.push(message);
                }
            }
        }
    }
}
