//! Which lights reach which object. Disabled lights never get here; a light
//! whose contribution to an object is provably below 1/512 in every channel
//! (black, out of range, or outside its cone) is left out of that object's
//! list, its ambient still in the plan's Σ A. Lights that reach no object
//! are not uploaded at all.

use glam::{DVec3, Mat4, Vec3};

use crate::mesh::Mesh;
use crate::scene::{Material, Object, Scene};
use crate::shading::{LightGeometry, ShadingLight, attenuation};

/// What the culled lights of one object may add up to, at most, per channel,
/// on an 8-bit target: half a step, so a culled image rounds as the full one.
pub const CULL_BUDGET: f64 = 1.0 / 512.0;
/// The same on a float target, read back for exact comparisons: a tenth of
/// the 1e-3 the GPU and the CPU reference must agree to.
pub const FLOAT_CULL_BUDGET: f64 = 1e-4;
/// Slack on the cone test, in radians, for the f32 the GPU computes in.
const CONE_MARGIN: f64 = 1e-3;

/// A sphere around an object in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundingSphere {
    pub center: DVec3,
    pub radius: f64,
}

impl BoundingSphere {
    /// The sphere around a mesh's bounds, carried to world space.
    pub fn of(mesh: &Mesh, world_from_local: Mat4) -> Self {
        let (min, max) = mesh.bounds();
        let center = world_from_local.transform_point3((min + max) * 0.5);
        let scale = [Vec3::X, Vec3::Y, Vec3::Z]
            .map(|axis| world_from_local.transform_vector3(axis).length())
            .into_iter()
            .fold(0.0f32, f32::max);
        Self {
            center: center.as_dvec3(),
            radius: f64::from((max - min).length() * 0.5 * scale),
        }
    }
}

/// The largest diffuse-plus-specular factor a light's color is multiplied by
/// on this object: `max(Kd ⊙ c) + max(Ks)`, `c` the mesh's vertex colors.
fn reflectance(material: &Material, mesh: &Mesh) -> f64 {
    let tint = match (&mesh.colors, material.use_vertex_colors) {
        (Some(colors), true) => colors.iter().fold(0.0f32, |m, c| m.max(c.max_element())),
        _ => 1.0,
    };
    f64::from(material.diffuse.max_element() * tint + material.specular.max_element())
}

/// An upper bound, per channel, of what `light` adds to `object` beyond its
/// ambient: `max(C) · att(nearest distance) · spot · reflectance`.
pub fn contribution_bound(light: &ShadingLight, sphere: &BoundingSphere, reflectance: f64) -> f64 {
    let color = light.color.max_element() * reflectance;
    let (position, cone) = match light.geometry {
        LightGeometry::Directional { .. } => return color,
        LightGeometry::Point { position } => (position, None),
        LightGeometry::Spot {
            position,
            direction,
            cos_outer,
            ..
        } => (position, Some((direction, cos_outer))),
    };
    let to_center = sphere.center - position;
    let distance = to_center.length();
    if let Some((axis, cos_outer)) = cone
        && distance > sphere.radius
    {
        // The sphere lies outside the cone when the angle to its center,
        // less the angle it subtends, exceeds the outer half-angle.
        let to_axis = (to_center / distance).dot(axis).clamp(-1.0, 1.0).acos();
        let subtends = (sphere.radius / distance).asin();
        if to_axis - subtends > cos_outer.clamp(-1.0, 1.0).acos() + CONE_MARGIN {
            return 0.0;
        }
    }
    let nearest = (distance - sphere.radius).max(0.0);
    color * attenuation(light.kc, light.kl, light.kq, nearest)
}

/// The lights of one draw.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjectLights {
    /// Indices into [`LightPlan::uploaded`].
    pub indices: Vec<u32>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightPlan {
    /// The lights sent to the GPU: those that reach some object.
    pub uploaded: Vec<ShadingLight>,
    pub objects: Vec<ObjectLights>,
    /// Σ A of every enabled light, culled or not: the ambient term is
    /// neither attenuated nor coned, so every object gets all of it.
    pub ambient: Vec3,
}

