//! The limits of SPEC.md section 6, checked before a scene reaches a renderer.

use glam::Vec3;

use super::{
    Camera, Color, Light, LightKind, MAX_IOR, MAX_LIGHTS, MIN_IOR, Material, MeshSource, Object,
    Scene, Transform,
};

/// Largest accepted color channel and shininess: far past saturation, yet
/// small enough that no sum of `MAX_LIGHTS` terms overflows `f32`.
const MAX_COLOR: f32 = 1e6;
const MAX_SHININESS: f32 = 1e6;
const MAX_TESSELLATION: u32 = 512;
/// Object scales: wide enough for scenes from 10⁻³ to 10⁴ units, narrow
/// enough that normal matrices stay finite in f32.
const MIN_SCALE: f32 = 1e-6;
const MAX_SCALE: f32 = 1e6;
/// A plane's size and a torus's radii, bounded like `scale` so that every
/// shape builds: the smallest cells at the finest tessellation stay above
/// the degenerate-triangle threshold, and no coordinate overflows `f32`.
const MIN_SIZE: f32 = 1e-3;
const MAX_SIZE: f32 = 1e6;
/// A thinner tube than `major_radius / 1000` rounds into its ring in `f32`.
const MAX_TORUS_RATIO: f32 = 1e3;

/// Most triangles one scene may hold, procedural shapes and OBJ models
/// together (about 0.6 GB of meshes), checked before any mesh is built.
pub const MAX_SCENE_TRIANGLES: u64 = 20_000_000;

/// How many triangles `mesh`'s procedural builders make for `source` (at most: none
/// of them is degenerate at the sizes validation accepts, beyond the
/// sphere's poles counted out here), from its parameters alone; `None` for
/// an OBJ model, which is counted when read.
pub fn procedural_triangles(source: &MeshSource) -> Option<u64> {
    let cells = |u: u32, v: u32| 2 * u64::from(u) * u64::from(v);
    Some(match *source {
        MeshSource::Cube { tessellation } => 6 * cells(tessellation.max(1), tessellation.max(1)),
        MeshSource::Plane { tessellation, .. } => cells(tessellation.max(1), tessellation.max(1)),
        // One triangle of each cell at the two poles collapses.
        MeshSource::Sphere { tessellation } => {
            let n = u64::from(tessellation.max(2));
            4 * n * n - 4 * n
        }
        MeshSource::Torus { tessellation, .. } => {
            let n = tessellation.max(3);
            cells(2 * n, n)
        }
        MeshSource::Obj { .. } => return None,
    })
}

/// The first invalid value found: which field, and what it must be.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {rule}")]
pub struct ValidationError {
    /// A path into the scene, e.g. `lights[1].kc`.
    pub field: String,
    /// The rejected value, as written.
    pub value: String,
    /// The allowed range or rule.
    pub rule: String,
}

type Check = Result<(), ValidationError>;

fn fail(field: &str, value: impl std::fmt::Debug, rule: &str) -> Check {
    Err(ValidationError {
        field: field.to_owned(),
        value: format!("{value:?}"),
        rule: rule.to_owned(),
    })
}

fn in_range(field: &str, v: f32, lo: f32, hi: f32) -> Check {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        fail(field, v, &format!("must be a number from {lo} to {hi}"))
    }
}

fn positive(field: &str, v: f32) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        fail(field, v, "must be a finite number above 0")
    }
}

fn finite_vec(field: &str, v: Vec3) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        fail(field, v, "every component must be a finite number")
    }
}

fn color(field: &str, c: Color) -> Check {
    if c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= MAX_COLOR {
        Ok(())
    } else {
        fail(
            field,
            c,
            &format!("each channel must be a number from 0 to {MAX_COLOR:e}"),
        )
    }
}

fn direction(field: &str, v: Vec3) -> Check {
    finite_vec(field, v)?;
    if v.length_squared() > 1e-12 {
        Ok(())
    } else {
        fail(field, v, "must not be the zero vector")
    }
}

fn tessellation(field: &str, n: u32, min: u32) -> Check {
    if (min..=MAX_TESSELLATION).contains(&n) {
        Ok(())
    } else {
        fail(
            field,
            n,
            &format!("must be a whole number from {min} to {MAX_TESSELLATION}"),
        )
    }
}

