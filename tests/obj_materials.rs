//! An OBJ with its MTL applies its materials per object: the model is split
//! by `usemtl`, each part with its material, in the CLI, the renderers and
//! the editor.

mod common;

use std::path::{Path, PathBuf};

use common::{compare, cpu, gpu_rgba8, vulkan_renderer};
use glam::Vec3;
use shadelab::mesh::load_obj;
use shadelab::mesh::with_object;
use shadelab::scene::subject::{SUBJECT, Subject, set_subject, subject_range};
use shadelab::scene::{MeshSource, Scene};

fn model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/models/two_materials.obj")
}

#[test]
fn the_loader_splits_a_model_by_material() {
    let loaded = load_obj(&model()).expect("loads");
    assert_eq!(loaded.mesh.triangle_count(), 12);
    let parts: Vec<(&str, usize)> = loaded
        .parts
        .iter()
        .map(|p| (p.material.name.as_str(), p.mesh.triangle_count()))
        .collect();
    assert_eq!(parts, vec![("red", 2), ("blue", 10)]);
    // The parts keep the whole model's normals, holding only the vertices
    // their faces use: the cube's corners split at its 90° edges (past the
    // default 30° crease angle), 4 for the red face, 4 for each blue one.
    let whole = &loaded.mesh;
    let vertices: Vec<usize> = loaded
        .parts
        .iter()
        .map(|p| p.mesh.positions.len())
        .collect();
    assert_eq!(vertices, [4, 20]);
    for part in &loaded.parts {
        for (position, normal) in part.mesh.positions.iter().zip(&part.mesh.normals) {
            let in_whole = whole
                .positions
                .iter()
                .zip(&whole.normals)
                .any(|(p, n)| p == position && (*n - *normal).length() < 1e-6);
            assert!(
                in_whole,
                "{position} with {normal} is not a vertex of the whole"
            );
        }
    }
}

#[test]
fn a_model_on_the_plane_gets_one_object_per_material() {
    let (scene, meshes) = with_object(Scene::default(), model().to_str()).expect("loads");
    assert_eq!(subject_range(&scene), SUBJECT..SUBJECT + 2);
    let red = &scene.objects[SUBJECT];
    let blue = &scene.objects[SUBJECT + 1];
    assert_eq!(red.name, "two_materials: red");
    assert_eq!(red.material.diffuse, Vec3::new(0.8, 0.1, 0.1));
    assert_eq!(
        red.material.shininess,
        "96.078431".parse::<f32>().expect("a number")
    );
    assert_eq!(blue.material.specular, Vec3::ZERO, "illum 1: no specular");
    assert_eq!(red.transform, blue.transform, "one model, one placement");
    assert_eq!(
        meshes.0[SUBJECT].triangle_count() + meshes.0[SUBJECT + 1].triangle_count(),
        12
    );
    assert_eq!(scene.validate(), Ok(()));

    // The parts render on the GPU as on the CPU reference.
    let mut renderer = vulkan_renderer();
    let c = compare(&gpu_rgba8(&mut renderer, &scene, 128), &cpu(&scene, 128), 2);
    assert!(c.mismatched_interior.is_empty(), "{c:?}");

    // Another subject replaces all the parts.
    let mut scene = scene;
    set_subject(&mut scene, &Subject::Sphere);
    assert_eq!(scene.objects.len(), 2);
    assert!(matches!(
        scene.objects[SUBJECT].mesh,
        MeshSource::Sphere { .. }
    ));
}

#[test]
fn an_unknown_part_is_an_error_naming_it() {
    let mut scene = Scene::default();
    scene.objects[SUBJECT].mesh = MeshSource::obj(model(), Some("green".into()));
    let error = shadelab::mesh::SceneMeshes::build(&scene).expect_err("no green faces");
    assert!(error.to_string().contains("\"green\""), "{error}");
}
