//! Path tracing (SPEC.md 8.4) against physics: the furnace of SPEC.md 8.6,
//! the BRDF sampler's albedo, bit-identical images on any thread count, and
//! finite pixels on extreme scenes.

mod common;

use common::global::{
    bits, extreme_materials, face_interior_means, inward_box, lambertian, mean, on_threads,
    path_trace,
};
use glam::{DVec3, Vec3, Vec3A};
use shadelab::global::brdf::Brdf;
use shadelab::global::image::Image;
use shadelab::global::pathtrace::{self, Settings};
use shadelab::global::sampler::SamplerKind;
use shadelab::jobs::Progress;
use shadelab::scene::{
    Camera, Light, Material, MeshSource, Object, Scene, SpecularModel, Transform,
};

#[test]
fn the_furnace_gives_le_over_one_minus_rho() {
    let scene = inward_box(lambertian(0.5, 1.0));
    let settings = Settings {
        samples: 1024,
        ..Settings::default()
    };
    let image = path_trace(&scene, settings, (16, 16));
    let mean = mean(&image.pixels);
    let worst = (image.pixels.iter())
        .map(|c| (*c - DVec3::splat(2.0)).abs().max_element())
        .fold(0.0, f64::max);
    eprintln!(
        "furnace: mean {mean:.5}, worst pixel off by {worst:.4}, standard error {:.2e}",
        image.standard_error()
    );
    assert!(
        (mean - 2.0).abs() <= 0.002,
        "mean {mean}, not 2 within 0.1 %"
    );
    // About six standard errors of one pixel's mean (0.017 at 1,024 spp).
    assert!(worst <= 0.1, "a pixel is {worst} from 2");
}

#[test]
fn a_furnace_cut_at_depth_k_gives_the_first_k_plus_two_terms() {
    // Emission, direct light, then one term `ρ^i · Le` a bounce:
    // `Σ_{i <= k + 1} 0.5^i`, 1.5 at depth 0 and 1.75 at depth 1.
    let scene = inward_box(lambertian(0.5, 1.0));
    for depth in [0, 1, 2] {
        let settings = Settings {
            samples: 256,
            depth,
            ..Settings::default()
        };
        let image = path_trace(&scene, settings, (8, 8));
        let mean = mean(&image.pixels);
        let expected = 2.0 - 0.5f64.powi(depth as i32 + 1);
        eprintln!("furnace at depth {depth}: {mean:.4}, expected {expected}");
        assert!(
            (mean - expected).abs() <= 0.01 * expected,
            "depth {depth}: {mean}, not {expected}"
        );
    }
}

/// The mean and standard error of `f_r · cos / pdf` over `n` samples.
fn albedo(brdf: &Brdf, n: u32) -> (DVec3, f64) {
    let mut state = 0x1234_5678_u64;
    let mut next = move || {
        // A fixed LCG: reproducible numbers, independent of the tracer's.
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 40) as f32) / (1u32 << 24) as f32
    };
    let (mut sum, mut squares) = (DVec3::ZERO, 0.0);
    for _ in 0..n {
        if let Some((_, _, w)) = brdf.sample([next(), next(), next()]) {
            let w = w.as_dvec3();
            sum += w;
            squares += w.x * w.x;
        }
    }
    let mean = sum / f64::from(n);
    let variance = squares / f64::from(n) - mean.x * mean.x;
    (mean, (variance / f64::from(n)).sqrt())
}

fn incident(degrees: f64) -> Vec3A {
    let a = degrees.to_radians();
    DVec3::new(a.sin(), a.cos(), 0.0).as_vec3a()
}