impl Material {
    pub fn validate(&self, at: &str) -> Check {
        color(&format!("{at}.ambient"), self.ambient)?;
        color(&format!("{at}.diffuse"), self.diffuse)?;
        color(&format!("{at}.specular"), self.specular)?;
        color(&format!("{at}.emissive"), self.emissive)?;
        in_range(
            &format!("{at}.shininess"),
            self.shininess,
            0.0,
            MAX_SHININESS,
        )?;
        color(&format!("{at}.mirror"), self.mirror)?;
        color(&format!("{at}.transmission"), self.transmission)?;
        in_range(&format!("{at}.ior"), self.ior, MIN_IOR, MAX_IOR)
    }
}

impl MeshSource {
    fn validate(&self, at: &str) -> Check {
        match self {
            Self::Cube { tessellation: n } => tessellation(&format!("{at}.tessellation"), *n, 1),
            Self::Sphere { tessellation: n } => tessellation(&format!("{at}.tessellation"), *n, 2),
            Self::Plane {
                size,
                tessellation: n,
            } => {
                in_range(&format!("{at}.size"), *size, MIN_SIZE, MAX_SIZE)?;
                tessellation(&format!("{at}.tessellation"), *n, 1)
            }
            Self::Torus {
                major_radius,
                minor_radius,
                tessellation: n,
            } => {
                let (major, minor) = (*major_radius, *minor_radius);
                in_range(&format!("{at}.major_radius"), major, MIN_SIZE, MAX_SIZE)?;
                let thinnest = MIN_SIZE.max(major / MAX_TORUS_RATIO);
                if !(thinnest..major).contains(&minor) {
                    return fail(
                        &format!("{at}.minor_radius"),
                        minor,
                        &format!(
                            "must be from major_radius / {MAX_TORUS_RATIO} (and at least \
                             {MIN_SIZE}) to below major_radius: here from {thinnest} to below \
                             {major}"
                        ),
                    );
                }
                tessellation(&format!("{at}.tessellation"), *n, 3)
            }
            Self::Obj { path, .. } if path.as_os_str().is_empty() => {
                fail(&format!("{at}.path"), path, "must name an OBJ file")
            }
            Self::Obj { normals, .. } => in_range(
                &format!("{at}.normals.crease_deg"),
                normals.crease_deg,
                0.0,
                180.0,
            ),
        }
    }
}

impl Transform {
    fn validate(&self, at: &str) -> Check {
        finite_vec(&format!("{at}.translation"), self.translation)?;
        finite_vec(&format!("{at}.rotation_deg"), self.rotation_deg)?;
        let scale = self.scale;
        if scale.is_finite() && scale.min_element() >= MIN_SCALE && scale.max_element() <= MAX_SCALE
        {
            Ok(())
        } else {
            fail(
                &format!("{at}.scale"),
                scale,
                &format!("each component must be a number from {MIN_SCALE:e} to {MAX_SCALE:e}"),
            )
        }
    }
}

impl Object {
    fn validate(&self, at: &str) -> Check {
        self.mesh.validate(&format!("{at}.mesh"))?;
        self.transform.validate(&format!("{at}.transform"))?;
        self.material.validate(&format!("{at}.material"))
    }
}

impl Light {
    pub fn validate(&self, at: &str) -> Check {
        color(&format!("{at}.color"), self.color)?;
        color(&format!("{at}.ambient"), self.ambient)?;
        for (name, k) in [("kc", self.kc), ("kl", self.kl), ("kq", self.kq)] {
            in_range(&format!("{at}.{name}"), k, 0.0, f32::MAX)?;
        }
        if self.kc == 0.0 && self.kl == 0.0 && self.kq == 0.0 {
            return fail(
                &format!("{at}.kc"),
                0.0,
                "kc, kl and kq must not all be 0 (attenuation 1/(kc + kl·d + kq·d²))",
            );
        }
        match &self.kind {
            LightKind::Directional { direction: d } => {
                direction(&format!("{at}.kind.direction"), *d)?;
                if self.orbit.is_some() {
                    return fail(
                        &format!("{at}.orbit"),
                        "orbit",
                        "only point and spot lights can orbit",
                    );
                }
            }
            LightKind::Point { position } => finite_vec(&format!("{at}.kind.position"), *position)?,
            LightKind::Spot {
                position,
                direction: d,
                inner_deg,
                outer_deg,
                falloff,
            } => {
                finite_vec(&format!("{at}.kind.position"), *position)?;
                direction(&format!("{at}.kind.direction"), *d)?;
                in_range(&format!("{at}.kind.inner_deg"), *inner_deg, 0.0, 90.0)?;
                in_range(&format!("{at}.kind.outer_deg"), *outer_deg, 0.0, 90.0)?;
                in_range(&format!("{at}.kind.falloff"), *falloff, 0.0, 1e3)?;
            }
        }
        if let Some(orbit) = &self.orbit {
            finite_vec(&format!("{at}.orbit.center"), orbit.center)?;
            in_range(&format!("{at}.orbit.radius"), orbit.radius, 0.0, 1e6)?;
            in_range(&format!("{at}.orbit.height"), orbit.height, -1e6, 1e6)?;
            in_range(&format!("{at}.orbit.speed"), orbit.speed, -1e3, 1e3)?;
            in_range(&format!("{at}.orbit.phase"), orbit.phase, -1e6, 1e6)?;
        }
        Ok(())
    }
}

