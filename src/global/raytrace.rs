//! Whitted ray tracing (SPEC.md 8.3): one ray through each pixel center (or
//! a fixed number of jittered ones), and at the nearest hit section 3's
//! color with Phong shading's interpolated normal, each light's diffuse and
//! specular terms gated by a shadow ray, ambient and emissive kept, plus
//! `Km ⊙` the mirrored ray's color and `Kt ⊙` the refracted ray's (Snell's
//! law, total internal reflection reflects), to a depth limit. Area lights
//! (emitting triangles) light it too, as in distribution ray tracing (Cook
//! 1984): shadow rays to points sampled on them, with SPEC.md 8.1's BRDF,
//! so soft shadows but no interreflection.
//!
//! The rays are found by the f32 [`Caster`] and lit by the functions the
//! CPU reference lights its Phong mode with ([`crate::shading`]), on the
//! reference's own world-space triangles: with no occluder, mirror or glass
//! the image is the reference's Phong image.

use glam::{DVec3, Vec3A};

use super::brdf::Brdf;
use super::image::{Image, PixelSamples};
use super::lights::LightSample;
use super::rows::trace_rows;
use super::sampler::{Decision, Rng, Sampler, SamplerKind, Sequence};
use super::surface::{Side, ray_offset};
use super::world::World;
use crate::geometry::{BACKGROUND, InputError, PixelRays, WorldTriangle, check_inputs};
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::scene::Scene;
use crate::shading::{
    LightGeometry, ShadingLight, ShadingMaterial, Terms, ambient, light_direction, shade_light,
};

/// Bounces a ray may take by default (the panel's and the CLI's).
pub const DEFAULT_DEPTH: u32 = 5;
/// The deepest a ray may go: a material that both mirrors and transmits
/// doubles the rays at every hit, `2^depth` a pixel at worst.
pub const MAX_DEPTH: u32 = 12;
/// The most samples a pixel may take.
pub const MAX_SAMPLES: u32 = 4096;
/// Shadow rays to the area lights at each hit by default: on the Cornell
/// box sixteen leave the soft shadows' grain below a few percent.
pub const DEFAULT_LIGHT_SAMPLES: u32 = 16;
pub const MAX_LIGHT_SAMPLES: u32 = 4096;

/// How a ray-traced image is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Settings {
    /// Mirror and refraction bounces after the camera ray's hit (0: none;
    /// shadow rays are always cast).
    pub depth: u32,
    /// Samples per pixel: 1 is the pixel center exactly; more are jittered
    /// uniformly over the pixel and averaged.
    pub samples: u32,
    /// Shadow rays at each hit to points on the area lights, each emitting
    /// triangle picked by its power and the point uniform over it (0: the
    /// area lights light nothing, as in Whitted's own tracer).
    pub light_samples: u32,
    /// Where the jitter and the light samples come from: each pixel's
    /// follow from it and the pixel alone, whatever the thread count.
    pub seed: u64,
    /// Where the jitter over the pixel comes from (the area lights' samples
    /// are hashed numbers either way).
    pub sampler: SamplerKind,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            depth: DEFAULT_DEPTH,
            samples: 1,
            light_samples: DEFAULT_LIGHT_SAMPLES,
            seed: 0,
            sampler: SamplerKind::default(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RaytraceError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(
        "the depth limit must be 0 to {MAX_DEPTH} bounces, not {0} (a material that mirrors \
         and transmits doubles the rays at every bounce)"
    )]
    Depth(u32),
    #[error("the samples per pixel must be 1 to {MAX_SAMPLES}, not {0}")]
    Samples(u32),
    #[error("the light samples per hit must be 0 to {MAX_LIGHT_SAMPLES}, not {0}")]
    LightSamples(u32),
}

/// The object each pixel center's camera ray hits ([`BACKGROUND`] where it
/// hits nothing): the mask [`encoded`] needs for an image made by another
/// tracer (path tracing's samples spread over the pixel). One ray a pixel
/// and a shadow ray a delta light (none to the area lights): a small share
/// of one path-traced pass.
pub fn coverage(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    size: (u32, u32),
    progress: &Progress,
) -> Result<Option<Vec<u32>>, RaytraceError> {
    let settings = Settings {
        depth: 0,
        samples: 1,
        light_samples: 0,
        ..Settings::default()
    };
    let image = render(scene, meshes, time, settings, size, progress)?;
    Ok(image.and_then(|image| image.object_ids))
}

