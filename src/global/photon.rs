//! Photon mapping (SPEC.md 8.5), Jensen's two passes.
//!
//! **Photons.** [`Settings::photons`] photons leave the lights, each light
//! chosen in proportion to its power: a point light sends them uniformly
//! over the sphere, a spot light over its outer cone, a directional light
//! from a disc that covers the scene's bounding sphere, an emissive
//! triangle (picked by power, as the path tracer picks it) from a uniform
//! point, cosine-distributed about its front normal. A photon's power is its
//! light's over the photons it is expected to send; at a delta light's
//! first hit it is scaled by `att · spot · d²`, so that the photons'
//! irradiance is SPEC.md 8.1's `π · C · att · spot · N·L` whatever the
//! attenuation. At every hit with a BRDF (`Kd` or `Ks`) a photon is stored,
//! with the direction it came from; it then goes on by one lobe (the BRDF's
//! sample, mirror `Km` or glass `Kt`) chosen with chance its mean albedo,
//! or is absorbed (Russian roulette), its power divided by that chance.
//!
//! **Maps.** The caustic map holds the photons that came light → mirror or
//! glass (one or more) → here; they are a share of the one emission, not
//! extra photons aimed at the specular objects as Jensen aims them. The
//! global map holds every other stored photon, each marked direct (no
//! bounce yet) or indirect.
//!
//! **Camera rays** follow mirror and glass (one lobe by weight) to every
//! hit with a BRDF, where the radiance is the emission, direct light by the
//! path tracer's light sampling (next-event estimation to delta lights and
//! a point on an emitter), the caustic map's estimate, and the indirect
//! light: the global map's indirect photons read there, or, with
//! [`Settings::final_gather`] rays, the mean over cosine- (BRDF-) sampled
//! rays of what both maps estimate where each lands. Each light path is
//! counted once: light → diffuse by light sampling, light → specular+ →
//! diffuse by the caustic map, the rest by the global map or the gather.
//!
//! **The estimate** at a point takes the `k` nearest photons within the
//! maximum radius that arrived from its side, and divides the BRDF-weighted
//! power of all but the farthest by the disc through the farthest (`π r²`):
//! the farthest lies on the disc's edge by construction, and counting it
//! would overestimate a uniform density by `k / (k − 1)`. Fewer than `k`
//! photons in the radius are all counted over the disc of the radius.
//!
//! Every photon and every pixel sample draws its random numbers from a
//! generator seeded by the seed and its own index alone, and the kd-trees'
//! build is deterministic: the same seed gives the same image, bit for bit,
//! on any thread count.

use std::cell::RefCell;
use std::f32::consts::TAU;
use std::f64::consts::PI;
use std::sync::Arc;

use glam::{DVec3, Vec3, Vec3A};
use rayon::prelude::*;

use super::brdf::{Brdf, around, cosine_around, power_heuristic};
use super::caster::Caster;
use super::image::{Image, PixelSamples};
use super::kdtree::{KdTree, Nearest};
use super::lights::{Picker, triangle_area};
use super::raytrace::{image_of, sample_position};
use super::rows::trace_rows;
use super::sampler::{Decision, Sampler, SamplerKind, Sequence};
use super::surface::{RAY_OFFSET, Surface};
use super::world::World;
use crate::geometry::{BACKGROUND, InputError, PixelRays, check_inputs};
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::scene::Scene;
use crate::shading::{LightGeometry, ShadingLight, light_falloff};

