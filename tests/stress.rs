//! The numerical stress suite (SPEC.md section 6): a grid and a property test
//! over extreme inputs. For every case the GPU (lavapipe, `Rgba32Float`
//! readback) and the CPU reference are finite everywhere, within `[0, 1]`,
//! and agree within 1e-3 per channel on every pixel off triangle edges and
//! silhouettes (where the two rasterizations may pick different triangles).
//! Beside them: scaling the scene keeps the image, and a dim light counts.

mod common;

use std::cell::{Cell, RefCell};
use std::path::Path;

use common::{cpu, gpu_rgb32f, vulkan_renderer};
use glam::{DVec3, Vec3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use shadelab::jobs::Progress;
use shadelab::mesh::SceneMeshes;
use shadelab::render::Renderer;
use shadelab::scene::{
    Camera, Light, LightKind, Material, MeshSource, Object, OutputEncoding, Scene, ShadingMode,
    SpecularModel, Transform,
};

const SIZE: u32 = 64;
const TOLERANCE: f64 = 1e-3;
const SPECULAR_MODELS: [SpecularModel; 2] = [SpecularModel::BlinnPhong, SpecularModel::Phong];

/// A sphere on a plane under one point light, seen from above the front.
fn base() -> Scene {
    let material = |diffuse: Vec3| Material {
        ambient: diffuse * 0.3,
        diffuse,
        specular: Vec3::splat(0.8),
        emissive: Vec3::ZERO,
        shininess: 64.0,
        use_vertex_colors: false,
        ..Material::default()
    };
    Scene {
        objects: vec![
            Object {
                name: "plane".into(),
                mesh: MeshSource::Plane {
                    size: 4.0,
                    tessellation: 4,
                },
                transform: Transform::default(),
                material: material(Vec3::new(0.5, 0.5, 0.45)),
            },
            Object {
                name: "sphere".into(),
                mesh: MeshSource::Sphere { tessellation: 12 },
                transform: Transform::at(Vec3::Y),
                material: material(Vec3::new(0.7, 0.4, 0.3)),
            },
        ],
        lights: vec![Light::point(Vec3::new(2.0, 3.0, 2.0), Vec3::ONE)],
        camera: Camera {
            target: Vec3::new(0.0, 0.7, 0.0),
            yaw_deg: 30.0,
            pitch_deg: 30.0,
            distance: 5.0,
            fov_y_deg: 45.0,
            near: 0.05,
            far: 50.0,
        },
        ..Scene::default()
    }
}

/// The whole scene `s` times larger, attenuation rescaled so that the image
/// stays the same in exact arithmetic (kept finite: f32::MAX stays the most).
fn scaled(mut scene: Scene, s: f32) -> Scene {
    for object in &mut scene.objects {
        object.transform.translation *= s;
        object.transform.scale *= s;
    }
    for light in &mut scene.lights {
        match &mut light.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => *position *= s,
            LightKind::Directional { .. } => {}
        }
        light.kl = (light.kl / s).min(f32::MAX);
        light.kq = (light.kq / (s * s)).min(f32::MAX);
    }
    let camera = &mut scene.camera;
    camera.target *= s;
    (camera.distance, camera.near, camera.far) =
        (camera.distance * s, camera.near * s, camera.far * s);
    scene
}

