//! The side panel: every scene parameter, each with a tooltip naming the
//! term it drives and its formula.
//!
//! One file per section; the widgets they share and the names they show are
//! files of their own below them. The order the sections are drawn in is the
//! side panel's (`EditorApp::side_panel`, in app/mod.rs).

use crate::scene::SpecularModel;

mod animation;
mod camera;
mod color;
mod diagnostics;
mod lights;
mod material;
mod names;
mod plots;
mod scene;
mod shading;
mod view;
mod widgets;

pub use animation::animation_ui;
pub use camera::camera_ui;
pub use diagnostics::diagnostics_ui;
pub use lights::lights_ui;
pub use material::material_section;
pub use names::{shading_tooltip, term_tooltip};
pub use plots::plots_panel;
pub use scene::scene_ui;
pub use shading::shading_ui;
pub use view::{compare_ui, view_ui};
pub use widgets::number_formatter;

/// The side panel's own state: what its sections show and offer.
#[derive(Default)]
pub struct Panels {
    /// The specular model just changed (from, to): offer to rescale shininess.
    pub rescale_offer: Option<(SpecularModel, SpecularModel)>,
    /// Which light the plots show.
    pub plot_light: usize,
    /// The OBJ path typed in the scene panel.
    pub obj_path: String,
}
