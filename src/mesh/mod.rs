//! CPU meshes: an indexed triangle list with per-vertex normals (and optional
//! colors), built by the procedural generators or the OBJ loader, and the
//! unwelded per-corner stream that both renderers draw.

mod indexed;
pub mod mtl;
mod normals;
mod obj;
mod place;
mod procedural;

use std::sync::Arc;

pub use indexed::{Corner, Mesh, MeshError, unit_or_zero};
pub use obj::{
    LoadedObj, MAX_LIBRARY_MATERIALS, MAX_MTL_BYTES, ObjError, ObjErrorKind, ObjMaterial, load_obj,
    parse_mtl,
};
pub use place::place_model;
pub use procedural::{cube, plane, sphere, torus};

use obj::load_obj_within;

use crate::scene::subject::{SUBJECT, Subject, set_subject};
use crate::scene::validate::{MAX_SCENE_TRIANGLES, ValidationError, procedural_triangles};
use crate::scene::{MeshSource, Scene};

/// Why an object's mesh could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Obj(#[from] ObjError),
    #[error("the shape cannot be built: {0}")]
    Shape(#[from] MeshError),
    #[error(transparent)]
    Budget(#[from] ValidationError),
}

/// Builds the mesh an object's source describes, an OBJ model within the
/// whole [`MAX_SCENE_TRIANGLES`].
pub fn build_mesh(source: &MeshSource) -> Result<Mesh, BuildError> {
    build_with(source, &mut Vec::new(), MAX_SCENE_TRIANGLES)
}

/// [`build_mesh`], reading each OBJ file once into `models` however many
/// of its parts are asked for, with `left` triangles left in the budget.
fn build_with(
    source: &MeshSource,
    models: &mut Vec<LoadedObj>,
    left: u64,
) -> Result<Mesh, BuildError> {
    Ok(match source {
        MeshSource::Cube { tessellation } => cube(*tessellation)?,
        MeshSource::Plane { size, tessellation } => plane(*size, *tessellation)?,
        MeshSource::Sphere { tessellation } => sphere(*tessellation)?,
        MeshSource::Torus {
            major_radius,
            minor_radius,
            tessellation,
        } => torus(*major_radius, *minor_radius, *tessellation)?,
        MeshSource::Obj {
            path,
            part,
            normals,
        } => {
            let index = match models.iter().position(|m| m.path == *path) {
                Some(index) => index,
                None => {
                    // The model is read whole, so the whole must fit.
                    models.push(load_obj_within(path, left)?);
                    models.len() - 1
                }
            };
            let mesh = models[index].mesh_with(part.as_deref(), *normals)?;
            // A model read for an earlier object may not fit what is left.
            if mesh.triangle_count() as u64 > left {
                return Err(ObjError::too_many_triangles(path, left).into());
            }
            mesh
        }
    })
}

/// The meshes of a scene's objects, in object order.
#[derive(Clone, Debug)]
pub struct SceneMeshes(pub Vec<Arc<Mesh>>);

/// An object whose mesh could not be built.
#[derive(Debug, thiserror::Error)]
#[error("object {index} ({name:?}): {source}")]
pub struct SceneMeshError {
    pub index: usize,
    pub name: String,
    #[source]
    pub source: BuildError,
}

impl SceneMeshes {
    /// Builds every object's mesh within [`MAX_SCENE_TRIANGLES`]: the
    /// procedural shapes are counted from their parameters, then the OBJ
    /// models are read within what is left, and only then are the shapes
    /// built, so that a scene over the budget fails before it costs memory.
    pub fn build(scene: &Scene) -> Result<Self, SceneMeshError> {
        let error = |index: usize, source| SceneMeshError {
            index,
            name: scene.objects[index].name.clone(),
            source,
        };
        let mut left = scene
            .check_triangle_budget(|_| 0)
            .map_err(|(index, e)| error(index, e.into()))?;
        let mut models = Vec::new();
        let mut built = vec![None; scene.objects.len()];
        for (index, object) in scene.objects.iter().enumerate() {
            if procedural_triangles(&object.mesh).is_none() {
                let mesh =
                    build_with(&object.mesh, &mut models, left).map_err(|e| error(index, e))?;
                left -= mesh.triangle_count() as u64;
                built[index] = Some(Arc::new(mesh));
            }
        }
        scene
            .objects
            .iter()
            .zip(built)
            .enumerate()
            .map(|(index, (object, built))| match built {
                Some(mesh) => Ok(mesh),
                None => build_with(&object.mesh, &mut models, left)
                    .map(Arc::new)
                    .map_err(|e| error(index, e)),
            })
            .collect::<Result<_, _>>()
            .map(Self)
    }

    /// Total triangle count, for status lines.
    pub fn triangle_count(&self) -> usize {
        self.0.iter().map(|m| m.triangle_count()).sum()
    }
}

/// `scene` with `object` (if given) standing on the plane, framed by the
/// camera, and its meshes.
pub fn with_object(
    mut scene: Scene,
    object: Option<&str>,
) -> Result<(Scene, SceneMeshes), SceneMeshError> {
    if let Some(subject) = object.map(Subject::parse) {
        set_subject(&mut scene, &subject);
        if let Subject::Obj(path) = &subject {
            let loaded = load_obj(path).map_err(|source| SceneMeshError {
                index: SUBJECT,
                name: scene.objects[SUBJECT].name.clone(),
                source: source.into(),
            })?;
            place_model(&mut scene, &loaded);
        }
    }
    let meshes = SceneMeshes::build(&scene)?;
    Ok((scene, meshes))
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    #[test]
    fn degenerate_triangles_are_dropped_and_counted() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X * 2.0];
        let mesh = Mesh::new(positions, None, None, vec![[0, 1, 2], [0, 1, 3], [2, 2, 1]])
            .expect("one good triangle");
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(mesh.dropped_degenerate, 2);
        assert_eq!(mesh.normals[0], Vec3::Z);
    }

    #[test]
    fn invalid_input_is_an_error() {
        let tri = vec![[0, 1, 2]];
        let ok = || vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        let nan = vec![Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Y];
        assert_eq!(
            Mesh::new(nan, None, None, tri.clone()),
            Err(MeshError::NonFinitePosition { index: 1 })
        );
        assert!(matches!(
            Mesh::new(ok(), None, None, vec![[0, 1, 3]]),
            Err(MeshError::IndexOutOfRange { index: 3, .. })
        ));
        assert!(matches!(
            Mesh::new(ok(), Some(vec![Vec3::Z]), None, tri.clone()),
            Err(MeshError::LengthMismatch { .. })
        ));
        assert!(matches!(
            Mesh::new(ok(), None, Some(vec![-Vec3::ONE; 3]), tri),
            Err(MeshError::BadColor { index: 0 })
        ));
        assert_eq!(
            Mesh::new(ok(), None, None, vec![]),
            Err(MeshError::Empty { dropped: 0 })
        );
    }

    #[test]
    fn zero_vertex_normals_fall_back_to_the_face_normal() {
        let mesh = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            Some(vec![Vec3::ZERO, Vec3::Y, Vec3::Y]),
            None,
            vec![[0, 1, 2]],
        )
        .expect("valid");
        let corners: Vec<Corner> = mesh.corners().collect();
        assert_eq!(corners[0].normal, Vec3::Z);
        assert_eq!(corners[1].normal, Vec3::Y);
        assert_eq!(corners[2].centroid, Vec3::new(1.0, 1.0, 0.0) / 3.0);
        assert_eq!(corners[0].color, Vec3::ONE);
    }
}
