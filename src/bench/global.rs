//! `shadelab bench --global` (issue 13 §4): every global method's error
//! against wall time on the Cornell box and its spheres variant.
//!
//! The error of an image is its relative RMSE of linear radiance against
//! one converged reference (path tracing at many samples, with its own
//! seed, computed once and cached under `target/bench-cache/`), over the
//! whole image and per object, the pixels of emitters left out (every
//! method shows the light's own emission exactly; its radiance, tens of
//! times a wall's, would hide every other error). Per method a curve:
//! path tracing at 1 to 4,096 samples a pixel, radiosity at the radiosity
//! sweep's patch counts, photon mapping at 10⁴ to 10⁷ photons with and
//! without final gather (jittered camera samples over the pixel as the
//! reference's, k growing with the photon count by [`growing_k`]) and
//! without at the default k; ray tracing and the local model (the CPU
//! reference's Phong image) as single points. Then the time each needs to
//! reach 5 %, 2 % and 1 %, interpolated on the log-log curve, and the
//! efficiency `1 / (variance × time)` of the path tracer with next-event
//! estimation and MIS on and off.

use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec3;

use crate::global::MethodSettings;
use crate::global::image::Image;
use crate::global::sampler::SamplerKind;
use crate::global::world::World;
use crate::global::{pathtrace, photon, radiosity, raytrace};
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::scene::{OutputEncoding, Scene};

/// The error levels of the time-to-error table.
pub const TARGETS: [f64; 3] = [0.05, 0.02, 0.01];

/// How big and how long: the image, the sweeps, the reference.
#[derive(Clone, Debug)]
pub struct Plan {
    pub size: u32,
    pub spp: Vec<u32>,
    pub reference_spp: u32,
    pub patch_counts: Vec<usize>,
    pub photons: Vec<u32>,
    /// Photon mapping's camera samples a pixel, jittered over it as the
    /// reference's: at the pixel center alone a crease or a reflection
    /// inside one object is off by the pixel's spread.
    pub photon_samples: u32,
    /// Gather rays per camera hit of the final-gather curve.
    pub final_gather: u32,
    /// Samples a pixel of the NEE / MIS efficiency comparison.
    pub efficiency_spp: u32,
}

impl Plan {
    pub fn new(quick: bool) -> Self {
        if quick {
            Self {
                size: 32,
                spp: vec![1, 4, 16, 64, 256],
                reference_spp: 4096,
                patch_counts: super::radiosity::QUICK_PATCH_COUNTS.to_vec(),
                photons: vec![10_000, 100_000],
                photon_samples: 4,
                final_gather: 4,
                efficiency_spp: 64,
            }
        } else {
            Self {
                size: 64,
                spp: vec![1, 4, 16, 64, 256, 1024, 4096],
                reference_spp: 16_384,
                patch_counts: super::radiosity::PATCH_COUNTS.to_vec(),
                photons: vec![10_000, 100_000, 1_000_000, 10_000_000],
                photon_samples: 16,
                final_gather: 4,
                efficiency_spp: 256,
            }
        }
    }
}

/// A reference image: per pixel the mean, and the estimated variance of
/// that mean (its own Monte Carlo noise).
pub struct Reference {
    pub pixels: Vec<DVec3>,
    pub variances: Vec<DVec3>,
}

/// `sqrt((Σ |x − r|² − Σ var r) / Σ |r|²)` over the pixels `mask` keeps
/// (all three channels): the relative RMSE against the true image. The
/// reference's own noise, independent of the image's, adds its variance to
/// the expected squared difference, and is taken off (down to 0). 0 where
/// the reference is black.
pub fn relative_rmse(image: &[DVec3], reference: &Reference, mask: impl Fn(usize) -> bool) -> f64 {
    let (mut error, mut noise, mut norm) = (0.0, 0.0, 0.0);
    for (i, x) in image.iter().enumerate() {
        if mask(i) {
            let r = reference.pixels[i];
            error += (*x - r).length_squared();
            noise += reference.variances[i].element_sum();
            norm += r.length_squared();
        }
    }
    if norm > 0.0 {
        ((error - noise).max(0.0) / norm).sqrt()
    } else {
        0.0
    }
}

/// The reference's own relative standard error over the pixels `mask`
/// keeps: the smallest error the comparison can tell from none.
pub fn reference_noise(reference: &Reference, mask: impl Fn(usize) -> bool) -> f64 {
    let (mut noise, mut norm) = (0.0, 0.0);
    for i in (0..reference.pixels.len()).filter(|&i| mask(i)) {
        noise += reference.variances[i].element_sum();
        norm += reference.pixels[i].length_squared();
    }
    if norm > 0.0 {
        (noise / norm).sqrt()
    } else {
        0.0
    }
}

/// The first time at which a curve of `(seconds, error)` points, in the
/// order measured (more work each), reaches `target`: interpolated
/// linearly in log time against log error between the last point above
/// it and the first at or below; the first point's time if that one is
/// already there; `None` if none is.
pub fn time_to_error(points: &[(f64, f64)], target: f64) -> Option<f64> {
    let at = points.iter().position(|p| p.1 <= target)?;
    if at == 0 {
        return Some(points[0].0);
    }
    let ((t0, e0), (t1, e1)) = (points[at - 1], points[at]);
    if e1 <= 0.0 || t0 <= 0.0 || t1 <= 0.0 || e0 == e1 {
        return Some(t1);
    }
    let share = (target.ln() - e0.ln()) / (e1.ln() - e0.ln());
    Some((t0.ln() + share * (t1.ln() - t0.ln())).exp())
}

