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
use shadelab::scene::{Camera, Light, Material, MeshSource, Object, Scene, Transform};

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

/// Per pixel of a `size` image, the point on the floor (object 0, the
/// plane `y = 0`) its center sees, where it sees the floor first.
fn floor_points(scene: &Scene, size: (u32, u32)) -> Vec<Option<DVec3>> {
    let rays = PixelRays::new(&scene.camera, size.0, size.1);
    let ids = shadelab::reference::render(scene, &common::meshes(scene), 0.0, size.0, size.1)
        .expect("reference")
        .object_ids;
    (0..size.0 * size.1)
        .map(|i| {
            (ids[i as usize] == 0).then(|| {
                let (origin, dir) = rays.ray(i % size.0, i / size.0);
                origin - dir * (origin.y / dir.y)
            })
        })
        .collect()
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
    let (mut sum, mut n) = (0.0, 0);
    for (p, c) in floor_points(scene, size).iter().zip(pixels) {
        if p.is_some_and(|p| range.contains(&p.x.hypot(p.z))) {
            sum += c.element_sum() / 3.0;
            n += 1;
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

/// A tilted mirror turns a horizontal parallel light (which grazes the
/// floor and lights none of it) straight down: a caustic with a sharp
/// edge, the mirror's footprint, inside which the floor's radiance is
/// `Kd · C · Km` exactly (SPEC.md 8.1: `Kd/π · π · C`), and outside which
/// it is dark but for what the lit patch sends back by the mirror.
fn mirror_caustic() -> (Scene, f64) {
    let mirror = Object {
        name: String::from("mirror"),
        mesh: MeshSource::Plane {
            size: MIRROR,
            tessellation: 1,
        },
        transform: Transform {
            translation: Vec3::new(0.0, 1.5, 0.0),
            // The plane's normal +Y turned to (1, −1, 0)/√2: facing the
            // light and the floor.
            rotation_deg: Vec3::new(0.0, 0.0, -135.0),
            scale: Vec3::ONE,
        },
        material: Material {
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            mirror: Vec3::ONE,
            ..Material::default()
        },
    };
    let floor = Object {
        name: String::from("floor"),
        mesh: MeshSource::Plane {
            size: 4.0,
            tessellation: 1,
        },
        transform: Transform::default(),
        material: lambertian(0.5, 0.0),
    };
    let scene = Scene {
        objects: vec![floor, mirror],
        lights: vec![Light::directional(Vec3::new(-1.0, 0.0, 0.0), Vec3::ONE)],
        camera: Camera {
            target: Vec3::ZERO,
            yaw_deg: 0.0,
            pitch_deg: 35.0,
            distance: 3.0,
            fov_y_deg: 40.0,
            near: 0.05,
            far: 20.0,
        },
        ..Scene::default()
    };
    // Kd · C · Km.
    (scene, 0.5)
}

/// The mirror's side; its footprint on the floor is `|x| ≤ MIRROR / 2√2`,
/// `|z| ≤ MIRROR / 2`.
const MIRROR: f32 = 1.0;

/// How far the floor point seen through each pixel lies outside the
/// mirror's footprint (negative inside), for the pixels that see the floor.
fn outside_footprint(scene: &Scene, size: (u32, u32)) -> Vec<Option<f64>> {
    let half = DVec3::new(
        f64::from(MIRROR) / (2.0 * 2f64.sqrt()),
        0.0,
        f64::from(MIRROR) / 2.0,
    );
    (floor_points(scene, size).into_iter())
        .map(|p| p.map(|p| (p.x.abs() - half.x).max(p.z.abs() - half.z)))
        .collect()
}

/// Where the caustic map's photons stop, its image stops too: beyond the
/// caustic radius from the footprint's edge the floor is dark, and inside
/// the footprint it is `Kd · C · Km`. Read with the global map's k and
/// radius, the caustic spreads half a global radius onto the dark floor.
#[test]
fn the_caustic_maps_own_k_and_radius_keep_a_mirrors_caustic_inside_its_edge() {
    let (scene, inside_truth) = mirror_caustic();
    let meshes = common::meshes(&scene);
    let size = (96, 72);
    let outside = outside_footprint(&scene, size);
    let progress = Progress::default();
    let settings = photon::Settings {
        photons: 400_000,
        ..photon::Settings::default()
    };
    // The bounding box: the floor, and the mirror's top edge.
    let top = 1.5 + f64::from(MIRROR) / (2.0 * 2f64.sqrt());
    let diagonal = (32.0 + top * top).sqrt();
    let (caustic_radius, global_radius) = (
        photon::AUTO_CAUSTIC_RADIUS_SHARE * diagonal,
        photon::AUTO_RADIUS_SHARE * diagonal,
    );
    // Inside, far from the edge; the band beyond the caustic radius.
    let (deep, band) = (-0.1, (2.0 * caustic_radius)..(0.5 * global_radius));
    let means = |settings: &photon::Settings| {
        let image = photon::render(&scene, &meshes, 0.0, settings, size, &progress)
            .expect("photon map")
            .expect("not cancelled");
        let mean = |keep: &dyn Fn(f64) -> bool| {
            let values: Vec<f64> = (outside.iter().zip(&image.pixels))
                .filter_map(|(d, c)| d.filter(|&d| keep(d)).map(|_| c.element_sum() / 3.0))
                .collect();
            assert!(values.len() >= 20, "{} pixels", values.len());
            values.iter().sum::<f64>() / values.len() as f64
        };
        (mean(&|d| d < deep), mean(&|d| band.contains(&d)))
    };
    let (inside, beside) = means(&settings);
    let (_, spread) = means(&photon::Settings {
        caustic_k: settings.k,
        caustic_radius: global_radius as f32,
        ..settings
    });
    eprintln!(
        "inside {inside:.4} (exact {inside_truth}), beside the edge {beside:.5}; \
         with the global map's k and radius beside the edge {spread:.5}"
    );
    assert!(
        (inside / inside_truth - 1.0).abs() < 0.05,
        "inside {inside}, exact {inside_truth}"
    );
    assert!(beside < 0.01 * inside_truth, "beside the edge {beside}");
    assert!(
        spread > 5.0 * beside.max(1e-3),
        "spread {spread}, beside {beside}"
    );
}
