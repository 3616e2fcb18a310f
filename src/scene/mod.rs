//! What is drawn: plain data, no GPU objects. Validated against SPEC.md
//! section 6 before it reaches a renderer.

pub mod preset;
pub mod subject;
pub mod validate;

use std::path::PathBuf;

use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// The most lights a scene may hold (the GPU's fixed light array).
pub const MAX_LIGHTS: usize = 16;

/// Indices of refraction: every real dielectric lies from 1 (air) to about
/// 4 (germanium in the infrared), and a relative index below 1 (a bubble in
/// water, 0.75) is meaningful too; past these bounds refraction is all but
/// total internal reflection or a grazing ray, and no material needs them.
pub const MIN_IOR: f32 = 0.1;
pub const MAX_IOR: f32 = 10.0;

/// An RGB color: display values in the classic encoding, each channel `>= 0`.
pub type Color = Vec3;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Material {
    pub ambient: Color,
    pub diffuse: Color,
    pub specular: Color,
    pub emissive: Color,
    /// The specular exponent `s >= 0`.
    pub shininess: f32,
    /// Multiply `Kd` and `Ka` by the mesh's vertex colors where it has them.
    pub use_vertex_colors: bool,
    /// `Km`: the weight of perfect mirror reflection (SPEC.md 8.1), for the
    /// global methods; the local modes ignore it. Written only when not 0,
    /// as are `transmission` and `ior` when at their defaults, so that a
    /// file that uses none of them stays readable by a version-1 shadelab.
    #[serde(skip_serializing_if = "is_black")]
    pub mirror: Color,
    /// `Kt`: the weight of perfect refraction by Snell's law (SPEC.md 8.1).
    #[serde(skip_serializing_if = "is_black")]
    pub transmission: Color,
    /// Index of refraction of the inside relative to the outside, for `Kt`.
    #[serde(skip_serializing_if = "is_default_ior")]
    pub ior: f32,
}

/// Glass's index of refraction: the default `ior` (SPEC.md 8.1).
pub const DEFAULT_IOR: f32 = 1.5;

fn is_black(c: &Color) -> bool {
    *c == Vec3::ZERO
}

fn is_default_ior(ior: &f32) -> bool {
    *ior == DEFAULT_IOR
}

impl Default for Material {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::splat(0.5),
            emissive: Vec3::ZERO,
            shininess: 32.0,
            use_vertex_colors: false,
            mirror: Vec3::ZERO,
            transmission: Vec3::ZERO,
            ior: DEFAULT_IOR,
        }
    }
}

/// How far past 1 a channel of `Kd + Ks + Km + Kt` may go before it is
/// named: the decimals a file writes (0.6 + 0.4) sum to 1 only within
/// `f32`'s rounding.
const ENERGY_TOLERANCE: f32 = 1e-5;

impl Material {
    /// SPEC.md 8.1's energy rule in words: `None` when `Kd + Ks + Km + Kt`,
    /// the share of the arriving light that the material sends on, is at
    /// most 1 in every channel; else the sum and the channels over 1. The
    /// local modes do not care; under the global methods such a material
    /// adds light that no emitter gave.
    pub fn energy_warning(&self) -> Option<String> {
        let sum = self.diffuse + self.specular + self.mirror + self.transmission;
        let over: Vec<&str> = ["r", "g", "b"]
            .into_iter()
            .zip(sum.to_array())
            .filter(|&(_, x)| x > 1.0 + ENERGY_TOLERANCE)
            .map(|(channel, _)| channel)
            .collect();
        if over.is_empty() {
            return None;
        }
        let channels = match over.as_slice() {
            [one] => format!("channel {one}"),
            [first, second] => format!("channels {first} and {second}"),
            _ => "every channel".to_owned(),
        };
        let round = |x: f32| (x * 1000.0).round() / 1000.0;
        Some(format!(
            "reflects more light than it receives: Kd + Ks + Km + Kt = ({}, {}, {}), over 1 in \
             {channels}",
            round(sum.x),
            round(sum.y),
            round(sum.z)
        ))
    }