/// One image of one method: its settings in words, the wall time, the
/// error over the whole image and per object.
#[derive(Clone, Debug)]
pub struct Point {
    pub label: String,
    pub seconds: f64,
    pub error: f64,
    pub per_object: Vec<f64>,
}

/// One method's points, in the order of more work.
#[derive(Clone, Debug)]
pub struct Curve {
    pub method: String,
    pub points: Vec<Point>,
    /// Why there are no (or fewer) points.
    pub gap: Option<String>,
}

/// A path-tracer variant's efficiency at one sample count.
#[derive(Clone, Debug)]
pub struct Efficiency {
    pub nee: bool,
    pub mis: bool,
    pub seconds: f64,
    /// The mean over pixels and channels of the estimated variance of a
    /// pixel's mean.
    pub variance: f64,
    /// The mean squared error against the reference, the same pixels.
    pub mse: f64,
}

impl Efficiency {
    pub fn by_variance(&self) -> f64 {
        1.0 / (self.variance * self.seconds)
    }
    pub fn by_mse(&self) -> f64 {
        1.0 / (self.mse * self.seconds)
    }
}

/// Everything measured on one scene.
pub struct SceneRun {
    pub name: String,
    pub objects: Vec<String>,
    pub reference_seconds: Option<f64>,
    pub reference_path: PathBuf,
    /// [`reference_noise`] over the pixels compared.
    pub reference_noise: f64,
    pub compared_pixels: usize,
    /// Objects that emit (left out of the per-object table).
    pub emitter: Vec<bool>,
    pub curves: Vec<Curve>,
    pub efficiency: Vec<Efficiency>,
}

/// A scene and what the comparison needs of it.
pub(super) struct Subject<'a> {
    scene: &'a Scene,
    meshes: &'a SceneMeshes,
    size: (u32, u32),
    reference: Reference,
    /// Per pixel the object its center shows (reference::BACKGROUND none).
    ids: Vec<u32>,
    /// Per pixel: it and its eight neighbours show the same object, which
    /// is not an emitter, and no crease ([`interior`]).
    interior: Vec<bool>,
}

impl<'a> Subject<'a> {
    /// `scene` at `size` against `reference`: which object each pixel
    /// center shows, and the pixels compared ([`interior`]).
    fn new(
        scene: &'a Scene,
        meshes: &'a SceneMeshes,
        size: (u32, u32),
        reference: Reference,
    ) -> Self {
        let (ids, normals) = first_hits(scene, meshes, size);
        let interior = interior_of(scene, &ids, &normals, size);
        Self {
            scene,
            meshes,
            size,
            reference,
            ids,
            interior,
        }
    }

    fn kept(&self, i: usize, object: Option<u32>) -> bool {
        self.interior[i] && object.is_none_or(|o| o == self.ids[i])
    }

    /// A Markdown table of each row's relative RMSE per object (the
    /// objects with compared pixels; `rows` of [`Point::per_object`]).
    pub(super) fn per_object_table(&self, rows: &[(String, Vec<f64>)]) -> String {
        let objects: Vec<usize> = (0..self.scene.objects.len())
            .filter(|&o| (0..self.interior.len()).any(|i| self.kept(i, Some(o as u32))))
            .collect();
        let names = self.scene.object_names();
        let mut table = format!(
            "| | {} |\n|{}\n",
            (objects.iter())
                .map(|&o| names[o].as_str())
                .collect::<Vec<_>>()
                .join(" | "),
            " --- |".repeat(objects.len() + 1)
        );
        for (label, per_object) in rows {
            let errors: Vec<String> = (objects.iter())
                .map(|&o| format!("{:.2} %", per_object[o] * 100.0))
                .collect();
            table.push_str(&format!("| {label} | {} |\n", errors.join(" | ")));
        }
        table
    }

    /// The error of `image` over the compared pixels, and per object.
    pub(super) fn point(&self, label: String, seconds: f64, image: &[DVec3]) -> Point {
        let error = relative_rmse(image, &self.reference, |i| self.kept(i, None));
        let per_object = (0..self.scene.objects.len() as u32)
            .map(|o| relative_rmse(image, &self.reference, |i| self.kept(i, Some(o))))
            .collect();
        Point {
            label,
            seconds,
            error,
            per_object,
        }
    }
}

fn timed<T, E: std::fmt::Display>(
    work: impl FnOnce() -> Result<Option<T>, E>,
) -> Result<(T, f64), String> {
    let started = Instant::now();
    let done = work().map_err(|e| e.to_string())?.ok_or("cancelled")?;
    Ok((done, started.elapsed().as_secs_f64()))
}

/// Path traces `scene` at `size` with `settings`, timed.
fn path_traced(
    scene: &Scene,
    meshes: &SceneMeshes,
    settings: pathtrace::Settings,
    size: (u32, u32),
) -> Result<(Image, f64), String> {
    timed(|| pathtrace::render(scene, meshes, 0.0, settings, size, &Progress::default()))
}

/// The cache file of the reference image of `scene` by `settings` at `size`.
fn cache_path(scene: &Scene, settings: &pathtrace::Settings, size: (u32, u32)) -> PathBuf {
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    // The scene's every field, through its serialised form.
    toml::to_string(scene).unwrap_or_default().hash(&mut hasher);
    format!("{settings:?}").hash(&mut hasher);
    size.hash(&mut hasher);
    PathBuf::from("target/bench-cache")
        .join(format!("global-reference-{:016x}.bin", hasher.finish()))
}

