//! The pixel probe: why a pixel has its color. Casts the reference's ray
//! through one pixel and evaluates SPEC.md's sum where the shading mode
//! evaluates it (the centroid for Flat, the three corners for Gouraud, the
//! pixel for Phong), term by term and light by light, with `shading.rs`.

use glam::DVec3;

use super::PixelCaster;
use crate::mesh::SceneMeshes;
use crate::scene::{Scene, ShadingMode, SpecularModel};
use crate::shading::{
    LightGeometry, ShadingLight, ShadingMaterial, Terms, encode_output, light_direction,
    light_falloff, saturate, shade_light, specular,
};

/// One light's part at one evaluation point.
#[derive(Clone, Debug, PartialEq)]
pub struct LightProbe {
    /// Index in the scene's light list.
    pub index: usize,
    pub l: DVec3,
    /// `None` where `L + V` is too short to give `H`.
    pub h: Option<DVec3>,
    pub r: DVec3,
    /// Distance to a point or spot light; 0 for a directional one.
    pub d: f64,
    pub n_dot_l: f64,
    pub n_dot_h: Option<f64>,
    pub r_dot_v: f64,
    /// `att · spot`, also where `N·L <= 0` (diffuse and specular are 0 there).
    pub falloff: f64,
    /// `max(0, N·H)^s` or `max(0, R·V)^s`, 0 where N·L <= 0.
    pub spec: f64,
    /// This light's terms (emissive is the point's, not a light's).
    pub terms: Terms,
}

/// Where the model is evaluated, and what it gives there.
#[derive(Clone, Debug, PartialEq)]
pub struct EvaluationPoint {
    pub p: DVec3,
    /// `None` where even the face normal is degenerate.
    pub n: Option<DVec3>,
    pub v: DVec3,
    /// Its share of the pixel: 1, or the barycentric weight for Gouraud.
    pub weight: f64,
    pub material: ShadingMaterial,
    pub lights: Vec<LightProbe>,
    pub terms: Terms,
    /// `saturate(view of terms)`: the clamped color at this point.
    pub color: DVec3,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    pub x: u32,
    pub y: u32,
    pub object: usize,
    pub shading: ShadingMode,
    pub specular_model: SpecularModel,
    /// The surface point the ray meets.
    pub hit: DVec3,
    pub points: Vec<EvaluationPoint>,
    /// The pixel's value: the points' colors mixed by weight, encoded.
    pub pixel: DVec3,
}

/// Probes pixel `(x, y)` of a `width × height` image of `scene` at `time`;
/// `None` for the background (or an invalid scene or pixel).
pub fn probe(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    (width, height): (u32, u32),
    (x, y): (u32, u32),
) -> Option<Probe> {
    if scene.validate().is_err()
        || meshes.0.len() != scene.objects.len()
        || x >= width
        || y >= height
    {
        return None;
    }
    let caster = PixelCaster::new(scene, meshes, |_| true, width, height);
    let (t, b) = caster.cast(x, y)?;
    let material = &scene.objects[t.object].material;
    let lights: Vec<(usize, ShadingLight)> = scene
        .lights
        .iter()
        .enumerate()
        .filter_map(|(i, l)| ShadingLight::from_light(l, time).map(|s| (i, s)))
        .collect();
    let eye = scene.camera.eye().as_dvec3();
    let evaluate = |p: DVec3, n: Option<DVec3>, color: DVec3, weight: f64| {
        let material = ShadingMaterial::at(material, color);
        let v = (eye - p).normalize_or_zero();
        let mut terms = Terms {
            emissive: material.ke,
            ..Terms::default()
        };
        let lights = lights
            .iter()
            .map(|(index, light)| {
                let before = terms;
                shade_light(&mut terms, light, p, n, v, &material, scene.specular_model);
                light_probe(
                    *index,
                    light,
                    p,
                    n,
                    v,
                    &material,
                    scene.specular_model,
                    terms,
                    before,
                )
            })
            .collect();
        EvaluationPoint {
            p,
            n,
            v,
            weight,
            material,
            lights,
            terms,
            color: saturate(terms.view(scene.view)),
        }
    };
    let weights = [b.x, b.y, b.z];
    let (point, phong_normal, phong_color) = t.phong_inputs(b);
    let points = match scene.shading {
        ShadingMode::Flat => vec![evaluate(t.centroid, t.face_normal, t.centroid_color, 1.0)],
        ShadingMode::Gouraud => (0..3)
            .map(|k| evaluate(t.positions[k], t.normals[k], t.colors[k], weights[k]))
            .collect(),
        ShadingMode::Phong => vec![evaluate(point, phong_normal, phong_color, 1.0)],
    };
    let mixed: DVec3 = points.iter().map(|p| p.color * p.weight).sum();
    Some(Probe {
        x,
        y,
        object: t.object,
        shading: scene.shading,
        specular_model: scene.specular_model,
        hit: point,
        pixel: encode_output(saturate(mixed), scene.encoding),
        points,
    })
}