#[test]
fn the_sampled_albedo_of_kd_half_is_half_and_the_normalized_lobes_stay_near_one() {
    for degrees in [0.0, 45.0, 80.0] {
        let diffuse = Brdf::new(
            Vec3A::splat(0.5),
            Vec3A::ZERO,
            32.0,
            SpecularModel::BlinnPhong,
            Vec3A::Y,
            incident(degrees),
        )
        .expect("a BRDF");
        let (a, se) = albedo(&diffuse, 20_000);
        assert!(
            (a.x - 0.5).abs() <= 1e-9 + 4.0 * se,
            "Kd 0.5 at {degrees}°: {a}"
        );
    }
    for model in [SpecularModel::BlinnPhong, SpecularModel::Phong] {
        for s in [1.0, 10.0, 100.0, 1000.0] {
            for degrees in [0.0, 30.0, 60.0, 85.0] {
                let lobe = Brdf::new(
                    Vec3A::ZERO,
                    Vec3A::ONE,
                    s,
                    model,
                    Vec3A::Y,
                    incident(degrees),
                )
                .expect("a BRDF");
                let (a, se) = albedo(&lobe, 200_000);
                eprintln!(
                    "{model:?} s = {s} at {degrees}°: albedo {:.4} ± {se:.4}",
                    a.x
                );
                // Phong's `(s + 2) / 2π` is exact at normal incidence and
                // loses energy past it. Blinn-Phong's `(s + 8) / 8π` is an
                // approximation: by quadrature its albedo at normal incidence
                // is 1.024 at s = 1, 1.075 at s = 10, 1.018 at s = 100.
                let bound = match model {
                    SpecularModel::Phong => 1.0,
                    SpecularModel::BlinnPhong => 1.08,
                };
                assert!(
                    a.x <= bound + 4.0 * se,
                    "{model:?} s = {s} at {degrees}°: {a}"
                );
                assert!(
                    a.x > 0.0,
                    "{model:?} s = {s} at {degrees}°: nothing reflected"
                );
            }
        }
    }
}

