//! The global models of the lecture (SPEC.md section 8), beside the local
//! ones: the fast f32 ray caster they share at the bottom, then one file
//! per method. Radiosity, Whitted ray tracing and path tracing are here;
//! photon mapping is next.

pub mod caster;

/// How far a secondary ray of the ray and path tracers starts off its
/// surface, as a share of the largest coordinate of the triangle it leaves:
/// some hundred f32 roundings, so that the f32 caster does not find that
/// surface again.
const RAY_OFFSET: f64 = 1e-5;

pub mod pathtrace;
pub mod radiosity;
pub mod raytrace;