/// Photons emitted by default.
pub const DEFAULT_PHOTONS: u32 = 200_000;
/// The most photons one build may emit.
pub const MAX_PHOTONS: u32 = 20_000_000;
/// Nearest photons an estimate takes by default.
pub const DEFAULT_K: u32 = 50;
/// The most photons an estimate may take.
pub const MAX_K: u32 = super::kdtree::MAX_K as u32;
/// Bounces of photons, and of camera and gather rays through mirrors and
/// glass, by default: Russian roulette ends nearly every photon before.
pub const DEFAULT_DEPTH: u32 = 16;
pub const MAX_DEPTH: u32 = 256;
/// The most camera samples per pixel and gather rays per camera hit.
pub const MAX_SAMPLES: u32 = 4096;
pub const MAX_FINAL_GATHER: u32 = 4096;
/// Gather rays per camera hit by default: reading the global map at the
/// camera's hits leaves its disc's blur in the image (on the Cornell box
/// at 200,000 photons the short block's front 10 % dark, its side 6 %
/// bright), which reading it one bounce later averages away: 8 rays take
/// every face within 2 % of path tracing, in less time than path tracing's
/// default 64 samples, grainier than either.
pub const DEFAULT_FINAL_GATHER: u32 = 8;
/// Light samples per camera hit by default: on the Cornell box eight take
/// the direct light's noise below the maps' at the default photon count.
pub const DEFAULT_LIGHT_SAMPLES: u32 = 8;
pub const MAX_LIGHT_SAMPLES: u32 = 4096;
/// The automatic maximum radius, as a share of the diagonal of the scene's
/// bounding box.
pub const AUTO_RADIUS_SHARE: f64 = 0.05;
/// The caustic map's own, as Jensen gives it: a caustic is focused light,
/// dense where it is and absent beside it, so its estimate takes fewer
/// photons from a smaller disc than the global map's smooth light, or the
/// disc spreads the focus onto the darker surface around it.
pub const DEFAULT_CAUSTIC_K: u32 = 40;
pub const AUTO_CAUSTIC_RADIUS_SHARE: f64 = 0.0025;
/// How far off the tangent plane a photon an estimate counts may lie, as a
/// share of the maximum radius.
const DISC_THICKNESS: f32 = 0.1;
/// Photons traced between two checks of cancel (and one progress step).
const CHUNK: u32 = 4096;
/// The scatter draws of a camera hit beside the walk's lobe (draw 0): the
/// BRDF samples of the light samples, and the gather rays (each in the
/// light sample's or gather ray's own nested sample).
const LIGHT_SAMPLES_BRDF: u32 = 1;
const GATHER: u32 = 2;
/// Keeps the photons' random numbers apart from the pixels'.
const PHOTON_STREAM: u64 = 0x5048_4f54_4f4e;

/// How a photon-mapped image is made.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Photons emitted; the caustic map's are a share of them (see the
    /// module's note).
    pub photons: u32,
    /// Nearest photons an estimate takes, 2 to [`MAX_K`].
    pub k: u32,
    /// The largest radius an estimate searches, in metres; 0 is
    /// [`AUTO_RADIUS_SHARE`] of the scene's bounding-box diagonal.
    pub max_radius: f32,
    /// The caustic map's `k` and largest radius (0:
    /// [`AUTO_CAUSTIC_RADIUS_SHARE`] of the diagonal).
    pub caustic_k: u32,
    pub caustic_radius: f32,
    /// Gather rays per camera hit; 0 reads the global map at the hit.
    pub final_gather: u32,
    /// The most bounces of a photon, and of a camera or gather ray through
    /// mirrors and glass.
    pub depth: u32,
    pub seed: u64,
    /// Where the numbers come from (photons, camera samples, light samples
    /// and gather rays).
    pub sampler: SamplerKind,
    /// Camera samples per pixel: 1 is the pixel center; more are uniform
    /// over the pixel and averaged.
    pub samples: u32,
    /// Light samples (each one to a light and one by the BRDF, weighed by
    /// MIS) averaged for the direct light at each camera hit: the direct
    /// light's noise is what remains once the maps are fine, and a shadow
    /// ray costs far less than another camera sample with its estimates.
    pub light_samples: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            photons: DEFAULT_PHOTONS,
            k: DEFAULT_K,
            max_radius: 0.0,
            caustic_k: DEFAULT_CAUSTIC_K,
            caustic_radius: 0.0,
            final_gather: DEFAULT_FINAL_GATHER,
            depth: DEFAULT_DEPTH,
            seed: 0,
            sampler: SamplerKind::default(),
            samples: 1,
            light_samples: DEFAULT_LIGHT_SAMPLES,
        }
    }
}

impl Settings {
    /// What [`PhotonMaps::build`] reads (photons, depth, seed, sampler):
    /// maps built with equal keys for the same scene and time are the same,
    /// whatever the other fields.
    pub fn maps_key(&self) -> (u32, u32, u64, SamplerKind) {
        (self.photons, self.depth, self.seed, self.sampler)
    }

    /// Every field: what the maps read, and how the image reads them.
    fn key(&self) -> ((u32, u32, u64, SamplerKind), [u32; 7]) {
        (
            self.maps_key(),
            [
                self.k,
                self.max_radius.to_bits(),
                self.caustic_k,
                self.caustic_radius.to_bits(),
                self.final_gather,
                self.samples,
                self.light_samples,
            ],
        )
    }