/// The sampler's density is the one it samples by: `E[f cos / pdf]` equals
/// the albedo found by uniform hemisphere sampling of `f cos`.
#[test]
fn the_sampler_agrees_with_uniform_hemisphere_integration() {
    for model in [SpecularModel::BlinnPhong, SpecularModel::Phong] {
        let brdf = Brdf::new(
            Vec3A::splat(0.3),
            Vec3A::splat(0.6),
            8.0,
            model,
            Vec3A::Y,
            incident(40.0),
        )
        .expect("a BRDF");
        let (sampled, se) = albedo(&brdf, 200_000);
        let n = 400;
        let mut uniform = 0.0;
        for i in 0..n {
            for j in 0..n {
                // Midpoints in (cos θ, φ): uniform over the hemisphere.
                let cos = (f64::from(i) + 0.5) / f64::from(n);
                let phi = (f64::from(j) + 0.5) / f64::from(n) * std::f64::consts::TAU;
                let sin = (1.0 - cos * cos).sqrt();
                let wi = DVec3::new(sin * phi.cos(), cos, sin * phi.sin());
                uniform += f64::from(brdf.eval(wi.as_vec3a()).x) * cos;
            }
        }
        uniform *= std::f64::consts::TAU / f64::from(n * n);
        assert!(
            (sampled.x - uniform).abs() <= 4.0 * se + 2e-3,
            "{model:?}: sampled {} against {uniform}",
            sampled.x
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_image_bit_for_bit_on_one_and_two_threads() {
    let mut scene = Scene::default();
    scene.objects[1].material.mirror = Vec3::splat(0.3);
    let settings = Settings {
        samples: 4,
        seed: 7,
        ..Settings::default()
    };
    let on = |threads, settings| on_threads(threads, || path_trace(&scene, settings, (24, 18)));
    let independent = Settings {
        sampler: SamplerKind::Independent,
        ..settings
    };
    assert_eq!(
        bits(&on(1, independent).pixels),
        bits(&on(2, independent).pixels)
    );
    let (one, two) = (on(1, settings), on(2, settings));
    assert_eq!(bits(&one.pixels), bits(&two.pixels));
    assert!(
        one.pixels.iter().any(|c| c.max_element() > 0.0),
        "all black"
    );
    let reseeded = path_trace(
        &scene,
        Settings {
            seed: 8,
            ..settings
        },
        (24, 18),
    );
    assert_ne!(
        bits(&one.pixels),
        bits(&reseeded.pixels),
        "the seed changes nothing"
    );
}

#[test]
fn extreme_scenes_give_finite_pixels() {
    let mut cases = extreme_materials();
    // On the plane, and on the cube's top face.
    let on_surface = Scene {
        lights: vec![
            Light::point(Vec3::new(2.0, 0.0, 0.0), Vec3::ONE),
            Light::point(Vec3::new(0.0, 1.0, 0.0), Vec3::ONE),
        ],
        ..Scene::default()
    };
    cases.push(("lights on surfaces", on_surface));
    for (name, scene) in cases {
        let image = path_trace(
            &scene,
            Settings {
                samples: 2,
                ..Settings::default()
            },
            (16, 12),
        );
        for (c, v) in image.pixels.iter().zip(&image.variances) {
            assert!(c.is_finite() && v.is_finite(), "{name}: {c} ± {v}");
        }
    }
}

#[test]
fn bad_settings_are_said_in_words() {
    let scene = Scene::default();
    let meshes = common::meshes(&scene);
    for (settings, words) in [
        (
            Settings {
                samples: 0,
                ..Settings::default()
            },
            "samples per pixel",
        ),
        (
            Settings {
                depth: pathtrace::MAX_DEPTH + 1,
                ..Settings::default()
            },
            "depth limit",
        ),
    ] {
        let error = pathtrace::render(&scene, &meshes, 0.0, settings, (4, 4), &Progress::default())
            .expect_err("refused");
        assert!(error.to_string().contains(words), "{error}");
    }
}

#[test]
fn a_directional_light_on_a_lambertian_plane_gives_the_local_diffuse_term() {
    let mut scene = Scene::default();
    scene.objects.truncate(1);
    scene.objects[0].material = lambertian(0.5, 0.0);
    // 60° from the normal: Kd · C · N·L = 0.5 · 0.8 · 0.5 (the factor π of
    // SPEC.md 8.1 cancels the BRDF's 1/π).
    scene.lights = vec![Light::directional(
        Vec3::new(3f32.sqrt(), -1.0, 0.0),
        Vec3::splat(0.8),
    )];
    let image = path_trace(&scene, Settings::default(), (24, 18));
    let background = scene.background.as_dvec3();
    let lit = DVec3::splat(0.2);
    let mut seen = 0;
    for c in &image.pixels {
        // A pixel on the horizon mixes the two: by the same share in
        // every channel.
        let share = (*c - background) / (lit - background);
        assert!(share.max_element() - share.min_element() < 1e-6, "{c}");
        if (*c - lit).abs().max_element() < 1e-6 {
            seen += 1;
        }
    }
    assert!(seen > 100, "the plane fills {seen} pixels");
}

#[test]
fn on_the_cornell_box_each_wall_agrees_with_radiosity() {
    use shadelab::global::radiosity;
    use shadelab::scene::preset::{Preset, builtin_presets};
    let Some((_, Preset::Scene(scene))) = builtin_presets()
        .into_iter()
        .find(|(n, _)| *n == "Cornell box")
    else {
        panic!("no built-in Cornell box");
    };
    let size = (48, 48);
    let meshes = common::meshes(&scene);
    let started = std::time::Instant::now();
    let radiosity = radiosity::render(
        &scene,
        &meshes,
        0.0,
        radiosity::Settings {
            max_patch_area: Some(0.0008),
            ..radiosity::Settings::default()
        },
        size,
        &Progress::default(),
    )
    .expect("radiosity")
    .expect("not cancelled");
    let radiosity_seconds = started.elapsed().as_secs_f64();
    let settings = Settings {
        samples: 1024,
        ..Settings::default()
    };
    let started = std::time::Instant::now();
    let traced = path_trace(&scene, settings, size);
    let seconds = started.elapsed().as_secs_f64();
    // Each pixel center's face: its object and its plane's normal.
    let rays = shadelab::geometry::PixelRays::new(&scene.camera, size.0, size.1);
    let keys: Vec<_> = (0..size.0 * size.1)
        .map(|i| {
            let (origin, dir) = rays.ray(i % size.0, i / size.0);
            let hit = (radiosity.solved.caster).nearest(origin.as_vec3(), dir.as_vec3(), 1.0)?;
            let patch = &radiosity.solved.patches[hit.triangle as usize];
            Some((
                patch.object,
                (patch.normal * 1e3).round().as_i64vec3().to_array(),
            ))
        })
        .collect();
    let n = scene.objects.len();
    let ours = face_interior_means(&keys, size, &traced.pixels, n);
    let theirs = face_interior_means(&keys, size, &radiosity.image, n);
    eprintln!(
        "Cornell box {}×{}: radiosity {} patches in {radiosity_seconds:.1} s, path tracing {} spp \
         in {seconds:.1} s ({} rays)",
        size.0,
        size.1,
        radiosity.solved.patches.len(),
        settings.samples,
        traced.rays
    );
    let mut worst: f64 = 0.0;
    for (i, object) in scene.objects.iter().enumerate() {
        let (a, b) = (ours[i], theirs[i]);
        if b.max_element() <= 0.0 {
            continue;
        }
        let off = (a - b).abs().max_element() / b.max_element();
        eprintln!(
            "  {}: path {a:.4}, radiosity {b:.4}, {:.2} %",
            object.name,
            off * 100.0
        );
        worst = worst.max(off);
    }
    assert!(
        worst <= 0.025,
        "a wall is {:.1} % from radiosity",
        worst * 100.0
    );
}

#[test]
fn a_point_light_behind_the_cube_leaves_its_shadow_dark() {
    // The lecture's cube on its plane, both Lambertian, one point light low
    // on the cube's +x side: its shadow falls on the plane at -x.
    let mut scene = Scene {
        lights: vec![Light::point(Vec3::new(2.0, 1.2, 0.0), Vec3::ONE)],
        ..Scene::default()
    };
    for object in &mut scene.objects {
        object.material = lambertian(0.5, 0.0);
    }
    let size = (48, 36);
    // Depth 0: direct light alone, so a shadowed point is exactly black.
    let settings = Settings {
        depth: 0,
        samples: 4,
        ..Settings::default()
    };
    let image = path_trace(&scene, settings, size);
    let local = shadelab::reference::render(&scene, &common::meshes(&scene), 0.0, size.0, size.1)
        .expect("reference");
    let on_plane: Vec<usize> = (0..image.pixels.len())
        .filter(|&i| local.object_ids[i] == 0)
        .collect();
    let dark = on_plane
        .iter()
        .filter(|&&i| image.pixels[i] == DVec3::ZERO)
        .count();
    // The local model lights every one of them: no pixel of its plane is black.
    assert!(
        on_plane
            .iter()
            .all(|&i| local.pixels[i].max_element() > 0.0),
        "the local model shadows"
    );
    assert!(
        dark >= 20,
        "{dark} of the plane's {} pixels in shadow",
        on_plane.len()
    );
    assert!(
        dark * 2 < on_plane.len(),
        "{dark} of the plane's {} pixels in shadow",
        on_plane.len()
    );
}

#[test]
fn the_furnace_error_falls_at_least_as_fast_as_one_over_the_root_of_the_samples() {
    let scene = inward_box(lambertian(0.5, 1.0));
    let slope = |sampler| {
        let points: Vec<(f64, f64)> = [4u32, 16, 64, 256, 1024]
            .into_iter()
            .map(|samples| {
                let settings = Settings {
                    samples,
                    seed: 3,
                    sampler,
                    ..Settings::default()
                };
                let image = path_trace(&scene, settings, (16, 16));
                let squares: f64 = (image.pixels.iter())
                    .map(|c| (*c - DVec3::splat(2.0)).length_squared() / 3.0)
                    .sum();
                let rmse = (squares / image.pixels.len() as f64).sqrt();
                (f64::from(samples).ln(), rmse.ln())
            })
            .collect();
        let n = points.len() as f64;
        let (mx, my) = (
            points.iter().map(|p| p.0).sum::<f64>() / n,
            points.iter().map(|p| p.1).sum::<f64>() / n,
        );
        points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
    };
    let (sobol, independent) = (slope(SamplerKind::Sobol), slope(SamplerKind::Independent));
    eprintln!(
        "furnace RMSE against 2, log-log slope over 4 to 1,024 spp: Sobol {sobol:.3}, \
         independent {independent:.3}"
    );
    assert!(
        (independent + 0.5).abs() <= 0.1,
        "independent: slope {independent}"
    );
    assert!(sobol <= -0.45, "Sobol: slope {sobol}, slower than 1/√N");
}

/// The relative MSE of `image` against the converged `reference` over the
/// pixels `mask` keeps, the reference's own variance taken off; and what
/// the image's own variances estimate it to be.
fn measured_and_estimated_mse(image: &Image, reference: &Image, mask: &[bool]) -> (f64, f64) {
    let (mut error, mut estimate, mut norm) = (0.0, 0.0, 0.0);
    for i in (0..mask.len()).filter(|&i| mask[i]) {
        let r = reference.pixels[i];
        error += (image.pixels[i] - r).length_squared() - reference.variances[i].element_sum();
        estimate += image.variances[i].element_sum();
        norm += r.length_squared();
    }
    (error / norm, estimate / norm)
}

#[test]
fn on_the_cornell_box_sobol_points_have_at_most_six_tenths_of_the_error_and_both_say_it_truly() {
    let (scene, meshes) = shadelab::bench::rays::cornell_box().expect("the Cornell box");
    let size = (32, 32);
    let trace = |samples, seed, sampler| {
        let settings = Settings {
            samples,
            seed,
            sampler,
            ..Settings::default()
        };
        pathtrace::render(&scene, &meshes, 0.0, settings, size, &Progress::default())
            .expect("a render")
            .expect("not cancelled")
    };
    let reference = trace(4096, 99, SamplerKind::Independent);
    let mask = shadelab::bench::global::interior_mask(&scene, &meshes, size);
    let [sobol, independent] = [SamplerKind::Sobol, SamplerKind::Independent].map(|sampler| {
        // Eight seeds: one image's measured MSE is off by some 10 %.
        let runs = [1, 2, 3, 4, 5, 6, 7, 8]
            .map(|seed| measured_and_estimated_mse(&trace(256, seed, sampler), &reference, &mask));
        let mean = |f: fn(&(f64, f64)) -> f64| runs.iter().map(f).sum::<f64>() / 8.0;
        (mean(|r| r.0), mean(|r| r.1))
    });
    eprintln!(
        "Cornell box 32², 256 spp (8 seeds), relative RMSE measured (estimated): Sobol {:.2} % ({:.2} %), \
         independent {:.2} % ({:.2} %); MSE ratio {:.2}",
        sobol.0.sqrt() * 100.0,
        sobol.1.sqrt() * 100.0,
        independent.0.sqrt() * 100.0,
        independent.1.sqrt() * 100.0,
        sobol.0 / independent.0
    );
    assert!(
        sobol.0 <= 0.6 * independent.0,
        "Sobol's MSE is {:.2} of independent sampling's",
        sobol.0 / independent.0
    );
    // Independent numbers: the samples' variance is the error.
    let ratio = independent.0 / independent.1;
    assert!(
        (0.7..1.4).contains(&ratio),
        "independent: measured / estimated MSE {ratio:.2}"
    );
    // Sobol points: it is a bound (what the editor and `render` say).
    assert!(
        sobol.0 <= sobol.1,
        "Sobol: measured {} over the bound {}",
        sobol.0,
        sobol.1
    );
}

#[test]
fn passes_of_one_sample_merge_into_the_image_of_all_their_samples() {
    let mut scene = Scene::default();
    scene.objects[1].material.emissive = Vec3::splat(0.5);
    let settings = Settings {
        samples: 8,
        seed: 5,
        ..Settings::default()
    };
    let whole = path_trace(&scene, settings, (16, 12));
    let pass = |k| {
        let one = Settings {
            samples: 1,
            first_sample: k,
            ..settings
        };
        path_trace(&scene, one, (16, 12))
    };
    let mut merged = pass(0);
    for k in 1..8 {
        merged.merge(&pass(k));
    }
    assert_eq!(merged.samples, 8);
    assert_eq!(merged.rays, whole.rays);
    for i in 0..whole.pixels.len() {
        let (a, b) = (merged.pixels[i], whole.pixels[i]);
        assert!(
            (a - b).abs().max_element() <= 1e-12 * (1.0 + b.max_element()),
            "{a} {b}"
        );
        let (a, b) = (merged.variances[i], whole.variances[i]);
        assert!(
            (a - b).abs().max_element() <= 1e-9 * (1.0 + b.max_element()),
            "{a} {b}"
        );
    }
    assert!(whole.standard_error() > 0.0);
}

#[test]
fn a_mirror_sphere_and_a_glass_cube_in_the_furnace_change_nothing() {
    // Lossless delta lobes (Km = 1, Kt = 1, no BRDF) neither absorb nor
    // emit: the closed box's radiance stays Le / (1 - ρ) = 2 everywhere,
    // seen through the glass (total internal reflection included) or in
    // the mirror.
    let mut scene = inward_box(lambertian(0.5, 1.0));
    let sphere = |name: &str, x: f32, material: Material| Object {
        name: name.into(),
        mesh: MeshSource::Sphere { tessellation: 24 },
        transform: Transform {
            translation: Vec3::new(x, -0.5, 0.0),
            rotation_deg: Vec3::ZERO,
            scale: Vec3::splat(0.35),
        },
        material,
    };
    let lossless = Material {
        specular: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        ambient: Vec3::ZERO,
        ..Material::default()
    };
    scene.objects.push(sphere(
        "mirror",
        -0.4,
        Material {
            mirror: Vec3::ONE,
            ..lossless.clone()
        },
    ));
    // A cube: inside it, unlike a sphere, light meets faces past the
    // critical angle.
    scene.objects.push(Object {
        mesh: MeshSource::Cube { tessellation: 1 },
        transform: Transform {
            rotation_deg: Vec3::new(20.0, 35.0, 0.0),
            scale: Vec3::splat(0.5),
            ..sphere("glass", 0.4, lossless.clone()).transform
        },
        ..sphere(
            "glass",
            0.4,
            Material {
                transmission: Vec3::ONE,
                ..lossless
            },
        )
    });
    scene.camera = Camera {
        target: Vec3::new(0.0, -0.5, 0.0),
        yaw_deg: 0.0,
        pitch_deg: 0.0,
        distance: 0.9,
        ..scene.camera
    };
    let settings = Settings {
        samples: 1024,
        ..Settings::default()
    };
    let size = (24, 16);
    let ids = shadelab::reference::render(&scene, &common::meshes(&scene), 0.0, size.0, size.1)
        .expect("reference")
        .object_ids;
    for (object, name) in [(6, "mirror sphere"), (7, "glass cube")] {
        let seen = ids.iter().filter(|&&id| id == object).count();
        assert!(seen >= 20, "the {name} fills {seen} pixels");
    }
    let image = path_trace(&scene, settings, size);
    let mean = mean(&image.pixels);
    let worst = (image.pixels.iter())
        .map(|c| (*c - DVec3::splat(2.0)).abs().max_element())
        .fold(0.0, f64::max);
    eprintln!(
        "furnace with a mirror sphere and a glass cube: mean {mean:.4}, worst pixel off by {worst:.3}"
    );
    assert!((mean - 2.0).abs() <= 0.02, "mean {mean}");
    assert!(worst <= 0.25, "a pixel is {worst} from 2");
}

/// The Cornell box by path tracing with `nee` and `mis` as given: per
/// object, the mean radiance (channels summed) over the pixels whose
/// center shows it, and the standard error of that mean.
fn wall_means(scene: &Scene, nee: bool, mis: bool, spp: u32) -> (Image, Vec<(f64, f64)>) {
    use shadelab::global::raytrace;
    let size = (32, 32);
    let settings = Settings {
        samples: spp,
        nee,
        mis,
        ..Settings::default()
    };
    let image = path_trace(scene, settings, size);
    let ids = raytrace::coverage(
        scene,
        &common::meshes(scene),
        0.0,
        size,
        &Progress::default(),
    )
    .expect("ray trace")
    .expect("not cancelled");
    let means = (0..scene.objects.len() as u32)
        .map(|object| {
            let (mut sum, mut variance, mut n) = (0.0, 0.0, 0.0);
            for (i, _) in ids.iter().enumerate().filter(|(_, id)| **id == object) {
                sum += image.pixels[i].element_sum();
                variance += image.variances[i].element_sum();
                n += 1.0;
            }
            // Pixels are independent: the variance of their mean.
            (sum / f64::max(n, 1.0), variance.sqrt() / f64::max(n, 1.0))
        })
        .collect();
    (image, means)
}

#[test]
fn next_event_estimation_and_mis_on_or_off_agree_on_the_area_lit_box() {
    use shadelab::scene::preset::{Preset, builtin_presets};
    let Some((_, Preset::Scene(scene))) = builtin_presets()
        .into_iter()
        .find(|(n, _)| *n == "Cornell box")
    else {
        panic!("no built-in Cornell box");
    };
    let (_, both) = wall_means(&scene, true, true, 128);
    let (_, nee_only) = wall_means(&scene, true, false, 128);
    // Light found by bounces alone is far noisier: more samples. (MIS off
    // but the bounces' emission kept would double the direct light: the
    // walls then come out 9 to 31 standard errors off.)
    let (_, no_nee) = wall_means(&scene, false, true, 4096);
    let (bounces, _) = wall_means(&scene, false, true, 16);
    let (bounces_no_mis, _) = wall_means(&scene, false, false, 16);
    assert!(
        bounces == bounces_no_mis,
        "without NEE, MIS changes nothing"
    );
    let mut worst: f64 = 0.0;
    for (k, object) in scene.objects.iter().enumerate() {
        let (m, s) = both[k];
        if m <= 0.0 {
            continue;
        }
        for (name, (v, e)) in [("NEE only", nee_only[k]), ("no NEE", no_nee[k])] {
            let z = (v - m).abs() / (s * s + e * e).sqrt();
            eprintln!(
                "  {}: NEE + MIS {m:.4} ± {s:.4}, {name} {v:.4} ± {e:.4}, {z:.1} σ",
                object.name
            );
            worst = worst.max(z);
        }
    }
    assert!(worst < 5.0, "a variant is {worst:.1} standard errors off");
}

#[test]
fn without_next_event_estimation_a_point_light_gives_nothing() {
    // A point light cannot be hit by a bounce: without shadow rays to it
    // the lit plane is black; with them it is lit.
    let scene = Scene {
        objects: vec![Object {
            name: "plane".into(),
            mesh: MeshSource::Plane {
                size: 4.0,
                tessellation: 1,
            },
            transform: Transform::default(),
            material: Material {
                diffuse: Vec3::splat(0.5),
                specular: Vec3::ZERO,
                ..Material::default()
            },
        }],
        lights: vec![Light::point(Vec3::new(0.0, 1.0, 0.0), Vec3::ONE)],
        camera: Camera {
            target: Vec3::ZERO,
            pitch_deg: 60.0,
            distance: 2.0,
            ..Camera::default()
        },
        background: Vec3::ZERO,
        ..Scene::default()
    };
    let lit = |nee| {
        let settings = Settings {
            samples: 4,
            nee,
            ..Settings::default()
        };
        mean(&path_trace(&scene, settings, (8, 8)).pixels)
    };
    assert!(lit(true) > 0.01, "{}", lit(true));
    assert_eq!(lit(false), 0.0);
}