    /// Whether it uses a field that preset version 1 does not have
    /// (`mirror`, `transmission`, `ior`).
    pub fn needs_version_2(&self) -> bool {
        !is_black(&self.mirror) || !is_black(&self.transmission) || !is_default_ior(&self.ior)
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpecularModel {
    /// `max(0, N·H)^s`
    #[default]
    BlinnPhong,
    /// `max(0, R·V)^s`
    Phong,
}

impl SpecularModel {
    /// What the editor and the command line call it.
    pub fn name(self) -> &'static str {
        match self {
            Self::BlinnPhong => "Blinn-Phong",
            Self::Phong => "Phong",
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShadingMode {
    /// One color per triangle, at its centroid with its face normal.
    Flat,
    /// Per vertex, the clamped colors interpolated.
    #[default]
    Gouraud,
    /// Per fragment, with the interpolated normal.
    Phong,
}

impl ShadingMode {
    pub const ALL: [Self; 3] = [Self::Flat, Self::Gouraud, Self::Phong];

    /// What the editor and the command line call it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Flat => "Flat",
            Self::Gouraud => "Gouraud",
            Self::Phong => "Phong",
        }
    }

    /// The next mode in the lecture's space-bar cycle Flat → Gouraud → Phong → Flat.
    pub fn next(self) -> Self {
        match self {
            Self::Flat => Self::Gouraud,
            Self::Gouraud => Self::Phong,
            Self::Phong => Self::Flat,
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutputEncoding {
    /// The clamped color written as it is (fixed-function pipelines).
    #[default]
    Classic,
    /// The clamped color treated as linear and encoded to sRGB.
    Srgb,
}

/// Which terms of the sum the image shows: all of them, or one alone (the
/// lecture's "ambient + diffuse + specular = result" picture).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TermView {
    #[default]
    Full,
    Emissive,
    Ambient,
    Diffuse,
    Specular,
}

impl TermView {
    pub const ALL: [Self; 5] = [
        Self::Full,
        Self::Emissive,
        Self::Ambient,
        Self::Diffuse,
        Self::Specular,
    ];

    /// What the editor calls it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Full => "Full color",
            Self::Emissive => "Emissive only",
            Self::Ambient => "Ambient only",
            Self::Diffuse => "Diffuse only",
            Self::Specular => "Specular only",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LightKind {
    /// Parallel light travelling along `direction`.
    Directional { direction: Vec3 },
    /// Light from `position` in every direction.
    Point { position: Vec3 },
    /// Light from `position` along `direction`, full inside `inner_deg`,
    /// none outside `outer_deg` (half-angles), blended with `falloff`.
    Spot {
        position: Vec3,
        direction: Vec3,
        inner_deg: f32,
        outer_deg: f32,
        #[serde(default = "default_falloff")]
        falloff: f32,
    },
}

fn default_falloff() -> f32 {
    1.0
}

/// A circular path around `center` in a horizontal plane `height` above it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Orbit {
    pub center: Vec3,
    pub radius: f32,
    pub height: f32,
    /// Angular speed in radians per second (positive: counter-clockwise seen from above).
    pub speed: f32,
    /// Angle at time 0, in radians.
    pub phase: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        Self {
            center: Vec3::ZERO,
            radius: 3.0,
            height: 2.0,
            speed: 1.0,
            phase: 0.0,
        }
    }
}

impl Orbit {
    pub fn position_at(&self, time: f32) -> Vec3 {
        self.at_angle(self.phase + self.speed * time)
    }

    /// The point of the path at `angle` radians (0 on +X, counter-clockwise
    /// seen from above).
    pub fn at_angle(&self, angle: f32) -> Vec3 {
        self.center
            + Vec3::new(
                self.radius * angle.cos(),
                self.height,
                -self.radius * angle.sin(),
            )
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Light {
    #[serde(default = "default_true")]
    pub enabled: bool,
    #[serde(default = "default_light_color")]
    pub color: Color,
    #[serde(default)]
    pub ambient: Color,
    #[serde(default = "default_kc")]
    pub kc: f32,
    #[serde(default)]
    pub kl: f32,
    #[serde(default)]
    pub kq: f32,
    pub kind: LightKind,
    /// Moves a point or spot light's position along a circle over time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Orbit>,
}

fn default_true() -> bool {
    true
}
fn default_light_color() -> Color {
    Vec3::ONE
}
fn default_kc() -> f32 {
    1.0
}

impl Light {
    pub fn point(position: Vec3, color: Color) -> Self {
        Self {
            enabled: true,
            color,
            ambient: Vec3::ZERO,
            kc: 1.0,
            kl: 0.0,
            kq: 0.0,
            kind: LightKind::Point { position },
            orbit: None,
        }
    }

    pub fn directional(direction: Vec3, color: Color) -> Self {
        Self {
            kind: LightKind::Directional { direction },
            ..Self::point(Vec3::ZERO, color)
        }
    }

    pub fn spot(
        position: Vec3,
        direction: Vec3,
        inner_deg: f32,
        outer_deg: f32,
        color: Color,
    ) -> Self {
        Self {
            kind: LightKind::Spot {
                position,
                direction,
                inner_deg,
                outer_deg,
                falloff: 1.0,
            },
            ..Self::point(Vec3::ZERO, color)
        }
    }

    /// Where the light is at `time` seconds: its orbit's position if it has
    /// one, else its own (`None` for a directional light).
    pub fn position_at(&self, time: f32) -> Option<Vec3> {
        match (&self.kind, &self.orbit) {
            (LightKind::Directional { .. }, _) => None,
            (_, Some(orbit)) => Some(orbit.position_at(time)),
            (LightKind::Point { position } | LightKind::Spot { position, .. }, None) => {
                Some(*position)
            }
        }
    }
}

/// An orbit camera around `target`; angles in degrees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Camera {
    pub target: Vec3,
    /// Rotation about +Y; 0 looks from +Z towards the target.
    pub yaw_deg: f32,
    /// Elevation above the horizontal plane through the target.
    pub pitch_deg: f32,
    pub distance: f32,
    /// The field of view across the image's shorter side, in degrees: the
    /// vertical one in a landscape or square image, the horizontal one in a
    /// portrait image, so that a narrow window keeps the scene in view.
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Default for Camera {
    /// Far enough that the lecture scene's two orbits stay in view all the
    /// way round at the editor's default size.
    fn default() -> Self {
        Self {
            target: Vec3::new(0.0, 0.8, 0.0),
            yaw_deg: 30.0,
            pitch_deg: 25.0,
            distance: 8.0,
            fov_y_deg: 45.0,
            near: 0.05,
            far: 200.0,
        }
    }
}

impl Camera {
    pub fn eye(&self) -> Vec3 {
        let (yaw, pitch) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        self.target
            + self.distance
                * Vec3::new(
                    pitch.cos() * yaw.sin(),
                    pitch.sin(),
                    pitch.cos() * yaw.cos(),
                )
    }

    pub fn view_from_world(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, Vec3::Y)
    }

    /// wgpu's clip space: depth in `[0, 1]`.
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.vertical_fov(aspect), aspect, self.near, self.far)
    }

    /// The vertical field of view in radians of an image `aspect` (width
    /// over height) wide: [`Camera::fov_y_deg`], widened in a portrait image
    /// so that it spans the width instead.
    pub fn vertical_fov(&self, aspect: f32) -> f32 {
        let fov = self.fov_y_deg.to_radians();
        if aspect >= 1.0 || aspect.is_nan() || aspect <= 0.0 {
            return fov;
        }
        2.0 * ((fov * 0.5).tan() / aspect).atan()
    }

    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        self.clip_from_view(aspect) * self.view_from_world()
    }

    /// Points the camera at a box so that its bounding sphere fills the view.
    pub fn frame(&mut self, min: Vec3, max: Vec3) {
        let radius = ((max - min).length() * 0.5).max(1e-3);
        self.target = (min + max) * 0.5;
        self.distance = radius / (self.fov_y_deg.to_radians() * 0.5).sin() * 1.1;
        self.near = (self.distance - radius * 1.5).max(self.distance * 1e-3);
        self.far = self.far.max(self.distance + radius * 4.0);
    }
}

/// Where an object's triangles come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MeshSource {
    /// A unit cube centred on the origin, each face `tessellation²` cells.
    Cube { tessellation: u32 },
    /// A square of side `size` in the XZ plane facing +Y.
    Plane { size: f32, tessellation: u32 },
    /// A unit-radius UV sphere: `tessellation` rings, twice as many segments.
    Sphere { tessellation: u32 },
    /// A torus around +Y.
    Torus {
        major_radius: f32,
        minor_radius: f32,
        tessellation: u32,
    },
    /// A Wavefront OBJ file: all of it, or the faces of one of its
    /// materials (`usemtl`; "" for the faces without one).
    Obj {
        path: PathBuf,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        part: Option<String>,
        /// How its vertex normals are made where the file has none. Written
        /// only when not the default, so that such a file stays version 1.
        #[serde(default, skip_serializing_if = "Normals::is_default")]
        normals: Normals,
    },
}

