//! Photon mapping (SPEC.md 8.5) against physics and against the path
//! tracer: the furnace of SPEC.md 8.6, the Cornell box's walls converging
//! to path tracing's as photons grow, bit-identical images on any thread
//! count, finite pixels on extreme scenes, settings refused in words, and
//! the photons lying on the surfaces.

mod common;

use common::global::{
    bits, builtin, extreme_materials, face_interior_means, interior_keys, inward_box, lambertian,
    mean, on_threads, path_trace,
};
use glam::{DVec3, Vec3};
use shadelab::global::image::Image;
use shadelab::global::pathtrace;
use shadelab::global::photon::{self, PhotonMaps, Settings};
use shadelab::jobs::Progress;
use shadelab::scene::{Light, MeshSource, Scene};

fn photon_map(scene: &Scene, settings: &Settings, size: (u32, u32)) -> Image {
    photon::render(
        scene,
        &common::meshes(scene),
        0.0,
        settings,
        size,
        &Progress::default(),
    )
    .expect("photon map")
    .expect("not cancelled")
}

#[test]
fn the_furnace_gives_le_over_one_minus_rho() {
    // Le = 1, ρ = 0.5: 1 emitted + 0.5 by light sampling + 0.5 from the
    // global map's indirect photons (or the gather).
    let scene = inward_box(lambertian(0.5, 1.0));
    for final_gather in [0, 8] {
        let settings = Settings {
            photons: 200_000,
            k: 200,
            final_gather,
            samples: 4,
            ..Settings::default()
        };
        let image = photon_map(&scene, &settings, (16, 16));
        let mean = mean(&image.pixels);
        eprintln!("furnace, final gather {final_gather}: mean {mean:.4}");
        assert!(
            (mean - 2.0).abs() <= 0.02,
            "final gather {final_gather}: mean {mean}, not 2 within 1 %"
        );
        assert!(image.pixels.iter().all(|c| c.min_element() > 1.5));
    }
}

#[test]
fn on_the_cornell_box_the_walls_converge_to_path_tracing() {
    let scene = builtin("Cornell box");
    let size = (32, 32);
    let meshes = common::meshes(&scene);
    let traced = path_trace(
        &scene,
        pathtrace::Settings {
            samples: 512,
            ..pathtrace::Settings::default()
        },
        size,
    );
    // The object each pixel center shows: both images jitter their samples
    // over the pixel, so a face's edge mixes alike in both.
    let ids = shadelab::reference::render(&scene, &meshes, 0.0, size.0, size.1)
        .expect("reference")
        .object_ids;
    let keys: Vec<_> = (ids.iter())
        .map(|&id| (id != u32::MAX).then_some((id as usize, [0i64; 3])))
        .collect();
    let n = scene.objects.len();
    let reference = face_interior_means(&keys, size, &traced.pixels, n);
    let mut errors = Vec::new();
    for photons in [10_000, 100_000, 400_000] {
        let settings = Settings {
            photons,
            samples: 16,
            ..Settings::default()
        };
        let started = std::time::Instant::now();
        let image = photon_map(&scene, &settings, size);
        let seconds = started.elapsed().as_secs_f64();
        let ours = face_interior_means(&keys, size, &image.pixels, n);
        let mut worst: f64 = 0.0;
        for (i, object) in scene.objects.iter().enumerate() {
            let (a, b) = (ours[i], reference[i]);
            let wall = matches!(object.mesh, MeshSource::Plane { .. });
            if b.max_element() <= 0.0 || object.material.emissive != Vec3::ZERO {
                continue;
            }
            let off = (a - b).abs().max_element() / b.max_element();
            eprintln!(
                "  {photons} photons, {}: photon {a:.4}, path {b:.4}, {:.2} %",
                object.name,
                off * 100.0
            );
            // The blocks are reported, not judged: their dim faces fill few
            // pixels, and both images' noise is a large share of them.
            if wall {
                worst = worst.max(off);
            }
        }
        eprintln!(
            "Cornell box, {photons} photons: worst wall {:.2} % in {seconds:.2} s",
            worst * 100.0
        );
        errors.push(worst);
    }
    assert!(
        errors[2] < errors[0],
        "the error does not fall with photons: {errors:?}"
    );
    assert!(
        errors[2] <= 0.03,
        "a wall is {:.1} % off",
        errors[2] * 100.0
    );
}