    fn check(&self) -> Result<(), PhotonError> {
        if !(1..=MAX_PHOTONS).contains(&self.photons) {
            return Err(PhotonError::Photons(self.photons));
        }
        for (map, name, k) in [
            ("a global-map", "k", self.k),
            ("a caustic-map", "caustic k", self.caustic_k),
        ] {
            if !(2..=MAX_K).contains(&k) {
                return Err(PhotonError::K(map, name, k));
            }
        }
        for (map, radius) in [
            ("the global map's", self.max_radius),
            ("the caustic map's", self.caustic_radius),
        ] {
            if !(radius.is_finite() && radius >= 0.0) {
                return Err(PhotonError::Radius(map, radius));
            }
        }
        if self.final_gather > MAX_FINAL_GATHER {
            return Err(PhotonError::FinalGather(self.final_gather));
        }
        if self.depth > MAX_DEPTH {
            return Err(PhotonError::Depth(self.depth));
        }
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(PhotonError::Samples(self.samples));
        }
        if !(1..=MAX_LIGHT_SAMPLES).contains(&self.light_samples) {
            return Err(PhotonError::LightSamples(self.light_samples));
        }
        Ok(())
    }
}

/// Equal when every field is, `max_radius` by its bits: the editor keys
/// its jobs by settings.
impl PartialEq for Settings {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}

impl Eq for Settings {}

impl std::hash::Hash for Settings {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

#[derive(Debug, thiserror::Error)]
pub enum PhotonError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("the photon count must be 1 to {MAX_PHOTONS}, not {0}")]
    Photons(u32),
    #[error(
        "the nearest photons {0} estimate takes ({1}) must be 2 to {MAX_K}, not {2} (the \
         estimate counts the k − 1 nearest over the disc through the k-th)"
    )]
    K(&'static str, &'static str, u32),
    #[error("{0} maximum radius must be a finite number of metres >= 0 (0: automatic), not {1}")]
    Radius(&'static str, f32),
    #[error("the final gather rays per hit must be 0 to {MAX_FINAL_GATHER}, not {0}")]
    FinalGather(u32),
    #[error("the depth limit must be 0 to {MAX_DEPTH} bounces, not {0}")]
    Depth(u32),
    #[error("the samples per pixel must be 1 to {MAX_SAMPLES}, not {0}")]
    Samples(u32),
    #[error("the light samples per hit must be 1 to {MAX_LIGHT_SAMPLES}, not {0}")]
    LightSamples(u32),
}

/// A stored photon: its power (RGB), the unit direction it came from, and
/// whether it had bounced before (the global map's indirect photons).
#[derive(Clone, Copy, Debug)]
struct Photon {
    power: Vec3,
    from: Vec3,
    indirect: bool,
}

/// The two photon maps of a scene at one time; they do not depend on the
/// camera. [`render_with`] must be given the scene they were built for.
pub struct PhotonMaps {
    global: KdTree<Photon>,
    caustic: KdTree<Photon>,
    emitted: u32,
    /// The caster the photons were traced with, kept to say which a camera
    /// sees ([`PhotonMaps::visible_from`]).
    caster: Arc<Caster>,
}

impl PhotonMaps {
    /// Traces `settings.photons` photons (with `seed` and `depth`) through
    /// `scene` at `time` seconds. `progress` counts chunks of photons;
    /// `Ok(None)` once it is cancelled.
    pub fn build(
        scene: &Scene,
        meshes: &SceneMeshes,
        time: f32,
        settings: &Settings,
        progress: &Progress,
    ) -> Result<Option<PhotonMaps>, PhotonError> {
        check_inputs(scene, meshes, 1, 1)?;
        settings.check()?;
        let shooter = Shooter::new(Scenery::new(scene, meshes, time), settings);
        let chunks = settings.photons.div_ceil(CHUNK);
        progress.set_total(u64::from(chunks));
        let traced: Option<Vec<Stores>> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                if progress.is_cancelled() {
                    return None;
                }
                let mut stores = Stores::default();
                let end = ((c + 1) * CHUNK).min(settings.photons);
                for i in c * CHUNK..end {
                    shooter.trace(i, &mut stores);
                }
                progress.advance(1);
                Some(stores)
            })
            .collect();
        let Some(traced) = traced else {
            return Ok(None);
        };
        let (mut global, mut caustic) = (Vec::new(), Vec::new());
        for stores in traced {
            global.extend(stores.global);
            caustic.extend(stores.caustic);
        }
        Ok(Some(PhotonMaps {
            global: KdTree::build(global),
            caustic: KdTree::build(caustic),
            emitted: settings.photons,
            caster: shooter.scenery.world.caster,
        }))
    }

    /// Each photon of the global map: its position and power (RGB), as
    /// drawn over the viewport.
    pub fn global_positions(&self) -> impl Iterator<Item = (Vec3, Vec3)> + '_ {
        self.global.iter().map(|(p, photon)| (p, photon.power))
    }

    pub fn caustic_positions(&self) -> impl Iterator<Item = (Vec3, Vec3)> + '_ {
        self.caustic.iter().map(|(p, photon)| (p, photon.power))
    }

    pub fn len_global(&self) -> usize {
        self.global.len()
    }

    pub fn len_caustic(&self) -> usize {
        self.caustic.len()
    }

    /// The photons the build emitted.
    pub fn emitted(&self) -> u32 {
        self.emitted
    }

    /// Whether nothing lies between `eye` and a stored photon at
    /// `position`: one any-hit ray, stopped short of the photon by the
    /// tracers' offset so that it does not find the surface the photon
    /// lies on.
    pub fn visible_from(&self, eye: Vec3, position: Vec3) -> bool {
        let to = position - eye;
        let offset = RAY_OFFSET as f32 * position.abs().max_element().max(f32::MIN_POSITIVE);
        let distance = to.length();
        distance <= offset || !self.caster.occluded(eye, to / distance, distance - offset)
    }
}

