//! Specialised pipelines and light culling change no pixel: they equal the
//! generic path within 1/255; the variant cache builds each pipeline once;
//! culled lights are absent from the upload and could not have been seen.

mod common;

use common::{meshes, vulkan_renderer};
use glam::Vec3;
use shadelab::render::{RenderOptions, Renderer, TargetFormat};
use shadelab::scene::{
    Camera, Light, Material, MeshSource, Object, Scene, ShadingMode, SpecularModel, Transform,
};

const SIZE: u32 = 128;
const GENERIC: RenderOptions = RenderOptions {
    specialize: false,
    cull_lights: false,
};

fn render(renderer: &mut Renderer, scene: &Scene, options: RenderOptions) -> Vec<glam::Vec4> {
    renderer.options = options;
    let target = renderer
        .create_target(SIZE, SIZE, TargetFormat::Rgba32Float)
        .expect("float target");
    renderer
        .render(scene, &meshes(scene), 0.0, &target)
        .expect("render");
    renderer.read_rgba32f(&target).expect("readback")
}

/// A sphere on a matte plane with 16 lights of mixed kinds: 4 near it (point,
/// spot, directional, and a point light without attenuation), 12 far away
/// with quadratic attenuation, of which some are spots aimed away.
fn sixteen_lights() -> Scene {
    let mut scene = Scene::default();
    scene.objects[0].material.specular = Vec3::ZERO;
    scene.objects[1] = Object {
        name: "sphere".into(),
        mesh: MeshSource::Sphere { tessellation: 24 },
        transform: Transform::at(Vec3::Y),
        material: Material {
            specular: Vec3::splat(0.8),
            shininess: 40.0,
            ..Material::default()
        },
    };
    let mut near_point = Light::point(Vec3::new(2.0, 3.0, 2.0), Vec3::new(1.0, 0.8, 0.6));
    near_point.kq = 0.05;
    near_point.ambient = Vec3::splat(0.03);
    let mut spot = Light::spot(
        Vec3::new(-1.5, 4.0, 1.0),
        Vec3::new(1.5, -3.0, -1.0),
        10.0,
        25.0,
        Vec3::ONE,
    );
    spot.kl = 0.1;
    let sun = Light::directional(Vec3::new(-0.3, -1.0, -0.5), Vec3::splat(0.3));
    let plain = Light::point(Vec3::new(0.0, 5.0, -3.0), Vec3::splat(0.2));
    let mut lights = vec![near_point, spot, sun, plain];
    for i in 0..12 {
        let angle = i as f32 / 12.0 * std::f32::consts::TAU;
        let position = Vec3::new(angle.cos(), 0.3, angle.sin()) * 2000.0;
        let mut far = if i % 3 == 0 {
            Light::spot(position, position, 5.0, 10.0, Vec3::ONE)
        } else {
            Light::point(position, Vec3::splat(0.8))
        };
        far.kq = 1.0;
        far.ambient = Vec3::splat(0.01);
        lights.push(far);
    }
    scene.lights = lights;
    scene.camera = Camera {
        target: Vec3::new(0.0, 0.8, 0.0),
        distance: 5.0,
        ..Camera::default()
    };
    scene
}

/// Diffuse only (Ks = 0) under point lights without attenuation.
fn matte() -> Scene {
    let mut scene = Scene::default();
    for object in &mut scene.objects {
        object.material.specular = Vec3::ZERO;
    }
    for light in &mut scene.lights {
        (light.kc, light.kl, light.kq) = (1.0, 0.0, 0.0);
    }
    scene
}

fn directional_only() -> Scene {
    Scene {
        lights: vec![
            Light::directional(Vec3::new(-1.0, -1.0, -0.2), Vec3::new(0.9, 0.8, 0.7)),
            Light::directional(Vec3::new(1.0, -0.5, 0.5), Vec3::new(0.2, 0.3, 0.6)),
        ],
        ..Scene::default()
    }
}