/// Per face of the Cornell box (its triangles in pairs) that fills at
/// least 20 interior pixels at `size`, emitters and the light's glare left
/// out: a key per pixel, and the face's mean in the path-traced reference.
struct CornellFaces {
    size: (u32, u32),
    keys: Vec<Option<(usize, [i64; 3])>>,
    truth: Vec<Option<f64>>,
}

impl CornellFaces {
    fn new(scene: &Scene, size: (u32, u32)) -> Self {
        let reference = path_trace(
            scene,
            pathtrace::Settings {
                samples: 1024,
                ..pathtrace::Settings::default()
            },
            size,
        );
        let first = shadelab::reference::render(scene, &common::meshes(scene), 0.0, size.0, size.1)
            .expect("reference");
        let keys: Vec<_> = (first.object_ids.iter().zip(&first.triangle_ids))
            .map(|(&object, &t)| (object != u32::MAX).then_some((t as usize / 2, [0i64; 3])))
            .collect();
        let faces = keys.iter().flatten().map(|k| k.0 + 1).max().unwrap_or(0);
        // Interior pixels per face.
        let mut interior = vec![0usize; faces];
        for (face, _) in interior_keys(&keys, size).into_iter().flatten() {
            interior[face] += 1;
        }
        let truth = face_interior_means(&keys, size, &reference.pixels, faces);
        let truth = (0..faces)
            .map(|f| {
                let t = truth[f];
                // The light quad and its glare on the ceiling are no face's light.
                (interior[f] >= 20 && t.max_element() > 0.0 && t.max_element() < 2.0)
                    .then(|| t.element_sum())
            })
            .collect();
        Self { size, keys, truth }
    }

    /// The largest relative difference of a face's mean in `image` from
    /// the reference's, and how many faces there are.
    fn worst(&self, image: &Image) -> (f64, usize) {
        let ours = face_interior_means(&self.keys, self.size, &image.pixels, self.truth.len());
        let faces: Vec<_> = (self.truth.iter().zip(&ours))
            .filter_map(|(truth, ours)| truth.map(|t| ours.element_sum() / t - 1.0))
            .collect();
        eprintln!("  faces off by {faces:.3?}");
        (
            faces.iter().map(|d| d.abs()).fold(0.0, f64::max),
            faces.len(),
        )
    }
}

/// The default settings put every face of the Cornell box within 5 % of
/// path tracing; without final gather (the global map read at the camera's
/// hits) a block's face is further off, which is why the default gathers.
#[test]
fn with_the_default_settings_every_cornell_face_is_within_5_percent_of_path_tracing() {
    let scene = builtin("Cornell box");
    let size = (96, 96);
    let faces = CornellFaces::new(&scene, size);
    let worst = |settings: &Settings| {
        let (worst, count) = faces.worst(&photon_map(&scene, settings, size));
        assert!(count >= 8, "{count} faces");
        worst
    };
    let defaults = worst(&Settings::default());
    let at_the_hit = worst(&Settings {
        final_gather: 0,
        ..Settings::default()
    });
    eprintln!(
        "worst face: {:.1} % by default, {:.1} % without final gather",
        defaults * 100.0,
        at_the_hit * 100.0
    );
    assert!(defaults <= 0.05, "a face is {:.1} % off", defaults * 100.0);
    assert!(at_the_hit > 0.05, "without final gather {at_the_hit}");
}