/// One row of pixels (radiance and object) and the rays it cast.
/// Ray traces `scene` at `time` seconds into a `width × height` image.
/// `progress` counts rows; `Ok(None)` once it is cancelled.
pub fn render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: Settings,
    (width, height): (u32, u32),
    progress: &Progress,
) -> Result<Option<Image>, RaytraceError> {
    check_inputs(scene, meshes, width, height)?;
    if settings.depth > MAX_DEPTH {
        return Err(RaytraceError::Depth(settings.depth));
    }
    if !(1..=MAX_SAMPLES).contains(&settings.samples) {
        return Err(RaytraceError::Samples(settings.samples));
    }
    if settings.light_samples > MAX_LIGHT_SAMPLES {
        return Err(RaytraceError::LightSamples(settings.light_samples));
    }
    let tracer = Whitted {
        world: World::new(scene, meshes, time, settings.light_samples > 0),
        light_samples: settings.light_samples,
    };
    let rays = PixelRays::new(&scene.camera, width, height);
    let eye = scene.camera.eye().as_dvec3();
    let traced = trace_rows((width, height), progress, |x, y, count| {
        let mut samples = PixelSamples::default();
        let sequence = Sequence::new(settings.sampler, [settings.seed, x.into(), y.into()]);
        let mut object = BACKGROUND;
        for k in 0..settings.samples {
            let sampler = sequence.sample(k);
            let (px, py) = sample_position(settings.samples, &sampler, x, y);
            let mut rng = sampler.stream(Decision::Light { vertex: 0, draw: 0 });
            let (origin, dir) = rays.ray_through(px, py);
            // From the near plane (t = 0) to the far plane (t = 1), as on the GPU.
            let camera = Ray {
                origin,
                dir,
                t_max: 1.0,
            };
            match tracer.trace(camera, eye, settings.depth, &mut rng, count) {
                Some((c, hit)) => {
                    samples.add(c);
                    if object == BACKGROUND {
                        object = hit;
                    }
                }
                None => samples.add(scene.background.as_dvec3()),
            }
        }
        (samples.mean_and_variance(settings.samples), object)
    });
    Ok(traced.map(|(pixels, rays)| image_of(pixels, (width, height), settings.samples, rays)))
}

/// The image of per-pixel `(mean, variance)` and object rows, as Whitted
/// ray tracing and photon mapping make them.
pub(crate) fn image_of(
    pixels: Vec<((DVec3, DVec3), u32)>,
    (width, height): (u32, u32),
    samples: u32,
    rays: u64,
) -> Image {
    let (moments, object_ids): (Vec<_>, _) = pixels.into_iter().unzip();
    let (pixels, variances) = moments.into_iter().unzip();
    Image {
        width,
        height,
        pixels,
        variances,
        object_ids: Some(object_ids),
        samples,
        rays,
    }
}

/// Where a sample of pixel `(x, y)` looks, in pixels from the image's top
/// left: the center for one sample, else over the pixel by `sampler`'s
/// pixel decision.
pub(crate) fn sample_position(samples: u32, sampler: &Sampler, x: u32, y: u32) -> (f64, f64) {
    let (x, y) = (f64::from(x), f64::from(y));
    if samples == 1 {
        return (x + 0.5, y + 0.5);
    }
    let [u, v, ..] = sampler.get(Decision::Pixel);
    (x + u, y + v)
}

/// `origin + t · dir` for `t` in `(0, t_max)`.
#[derive(Clone, Copy, Debug)]
struct Ray {
    origin: DVec3,
    dir: DVec3,
    t_max: f64,
}

/// A ray leaving its surface at a grazing angle moves along itself at most
/// this many offsets to get off it.
const MAX_LEAVE: f64 = 100.0;

/// Whitted's ray tracer over one scene's world.
struct Whitted<'a> {
    world: World<'a>,
    light_samples: u32,
}

