//! The world the tracers trace: its triangles in world space, their BVH,
//! the delta lights where the time puts them, and the emitters' table; and
//! the direct light at a point (next-event estimation), which path tracing
//! and photon mapping's gather share.
//!
//! The triangles and their BVH, which only the objects' meshes and
//! transforms decide, are built once and kept ([`Geometry`]) for every
//! world of the same shapes that follows, whichever method asks: the
//! editor's path-tracing passes, photon mapping's two passes, the coverage
//! pass, and every light move, camera move, material or setting change
//! between them. The lights and the emitters' table (linear in the
//! triangles, no tree) are made per world.

use std::cell::RefCell;
use std::f32::consts::PI;
use std::sync::Arc;

use glam::Vec3A;

use super::brdf::Brdf;
use super::caster::{self, Caster};
use super::lights::{Emitters, LightSample};
use super::surface::{Surface, Traced, TracedMaterial};
use crate::geometry::{WorldTriangle, world_triangles};
use crate::mesh::{Mesh, SceneMeshes};
use crate::scene::{Scene, Transform};
use crate::shading::{LightGeometry, ShadingLight, light_direction, light_falloff};

pub(crate) struct World<'a> {
    pub(crate) scene: &'a Scene,
    /// In f64, for Whitted's exact image.
    pub(crate) triangles: Arc<[WorldTriangle]>,
    /// The same in f32, as the Monte Carlo methods shade them.
    pub(crate) traced: Arc<[Traced]>,
    /// Per object.
    pub(crate) materials: Vec<TracedMaterial>,
    pub(crate) caster: Arc<Caster>,
    pub(crate) lights: Vec<ShadingLight>,
    /// The emitting triangles light sampling picks from (none without
    /// `area_lights`).
    pub(crate) emitters: Emitters,
}

impl<'a> World<'a> {
    /// `scene`'s world at `time` seconds; with `area_lights`, the table of
    /// its emitters (no table, and no work per hit, where no shadow ray
    /// goes to them).
    pub(crate) fn new(
        scene: &'a Scene,
        meshes: &SceneMeshes,
        time: f32,
        area_lights: bool,
    ) -> Self {
        let Geometry {
            triangles,
            traced,
            caster,
            ..
        } = Geometry::of(scene, meshes);
        let emitters = match area_lights {
            true => Emitters::new(scene, &triangles),
            false => Emitters::new(scene, &[]),
        };
        Self {
            scene,
            triangles,
            traced,
            materials: (scene.objects.iter())
                .map(|o| TracedMaterial::new(&o.material, scene.specular_model))
                .collect(),
            caster,
            lights: (scene.lights.iter())
                .filter_map(|l| ShadingLight::from_light(l, time))
                .collect(),
            emitters,
        }
    }

    /// Whether this world's triangles and BVH were kept from an earlier
    /// world (the same meshes and transforms) rather than built.
    #[cfg(test)]
    pub(crate) fn shares_geometry_with(&self, other: &World) -> bool {
        Arc::ptr_eq(&self.caster, &other.caster)
    }

    /// The surface the caster's `hit` names, met by a ray of unit
    /// direction `dir`.
    pub(crate) fn surface(&self, hit: &caster::Hit, dir: Vec3A) -> Surface<'_> {
        let triangle = &self.traced[hit.triangle as usize];
        let material = &self.materials[triangle.object];
        Surface::at(triangle, material, hit, dir)
    }

    /// Next-event estimation at `p` (whose shadow rays leave from `above`):
    /// every delta light (SPEC.md 8.1's `f_r · π · C · att · spot · N·L ·
    /// vis`) and one point on an emissive triangle, weighted against the
    /// BRDF's sampling, chosen with chance `brdf_share`, by the power
    /// heuristic (no share: the light sample counts in full); `u` picks the
    /// emitter and the point on it ([`Emitters::point`]).
    pub(crate) fn direct(
        &self,
        brdf: &Brdf,
        p: Vec3A,
        above: Vec3A,
        brdf_share: Option<f32>,
        u: [f64; 2],
        count: &mut u64,
    ) -> Vec3A {
        let mut sum = Vec3A::ZERO;
        for light in &self.lights {
            // The delta lights' direction and falloff are SPEC.md's, in f64.
            let (l, d) = light_direction(light, p.as_dvec3(), brdf.n.as_dvec3());
            let cos = brdf.n.dot(l.as_vec3a());
            if cos <= 0.0 {
                continue;
            }
            let visible = match light.geometry {
                LightGeometry::Directional { .. } => {
                    *count += 1;
                    !self
                        .caster
                        .occluded(above.into(), l.as_vec3(), f32::INFINITY)
                }
                // A light on the point: nothing lies between.
                _ if d == 0.0 => true,
                LightGeometry::Point { position } | LightGeometry::Spot { position, .. } => {
                    *count += 1;
                    let to = position - above.as_dvec3();
                    !self.caster.occluded(above.into(), to.as_vec3(), 1.0)
                }
            };
            if visible {
                let c = light.color * light_falloff(light, l, d);
                sum += brdf.eval(l.as_vec3a()) * c.as_vec3a() * (PI * cos);
            }
        }
        let Some(LightSample {
            q,
            wi,
            d2,
            cos_light,
            ke,
            pick_per_area,
        }) = self.emitters.sample(p, u)
        else {
            return sum;
        };
        let cos = brdf.n.dot(wi);
        if cos <= 0.0 {
            return sum;
        }
        *count += 1;
        // Stop short of the emitter itself.
        if self
            .caster
            .occluded(above.into(), (q - above).into(), 1.0 - 1e-4)
        {
            return sum;
        }
        let light_pdf = pick_per_area * d2 / cos_light;
        // The power heuristic's weight over the light's density, in one
        // division: `a / (a² + b²)`.
        let weight_per_pdf = match brdf_share {
            Some(share) => {
                let brdf_pdf = share * brdf.pdf(wi);
                light_pdf / (light_pdf * light_pdf + brdf_pdf * brdf_pdf)
            }
            None => light_pdf.recip(),
        };
        sum + brdf.eval(wi) * ke * (cos * weight_per_pdf)
    }
}

