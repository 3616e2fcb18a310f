//! The global models of the lecture (SPEC.md section 8), beside the local
//! ones: the fast f32 ray caster they share at the bottom, then one file
//! per method. Radiosity, Whitted ray tracing and path tracing are here;
//! photon mapping is next.

pub mod caster;
pub mod pathtrace;
pub mod radiosity;
pub mod raytrace;
