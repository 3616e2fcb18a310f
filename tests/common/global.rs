//! Scenes and measures shared by the global methods' tests.

use glam::{DVec3, Vec3};
use shadelab::global::pathtrace;
use shadelab::jobs::Progress;
use shadelab::scene::preset::{Preset, builtin_presets};
use shadelab::scene::{Camera, Material, MeshSource, Object, Scene, Transform};

/// The box `[-1, 1]³` of six planes facing inwards, all of `material`,
/// seen from inside.
pub fn inward_box(material: Material) -> Scene {
    let wall = |name: &str, translation: Vec3, rotation_deg: Vec3| Object {
        name: name.into(),
        mesh: MeshSource::Plane {
            size: 2.0,
            tessellation: 1,
        },
        transform: Transform {
            translation,
            rotation_deg,
            scale: Vec3::ONE,
        },
        material: material.clone(),
    };
    Scene {
        objects: vec![
            wall("floor", -Vec3::Y, Vec3::ZERO),
            wall("ceiling", Vec3::Y, Vec3::new(180.0, 0.0, 0.0)),
            wall("x = -1", -Vec3::X, Vec3::new(0.0, 0.0, -90.0)),
            wall("x = 1", Vec3::X, Vec3::new(0.0, 0.0, 90.0)),
            wall("z = -1", -Vec3::Z, Vec3::new(90.0, 0.0, 0.0)),
            wall("z = 1", Vec3::Z, Vec3::new(-90.0, 0.0, 0.0)),
        ],
        lights: vec![],
        camera: Camera {
            target: Vec3::ZERO,
            distance: 0.5,
            fov_y_deg: 90.0,
            near: 0.01,
            far: 10.0,
            ..Camera::default()
        },
        ..Scene::default()
    }
}

pub fn lambertian(albedo: f32, emission: f32) -> Material {
    Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(albedo),
        specular: Vec3::ZERO,
        emissive: Vec3::splat(emission),
        ..Material::default()
    }
}

/// Per pixel of a `w × h` image of face `keys`, its key where its eight
/// neighbours show the same face (the same object and plane), else `None`:
/// the path tracer's jitter mixes the pixels across an edge, and a face's
/// radiance jumps there.
pub fn interior_keys(
    keys: &[Option<(usize, [i64; 3])>],
    (w, h): (u32, u32),
) -> Vec<Option<(usize, [i64; 3])>> {
    let mut interior = vec![None; keys.len()];
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let key = keys[(y * w + x) as usize];
            let inside = (-1i32..=1).all(|dy| {
                (-1i32..=1).all(|dx| {
                    keys[((y as i32 + dy) as u32 * w + (x as i32 + dx) as u32) as usize] == key
                })
            });
            if inside {
                interior[(y * w + x) as usize] = key;
            }
        }
    }
    interior
}

/// The mean of `image` per object over the [`interior_keys`] pixels.
pub fn face_interior_means(
    keys: &[Option<(usize, [i64; 3])>],
    size: (u32, u32),
    image: &[DVec3],
    objects: usize,
) -> Vec<DVec3> {
    let mut sums = vec![(DVec3::ZERO, 0u32); objects];
    for (key, c) in interior_keys(keys, size).iter().zip(image) {
        if let Some((object, _)) = key {
            sums[*object].0 += *c;
            sums[*object].1 += 1;
        }
    }
    sums.iter().map(|&(s, n)| s / f64::from(n.max(1))).collect()
}

/// A built-in scene by name.
pub fn builtin(name: &str) -> Scene {
    match builtin_presets().into_iter().find(|(n, _)| *n == name) {
        Some((_, Preset::Scene(scene))) => scene,
        _ => panic!("no built-in scene {name:?}"),
    }
}

/// `scene` path traced at time 0.
pub fn path_trace(
    scene: &Scene,
    settings: pathtrace::Settings,
    size: (u32, u32),
) -> shadelab::global::image::Image {
    pathtrace::render(
        scene,
        &super::meshes(scene),
        0.0,
        settings,
        size,
        &Progress::default(),
    )
    .expect("path trace")
    .expect("not cancelled")
}

/// The mean radiance over the pixels and channels.
pub fn mean(pixels: &[DVec3]) -> f64 {
    let sum: f64 = pixels.iter().map(|c| c.element_sum()).sum();
    sum / (3 * pixels.len()) as f64
}

/// `render` run on a pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, render: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(render)
}

/// The pixels' bits, to compare images bit for bit.
pub fn bits(pixels: &[DVec3]) -> Vec<[u64; 3]> {
    (pixels.iter())
        .map(|c| c.to_array().map(f64::to_bits))
        .collect()
}

/// The default scene with every material pushed to an extreme: glass,
/// dense glass, a mirror, shininess 0 and 10⁴, a gain above 1, bright
/// emitters, black.
pub fn extreme_materials() -> Vec<(&'static str, Scene)> {
    let with = |name, edit: &dyn Fn(&mut Material)| {
        let mut scene = Scene::default();
        for object in &mut scene.objects {
            edit(&mut object.material);
        }
        (name, scene)
    };
    vec![
        with("glass", &|m| {
            m.transmission = Vec3::ONE;
            m.diffuse = Vec3::ZERO;
            m.specular = Vec3::ZERO;
        }),
        with("dense glass", &|m| {
            m.transmission = Vec3::splat(0.9);
            m.ior = 3.0;
        }),
        with("mirror", &|m| m.mirror = Vec3::ONE),
        with("shininess 0", &|m| m.shininess = 0.0),
        with("shininess 1e4", &|m| m.shininess = 1e4),
        with("gain", &|m| m.diffuse = Vec3::splat(2.0)),
        with("bright emitters", &|m| m.emissive = Vec3::splat(1e6)),
        with("black", &|m| {
            *m = Material {
                ambient: Vec3::ZERO,
                diffuse: Vec3::ZERO,
                specular: Vec3::ZERO,
                ..Material::default()
            }
        }),
    ]
}