impl Camera {
    fn validate(&self) -> Check {
        finite_vec("camera.target", self.target)?;
        in_range("camera.yaw_deg", self.yaw_deg, -1e6, 1e6)?;
        in_range("camera.pitch_deg", self.pitch_deg, -89.9, 89.9)?;
        positive("camera.distance", self.distance)?;
        in_range("camera.fov_y_deg", self.fov_y_deg, 1.0, 170.0)?;
        positive("camera.near", self.near)?;
        if !(self.far.is_finite() && self.far > self.near) {
            return fail(
                "camera.far",
                self.far,
                "must be a finite number above camera.near",
            );
        }
        Ok(())
    }
}

impl Scene {
    /// Checks every value against SPEC.md section 6 and the editor's ranges,
    /// and the procedural shapes against [`MAX_SCENE_TRIANGLES`].
    pub fn validate(&self) -> Check {
        if self.objects.is_empty() {
            return fail("objects", "[]", "a scene needs at least one object");
        }
        for (i, object) in self.objects.iter().enumerate() {
            object.validate(&format!("objects[{i}]"))?;
        }
        self.check_triangle_budget(|_| 0).map_err(|(_, e)| e)?;
        if self.lights.len() > MAX_LIGHTS {
            return fail(
                "lights",
                self.lights.len(),
                &format!("at most {MAX_LIGHTS} lights"),
            );
        }
        for (i, light) in self.lights.iter().enumerate() {
            light.validate(&format!("lights[{i}]"))?;
        }
        self.camera.validate()?;
        color("background", self.background)
    }
}

