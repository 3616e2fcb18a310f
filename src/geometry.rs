//! The scene as every CPU renderer of pixels traces it: its triangles in
//! world space, the rays through the pixel centers, the inputs' checks and
//! their error. Below the reference renderer, the GPU renderer and the
//! global methods alike, so that none of them reaches into another.

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};

use crate::mesh::SceneMeshes;
use crate::scene::Scene;
use crate::scene::validate::ValidationError;
use crate::shading::unit_normal;

/// The largest image side a render target, and so every renderer, takes.
pub const MAX_TARGET_SIZE: u32 = 8192;

#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("invalid scene: {0}")]
    Invalid(#[from] ValidationError),
    #[error("the scene has {objects} objects but {meshes} meshes")]
    MeshCount { objects: usize, meshes: usize },
    #[error("image size {width}×{height} is outside 1 to {MAX_TARGET_SIZE} pixels a side")]
    Size { width: u32, height: u32 },
}

/// The matrix that carries normals: the inverse transpose of the linear
/// part, scaled so that its longest column is unit. A uniform scale factor
/// does not turn a normal, and without it a large object's normals would
/// shrink below the zero-length cut-off (a scale of 10⁶ gives 10⁻⁶).
pub fn normal_from_local(world_from_local: Mat4) -> Mat4 {
    let normals = glam::Mat3::from_mat4(world_from_local)
        .inverse()
        .transpose();
    let longest = [normals.x_axis, normals.y_axis, normals.z_axis]
        .iter()
        .map(|c| c.length())
        .fold(0.0f32, f32::max);
    Mat4::from_mat3(if longest > 0.0 && longest.is_finite() {
        normals * (1.0 / longest)
    } else {
        normals
    })
}

/// No triangle covers this pixel.
pub const BACKGROUND: u32 = u32::MAX;

/// One triangle in world space, with what every shading mode needs (the
/// reference renderer and every global method light the same triangles).
pub(crate) struct WorldTriangle {
    pub(crate) positions: [DVec3; 3],
    /// Unit per-corner normals (the face normal where a vertex's is degenerate).
    pub(crate) normals: [Option<DVec3>; 3],
    pub(crate) face_normal: Option<DVec3>,
    pub(crate) centroid: DVec3,
    pub(crate) colors: [DVec3; 3],
    pub(crate) centroid_color: DVec3,
    pub(crate) object: usize,
    /// Whether every corner's normal is the face normal: a flat facet,
    /// whose interpolated normal is the face normal with nothing to
    /// interpolate (every wall of a room).
    pub(crate) flat: bool,
    /// The largest magnitude of a corner's coordinate: the scale of the
    /// rounding of a point on the triangle.
    pub(crate) reach: f64,
}

/// The triangles of the objects `drawn` selects, in object order.
pub(crate) fn world_triangles(
    scene: &Scene,
    meshes: &SceneMeshes,
    drawn: impl Fn(usize) -> bool,
) -> Vec<WorldTriangle> {
    let mut triangles = Vec::new();
    for (object_index, (object, mesh)) in scene.objects.iter().zip(&meshes.0).enumerate() {
        if !drawn(object_index) {
            continue;
        }
        // The same f32 matrices the GPU receives, widened.
        let world_from_local = object.transform.world_from_local();
        let normal_matrix = normal_from_local(world_from_local).as_dmat4();
        let world_from_local = world_from_local.as_dmat4();
        let point = |p: Vec3| world_from_local.transform_point3(p.as_dvec3());
        let normal = |n: Vec3| unit_normal(normal_matrix.transform_vector3(n.as_dvec3()));
        let corners: Vec<_> = mesh.corners().collect();
        for tri in corners.chunks_exact(3) {
            let face_normal = normal(tri[0].face_normal);
            let positions = [0, 1, 2].map(|k| point(tri[k].position));
            let normals = [0, 1, 2].map(|k| normal(tri[k].normal).or(face_normal));
            triangles.push(WorldTriangle {
                positions,
                normals,
                face_normal,
                flat: normals.iter().all(|&n| n == face_normal),
                reach: (positions.iter()).fold(0.0, |m: f64, c| m.max(c.abs().max_element())),
                centroid: point(tri[0].centroid),
                colors: [0, 1, 2].map(|k| tri[k].color.as_dvec3()),
                centroid_color: tri[0].centroid_color.as_dvec3(),
                object: object_index,
            });
        }
    }
    triangles
}

