//! Path tracing (SPEC.md 8.4): a Monte Carlo estimate of the radiance
//! through each pixel with the BRDF of SPEC.md 8.1 (`f_r = Kd/π + Ks ·
//! lobe`, the lobe normalized), ambient dropped; unbiased but for the depth
//! limit, which the default puts far past where Russian roulette ends paths.
//!
//! At each diffuse or glossy hit the path gathers light twice: next-event
//! estimation (a shadow ray to every delta light, and one to a point on an
//! emissive triangle picked by power), and the emission the next,
//! BRDF-sampled, bounce happens to hit; the two estimates of the area
//! lights are weighted by the power heuristic (multiple importance
//! sampling), so each is kept where it has the lower variance. Mirror `Km`
//! and glass `Kt` are delta lobes, chosen beside the BRDF by their weights.
//! Past [`ROULETTE_AFTER`] bounces Russian roulette ends paths whose
//! throughput has fallen below [`ROULETTE_WEIGHT`], in proportion to it.
//!
//! Every sample of every pixel draws its numbers from [`Sampler`], keyed
//! by the settings' seed, the pixel and the sample index alone: the image
//! is the same, bit for bit, on any thread count. Each bounce's light
//! sample and scatter are decisions of their own, stratified over the
//! pixel's samples by the Sobol sampler.
//!
//! Paths are traced and shaded in f32 (glam's SIMD `Vec3A`); each sample's
//! radiance is summed into the pixel in f64.

use glam::Vec3A;

use super::brdf::power_heuristic;
use super::image::{Image, PixelSamples};
use super::rows::trace_rows;
use super::sampler::{Decision, Sampler, SamplerKind, Sequence};
use super::world::World;
use crate::geometry::{InputError, PixelRays, check_inputs};
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::scene::Scene;

/// Bounces a path may take by default; Russian roulette ends nearly every
/// path well before.
pub const DEFAULT_DEPTH: u32 = 16;
/// The deepest a path may go.
pub const MAX_DEPTH: u32 = 256;
/// The most samples a pixel may take in one render.
pub const MAX_SAMPLES: u32 = 1 << 16;
/// Bounces a path takes before Russian roulette may end it.
pub const ROULETTE_AFTER: u32 = 3;
/// The throughput below which Russian roulette may end a path: one below
/// it survives with chance its throughput over this, and carries this on
/// (a weight window, Arvo and Kirk 1990). Ending paths in proportion to
/// their throughput alone, as before, made the survivors of a room's deep
/// bounces carry up to ten times their share. On the Cornell box at 256
/// samples a pixel this gives 1.43 times the efficiency of that (0.1: 1.27
/// times; 0.35 and 0.5 came out 18 and 5 % below 0.25; docs/benchmarks.md).
const ROULETTE_WEIGHT: f32 = 0.25;
/// The highest survival probability of Russian roulette: a path through
/// white surfaces still ends.
const MAX_SURVIVAL: f32 = 0.95;

/// How a path-traced image is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Settings {
    /// Paths per pixel, each through a point uniform over the pixel.
    pub samples: u32,
    /// The most bounces after the camera ray's hit (0: emission and direct
    /// light only).
    pub depth: u32,
    /// Where the random numbers come from (see the module's note).
    pub seed: u64,
    /// The index of the first sample: a progressive render's pass `k` of
    /// one sample a pixel takes sample `k`, and [`Image::merge`] of the
    /// passes is the image of all their samples at once.
    pub first_sample: u32,
    /// Next-event estimation: shadow rays to the delta lights and to a
    /// point on an emitter at every diffuse or glossy hit. Off, light is
    /// only found by BRDF-sampled bounces that happen to hit an emitter:
    /// still unbiased for area lights (only noisier), but delta lights,
    /// which no bounce can hit, then contribute nothing.
    pub nee: bool,
    /// Multiple importance sampling of the area lights (with `nee`): the
    /// light sample and the BRDF sample weighted by the power heuristic.
    /// Off, the area lights are counted by next-event estimation alone and
    /// emission a BRDF-sampled bounce hits is ignored: unbiased too, each
    /// light path counted once. Without `nee` it changes nothing.
    pub mis: bool,
    /// Where the numbers come from.
    pub sampler: SamplerKind,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            samples: 16,
            depth: DEFAULT_DEPTH,
            seed: 0,
            first_sample: 0,
            nee: true,
            mis: true,
            sampler: SamplerKind::default(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum PathtraceError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("the depth limit must be 0 to {MAX_DEPTH} bounces, not {0}")]
    Depth(u32),
    #[error("the samples per pixel must be 1 to {MAX_SAMPLES}, not {0}")]
    Samples(u32),
}

