//! Whitted ray tracing (SPEC.md 8.3) against the local model and against
//! what geometry and optics say.

mod common;

use glam::{DVec3, Vec3, Vec4};
use shadelab::global::brdf::refract;
use shadelab::global::image::Image;
use shadelab::global::raytrace::{self, RaytraceError, Settings};
use shadelab::jobs::Progress;
use shadelab::reference;
use shadelab::scene::subject::{Subject, set_subject};
use shadelab::scene::{
    Light, Material, MeshSource, Object, Scene, ShadingMode, SpecularModel, Transform,
};

/// The objects a ray-traced image keeps (Whitted always keeps them).
fn ids_of(image: &Image) -> &[u32] {
    image
        .object_ids
        .as_deref()
        .expect("a ray-traced image keeps its objects")
}

fn trace(scene: &Scene, settings: Settings, (w, h): (u32, u32)) -> Image {
    raytrace::render(
        scene,
        &common::meshes(scene),
        0.0,
        settings,
        (w, h),
        &Progress::default(),
    )
    .expect("ray trace")
    .expect("not cancelled")
}

/// The largest channel difference between the ray tracer's display image
/// and the CPU reference's.
fn difference_from_reference(scene: &Scene, time: f32, (w, h): (u32, u32)) -> f64 {
    let meshes = common::meshes(scene);
    let traced = raytrace::render(
        scene,
        &meshes,
        time,
        Settings::default(),
        (w, h),
        &Progress::default(),
    )
    .expect("ray trace")
    .expect("not cancelled");
    let local = reference::render(scene, &meshes, time, w, h).expect("reference");
    (traced.encoded(scene.encoding).iter().zip(&local.pixels))
        .map(|(a, b)| (*a - *b).abs().max_element())
        .fold(0.0, f64::max)
}

fn object(name: &str, mesh: MeshSource, transform: Transform, material: Material) -> Object {
    Object {
        name: name.into(),
        mesh,
        transform,
        material,
    }
}

fn plane() -> MeshSource {
    MeshSource::Plane {
        size: 12.0,
        tessellation: 4,
    }
}

/// Absorbs and emits nothing, reflects nothing diffusely: only `Km`/`Kt` act.
fn black() -> Material {
    Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        ..Material::default()
    }
}

/// The pixel whose center sees the world point `p` (to the nearest pixel).
fn pixel_of(scene: &Scene, (w, h): (u32, u32), p: Vec3) -> (u32, u32) {
    let clip = scene.camera.clip_from_world(w as f32 / h as f32) * Vec4::from((p, 1.0));
    let ndc = clip.truncate() / clip.w;
    (
        ((ndc.x + 1.0) / 2.0 * w as f32) as u32,
        ((1.0 - ndc.y) / 2.0 * h as f32) as u32,
    )
}

