//! The materials of the global methods (SPEC.md 8.1): mirror `Km`,
//! transmission `Kt` and `ior`, which the local modes ignore, and the
//! energy rule `Kd + Ks + Km + Kt <= 1`.

mod common;

use glam::Vec3;
use shadelab::scene::{Material, Scene, ShadingMode};

/// The lecture's scene with every object a mirror and glass at once.
fn mirrored(scene: &Scene) -> Scene {
    let mut scene = scene.clone();
    for object in &mut scene.objects {
        object.material.mirror = Vec3::new(0.9, 0.5, 0.1);
        object.material.transmission = Vec3::splat(0.7);
        object.material.ior = 2.4;
    }
    scene
}

#[test]
fn the_local_modes_ignore_mirror_transmission_and_ior() {
    let mut renderer = common::vulkan_renderer();
    for shading in ShadingMode::ALL {
        let scene = Scene {
            shading,
            ..Scene::default()
        };
        let glass = mirrored(&scene);
        assert_ne!(glass.objects[1].material, scene.objects[1].material);
        assert_eq!(
            common::cpu(&glass, 48).to_rgba8(),
            common::cpu(&scene, 48).to_rgba8(),
            "CPU reference, {shading:?}"
        );
        assert_eq!(
            common::gpu_rgba8(&mut renderer, &glass, 48),
            common::gpu_rgba8(&mut renderer, &scene, 48),
            "GPU, {shading:?}"
        );
    }
    // The defaults are SPEC.md 8.1's.
    let m = Material::default();
    assert_eq!(
        (m.mirror, m.transmission, m.ior),
        (Vec3::ZERO, Vec3::ZERO, 1.5)
    );
}