/// Path traces `scene` at `time` seconds into a `width × height` image.
/// `progress` counts rows; `Ok(None)` once it is cancelled.
pub fn render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: Settings,
    (width, height): (u32, u32),
    progress: &Progress,
) -> Result<Option<Image>, PathtraceError> {
    check_inputs(scene, meshes, width, height)?;
    if settings.depth > MAX_DEPTH {
        return Err(PathtraceError::Depth(settings.depth));
    }
    if !(1..=MAX_SAMPLES).contains(&settings.samples) {
        return Err(PathtraceError::Samples(settings.samples));
    }
    let tracer = PathTracer {
        world: World::new(scene, meshes, time, true),
        nee: settings.nee,
        mis: settings.mis,
    };
    let rays = PixelRays::new(&scene.camera, width, height);
    let traced = trace_rows((width, height), progress, |x, y, count| {
        let mut samples = PixelSamples::default();
        let sequence = Sequence::new(settings.sampler, [settings.seed, x.into(), y.into()]);
        let first = settings.first_sample;
        for k in first..first.saturating_add(settings.samples) {
            let sampler = sequence.sample(k);
            let [u, v, light_u, light_v] = sampler.get(Decision::Pixel);
            let (origin, dir) = rays.ray_through(f64::from(x) + u, f64::from(y) + v);
            let (origin, dir) = (origin.as_vec3a(), dir.as_vec3a());
            let light = [light_u, light_v];
            let radiance = tracer.radiance(origin, dir, settings.depth, (&sampler, light), count);
            samples.add(radiance.as_dvec3());
        }
        samples.mean_and_variance(settings.samples)
    });
    let Some((pixels, rays)) = traced else {
        return Ok(None);
    };
    let (pixels, variances) = pixels.into_iter().unzip();
    Ok(Some(Image {
        width,
        height,
        pixels,
        variances,
        object_ids: None,
        samples: settings.samples,
        rays,
    }))
}

/// A path tracer over one scene's world.
struct PathTracer<'a> {
    world: World<'a>,
    /// [`Settings::nee`] and [`Settings::mis`].
    nee: bool,
    mis: bool,
}

/// Where a path is, past its last bounce.
struct Bounce {
    /// The density per solid angle with which the bounce chose its
    /// direction; `None` for a delta lobe or the camera (emission seen
    /// that way is not also estimated by light sampling).
    pdf: Option<f32>,
    from: Vec3A,
}