/// A model of hostile-but-valid triangles in the XZ plane, facing up: zero
/// normals, normals too short for f32 to measure, opposing normals, grazing
/// normals, a sliver, and two degenerate triangles (dropped on load).
const STRESS_OBJ: &str = "\
# zero normals: the face normal stands in
v -1 0 -1\nv -1 0 0\nv 0 0 -1\nv 0 0 0
vn 0 0 0
f 1//1 2//1 3//1\nf 3//1 2//1 4//1
# normals whose length underflows f32
v 0 0 -1\nv 0 0 0\nv 1 0 -1\nv 1 0 0
vn 1e-30 1e-30 0
vn 0 1 0
f 5//2 6//3 7//2\nf 7//2 6//3 8//3
# opposing normals: the interpolated normal shrinks towards an edge
v -1 0 0\nv -1 0 1\nv 0 0 0\nv 0 0 1
vn 1 0.2 0\nvn -1 0.2 0
f 9//4 10//5 11//5\nf 11//4 10//5 12//4
# grazing normals, nearly in the plane
v 0 0 0\nv 0 0 1\nv 1 0 0\nv 1 0 1
vn 1 0.001 0\nvn 0 0.001 1
f 13//6 14//7 15//7\nf 15//6 14//6 16//7
# a sliver 1e-5 wide, a collinear and a repeated-vertex triangle
v -1 0 1.2\nv 1 0 1.2\nv 0 0 1.20001\nv 2 0 1.2
f 17 18 19\nf 17 18 20\nf 17 17 19
";

fn obj_scene(path: &Path) -> Scene {
    let mut scene = base();
    scene.objects[1] = Object {
        name: "stress".into(),
        mesh: MeshSource::obj(path.to_path_buf(), None),
        transform: Transform::at(Vec3::Y * 0.01),
        material: scene.objects[1].material.clone(),
    };
    scene
}

fn spot(inner_deg: f32, outer_deg: f32, falloff: f32) -> Light {
    let mut light = Light::spot(
        Vec3::new(0.5, 3.5, 1.0),
        Vec3::new(-0.5, -3.0, -1.0),
        inner_deg,
        outer_deg,
        Vec3::ONE,
    );
    if let LightKind::Spot { falloff: f, .. } = &mut light.kind {
        *f = falloff;
    }
    light
}

fn with_lights(mut scene: Scene, lights: Vec<Light>) -> Scene {
    scene.lights = lights;
    scene
}