impl Scene {
    /// Counts the objects' triangles against [`MAX_SCENE_TRIANGLES`] before
    /// any mesh is built: procedural shapes from their parameters, OBJ
    /// models by `obj_triangles` (a model's count once read, else 0: its
    /// loader is given what is left). Returns what is left, or the first
    /// object that goes over, with the error naming it.
    pub fn check_triangle_budget(
        &self,
        obj_triangles: impl Fn(&MeshSource) -> u64,
    ) -> Result<u64, (usize, ValidationError)> {
        let mut total = 0u64;
        for (i, object) in self.objects.iter().enumerate() {
            let (count, field) = match procedural_triangles(&object.mesh) {
                Some(count) => (count, "tessellation"),
                None => (obj_triangles(&object.mesh), "path"),
            };
            total += count;
            if total > MAX_SCENE_TRIANGLES {
                let rule = format!(
                    "brings the scene to {total} triangles, over its budget of \
                     {MAX_SCENE_TRIANGLES} (procedural shapes and OBJ models together)"
                );
                let error = ValidationError {
                    field: format!("objects[{i}].mesh.{field}"),
                    value: match &object.mesh {
                        MeshSource::Obj { path, .. } => format!("{path:?}"),
                        MeshSource::Cube { tessellation }
                        | MeshSource::Plane { tessellation, .. }
                        | MeshSource::Sphere { tessellation }
                        | MeshSource::Torus { tessellation, .. } => tessellation.to_string(),
                    },
                    rule,
                };
                return Err((i, error));
            }
        }
        Ok(MAX_SCENE_TRIANGLES - total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(scene: &Scene) -> String {
        scene.validate().expect_err("must be rejected").field
    }

    #[test]
    fn the_default_scene_is_valid() {
        assert_eq!(Scene::default().validate(), Ok(()));
    }

    #[test]
    fn bad_values_are_rejected_by_field() {
        let mut s = Scene::default();
        s.objects[1].material.diffuse.y = f32::NAN;
        assert_eq!(field_of(&s), "objects[1].material.diffuse");

        let mut s = Scene::default();
        s.objects[0].material.ambient.x = -0.1;
        assert_eq!(field_of(&s), "objects[0].material.ambient");

        let mut s = Scene::default();
        s.objects[0].material.shininess = -1.0;
        assert_eq!(field_of(&s), "objects[0].material.shininess");

        let mut s = Scene::default();
        (s.lights[1].kc, s.lights[1].kl, s.lights[1].kq) = (0.0, 0.0, 0.0);
        let err = s.validate().expect_err("all-zero attenuation");
        assert_eq!(err.field, "lights[1].kc");
        assert!(err.to_string().contains("must not all be 0"), "{err}");

        let mut s = Scene::default();
        s.lights[0] = Light::spot(Vec3::Y, -Vec3::Y, 10.0, 91.0, Vec3::ONE);
        let err = s.validate().expect_err("outer angle over 90");
        assert_eq!(err.field, "lights[0].kind.outer_deg");
        assert!(err.rule.contains("0 to 90"), "{err}");

        let mut s = Scene::default();
        s.lights[0] = Light::directional(Vec3::ZERO, Vec3::ONE);
        assert_eq!(field_of(&s), "lights[0].kind.direction");

        let mut s = Scene::default();
        s.lights[0] = Light::spot(Vec3::Y, Vec3::ZERO, 10.0, 20.0, Vec3::ONE);
        assert_eq!(field_of(&s), "lights[0].kind.direction");

        let s = Scene {
            lights: vec![Light::point(Vec3::Y, Vec3::ONE); MAX_LIGHTS + 1],
            ..Scene::default()
        };
        assert_eq!(field_of(&s), "lights");

        let mut s = Scene::default();
        s.camera.near = 0.0;
        assert_eq!(field_of(&s), "camera.near");

        let mut s = Scene::default();
        s.objects[1].transform.scale.z = 0.0;
        assert_eq!(field_of(&s), "objects[1].transform.scale");

        let mut s = Scene::default();
        s.objects[1].material.mirror.z = -0.5;
        assert_eq!(field_of(&s), "objects[1].material.mirror");

        let mut s = Scene::default();
        s.objects[0].material.transmission.x = f32::INFINITY;
        assert_eq!(field_of(&s), "objects[0].material.transmission");

        for ior in [0.0, -1.5, f32::NAN, 0.09, 10.5] {
            let mut s = Scene::default();
            s.objects[1].material.ior = ior;
            let err = s.validate().expect_err("ior out of range");
            assert_eq!(err.field, "objects[1].material.ior");
            assert_eq!(err.rule, "must be a number from 0.1 to 10", "{err}");
        }
        for crease_deg in [-1.0, 181.0, f32::NAN] {
            let mut s = Scene::default();
            s.objects[1].mesh = MeshSource::Obj {
                path: "model.obj".into(),
                part: None,
                normals: crate::scene::Normals {
                    crease_deg,
                    recompute: true,
                },
            };
            let err = s.validate().expect_err("crease out of range");
            assert_eq!(err.field, "objects[1].mesh.normals.crease_deg");
            assert_eq!(err.rule, "must be a number from 0 to 180", "{err}");
        }
        let mut s = Scene::default();
        s.objects[1].material.ior = 0.75;
        assert_eq!(s.validate(), Ok(()), "a bubble in water");
    }

    #[test]
    fn the_triangle_budget_counts_models_as_they_are_known() {
        let mut s = Scene::default();
        let left = MAX_SCENE_TRIANGLES - 2 * 32 * 32 - 6 * 2 * 8 * 8;
        assert_eq!(s.check_triangle_budget(|_| 0), Ok(left));
        s.objects[1].mesh = MeshSource::obj("model.obj", None);
        let left = MAX_SCENE_TRIANGLES - 2 * 32 * 32;
        assert_eq!(s.check_triangle_budget(|_| left), Ok(0));
        let (index, error) = s
            .check_triangle_budget(|_| left + 1)
            .expect_err("one too many");
        assert_eq!(index, 1);
        assert_eq!(
            error.to_string(),
            "objects[1].mesh.path = \"model.obj\": brings the scene to 20000001 triangles, over \
             its budget of 20000000 (procedural shapes and OBJ models together)"
        );
    }

    #[test]
    fn zero_shininess_and_hard_spot_edges_are_allowed() {
        let mut s = Scene::default();
        s.objects[0].material.shininess = 0.0;
        s.lights[0] = Light::spot(Vec3::Y, -Vec3::Y, 30.0, 30.0, Vec3::ONE);
        assert_eq!(s.validate(), Ok(()));
    }
}
