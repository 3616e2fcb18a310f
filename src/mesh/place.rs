//! A model read from an OBJ file, set in the scene as the lecture's subject.

use super::mtl::material_from_obj;
use super::obj::LoadedObj;
use crate::scene::subject::{SUBJECT, rest_on_plane};
use crate::scene::{MeshSource, Object, Scene};

/// Sets a freshly loaded model on the plane: one object per material of its
/// MTL (with that material), or the whole model when it has none; scaled,
/// set on the plane and framed as [`rest_on_plane`] does.
pub fn place_model(scene: &mut Scene, loaded: &LoadedObj) {
    let Some(subject) = scene.objects.get(SUBJECT).cloned() else {
        return;
    };
    if let MeshSource::Obj {
        path,
        part: None,
        normals,
    } = &subject.mesh
        && !loaded.parts.is_empty()
    {
        let parts = loaded.parts.iter().map(|part| Object {
            name: if part.material.name.is_empty() {
                subject.name.clone()
            } else {
                format!("{}: {}", subject.name, part.material.name)
            },
            mesh: MeshSource::Obj {
                path: path.clone(),
                part: Some(part.material.name.clone()),
                normals: *normals,
            },
            transform: subject.transform.clone(),
            material: if part.material.name.is_empty() {
                subject.material.clone()
            } else {
                material_from_obj(&part.material)
            },
        });
        scene
            .objects
            .splice(SUBJECT..SUBJECT + 1, parts.collect::<Vec<_>>());
    }
    let (min, max) = loaded.mesh.bounds();
    rest_on_plane(scene, min, max);
}