fn read_cache(path: &Path, pixels: usize) -> Option<Vec<DVec3>> {
    let bytes = std::fs::read(path).ok()?;
    if bytes.len() != pixels * 24 {
        return None;
    }
    Some(
        bytes
            .chunks_exact(24)
            .map(|c| {
                let f = |k: usize| {
                    let mut b = [0u8; 8];
                    b.copy_from_slice(&c[k * 8..k * 8 + 8]);
                    f64::from_le_bytes(b)
                };
                DVec3::new(f(0), f(1), f(2))
            })
            .collect(),
    )
}

fn write_cache(path: &Path, pixels: &[DVec3]) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let bytes: Vec<u8> = pixels
        .iter()
        .flat_map(|p| p.to_array().into_iter().flat_map(f64::to_le_bytes))
        .collect();
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// The reference's seed: none of the sweeps uses it, so its noise is not
/// theirs.
const REFERENCE_SEED: u64 = 0x5245_4645_5245_4e43;

/// How a reference is path traced but for its samples: its own seed, and
/// independent numbers, whose variance estimate is exact (the error
/// measures take it off).
fn reference_settings() -> pathtrace::Settings {
    pathtrace::Settings {
        seed: REFERENCE_SEED,
        sampler: SamplerKind::Independent,
        ..pathtrace::Settings::default()
    }
}

/// The reference of `scene` at `size` by `settings`: read from the cache,
/// else path traced (and its time) and cached.
fn reference_timed(
    scene: &Scene,
    meshes: &SceneMeshes,
    settings: pathtrace::Settings,
    size: (u32, u32),
) -> Result<(Reference, Option<f64>), String> {
    let path = cache_path(scene, &settings, size);
    let pixels = (size.0 * size.1) as usize;
    if let Some(mut cached) = read_cache(&path, 2 * pixels) {
        let variances = cached.split_off(pixels);
        let reference = Reference {
            pixels: cached,
            variances,
        };
        return Ok((reference, None));
    }
    let (image, seconds) = path_traced(scene, meshes, settings, size)?;
    write_cache(&path, &[&image.pixels[..], &image.variances[..]].concat())?;
    let reference = Reference {
        pixels: image.pixels,
        variances: image.variances,
    };
    Ok((reference, Some(seconds)))
}

/// The pixels of `scene` at `size` that the error measures compare
/// ([`interior`]).
pub fn interior_mask(scene: &Scene, meshes: &SceneMeshes, size: (u32, u32)) -> Vec<bool> {
    let (ids, normals) = first_hits(scene, meshes, size);
    interior_of(scene, &ids, &normals, size)
}

/// [`interior`] with `scene`'s emitters left out.
fn interior_of(scene: &Scene, ids: &[u32], normals: &[DVec3], size: (u32, u32)) -> Vec<bool> {
    let emitter: Vec<bool> = (scene.objects.iter())
        .map(|o| o.material.emissive.max_element() > 0.0)
        .collect();
    interior(ids, normals, size, &emitter)
}

/// Measures every method on `scene` (named `name`) by `plan`.
pub fn measure(
    name: &str,
    scene: &Scene,
    meshes: &SceneMeshes,
    plan: &Plan,
) -> Result<SceneRun, String> {
    let size = (plan.size, plan.size);
    let progress = Progress::default();
    let reference_settings = pathtrace::Settings {
        samples: plan.reference_spp,
        ..reference_settings()
    };
    let reference_path = cache_path(scene, &reference_settings, size);
    let (reference, reference_seconds) = reference_timed(scene, meshes, reference_settings, size)?;
    let subject = Subject::new(scene, meshes, size, reference);
    let mut curves = vec![path_curve(&subject, plan)?];
    curves.push(radiosity_curve(&subject, plan));
    curves.extend(photon_curves(&subject, plan));
    let whitted = MethodSettings::RayTracing(raytrace::Settings::default());
    let (rendered, seconds) =
        timed(|| crate::global::render(scene, meshes, 0.0, &whitted, size, &progress))?;
    curves.push(Curve {
        method: "ray tracing (Whitted)".into(),
        points: vec![subject.point("depth 5, 1 sample".into(), seconds, &rendered.image.pixels)],
        gap: None,
    });
    // The local model's image in linear radiance: no output encoding.
    let linear = Scene {
        encoding: OutputEncoding::Classic,
        ..scene.clone()
    };
    let started = Instant::now();
    let local = crate::reference::render(&linear, meshes, 0.0, size.0, size.1)
        .map_err(|e| e.to_string())?;
    curves.push(Curve {
        method: "local (Phong, CPU reference)".into(),
        points: vec![subject.point(
            format!("{:?} shading", scene.shading),
            started.elapsed().as_secs_f64(),
            &local.pixels,
        )],
        gap: None,
    });
    let efficiency = efficiency(&subject, plan)?;
    Ok(SceneRun {
        name: name.into(),
        objects: scene.object_names(),
        reference_seconds,
        reference_path,
        reference_noise: reference_noise(&subject.reference, |i| subject.kept(i, None)),
        compared_pixels: subject.interior.iter().filter(|&&k| k).count(),
        emitter: (scene.objects.iter())
            .map(|o| o.material.emissive.max_element() > 0.0)
            .collect(),
        curves,
        efficiency,
    })
}

