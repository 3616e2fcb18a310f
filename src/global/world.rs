//! The world the tracers trace, built once per lit scene: its triangles in
//! world space, their BVH, the delta lights where the time puts them, and
//! the emitters' table; and the direct light at a point (next-event
//! estimation), which path tracing and photon mapping's gather share.

use std::f64::consts::PI;

use glam::DVec3;

use super::brdf::{Brdf, power_heuristic};
use super::caster::Caster;
use super::lights::{Emitters, LightSample};
use super::sampler::Rng;
use crate::geometry::{WorldTriangle, world_triangles};
use crate::mesh::SceneMeshes;
use crate::scene::Scene;
use crate::shading::{LightGeometry, ShadingLight, light_direction, light_falloff};

pub(crate) struct World<'a> {
    pub(crate) scene: &'a Scene,
    pub(crate) triangles: Vec<WorldTriangle>,
    pub(crate) caster: Caster,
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
        let triangles = world_triangles(scene, meshes, |_| true);
        let caster = Caster::new(
            &triangles
                .iter()
                .map(|t| t.positions.map(|p| p.as_vec3()))
                .collect::<Vec<_>>(),
        );
        let emitters = match area_lights {
            true => Emitters::new(scene, &triangles),
            false => Emitters::new(scene, &[]),
        };
        Self {
            scene,
            triangles,
            caster,
            lights: (scene.lights.iter())
                .filter_map(|l| ShadingLight::from_light(l, time))
                .collect(),
            emitters,
        }
    }

    /// Next-event estimation at `p` (whose shadow rays leave from `above`):
    /// every delta light (SPEC.md 8.1's `f_r · π · C · att · spot · N·L ·
    /// vis`) and one point on an emissive triangle, weighted against the
    /// BRDF's sampling, chosen with chance `brdf_share`, by the power
    /// heuristic (no share: the light sample counts in full).
    pub(crate) fn direct(
        &self,
        brdf: &Brdf,
        p: DVec3,
        above: DVec3,
        brdf_share: Option<f64>,
        rng: &mut Rng,
        count: &mut u64,
    ) -> DVec3 {
        let mut sum = DVec3::ZERO;
        for light in &self.lights {
            let (l, d) = light_direction(light, p, brdf.n);
            let cos = brdf.n.dot(l);
            if cos <= 0.0 {
                continue;
            }
            let visible = match light.geometry {
                LightGeometry::Directional { .. } => {
                    *count += 1;
                    !self
                        .caster
                        .occluded(above.as_vec3(), l.as_vec3(), f32::INFINITY)
                }
                // A light on the point: nothing lies between.
                _ if d == 0.0 => true,
                LightGeometry::Point { position } | LightGeometry::Spot { position, .. } => {
                    *count += 1;
                    !self
                        .caster
                        .occluded(above.as_vec3(), (position - above).as_vec3(), 1.0)
                }
            };
            if visible {
                sum += brdf.eval(l) * PI * light.color * light_falloff(light, l, d) * cos;
            }
        }
        let u = [rng.next(), rng.next(), rng.next()];
        let Some(LightSample {
            index,
            q,
            wi,
            d2,
            cos_light,
        }) = self.emitters.sample(&self.triangles, p, u)
        else {
            return sum;
        };
        let t = &self.triangles[index];
        let cos = brdf.n.dot(wi);
        if cos <= 0.0 {
            return sum;
        }
        *count += 1;
        // Stop short of the emitter itself.
        if self
            .caster
            .occluded(above.as_vec3(), (q - above).as_vec3(), 1.0 - 1e-4)
        {
            return sum;
        }
        let light_pdf = self.emitters.pick_per_area(index) * d2 / cos_light;
        let ke = self.scene.objects[t.object].material.emissive.as_dvec3();
        let weight = match brdf_share {
            Some(share) => power_heuristic(light_pdf, share * brdf.pdf(wi)),
            None => 1.0,
        };
        sum + brdf.eval(wi) * cos * ke * weight / light_pdf
    }
}