/// What decides a world's triangles: per object its transform and mesh
/// (by identity: a mesh is never changed in place once shared).
type GeometryKey = Vec<(Transform, Arc<Mesh>)>;

/// A scene's triangles in world space and their BVH.
#[derive(Clone)]
struct Geometry {
    key: GeometryKey,
    triangles: Arc<[WorldTriangle]>,
    traced: Arc<[Traced]>,
    caster: Arc<Caster>,
}

thread_local! {
    /// The last geometry this thread built: the next world of the same
    /// shapes takes it. Per thread, because each of the editor's workers
    /// traces one scene after another, while other threads (tests, the
    /// bench) may trace other scenes at the same time.
    static LAST_GEOMETRY: RefCell<Option<Geometry>> = const { RefCell::new(None) };
}

impl Geometry {
    /// `scene`'s geometry: the last one built if that was of the same
    /// meshes and transforms, else a new one (then kept in its place).
    fn of(scene: &Scene, meshes: &SceneMeshes) -> Self {
        let key: GeometryKey = (scene.objects.iter())
            .zip(&meshes.0)
            .map(|(o, m)| (o.transform.clone(), Arc::clone(m)))
            .collect();
        let same = |g: &&Geometry| {
            g.key.len() == key.len()
                && (g.key.iter().zip(&key)).all(|(a, b)| a.0 == b.0 && Arc::ptr_eq(&a.1, &b.1))
        };
        if let Some(kept) = LAST_GEOMETRY.with_borrow(|last| last.as_ref().filter(same).cloned()) {
            return kept;
        }
        let triangles: Arc<[WorldTriangle]> = world_triangles(scene, meshes, |_| true).into();
        let caster = Arc::new(Caster::new(
            &(triangles.iter())
                .map(|t| t.positions.map(|p| p.as_vec3()))
                .collect::<Vec<_>>(),
        ));
        let built = Self {
            key,
            traced: triangles.iter().map(Traced::new).collect(),
            triangles,
            caster,
        };
        LAST_GEOMETRY.set(Some(built.clone()));
        built
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::SceneMeshes;

    #[test]
    fn a_world_of_the_same_shapes_keeps_the_triangles_and_bvh_and_a_moved_object_does_not() {
        let mut scene = Scene::default();
        let meshes = SceneMeshes::build(&scene).expect("the default scene's meshes");
        let original = scene.clone();
        let first = World::new(&original, &meshes, 0.0, true);
        // Another time (the lights move), camera and material: the same shapes.
        scene.camera.distance *= 1.5;
        scene.objects[0].material.diffuse *= 0.5;
        let later = World::new(&scene, &meshes, 3.0, true);
        assert!(later.shares_geometry_with(&first));
        let mut moved_scene = scene.clone();
        moved_scene.objects[0].transform.translation.x += 0.25;
        let moved = World::new(&moved_scene, &meshes, 3.0, true);
        assert!(!moved.shares_geometry_with(&first));
        let x = |w: &World| w.triangles[0].positions[0].x;
        assert!((x(&moved) - x(&first) - 0.25).abs() < 1e-6);
    }
}