/// Builds the photon maps of `scene` and renders it with them. `progress`
/// counts the chunks of photons, then the rows; `Ok(None)` once it is
/// cancelled.
pub fn render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: &Settings,
    size: (u32, u32),
    progress: &Progress,
) -> Result<Option<Image>, PhotonError> {
    check_inputs(scene, meshes, size.0, size.1)?;
    let Some(maps) = PhotonMaps::build(scene, meshes, time, settings, progress)? else {
        return Ok(None);
    };
    render_with(&maps, scene, meshes, time, settings, size, progress)
}

/// Renders `scene` at `time` seconds into a `width × height` image with
/// `maps`, built for that scene and time (`settings.photons` is not read).
/// `progress` counts rows; `Ok(None)` once it is cancelled.
pub fn render_with(
    maps: &PhotonMaps,
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: &Settings,
    (width, height): (u32, u32),
    progress: &Progress,
) -> Result<Option<Image>, PhotonError> {
    check_inputs(scene, meshes, width, height)?;
    settings.check()?;
    let scenery = Scenery::new(scene, meshes, time);
    let disc = |k: u32, radius: f32, auto_share: f64| Disc {
        k: k as usize,
        r2_max: (if radius > 0.0 {
            f64::from(radius)
        } else {
            auto_share * scenery.diagonal()
        })
        .powi(2) as f32,
    };
    let camera = CameraPass {
        global: disc(settings.k, settings.max_radius, AUTO_RADIUS_SHARE),
        caustic: disc(
            settings.caustic_k,
            settings.caustic_radius,
            AUTO_CAUSTIC_RADIUS_SHARE,
        ),
        scenery,
        maps,
        settings,
    };
    let rays = PixelRays::new(&scene.camera, width, height);
    let traced = trace_rows((width, height), progress, |x, y, count| {
        let mut samples = PixelSamples::default();
        let sequence = Sequence::new(settings.sampler, [settings.seed, x.into(), y.into()]);
        let mut object = BACKGROUND;
        for k in 0..settings.samples {
            let sampler = sequence.sample(k);
            let (px, py) = sample_position(settings.samples, &sampler, x, y);
            let (origin, dir) = rays.ray_through(px, py);
            let (origin, dir) = (origin.as_vec3a(), dir.as_vec3a());
            let (c, hit) = camera.radiance(origin, dir, &sampler, count);
            samples.add(c.as_dvec3());
            if object == BACKGROUND {
                object = hit;
            }
        }
        (samples.mean_and_variance(settings.samples), object)
    });
    Ok(traced.map(|(pixels, rays)| image_of(pixels, (width, height), settings.samples, rays)))
}

/// The scene as both passes see it: the world (triangles, caster,
/// lights and emitters) and its bounds.
struct Scenery<'a> {
    world: World<'a>,
    min: DVec3,
    max: DVec3,
}

/// What a ray hit, and how far along it.
struct Hit {
    object: u32,
    triangle: usize,
    t: f32,
}

impl<'a> Scenery<'a> {
    fn new(scene: &'a Scene, meshes: &SceneMeshes, time: f32) -> Self {
        let world = World::new(scene, meshes, time, true);
        let (mut min, mut max) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for p in world.triangles.iter().flat_map(|t| t.positions) {
            (min, max) = (min.min(p), max.max(p));
        }
        if world.triangles.is_empty() {
            (min, max) = (DVec3::ZERO, DVec3::ZERO);
        }
        Self { world, min, max }
    }

