//! The CPU reference renderer: one ray through each pixel center, with the
//! camera and projection the GPU uses, a BVH over the world-space triangles,
//! barycentric (perspective-correct) interpolation, and Flat, Gouraud and
//! Phong exactly as SPEC.md section 4, in f64 through [`crate::shading`].

mod bvh;

use glam::{DMat4, DVec3, DVec4, Vec3};
use rayon::prelude::*;

use crate::mesh::SceneMeshes;
use crate::render::MAX_TARGET_SIZE;
use crate::render::gpu_types::normal_from_local;
use crate::scene::{Material, OutputEncoding, Scene, ShadingMode, ValidationError};
use crate::shading::{ShadingLight, ShadingMaterial, encode_srgb, saturate, shade, unit_normal};
pub use bvh::{Bvh, Hit};

#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    #[error("invalid scene: {0}")]
    Invalid(#[from] ValidationError),
    #[error("the scene has {objects} objects but {meshes} meshes")]
    MeshCount { objects: usize, meshes: usize },
    #[error("image size {width}×{height} is outside 1 to {MAX_TARGET_SIZE} pixels a side")]
    Size { width: u32, height: u32 },
}

/// No triangle covers this pixel.
pub const BACKGROUND: u32 = u32::MAX;

/// A rendered image: encoded colors in `[0, 1]` and, per pixel, which
/// triangle (scene-wide index) it shows.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<DVec3>,
    pub triangle_ids: Vec<u32>,
}

impl ReferenceImage {
    pub fn pixel(&self, x: u32, y: u32) -> DVec3 {
        self.pixels[(y * self.width + x) as usize]
    }

    pub fn triangle_id(&self, x: u32, y: u32) -> u32 {
        self.triangle_ids[(y * self.width + x) as usize]
    }

    /// The 8-bit image a UNORM target would hold (round to nearest).
    pub fn to_rgba8(&self) -> image::RgbaImage {
        image::RgbaImage::from_fn(self.width, self.height, |x, y| {
            let c = (self.pixel(x, y) * 255.0).round().as_uvec3();
            image::Rgba([c.x as u8, c.y as u8, c.z as u8, 255])
        })
    }

    /// Whether the pixel lies on a triangle edge or a silhouette: some
    /// 8-neighbour shows another triangle or the background.
    pub fn on_edge(&self, x: u32, y: u32) -> bool {
        let id = self.triangle_id(x, y);
        (-1i64..=1).any(|dy| {
            (-1i64..=1).any(|dx| {
                let (nx, ny) = (i64::from(x) + dx, i64::from(y) + dy);
                nx >= 0
                    && ny >= 0
                    && nx < i64::from(self.width)
                    && ny < i64::from(self.height)
                    && self.triangle_id(nx as u32, ny as u32) != id
            })
        })
    }
}

/// One triangle in world space, with what every shading mode needs.
struct WorldTriangle {
    positions: [DVec3; 3],
    /// Unit per-corner normals (the face normal where a vertex's is degenerate).
    normals: [Option<DVec3>; 3],
    face_normal: Option<DVec3>,
    centroid: DVec3,
    colors: [DVec3; 3],
    centroid_color: DVec3,
    object: usize,
}

fn world_triangles(scene: &Scene, meshes: &SceneMeshes) -> Vec<WorldTriangle> {
    let mut triangles = Vec::new();
    for (object_index, (object, mesh)) in scene.objects.iter().zip(&meshes.0).enumerate() {
        // The same f32 matrices the GPU receives, widened.
        let world_from_local = object.transform.world_from_local();
        let normal_matrix = normal_from_local(world_from_local).as_dmat4();
        let world_from_local = world_from_local.as_dmat4();
        let point = |p: Vec3| world_from_local.transform_point3(p.as_dvec3());
        let normal = |n: Vec3| unit_normal(normal_matrix.transform_vector3(n.as_dvec3()));
        let corners: Vec<_> = mesh.corners().collect();
        for tri in corners.chunks_exact(3) {
            let face_normal = normal(tri[0].face_normal);
            triangles.push(WorldTriangle {
                positions: [0, 1, 2].map(|k| point(tri[k].position)),
                normals: [0, 1, 2].map(|k| normal(tri[k].normal).or(face_normal)),
                face_normal,
                centroid: point(tri[0].centroid),
                colors: [0, 1, 2].map(|k| tri[k].color.as_dvec3()),
                centroid_color: tri[0].centroid_color.as_dvec3(),
                object: object_index,
            });
        }
    }
    triangles
}

/// The colors fixed before any ray is cast: one per triangle (Flat) or one
/// per corner (Gouraud), clamped as the vertex stage clamps them.
enum Precomputed {
    Flat(Vec<DVec3>),
    Gouraud(Vec<[DVec3; 3]>),
    Phong,
}

