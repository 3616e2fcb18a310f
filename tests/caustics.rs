//! A glass sphere focuses the light of a small lamp above it into a bright
//! spot on the floor beneath (a caustic, SPEC.md 8.5's light → specular →
//! diffuse paths): photon mapping finds it by its caustic map, path tracing
//! by the bounces through the glass that happen to reach the lamp. Both
//! show the spot brighter than the directly lit floor around the sphere's
//! shadow.

mod common;

use common::global::lambertian;
use glam::{DVec3, Vec3};
use shadelab::geometry::PixelRays;
use shadelab::global::{pathtrace, photon};
use shadelab::jobs::Progress;
use shadelab::scene::{Camera, Material, MeshSource, Object, Scene, Transform};

const RADIUS: f32 = 0.5;
/// A glass ball of index 1.5 focuses parallel light `1.5 R` from its
/// center; the lamp is near, which moves the focus down a little.
const CENTER_HEIGHT: f32 = 0.75;
const LAMP_HEIGHT: f32 = 3.0;

fn scene() -> Scene {
    let object = |name: &str, mesh, translation, scale, material| Object {
        name: String::from(name),
        mesh,
        transform: Transform {
            translation,
            rotation_deg: Vec3::ZERO,
            scale,
        },
        material,
    };
    let glass = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        transmission: Vec3::ONE,
        ..Material::default()
    };
    let mut lamp = object(
        "lamp",
        MeshSource::Plane {
            size: 0.2,
            tessellation: 1,
        },
        Vec3::new(0.0, LAMP_HEIGHT, 0.0),
        Vec3::ONE,
        lambertian(0.0, 100.0),
    );
    // Facing down.
    lamp.transform.rotation_deg = Vec3::new(180.0, 0.0, 0.0);
    Scene {
        objects: vec![
            object(
                "floor",
                MeshSource::Plane {
                    size: 6.0,
                    tessellation: 1,
                },
                Vec3::ZERO,
                Vec3::ONE,
                lambertian(0.5, 0.0),
            ),
            object(
                "glass sphere",
                MeshSource::Sphere { tessellation: 48 },
                Vec3::new(0.0, CENTER_HEIGHT, 0.0),
                Vec3::splat(RADIUS),
                glass,
            ),
            lamp,
        ],
        lights: vec![],
        // Low enough to see the floor under the sphere past its side.
        camera: Camera {
            target: Vec3::ZERO,
            yaw_deg: 0.0,
            pitch_deg: 25.0,
            distance: 3.0,
            fov_y_deg: 40.0,
            near: 0.05,
            far: 20.0,
        },
        ..Scene::default()
    }
}

/// The mean radiance of the pixels that see the floor (not through the
/// glass) at a horizontal distance from below the sphere's center in
/// `range`, and how many there are.
fn floor_mean(
    scene: &Scene,
    size: (u32, u32),
    pixels: &[DVec3],
    range: std::ops::Range<f64>,
) -> (f64, usize) {
    let rays = PixelRays::new(&scene.camera, size.0, size.1);
    let ids = shadelab::reference::render(scene, &common::meshes(scene), 0.0, size.0, size.1)
        .expect("reference")
        .object_ids;
    let (mut sum, mut n) = (0.0, 0);
    for y in 0..size.1 {
        for x in 0..size.0 {
            let i = (y * size.0 + x) as usize;
            if ids[i] != 0 {
                continue;
            }
            let (origin, dir) = rays.ray(x, y);
            let p = origin - dir * (origin.y / dir.y);
            if range.contains(&p.x.hypot(p.z)) {
                sum += pixels[i].element_sum() / 3.0;
                n += 1;
            }
        }
    }
    (sum / n.max(1) as f64, n)
}

/// The spot (within 0.08 m of the point below the center) against the
/// lit floor outside the shadow (0.9 to 1.2 m out).
fn spot_and_ring(scene: &Scene, size: (u32, u32), pixels: &[DVec3], method: &str) -> (f64, f64) {
    let (spot, spot_n) = floor_mean(scene, size, pixels, 0.0..0.08);
    let (ring, ring_n) = floor_mean(scene, size, pixels, 0.9..1.2);
    eprintln!(
        "{method}: spot {spot:.4} ({spot_n} pixels), ring {ring:.4} ({ring_n} pixels), \
         ratio {:.1}",
        spot / ring
    );
    assert!(spot_n >= 4 && ring_n >= 20, "{spot_n} and {ring_n} pixels");
    (spot, ring)
}

const SIZE: (u32, u32) = (64, 48);

#[test]
fn photon_mapping_focuses_a_caustic_under_the_glass_sphere() {
    let scene = scene();
    let settings = photon::Settings {
        photons: 200_000,
        samples: 4,
        ..photon::Settings::default()
    };
    let meshes = common::meshes(&scene);
    let progress = Progress::default();
    let maps = photon::PhotonMaps::build(&scene, &meshes, 0.0, &settings, &progress)
        .expect("photon maps")
        .expect("not cancelled");
    assert!(
        maps.len_caustic() > 1000,
        "{} caustic photons",
        maps.len_caustic()
    );
    let image = photon::render_with(&maps, &scene, &meshes, 0.0, &settings, SIZE, &progress)
        .expect("photon map")
        .expect("not cancelled");
    let (spot, ring) = spot_and_ring(&scene, SIZE, &image.pixels, "photon mapping");
    assert!(spot > 3.0 * ring, "spot {spot}, ring {ring}");
}

#[test]
fn path_tracing_focuses_a_caustic_under_the_glass_sphere() {
    let scene = scene();
    let settings = pathtrace::Settings {
        samples: 64,
        ..pathtrace::Settings::default()
    };
    let image = pathtrace::render(
        &scene,
        &common::meshes(&scene),
        0.0,
        settings,
        SIZE,
        &Progress::default(),
    )
    .expect("path trace")
    .expect("not cancelled");
    let (spot, ring) = spot_and_ring(&scene, SIZE, &image.pixels, "path tracing");
    assert!(spot > 3.0 * ring, "spot {spot}, ring {ring}");
}
