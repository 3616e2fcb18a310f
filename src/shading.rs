//! The lighting contract (SPEC.md sections 2, 3 and 6) in plain Rust, f64.
//!
//! Twin of `shaders/lighting.wgsl`: the same function names, the same guards.
//!
//! Glossary (all world space, unit vectors unless said otherwise):
//! `p` the lit point, `n` the surface normal, `v` towards the eye,
//! `l` towards the light, `h = normalize(l + v)`, `r = 2(n·l)n - l`,
//! `d` the distance to a point or spot light, `s` the shininess.

use glam::{DVec3, Vec3};

use crate::scene::{Light, LightKind, Material, OutputEncoding, SpecularModel, TermView};

/// Below this distance a light is "at" the lit point (SPEC.md section 6).
pub const LIGHT_AT_POINT: f64 = 1e-6;
/// The attenuation denominator is clamped to at least this.
pub const MIN_ATTENUATION_DENOMINATOR: f64 = 1e-6;
/// Shorter than this, a normal or `l + v` counts as zero length.
pub const ZERO_LENGTH: f64 = 1e-6;

/// A light as the shader sees it: world space, at one moment, angles as
/// cosines clamped to `[0°, 90°]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingLight {
    pub color: DVec3,
    pub ambient: DVec3,
    pub kc: f64,
    pub kl: f64,
    pub kq: f64,
    pub geometry: LightGeometry,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightGeometry {
    /// `direction`: unit, the way the light travels.
    Directional {
        direction: DVec3,
    },
    Point {
        position: DVec3,
    },
    /// `direction`: unit, the way the spot shines.
    Spot {
        position: DVec3,
        direction: DVec3,
        cos_inner: f64,
        cos_outer: f64,
        falloff: f64,
    },
}

impl ShadingLight {
    /// The light at `time` seconds, or `None` when it is disabled.
    ///
    /// Values pass through `f32` as they do on their way to the GPU, so both
    /// renderers light with the same numbers.
    pub fn from_light(light: &Light, time: f32) -> Option<Self> {
        if !light.enabled {
            return None;
        }
        let position = light.position_at(time).unwrap_or(Vec3::ZERO).as_dvec3();
        let geometry = match light.kind {
            LightKind::Directional { direction } => LightGeometry::Directional {
                direction: direction.normalize_or_zero().as_dvec3(),
            },
            LightKind::Point { .. } => LightGeometry::Point { position },
            LightKind::Spot {
                direction,
                inner_deg,
                outer_deg,
                falloff,
                ..
            } => LightGeometry::Spot {
                position,
                direction: direction.normalize_or_zero().as_dvec3(),
                cos_inner: cone_cosine(inner_deg),
                cos_outer: cone_cosine(outer_deg),
                falloff: f64::from(falloff.max(0.0)),
            },
        };
        Some(Self {
            color: light.color.as_dvec3(),
            ambient: light.ambient.as_dvec3(),
            kc: light.kc.into(),
            kl: light.kl.into(),
            kq: light.kq.into(),
            geometry,
        })
    }
}

/// The cosine of a cone half-angle in degrees, clamped to `[0°, 90°]` and
/// rounded to `f32` as the GPU receives it.
pub fn cone_cosine(degrees: f32) -> f64 {
    f64::from((f64::from(degrees).clamp(0.0, 90.0).to_radians().cos()) as f32)
}

/// A material at one point: vertex colors already applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingMaterial {
    pub ka: DVec3,
    pub kd: DVec3,
    pub ks: DVec3,
    pub ke: DVec3,
    pub s: f64,
}

impl ShadingMaterial {
    /// `Kd ⊙ c` and `Ka ⊙ c` where the material uses the vertex color `c`.
    pub fn at(material: &Material, vertex_color: DVec3) -> Self {
        let tint = if material.use_vertex_colors {
            vertex_color
        } else {
            DVec3::ONE
        };
        Self {
            ka: material.ambient.as_dvec3() * tint,
            kd: material.diffuse.as_dvec3() * tint,
            ks: material.specular.as_dvec3(),
            ke: material.emissive.as_dvec3(),
            s: material.shininess.into(),
        }
    }
}

/// The terms of SPEC.md section 3, summed over the lights, before clamping.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terms {
    pub emissive: DVec3,
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
}

impl Terms {
    pub fn sum(&self) -> DVec3 {
        self.emissive + self.ambient + self.diffuse + self.specular
    }

