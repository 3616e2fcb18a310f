//! The CPU reference renderer: one ray through each pixel center, with the
//! camera and projection the GPU uses, a BVH over the world-space triangles,
//! barycentric (perspective-correct) interpolation, and Flat, Gouraud and
//! Phong exactly as SPEC.md section 4, in f64 through [`crate::shading`].
//!
//! [`render_exact`] draws what those modes approximate: the procedural
//! shapes' true surfaces (see [`exact`]), lit at every pixel.

mod bvh;
pub mod exact;
pub mod probe;

use glam::{DMat4, DVec3};
use rayon::prelude::*;

use crate::geometry::{
    BACKGROUND, InputError, PixelRays, WorldTriangle, check_inputs, normal_from_local,
    world_triangles,
};
use crate::mesh::SceneMeshes;
use crate::scene::{Material, Scene, ShadingMode};
use crate::shading::{ShadingLight, ShadingMaterial, encode_output, saturate, shade, unit_normal};
pub use bvh::{Bvh, Hit};
use exact::Shape;

/// A rendered image: encoded colors in `[0, 1]` and, per pixel, which
/// triangle and which object it shows ([`BACKGROUND`] for none).
///
/// Triangle ids are scene-wide indices. In an exact image an analytic
/// surface has no triangles: its faces (one per shape, six per cube) take
/// ids after the triangles of the objects drawn as meshes.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<DVec3>,
    pub triangle_ids: Vec<u32>,
    pub object_ids: Vec<u32>,
}

impl ReferenceImage {
    /// The image of rows of (color, triangle, object), top row first.
    fn from_rows(width: u32, height: u32, rows: Vec<Vec<(DVec3, u32, u32)>>) -> Self {
        let mut pixels = Vec::with_capacity((width * height) as usize);
        let mut triangle_ids = Vec::with_capacity(pixels.capacity());
        let mut object_ids = Vec::with_capacity(pixels.capacity());
        for (color, triangle, object) in rows.into_iter().flatten() {
            pixels.push(color);
            triangle_ids.push(triangle);
            object_ids.push(object);
        }
        Self {
            width,
            height,
            pixels,
            triangle_ids,
            object_ids,
        }
    }

    pub fn pixel(&self, x: u32, y: u32) -> DVec3 {
        self.pixels[(y * self.width + x) as usize]
    }

    pub fn triangle_id(&self, x: u32, y: u32) -> u32 {
        self.triangle_ids[(y * self.width + x) as usize]
    }

    pub fn object_id(&self, x: u32, y: u32) -> u32 {
        self.object_ids[(y * self.width + x) as usize]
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
        self.neighbour_differs(x, y, &self.triangle_ids)
    }

    /// Whether the pixel lies on a silhouette: some 8-neighbour shows
    /// another object or the background (edges inside a mesh do not count).
    pub fn on_silhouette(&self, x: u32, y: u32) -> bool {
        self.neighbour_differs(x, y, &self.object_ids)
    }

    fn neighbour_differs(&self, x: u32, y: u32, ids: &[u32]) -> bool {
        let at = |x: u32, y: u32| ids[(y * self.width + x) as usize];
        let id = at(x, y);
        (-1i64..=1).any(|dy| {
            (-1i64..=1).any(|dx| {
                let (nx, ny) = (i64::from(x) + dx, i64::from(y) + dy);
                nx >= 0
                    && ny >= 0
                    && nx < i64::from(self.width)
                    && ny < i64::from(self.height)
                    && at(nx as u32, ny as u32) != id
            })
        })
    }
}

/// The triangles of a scene in world space, their BVH, and the rays through
/// the pixel centers of a `width × height` image.
struct PixelCaster {
    triangles: Vec<WorldTriangle>,
    bvh: Bvh,
    rays: PixelRays,
}

