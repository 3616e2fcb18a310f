//! shadelab: an editor for the Phong and Blinn-Phong local lighting models.
//!
//! A [`scene::Scene`] (plain data) is drawn by the GPU [`render::Renderer`] and
//! by the CPU [`reference`] renderer, both implementing `SPEC.md` through
//! [`shading`] (Rust) and `shaders/lighting.wgsl` (WGSL).

pub mod app;
pub mod bench;
pub mod cli;
pub mod files;
pub mod geometry;
pub mod global;
pub mod jobs;
pub mod mesh;
pub mod metrics;
pub mod reference;
pub mod render;
pub mod scene;
pub mod shading;