/// Plans the lights of `scene` at `time`, culling within `budget` per object
/// (see [`CULL_BUDGET`]); with no budget, every enabled light goes to every
/// object (the generic path).
pub fn plan_lights(
    scene: &Scene,
    meshes: &[std::sync::Arc<Mesh>],
    time: f32,
    budget: Option<f64>,
) -> LightPlan {
    let lights: Vec<ShadingLight> = scene
        .lights
        .iter()
        .filter_map(|l| ShadingLight::from_light(l, time))
        .collect();
    let mut used = vec![false; lights.len()];
    let per_object: Vec<Vec<usize>> = scene
        .objects
        .iter()
        .zip(meshes)
        .map(|(object, mesh)| match budget {
            Some(budget) => cull_for(object, mesh, &lights, budget),
            None => (0..lights.len()).collect(),
        })
        .collect();
    for kept in &per_object {
        for &i in kept {
            used[i] = true;
        }
    }
    // Compact: uploaded index of each used light.
    let mut remap = vec![0u32; lights.len()];
    let mut uploaded = Vec::new();
    for (i, light) in lights.iter().enumerate() {
        if used[i] {
            remap[i] = uploaded.len() as u32;
            uploaded.push(*light);
        }
    }
    LightPlan {
        uploaded,
        objects: per_object
            .into_iter()
            .map(|kept| ObjectLights {
                indices: kept.iter().map(|&i| remap[i]).collect(),
            })
            .collect(),
        ambient: lights.iter().map(|l| l.ambient).sum::<DVec3>().as_vec3(),
    }
}

/// The lights kept for one object: the weakest are culled while their
/// bounds add up to less than `budget`.
fn cull_for(object: &Object, mesh: &Mesh, lights: &[ShadingLight], budget: f64) -> Vec<usize> {
    let sphere = BoundingSphere::of(mesh, object.transform.world_from_local());
    let reflectance = reflectance(&object.material, mesh);
    let mut bounds: Vec<(usize, f64)> = lights
        .iter()
        .enumerate()
        .map(|(i, light)| (i, contribution_bound(light, &sphere, reflectance)))
        .collect();
    bounds.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut spent = 0.0;
    let mut kept: Vec<usize> = Vec::new();
    for (i, bound) in bounds {
        if spent + bound < budget {
            spent += bound;
        } else {
            kept.push(i);
        }
    }
    kept.sort_unstable();
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Light;
    use crate::shading::cone_cosine;

    fn light(geometry: LightGeometry, kq: f64) -> ShadingLight {
        ShadingLight {
            color: DVec3::ONE,
            ambient: DVec3::ZERO,
            kc: 1.0,
            kl: 0.0,
            kq,
            geometry,
        }
    }

    const UNIT: BoundingSphere = BoundingSphere {
        center: DVec3::ZERO,
        radius: 1.0,
    };

    #[test]
    fn far_weak_lights_are_bounded_below_the_budget() {
        let far = light(
            LightGeometry::Point {
                position: DVec3::new(101.0, 0.0, 0.0),
            },
            1.0,
        );
        // Nearest point at distance 100: att = 1 / (1 + 10⁴).
        let bound = contribution_bound(&far, &UNIT, 1.0);
        assert!((bound - 1.0 / 10_001.0).abs() < 1e-12);
        let near = light(
            LightGeometry::Point {
                position: DVec3::new(2.0, 0.0, 0.0),
            },
            1.0,
        );
        assert!(contribution_bound(&near, &UNIT, 1.0) > 0.4);
        let sun = light(
            LightGeometry::Directional {
                direction: -DVec3::Y,
            },
            0.0,
        );
        assert_eq!(contribution_bound(&sun, &UNIT, 2.0), 2.0);
    }

    #[test]
    fn a_sphere_outside_the_cone_gets_nothing() {
        let spot = |direction| {
            light(
                LightGeometry::Spot {
                    position: DVec3::new(0.0, 5.0, 0.0),
                    direction,
                    cos_inner: cone_cosine(10.0),
                    cos_outer: cone_cosine(20.0),
                    falloff: 1.0,
                },
                0.0,
            )
        };
        assert!(contribution_bound(&spot(-DVec3::Y), &UNIT, 1.0) > 0.9);
        assert_eq!(contribution_bound(&spot(DVec3::X), &UNIT, 1.0), 0.0);
        // Tilted 25° away: the sphere (11.5° across) still touches the 20° cone.
        let tilted = DVec3::new(25f64.to_radians().sin(), -25f64.to_radians().cos(), 0.0);
        assert!(contribution_bound(&spot(tilted), &UNIT, 1.0) > 0.0);
    }

    #[test]
    fn culled_lights_keep_their_ambient_and_the_rest_is_compacted() {
        let mut scene = Scene::default();
        let mut far = Light::point(Vec3::new(1000.0, 0.0, 0.0), Vec3::ONE);
        far.kq = 1.0;
        far.ambient = Vec3::splat(0.25);
        let mut off = Light::point(Vec3::Y, Vec3::ONE);
        off.enabled = false;
        scene.lights = vec![far, Light::point(Vec3::new(0.0, 3.0, 0.0), Vec3::ONE), off];
        scene.lights[1].orbit = None;
        let meshes = crate::mesh::SceneMeshes::build(&scene).expect("meshes").0;
        let plan = plan_lights(&scene, &meshes, 0.0, Some(CULL_BUDGET));
        assert_eq!(
            plan.uploaded.len(),
            1,
            "the far light reaches nothing, the disabled one is gone"
        );
        for object in &plan.objects {
            assert_eq!(object.indices, vec![0]);
        }
        assert_eq!(
            plan.ambient,
            Vec3::splat(0.25),
            "the culled light's ambient stays"
        );
        let generic = plan_lights(&scene, &meshes, 0.0, None);
        assert_eq!(generic.uploaded.len(), 2);
        assert_eq!(generic.objects[0].indices, vec![0, 1]);
    }

    #[test]
    fn many_weak_lights_are_not_all_culled() {
        let mut scene = Scene::default();
        scene.objects.remove(0);
        let meshes = crate::mesh::SceneMeshes::build(&scene).expect("meshes").0;
        let object = &scene.objects[0];
        let sphere = BoundingSphere::of(&meshes[0], object.transform.world_from_local());
        let reflectance = reflectance(&object.material, &meshes[0]);
        // Each bound at 60% of the budget: two together are not negligible.
        let d = (reflectance / (0.6 * CULL_BUDGET) - 1.0).sqrt();
        let position = sphere.center + DVec3::X * (d + sphere.radius);
        let weak = light(LightGeometry::Point { position }, 1.0);
        let bound = contribution_bound(&weak, &sphere, reflectance);
        assert!((bound / CULL_BUDGET - 0.6).abs() < 1e-9, "{bound}");
        let kept = cull_for(object, &meshes[0], &[weak; 8], CULL_BUDGET);
        assert_eq!(kept.len(), 7, "only one fits in the budget: {kept:?}");
    }
}