impl PixelCaster {
    /// The objects `drawn` selects.
    fn new(
        scene: &Scene,
        meshes: &SceneMeshes,
        drawn: impl Fn(usize) -> bool,
        width: u32,
        height: u32,
    ) -> Self {
        let triangles = world_triangles(scene, meshes, drawn);
        let bvh = Bvh::new(triangles.iter().map(|t| t.positions).collect());
        Self {
            triangles,
            bvh,
            rays: PixelRays::new(&scene.camera, width, height),
        }
    }

    fn ray(&self, x: u32, y: u32) -> (DVec3, DVec3) {
        self.rays.ray(x, y)
    }

    /// The nearest triangle along a ray, within the GPU's clipping (t in [0, 1]).
    fn hit(&self, origin: DVec3, dir: DVec3) -> Option<Hit> {
        self.bvh.intersect(origin, dir, 0.0, 1.0)
    }

    /// The triangle pixel `(x, y)` shows, and where on it.
    fn cast(&self, x: u32, y: u32) -> Option<(&WorldTriangle, DVec3)> {
        let (origin, dir) = self.ray(x, y);
        self.hit(origin, dir)
            .map(|hit| (&self.triangles[hit.triangle], hit.barycentric))
    }
}

/// The colors fixed before any ray is cast: one per triangle (Flat) or one
/// per corner (Gouraud), clamped as the vertex stage clamps them.
enum Precomputed {
    Flat(Vec<DVec3>),
    Gouraud(Vec<[DVec3; 3]>),
    Phong,
}

/// What the rays meet: the meshes, lit as the scene's shading mode says, or
/// the true surfaces they approximate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Geometry {
    Mesh,
    Exact,
}

/// An object drawn through its analytic surface in an exact image.
struct ExactSurface {
    object: usize,
    shape: Shape,
    local_from_world: DMat4,
    normal_from_local: DMat4,
    /// The triangle id its face 0 takes in the image.
    first_face: u32,
}

/// Where a ray meets an analytic surface, in world space.
struct SurfaceHit {
    t: f64,
    p: DVec3,
    n: Option<DVec3>,
    object: usize,
    face: u32,
}

impl ExactSurface {
    fn hit(&self, origin: DVec3, dir: DVec3, t_max: f64) -> Option<SurfaceHit> {
        // The same t in both spaces: the direction is mapped, not normalized.
        let hit = self.shape.intersect(
            self.local_from_world.transform_point3(origin),
            self.local_from_world.transform_vector3(dir),
            0.0,
            t_max,
        )?;
        Some(SurfaceHit {
            t: hit.t,
            p: origin + hit.t * dir,
            n: unit_normal(self.normal_from_local.transform_vector3(hit.normal)),
            object: self.object,
            face: self.first_face + hit.face,
        })
    }
}

/// Renders `scene` at `time` seconds into a `width × height` image.
pub fn render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    width: u32,
    height: u32,
) -> Result<ReferenceImage, InputError> {
    render_with(scene, meshes, time, width, height, Geometry::Mesh)
}

/// Renders what the shading modes approximate: each procedural object
/// (sphere, torus, plane, cube) through its true surface, lit at every pixel
/// with its exact position and normal, whatever the scene's shading mode.
/// An object from an OBJ file has no surface but its mesh: it is drawn as
/// the mesh with Phong shading, the closest the mesh comes.
pub fn render_exact(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    width: u32,
    height: u32,
) -> Result<ReferenceImage, InputError> {
    render_with(scene, meshes, time, width, height, Geometry::Exact)
}

/// The analytic surfaces of `shapes` (object, shape), their face ids
/// numbered on from `first_face`.
fn exact_surfaces(
    scene: &Scene,
    shapes: Vec<(usize, Shape)>,
    mut first_face: u32,
) -> Vec<ExactSurface> {
    shapes
        .into_iter()
        .map(|(object, shape)| {
            // The f32 matrix the mesh is drawn with, widened, as for triangles.
            let world_from_local = scene.objects[object].transform.world_from_local();
            let surface = ExactSurface {
                object,
                shape,
                local_from_world: world_from_local.as_dmat4().inverse(),
                normal_from_local: normal_from_local(world_from_local).as_dmat4(),
                first_face,
            };
            first_face += shape.face_count();
            surface
        })
        .collect()
}

