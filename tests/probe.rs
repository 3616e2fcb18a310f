//! The pixel probe evaluates exactly what the renderers draw: its pixel is
//! the reference's, within 1/255 of the GPU's, and its numbers are
//! `shading.rs`'s.

mod common;

use common::{cpu, gpu_rgba8, meshes, vulkan_renderer};
use shadelab::reference::probe::probe;
use shadelab::scene::{OutputEncoding, Scene, ShadingMode, SpecularModel, TermView};
use shadelab::shading::{ShadingLight, shade};

const SIZE: u32 = 96;

#[test]
fn the_probe_agrees_with_both_renderers_and_shading_rs() {
    let mut renderer = vulkan_renderer();
    let mut probed = 0;
    for shading in ShadingMode::ALL {
        for specular_model in [SpecularModel::BlinnPhong, SpecularModel::Phong] {
            for encoding in [OutputEncoding::Classic, OutputEncoding::Srgb] {
                let scene = Scene {
                    shading,
                    specular_model,
                    encoding,
                    ..Scene::default()
                };
                let meshes = meshes(&scene);
                let reference = cpu(&scene, SIZE);
                let gpu = gpu_rgba8(&mut renderer, &scene, SIZE);
                let lights: Vec<ShadingLight> = scene
                    .lights
                    .iter()
                    .filter_map(|l| ShadingLight::from_light(l, 0.0))
                    .collect();
                for y in (0..SIZE).step_by(7) {
                    for x in (0..SIZE).step_by(5) {
                        let Some(p) = probe(&scene, &meshes, 0.0, (SIZE, SIZE), (x, y)) else {
                            assert_eq!(reference.triangle_id(x, y), shadelab::geometry::BACKGROUND);
                            continue;
                        };
                        assert!(
                            (p.pixel - reference.pixel(x, y)).abs().max_element() < 1e-12,
                            "({x}, {y})"
                        );
                        if !reference.on_edge(x, y) {
                            let g = gpu.get_pixel(x, y).0;
                            let g = glam::DVec3::new(g[0].into(), g[1].into(), g[2].into()) / 255.0;
                            assert!(
                                (g - p.pixel).abs().max_element() <= 1.0 / 255.0 + 1e-9,
                                "({x}, {y}): {g} vs {}",
                                p.pixel
                            );
                        }
                        for point in &p.points {
                            let eye = scene.camera.eye().as_dvec3();
                            let expected = shade(
                                point.p,
                                point.n,
                                eye,
                                &point.material,
                                &lights,
                                specular_model,
                            );
                            assert_eq!(point.terms, expected);
                            let per_light: glam::DVec3 =
                                point.lights.iter().map(|l| l.terms.sum()).sum();
                            assert!(
                                (per_light + point.material.ke - point.terms.sum()).length()
                                    < 1e-12
                            );
                        }
                        let weights: f64 = p.points.iter().map(|q| q.weight).sum();
                        assert!((weights - 1.0).abs() < 1e-12);
                        probed += 1;
                    }
                }
            }
        }
    }
    assert!(probed > 1000, "{probed} pixels probed");
    println!("{probed} pixels probed");
}