impl Whitted<'_> {
    /// The radiance `ray` brings back towards `from` (the eye, or the point
    /// it left), and the object it hit; `None` when it hits nothing.
    fn trace(
        &self,
        ray: Ray,
        from: DVec3,
        depth: u32,
        rng: &mut Rng,
        count: &mut u64,
    ) -> Option<(DVec3, u32)> {
        *count += 1;
        let hit =
            self.world
                .caster
                .nearest(ray.origin.as_vec3(), ray.dir.as_vec3(), ray.t_max as f32)?;
        let triangle = &self.world.triangles[hit.triangle as usize];
        // The f32 caster names the triangle; where on it is recomputed in
        // f64, by the reference's arithmetic, so that the point, normal and
        // color lit are the reference's to its rounding (f32's would move
        // the point by about 1e-7 of the scene and the color by more than
        // the 1e-6 the images must agree to).
        let b = barycentric(&triangle.positions, ray.origin, ray.dir);
        let (p, n, vertex_color) = triangle.phong_inputs(b);
        let dir = ray.dir.normalize();
        // The side the ray meets is lit.
        let side = Side::of(triangle.face_normal, n, dir);
        let (front, face, n) = (side.front, side.face, side.interpolated);

        let material = &self.world.scene.objects[triangle.object].material;
        let shading = ShadingMaterial::at(material, vertex_color);
        let v = (from - p).normalize_or_zero();
        // Emission leaves the front side only (SPEC.md 8.1).
        let mut terms = Terms {
            emissive: if front { shading.ke } else { DVec3::ZERO },
            ..Terms::default()
        };
        let offset = ray_offset(triangle);
        let shadow_origin = self.shadow_origin(triangle, b, p, side.sign) + face * offset;
        for light in &self.world.lights {
            if n.is_some_and(|n| !self.sees(light, p, n, shadow_origin, count)) {
                terms.ambient += ambient(shading.ka, light.ambient);
            } else {
                shade_light(
                    &mut terms,
                    light,
                    p,
                    n,
                    v,
                    &shading,
                    self.world.scene.specular_model,
                );
            }
        }
        if !self.world.emitters.is_empty()
            && let Some(brdf) = Brdf::new(
                shading.kd.as_vec3a(),
                shading.ks.as_vec3a(),
                shading.s as f32,
                self.world.scene.specular_model,
                side.n.as_vec3a(),
                (-dir).as_vec3a(),
            )
        {
            // Monte Carlo, in f32 as the other tracers' light samples.
            let (p, origin) = (p.as_vec3a(), shadow_origin.as_vec3a());
            let (diffuse, glossy) = self.area_light(&brdf, p, origin, rng, count);
            terms.diffuse += diffuse;
            terms.specular += glossy;
        }
        let mut color = terms.view(self.world.scene.view);
        if depth == 0 {
            return Some((color, triangle.object as u32));
        }

        let (km, kt) = (material.mirror.as_dvec3(), material.transmission.as_dvec3());
        let mut mirrored = km;
        if kt != DVec3::ZERO {
            match side.refract(dir, material.ior.into()) {
                Some(t) => {
                    let through = Ray {
                        origin: leave(p, t, -face, offset),
                        dir: t,
                        t_max: f64::INFINITY,
                    };
                    color += kt * self.secondary(through, p, depth - 1, rng, count);
                }
                // Total internal reflection: the transmitted share is mirrored.
                None => mirrored += kt,
            }
        }
        if mirrored != DVec3::ZERO {
            let r = side.reflect(dir);
            let back = Ray {
                origin: leave(p, r, face, offset),
                dir: r,
                t_max: f64::INFINITY,
            };
            color += mirrored * self.secondary(back, p, depth - 1, rng, count);
        }
        Some((color, triangle.object as u32))
    }

    /// A reflected or refracted ray's radiance: none where it hits nothing
    /// (SPEC.md 8.1).
    fn secondary(
        &self,
        ray: Ray,
        from: DVec3,
        depth: u32,
        rng: &mut Rng,
        count: &mut u64,
    ) -> DVec3 {
        self.trace(ray, from, depth, rng, count)
            .map_or(DVec3::ZERO, |(c, _)| c)
    }

    /// `vis_i`: whether nothing blocks the segment from `origin` (the lit
    /// point `p`, moved off its surface) to the light, or the ray along `L`
    /// for a directional light. No ray is cast where the light adds no
    /// diffuse or specular term anyway.
    fn sees(
        &self,
        light: &ShadingLight,
        p: DVec3,
        n: DVec3,
        origin: DVec3,
        count: &mut u64,
    ) -> bool {
        let (l, d) = light_direction(light, p, n);
        if n.dot(l) <= 0.0 {
            return true;
        }
        let (dir, t_max) = match light.geometry {
            LightGeometry::Directional { .. } => (l, f32::INFINITY),
            // A light on the point: nothing lies between.
            _ if d == 0.0 => return true,
            LightGeometry::Point { position } | LightGeometry::Spot { position, .. } => {
                (position - origin, 1.0)
            }
        };
        *count += 1;
        !self
            .world
            .caster
            .occluded(origin.as_vec3(), dir.as_vec3(), t_max)
    }

    /// The area lights' direct light at `p` (whose shadow rays leave from
    /// `origin`), diffuse and glossy apart: the mean over the light
    /// samples of `f_r · Ke · cosθ_P · cosθ_Q / r² · vis` over the density
    /// per area with which [`Emitters::point`] picked the point.
    fn area_light(
        &self,
        brdf: &Brdf,
        p: Vec3A,
        origin: Vec3A,
        rng: &mut Rng,
        count: &mut u64,
    ) -> (DVec3, DVec3) {
        let (mut diffuse, mut glossy) = (Vec3A::ZERO, Vec3A::ZERO);
        for _ in 0..self.light_samples {
            let u = [rng.next(), rng.next()];
            let Some(LightSample {
                q,
                wi,
                d2,
                cos_light,
                ke,
                pick_per_area,
            }) = self.world.emitters.sample(p, u)
            else {
                continue;
            };
            let cos = brdf.n.dot(wi);
            if cos <= 0.0 {
                continue;
            }
            *count += 1;
            // Stop short of the emitter itself.
            if (self.world.caster).occluded(origin.into(), (q - origin).into(), 1.0 - 1e-4) {
                continue;
            }
            let carried = ke * (cos * cos_light / (d2 * pick_per_area));
            diffuse += brdf.diffuse() * carried;
            glossy += brdf.glossy(wi) * carried;
        }
        let n = (self.light_samples as f32).recip();
        ((diffuse * n).as_dvec3(), (glossy * n).as_dvec3())
    }

    /// Where shadow rays start: `p` lifted from its flat facet onto the
    /// curved surface the vertex normals describe (Hanika, "Hacking the
    /// shadow terminator", Ray Tracing Gems II, 2021). From the facet
    /// itself, a ray to a light that the interpolated normal faces but the
    /// facet does not would be blocked by the mesh, near every smooth
    /// object's terminator: a shadow the surface the mesh stands for does
    /// not cast, and a dark band the local model does not have. On a flat
    /// surface, where the vertex normals are the facet's, `p` stays.
    fn shadow_origin(&self, triangle: &WorldTriangle, b: DVec3, p: DVec3, side: f64) -> DVec3 {
        let mut lifted = p;
        for k in 0..3 {
            if let Some(n) = triangle.normals[k] {
                let n = n * side;
                let below = (p - triangle.positions[k]).dot(n).min(0.0);
                lifted -= b[k] * below * n;
            }
        }
        lifted
    }
}