impl PathTracer<'_> {
    /// One path's estimate of the radiance along the camera ray
    /// `origin + t · dir`, `t` in `(0, 1)` (near to far plane), drawing
    /// from `sampler`; `light` picks the point on the lights seen from the
    /// first hit (the pixel decision's last two numbers).
    fn radiance(
        &self,
        origin: Vec3A,
        dir: Vec3A,
        depth: u32,
        (sampler, mut light): (&Sampler, [f64; 2]),
        count: &mut u64,
    ) -> Vec3A {
        let (mut origin, mut dir, mut t_max) = (origin, dir, 1.0f32);
        let mut throughput = Vec3A::ONE;
        let mut total = Vec3A::ZERO;
        let mut last = Bounce {
            pdf: None,
            from: origin,
        };
        // Past the last bounce the path's last ray still goes out, for the
        // emission it finds (the other half of that vertex's MIS).
        for bounce in 0..=depth + 1 {
            *count += 1;
            let Some(hit) = self.world.caster.nearest(origin.into(), dir.into(), t_max) else {
                if bounce == 0 {
                    total += Vec3A::from(self.world.scene.background);
                }
                break;
            };
            // Only the camera ray's direction is not unit (it spans the
            // near to the far plane); every bounce's is.
            let unit = if bounce == 0 { dir.normalize() } else { dir };
            let s = self.world.surface(&hit, unit);

            if s.emits() {
                // What next-event estimation did not already count.
                let weight = match last.pdf {
                    None => 1.0,
                    Some(_) if !self.nee => 1.0,
                    Some(_) if !self.mis => 0.0,
                    Some(pdf) => power_heuristic(
                        pdf,
                        (self.world.emitters).pdf(hit.triangle as usize, last.from, s.p),
                    ),
                };
                total += throughput * s.material.ke * weight;
            }
            if bounce > depth {
                break;
            }

            // Lobes: the BRDF's (diffuse and glossy together), mirror, glass.
            let (km, kt, delta) = s.delta_weights();
            let weights = [s.brdf_weight(), km.element_sum(), kt.element_sum()];
            let sum = weights[0] + delta;
            if sum <= 0.0 {
                break;
            }
            let brdf_share = if delta > 0.0 { weights[0] / sum } else { 1.0 };
            if let (Some(brdf), true) = (&s.brdf, self.nee) {
                let share = self.mis.then_some(brdf_share);
                total += throughput * self.world.direct(brdf, s.p, s.above(), share, light, count);
            }
            // Drawn only where there is something to choose: a surface of
            // one lobe, before roulette starts, takes none.
            let lobes = usize::from(s.brdf.is_some()) + s.material.delta_lobes;
            let two_brdf_lobes = s.brdf.is_some_and(|b| b.has_two_lobes());
            let [pick, lobe, roulette, _] =
                match lobes > 1 || two_brdf_lobes || bounce >= ROULETTE_AFTER {
                    true => sampler.get(Decision::Choices { vertex: bounce }),
                    false => [0.0; 4],
                };
            // This vertex's direction and the next one's point on the
            // lights: one set, so that the two are stratified together.
            let [dir_u, dir_v, next_u, next_v] = sampler.get(Decision::Bounce { vertex: bounce });
            light = [next_u, next_v];
            let (pick, u) = (pick as f32 * sum, [dir_u, dir_v, lobe].map(|u| u as f32));
            if pick < weights[0] {
                let Some(brdf) = &s.brdf else { break };
                let Some((wi, pdf, weight)) = brdf.sample(u) else {
                    break;
                };
                if wi.dot(s.side.face) <= 0.0 {
                    break;
                }
                if delta > 0.0 {
                    throughput *= weight / brdf_share;
                } else {
                    throughput *= weight;
                }
                (origin, dir) = (s.above(), wi);
                last = Bounce {
                    pdf: Some(pdf * brdf_share),
                    from: s.p,
                };
            } else {
                let glass = pick >= weights[0] + weights[1];
                let (k, weight) = if glass {
                    (kt, weights[2])
                } else {
                    (km, weights[1])
                };
                throughput *= k * (sum / weight);
                (origin, dir) = s.delta(glass);
                last = Bounce {
                    pdf: None,
                    from: s.p,
                };
            }
            t_max = f32::INFINITY;
            if bounce >= ROULETTE_AFTER {
                let survival = (throughput.max_element() / ROULETTE_WEIGHT).min(MAX_SURVIVAL);
                if roulette as f32 >= survival {
                    break;
                }
                throughput *= survival.recip();
            }
        }
        total
    }
}