/// The named extreme scenes of the grid (each is run in every shading mode
/// with both specular models).
fn extremes(obj: &Path) -> Vec<(String, Scene)> {
    let mut cases = Vec::new();
    let eye = base().camera.eye();
    let target = base().camera.target;
    for s in [0.0, 1e-3, 1.0, 64.0, 1e3, 1e4] {
        let mut scene = base();
        scene
            .objects
            .iter_mut()
            .for_each(|o| o.material.shininess = s);
        cases.push((format!("shininess {s}"), scene));
    }
    // Lights exactly on the surface: on vertices (d = 0 there) and between.
    for (what, position) in [
        ("on a plane vertex", Vec3::new(1.0, 0.0, 1.0)),
        ("on the plane between vertices", Vec3::new(0.3, 0.0, -0.7)),
        ("on the sphere's pole", Vec3::new(0.0, 2.0, 0.0)),
        ("on the sphere's equator", Vec3::new(1.0, 1.0, 0.0)),
    ] {
        let mut light = Light::point(position, Vec3::ONE);
        light.ambient = Vec3::splat(0.1);
        cases.push((
            format!("point light {what}"),
            with_lights(base(), vec![light]),
        ));
        let mut light = Light::spot(position, -Vec3::Y, 20.0, 40.0, Vec3::ONE);
        (light.kc, light.kq) = (0.0, 1.0);
        cases.push((
            format!("spot light {what}, kq only"),
            with_lights(base(), vec![light]),
        ));
    }
    // L = -V: light from behind the subject, straight at the eye.
    let view = (eye - target).normalize();
    cases.push((
        "directional light travelling to the eye (L = -V)".into(),
        with_lights(base(), vec![Light::directional(view, Vec3::ONE)]),
    ));
    cases.push((
        "point light behind the sphere on the eye's line (L = -V)".into(),
        with_lights(base(), vec![Light::point(Vec3::Y - 3.0 * view, Vec3::ONE)]),
    ));
    cases.push((
        "point light at the eye (L = V)".into(),
        with_lights(base(), vec![Light::point(eye, Vec3::ONE)]),
    ));
    // Colors 0 and 10³.
    let mut black = base();
    for o in &mut black.objects {
        let m = &mut o.material;
        (m.ambient, m.diffuse, m.specular, m.emissive) =
            (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
    }
    cases.push(("material colors 0".into(), black));
    let mut dark = base();
    (dark.lights[0].color, dark.lights[0].ambient) = (Vec3::ZERO, Vec3::ZERO);
    cases.push(("light colors 0".into(), dark));
    let mut bright = base();
    for o in &mut bright.objects {
        let m = &mut o.material;
        (m.ambient, m.diffuse, m.specular) = (Vec3::splat(1e3), Vec3::splat(1e3), Vec3::splat(1e3));
    }
    cases.push(("material colors 1e3".into(), bright));
    let mut glaring = base();
    glaring.lights[0].color = Vec3::new(1e3, 1.0, 0.0);
    glaring.lights[0].kq = 1.0;
    cases.push(("light color 1e3, kq 1".into(), glaring.clone()));
    glaring.encoding = OutputEncoding::Srgb;
    cases.push(("light color 1e3, sRGB".into(), glaring));
    let mut glowing = base();
    glowing.objects[1].material.emissive = Vec3::new(1e3, 0.0, 0.5);
    glowing.lights[0].ambient = Vec3::splat(1e3);
    cases.push(("emissive and light ambient 1e3".into(), glowing));
    // kc, kl, kq at their extremes (at least one above 0).
    for (kc, kl, kq) in [
        (0.0, 0.0, 1e-30),
        (0.0, 1e-40, 1e-40),
        (1e-6, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (0.0, 0.0, 1.0),
        (f32::MAX, 0.0, 0.0),
        (0.0, f32::MAX, 0.0),
        (0.0, 0.0, f32::MAX),
        (f32::MAX, f32::MAX, f32::MAX),
    ] {
        for light in [
            Light::point(Vec3::new(0.5, 2.5, 1.0), Vec3::ONE),
            spot(10.0, 50.0, 1.0),
        ] {
            let mut light = light;
            (light.kc, light.kl, light.kq) = (kc, kl, kq);
            let kind = if matches!(light.kind, LightKind::Spot { .. }) {
                "spot"
            } else {
                "point"
            };
            cases.push((
                format!("{kind} kc {kc:e}, kl {kl:e}, kq {kq:e}"),
                with_lights(base(), vec![light]),
            ));
        }
    }
    // Cones: inner = outer, near 0° and near 90°, inner > outer, falloff extremes.
    for (inner, outer, falloff) in [
        (20.0, 20.0, 1.0),
        (0.0, 0.0, 1.0),
        (90.0, 90.0, 1.0),
        (50.0, 20.0, 1.0),
        (0.0, 0.01, 1.0),
        (0.0, 1.0, 0.0),
        (0.5, 1.0, 1.0),
        (5.0, 10.0, 1e3),
        (89.0, 90.0, 1.0),
        (89.9, 90.0, 1.0),
        (0.0, 90.0, 1.0),
        (45.0, 90.0, 0.0),
        (10.0, 30.0, 1e3),
    ] {
        cases.push((
            format!("spot {inner}°..{outer}°, falloff {falloff}"),
            with_lights(base(), vec![spot(inner, outer, falloff)]),
        ));
    }
    // Scene scales from 10⁻³ to 10⁴, and a squashed sphere.
    for s in [1e-3, 1e-2, 1e2, 1e3, 1e4] {
        let mut scene = base();
        scene.lights.push(spot(10.0, 40.0, 2.0));
        cases.push((format!("scale {s:e}"), scaled(scene, s)));
    }
    let mut squashed = base();
    squashed.objects[1].transform.scale = Vec3::new(1.5, 0.05, 1.0);
    cases.push(("sphere scaled (1.5, 0.05, 1)".into(), squashed));
    // Zero-length normals and degenerate triangles, at several scales.
    for s in [1e-3, 1.0, 1e4] {
        cases.push((
            format!("stress model, scale {s:e}"),
            scaled(obj_scene(obj), s),
        ));
    }
    let mut grazing = obj_scene(obj);
    grazing.lights = vec![Light::point(Vec3::new(3.0, 0.05, 0.5), Vec3::ONE)];
    cases.push(("stress model, grazing light".into(), grazing));
    // Sixteen lights of every kind at once, one of them glaring, tight
    // highlights; dim enough that most pixels do not saturate.
    let mut crowd = base();
    crowd.lights = (0..16)
        .map(|i| {
            let angle = i as f32 * 0.7;
            let position = Vec3::new(2.5 * angle.cos(), 0.2 + 0.3 * i as f32, 2.5 * angle.sin());
            let mut light = match i % 3 {
                0 => Light::point(position, Vec3::splat(if i == 0 { 1e3 } else { 0.1 })),
                1 => Light::spot(
                    position,
                    Vec3::Y - position,
                    0.0,
                    5.0 + i as f32,
                    Vec3::splat(0.3),
                ),
                _ => Light::directional(-position, Vec3::splat(0.03)),
            };
            light.kq = 0.2;
            light
        })
        .collect();
    crowd.objects[1].material.shininess = 1e4;
    cases.push(("16 lights, shininess 1e4".into(), crowd));
    cases
}

/// What one case showed: pixels compared and the largest difference.
struct Outcome {
    compared: usize,
    max_difference: f64,
}

/// Renders `scene` on both renderers and checks the contract.
fn check(renderer: &mut Renderer, scene: &Scene) -> Result<Outcome, String> {
    let gpu = gpu_rgb32f(renderer, scene, SIZE);
    let reference = cpu(scene, SIZE);
    let valid = |c: &glam::DVec3| c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= 1.0;
    for (name, image) in [("GPU", &gpu), ("CPU", &reference.pixels)] {
        if let Some(i) = image.iter().position(|c| !valid(c)) {
            return Err(format!(
                "{name} pixel {i} is {} (not finite in [0, 1])",
                image[i]
            ));
        }
    }
    let mut outcome = Outcome {
        compared: 0,
        max_difference: 0.0,
    };
    let mut worst = None;
    for y in 0..SIZE {
        for x in 0..SIZE {
            if reference.on_edge(x, y) {
                continue;
            }
            let i = (y * SIZE + x) as usize;
            let difference = (gpu[i] - reference.pixels[i]).abs().max_element();
            outcome.compared += 1;
            if difference > outcome.max_difference {
                outcome.max_difference = difference;
                worst = Some((x, y, gpu[i], reference.pixels[i]));
            }
        }
    }
    match worst {
        Some((x, y, g, c)) if outcome.max_difference > TOLERANCE => Err(format!(
            "GPU and CPU differ by {:.3e} at ({x}, {y}): GPU {g}, CPU {c}",
            outcome.max_difference
        )),
        _ => Ok(outcome),
    }
}

fn variants(scene: &Scene) -> impl Iterator<Item = (String, Scene)> + '_ {
    ShadingMode::ALL.into_iter().flat_map(move |shading| {
        SPECULAR_MODELS.into_iter().map(move |specular_model| {
            (
                format!("{shading:?}/{specular_model:?}"),
                Scene {
                    shading,
                    specular_model,
                    ..scene.clone()
                },
            )
        })
    })
}

#[test]
fn the_grid_of_extremes_is_finite_bounded_and_agrees() {
    let dir = tempfile::tempdir().expect("temp dir");
    let obj = dir.path().join("stress.obj");
    std::fs::write(&obj, STRESS_OBJ).expect("write the model");
    let mut renderer = vulkan_renderer();
    println!("adapter: {}", renderer.adapter_description());
    let (mut cases, mut compared, mut worst) = (0, 0, 0.0f64);
    let mut failures = Vec::new();
    for (name, scene) in extremes(&obj) {
        for (variant, scene) in variants(&scene) {
            cases += 1;
            match check(&mut renderer, &scene) {
                Ok(outcome) if outcome.compared < (SIZE * SIZE / 4) as usize => {
                    failures.push(format!(
                        "{name} ({variant}): only {} interior pixels",
                        outcome.compared
                    ))
                }
                Ok(outcome) => {
                    compared += outcome.compared;
                    worst = worst.max(outcome.max_difference);
                }
                Err(e) => failures.push(format!("{name} ({variant}): {e}")),
            }
        }
    }
    println!(
        "grid: {cases} cases run, {compared} interior pixels compared, largest GPU/CPU difference {worst:.2e}"
    );
    assert!(
        failures.is_empty(),
        "{} of {cases} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Scaling the whole scene (attenuation with it) leaves the image as it was,
/// from 10⁻³ to 10⁴, on both renderers: no guard threshold is met by
/// accident at either end.
#[test]
fn scaling_the_scene_keeps_the_image() {
    let mut renderer = vulkan_renderer();
    let mut scene = base();
    scene.lights.push(spot(10.0, 40.0, 2.0));
    let mut failures = Vec::new();
    for (variant, scene) in variants(&scene) {
        let (reference, gpu) = (cpu(&scene, SIZE), gpu_rgb32f(&mut renderer, &scene, SIZE));
        for s in [1e-3, 1e-2, 1e2, 1e3, 1e4] {
            let scaled = scaled(scene.clone(), s);
            for (name, expected, got) in [
                ("CPU", &reference.pixels, cpu(&scaled, SIZE).pixels),
                ("GPU", &gpu, gpu_rgb32f(&mut renderer, &scaled, SIZE)),
            ] {
                let worst = (0..SIZE * SIZE)
                    .filter(|&i| !reference.on_edge(i % SIZE, i / SIZE))
                    .map(|i| (expected[i as usize] - got[i as usize]).abs().max_element())
                    .fold(0.0, f64::max);
                if worst > TOLERANCE {
                    failures.push(format!(
                        "{variant} {name} at scale {s:e}: off by {worst:.2e}"
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A dim light adds little, but it adds it: a light whose whole contribution
/// is about 1.5e-3 (under half an 8-bit step, so an 8-bit image barely shows
/// it) still counts in the float image, in every mode.
#[test]
fn a_dim_light_still_counts() {
    let mut renderer = vulkan_renderer();
    let mut dim = base();
    dim.lights = vec![Light::point(Vec3::new(0.5, 2.5, 2.0), Vec3::splat(1e-3))];
    dim.objects[1].material.shininess = 8.0;
    let mut failures = Vec::new();
    for (variant, scene) in variants(&dim) {
        if let Err(e) = check(&mut renderer, &scene) {
            failures.push(format!("{variant}: {e}"));
        }
    }
    assert!(
        failures.is_empty(),
        "a light the renderer may cull (bound under its cull budget) still counts here:\n{}",
        failures.join("\n")
    );
}

/// One random case: a light of any kind anywhere near the subject, with
/// extreme material and attenuation values, at a random scale.
#[derive(Clone, Debug)]
struct RandomCase {
    shininess: f32,
    kind: u8,
    /// A point on the sphere (direction from its center) and a height above it.
    surface_direction: Vec3,
    height: f32,
    color: f32,
    specular: f32,
    attenuation: (f32, f32, f32),
    cone: (f32, f32, f32),
    scale: f32,
    shading: usize,
    specular_model: usize,
}

fn extreme(values: &'static [f32]) -> impl Strategy<Value = f32> {
    proptest::sample::select(values)
}

fn random_case() -> impl Strategy<Value = RandomCase> {
    let shininess = prop_oneof![extreme(&[0.0, 1e-3, 1.0, 64.0, 1e3, 1e4]), 0.0f32..1e4];
    let color = prop_oneof![extreme(&[0.0, 1.0, 1e3]), 0.0f32..1e3];
    let k = || extreme(&[0.0, 1e-30, 1e-6, 1.0, 1e6, f32::MAX]);
    let attenuation = (k(), k(), k()).prop_map(|(kc, kl, kq)| {
        // All three 0 is rejected by validation: keep the scene valid.
        if kc == 0.0 && kl == 0.0 && kq == 0.0 {
            (1.0, kl, kq)
        } else {
            (kc, kl, kq)
        }
    });
    let angle = || prop_oneof![extreme(&[0.0, 0.01, 1.0, 89.0, 89.99, 90.0]), 0.0f32..90.0];
    let cone = (
        angle(),
        angle(),
        prop_oneof![extreme(&[0.0, 1.0, 1e3]), 0.0f32..8.0],
    );
    (
        (
            shininess,
            0u8..3,
            prop::array::uniform3(-1.0f32..1.0),
            extreme(&[0.0, 1e-7, 1e-3, 0.3, 2.0]),
        ),
        (color.clone(), color, attenuation, cone),
        (-3.0f32..4.0, 0usize..3, 0usize..2),
    )
        .prop_map(
            |(
                (shininess, kind, direction, height),
                (color, specular, attenuation, cone),
                (exponent, shading, specular_model),
            )| RandomCase {
                shininess,
                kind,
                surface_direction: Vec3::from(direction).try_normalize().unwrap_or(Vec3::Y),
                height,
                color,
                specular,
                attenuation,
                cone,
                scale: 10f32.powf(exponent),
                shading,
                specular_model,
            },
        )
}

impl RandomCase {
    fn scene(&self) -> Scene {
        let mut scene = base();
        let n = self.surface_direction;
        // On or above the sphere (center (0, 1, 0), radius 1), on the eye's side.
        let n = if n.dot(scene.camera.eye() - Vec3::Y) < 0.0 {
            -n
        } else {
            n
        };
        let position = Vec3::Y + n * (1.0 + self.height);
        let mut light = match self.kind {
            0 => Light::point(position, Vec3::splat(self.color)),
            1 => Light::directional(-n, Vec3::splat(self.color)),
            _ => Light::spot(
                position + n,
                -n,
                self.cone.0,
                self.cone.1,
                Vec3::splat(self.color),
            ),
        };
        if let LightKind::Spot { falloff, .. } = &mut light.kind {
            *falloff = self.cone.2;
        }
        (light.kc, light.kl, light.kq) = self.attenuation;
        light.ambient = Vec3::splat(0.05);
        scene.lights = vec![light];
        for object in &mut scene.objects {
            object.material.shininess = self.shininess;
            object.material.specular = Vec3::splat(self.specular);
        }
        scene.shading = ShadingMode::ALL[self.shading];
        scene.specular_model = SPECULAR_MODELS[self.specular_model];
        scaled(scene, self.scale)
    }
}

#[test]
fn random_extremes_are_finite_bounded_and_agree() {
    const CASES: u32 = 160;
    let renderer = RefCell::new(vulkan_renderer());
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    };
    // A fixed seed: the same cases on every run, so a failure reproduces.
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let (run, worst) = (Cell::new(0), Cell::new(0.0f64));
    let result = runner.run(&random_case(), |case| {
        run.set(run.get() + 1);
        let scene = case.scene();
        let outcome = check(&mut renderer.borrow_mut(), &scene)
            .map_err(|e| TestCaseError::fail(format!("{e}\nscene: {scene:?}")))?;
        worst.set(worst.get().max(outcome.max_difference));
        Ok(())
    });
    println!(
        "property test: {} cases run (shrinking included), largest GPU/CPU difference {:.2e}",
        run.get(),
        worst.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Runs a global method, `trace`, on every extreme of the grid (and, with
/// `in_glass`, on each again with every material half mirror, half glass),
/// and checks that every value it returns (its radiance, and whatever else
/// it estimates) is finite and not negative.
fn finite_on_every_extreme(
    method: &str,
    in_glass: bool,
    trace: impl Fn(&Scene, &SceneMeshes) -> Result<Option<Vec<DVec3>>, String>,
) {
    let dir = tempfile::tempdir().expect("temp dir");
    let obj = dir.path().join("stress.obj");
    std::fs::write(&obj, STRESS_OBJ).expect("write the model");
    let (mut cases, mut failures) = (0, Vec::new());
    for (name, scene) in extremes(&obj) {
        let mut variants = vec![(String::new(), scene.clone())];
        if in_glass {
            let mut glass = scene;
            for o in &mut glass.objects {
                (o.material.mirror, o.material.transmission) = (Vec3::splat(0.5), Vec3::splat(0.5));
            }
            variants.push((" in glass".into(), glass));
        }
        for (variant, scene) in variants {
            cases += 1;
            match trace(&scene, &common::meshes(&scene)) {
                Ok(Some(values)) => {
                    if !values
                        .iter()
                        .all(|c| c.is_finite() && c.min_element() >= 0.0)
                    {
                        failures.push(format!("{name}{variant}: a NaN, an infinity or a negative"));
                    }
                }
                Ok(None) => failures.push(format!(
                    "{name}{variant}: cancelled, though nothing cancels"
                )),
                Err(e) => failures.push(format!("{name}{variant}: {e}")),
            }
        }
    }
    println!("{method}: {cases} extreme scenes");
    assert!(failures.is_empty(), "{method}:\n{}", failures.join("\n"));
}

/// Radiosity (Lambertian: mirror and glass change nothing) on every
/// extreme, coarse patches, 32×32: every patch's radiance and every pixel.
#[test]
fn radiosity_is_finite_on_every_extreme() {
    use shadelab::global::radiosity::{self, Settings};
    finite_on_every_extreme("radiosity", false, |scene, meshes| {
        let surfaces = radiosity::surfaces(scene, meshes).map_err(|e| e.to_string())?;
        let surface: f64 = surfaces.iter().map(radiosity::Surface::area).sum();
        let settings = Settings {
            max_patch_area: Some(surface / 150.0),
            ..Settings::default()
        };
        let progress = Progress::default();
        let done = radiosity::render(scene, meshes, 0.0, settings, (32, 32), &progress)
            .map_err(|e| e.to_string())?;
        Ok(done.map(|done| [done.solved.solution.radiance, done.image].concat()))
    });
}

/// Ray tracing at the deepest depth, 32×32.
#[test]
fn ray_tracing_is_finite_on_every_extreme() {
    use shadelab::global::raytrace::{self, MAX_DEPTH, Settings};
    finite_on_every_extreme("ray tracing", true, |scene, meshes| {
        let settings = Settings {
            depth: MAX_DEPTH,
            ..Settings::default()
        };
        let image = raytrace::render(scene, meshes, 0.0, settings, (32, 32), &Progress::default())
            .map_err(|e| e.to_string())?;
        Ok(image.map(|image| image.pixels))
    });
}

/// Path tracing at the deepest depth, so that Russian roulette alone ends
/// paths, 24×24, 4 samples: every pixel and its variance.
#[test]
fn path_tracing_is_finite_on_every_extreme() {
    use shadelab::global::pathtrace::{self, MAX_DEPTH, Settings};
    finite_on_every_extreme("path tracing", true, |scene, meshes| {
        let settings = Settings {
            samples: 4,
            depth: MAX_DEPTH,
            ..Settings::default()
        };
        let image = pathtrace::render(scene, meshes, 0.0, settings, (24, 24), &Progress::default())
            .map_err(|e| e.to_string())?;
        Ok(image.map(|image| [image.pixels, image.variances].concat()))
    });
}

/// Photon mapping at the deepest depth, 24×24, 5,000 photons, reading the
/// maps directly and through a final gather.
#[test]
fn photon_mapping_is_finite_on_every_extreme() {
    use shadelab::global::photon::{self, MAX_DEPTH, Settings};
    for final_gather in [0, 2] {
        let method = format!("photon mapping, final gather {final_gather}");
        finite_on_every_extreme(&method, true, |scene, meshes| {
            let settings = Settings {
                photons: 5_000,
                depth: MAX_DEPTH,
                final_gather,
                ..Settings::default()
            };
            let progress = Progress::default();
            let image = photon::render(scene, meshes, 0.0, &settings, (24, 24), &progress)
                .map_err(|e| e.to_string())?;
            Ok(image.map(|image| image.pixels))
        });
    }
}
