//! The global models of the lecture (SPEC.md section 8), beside the local
//! ones: the fast f32 ray caster they share at the bottom, then one file
//! per method. Radiosity and Whitted ray tracing are here; path tracing
//! and photon mapping are next.

pub mod caster;
pub mod radiosity;
pub mod raytrace;