    fn diagonal(&self) -> f64 {
        (self.max - self.min).length()
    }

    /// The nearest surface along `origin + t · dir` (`dir` unit), `t` in
    /// `(0, t_max)`, and its distance.
    fn hit(&self, origin: Vec3A, dir: Vec3A, t_max: f32) -> Option<(Surface<'_>, Hit)> {
        let hit = (self.world.caster).nearest(origin.into(), dir.into(), t_max)?;
        let surface = self.world.surface(&hit, dir);
        let hit = Hit {
            object: self.world.traced[hit.triangle as usize].object as u32,
            triangle: hit.triangle as usize,
            t: hit.t,
        };
        Some((surface, hit))
    }
}

/// Where a photon starts.
#[derive(Clone, Copy, Debug)]
enum Source {
    /// A delta light, by its index among the enabled ones.
    Delta(usize),
    /// The emissive triangles, by power.
    Area,
}

/// Photons from one chunk, in the order they were traced.
#[derive(Default)]
struct Stores {
    global: Vec<(Vec3, Photon)>,
    caustic: Vec<(Vec3, Photon)>,
}

/// The photon pass: the lights as sources with their share of the photons.
struct Shooter<'a> {
    scenery: Scenery<'a>,
    settings: &'a Settings,
    sources: Vec<(Source, DVec3)>,
    /// Picks a source by its power (channels summed).
    picker: Picker,
    /// The bounding sphere.
    center: DVec3,
    radius: f64,
}

impl<'a> Shooter<'a> {
    fn new(scenery: Scenery<'a>, settings: &'a Settings) -> Self {
        let center = (scenery.min + scenery.max) / 2.0;
        let radius = scenery.diagonal() / 2.0;
        // A delta light's power reaching the scene: at distance d a surface
        // receives π · C · att(d) · spot per unit area facing it; the share
        // is judged at the bounding sphere's radius (the build's photon
        // powers are exact whatever it is).
        let mut sources: Vec<(Source, DVec3)> = (scenery.world.lights.iter().enumerate())
            .map(|(i, light)| {
                // The solid angle photons leave over (for a directional
                // light, the disc's area), and `att · d²` at the radius.
                let (spread, reach) = match light.geometry {
                    LightGeometry::Directional { .. } => (PI * radius * radius, 1.0),
                    LightGeometry::Point { .. } => (4.0 * PI, falloff_reach(light, radius)),
                    LightGeometry::Spot { cos_outer, .. } => {
                        (2.0 * PI * (1.0 - cos_outer), falloff_reach(light, radius))
                    }
                };
                (
                    Source::Delta(i),
                    PI * light.color.max(DVec3::ZERO) * spread * reach,
                )
            })
            .collect();
        let area: DVec3 = (scenery.world.emitters.indices.iter())
            .map(|&i| {
                let t = &scenery.world.triangles[i];
                let ke = scenery.world.scene.objects[t.object]
                    .material
                    .emissive
                    .as_dvec3();
                PI * ke.max(DVec3::ZERO) * triangle_area(&t.positions)
            })
            .sum();
        sources.push((Source::Area, area));
        let picker = Picker::new(sources.iter().map(|(_, power)| power.element_sum()));
        Self {
            scenery,
            settings,
            sources,
            picker,
            center,
            radius,
        }
    }