/// The vectors and factors of one light at one point, and its terms (the
/// difference `shade_light` made).
#[allow(clippy::too_many_arguments)]
fn light_probe(
    index: usize,
    light: &ShadingLight,
    p: DVec3,
    n: Option<DVec3>,
    v: DVec3,
    material: &ShadingMaterial,
    model: SpecularModel,
    after: Terms,
    before: Terms,
) -> LightProbe {
    let normal = n.unwrap_or(DVec3::ZERO);
    let (l, d) = light_direction(light, p, normal);
    let n_dot_l = normal.dot(l);
    let l_plus_v = l + v;
    let h = (l_plus_v.length() >= crate::shading::ZERO_LENGTH).then(|| l_plus_v.normalize());
    let r = 2.0 * n_dot_l * normal - l;
    let spec = if n.is_none() || n_dot_l <= 0.0 {
        0.0
    } else {
        specular(model, normal, l, v, material.s)
    };
    LightProbe {
        index,
        l,
        h,
        r,
        d,
        n_dot_l,
        n_dot_h: h.map(|h| normal.dot(h)),
        r_dot_v: r.dot(v),
        // The light's reach is what it is whichever way the surface faces:
        // N·L <= 0 zeroes diffuse and specular, not att·spot.
        falloff: light_falloff(light, l, d),
        spec,
        terms: Terms {
            emissive: DVec3::ZERO,
            ambient: after.ambient - before.ambient,
            diffuse: after.diffuse - before.diffuse,
            specular: after.specular - before.specular,
        },
    }
}

/// Why a pixel is black or burnt white, at its surface point with the
/// interpolated normal (the Phong evaluation, whatever the shading mode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Diagnosis {
    /// Every light has N·L <= 0: no diffuse, no specular.
    pub facing_away: bool,
    /// There are spot lights, and the point is outside all their cones.
    pub outside_cones: bool,
    /// There are point or spot lights, none directional, and every one's
    /// attenuation is below 1/256.
    pub dim: bool,
    /// The sum exceeds 1 in some channel and is clamped.
    pub saturated: bool,
}

/// Attenuation below this counts as dim.
pub const DIM_ATTENUATION: f64 = 1.0 / 256.0;

/// The diagnosis of every pixel of a `width × height` image, row-major;
/// `None` for the background.
pub fn diagnose(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    (width, height): (u32, u32),
) -> Vec<Option<Diagnosis>> {
    use rayon::prelude::*;
    if scene.validate().is_err()
        || meshes.0.len() != scene.objects.len()
        || width == 0
        || height == 0
    {
        return Vec::new();
    }
    let caster = PixelCaster::new(scene, meshes, |_| true, width, height);
    let lights: Vec<ShadingLight> = scene
        .lights
        .iter()
        .filter_map(|l| ShadingLight::from_light(l, time))
        .collect();
    let eye = scene.camera.eye().as_dvec3();
    let spots = lights
        .iter()
        .filter(|l| matches!(l.geometry, LightGeometry::Spot { .. }));
    let has_spots = spots.clone().count() > 0;
    let only_positional = !lights.is_empty()
        && lights
            .iter()
            .all(|l| !matches!(l.geometry, LightGeometry::Directional { .. }));
    (0..width * height)
        .into_par_iter()
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let (t, b) = caster.cast(x, y)?;
            let (p, n, color) = t.phong_inputs(b);
            let material = ShadingMaterial::at(&scene.objects[t.object].material, color);
            let normal = n.unwrap_or(DVec3::ZERO);
            let lit = |l: &ShadingLight| light_direction(l, p, normal);
            let terms = crate::shading::shade(p, n, eye, &material, &lights, scene.specular_model);
            Some(Diagnosis {
                facing_away: n.is_none() || lights.iter().all(|l| normal.dot(lit(l).0) <= 0.0),
                outside_cones: has_spots
                    && spots.clone().all(|l| {
                        let (l_dir, _) = lit(l);
                        let LightGeometry::Spot {
                            direction,
                            cos_inner,
                            cos_outer,
                            falloff,
                            ..
                        } = l.geometry
                        else {
                            return true;
                        };
                        crate::shading::spot_factor(
                            (-l_dir).dot(direction),
                            cos_inner,
                            cos_outer,
                            falloff,
                        ) == 0.0
                    }),
                dim: only_positional
                    && lights.iter().all(|l| {
                        crate::shading::attenuation(l.kc, l.kl, l.kq, lit(l).1) < DIM_ATTENUATION
                    }),
                saturated: terms.view(scene.view).max_element() > 1.0,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::scene::{Light, Material};

    #[test]
    fn att_spot_is_the_lights_own_where_the_surface_faces_away() {
        // A point light 2 below a floor facing up: N·L = -1.
        let mut light = Light::point(Vec3::new(0.0, -2.0, 0.0), Vec3::ONE);
        light.kq = 0.25;
        let light = ShadingLight::from_light(&light, 0.0).expect("enabled");
        let material = ShadingMaterial::at(&Material::default(), DVec3::ONE);
        let (p, n, v) = (DVec3::ZERO, Some(DVec3::Y), DVec3::Y);
        let before = Terms::default();
        let mut after = before;
        let model = SpecularModel::BlinnPhong;
        shade_light(&mut after, &light, p, n, v, &material, model);
        let probed = light_probe(0, &light, p, n, v, &material, model, after, before);
        assert_eq!(probed.n_dot_l, -1.0);
        // att = 1 / (1 + 0.25 · 2²) = 0.5; no cone.
        assert!((probed.falloff - 0.5).abs() < 1e-12, "{}", probed.falloff);
        assert_eq!(probed.terms.diffuse, DVec3::ZERO);
        assert_eq!(probed.terms.specular, DVec3::ZERO);
    }
}
