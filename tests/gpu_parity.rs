//! The GPU renderer agrees with the CPU reference (SPEC.md): at least 99.9%
//! of pixels within 2/255 per channel, and every other pixel on a triangle
//! edge or a silhouette.

mod common;

use common::{compare, cpu, gpu_rgba8, meshes, vulkan_renderer};
use glam::Vec3;
use shadelab::render::{Renderer, TargetFormat};
use shadelab::scene::{
    Camera, Light, Material, MeshSource, Object, Scene, ShadingMode, SpecularModel, Transform,
};

const SIZE: u32 = 256;
const TOLERANCE: u8 = 2;

/// A sphere on the plane under a spot light and a directional light.
fn sphere_on_the_plane() -> Scene {
    let mut scene = Scene::default();
    scene.objects[1] = Object {
        name: "sphere".into(),
        mesh: MeshSource::Sphere { tessellation: 24 },
        transform: Transform::at(Vec3::Y),
        material: Material {
            ambient: Vec3::new(0.1, 0.2, 0.5),
            diffuse: Vec3::new(0.2, 0.4, 0.9),
            specular: Vec3::splat(0.9),
            shininess: 64.0,
            ..Material::default()
        },
    };
    let mut spot = Light::spot(
        Vec3::new(1.5, 4.0, 1.5),
        Vec3::new(-1.0, -2.5, -1.0),
        12.0,
        24.0,
        Vec3::new(1.0, 0.9, 0.7),
    );
    spot.kl = 0.05;
    spot.kq = 0.01;
    spot.ambient = Vec3::splat(0.05);
    let mut sun = Light::directional(Vec3::new(-1.0, -1.0, -0.3), Vec3::new(0.3, 0.35, 0.5));
    sun.ambient = Vec3::splat(0.05);
    scene.lights = vec![spot, sun];
    scene.camera = Camera {
        target: Vec3::new(0.0, 0.8, 0.0),
        distance: 5.5,
        ..Camera::default()
    };
    scene
}

fn check_parity(renderer: &mut Renderer, name: &str, base: &Scene) {
    for shading in ShadingMode::ALL {
        for specular in [SpecularModel::BlinnPhong, SpecularModel::Phong] {
            let scene = Scene {
                shading,
                specular_model: specular,
                ..base.clone()
            };
            let gpu = gpu_rgba8(renderer, &scene, SIZE);
            let reference = cpu(&scene, SIZE);
            let c = compare(&gpu, &reference, TOLERANCE);
            let agreeing = 1.0 - c.mismatched as f64 / c.pixels as f64;
            println!(
                "{name} {shading:?} {specular:?}: {:.4}% within {TOLERANCE}/255, {} off (all on edges: {}), max diff {}",
                agreeing * 100.0,
                c.mismatched,
                c.mismatched_interior.is_empty(),
                c.max_difference
            );
            assert!(
                agreeing >= 0.999,
                "{name} {shading:?} {specular:?}: only {:.4}% of pixels agree",
                agreeing * 100.0
            );
            assert!(
                c.mismatched_interior.is_empty(),
                "{name} {shading:?} {specular:?}: pixels off inside triangles (x, y, gpu, cpu): {:?}",
                &c.mismatched_interior[..c.mismatched_interior.len().min(10)]
            );
        }
    }
}

#[test]
fn the_default_scene_matches_the_reference() {
    let mut renderer = vulkan_renderer();
    println!("adapter: {}", renderer.adapter_description());
    check_parity(&mut renderer, "default", &Scene::default());
}

#[test]
fn a_sphere_under_spot_and_directional_lights_matches_the_reference() {
    let mut renderer = vulkan_renderer();
    check_parity(&mut renderer, "sphere", &sphere_on_the_plane());
}

/// llvmpipe through OpenGL, where the machine has it (it cannot render float targets).
#[test]
fn opengl_matches_the_reference_when_present() {
    match Renderer::new_headless_on(wgpu::Backends::GL) {
        Ok(mut renderer) => {
            println!("GL adapter: {}", renderer.adapter_description());
            check_parity(&mut renderer, "default (GL)", &Scene::default());
        }
        Err(e) => println!("no OpenGL adapter, GL parity not run: {e}"),
    }
}

#[test]
fn float_readback_is_finite_everywhere() {
    let mut renderer = vulkan_renderer();
    for base in [Scene::default(), sphere_on_the_plane()] {
        for shading in ShadingMode::ALL {
            let scene = Scene {
                shading,
                ..base.clone()
            };
            let target = renderer
                .create_target(SIZE, SIZE, TargetFormat::Rgba32Float)
                .expect("float target on Vulkan");
            renderer
                .render(&scene, &meshes(&scene), 0.0, &target)
                .expect("render");
            let pixels = renderer.read_rgba32f(&target).expect("readback");
            assert_eq!(pixels.len(), (SIZE * SIZE) as usize);
            let bad = pixels
                .iter()
                .filter(|p| !p.is_finite() || p.min_element() < 0.0 || p.max_element() > 1.0)
                .count();
            assert_eq!(
                bad, 0,
                "{shading:?}: {bad} pixels non-finite or outside [0, 1]"
            );
        }
    }
}