/// What each pixel center's camera ray meets first: the object
/// ([`crate::geometry::BACKGROUND`] for none) and the normal that shades
/// there, turned to the ray (zero for none). The tracers' own world,
/// one ray a pixel.
fn first_hits(scene: &Scene, meshes: &SceneMeshes, (w, h): (u32, u32)) -> (Vec<u32>, Vec<DVec3>) {
    let world = World::new(scene, meshes, 0.0, false);
    let rays = crate::geometry::PixelRays::new(&scene.camera, w, h);
    (0..w * h)
        .map(|i| {
            let (origin, dir) = rays.ray(i % w, i / w);
            // t = 1 is the far plane.
            let Some(hit) = world.caster.nearest(origin.as_vec3(), dir.as_vec3(), 1.0) else {
                return (crate::geometry::BACKGROUND, DVec3::ZERO);
            };
            let triangle = &world.triangles[hit.triangle as usize];
            let (u, v) = (f64::from(hit.u), f64::from(hit.v));
            let (_, n, _) = triangle.phong_inputs(DVec3::new(1.0 - u - v, u, v));
            let n = n.or(triangle.face_normal).unwrap_or(DVec3::ZERO);
            let n = if n.dot(dir) > 0.0 { -n } else { n };
            (triangle.object as u32, n)
        })
        .unzip()
}

/// The cosine of the largest angle between the shading normals of two
/// neighbouring pixels of one surface that is not a crease: 45°, below the
/// blocks' 90° edges, above what a smooth sphere turns between pixels.
const CREASE_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Per pixel of a `size` image of object `ids` and unit shading `normals`:
/// whether it and its eight neighbours show one object, not an emitter, and
/// no crease (a neighbour's normal more than 45° off). Path tracing and
/// photon mapping average over the pixel, ray tracing, radiosity and the
/// local model see its center: at an edge or a crease the two differ by
/// the jump across it (the light's, tens of times a wall's, most), which is
/// anti-aliasing, not the light transport compared here.
pub fn interior(ids: &[u32], normals: &[DVec3], (w, h): (u32, u32), emitter: &[bool]) -> Vec<bool> {
    let at = |x: i64, y: i64| {
        (x >= 0 && y >= 0 && x < i64::from(w) && y < i64::from(h))
            .then(|| (y * i64::from(w) + x) as usize)
    };
    (0..ids.len())
        .map(|i| {
            let (x, y) = ((i as u32 % w) as i64, (i as u32 / w) as i64);
            let id = ids[i];
            id != crate::geometry::BACKGROUND
                && !emitter[id as usize]
                && (-1..=1).all(|dy| {
                    (-1..=1).all(|dx| {
                        at(x + dx, y + dy).is_some_and(|j| {
                            ids[j] == id && normals[j].dot(normals[i]) >= CREASE_COS
                        })
                    })
                })
        })
        .collect()
}

fn path_curve(s: &Subject, plan: &Plan) -> Result<Curve, String> {
    let mut points = Vec::new();
    for &spp in &plan.spp {
        let settings = pathtrace::Settings {
            samples: spp,
            ..pathtrace::Settings::default()
        };
        let (image, seconds) = path_traced(s.scene, s.meshes, settings, s.size)?;
        points.push(s.point(format!("{spp} spp"), seconds, &image.pixels));
    }
    Ok(Curve {
        method: "path tracing (NEE + MIS)".into(),
        points,
        gap: None,
    })
}

fn radiosity_curve(s: &Subject, plan: &Plan) -> Curve {
    let mut points = Vec::new();
    let mut gap = None;
    let mut last = None;
    for &count in &plan.patch_counts {
        let run = |last: &mut Option<usize>| -> Result<Option<Point>, String> {
            let (area, patches) = super::radiosity::area_for(s.scene, s.meshes, count)?;
            // A scene finer than the count aimed at gives the same patches.
            if *last == Some(patches) {
                return Ok(None);
            }
            *last = Some(patches);
            let settings = MethodSettings::Radiosity(radiosity::Settings {
                max_patch_area: Some(area),
                ..radiosity::Settings::default()
            });
            let (rendered, seconds) = timed(|| {
                let progress = Progress::default();
                crate::global::render(s.scene, s.meshes, 0.0, &settings, s.size, &progress)
            })?;
            Ok(Some(s.point(
                format!("{patches} patches"),
                seconds,
                &rendered.image.pixels,
            )))
        };
        match run(&mut last) {
            Ok(point) => points.extend(point),
            Err(e) => {
                gap = Some(e);
                break;
            }
        }
    }
    Curve {
        method: "radiosity (LU)".into(),
        points,
        gap,
    }
}

/// The photon count's k in the bench: `2.3 · N^(1/3)` (50 at 10⁴, 496 at
/// 10⁷), within 2 to [`photon::MAX_K`]. With k fixed the estimate keeps
/// its `1/√k` noise whatever the count; k growing slower than N keeps the
/// disc shrinking, so the estimate converges.
pub fn growing_k(photons: u32) -> u32 {
    ((2.3 * f64::from(photons).cbrt()).round() as u32).clamp(2, photon::MAX_K)
}

