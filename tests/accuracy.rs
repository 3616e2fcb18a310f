//! The error against the exact image behaves as theory says: on a smooth
//! sphere with a highlight, Flat is worse than Gouraud, Gouraud worse than
//! Phong at equal tessellation, and every mode's error falls as the mesh
//! refines — Flat at first order (its color is constant over a triangle),
//! Phong at second (its normals interpolate linearly). No timing is asserted.

mod common;

use common::{cpu, gpu_rgb32f, meshes, vulkan_renderer};
use glam::Vec3;
use shadelab::bench::sphere_scene;
use shadelab::metrics::{ErrorMetrics, Mask, compare};
use shadelab::reference::{self, ReferenceImage};
use shadelab::scene::{MeshSource, Scene, ShadingMode};

const SIZE: u32 = 160;
/// Doubling rings: each mesh's vertices are a subset of the next one's.
const TESSELLATIONS: [u32; 4] = [8, 16, 32, 64];
const SHININESS: f32 = 64.0;

fn exact(scene: &Scene) -> ReferenceImage {
    reference::render_exact(scene, &meshes(scene), 0.0, SIZE, SIZE).expect("exact render")
}

/// The mesh image's error against the exact one, off background and silhouettes.
fn error(image: &ReferenceImage, exact: &ReferenceImage) -> ErrorMetrics {
    compare(&image.pixels, &exact.pixels, &Mask::interior(exact, image))
}

fn with_shading(scene: &Scene, shading: ShadingMode) -> Scene {
    Scene {
        shading,
        ..scene.clone()
    }
}

#[test]
fn error_orders_the_modes_and_falls_with_tessellation() {
    // The exact image does not depend on the mesh: one for all levels.
    let exact = exact(&sphere_scene(TESSELLATIONS[0], SHININESS, 1));
    let mut rmse = [[0.0; TESSELLATIONS.len()]; 3];
    for (level, &tessellation) in TESSELLATIONS.iter().enumerate() {
        let base = sphere_scene(tessellation, SHININESS, 1);
        let errors = ShadingMode::ALL
            .map(|shading| error(&cpu(&with_shading(&base, shading), SIZE), &exact));
        for (mode, e) in errors.iter().enumerate() {
            println!(
                "tessellation {tessellation:2} {:?}: rmse {:.5}, psnr {:.1} dB, max {:.4}, mean {:.5}, >1/255 {:.3}, >4/255 {:.3}, FLIP {:.4} over {} pixels",
                ShadingMode::ALL[mode],
                e.rmse,
                e.psnr,
                e.max_abs,
                e.mean_abs,
                e.share_over_1,
                e.share_over_4,
                e.flip,
                e.pixels
            );
            assert!(
                e.pixels > (SIZE * SIZE / 3) as usize,
                "the sphere fills the view ({} pixels)",
                e.pixels
            );
            rmse[mode][level] = e.rmse;
        }
        let [flat, gouraud, phong] = errors;
        for (name, worse, better) in [
            ("Flat > Gouraud", &flat, &gouraud),
            ("Gouraud > Phong", &gouraud, &phong),
        ] {
            assert!(
                worse.rmse > better.rmse
                    && worse.mean_abs > better.mean_abs
                    && worse.flip > better.flip,
                "tessellation {tessellation}: expected {name}: {worse:?} vs {better:?}"
            );
        }
        assert!(phong.psnr > gouraud.psnr && gouraud.psnr > flat.psnr);
    }
    for (mode, errors) in rmse.iter().enumerate() {
        let shading = ShadingMode::ALL[mode];
        let ratios: Vec<f64> = errors.windows(2).map(|w| w[0] / w[1]).collect();
        println!("{shading:?}: rmse falls by {ratios:.2?} per doubling");
        assert!(
            ratios.iter().all(|&r| r > 1.2),
            "{shading:?} must fall: {errors:?}"
        );
    }
    // First order for Flat (about 2 per doubling), second for Phong (about 4).
    let order = |mode: usize| (rmse[mode][2] / rmse[mode][3]).log2();
    assert!((0.7..1.4).contains(&order(0)), "Flat's order {}", order(0));
    assert!((1.6..2.4).contains(&order(2)), "Phong's order {}", order(2));
}

/// The same ordering on the GPU (lavapipe), whose float image agrees with the
/// reference's error to within a small fraction.
#[test]
fn the_gpu_shows_the_same_errors() {
    let mut renderer = vulkan_renderer();
    println!("adapter: {}", renderer.adapter_description());
    let base = sphere_scene(16, SHININESS, 1);
    let exact = exact(&base);
    let errors = ShadingMode::ALL.map(|shading| {
        let scene = with_shading(&base, shading);
        let reference = cpu(&scene, SIZE);
        let mask = Mask::interior(&exact, &reference);
        let gpu = compare(
            &gpu_rgb32f(&mut renderer, &scene, SIZE),
            &exact.pixels,
            &mask,
        );
        let cpu = compare(&reference.pixels, &exact.pixels, &mask);
        println!(
            "{shading:?}: GPU rmse {:.5}, CPU rmse {:.5}",
            gpu.rmse, cpu.rmse
        );
        assert!(
            (gpu.rmse - cpu.rmse).abs() < 0.05 * cpu.rmse,
            "{shading:?}: GPU {gpu:?} vs CPU {cpu:?}"
        );
        gpu.rmse
    });
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
}

/// The exact image is what the meshes converge to: a cube's mesh is its
/// surface (the same image), and a fine torus or plane comes close.
#[test]
fn the_exact_image_is_the_limit_of_the_meshes() {
    let mut scene = Scene {
        shading: ShadingMode::Phong,
        ..Scene::default()
    };
    let exact_default = exact(&scene);
    let mesh = cpu(&scene, SIZE);
    let e = error(&mesh, &exact_default);
    println!("cube on plane: {e:?}");
    assert!(
        e.pixels > 5000 && e.max_abs < 1e-6,
        "cube and plane are exact meshes: {e:?}"
    );

    scene.objects[1].mesh = MeshSource::Torus {
        major_radius: 1.0,
        minor_radius: 0.35,
        tessellation: 4,
    };
    scene.objects[1].transform.translation = Vec3::Y * 0.35;
    let exact_torus = exact(&scene);
    let mut previous = f64::INFINITY;
    for tessellation in [8, 32, 128] {
        scene.objects[1].mesh = MeshSource::Torus {
            major_radius: 1.0,
            minor_radius: 0.35,
            tessellation,
        };
        let e = error(&cpu(&scene, SIZE), &exact_torus);
        println!("torus {tessellation}: {e:?}");
        assert!(e.rmse < previous, "the torus converges: {e:?}");
        previous = e.rmse;
    }
    assert!(
        previous < 1e-3,
        "a fine torus is close to the exact one ({previous})"
    );
}