#[test]
fn without_occluders_mirrors_or_glass_it_is_the_local_phong_image() {
    // The default scene has an occluder: the cube shadows the plane, which
    // the local model does not see.
    let mut default = Scene {
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    let shadowed = difference_from_reference(&default, 0.0, (96, 72));
    assert!(
        shadowed > 0.05,
        "no shadow on the default scene: {shadowed}"
    );

    // Without the plane nothing occludes: the cube alone, and the sphere.
    default.objects.remove(0);
    let mut sphere = Scene {
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    set_subject(&mut sphere, &Subject::Sphere);
    sphere.objects.remove(0);
    let mut phong_lobe = sphere.clone();
    phong_lobe.specular_model = SpecularModel::Phong;
    for (name, scene) in [
        ("cube", &default),
        ("sphere", &sphere),
        ("sphere, Phong lobe", &phong_lobe),
    ] {
        for time in [0.0, 2.5] {
            let d = difference_from_reference(scene, time, (96, 72));
            assert!(d <= 1e-6, "{name} at t = {time}: {d:e} from the reference");
        }
    }
}

#[test]
fn a_wall_shadows_what_the_local_model_lights() {
    let mut light = Light::point(Vec3::new(-2.0, 1.0, 0.0), Vec3::ONE);
    light.ambient = Vec3::ZERO;
    let scene = Scene {
        objects: vec![
            object("floor", plane(), Transform::default(), Material::default()),
            object(
                "wall",
                MeshSource::Cube { tessellation: 1 },
                Transform {
                    translation: Vec3::new(0.0, 1.0, 0.0),
                    scale: Vec3::new(0.1, 2.0, 4.0),
                    ..Transform::default()
                },
                Material::default(),
            ),
        ],
        lights: vec![light],
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    let size = (160, 120);
    let traced = trace(&scene, Settings::default(), size);
    let local =
        reference::render(&scene, &common::meshes(&scene), 0.0, size.0, size.1).expect("reference");
    // Behind the wall: dark in the ray tracer (no ambient, no emission),
    // lit in the local model.
    let (x, y) = pixel_of(&scene, size, Vec3::new(1.5, 0.0, 0.0));
    assert_eq!(traced.object_id(x, y), Some(0), "the floor at ({x}, {y})");
    assert_eq!(traced.pixel(x, y), DVec3::ZERO);
    assert!(
        local.pixel(x, y).min_element() > 0.05,
        "{}",
        local.pixel(x, y)
    );
    // On the light's side, beyond the wall's end: lit in both, alike.
    let (x, y) = pixel_of(&scene, size, Vec3::new(-1.5, 0.0, 3.0));
    assert_eq!(traced.object_id(x, y), Some(0), "the floor at ({x}, {y})");
    let lit = traced.encoded(scene.encoding)[(y * size.0 + x) as usize];
    assert!(lit.min_element() > 0.05, "{lit}");
    assert!((lit - local.pixel(x, y)).abs().max_element() < 1e-6);
}

/// The first `t > 0` where `origin + t dir` meets the box, if any.
fn box_hit(min: DVec3, max: DVec3, origin: DVec3, dir: DVec3) -> Option<f64> {
    let inv = dir.recip();
    let (t0, t1) = ((min - origin) * inv, (max - origin) * inv);
    let near = t0.min(t1).max_element().max(0.0);
    let far = t0.max(t1).min_element();
    (near <= far).then_some(near)
}

#[test]
fn a_mirror_shows_what_geometry_says_it_reflects() {
    // A red emissive cube floating above a mirror floor, no lights, a black
    // background: a floor pixel is red exactly where its mirrored ray meets
    // the cube.
    let red = Vec3::new(1.0, 0.0, 0.0);
    let scene = Scene {
        objects: vec![
            object(
                "mirror",
                plane(),
                Transform::default(),
                Material {
                    mirror: Vec3::ONE,
                    ..black()
                },
            ),
            object(
                "lamp",
                MeshSource::Cube { tessellation: 2 },
                Transform::at(Vec3::new(0.0, 1.5, 0.0)),
                Material {
                    emissive: red,
                    ..black()
                },
            ),
        ],
        lights: Vec::new(),
        shading: ShadingMode::Phong,
        background: Vec3::ZERO,
        ..Scene::default()
    };
    let size = (120, 90);
    let traced = trace(&scene, Settings::default(), size);
    let rays = shadelab::geometry::PixelRays::new(&scene.camera, size.0, size.1);
    let (cube_min, cube_max) = (DVec3::new(-0.5, 1.0, -0.5), DVec3::new(0.5, 2.0, 0.5));
    let margin = DVec3::splat(0.02);
    let (mut red_pixels, mut black_pixels) = (0, 0);
    for y in 0..size.1 {
        for x in 0..size.0 {
            let (origin, dir) = rays.ray(x, y);
            let t = -origin.y / dir.y;
            let p = origin + t * dir;
            if !(dir.y < 0.0 && t > 0.0 && p.x.abs() < 5.9 && p.z.abs() < 5.9)
                || box_hit(cube_min - margin, cube_max + margin, origin, dir).is_some()
            {
                continue;
            }
            let mirrored = DVec3::new(dir.x, -dir.y, dir.z);
            let got = traced.pixel(x, y);
            if box_hit(cube_min + margin, cube_max - margin, p, mirrored).is_some() {
                assert!((got - red.as_dvec3()).length() < 1e-9, "({x}, {y}): {got}");
                red_pixels += 1;
            } else if box_hit(cube_min - margin, cube_max + margin, p, mirrored).is_none() {
                assert_eq!(got, DVec3::ZERO, "({x}, {y})");
                black_pixels += 1;
            }
        }
    }
    assert!(
        red_pixels > 100 && black_pixels > 1000,
        "{red_pixels} {black_pixels}"
    );
}

/// A lit back wall and, between it and the camera, a sphere of glass with
/// transmission `kt` and index `ior`; the light between sphere and wall, so
/// that no shadow ray crosses the glass.
fn glass_scene(kt: f32, ior: f32) -> Scene {
    let mut light = Light::point(Vec3::new(0.0, 1.0, -1.2), Vec3::ONE);
    light.ambient = Vec3::splat(0.1);
    let mut scene = Scene {
        objects: vec![
            object(
                "wall",
                MeshSource::Sphere { tessellation: 24 },
                Transform {
                    translation: Vec3::new(0.0, 1.0, -40.0),
                    scale: Vec3::splat(38.0),
                    ..Transform::default()
                },
                Material {
                    emissive: Vec3::new(0.0, 0.05, 0.1),
                    ..Material::default()
                },
            ),
            object(
                "glass",
                MeshSource::Sphere { tessellation: 24 },
                Transform {
                    translation: Vec3::new(0.0, 0.8, 0.0),
                    scale: Vec3::splat(0.6),
                    ..Transform::default()
                },
                Material {
                    transmission: Vec3::splat(kt),
                    ior,
                    ..black()
                },
            ),
        ],
        lights: vec![light],
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    scene.camera.yaw_deg = 0.0;
    scene.camera.pitch_deg = 0.0;
    scene
}

#[test]
fn glass_of_index_one_is_invisible_but_for_its_transmission() {
    let size = (80, 60);
    let mut without = glass_scene(1.0, 1.0);
    without.objects.remove(1);
    let behind = trace(&without, Settings::default(), size);
    for kt in [1.0f32, 0.5] {
        let traced = trace(&glass_scene(kt, 1.0), Settings::default(), size);
        let mut through = 0;
        for (i, (&got, &id)) in traced.pixels.iter().zip(ids_of(&traced)).enumerate() {
            // Two surfaces crossed (in and out), each passing Kt.
            let weight = if id == 1 { f64::from(kt * kt) } else { 1.0 };
            through += usize::from(id == 1);
            let expected = behind.pixels[i] * weight;
            assert!(
                (got - expected).abs().max_element() < 1e-6,
                "Kt {kt}, pixel {i}: {got} not {expected}"
            );
        }
        assert!(through > 50, "{through} pixels through the glass");
    }
    // Glass that refracts is not invisible: the test can tell.
    let bent = trace(&glass_scene(1.0, 1.5), Settings::default(), size);
    let moved = (bent.pixels.iter().zip(&behind.pixels))
        .filter(|(a, b)| (**a - **b).abs().max_element() > 1e-3)
        .count();
    assert!(moved > 50, "{moved}");
}

#[test]
fn snell_bends_and_total_internal_reflection_starts_at_the_critical_angle() {
    let ior: f64 = 1.5;
    let critical = (1.0 / ior).asin();
    let n = DVec3::Y;
    let from_inside = |angle: f64| DVec3::new(angle.sin(), -angle.cos(), 0.0);
    // Leaving the glass (eta = ior): bent away from the normal below the
    // critical angle, Snell's sines in ratio, and reflected past it.
    for angle in [0.0, 0.3, critical - 1e-3] {
        let t = refract(from_inside(angle), n, ior).expect("refracted below the critical angle");
        assert!((t.length() - 1.0).abs() < 1e-12);
        assert!((t.x - ior * angle.sin()).abs() < 1e-12, "{t}");
        assert!(t.y < 0.0);
    }
    for angle in [critical + 1e-3, 1.0, 1.5] {
        assert_eq!(refract(from_inside(angle), n, ior), None, "{angle}");
    }
    // Entering (eta = 1 / ior) never reflects totally.
    assert!(refract(from_inside(1.55), n, 1.0 / ior).is_some());

    // In an image: a camera inside a block of glass looks out through its
    // top face. Near the zenith it sees the emissive sky above; tilted past
    // the critical angle it sees only the block's reflections of itself
    // (the block's other faces and an absorbing floor: black).
    let sky = Vec3::new(0.2, 0.4, 1.0);
    let mut scene = Scene {
        objects: vec![
            object(
                "glass",
                MeshSource::Cube { tessellation: 1 },
                Transform {
                    scale: Vec3::new(40.0, 2.0, 40.0),
                    ..Transform::default()
                },
                Material {
                    transmission: Vec3::ONE,
                    ior: ior as f32,
                    ..black()
                },
            ),
            object(
                "sky",
                plane(),
                Transform {
                    translation: Vec3::new(0.0, 3.0, 0.0),
                    rotation_deg: Vec3::new(180.0, 0.0, 0.0),
                    scale: Vec3::splat(20.0),
                },
                Material {
                    emissive: sky,
                    ..black()
                },
            ),
        ],
        lights: Vec::new(),
        shading: ShadingMode::Phong,
        background: Vec3::ZERO,
        ..Scene::default()
    };
    scene.camera.target = Vec3::ZERO;
    scene.camera.distance = 1e-3;
    scene.camera.near = 1e-4;
    scene.camera.fov_y_deg = 10.0;
    let look = |scene: &mut Scene, tilt_deg: f64| {
        // Looking up at `tilt` from the zenith: the camera sits below the
        // target, `pitch` below the horizontal.
        scene.camera.pitch_deg = -(90.0 - tilt_deg) as f32;
        let image = trace(scene, Settings::default(), (9, 9));
        image.pixel(4, 4)
    };
    let below = look(&mut scene, critical.to_degrees() - 8.0);
    assert!(
        (below - sky.as_dvec3()).abs().max_element() < 1e-9,
        "{below}"
    );
    let past = look(&mut scene, critical.to_degrees() + 8.0);
    assert_eq!(past, DVec3::ZERO);
}

#[test]
fn depth_zero_and_five_differ_only_on_mirrors_and_glass() {
    let mut scene = Scene {
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    scene.objects[1].material.mirror = Vec3::splat(0.5);
    let size = (96, 72);
    let shallow = trace(
        &scene,
        Settings {
            depth: 0,
            ..Settings::default()
        },
        size,
    );
    let deep = trace(&scene, Settings::default(), size);
    let mut differing = 0;
    for (i, (a, b)) in shallow.pixels.iter().zip(&deep.pixels).enumerate() {
        if a != b {
            differing += 1;
            assert_eq!(ids_of(&deep)[i], 1, "pixel {i} is not on the mirror cube");
        }
    }
    assert!(differing > 100, "{differing}");
    // Depth 0 ray traces the scene as if it had no mirror.
    let mut plain = scene.clone();
    plain.objects[1].material.mirror = Vec3::ZERO;
    assert_eq!(trace(&plain, Settings::default(), size), shallow);
}

#[test]
fn the_same_seed_gives_the_same_image_on_any_thread_count() {
    let mut scene = Scene {
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    scene.objects[1].material.mirror = Vec3::splat(0.3);
    scene.objects[1].material.transmission = Vec3::splat(0.3);
    let settings = Settings {
        samples: 4,
        seed: 11,
        ..Settings::default()
    };
    let on = |threads: usize, settings: Settings| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool")
            .install(|| trace(&scene, settings, (48, 36)))
    };
    let one = on(1, settings);
    assert_eq!(one, on(2, settings));
    assert_ne!(
        one,
        on(
            2,
            Settings {
                seed: 12,
                ..settings
            }
        )
    );
}

#[test]
fn extreme_scenes_give_finite_non_negative_radiance() {
    let mut scenes = Vec::new();
    let base = Scene {
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    for (km, kt, ior) in [
        (1.0, 1.0, 10.0),
        (1.0, 1.0, 0.1),
        (0.0, 1.0, 1.0),
        (1.0, 0.0, 1.5),
    ] {
        let mut scene = base.clone();
        for o in &mut scene.objects {
            o.material.mirror = Vec3::splat(km);
            o.material.transmission = Vec3::splat(kt);
            o.material.ior = ior;
            o.material.shininess = 1e4;
        }
        scenes.push(scene);
    }
    let mut lamp_on_surface = base.clone();
    lamp_on_surface.lights[0].orbit = None;
    lamp_on_surface.lights[0].kind = shadelab::scene::LightKind::Point {
        position: Vec3::new(0.0, 1.0, 0.0),
    };
    scenes.push(lamp_on_surface);
    let mut tiny = base.clone();
    for o in &mut tiny.objects {
        o.transform.scale *= 1e-4;
        o.material.mirror = Vec3::splat(0.9);
    }
    scenes.push(tiny);
    for (i, scene) in scenes.iter().enumerate() {
        let image = trace(
            scene,
            Settings {
                depth: raytrace::MAX_DEPTH,
                ..Settings::default()
            },
            (24, 18),
        );
        for c in &image.pixels {
            assert!(c.is_finite() && c.min_element() >= 0.0, "scene {i}: {c}");
        }
    }
}

#[test]
fn bad_settings_are_refused_in_words() {
    let scene = Scene::default();
    let meshes = common::meshes(&scene);
    let run =
        |settings| raytrace::render(&scene, &meshes, 0.0, settings, (8, 8), &Progress::default());
    let depth = run(Settings {
        depth: raytrace::MAX_DEPTH + 1,
        ..Settings::default()
    });
    assert!(matches!(depth, Err(RaytraceError::Depth(_))));
    let samples = run(Settings {
        samples: 0,
        ..Settings::default()
    });
    let message = samples.expect_err("0 samples").to_string();
    assert!(message.contains("samples per pixel"), "{message}");
}

/// SPEC.md 8.3: the area lights light a ray-traced image too, by shadow
/// rays to points on them. On the Cornell box (Lambertian, no ambient, lit
/// by its emitting quad alone) that is path tracing's emission and direct
/// light, depth 0: per object, the two agree within their noise, and the
/// walls are lit (with no area light samples only the quad shows).
#[test]
fn area_lights_give_path_tracings_direct_light() {
    let scene = common::global::builtin("Cornell box");
    let size = (48, 48);
    let traced = trace(
        &scene,
        Settings {
            samples: 64,
            light_samples: 16,
            ..Settings::default()
        },
        size,
    );
    let path = common::global::path_trace(
        &scene,
        shadelab::global::pathtrace::Settings {
            samples: 1024,
            depth: 0,
            ..Default::default()
        },
        size,
    );
    let unlit = trace(
        &scene,
        Settings {
            light_samples: 0,
            ..Settings::default()
        },
        size,
    );
    // Both spread their samples uniformly over each pixel, so a pixel has
    // the same expectation in both. Pixels next to another object are left
    // out: there an edge (the light's most) makes the jitter's noise.
    let (w, h) = size;
    let ids = ids_of(&unlit);
    let interior = |i: usize| {
        let (x, y) = ((i as u32 % w) as i64, (i as u32 / w) as i64);
        (x > 0 && y > 0 && x + 1 < i64::from(w) && y + 1 < i64::from(h))
            && (-1..=1).all(|dy| {
                (-1..=1).all(|dx| ids[((y + dy) * i64::from(w) + x + dx) as usize] == ids[i])
            })
    };
    let mut lit_walls = 0;
    for (object, what) in scene.objects.iter().enumerate() {
        let pixels: Vec<usize> = (0..ids.len())
            .filter(|&i| ids[i] == object as u32 && interior(i))
            .collect();
        let mean = |image: &[DVec3]| {
            pixels.iter().map(|&i| image[i]).sum::<DVec3>() / pixels.len().max(1) as f64
        };
        let (ours, theirs, dark) = (
            mean(&traced.pixels),
            mean(&path.pixels),
            mean(&unlit.pixels),
        );
        // The path tracer's standard error of that mean.
        let error =
            mean(&path.variances).max_element().sqrt() / (pixels.len().max(1) as f64).sqrt();
        eprintln!(
            "{}: {} pixels, ray {ours:.5}, path {theirs:.5} ± {error:.6}, no area light {dark:.4}",
            what.name,
            pixels.len()
        );
        if theirs.max_element() <= 0.0 {
            continue;
        }
        let off = (ours - theirs).abs().max_element();
        assert!(
            off < 0.01 * theirs.max_element() + 5.0 * error,
            "{}: {ours} against {theirs} ± {error}",
            what.name
        );
        if what.material.emissive == Vec3::ZERO {
            assert_eq!(dark, DVec3::ZERO, "{}", what.name);
            lit_walls += 1;
        }
    }
    assert!(lit_walls >= 5, "{lit_walls} lit objects");
}