/// Photon mapping's curves: k by [`growing_k`] without and with final
/// gather, and k fixed at [`photon::DEFAULT_K`] without. The maps of each
/// photon count are built once; each point's time is the build's plus its
/// image's.
fn photon_curves(s: &Subject, plan: &Plan) -> Vec<Curve> {
    let variants = [
        (
            true,
            0,
            "photon mapping, k growing, no final gather".to_string(),
        ),
        (
            true,
            plan.final_gather,
            format!(
                "photon mapping, k growing, final gather ({} rays)",
                plan.final_gather
            ),
        ),
        (
            false,
            0,
            format!("photon mapping, k = {}, no final gather", photon::DEFAULT_K),
        ),
    ];
    let mut curves: Vec<Curve> = (variants.iter())
        .map(|(_, _, method)| Curve {
            method: method.clone(),
            points: Vec::new(),
            gap: None,
        })
        .collect();
    let progress = Progress::default();
    for &photons in &plan.photons {
        let built = timed(|| {
            let settings = photon::Settings {
                photons,
                ..photon::Settings::default()
            };
            photon::PhotonMaps::build(s.scene, s.meshes, 0.0, &settings, &progress)
        });
        let (maps, build) = match built {
            Ok(built) => built,
            Err(e) => {
                for curve in &mut curves {
                    curve.gap = Some(e.clone());
                }
                break;
            }
        };
        for ((growing, final_gather, _), curve) in variants.iter().zip(&mut curves) {
            let k = if *growing {
                growing_k(photons)
            } else {
                photon::DEFAULT_K
            };
            let settings = photon::Settings {
                photons,
                k,
                final_gather: *final_gather,
                samples: plan.photon_samples,
                ..photon::Settings::default()
            };
            let rendered = timed(|| {
                photon::render_with(&maps, s.scene, s.meshes, 0.0, &settings, s.size, &progress)
            });
            match rendered {
                Ok((image, seconds)) => curve.points.push(s.point(
                    format!("{photons} photons, k {k}"),
                    build + seconds,
                    &image.pixels,
                )),
                Err(e) => curve.gap = Some(e),
            }
        }
    }
    curves
}

fn efficiency(s: &Subject, plan: &Plan) -> Result<Vec<Efficiency>, String> {
    let mut rows = Vec::new();
    for (nee, mis) in [(true, true), (true, false), (false, true)] {
        let settings = pathtrace::Settings {
            samples: plan.efficiency_spp,
            nee,
            mis,
            ..pathtrace::Settings::default()
        };
        let render = || path_traced(s.scene, s.meshes, settings, s.size);
        // The faster of two renders (the same image, bit for bit): less of
        // what else the machine was doing.
        let (image, first) = render()?;
        let seconds = first.min(render()?.1);
        let (mut variance, mut mse, mut n) = (0.0, 0.0, 0.0);
        for i in 0..image.pixels.len() {
            if s.kept(i, None) {
                variance += image.variances[i].element_sum() / 3.0;
                mse += ((image.pixels[i] - s.reference.pixels[i]).length_squared()
                    - s.reference.variances[i].element_sum())
                    / 3.0;
                n += 1.0;
            }
        }
        rows.push(Efficiency {
            nee,
            mis,
            seconds,
            variance: variance / f64::max(n, 1.0),
            mse: mse / f64::max(n, 1.0),
        });
    }
    Ok(rows)
}

fn percent(e: f64) -> String {
    format!("{:.2} %", e * 100.0)
}

/// The report's part for one scene, Markdown.
pub fn report(run: &SceneRun, plan: &Plan) -> String {
    let mut out = format!(
        "\n### {}\n\nReference: path tracing at {} spp, {}×{} ({}); its own relative standard \
         error {} (taken off every error below). Compared: the {} pixels off edges, creases and emitters.\n\n",
        run.name,
        plan.reference_spp,
        plan.size,
        plan.size,
        match run.reference_seconds {
            Some(s) => format!("{s:.1} s, cached in {}", run.reference_path.display()),
            None => format!("read from {}", run.reference_path.display()),
        },
        percent(run.reference_noise),
        run.compared_pixels
    );
    out.push_str(
        "Time to reach a relative RMSE (over the pixels off edges, creases and emitters), interpolated on the \
         log-log curve:\n\n| method | 5 % | 2 % | 1 % | best error (time) |\n\
         | --- | --- | --- | --- | --- |\n",
    );
    for curve in &run.curves {
        let points: Vec<(f64, f64)> = curve.points.iter().map(|p| (p.seconds, p.error)).collect();
        let cells: Vec<String> = TARGETS
            .iter()
            .map(|&t| {
                time_to_error(&points, t).map_or("not reached".into(), |s| format!("{s:.3} s"))
            })
            .collect();
        let best = (curve.points.iter())
            .min_by(|a, b| a.error.total_cmp(&b.error))
            .map_or("—".into(), |p| {
                format!("{} ({:.3} s, {})", percent(p.error), p.seconds, p.label)
            });
        out.push_str(&format!(
            "| {} | {} | {best} |\n",
            curve.method,
            cells.join(" | ")
        ));
    }
    for curve in run.curves.iter().filter(|c| c.gap.is_some()) {
        out.push_str(&format!(
            "\n{}: stopped: {}\n",
            curve.method,
            curve.gap.as_deref().unwrap_or_default()
        ));
    }
    let shown: Vec<usize> = (0..run.objects.len())
        .filter(|&k| !run.emitter[k])
        .collect();
    let names: Vec<&str> = shown.iter().map(|&k| run.objects[k].as_str()).collect();
    out.push_str(&format!(
        "\nEvery point, relative RMSE over the whole image and per object:\n\n\
         | method | point | s | whole | {} |\n| --- | --- | --- | --- |{}\n",
        names.join(" | "),
        " --- |".repeat(shown.len())
    ));
    for curve in &run.curves {
        for p in &curve.points {
            let per: Vec<String> = shown.iter().map(|&k| percent(p.per_object[k])).collect();
            out.push_str(&format!(
                "| {} | {} | {:.3} | {} | {} |\n",
                curve.method,
                p.label,
                p.seconds,
                percent(p.error),
                per.join(" | ")
            ));
        }
    }
    let base = run.efficiency.first();
    out.push_str(&format!(
        "\nPath tracing's variants at {} spp (time: the faster of two renders): efficiency 1 / \
         (variance × time), by the pixels' \
         estimated variance and by the squared error against the reference, relative to NEE + MIS:\n\n\
         | NEE | MIS | s | variance | 1/(var·s) | × | MSE | 1/(MSE·s) | × |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        plan.efficiency_spp
    ));
    for e in &run.efficiency {
        let (rv, rm) = base.map_or((1.0, 1.0), |b| {
            (e.by_variance() / b.by_variance(), e.by_mse() / b.by_mse())
        });
        out.push_str(&format!(
            "| {} | {} | {:.3} | {:.3e} | {:.3e} | {rv:.2} | {:.3e} | {:.3e} | {rm:.2} |\n",
            if e.nee { "on" } else { "off" },
            if e.mis { "on" } else { "off" },
            e.seconds,
            e.variance,
            e.by_variance(),
            e.mse,
            e.by_mse()
        ));
    }
    out
}

