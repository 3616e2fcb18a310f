//! The global models of the lecture (SPEC.md section 8), beside the local
//! ones, in layers, each file importing only those below it:
//!
//! 1. `caster` (the f32 BVH), `sampler` (the random numbers), `kdtree`;
//! 2. `brdf` (SPEC.md 8.1, its sampling, reflection and refraction, the MIS
//!    heuristic), `lights` (emitter tables, light sampling, pdfs), `image`
//!    (the one linear image), `rows` (pixels in parallel);
//! 3. `surface` (the tracers' view of a hit) and `world` (a lit scene's
//!    triangles, caster and lights, and next-event estimation);
//! 4. one thin file per method: `radiosity`, `raytrace` (Whitted),
//!    `pathtrace`, `photon`;
//! 5. `method`: the one way in, [`render`] with [`MethodSettings`], that the
//!    command line, the benchmark and the editor share.

pub mod brdf;
pub mod caster;
pub mod image;
pub mod kdtree;
pub mod lights;
mod method;
mod rows;
pub mod sampler;

pub mod pathtrace;
pub mod photon;
pub mod radiosity;
pub mod raytrace;
mod surface;
pub(crate) mod world;

pub use method::{MethodError, MethodSettings, Rendered, render};