    /// Traces photon `index`, storing it where it lands on surfaces.
    fn trace(&self, index: u32, stores: &mut Stores) {
        // The photon index is the sample index: the photons are one
        // sequence, each decision stratified over them.
        let sampler = Sampler::new(
            self.settings.sampler,
            [self.settings.seed, PHOTON_STREAM, 0],
            index,
        );
        let [su, sv, source_pick, _] = sampler.get(Decision::Emission { draw: 0 });
        let total = self.picker.total();
        let Some((k, _)) = self.picker.pick(source_pick) else {
            return;
        };
        if total <= 0.0 {
            return;
        }
        let (source, power) = self.sources[k];
        let chance = power.element_sum() / total;
        let direction = sampler.get(Decision::Emission { draw: 1 });
        let (point, direction) = ([su, sv], [direction[0], direction[1]]);
        let Some((mut origin, mut dir, mut power, light)) =
            self.emit(source, power, point, direction)
        else {
            return;
        };
        power /= (chance * f64::from(self.settings.photons)) as f32;
        let mut specular_only = true;
        for bounce in 0..=self.settings.depth {
            let Some((s, hit)) = self.scenery.hit(origin, dir, f32::INFINITY) else {
                return;
            };
            if let (0, Some(light)) = (bounce, light) {
                let t = f64::from(hit.t);
                power *= (light_falloff(light, (-dir).as_dvec3(), t) * t * t) as f32;
            }
            if s.brdf.is_some() {
                let photon = Photon {
                    power: power.into(),
                    from: (-s.dir).into(),
                    indirect: bounce > 0,
                };
                let at = (s.p.into(), photon);
                if bounce > 0 && specular_only {
                    stores.caustic.push(at);
                } else {
                    stores.global.push(at);
                }
            }
            if bounce == self.settings.depth {
                return;
            }
            // Russian roulette: a lobe with chance its mean albedo, scaled
            // so that the chances sum to at most 1.
            let (km, kt, _) = s.delta_weights();
            let albedo = [s.brdf_weight(), km.element_sum(), kt.element_sum()].map(|a| a / 3.0);
            let scale = albedo.iter().sum::<f32>().max(1.0);
            let [brdf_u @ .., u] = sampler.get(Decision::Scatter {
                vertex: bounce,
                draw: 0,
            });
            let (brdf_u, u) = (brdf_u.map(|u| u as f32), u as f32 * scale);
            if u < albedo[0] {
                let Some(brdf) = &s.brdf else { return };
                let Some((wi, _, weight)) = brdf.sample(brdf_u) else {
                    return;
                };
                if wi.dot(s.side.face) <= 0.0 {
                    return;
                }
                power *= weight * scale / albedo[0];
                specular_only = false;
                (origin, dir) = (s.above(), wi);
            } else if u < albedo[0] + albedo[1] + albedo[2] {
                let glass = u >= albedo[0] + albedo[1];
                let (k, a) = if glass {
                    (kt, albedo[2])
                } else {
                    (km, albedo[1])
                };
                power *= k * scale / a;
                (origin, dir) = s.delta(glass);
            } else {
                return;
            }
            if power == Vec3A::ZERO {
                return;
            }
        }
    }

    /// A photon's start, unit direction and power (the source's, before
    /// dividing by the photons it sends), and the delta light whose falloff
    /// scales it at its first hit; `point` picks the point on an emitter,
    /// `[u, v]` the direction.
    fn emit(
        &self,
        source: Source,
        power: DVec3,
        point: [f64; 2],
        [u, v]: [f64; 2],
    ) -> Option<(Vec3A, Vec3A, Vec3A, Option<&ShadingLight>)> {
        let Source::Delta(i) = source else {
            let world = &self.scenery.world;
            let (index, q) = (world.emitters).point(point)?;
            let t = &world.traced[index];
            let face = t.face()?;
            let dir = cosine_around(face, u as f32, v as f32);
            // Each emitter sends in proportion to its power (channels
            // summed): the photon carries its own colour at the mean power.
            let ke = world.materials[t.object].ke.max(Vec3A::ZERO);
            let colour = ke / ke.element_sum() * power.element_sum() as f32;
            return Some((q + face * t.offset(), dir, colour, None));
        };
        let light = &self.scenery.world.lights[i];
        // A point or spot light's photons leave with its power over its
        // falloff at the bounding radius, which their first hit applies.
        let power_out = || (power / falloff_reach(light, self.radius)).as_vec3a();
        let phi = TAU * v as f32;
        match light.geometry {
            LightGeometry::Directional { direction } => {
                let r = (u.sqrt() * self.radius) as f32;
                let behind = self.center - direction * (2.0 * self.radius + 1.0);
                let direction = direction.as_vec3a();
                // `around` gives a unit vector: scaled to the radius.
                let on_disc = around(direction, phi.cos(), phi.sin(), 0.0) * r;
                Some((
                    behind.as_vec3a() + on_disc,
                    direction,
                    power.as_vec3a(),
                    None,
                ))
            }
            LightGeometry::Point { position } => {
                let z = (1.0 - 2.0 * u) as f32;
                let sin = (1.0 - z * z).max(0.0).sqrt();
                let dir = Vec3A::new(sin * phi.cos(), sin * phi.sin(), z);
                Some((position.as_vec3a(), dir, power_out(), Some(light)))
            }
            LightGeometry::Spot {
                position,
                direction,
                cos_outer,
                ..
            } => {
                let z = (1.0 - u * (1.0 - cos_outer)) as f32;
                let sin = (1.0 - z * z).max(0.0).sqrt();
                let dir = around(direction.as_vec3a(), sin * phi.cos(), sin * phi.sin(), z);
                Some((position.as_vec3a(), dir, power_out(), Some(light)))
            }
        }
    }
}