/// Where a ray from `p` along the unit `dir` starts: moved along itself
/// until it is `offset` off the surface of unit normal `n` (the side it
/// leaves to), so that it stays on its line (a sideways step would move
/// what it sees).
fn leave(p: DVec3, dir: DVec3, n: DVec3, offset: f64) -> DVec3 {
    p + dir * (offset / dir.dot(n)).min(MAX_LEAVE * offset)
}

/// The barycentric weights of the point where the line `origin + t · dir`
/// meets the plane of `[a, b, c]`: Möller–Trumbore with the reference's
/// arithmetic (so that a pixel center's weights are the reference's), but
/// from either side and without the inside test, which the caster has made.
fn barycentric([a, b, c]: &[DVec3; 3], origin: DVec3, dir: DVec3) -> DVec3 {
    let e1 = *b - *a;
    let e2 = *c - *a;
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 {
        // Parallel in f64 though the caster hit it in f32: its first corner.
        return DVec3::X;
    }
    let s = origin - *a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    DVec3::new(1.0 - u - v, u, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jitter_stays_in_the_pixel_and_one_sample_is_the_center() {
        let at = |samples, seed, k| {
            let sampler = Sampler::new(SamplerKind::Sobol, [seed, 3, 4], k);
            sample_position(samples, &sampler, 3, 4)
        };
        assert_eq!(at(1, 0, 0), (3.5, 4.5));
        let positions: Vec<_> = (0..16).map(|k| at(16, 7, k)).collect();
        for &(x, y) in &positions {
            assert!(
                (3.0..4.0).contains(&x) && (4.0..5.0).contains(&y),
                "{x} {y}"
            );
        }
        assert_ne!(positions[0], positions[1]);
        assert_ne!(at(16, 8, 0), positions[0]);
    }

    #[test]
    fn barycentrics_agree_with_the_hit_point_from_both_sides() {
        let tri = [DVec3::ZERO, DVec3::X, DVec3::Y];
        for (origin, dir) in [
            (DVec3::new(0.25, 0.5, 1.0), -DVec3::Z),
            (DVec3::new(0.25, 0.5, -1.0), DVec3::Z),
        ] {
            let b = barycentric(&tri, origin, dir);
            assert!((b - DVec3::new(0.25, 0.25, 0.5)).length() < 1e-15, "{b}");
        }
    }
}