#[test]
fn the_same_seed_gives_the_same_image_bit_for_bit_on_one_and_two_threads() {
    let mut scene = builtin("Cornell box with spheres");
    scene.lights = vec![Light::point(Vec3::new(0.2, 0.4, 0.2), Vec3::splat(0.2))];
    let settings = Settings {
        photons: 20_000,
        final_gather: 2,
        samples: 2,
        seed: 7,
        ..Settings::default()
    };
    let on = |threads| on_threads(threads, || photon_map(&scene, &settings, (24, 18)));
    let (one, two) = (on(1), on(2));
    assert_eq!(bits(&one.pixels), bits(&two.pixels));
    let maps = PhotonMaps::build(
        &scene,
        &common::meshes(&scene),
        0.0,
        &settings,
        &Progress::default(),
    )
    .expect("photon maps")
    .expect("not cancelled");
    assert!(maps.len_caustic() > 0, "no caustic photons");
    // The maps depend on the photons, depth and seed alone.
    let other = Settings {
        k: 20,
        samples: 1,
        ..settings
    };
    assert_eq!(other.maps_key(), settings.maps_key());
    assert_ne!(
        Settings {
            seed: 8,
            ..settings
        }
        .maps_key(),
        settings.maps_key()
    );
    let reseeded = photon_map(
        &scene,
        &Settings {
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
    // Object 1 glows too, after each edit.
    let mut cases = extreme_materials();
    for (_, scene) in &mut cases {
        scene.objects[1].material.emissive = Vec3::splat(0.5);
    }
    cases.push((
        "lights on surfaces",
        Scene {
            lights: vec![
                Light::point(Vec3::new(2.0, 0.0, 0.0), Vec3::ONE),
                Light::point(Vec3::new(0.0, 1.0, 0.0), Vec3::ONE),
                Light::directional(Vec3::new(0.3, -1.0, 0.2), Vec3::ONE),
            ],
            ..Scene::default()
        },
    ));
    cases.push(("no lights", {
        let mut scene = Scene::default();
        scene.lights.clear();
        scene
    }));
    for (name, scene) in cases {
        for final_gather in [0, 2] {
            let settings = Settings {
                photons: 5_000,
                final_gather,
                max_radius: 0.2,
                ..Settings::default()
            };
            let image = photon_map(&scene, &settings, (16, 12));
            for c in &image.pixels {
                assert!(
                    c.is_finite() && c.min_element() >= 0.0,
                    "{name}, final gather {final_gather}: {c}"
                );
            }
        }
    }
}

#[test]
fn bad_settings_are_said_in_words() {
    let scene = Scene::default();
    let meshes = common::meshes(&scene);
    let base = Settings::default();
    for (settings, words) in [
        (Settings { photons: 0, ..base }, "photon count"),
        (
            Settings {
                photons: photon::MAX_PHOTONS + 1,
                ..base
            },
            "photon count",
        ),
        (Settings { k: 1, ..base }, "nearest photons"),
        (
            Settings {
                k: photon::MAX_K + 1,
                ..base
            },
            "nearest photons",
        ),
        (
            Settings {
                max_radius: f32::NAN,
                ..base
            },
            "maximum radius",
        ),
        (
            Settings {
                max_radius: -1.0,
                ..base
            },
            "maximum radius",
        ),
        (
            Settings {
                final_gather: photon::MAX_FINAL_GATHER + 1,
                ..base
            },
            "final gather",
        ),
        (
            Settings {
                depth: photon::MAX_DEPTH + 1,
                ..base
            },
            "depth limit",
        ),
        (Settings { samples: 0, ..base }, "samples per pixel"),
    ] {
        let error = photon::render(
            &scene,
            &meshes,
            0.0,
            &settings,
            (4, 4),
            &Progress::default(),
        )
        .expect_err("refused");
        assert!(error.to_string().contains(words), "{error}");
        let error = PhotonMaps::build(&scene, &meshes, 0.0, &settings, &Progress::default())
            .err()
            .expect("refused");
        assert!(error.to_string().contains(words), "{error}");
    }
}

/// The distance from `p` to the triangle `[a, b, c]` (Ericson, Real-Time
/// Collision Detection, 5.1.5).
fn distance_to_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).length();
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).length()
}

