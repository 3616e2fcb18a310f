//! What the editor's parts share: the scene and how it is shown, the
//! meshes and the renderer that draw it, and the view it is drawn into.
//! The parts take it as an argument; none of them holds another.

use std::sync::Arc;

use egui::epaint::mutex::RwLock;

use super::viewport::Viewport;
use crate::mesh::SceneMeshes;
use crate::render::{RenderStats, Renderer};
use crate::scene::{Method, Scene};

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
pub struct View {
    pub viewport: Option<Viewport>,
    /// What was last rendered: rendering happens only when it changed.
    pub last_rendered: Option<ViewKey>,
}

/// The scene, the time, the target size, the method, and the generation
/// of what the method draws from (the meshes, or radiosity's upload).
pub type ViewKey = (Scene, f32, [u32; 2], Method, u64);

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

pub struct Shared {
    pub scene: Scene,
    /// Messages shown in the window until dismissed, newest last.
    pub errors: Vec<String>,
    /// How the viewport lights the scene.
    pub method: Method,
    /// What the viewport compares, side by side.
    pub compare: Compare,
    pub playing: bool,
    /// Animation time in seconds.
    pub time: f32,
    pub stats: Stats,
    /// Which object the material panel edits.
    pub selected_object: usize,
    /// Mark the pixels that are black or white for a reason.
    pub show_diagnostics: bool,
    /// Show |this mode's image - the exact image| in false color.
    pub show_heatmap: bool,
    /// The keyboard shortcuts window (F1) is open.
    pub show_shortcuts: bool,
    /// Counts rebuilds of `meshes`, so that views drawn with older ones redraw.
    pub(super) mesh_generation: u64,
    pub(super) meshes: Option<SceneMeshes>,
    pub(super) renderer: Option<Renderer>,
    /// egui's renderer, where the viewport's texture is registered.
    pub(super) egui_renderer: Option<Arc<RwLock<egui_wgpu::Renderer>>>,
    /// The viewport, and the second half of a comparison.
    pub(super) views: [View; 2],
    /// Build the pipelines of every shading mode before the next render.
    pub(super) warm_up_pending: bool,
    /// This frame's Escape is taken by nothing else: it stops the job in view.
    pub(super) escape_free: bool,
    /// Where the windows may stand: between the toolbar and the status
    /// bar, so that none covers either.
    pub(super) window_area: Option<egui::Rect>,
    /// The viewport, where clicked pixels are counted from.
    pub(super) viewport_rect: Option<egui::Rect>,
}

impl Shared {
    pub(super) fn new(
        scene: Scene,
        renderer: Option<Renderer>,
        egui_renderer: Option<Arc<RwLock<egui_wgpu::Renderer>>>,
        errors: Vec<String>,
    ) -> Self {
        Self {
            scene,
            errors,
            method: Method::Local,
            compare: Compare::Off,
            playing: false,
            time: 0.0,
            stats: Stats::default(),
            selected_object: crate::scene::subject::SUBJECT,
            show_diagnostics: false,
            show_heatmap: false,
            show_shortcuts: false,
            mesh_generation: 0,
            meshes: None,
            renderer,
            egui_renderer,
            views: Default::default(),
            warm_up_pending: true,
            escape_free: false,
            window_area: None,
            viewport_rect: None,
        }
    }

    /// The method each view slot shows: comparing methods puts the local
    /// model on the left and radiosity on the right.
    pub fn slot_method(&self, slot: usize) -> Method {
        match (self.compare, slot, self.method) {
            (Compare::Methods, 0, _) => Method::Local,
            (Compare::Methods, _, Method::Local) => Method::Radiosity,
            _ => self.method,
        }
    }

    /// The physical size of view `slot`'s target, once it rendered.
    pub(super) fn view_size(&self, slot: usize) -> Option<[u32; 2]> {
        let viewport = self.views[slot].viewport.as_ref()?;
        Some([viewport.target.width, viewport.target.height])
    }

    /// The viewport's last image (the left half when comparing), read back from the GPU.
    pub fn viewport_image(&self) -> Option<image::RgbaImage> {
        self.view_image(0)
    }

    /// The right half of a comparison, read back from the GPU.
    pub fn compared_image(&self) -> Option<image::RgbaImage> {
        self.view_image(1)
    }

    fn view_image(&self, slot: usize) -> Option<image::RgbaImage> {
        let (renderer, viewport) = (self.renderer.as_ref()?, self.views[slot].viewport.as_ref()?);
        renderer.read_rgba8(&viewport.target).ok()
    }

    /// What the renderer's last render did (lights drawn, pipelines built).
    pub fn render_stats(&self) -> Option<&RenderStats> {
        self.renderer.as_ref().map(Renderer::last_stats)
    }

    pub fn adapter_description(&self) -> Option<String> {
        self.renderer.as_ref().map(Renderer::adapter_description)
    }

    /// Whether this frame's Escape is for the job in view: pressed, and
    /// taken by no field, menu, dialog or window.
    pub(super) fn free_escape(&self) -> bool {
        self.escape_free
    }

    /// Shows `scene` in place of the scene, as it is: no question asked.
    pub(super) fn put_scene(&mut self, scene: Scene) {
        self.scene = scene;
        self.warm_up_pending = true;
        self.selected_object = self
            .selected_object
            .min(self.scene.objects.len().saturating_sub(1));
    }
}