/// The crease angle where a file has no normals and none was asked for.
pub const DEFAULT_CREASE_DEG: f32 = 30.0;

/// How a model's vertex normals are generated: smooth, except across an
/// edge whose two faces meet at more than `crease_deg` (the angle between
/// their normals), which stays sharp. Used where the file has no normals,
/// or everywhere with `recompute`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Normals {
    /// Degrees, 0 (every face flat) to 180 (smooth everywhere).
    pub crease_deg: f32,
    /// Generate normals even where the file has its own.
    pub recompute: bool,
}

impl Default for Normals {
    fn default() -> Self {
        Self {
            crease_deg: DEFAULT_CREASE_DEG,
            recompute: false,
        }
    }
}

impl Normals {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

impl MeshSource {
    /// An OBJ file, or one material's part of it, with default normals.
    pub fn obj(path: impl Into<PathBuf>, part: Option<String>) -> Self {
        Self::Obj {
            path: path.into(),
            part,
            normals: Normals::default(),
        }
    }
}

/// Scale, then rotate (XYZ Euler, degrees), then translate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Transform {
    pub translation: Vec3,
    pub rotation_deg: Vec3,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            translation: Vec3::ZERO,
            rotation_deg: Vec3::ZERO,
            scale: Vec3::ONE,
        }
    }
}