#[test]
fn specialised_and_culled_renders_equal_the_generic_path() {
    let mut renderer = vulkan_renderer();
    let scenes = [
        ("default", Scene::default()),
        ("sixteen lights", sixteen_lights()),
        ("matte", matte()),
        ("directional only", directional_only()),
    ];
    let mut cases = 0;
    for (name, base) in &scenes {
        for shading in ShadingMode::ALL {
            for specular_model in [SpecularModel::BlinnPhong, SpecularModel::Phong] {
                let scene = Scene {
                    shading,
                    specular_model,
                    ..base.clone()
                };
                let generic = render(&mut renderer, &scene, GENERIC);
                for options in [
                    RenderOptions::default(),
                    RenderOptions {
                        specialize: true,
                        cull_lights: false,
                    },
                    RenderOptions {
                        specialize: false,
                        cull_lights: true,
                    },
                ] {
                    let fast = render(&mut renderer, &scene, options);
                    let worst = generic
                        .iter()
                        .zip(&fast)
                        .map(|(a, b)| (*a - *b).abs().max_element())
                        .fold(0.0f32, f32::max);
                    assert!(
                        worst <= 1.0 / 255.0,
                        "{name} {shading:?} {specular_model:?} {options:?}: a pixel is off by {worst}"
                    );
                    cases += 1;
                }
            }
        }
    }
    println!("{cases} specialised or culled renders equal the generic path");
}

#[test]
fn an_identical_scene_builds_no_new_pipeline() {
    let mut renderer = vulkan_renderer();
    let scene = sixteen_lights();
    render(&mut renderer, &scene, RenderOptions::default());
    let built = renderer.last_stats().pipelines_built;
    assert_eq!(
        built, 2,
        "the matte plane and the shiny sphere need a variant each"
    );
    // A second scene equal to the first, with its own meshes.
    render(&mut renderer, &scene.clone(), RenderOptions::default());
    assert_eq!(renderer.last_stats().pipelines_built, built);
    // Warming up builds the other shading modes now, and only once.
    let warmed = renderer.warm_up(&scene, &meshes(&scene), 0.0, TargetFormat::Rgba32Float);
    assert!(warmed > 0);
    assert_eq!(
        renderer.warm_up(&scene, &meshes(&scene), 0.0, TargetFormat::Rgba32Float),
        0
    );
    let phong = Scene {
        shading: ShadingMode::Phong,
        ..scene
    };
    let before = renderer.last_stats().pipelines_built;
    render(&mut renderer, &phong, RenderOptions::default());
    assert_eq!(renderer.last_stats().pipelines_built, before, "warmed up");
}

#[test]
fn culled_lights_are_not_uploaded_and_could_not_be_seen() {
    let mut renderer = vulkan_renderer();
    let scene = sixteen_lights();
    render(&mut renderer, &scene, RenderOptions::default());
    let stats = renderer.last_stats().clone();
    assert_eq!(stats.lights_uploaded, 4, "the 12 far lights reach nothing");
    assert_eq!(stats.lights_per_object, vec![4, 4]);
    render(&mut renderer, &scene, GENERIC);
    assert_eq!(renderer.last_stats().lights_uploaded, 16);
    assert_eq!(renderer.last_stats().lights_per_object, vec![16, 16]);

    // Each far light alone, unattenuated by culling, adds less than the
    // culling budget anywhere; each near one is kept, and visibly so.
    for (i, light) in scene.lights.iter().enumerate() {
        let mut alone = scene.clone();
        alone.lights = vec![Light {
            ambient: Vec3::ZERO,
            ..light.clone()
        }];
        alone.background = Vec3::ZERO;
        for object in &mut alone.objects {
            object.material.emissive = Vec3::ZERO;
        }
        let brightest = render(&mut renderer, &alone, GENERIC)
            .iter()
            .map(|p| p.truncate().max_element())
            .fold(0.0f32, f32::max);
        render(&mut renderer, &alone, RenderOptions::default());
        let kept = renderer.last_stats().lights_uploaded == 1;
        if i < 4 {
            assert!(
                kept && brightest > 0.05,
                "light {i} reaches the scene ({brightest})"
            );
        } else {
            assert!(!kept, "light {i} is culled");
            assert!(
                f64::from(brightest) < shadelab::render::lights::CULL_BUDGET,
                "light {i}: {brightest}"
            );
        }
    }
}

#[test]
fn unchanged_uniforms_are_not_written_again() {
    let mut renderer = vulkan_renderer();
    let scene = Scene::default();
    let meshes = meshes(&scene);
    let target = renderer
        .create_target(64, 64, TargetFormat::Rgba8)
        .expect("target");
    renderer
        .render(&scene, &meshes, 0.0, &target)
        .expect("render");
    assert!(renderer.last_stats().uniform_bytes_written > 0);
    renderer
        .render(&scene, &meshes, 0.0, &target)
        .expect("render");
    assert_eq!(
        renderer.last_stats().uniform_bytes_written,
        0,
        "nothing changed"
    );
    renderer
        .render(&scene, &meshes, 1.0, &target)
        .expect("render");
    let moved = renderer.last_stats().uniform_bytes_written;
    assert_eq!(
        moved,
        size_of::<shadelab::render::gpu_types::GpuFrame>(),
        "the lights moved: only the frame"
    );
}