    /// What the image shows under `view`: the sum, or one term alone
    /// (twin of `terms_view` in WGSL).
    pub fn view(&self, view: TermView) -> DVec3 {
        match view {
            TermView::Full => self.sum(),
            TermView::Emissive => self.emissive,
            TermView::Ambient => self.ambient,
            TermView::Diffuse => self.diffuse,
            TermView::Specular => self.specular,
        }
    }
}

/// `Ka ⊙ A`: neither attenuated nor coned.
pub fn ambient(ka: DVec3, light_ambient: DVec3) -> DVec3 {
    ka * light_ambient
}

/// `max(0, N·L)`.
pub fn diffuse(n_dot_l: f64) -> f64 {
    n_dot_l.max(0.0)
}

/// `x^s` for the specular lobe: `x` clamped to `>= 0`, `x^0 = 1`, and
/// `exp2(s · log2 x)` otherwise, with `0^s = 0` selected, not computed.
pub fn specular_power(x: f64, s: f64) -> f64 {
    let x = x.max(0.0);
    if s == 0.0 {
        1.0
    } else if x == 0.0 {
        0.0
    } else {
        (s * x.log2()).exp2()
    }
}

/// `max(0, N·H)^s`; zero when `L + V` is too short to give `H`.
pub fn specular_blinn_phong(n: DVec3, l: DVec3, v: DVec3, s: f64) -> f64 {
    let l_plus_v = l + v;
    let length = l_plus_v.length();
    if length < ZERO_LENGTH {
        return 0.0;
    }
    specular_power(n.dot(l_plus_v / length), s)
}

/// `max(0, R·V)^s` with `R = 2(N·L)N - L`.
pub fn specular_phong(n: DVec3, l: DVec3, v: DVec3, s: f64) -> f64 {
    let r = 2.0 * n.dot(l) * n - l;
    specular_power(r.dot(v), s)
}

/// The specular factor of `model`.
pub fn specular(model: SpecularModel, n: DVec3, l: DVec3, v: DVec3, s: f64) -> f64 {
    match model {
        SpecularModel::BlinnPhong => specular_blinn_phong(n, l, v, s),
        SpecularModel::Phong => specular_phong(n, l, v, s),
    }
}

/// `1 / (kc + kl·d + kq·d²)`, the denominator clamped to at least 1e-6.
pub fn attenuation(kc: f64, kl: f64, kq: f64, d: f64) -> f64 {
    1.0 / (kc + kl * d + kq * d * d).max(MIN_ATTENUATION_DENOMINATOR)
}