#[test]
fn flat_shading_gives_each_triangle_one_color() {
    let mut renderer = vulkan_renderer();
    let scene = Scene {
        shading: ShadingMode::Flat,
        ..sphere_on_the_plane()
    };
    let gpu = gpu_rgba8(&mut renderer, &scene, SIZE);
    let reference = cpu(&scene, SIZE);
    let mut colors = std::collections::HashMap::new();
    let mut interior = 0;
    for (x, y, pixel) in gpu.enumerate_pixels() {
        let id = reference.triangle_id(x, y);
        if id == shadelab::geometry::BACKGROUND || reference.on_edge(x, y) {
            continue;
        }
        interior += 1;
        let first = *colors.entry(id).or_insert(pixel.0);
        assert_eq!(first, pixel.0, "triangle {id} has two colors (at {x},{y})");
    }
    assert!(
        colors.len() > 100 && interior > 10_000,
        "{} triangles, {interior} pixels",
        colors.len()
    );
}

/// A point light just above the middle of a two-triangle plane: Phong finds
/// the highlight there; Gouraud, lighting only the corners, misses it.
#[test]
fn phong_finds_a_highlight_that_gouraud_misses() {
    let mut scene = Scene {
        objects: vec![Object {
            name: "plane".into(),
            mesh: MeshSource::Plane {
                size: 4.0,
                tessellation: 1,
            },
            transform: Transform::default(),
            material: Material {
                ambient: Vec3::ZERO,
                diffuse: Vec3::splat(0.3),
                specular: Vec3::ONE,
                shininess: 50.0,
                ..Material::default()
            },
        }],
        lights: vec![Light::point(Vec3::new(0.0, 0.5, 0.0), Vec3::ONE)],
        camera: Camera {
            target: Vec3::ZERO,
            pitch_deg: 89.0,
            yaw_deg: 0.0,
            distance: 4.0,
            ..Camera::default()
        },
        ..Scene::default()
    };
    let mut renderer = vulkan_renderer();
    let center = SIZE / 2;
    let mut brightness = |shading| {
        scene.shading = shading;
        let image = gpu_rgba8(&mut renderer, &scene, SIZE);
        let c = compare(&image, &cpu(&scene, SIZE), TOLERANCE);
        assert!(
            c.mismatched_interior.is_empty(),
            "{shading:?}: {} pixels inside triangles disagree with the reference, first {:?}",
            c.mismatched_interior.len(),
            c.mismatched_interior.first()
        );
        image.get_pixel(center, center).0[0]
    };
    let phong = brightness(ShadingMode::Phong);
    let gouraud = brightness(ShadingMode::Gouraud);
    println!("center: phong {phong}, gouraud {gouraud}");
    assert!(
        phong >= 250,
        "Phong's highlight peak is at the center ({phong})"
    );
    assert!(
        gouraud < 100,
        "Gouraud only interpolates the dim corners ({gouraud})"
    );
}

/// Invalid values never reach either renderer: each is rejected by field.
#[test]
fn invalid_scenes_are_rejected_before_rendering() {
    let mut renderer = vulkan_renderer();
    let target = renderer
        .create_target(8, 8, TargetFormat::Rgba8)
        .expect("target");
    let mut nan = Scene::default();
    nan.objects[1].material.shininess = f32::NAN;
    let mut no_attenuation = Scene::default();
    (
        no_attenuation.lights[0].kc,
        no_attenuation.lights[0].kl,
        no_attenuation.lights[0].kq,
    ) = (0.0, 0.0, 0.0);
    for (scene, field) in [
        (nan, "objects[1].material.shininess"),
        (no_attenuation, "lights[0].kc"),
    ] {
        let meshes = meshes(&scene);
        let gpu = renderer
            .render(&scene, &meshes, 0.0, &target)
            .expect_err("GPU rejects");
        assert!(gpu.to_string().contains(field), "{gpu}");
        let cpu = shadelab::reference::render(&scene, &meshes, 0.0, 8, 8).expect_err("CPU rejects");
        assert!(cpu.to_string().contains(field), "{cpu}");
    }
    assert!(renderer.create_target(0, 8, TargetFormat::Rgba8).is_err());
}

/// A GPU error is reported as an error, not a panic (wgpu's default).
#[test]
fn device_errors_are_collected_not_panicked() {
    let renderer = vulkan_renderer();
    // A mappable buffer may not also be a vertex buffer: a validation error.
    let _invalid = renderer.device().create_buffer(&wgpu::BufferDescriptor {
        label: Some("deliberately invalid"),
        size: 16,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::VERTEX,
        mapped_at_creation: false,
    });
    renderer.wait_idle().expect("poll");
    let errors = renderer.take_gpu_errors();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].contains("deliberately invalid"), "{errors:?}");
    assert!(renderer.take_gpu_errors().is_empty(), "taken once");
}

/// One term alone (the lecture's "ambient + diffuse + specular = result")
/// agrees between the renderers too.
#[test]
fn each_term_alone_matches_the_reference() {
    let mut renderer = vulkan_renderer();
    for view in shadelab::scene::TermView::ALL {
        for shading in ShadingMode::ALL {
            let scene = Scene {
                view,
                shading,
                ..sphere_on_the_plane()
            };
            let c = compare(
                &gpu_rgba8(&mut renderer, &scene, 128),
                &cpu(&scene, 128),
                TOLERANCE,
            );
            assert!(
                c.mismatched_interior.is_empty() && c.mismatched * 1000 <= c.pixels,
                "{view:?} {shading:?}: {} pixels off, first inside a triangle {:?}",
                c.mismatched,
                c.mismatched_interior.first()
            );
        }
    }
}