impl Transform {
    pub fn at(translation: Vec3) -> Self {
        Self {
            translation,
            ..Self::default()
        }
    }

    pub fn world_from_local(&self) -> Mat4 {
        let r = self.rotation_deg;
        Mat4::from_scale_rotation_translation(
            self.scale,
            Quat::from_euler(
                EulerRot::XYZ,
                r.x.to_radians(),
                r.y.to_radians(),
                r.z.to_radians(),
            ),
            self.translation,
        )
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    pub name: String,
    pub mesh: MeshSource,
    #[serde(default)]
    pub transform: Transform,
    #[serde(default)]
    pub material: Material,
}

/// How the viewport lights the scene: the local model or one of the
/// global ones (SPEC.md section 8). In a preset, the method the editor
/// opens the scene in, named as `--method` names it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Method {
    /// The local model, on the GPU (Flat, Gouraud, Phong).
    #[default]
    #[serde(rename = "local")]
    Local,
    /// The lecture's full matrix (SPEC.md 8.2).
    #[serde(rename = "radiosity")]
    Radiosity,
    /// Whitted's recursive ray tracing (SPEC.md 8.3).
    #[serde(rename = "raytrace")]
    RayTracing,
    /// Monte Carlo path tracing, progressive (SPEC.md 8.4).
    #[serde(rename = "path")]
    PathTracing,
    /// Jensen's photon mapping (SPEC.md 8.5).
    #[serde(rename = "photon")]
    PhotonMapping,
}

impl Method {
    pub const ALL: [Self; 5] = [
        Self::Local,
        Self::Radiosity,
        Self::RayTracing,
        Self::PathTracing,
        Self::PhotonMapping,
    ];