/// `clamp((cosα - cos θout) / (cos θin - cos θout), 0, 1)^f`, with a hard
/// edge at `θout` when `θin >= θout`, and no light outside the outer cone
/// even when `f = 0`.
pub fn spot_factor(cos_alpha: f64, cos_inner: f64, cos_outer: f64, falloff: f64) -> f64 {
    if cos_inner <= cos_outer {
        return if cos_alpha >= cos_outer { 1.0 } else { 0.0 };
    }
    let ramp = ((cos_alpha - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
    if ramp == 0.0 {
        0.0
    } else {
        specular_power(ramp, falloff)
    }
}

/// `L` and `d` for a light at `p`; `L := N, d := 0` when the light sits on
/// the point. `d` is 0 for a directional light.
pub fn light_direction(light: &ShadingLight, p: DVec3, n: DVec3) -> (DVec3, f64) {
    let position = match light.geometry {
        LightGeometry::Directional { direction } => return (-direction, 0.0),
        LightGeometry::Point { position } | LightGeometry::Spot { position, .. } => position,
    };
    let to_light = position - p;
    let d = to_light.length();
    if d < LIGHT_AT_POINT {
        (n, 0.0)
    } else {
        (to_light / d, d)
    }
}

/// `att · spot` for a light whose `L` and `d` are known.
pub fn light_falloff(light: &ShadingLight, l: DVec3, d: f64) -> f64 {
    match light.geometry {
        LightGeometry::Directional { .. } => 1.0,
        LightGeometry::Point { .. } => attenuation(light.kc, light.kl, light.kq, d),
        LightGeometry::Spot {
            direction,
            cos_inner,
            cos_outer,
            falloff,
            ..
        } => {
            attenuation(light.kc, light.kl, light.kq, d)
                * spot_factor((-l).dot(direction), cos_inner, cos_outer, falloff)
        }
    }
}

/// Adds one light's terms at a point (twin of `shade_light` in WGSL).
/// `n = None`: no usable normal, ambient only.
pub fn shade_light(
    terms: &mut Terms,
    light: &ShadingLight,
    p: DVec3,
    n: Option<DVec3>,
    v: DVec3,
    material: &ShadingMaterial,
    model: SpecularModel,
) {
    terms.ambient += ambient(material.ka, light.ambient);
    let Some(n) = n else { return };
    let (l, d) = light_direction(light, p, n);
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 {
        return;
    }
    let spec = specular(model, n, l, v, material.s);
    let scale = light_falloff(light, l, d);
    terms.diffuse += scale * diffuse(n_dot_l) * material.kd * light.color;
    terms.specular += scale * spec * material.ks * light.color;
}

/// The whole sum of SPEC.md section 3 at one point, term by term, before
/// clamping (twin of `shade` in mesh.wgsl).
///
/// `n` is the unit normal, or `None` where even the face normal is
/// degenerate: then only `Ke + Σ Ka ⊙ A` remains.
pub fn shade(
    p: DVec3,
    n: Option<DVec3>,
    eye: DVec3,
    material: &ShadingMaterial,
    lights: &[ShadingLight],
    model: SpecularModel,
) -> Terms {
    let mut terms = Terms {
        emissive: material.ke,
        ..Terms::default()
    };
    let v = (eye - p).normalize_or_zero();
    for light in lights {
        shade_light(&mut terms, light, p, n, v, material, model);
    }
    terms
}

/// A normal made unit, or `None` when it is shorter than [`ZERO_LENGTH`].
pub fn unit_normal(n: DVec3) -> Option<DVec3> {
    let length = n.length();
    (length >= ZERO_LENGTH).then(|| n / length)
}

/// Clamps each channel to `[0, 1]`.
pub fn saturate(c: DVec3) -> DVec3 {
    c.clamp(DVec3::ZERO, DVec3::ONE)
}

/// The sRGB transfer function of one linear channel in `[0, 1]`.
pub fn encode_srgb(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// What the target receives for a clamped color (SPEC.md section 5).
pub fn encode_output(c: DVec3, encoding: OutputEncoding) -> DVec3 {
    match encoding {
        OutputEncoding::Classic => c,
        OutputEncoding::Srgb => DVec3::new(encode_srgb(c.x), encode_srgb(c.y), encode_srgb(c.z)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-12;

    fn point_light(position: DVec3) -> ShadingLight {
        ShadingLight {
            color: DVec3::ONE,
            ambient: DVec3::ZERO,
            kc: 1.0,
            kl: 0.0,
            kq: 0.0,
            geometry: LightGeometry::Point { position },
        }
    }

    fn matte() -> ShadingMaterial {
        ShadingMaterial {
            ka: DVec3::splat(0.5),
            kd: DVec3::new(1.0, 0.5, 0.25),
            ks: DVec3::ZERO,
            ke: DVec3::ZERO,
            s: 1.0,
        }
    }

    #[test]
    fn ambient_is_a_per_channel_product() {
        let c = ambient(DVec3::new(0.5, 1.0, 0.0), DVec3::new(0.2, 0.4, 0.9));
        assert_eq!(c, DVec3::new(0.1, 0.4, 0.0));
    }

    #[test]
    fn diffuse_is_lambert_clamped() {
        assert_eq!(diffuse(0.25), 0.25);
        assert_eq!(diffuse(-0.5), 0.0);
    }

    #[test]
    fn specular_power_rows() {
        // s = 0: x^0 = 1 for every x >= 0, including 0.
        assert_eq!(specular_power(0.0, 0.0), 1.0);
        assert_eq!(specular_power(0.3, 0.0), 1.0);
        // Negative x clamps to 0, and 0^s = 0 for s > 0.
        assert_eq!(specular_power(-0.5, 8.0), 0.0);
        assert_eq!(specular_power(0.0, 1e-3), 0.0);
        assert!((specular_power(0.5, 2.0) - 0.25).abs() < EPS);
        // Very large s: no overflow, the lobe shrinks smoothly.
        let narrow = specular_power(0.9999, 1e4);
        assert!(narrow.is_finite() && narrow > 0.0 && narrow < 0.5);
        assert!(specular_power(0.99999, 1e4) > narrow);
        assert_eq!(specular_power(1.0, 1e4), 1.0);
    }

    #[test]
    fn blinn_phong_and_phong_peak_at_the_mirror_direction() {
        let n = DVec3::Z;
        let l = DVec3::new(1.0, 0.0, 1.0).normalize();
        let v = DVec3::new(-1.0, 0.0, 1.0).normalize();
        assert!((specular_blinn_phong(n, l, v, 50.0) - 1.0).abs() < EPS);
        assert!((specular_phong(n, l, v, 50.0) - 1.0).abs() < EPS);
        // Off the mirror direction, Phong's lobe is the narrower one:
        // the angle between R and V is twice that between N and H.
        let v2 = DVec3::new(-0.5, 0.0, 1.0).normalize();
        let (b, p) = (
            specular_blinn_phong(n, l, v2, 50.0),
            specular_phong(n, l, v2, 50.0),
        );
        assert!(p < b && p > 0.0, "phong {p} blinn {b}");
        let h = (l + v2).normalize();
        assert!((b - n.dot(h).powf(50.0)).abs() < EPS);
        let r = 2.0 * n.dot(l) * n - l;
        assert!((p - r.dot(v2).powf(50.0)).abs() < EPS);
    }

    #[test]
    fn opposite_l_and_v_give_no_blinn_phong_highlight() {
        let l = DVec3::new(0.3, 0.4, 0.866).normalize();
        assert_eq!(specular_blinn_phong(DVec3::Z, l, -l, 0.0), 0.0);
    }

    #[test]
    fn attenuation_rows() {
        assert_eq!(attenuation(1.0, 0.0, 0.0, 5.0), 1.0);
        assert!((attenuation(1.0, 0.5, 0.25, 2.0) - 1.0 / 3.0).abs() < EPS);
        // A denominator below 1e-6 is clamped: finite, at most 1e6.
        assert_eq!(attenuation(0.0, 0.0, 1.0, 0.0), 1e6);
        assert_eq!(attenuation(0.0, 1.0, 0.0, 1e-9), 1e6);
    }

    #[test]
    fn spot_factor_rows() {
        let (inner, outer) = (cone_cosine(20.0), cone_cosine(40.0));
        assert_eq!(spot_factor(1.0, inner, outer, 1.0), 1.0);
        assert_eq!(spot_factor(cone_cosine(50.0), inner, outer, 1.0), 0.0);
        let mid = (inner + outer) / 2.0;
        assert!((spot_factor(mid, inner, outer, 1.0) - 0.5).abs() < EPS);
        assert!((spot_factor(mid, inner, outer, 2.0) - 0.25).abs() < EPS);
        // falloff 0: full light in the whole cone, still none outside it.
        assert_eq!(spot_factor(mid, inner, outer, 0.0), 1.0);
        assert_eq!(spot_factor(cone_cosine(60.0), inner, outer, 0.0), 0.0);
        // θin >= θout: a hard edge at θout.
        let edge = cone_cosine(30.0);
        assert_eq!(spot_factor(cone_cosine(29.0), edge, edge, 1.0), 1.0);
        assert_eq!(spot_factor(cone_cosine(31.0), edge, edge, 1.0), 0.0);
        assert_eq!(
            spot_factor(cone_cosine(29.0), cone_cosine(45.0), edge, 1.0),
            1.0
        );
    }

    #[test]
    fn cone_angles_outside_the_range_are_clamped() {
        assert_eq!(cone_cosine(-10.0), 1.0);
        assert_eq!(cone_cosine(120.0), cone_cosine(90.0));
        assert!(cone_cosine(90.0).abs() < 1e-7);
    }

    #[test]
    fn a_light_at_the_point_shines_along_the_normal() {
        let light = point_light(DVec3::new(1.0, 2.0, 3.0));
        let (l, d) = light_direction(&light, DVec3::new(1.0, 2.0, 3.0 + 1e-9), DVec3::Y);
        assert_eq!((l, d), (DVec3::Y, 0.0));
        let (l, d) = light_direction(&light, DVec3::new(1.0, 2.0, 1.0), DVec3::Y);
        assert_eq!((l, d), (DVec3::Z, 2.0));
    }

    #[test]
    fn back_facing_lights_add_only_ambient() {
        let mut light = point_light(DVec3::new(0.0, -1.0, 0.0));
        light.ambient = DVec3::splat(0.2);
        let material = ShadingMaterial {
            ks: DVec3::ONE,
            s: 0.0,
            ..matte()
        };
        let terms = shade(
            DVec3::ZERO,
            Some(DVec3::Y),
            DVec3::Y * 5.0,
            &material,
            &[light],
            SpecularModel::BlinnPhong,
        );
        assert_eq!(terms.diffuse, DVec3::ZERO);
        // s = 0 would give spec = 1 everywhere, but N·L <= 0 gates it.
        assert_eq!(terms.specular, DVec3::ZERO);
        assert_eq!(terms.ambient, DVec3::splat(0.1));
    }

    #[test]
    fn a_degenerate_normal_leaves_emissive_and_ambient() {
        let mut light = point_light(DVec3::Y);
        light.ambient = DVec3::splat(0.5);
        let material = ShadingMaterial {
            ke: DVec3::new(0.0, 0.0, 0.3),
            ..matte()
        };
        let terms = shade(
            DVec3::ZERO,
            unit_normal(DVec3::splat(1e-9)),
            DVec3::Y,
            &material,
            &[light],
            SpecularModel::Phong,
        );
        assert_eq!(terms.sum(), DVec3::new(0.25, 0.25, 0.55));
    }

    #[test]
    fn the_sum_matches_the_formula() {
        let mut light = point_light(DVec3::new(0.0, 2.0, 0.0));
        (light.kl, light.kq, light.ambient) = (0.5, 0.25, DVec3::splat(0.1));
        light.color = DVec3::new(1.0, 0.8, 0.6);
        let material = ShadingMaterial {
            ks: DVec3::splat(0.5),
            ke: DVec3::splat(0.05),
            s: 10.0,
            ..matte()
        };
        let eye = DVec3::new(0.0, 3.0, 0.0);
        let terms = shade(
            DVec3::ZERO,
            Some(DVec3::Y),
            eye,
            &material,
            &[light, light],
            SpecularModel::BlinnPhong,
        );
        // d = 2, att = 1/(1 + 1 + 1) = 1/3, N·L = 1, N·H = 1.
        let att = 1.0 / 3.0;
        let per_light = material.ka * light.ambient
            + att * (material.kd * light.color + material.ks * light.color);
        let expected = material.ke + 2.0 * per_light;
        assert!(
            (terms.sum() - expected).abs().max_element() < EPS,
            "{terms:?}"
        );
        assert!((saturate(DVec3::new(-1.0, 0.5, 7.0)) - DVec3::new(0.0, 0.5, 1.0)).length() < EPS);
    }

    #[test]
    fn spot_lights_cone_and_attenuate() {
        let spot = ShadingLight {
            kq: 1.0,
            geometry: LightGeometry::Spot {
                position: DVec3::Y,
                direction: -DVec3::Y,
                cos_inner: cone_cosine(10.0),
                cos_outer: cone_cosine(20.0),
                falloff: 1.0,
            },
            ..point_light(DVec3::ZERO)
        };
        let (l, d) = light_direction(&spot, DVec3::ZERO, DVec3::Y);
        assert!((light_falloff(&spot, l, d) - 0.5).abs() < EPS);
        let off_axis = DVec3::new(1.0, 0.0, 0.0);
        let (l, d) = light_direction(&spot, off_axis, DVec3::Y);
        assert_eq!(light_falloff(&spot, l, d), 0.0);
    }

    #[test]
    fn vertex_colors_tint_ambient_and_diffuse_only() {
        let material = Material {
            use_vertex_colors: true,
            ..Material::default()
        };
        let tinted = ShadingMaterial::at(&material, DVec3::new(1.0, 0.5, 0.0));
        assert_eq!(
            tinted.kd,
            material.diffuse.as_dvec3() * DVec3::new(1.0, 0.5, 0.0)
        );
        assert_eq!(
            tinted.ka,
            material.ambient.as_dvec3() * DVec3::new(1.0, 0.5, 0.0)
        );
        assert_eq!(tinted.ks, material.specular.as_dvec3());
        let plain = ShadingMaterial::at(&Material::default(), DVec3::ZERO);
        assert_eq!(plain.kd, Material::default().diffuse.as_dvec3());
    }

    #[test]
    fn srgb_encoding_has_its_known_values() {
        assert_eq!(encode_srgb(0.0), 0.0);
        assert!((encode_srgb(1.0) - 1.0).abs() < EPS);
        assert!((encode_srgb(0.5) - 0.735_356_983).abs() < 1e-6);
    }
}