#[test]
fn every_photon_lies_on_a_surface() {
    let scene = builtin("Cornell box with spheres");
    let meshes = common::meshes(&scene);
    let settings = Settings {
        photons: 20_000,
        ..Settings::default()
    };
    let maps = PhotonMaps::build(&scene, &meshes, 0.0, &settings, &Progress::default())
        .expect("maps")
        .expect("not cancelled");
    let triangles: Vec<[Vec3; 3]> = (scene.objects.iter().zip(&meshes.0))
        .flat_map(|(object, mesh)| {
            let m = object.transform.world_from_local();
            (mesh.triangles.iter())
                .map(move |t| t.map(|i| m.transform_point3(mesh.positions[i as usize])))
        })
        .collect();
    // The ceiling light stores nothing in front of it and the box holds
    // every photon: about two stores a photon (walls of albedo 0.7).
    assert!(
        maps.len_global() > 20_000,
        "{} global photons",
        maps.len_global()
    );
    assert!(
        maps.len_caustic() > 100,
        "{} caustic photons",
        maps.len_caustic()
    );
    let mut power = DVec3::ZERO;
    for (p, c) in maps.global_positions().chain(maps.caustic_positions()) {
        let d = (triangles.iter())
            .map(|&t| distance_to_triangle(p, t))
            .fold(f32::INFINITY, f32::min);
        assert!(d <= 1e-5, "a photon at {p} is {d} m from every triangle");
        assert!(c.is_finite() && c.min_element() >= 0.0, "power {c}");
        power += c.as_dvec3();
    }
    assert!(power.min_element() > 0.0);
}

/// The photons of each kind of delta light carry its power: in a closed
/// grey box (and, for a directional light, on the lecture's plane and
/// cube), where the delta light's indirect light is all the photons add,
/// the image's mean equals the path tracer's.
#[test]
fn delta_lights_send_photons_of_their_power() {
    let boxed = |light: Light| Scene {
        lights: vec![light],
        ..inward_box(lambertian(0.7, 0.0))
    };
    let inverse_square = Light {
        kc: 0.0,
        kq: 1.0,
        ..Light::point(Vec3::new(0.3, 0.4, -0.2), Vec3::ONE)
    };
    let mut open = Scene {
        lights: vec![Light::directional(Vec3::new(0.4, -1.0, 0.3), Vec3::ONE)],
        ..Scene::default()
    };
    for object in &mut open.objects {
        object.material = lambertian(0.7, 0.0);
    }
    let cases = [
        (
            "point, att 1",
            boxed(Light::point(Vec3::new(0.3, 0.4, -0.2), Vec3::ONE)),
        ),
        ("point, att 1 / d²", boxed(inverse_square)),
        (
            "spot",
            boxed(Light::spot(
                Vec3::new(0.0, 0.8, 0.0),
                Vec3::new(0.2, -1.0, 0.0),
                20.0,
                40.0,
                Vec3::ONE,
            )),
        ),
        ("directional", open),
    ];
    for (name, scene) in cases {
        let size = (16, 16);
        let traced = path_trace(
            &scene,
            pathtrace::Settings {
                samples: 512,
                ..pathtrace::Settings::default()
            },
            size,
        );
        let path = mean(&traced.pixels);
        let settings = Settings {
            photons: 200_000,
            samples: 4,
            ..Settings::default()
        };
        let ours = mean(&photon_map(&scene, &settings, size).pixels);
        eprintln!("{name}: photon mapping {ours:.4}, path tracing {path:.4}");
        assert!(
            (ours - path).abs() <= 0.03 * path,
            "{name}: photon mapping {ours}, path tracing {path}"
        );
    }
}
