//! The one way into the global methods: a method's settings, one render
//! entry, one error type and one result, so that the command line, the
//! benchmark and the editor call every method alike and a new method is
//! one file and one arm here.

use std::time::Instant;

use glam::DVec3;

use super::image::Image;
use super::{pathtrace, photon, radiosity, raytrace};
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::scene::{Method, Scene};

/// A global method and how it runs.
#[derive(Clone, Debug, PartialEq)]
pub enum MethodSettings {
    Radiosity(radiosity::Settings),
    RayTracing(raytrace::Settings),
    PathTracing(pathtrace::Settings),
    PhotonMapping(photon::Settings),
}

impl MethodSettings {
    pub fn method(&self) -> Method {
        match self {
            Self::Radiosity(_) => Method::Radiosity,
            Self::RayTracing(_) => Method::RayTracing,
            Self::PathTracing(_) => Method::PathTracing,
            Self::PhotonMapping(_) => Method::PhotonMapping,
        }
    }
}

/// Why a global method could not render.
#[derive(Debug, thiserror::Error)]
pub enum MethodError {
    #[error(transparent)]
    Radiosity(#[from] radiosity::RadiosityError),
    #[error(transparent)]
    RayTracing(#[from] raytrace::RaytraceError),
    #[error(transparent)]
    PathTracing(#[from] pathtrace::PathtraceError),
    #[error(transparent)]
    PhotonMapping(#[from] photon::PhotonError),
}

/// What a render made.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The linear radiance.
    pub image: Image,
    /// What the display shows of it (SPEC.md section 5): clamped, and
    /// encoded where the method's rule says.
    pub shown: Vec<DVec3>,
    /// The method's own account of the work, after its name: "64 paths a
    /// pixel, depth 16, standard error 1.2 % of the mean radiance".
    pub account: String,
    /// What the user should know of the scene (radiosity's energy checks).
    pub warnings: Vec<String>,
}

/// Renders `scene` at `time` seconds into a `width × height` image by the
/// method `settings` names. `progress` counts the method's steps; `Ok(None)`
/// once it is cancelled.
pub fn render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: &MethodSettings,
    size: (u32, u32),
    progress: &Progress,
) -> Result<Option<Rendered>, MethodError> {
    Ok(match settings {
        MethodSettings::Radiosity(settings) => {
            radiosity_render(scene, meshes, time, *settings, size, progress)?
        }
        MethodSettings::RayTracing(settings) => {
            raytrace::render(scene, meshes, time, *settings, size, progress)?.map(|image| {
                Rendered {
                    shown: image.encoded(scene.encoding),
                    image,
                    account: format!(
                        "depth {}, {} samples a pixel, {} area light samples a hit",
                        settings.depth, settings.samples, settings.light_samples
                    ),
                    warnings: Vec::new(),
                }
            })
        }
        MethodSettings::PathTracing(settings) => {
            path_render(scene, meshes, time, *settings, size, progress)?
        }
        MethodSettings::PhotonMapping(settings) => {
            photon_render(scene, meshes, time, settings, size, progress)?
        }
    })
}

fn radiosity_render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: radiosity::Settings,
    (width, height): (u32, u32),
    progress: &Progress,
) -> Result<Option<Rendered>, MethodError> {
    let Some(done) = radiosity::render(scene, meshes, time, settings, (width, height), progress)?
    else {
        return Ok(None);
    };
    let solved = done.solved;
    let last = solved.solution.history.last();
    let account = format!(
        "{} patches, form factors in {:.2} s, {} to residual {:.1e} in {} sweeps, {:.2} s",
        solved.patches.len(),
        solved.form_factor_seconds,
        settings.solver.name(),
        last.map_or(f64::NAN, |p| p.residual),
        last.map_or(0, |p| p.iteration),
        last.map_or(0.0, |p| p.seconds),
    );
    let pixels = (width * height) as usize;
    Ok(Some(Rendered {
        shown: radiosity::encoded(&done.image, scene.encoding),
        image: Image {
            width,
            height,
            pixels: done.image,
            variances: vec![DVec3::ZERO; pixels],
            object_ids: None,
            samples: 1,
            rays: solved.factors.rays,
        },
        account,
        warnings: solved.warnings,
    }))
}

/// Path tracing, shown where each pixel center sees an object as ray
/// tracing's is (`raytrace::coverage`).
fn path_render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: pathtrace::Settings,
    size: (u32, u32),
    progress: &Progress,
) -> Result<Option<Rendered>, MethodError> {
    let Some(image) = pathtrace::render(scene, meshes, time, settings, size, progress)? else {
        return Ok(None);
    };
    let Some(object_ids) = raytrace::coverage(scene, meshes, time, size, &Progress::default())?
    else {
        return Ok(None);
    };
    let mean =
        image.pixels.iter().map(|p| p.element_sum()).sum::<f64>() / (3 * image.pixels.len()) as f64;
    let relative = image.standard_error() / mean * 100.0;
    let error = match (image.samples, settings.sampler.error_is_bound()) {
        (..2, _) => "no standard error from one path a pixel".to_owned(),
        (_, true) => format!(
            "error at most {relative:.2} % of the mean radiance (the independent-sampling \
             estimate; Sobol points do better)"
        ),
        (_, false) => format!("standard error {relative:.2} % of the mean radiance"),
    };
    Ok(Some(Rendered {
        shown: super::image::encoded(&image.pixels, &object_ids, scene.encoding),
        image,
        account: format!(
            "{} paths a pixel, depth {}, {error}",
            settings.samples, settings.depth
        ),
        warnings: Vec::new(),
    }))
}

/// Photon mapping: the maps, then the image with them.
fn photon_render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: &photon::Settings,
    size: (u32, u32),
    progress: &Progress,
) -> Result<Option<Rendered>, MethodError> {
    let started = Instant::now();
    let Some(maps) = photon::PhotonMaps::build(scene, meshes, time, settings, progress)? else {
        return Ok(None);
    };
    let maps_seconds = started.elapsed().as_secs_f64();
    let Some(image) = photon::render_with(&maps, scene, meshes, time, settings, size, progress)?
    else {
        return Ok(None);
    };
    Ok(Some(Rendered {
        shown: image.encoded(scene.encoding),
        image,
        account: format!(
            "{} photons emitted, {} stored in the global map and {} in the caustic map in \
             {maps_seconds:.2} s; k = {} (caustics {}), final gather {}, {} samples a pixel",
            maps.emitted(),
            maps.len_global(),
            maps.len_caustic(),
            settings.k,
            settings.caustic_k,
            settings.final_gather,
            settings.samples,
        ),
        warnings: Vec::new(),
    }))
}