/// The distance past which `att · peak` stays below [`CULL_BUDGET`]:
/// `kc + kl·d + kq·d² = peak / CULL_BUDGET`. `None` when attenuation never
/// gets there (kl = kq = 0 with `peak / kc` above the budget).
pub fn cutoff_distance(kc: f64, kl: f64, kq: f64, peak: f64) -> Option<f64> {
    let target = peak / CULL_BUDGET;
    if kc >= target {
        return Some(0.0);
    }
    if kq > 0.0 {
        // The positive root of kq·d² + kl·d + (kc - target) = 0.
        let discriminant = kl * kl - 4.0 * kq * (kc - target);
        Some((-kl + discriminant.sqrt()) / (2.0 * kq))
    } else if kl > 0.0 {
        Some((target - kc) / kl)
    } else {
        None
    }
}

#[cfg(test)]
mod cutoff_tests {
    use super::*;

    #[test]
    fn the_cutoff_is_where_attenuation_meets_the_budget() {
        for (kc, kl, kq) in [(1.0, 0.0, 1.0), (1.0, 0.5, 0.0), (0.5, 0.1, 0.02)] {
            let d = cutoff_distance(kc, kl, kq, 2.0).expect("attenuates");
            let at = 2.0 * attenuation(kc, kl, kq, d);
            assert!((at - CULL_BUDGET).abs() < 1e-12, "{kc} {kl} {kq}: {at}");
        }
        assert_eq!(cutoff_distance(1.0, 0.0, 0.0, 1.0), None);
        assert_eq!(cutoff_distance(1000.0, 0.0, 0.0, 1.0), Some(0.0));
    }
}