pub fn csv(runs: &[SceneRun]) -> String {
    let mut out =
        String::from("scene,method,point,seconds,relative_rmse,object,object_relative_rmse\n");
    for run in runs {
        for curve in &run.curves {
            for p in &curve.points {
                for (object, e) in run.objects.iter().zip(&p.per_object) {
                    out.push_str(&format!(
                        "{},{},{},{:.6},{:.6e},{},{:.6e}\n",
                        run.name, curve.method, p.label, p.seconds, p.error, object, e
                    ));
                }
            }
        }
    }
    out
}

/// One panel a scene: every method's error against time, log-log.
pub fn plot(runs: &[SceneRun], path: &Path) -> Result<(), String> {
    use plotters::prelude::*;

    super::report::save_plot(
        path,
        (1700u32, 760u32),
        "Relative RMSE of linear radiance against a converged path-traced reference vs wall time",
        |root| {
            let err = |e: DrawingAreaErrorKind<_>| e.to_string();
            let colors = [
                RGBColor(30, 110, 200),
                RGBColor(230, 120, 20),
                RGBColor(30, 160, 70),
                RGBColor(170, 40, 160),
                RGBColor(200, 30, 30),
                RGBColor(0, 0, 0),
                RGBColor(0, 170, 170),
            ];
            let panels = root.split_evenly((1, runs.len().max(1)));
            for (panel, run) in panels.iter().zip(runs) {
                let all: Vec<(f64, f64)> = (run.curves.iter())
                    .flat_map(|c| {
                        c.points
                            .iter()
                            .map(|p| (p.seconds.max(1e-4), p.error.max(1e-4)))
                    })
                    .collect();
                let range = |v: &dyn Fn(&(f64, f64)) -> f64| {
                    let lo = all.iter().map(v).fold(f64::INFINITY, f64::min);
                    let hi = all.iter().map(v).fold(0.0, f64::max);
                    (lo / 1.5)..(hi * 1.5)
                };
                let mut chart = ChartBuilder::on(panel)
                    .caption(&run.name, ("sans-serif", 20))
                    .margin(12)
                    .x_label_area_size(40)
                    .y_label_area_size(60)
                    .build_cartesian_2d(range(&|p| p.0).log_scale(), range(&|p| p.1).log_scale())
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc("wall time (s)")
                    .y_desc("relative RMSE")
                    .x_label_formatter(&|v| super::report::significant(*v))
                    .y_label_formatter(&|v| format!("{:.1} %", v * 100.0))
                    .light_line_style(WHITE)
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(err)?;
                for (curve, color) in run.curves.iter().zip(colors.iter().cycle()) {
                    let points: Vec<(f64, f64)> = (curve.points.iter())
                        .map(|p| (p.seconds.max(1e-4), p.error.max(1e-4)))
                        .collect();
                    let color = *color;
                    chart
                        .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
                        .map_err(err)?
                        .label(curve.method.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                        });
                    chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                        .map_err(err)?;
                }
                super::report::draw_legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
            }
            Ok(())
        },
    )
}

/// The scenes of the comparison: display name, built-in preset.
pub const SCENES: [(&str, &str); 2] = [
    ("Cornell box", "cornell-box"),
    ("Cornell box with spheres", "cornell-box-spheres"),
];

/// Runs the comparison, writes `global.csv`, `global.md` and `global.png`
/// into `out`, and returns the report as Markdown.
pub fn run(quick: bool, out: &Path) -> Result<String, String> {
    let plan = Plan::new(quick);
    let started = Instant::now();
    let mut runs = Vec::new();
    for (name, preset) in SCENES {
        let (scene, meshes) = super::rays::builtin_scene(preset)?;
        runs.push(measure(name, &scene, &meshes, &plan)?);
    }
    let mut report = format!(
        "## Global methods: error against time\n\nmachine: {}; {} threads; {}×{}; path tracing \
         at {:?} spp, radiosity at about {:?} patches, photon mapping at {:?} photons ({} \
         jittered samples a pixel, {} light samples a hit, k = {:?} by 2.3·N^(1/3) or {}, final \
         gather {} rays a hit); ray tracing, radiosity and the local model at pixel centers; \
         {:.0} s in all.\n",
        super::report::machine(),
        rayon::current_num_threads(),
        plan.size,
        plan.size,
        plan.spp,
        plan.patch_counts,
        plan.photons,
        plan.photon_samples,
        photon::DEFAULT_LIGHT_SAMPLES,
        plan.photons
            .iter()
            .map(|&n| growing_k(n))
            .collect::<Vec<_>>(),
        photon::DEFAULT_K,
        plan.final_gather,
        started.elapsed().as_secs_f64()
    );
    for run in &runs {
        report.push_str(&self::report(run, &plan));
    }
    report.push_str(&samplers(quick)?);
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let write = |name: &str, bytes: &[u8]| {
        let path = out.join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))
    };
    write("global.csv", csv(&runs).as_bytes())?;
    write("global.md", report.as_bytes())?;
    plot(&runs, &out.join("global.png"))?;
    report.push_str(&format!(
        "\nWrote {0}/global.csv, {0}/global.md and {0}/global.png.\n",
        out.display()
    ));
    Ok(report)
}