#[test]
fn a_specular_only_probe_is_zero_where_n_dot_l_is_not_positive() {
    let scene = Scene {
        view: TermView::Specular,
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    let meshes = meshes(&scene);
    let mut dark = 0;
    for y in (0..SIZE).step_by(3) {
        for x in (0..SIZE).step_by(3) {
            let Some(p) = probe(&scene, &meshes, 0.0, (SIZE, SIZE), (x, y)) else {
                continue;
            };
            let point = &p.points[0];
            for light in &point.lights {
                if light.n_dot_l <= 0.0 {
                    assert_eq!(light.terms.specular, glam::DVec3::ZERO);
                    dark += 1;
                }
            }
        }
    }
    assert!(dark > 0, "some probed points face away from a light");
}

/// A unit sphere seen from +Z, lit from +X by `lights`.
fn lit_sphere(lights: Vec<shadelab::scene::Light>) -> Scene {
    use glam::Vec3;
    use shadelab::scene::{Camera, Material, MeshSource, Object, Transform};
    Scene {
        objects: vec![Object {
            name: "sphere".into(),
            mesh: MeshSource::Sphere { tessellation: 32 },
            transform: Transform::default(),
            material: Material::default(),
        }],
        lights,
        camera: Camera {
            target: Vec3::ZERO,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            distance: 4.0,
            ..Camera::default()
        },
        ..Scene::default()
    }
}

#[test]
fn diagnostics_say_why_pixels_are_dark_or_white() {
    use glam::Vec3;
    use shadelab::reference::probe::diagnose;
    use shadelab::scene::Light;
    let count = |scene: &Scene, pick: &dyn Fn(&shadelab::reference::probe::Diagnosis) -> bool| {
        let d = diagnose(scene, &meshes(scene), 0.0, (64, 64));
        let left = (0..64 * 64)
            .filter(|i| i % 64 < 28)
            .filter(|&i| d[i].as_ref().is_some_and(pick))
            .count();
        let right = (0..64 * 64)
            .filter(|i| i % 64 > 36)
            .filter(|&i| d[i].as_ref().is_some_and(pick))
            .count();
        (left, right)
    };
    // From +X: the left half faces away from the only light.
    let sun = lit_sphere(vec![Light::directional(-Vec3::X, Vec3::ONE)]);
    let (left, right) = count(&sun, &|d| d.facing_away);
    assert!(
        left > 100 && right == 0,
        "facing away: {left} left, {right} right"
    );
    // Ten times too bright: the lit side saturates, the dark side does not.
    let bright = lit_sphere(vec![Light::directional(-Vec3::X, Vec3::splat(10.0))]);
    let (left, right) = count(&bright, &|d| d.saturated);
    assert!(
        left == 0 && right > 100,
        "saturated: {left} left, {right} right"
    );
    // A narrow spot aimed at the right side leaves the left outside its cone.
    let spot = lit_sphere(vec![Light::spot(
        Vec3::new(3.0, 0.0, 3.0),
        Vec3::new(-2.2, 0.0, -3.0),
        3.0,
        6.0,
        Vec3::ONE,
    )]);
    let (left, _) = count(&spot, &|d| d.outside_cones);
    assert!(left > 100, "outside the cone: {left}");
    // A far, strongly attenuated light is dim everywhere.
    let mut far = Light::point(Vec3::new(100.0, 0.0, 0.0), Vec3::ONE);
    far.kq = 1.0;
    let (left, right) = count(&lit_sphere(vec![far]), &|d| d.dim);
    assert!(left > 100 && right > 100, "dim: {left} left, {right} right");
}

/// The error heatmap: Phong against the exact image on a finely tessellated
/// sphere with a tight highlight is near zero; Gouraud's visibly is not.
#[test]
fn the_heatmap_shows_gouraud_missing_what_phong_gets() {
    use shadelab::metrics::error_map;
    let mut renderer = vulkan_renderer();
    let base = shadelab::bench::sphere_scene(96, 512.0, 2);
    let mut stats = |shading| {
        let scene = Scene {
            shading,
            ..base.clone()
        };
        let shown = gpu_rgba8(&mut renderer, &scene, 256);
        let exact = shadelab::reference::render_exact(&scene, &meshes(&scene), 0.0, 128, 128)
            .expect("exact");
        let errors: Vec<f64> = error_map(&shown, &exact).into_iter().flatten().collect();
        assert!(
            errors.len() > 4000,
            "the sphere covers the image ({})",
            errors.len()
        );
        let visible =
            errors.iter().filter(|&&e| e > 4.0 / 255.0).count() as f64 / errors.len() as f64;
        let max = errors.iter().copied().fold(0.0, f64::max);
        (visible, max)
    };
    let (phong_share, phong_max) = stats(ShadingMode::Phong);
    let (gouraud_share, gouraud_max) = stats(ShadingMode::Gouraud);
    println!(
        "off by > 4/255: Phong {phong_share:.4} (max {phong_max:.4}), Gouraud {gouraud_share:.4} (max {gouraud_max:.4})"
    );
    assert!(
        phong_share < 0.001 && phong_max < 8.0 / 255.0,
        "Phong is near zero"
    );
    // Past the heatmap's full scale (red) where Phong stays dark.
    assert!(
        gouraud_share > 0.005 && gouraud_max > shadelab::app::HEATMAP_SCALE,
        "Gouraud visibly is not"
    );
}
