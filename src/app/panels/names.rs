//! What the panels and the toolbar call things: each shading mode's and
//! term view's tooltip, each light kind's and subject's name.

use crate::scene::subject::Subject;
use crate::scene::{LightKind, ShadingMode, TermView};

pub fn shading_tooltip(mode: ShadingMode) -> &'static str {
    match mode {
        ShadingMode::Flat => {
            "Flat — one color per triangle, lit at its centroid with its face normal"
        }
        ShadingMode::Gouraud => {
            "Gouraud — lit at each vertex, clamped, colors interpolated across the triangle"
        }
        ShadingMode::Phong => "Phong — position and normal interpolated, lit at every pixel",
    }
}

pub fn term_tooltip(view: TermView) -> &'static str {
    match view {
        TermView::Full => "Ke + Σ [Ka×A + att·spot·(Kd×C·max(0,N·L) + Ks×C·spec)]",
        TermView::Emissive => "Ke — added once, not per light",
        TermView::Ambient => "Σ Ka×A — neither attenuated nor coned",
        TermView::Diffuse => "Σ att·spot·Kd×C·max(0, N·L)",
        TermView::Specular => "Σ att·spot·Ks×C·spec, zero where N·L ≤ 0",
    }
}

pub fn light_kind_name(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Directional { .. } => "directional",
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
    }
}

pub fn subject_name(subject: &Option<Subject>) -> &'static str {
    match subject {
        Some(Subject::Cube) => "Cube on plane",
        Some(Subject::Sphere) => "Sphere",
        Some(Subject::Torus) => "Torus",
        Some(Subject::Obj(_)) => "OBJ file",
        None => "Custom",
    }
}