/// Renders `scene` at `time` seconds into a `width × height` image.
pub fn render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    width: u32,
    height: u32,
) -> Result<ReferenceImage, ReferenceError> {
    scene.validate()?;
    if meshes.0.len() != scene.objects.len() {
        return Err(ReferenceError::MeshCount {
            objects: scene.objects.len(),
            meshes: meshes.0.len(),
        });
    }
    if !(1..=MAX_TARGET_SIZE).contains(&width) || !(1..=MAX_TARGET_SIZE).contains(&height) {
        return Err(ReferenceError::Size { width, height });
    }
    let lights: Vec<ShadingLight> = scene
        .lights
        .iter()
        .filter_map(|l| ShadingLight::from_light(l, time))
        .collect();
    let eye = scene.camera.eye().as_dvec3();
    let model = scene.specular_model;
    let materials: Vec<&Material> = scene.objects.iter().map(|o| &o.material).collect();
    let lit = |p: DVec3, n: Option<DVec3>, material: &Material, color: DVec3| {
        shade(
            p,
            n,
            eye,
            &ShadingMaterial::at(material, color),
            &lights,
            model,
        )
        .sum()
    };

    let triangles = world_triangles(scene, meshes);
    let precomputed = match scene.shading {
        ShadingMode::Flat => Precomputed::Flat(
            triangles
                .par_iter()
                .map(|t| {
                    saturate(lit(
                        t.centroid,
                        t.face_normal,
                        materials[t.object],
                        t.centroid_color,
                    ))
                })
                .collect(),
        ),
        ShadingMode::Gouraud => Precomputed::Gouraud(
            triangles
                .par_iter()
                .map(|t| {
                    [0, 1, 2].map(|k| {
                        saturate(lit(
                            t.positions[k],
                            t.normals[k],
                            materials[t.object],
                            t.colors[k],
                        ))
                    })
                })
                .collect(),
        ),
        ShadingMode::Phong => Precomputed::Phong,
    };
    let bvh = Bvh::new(triangles.iter().map(|t| t.positions).collect());

    let aspect = width as f32 / height as f32;
    let world_from_clip = scene.camera.clip_from_world(aspect).as_dmat4().inverse();
    let background = saturate(scene.background.as_dvec3());
    let encode = |c: DVec3| match scene.encoding {
        OutputEncoding::Classic => c,
        OutputEncoding::Srgb => DVec3::new(encode_srgb(c.x), encode_srgb(c.y), encode_srgb(c.z)),
    };

    let rows: Vec<Vec<(DVec3, u32)>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let mut row = Vec::with_capacity(width as usize);
            for x in 0..width {
                let (origin, dir) = pixel_ray(&world_from_clip, x, y, width, height);
                // t in [0, 1] spans the near plane to the far plane: the GPU's clipping.
                let Some(hit) = bvh.intersect(origin, dir, 0.0, 1.0) else {
                    row.push((background, BACKGROUND));
                    continue;
                };
                let t = &triangles[hit.triangle];
                let b = hit.barycentric;
                let mix = |v: [DVec3; 3]| v[0] * b.x + v[1] * b.y + v[2] * b.z;
                let color = match &precomputed {
                    Precomputed::Flat(flat) => flat[hit.triangle],
                    Precomputed::Gouraud(corners) => mix(corners[hit.triangle]),
                    Precomputed::Phong => {
                        let normal = t.normals.map(|n| n.unwrap_or(DVec3::ZERO));
                        let n = unit_normal(mix(normal)).or(t.face_normal);
                        lit(mix(t.positions), n, materials[t.object], mix(t.colors))
                    }
                };
                row.push((encode(saturate(color)), hit.triangle as u32));
            }
            row
        })
        .collect();
    let (pixels, triangle_ids) = rows.into_iter().flatten().unzip();
    Ok(ReferenceImage {
        width,
        height,
        pixels,
        triangle_ids,
    })
}

/// The ray through the center of pixel `(x, y)`: from its point on the near
/// plane to its point on the far plane (so `t = 1` is the far plane).
fn pixel_ray(world_from_clip: &DMat4, x: u32, y: u32, width: u32, height: u32) -> (DVec3, DVec3) {
    let ndc_x = (f64::from(x) + 0.5) / f64::from(width) * 2.0 - 1.0;
    let ndc_y = 1.0 - (f64::from(y) + 0.5) / f64::from(height) * 2.0;
    let unproject = |z: f64| {
        let p = *world_from_clip * DVec4::new(ndc_x, ndc_y, z, 1.0);
        p.truncate() / p.w
    };
    let near = unproject(0.0);
    (near, unproject(1.0) - near)
}