/// The Cornell box case that compares the samplers (`bench --global`'s
/// last section, and `bench --efficiency`).
pub struct SamplerCase {
    pub size: u32,
    pub spp: u32,
    pub reference_spp: u32,
}

impl SamplerCase {
    /// The size as `(width, height)`.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.size, self.size)
    }

    /// `scene` at this size against its reference (cached): the errors of
    /// its images, whole and per object.
    pub(super) fn subject<'a>(
        &self,
        scene: &'a Scene,
        meshes: &'a SceneMeshes,
    ) -> Result<Subject<'a>, String> {
        let settings = pathtrace::Settings {
            samples: self.reference_spp,
            ..reference_settings()
        };
        let size = self.dimensions();
        let (reference, _) = reference_timed(scene, meshes, settings, size)?;
        Ok(Subject::new(scene, meshes, size, reference))
    }

    pub fn new(quick: bool) -> Self {
        if quick {
            Self {
                size: 64,
                spp: 64,
                reference_spp: 1024,
            }
        } else {
            Self {
                size: 256,
                spp: 256,
                reference_spp: 4096,
            }
        }
    }
}

/// The Cornell box at the plan's size (256×256; `quick`: 64×64) per
/// sampler: path tracing's error at 1 to the plan's samples a pixel, the
/// time each sampler needs to reach 5, 2 and 1 % (interpolated on the
/// log-log curve), and its efficiency at the most samples; then the path
/// tracer's rays a second beside the caster's. In this process, so the
/// times are of the tracing alone.
pub fn samplers(quick: bool) -> Result<String, String> {
    let plan = SamplerCase::new(quick);
    let (scene, meshes) = super::rays::cornell_box()?;
    let size = plan.dimensions();
    let subject = plan.subject(&scene, &meshes)?;
    let mut report = format!(
        "\n### Cornell box {0}×{0}, path tracing per sampler\n\n\
         | sampler | relative RMSE at 1 / 4 / … / {1} spp | time to 5 / 2 / 1 % (≈: past the \
         last point, as 1/√t) | efficiency 1/(MSE·t) at {1} spp |\n\
         | --- | --- | --- | --- |\n",
        plan.size, plan.spp
    );
    let mut last = Vec::new();
    for sampler in SamplerKind::ALL {
        let mut points = Vec::new();
        let mut spp = 1;
        while spp <= plan.spp {
            let settings = pathtrace::Settings {
                samples: spp,
                sampler,
                seed: 11,
                ..pathtrace::Settings::default()
            };
            let (image, seconds) = path_traced(&scene, &meshes, settings, size)?;
            points.push(subject.point(format!("{spp} spp"), seconds, &image.pixels));
            spp *= 4;
        }
        let errors: Vec<String> = (points.iter())
            .map(|p| format!("{:.2} %", p.error * 100.0))
            .collect();
        let curve: Vec<(f64, f64)> = points.iter().map(|p| (p.seconds, p.error)).collect();
        let (seconds, error) = curve[curve.len() - 1];
        // Past the last point the error falls as 1/√t (Monte Carlo's rate,
        // which Sobol's at least keeps).
        let times: Vec<String> = (TARGETS.iter())
            .map(|&t| match time_to_error(&curve, t) {
                Some(s) => format!("{s:.2} s"),
                None => format!("≈{:.0} s", seconds * (error / t).powi(2)),
            })
            .collect();
        report.push_str(&format!(
            "| {} | {} | {} | {:.1} |\n",
            sampler.name(),
            errors.join(" / "),
            times.join(" / "),
            1.0 / (error * error * seconds)
        ));
        last.extend(
            points
                .pop()
                .map(|p| (sampler.name().to_owned(), p.per_object)),
        );
    }
    report.push_str(&format!("\nPer object at {} spp:\n\n", plan.spp));
    report.push_str(&subject.per_object_table(&last));
    report.push_str(&shading_share(&scene, &meshes, size)?);
    Ok(report)
}