/// What `shading` fixes before any ray is cast, `lit(triangle, corner)`
/// giving the clamped color at a corner (`None`: the centroid).
fn precompute(
    shading: ShadingMode,
    triangles: &[WorldTriangle],
    lit: impl Fn(&WorldTriangle, Option<usize>) -> DVec3 + Sync,
) -> Precomputed {
    match shading {
        ShadingMode::Flat => {
            Precomputed::Flat(triangles.par_iter().map(|t| lit(t, None)).collect())
        }
        ShadingMode::Gouraud => Precomputed::Gouraud(
            (triangles.par_iter())
                .map(|t| [0, 1, 2].map(|k| lit(t, Some(k))))
                .collect(),
        ),
        ShadingMode::Phong => Precomputed::Phong,
    }
}

fn render_with(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    width: u32,
    height: u32,
    geometry: Geometry,
) -> Result<ReferenceImage, InputError> {
    check_inputs(scene, meshes, width, height)?;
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
        .view(scene.view)
    };

    let shapes: Vec<(usize, Shape)> = match geometry {
        Geometry::Mesh => Vec::new(),
        Geometry::Exact => (scene.objects.iter().enumerate())
            .filter_map(|(i, object)| Some((i, Shape::of(&object.mesh)?)))
            .collect(),
    };
    let caster = PixelCaster::new(
        scene,
        meshes,
        |i| shapes.iter().all(|&(s, _)| s != i),
        width,
        height,
    );
    let triangles = &caster.triangles;
    let surfaces = exact_surfaces(scene, shapes, triangles.len() as u32);
    let shading = match geometry {
        Geometry::Mesh => scene.shading,
        Geometry::Exact => ShadingMode::Phong,
    };
    let precomputed = precompute(shading, triangles, |t, k| match k {
        None => saturate(lit(
            t.centroid,
            t.face_normal,
            materials[t.object],
            t.centroid_color,
        )),
        Some(k) => saturate(lit(
            t.positions[k],
            t.normals[k],
            materials[t.object],
            t.colors[k],
        )),
    });
    let background = saturate(scene.background.as_dvec3());
    let encode = |c: DVec3| encode_output(c, scene.encoding);

    let rows: Vec<Vec<(DVec3, u32, u32)>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let mut row = Vec::with_capacity(width as usize);
            for x in 0..width {
                let (origin, dir) = caster.ray(x, y);
                let hit = caster.hit(origin, dir);
                let limit = hit.map_or(1.0, |h| h.t);
                let surface_hit = surfaces
                    .iter()
                    .filter_map(|s| s.hit(origin, dir, limit))
                    .min_by(|a, b| a.t.total_cmp(&b.t));
                if let Some(s) = surface_hit {
                    // Procedural meshes carry no vertex colors: white.
                    let color = lit(s.p, s.n, materials[s.object], DVec3::ONE);
                    row.push((encode(saturate(color)), s.face, s.object as u32));
                    continue;
                }
                let Some(hit) = hit else {
                    row.push((background, BACKGROUND, BACKGROUND));
                    continue;
                };
                let t = &triangles[hit.triangle];
                let b = hit.barycentric;
                let color = match &precomputed {
                    Precomputed::Flat(flat) => flat[hit.triangle],
                    Precomputed::Gouraud(corners) => {
                        let c = corners[hit.triangle];
                        c[0] * b.x + c[1] * b.y + c[2] * b.z
                    }
                    Precomputed::Phong => {
                        let (p, n, color) = t.phong_inputs(b);
                        lit(p, n, materials[t.object], color)
                    }
                };
                row.push((
                    encode(saturate(color)),
                    hit.triangle as u32,
                    t.object as u32,
                ));
            }
            row
        })
        .collect();
    Ok(ReferenceImage::from_rows(width, height, rows))
}