    /// The next in [`Method::ALL`], round (the M key).
    pub fn next(self) -> Self {
        let i = Self::ALL.iter().position(|&m| m == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Local => "Local",
            Self::Radiosity => "Radiosity",
            Self::RayTracing => "Ray tracing",
            Self::PathTracing => "Path tracing",
            Self::PhotonMapping => "Photon mapping",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scene {
    pub objects: Vec<Object>,
    pub lights: Vec<Light>,
    pub camera: Camera,
    pub shading: ShadingMode,
    pub specular_model: SpecularModel,
    pub encoding: OutputEncoding,
    pub background: Color,
    /// The terms shown: the full color or one term alone.
    pub view: TermView,
    /// The method the editor opens the scene in (`None`: the one in use).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<Method>,
}

impl Scene {
    /// The objects' names, in order: the object pickers and the teaching
    /// windows' labels.
    pub fn object_names(&self) -> Vec<String> {
        self.objects.iter().map(|o| o.name.clone()).collect()
    }
}

impl Default for Scene {
    /// The lecture's scene (SPEC.md section 7): a unit cube resting on a
    /// large plane, two point lights of different colors orbiting it at
    /// different heights and speeds; Blinn-Phong, Gouraud.
    fn default() -> Self {
        let orbiting = |color, radius, height, speed, phase| {
            let mut light = Light::point(Vec3::ZERO, color);
            light.ambient = Vec3::splat(0.08);
            light.kl = 0.02;
            light.kq = 0.01;
            light.orbit = Some(Orbit {
                center: Vec3::ZERO,
                radius,
                height,
                speed,
                phase,
            });
            light
        };
        // Both start on the camera's side (front right, front left).
        let warm = orbiting(Vec3::new(1.0, 0.8, 0.5), 2.0, 1.8, 0.8, -0.4);
        let cool = orbiting(Vec3::new(0.4, 0.6, 1.0), 2.6, 2.4, -0.5, -2.2);
        Self {
            objects: vec![
                Object {
                    name: "plane".into(),
                    mesh: MeshSource::Plane {
                        size: 12.0,
                        tessellation: 32,
                    },
                    transform: Transform::default(),
                    material: Material {
                        ambient: Vec3::splat(0.25),
                        diffuse: Vec3::new(0.6, 0.6, 0.55),
                        specular: Vec3::splat(0.4),
                        shininess: 24.0,
                        ..Material::default()
                    },
                },
                Object {
                    name: "cube".into(),
                    mesh: MeshSource::Cube { tessellation: 8 },
                    transform: Transform::at(Vec3::new(0.0, 0.5, 0.0)),
                    material: Material {
                        ambient: Vec3::new(0.35, 0.2, 0.12),
                        diffuse: Vec3::new(0.9, 0.55, 0.3),
                        specular: Vec3::splat(0.9),
                        shininess: 32.0,
                        ..Material::default()
                    },
                },
            ],
            lights: vec![warm, cool],
            camera: Camera::default(),
            shading: ShadingMode::Gouraud,
            specular_model: SpecularModel::BlinnPhong,
            encoding: OutputEncoding::Classic,
            background: Vec3::new(0.08, 0.09, 0.11),
            view: TermView::Full,
            method: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default view keeps the lecture scene's two orbiting lights in
    /// the image all the way round, from a tall narrow window (the editor
    /// at 800×600 beside its panel) to a wide one.
    #[test]
    fn the_default_view_keeps_both_orbits_in_view_at_any_aspect() {
        let scene = Scene::default();
        let orbiting: Vec<&Light> = scene.lights.iter().filter(|l| l.orbit.is_some()).collect();
        assert_eq!(orbiting.len(), 2);
        for aspect in [0.5, 0.6, 0.79, 1.0, 1.2, 1.6, 2.5] {
            let clip_from_world = scene.camera.clip_from_world(aspect);
            for light in &orbiting {
                for step in 0..360 {
                    let orbit = light.orbit.as_ref().expect("orbit");
                    let time = step as f32 / 360.0 * std::f32::consts::TAU / orbit.speed.abs();
                    let p = light.position_at(time).expect("a position");
                    let ndc = clip_from_world.project_point3(p);
                    assert!(
                        ndc.x.abs() < 0.95 && ndc.y.abs() < 0.95,
                        "aspect {aspect}: light at {p} is at {ndc} in the image"
                    );
                }
            }
        }
    }

    #[test]
    fn a_portrait_image_spans_the_field_of_view_across_its_width() {
        let camera = Camera::default();
        let fov = camera.fov_y_deg.to_radians();
        assert_eq!(camera.vertical_fov(1.0), fov);
        assert_eq!(camera.vertical_fov(1.5), fov);
        let aspect = 0.5;
        let horizontal = 2.0 * ((camera.vertical_fov(aspect) * 0.5).tan() * aspect).atan();
        assert!((horizontal - fov).abs() < 1e-6, "{horizontal} {fov}");
    }
}