/// A point or spot light's `att · d²` at the bounding radius: folded into
/// its source power to share the photons, taken out again at emission,
/// since each photon's first hit applies its own.
fn falloff_reach(light: &ShadingLight, radius: f64) -> f64 {
    let reach = crate::shading::attenuation(light.kc, light.kl, light.kq, radius) * radius * radius;
    if reach > 0.0 { reach } else { 1.0 }
}

/// The camera pass.
struct CameraPass<'a> {
    scenery: Scenery<'a>,
    maps: &'a PhotonMaps,
    settings: &'a Settings,
    /// How the global and the caustic map are read.
    global: Disc,
    caustic: Disc,
}

thread_local! {
    /// The neighbours of this thread's last estimate, kept so that no
    /// estimate allocates (a camera hit makes one per map and per gather
    /// ray).
    static NEAREST: RefCell<Nearest> = RefCell::new(Nearest::new());
}

/// How a map's estimate gathers: the `k` nearest photons within `√r2_max`.
#[derive(Clone, Copy)]
struct Disc {
    k: usize,
    r2_max: f32,
}

/// Which photons of the global map an estimate counts.
#[derive(Clone, Copy, PartialEq)]
enum Photons {
    Indirect,
    All,
}

impl CameraPass<'_> {
    /// The radiance along the camera ray `origin + t · dir`, `t` in
    /// `(0, 1)`, and the object it hits first.
    fn radiance(
        &self,
        origin: Vec3A,
        dir: Vec3A,
        sampler: &Sampler,
        count: &mut u64,
    ) -> (Vec3A, u32) {
        let mut total = Vec3A::ZERO;
        let mut lobe = |vertex| sampler.get(Decision::Scatter { vertex, draw: 0 })[3] as f32;
        let first = self.walk(
            origin,
            dir,
            1.0,
            &mut lobe,
            count,
            &mut |s, throughput, vertex, count| {
                let mut c = if s.emits() {
                    s.material.ke
                } else {
                    Vec3A::ZERO
                };
                if let Some(brdf) = &s.brdf {
                    let n = self.settings.light_samples;
                    let direct: Vec3A = (0..n)
                        .map(|draw| self.direct(s, brdf, sampler, vertex, draw, count))
                        .sum();
                    c += direct / n as f32;
                    c += self.caustic(s, brdf);
                    c += if self.settings.final_gather == 0 {
                        self.estimate(&self.maps.global, self.global, s, brdf, Photons::Indirect)
                    } else {
                        self.gather(s, brdf, sampler, vertex, count)
                    };
                }
                total += throughput * c;
            },
        );
        match first {
            Some(object) => (total, object),
            None => (self.scenery.world.scene.background.into(), BACKGROUND),
        }
    }

    /// The direct light at `s` as the path tracer finds it: light sampling,
    /// and the emission a BRDF sample hits, weighed by multiple importance
    /// sampling (light sampling alone has a heavy tail where an emitter
    /// meets the surface, as in a room's corners). The light sample `draw`
    /// of the walk's `vertex`.
    fn direct(
        &self,
        s: &Surface,
        brdf: &Brdf,
        sampler: &Sampler,
        vertex: u32,
        draw: u32,
        count: &mut u64,
    ) -> Vec3A {
        let world = &self.scenery.world;
        // The hit's light samples stratified among themselves.
        let sampler = sampler.nested(draw, self.settings.light_samples);
        let [su, sv, ..] = sampler.get(Decision::Light { vertex, draw: 0 });
        let mut light = world.direct(brdf, s.p, s.above(), Some(1.0), [su, sv], count);
        let [brdf_u @ .., _] = sampler.get(Decision::Scatter {
            vertex,
            draw: LIGHT_SAMPLES_BRDF,
        });
        let Some((wi, pdf, weight)) = brdf.sample(brdf_u.map(|u| u as f32)) else {
            return light;
        };
        if wi.dot(s.side.face) <= 0.0 {
            return light;
        }
        *count += 1;
        if let Some((y, hit)) = self.scenery.hit(s.above(), wi, f32::INFINITY)
            && y.emits()
        {
            let light_pdf = (world.emitters).pdf(hit.triangle, s.p, y.p);
            light += weight * y.material.ke * power_heuristic(pdf, light_pdf);
        }
        light
    }

    /// The indirect light at `s` by final gathering: the mean over
    /// BRDF-sampled rays of what the maps estimate where each lands
    /// (through mirrors and glass, their lobes picked by hashed numbers),
    /// its emission left out (light sampling and the caustic map count the
    /// light that comes that way).
    fn gather(
        &self,
        s: &Surface,
        brdf: &Brdf,
        sampler: &Sampler,
        vertex: u32,
        count: &mut u64,
    ) -> Vec3A {
        let mut sum = Vec3A::ZERO;
        for ray in 0..self.settings.final_gather {
            // The hit's gather rays stratified among themselves.
            let sampler = sampler.nested(ray, self.settings.final_gather);
            let decision = Decision::Scatter {
                vertex,
                draw: GATHER,
            };
            let [brdf_u @ .., _] = sampler.get(decision);
            let Some((wi, _, weight)) = brdf.sample(brdf_u.map(|u| u as f32)) else {
                continue;
            };
            if wi.dot(s.side.face) <= 0.0 {
                continue;
            }
            let mut found = Vec3A::ZERO;
            let mut stream = sampler.stream(decision);
            self.walk(
                s.above(),
                wi,
                f32::INFINITY,
                &mut |_| stream.next() as f32,
                count,
                &mut |y, throughput, _, _| {
                    if let Some(b) = &y.brdf {
                        found += throughput
                            * (self.estimate(&self.maps.global, self.global, y, b, Photons::All)
                                // One bounce on, a caustic's edge is blurred
                                // anyway; its own small disc would make each
                                // sparse caustic photon a firefly.
                                + self.estimate(&self.maps.caustic, self.global, y, b, Photons::All));
                    }
                },
            );
            sum += weight * found;
        }
        sum / self.settings.final_gather as f32
    }

    /// Follows the ray through mirrors and glass (one lobe by weight at
    /// each hit, by `lobe(vertex)`, a uniform number) for up to `depth`
    /// bounces, calling `at` with every surface it meets, the throughput to
    /// it and its vertex; the first object hit.
    fn walk(
        &self,
        mut origin: Vec3A,
        dir: Vec3A,
        mut t_max: f32,
        lobe: &mut dyn FnMut(u32) -> f32,
        count: &mut u64,
        at: &mut dyn FnMut(&Surface, Vec3A, u32, &mut u64),
    ) -> Option<u32> {
        // A camera ray's direction spans the near to far plane: `t_max` of
        // it, in units of its length.
        let length = dir.length();
        let mut dir = dir / length;
        t_max *= length;
        let mut throughput = Vec3A::ONE;
        let mut first = None;
        for bounce in 0..=self.settings.depth {
            *count += 1;
            let Some((s, hit)) = self.scenery.hit(origin, dir, t_max) else {
                break;
            };
            first.get_or_insert(hit.object);
            at(&s, throughput, bounce, count);
            let (km, kt, sum) = s.delta_weights();
            if bounce == self.settings.depth || sum <= 0.0 {
                break;
            }
            let glass = lobe(bounce) * sum >= km.element_sum();
            let k = if glass { kt } else { km };
            throughput *= k * sum / k.element_sum();
            (origin, dir) = s.delta(glass);
            t_max = f32::INFINITY;
        }
        first
    }

    /// The caustic map's estimate at `s`.
    fn caustic(&self, s: &Surface, brdf: &Brdf) -> Vec3A {
        self.estimate(&self.maps.caustic, self.caustic, s, brdf, Photons::All)
    }

    /// The radiance the photons of `map` near `s` reflect towards `-s.dir`,
    /// gathered by `disc`.
    fn estimate(
        &self,
        map: &KdTree<Photon>,
        Disc { k, r2_max }: Disc,
        s: &Surface,
        brdf: &Brdf,
        which: Photons,
    ) -> Vec3A {
        let (x, n) = (Vec3::from(s.p), Vec3::from(s.side.face));
        // A disc, not a ball: photons off the surface's plane (on another
        // surface that meets it, as at a block's foot) are not its light.
        let thickness = DISC_THICKNESS * r2_max.sqrt();
        let keep = |at: Vec3, p: &Photon| {
            p.from.dot(n) > 0.0
                && (at - x).dot(n).abs() <= thickness
                && (which == Photons::All || p.indirect)
        };
        NEAREST.with_borrow_mut(|near| {
            map.nearest(x, k, r2_max, keep, near);
            let found = near.found();
            // Full: all but the farthest (the root) over the disc through it.
            let (counted, r2) = if found.len() == k {
                (&found[1..], found[0].0)
            } else {
                (found, r2_max)
            };
            if r2 <= 0.0 {
                return Vec3A::ZERO;
            }
            let sum: Vec3A = (counted.iter())
                .map(|&(_, i)| {
                    let p = map.item(i);
                    brdf.eval(p.from.into()) * Vec3A::from(p.power)
                })
                .sum();
            sum / (std::f32::consts::PI * r2)
        })
    }
}