/// The path tracer's rays a second (in this process, Sobol, 16 samples a
/// pixel) beside the caster's incoherent rays a second on the same scene:
/// the share of a ray's time that is the cast.
pub fn shading_share(
    scene: &crate::scene::Scene,
    meshes: &crate::mesh::SceneMeshes,
    size: (u32, u32),
) -> Result<String, String> {
    let settings = pathtrace::Settings {
        samples: 16,
        ..pathtrace::Settings::default()
    };
    let (image, seconds) = path_traced(scene, meshes, settings, size)?;
    let path_rays = image.rays as f64 / seconds;
    let workload = super::rays::Workload::new("Cornell box", scene, meshes, size.0, 1);
    let caster = crate::global::caster::Caster::new(&workload.triangles);
    let cast = super::rays::time_cast(&workload.incoherent, 1.0, |r| {
        caster.nearest(r.origin, r.dir, r.t_max).is_some()
    });
    Ok(format!(
        "\nPath tracer: {:.2} Mrays/s (camera, bounce and shadow rays, 16 samples a pixel); \
         the caster alone: {:.2} M incoherent rays/s on the same box: the path tracer \
         reaches {:.0} % of the caster's rate.\n",
        path_rays / 1e6,
        cast.rays_per_second / 1e6,
        path_rays / cast.rays_per_second * 100.0
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(pixels: &[DVec3]) -> Reference {
        Reference {
            pixels: pixels.to_vec(),
            variances: vec![DVec3::ZERO; pixels.len()],
        }
    }

    #[test]
    fn relative_rmse_is_the_error_over_the_reference_norm() {
        let reference = exact(&[DVec3::ONE, DVec3::splat(2.0), DVec3::splat(100.0)]);
        let scaled: Vec<DVec3> = reference.pixels.iter().map(|&r| r * 1.1).collect();
        // The third pixel left out: 10 % off everywhere is 10 %.
        let e = relative_rmse(&scaled, &reference, |i| i < 2);
        assert!((e - 0.1).abs() < 1e-12, "{e}");
        assert_eq!(relative_rmse(&reference.pixels, &reference, |_| true), 0.0);
        // One pixel off by (1, 0, 0) over norms 3 + 12: sqrt(1 / 15).
        let off = [DVec3::new(2.0, 1.0, 1.0), DVec3::splat(2.0)];
        let two = exact(&reference.pixels[..2]);
        let e = relative_rmse(&off, &two, |_| true);
        assert!((e - (1.0f64 / 15.0).sqrt()).abs() < 1e-12, "{e}");
        assert_eq!(
            relative_rmse(&off, &exact(&[DVec3::ZERO; 2]), |_| true),
            0.0
        );
        // A noisy reference: its variance (0.5 in one channel) comes off
        // the squared error, sqrt((1 - 0.5) / 15); never below 0.
        let mut noisy = two;
        noisy.variances[0].x = 0.5;
        let e = relative_rmse(&off, &noisy, |_| true);
        assert!((e - (0.5f64 / 15.0).sqrt()).abs() < 1e-12, "{e}");
        let noise = reference_noise(&noisy, |_| true);
        assert!((noise - (0.5f64 / 15.0).sqrt()).abs() < 1e-12, "{noise}");
        assert_eq!(relative_rmse(&noisy.pixels, &noisy, |_| true), 0.0);
    }

    #[test]
    fn interior_pixels_leave_out_edges_emitters_and_the_background() {
        const B: u32 = crate::geometry::BACKGROUND;
        // 4 × 3: object 0 left, 1 (an emitter) right, background at (3, 0):
        // every pixel of 0 touches the border or object 1.
        let ids = [0, 0, 1, B, 0, 0, 1, 1, 0, 0, 1, 1];
        let flat = [DVec3::Z; 25];
        assert!((interior(&ids, &flat[..12], (4, 3), &[false, true]).iter()).all(|&k| !k));
        // 5 × 5 of one object: only the middle 3 × 3 is interior.
        let inside = interior(&[0; 25], &flat, (5, 5), &[false]);
        let middle = |i: usize| (1..4).contains(&(i % 5)) && (1..4).contains(&(i / 5));
        let expected: Vec<bool> = (0..25).map(middle).collect();
        assert_eq!(inside, expected);
    }

    #[test]
    fn interior_pixels_leave_out_creases_but_not_curvature() {
        // 5 × 5 of one object, a 90° crease between columns 1 and 2: the
        // middle columns 1 and 2 touch it, only column 3 stays.
        let creased: Vec<DVec3> = (0..25)
            .map(|i| if i % 5 < 2 { DVec3::Z } else { DVec3::Y })
            .collect();
        let kept = interior(&[0; 25], &creased, (5, 5), &[false]);
        let expected: Vec<bool> = (0..25)
            .map(|i| i % 5 == 3 && (1..4).contains(&(i / 5)))
            .collect();
        assert_eq!(kept, expected);
        // A surface turning 30° a pixel is no crease: the middle 3 × 3.
        let curved: Vec<DVec3> = (0..25)
            .map(|i| {
                let a = (i % 5) as f64 * 30f64.to_radians();
                DVec3::new(a.sin(), 0.0, a.cos())
            })
            .collect();
        let kept = interior(&[0; 25], &curved, (5, 5), &[false]);
        assert_eq!(kept.iter().filter(|&&k| k).count(), 9);
    }

    #[test]
    fn growing_k_is_50_at_ten_thousand_photons_and_grows_as_the_cube_root() {
        assert_eq!(growing_k(10_000), 50);
        assert_eq!(growing_k(10_000_000), 496);
        // Eight times the photons, twice the k: 2 × 49.6 rounded.
        assert_eq!(growing_k(80_000), 99);
        assert_eq!(growing_k(1), 2);
        assert_eq!(growing_k(u32::MAX), photon::MAX_K);
    }

    #[test]
    fn time_to_error_interpolates_on_the_log_log_curve() {
        // Error 1/sqrt(t): 10 % at 100 s, 1 % at 10,000 s.
        let curve: Vec<(f64, f64)> = [1.0, 10.0, 1000.0, 1e5]
            .iter()
            .map(|&t: &f64| (t, 1.0 / t.sqrt()))
            .collect();
        let t = time_to_error(&curve, 0.1).expect("reached");
        assert!((t - 100.0).abs() < 1e-9, "{t}");
        let t = time_to_error(&curve, 0.01).expect("reached");
        assert!((t - 1e4).abs() < 1e-6, "{t}");
        // Already there at the first point: its time; never: none.
        assert_eq!(time_to_error(&curve, 2.0), Some(1.0));
        assert_eq!(time_to_error(&curve, 1e-3), None);
        // The first crossing counts, not a later dip.
        let bumpy = [(1.0, 0.5), (2.0, 0.04), (4.0, 0.06), (8.0, 0.01)];
        let t = time_to_error(&bumpy, 0.05).expect("reached");
        assert!(t > 1.0 && t < 2.0, "{t}");
    }
}