impl WorldTriangle {
    /// What Phong shading lights at barycentric `b`: the point, the
    /// renormalized interpolated normal (the face normal where that is
    /// degenerate), and the interpolated vertex color.
    pub(crate) fn phong_inputs(&self, b: DVec3) -> (DVec3, Option<DVec3>, DVec3) {
        (self.point(b), self.normal(b), self.color(b))
    }

    /// The point at barycentric `b`.
    pub(crate) fn point(&self, b: DVec3) -> DVec3 {
        mix(self.positions, b)
    }

    /// The renormalized interpolated normal at barycentric `b` (the face
    /// normal where that is degenerate, or where the facet is flat).
    pub(crate) fn normal(&self, b: DVec3) -> Option<DVec3> {
        if self.flat {
            return self.face_normal;
        }
        let normals = self.normals.map(|n| n.unwrap_or(DVec3::ZERO));
        unit_normal(mix(normals, b)).or(self.face_normal)
    }

    /// The interpolated vertex color at barycentric `b`.
    pub(crate) fn color(&self, b: DVec3) -> DVec3 {
        mix(self.colors, b)
    }
}

/// The corners' values `v` weighted by the barycentric `b`.
fn mix(v: [DVec3; 3], b: DVec3) -> DVec3 {
    v[0] * b.x + v[1] * b.y + v[2] * b.z
}

/// The rays through the pixel centers of a `width × height` image seen by
/// the scene's camera: the GPU's rasterisation grid, for every CPU renderer.
#[derive(Clone, Copy, Debug)]
pub struct PixelRays {
    world_from_clip: DMat4,
    pub width: u32,
    pub height: u32,
}

impl PixelRays {
    pub fn new(camera: &crate::scene::Camera, width: u32, height: u32) -> Self {
        let aspect = width as f32 / height.max(1) as f32;
        Self {
            world_from_clip: camera.clip_from_world(aspect).as_dmat4().inverse(),
            width,
            height,
        }
    }

    /// The ray through the center of pixel `(x, y)`: from its point on the
    /// near plane to its point on the far plane (so `t = 1` is the far plane).
    pub fn ray(&self, x: u32, y: u32) -> (DVec3, DVec3) {
        self.ray_through(f64::from(x) + 0.5, f64::from(y) + 0.5)
    }

    /// The ray through the point `(x, y)` of the image, in pixels from its
    /// top left corner (a pixel's center is at `+ 0.5`), as [`Self::ray`].
    pub fn ray_through(&self, x: f64, y: f64) -> (DVec3, DVec3) {
        let ndc_x = x / f64::from(self.width) * 2.0 - 1.0;
        let ndc_y = 1.0 - y / f64::from(self.height) * 2.0;
        let unproject = |z: f64| {
            let p = self.world_from_clip * DVec4::new(ndc_x, ndc_y, z, 1.0);
            p.truncate() / p.w
        };
        let near = unproject(0.0);
        (near, unproject(1.0) - near)
    }
}

/// What every CPU renderer of pixels checks first: a valid scene, one mesh
/// an object, and an image size a target can have.
pub(crate) fn check_inputs(
    scene: &Scene,
    meshes: &SceneMeshes,
    width: u32,
    height: u32,
) -> Result<(), InputError> {
    scene.validate()?;
    if meshes.0.len() != scene.objects.len() {
        return Err(InputError::MeshCount {
            objects: scene.objects.len(),
            meshes: meshes.0.len(),
        });
    }
    if !(1..=MAX_TARGET_SIZE).contains(&width) || !(1..=MAX_TARGET_SIZE).contains(&height) {
        return Err(InputError::Size { width, height });
    }
    Ok(())
}
