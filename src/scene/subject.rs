//! The object standing on the plane in the lecture's scene, and how a chosen
//! shape or model replaces it.

use std::ops::Range;

use glam::Vec3;

use super::{MeshSource, Object, Scene, Transform};

/// Index of the subject in the default scene: the cube (the plane is 0).
pub const SUBJECT: usize = 1;

/// What stands on the plane.
#[derive(Clone, Debug, PartialEq)]
pub enum Subject {
    Cube,
    Sphere,
    Torus,
    /// A model file; it is scaled and set on the plane once its mesh is known.
    Obj(std::path::PathBuf),
}

impl Subject {
    /// `cube-on-plane`, `sphere`, `torus`, or a path.
    pub fn parse(name: &str) -> Self {
        match name {
            "cube-on-plane" | "cube" => Self::Cube,
            "sphere" => Self::Sphere,
            "torus" => Self::Torus,
            path => Self::Obj(path.into()),
        }
    }

    /// The subject a scene shows, judged by its mesh source.
    pub fn of(scene: &Scene) -> Option<Self> {
        Some(match &scene.objects.get(SUBJECT)?.mesh {
            MeshSource::Cube { .. } => Self::Cube,
            MeshSource::Sphere { .. } => Self::Sphere,
            MeshSource::Torus { .. } => Self::Torus,
            MeshSource::Obj { path, .. } => Self::Obj(path.clone()),
            MeshSource::Plane { .. } => return None,
        })
    }
}

/// Puts `subject` on the plane in the cube's place. A procedural shape rests
/// on the plane at once; a model needs [`rest_on_plane`] once it is loaded.
pub fn set_subject(scene: &mut Scene, subject: &Subject) {
    let defaults = Scene::default();
    if scene.objects.len() <= SUBJECT {
        scene.objects.truncate(1);
        scene.objects.push(defaults.objects[SUBJECT].clone());
    }
    // A model split by material stands as several objects: keep one.
    let parts = subject_range(scene);
    scene.objects.drain(parts.start + 1..parts.end);
    let object = &mut scene.objects[SUBJECT];
    let (name, mesh, transform) = match subject {
        Subject::Cube => (
            "cube".to_owned(),
            defaults.objects[SUBJECT].mesh.clone(),
            defaults.objects[SUBJECT].transform.clone(),
        ),
        Subject::Sphere => (
            "sphere".to_owned(),
            MeshSource::Sphere { tessellation: 32 },
            Transform::at(Vec3::Y),
        ),
        Subject::Torus => (
            "torus".to_owned(),
            MeshSource::Torus {
                major_radius: 1.0,
                minor_radius: 0.35,
                tessellation: 32,
            },
            Transform::at(Vec3::Y * 0.35),
        ),
        Subject::Obj(path) => (
            path.file_stem()
                .map_or_else(|| "model".to_owned(), |s| s.to_string_lossy().into_owned()),
            MeshSource::obj(path.clone(), None),
            Transform::default(),
        ),
    };
    object.name = name;
    object.mesh = mesh;
    object.transform = transform;
}

/// The objects that make the subject: one, or a model's material parts.
pub fn subject_range(scene: &Scene) -> Range<usize> {
    let model = |object: &Object| match &object.mesh {
        MeshSource::Obj { path, part, .. } => Some((path.clone(), part.is_some())),
        _ => None,
    };
    let Some(first) = scene.objects.get(SUBJECT) else {
        return SUBJECT..SUBJECT;
    };
    let end = match model(first) {
        Some((path, true)) => {
            SUBJECT
                + scene.objects[SUBJECT..]
                    .iter()
                    .take_while(|o| model(o) == Some((path.clone(), true)))
                    .count()
        }
        _ => SUBJECT + 1,
    };
    SUBJECT..end
}

/// Scales the subject uniformly to 2 units across its largest extent, sets
/// it on the plane (y = 0), centred, and frames the camera on it. `min` and
/// `max` are its mesh's local bounds.
pub fn rest_on_plane(scene: &mut Scene, min: Vec3, max: Vec3) {
    if scene.objects.len() <= SUBJECT {
        return;
    }
    let scale = 2.0 / (max - min).max_element().max(f32::MIN_POSITIVE);
    let center = (min + max) * 0.5;
    let transform = Transform {
        translation: Vec3::new(-center.x, -min.y, -center.z) * scale,
        rotation_deg: Vec3::ZERO,
        scale: Vec3::splat(scale),
    };
    let world = transform.world_from_local();
    for index in subject_range(scene) {
        scene.objects[index].transform = transform.clone();
    }
    scene
        .camera
        .frame(world.transform_point3(min), world.transform_point3(max));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_is_scaled_onto_the_plane_and_framed() {
        let mut scene = Scene::default();
        set_subject(&mut scene, &Subject::parse("teapot.obj"));
        assert_eq!(Subject::of(&scene), Some(Subject::Obj("teapot.obj".into())));
        rest_on_plane(
            &mut scene,
            Vec3::new(-10.0, 5.0, -2.0),
            Vec3::new(10.0, 9.0, 2.0),
        );
        let world = scene.objects[SUBJECT].transform.world_from_local();
        let low = world.transform_point3(Vec3::new(0.0, 5.0, 0.0));
        let wide = world.transform_point3(Vec3::new(10.0, 7.0, 0.0));
        assert!(
            low.abs().max_element() < 1e-6,
            "bottom centre at the origin: {low}"
        );
        assert!(
            (wide.x - 1.0).abs() < 1e-6,
            "20 units across become 2: {wide}"
        );
        // 4 units tall become 0.4: the camera looks at the middle.
        let target = scene.camera.target;
        assert!(
            (target - Vec3::new(0.0, 0.2, 0.0)).length() < 1e-6,
            "{target}"
        );
    }

    #[test]
    fn shapes_replace_the_cube() {
        let mut scene = Scene::default();
        for subject in [Subject::Sphere, Subject::Torus, Subject::Cube] {
            set_subject(&mut scene, &subject);
            assert_eq!(Subject::of(&scene), Some(subject));
            assert_eq!(scene.validate(), Ok(()));
        }
        assert_eq!(scene, Scene::default());
    }
}
