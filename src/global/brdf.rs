//! SPEC.md 8.1's BRDF, `f_r = Kd/π + Ks · lobe`, with its importance
//! sampling, and the directions the tracers bend rays into: the mirror
//! ([`reflect`]), Snell's law ([`refract`]), frames about a normal, and the
//! power heuristic that weighs two ways of sampling one light.

use std::f64::consts::{FRAC_1_PI, PI};

use glam::DVec3;

use crate::scene::SpecularModel;
use crate::shading::specular;

/// The diffuse and glossy part of SPEC.md 8.1's BRDF at one point, seen
/// from `wo`, with its importance sampling: the cosine lobe for `Kd/π`,
/// the specular lobe itself for `Ks · lobe`, one of the two picked by the
/// channels' mean weight; the estimate divides by the mixture's density.
///
/// Blinn-Phong's `(s + 8) / 8π` is the usual approximation of its
/// normalization: at normal incidence its albedo with `Ks = 1` is up to
/// 1.075 (s near 10), where Phong's `(s + 2) / 2π` gives 1 exactly.
#[derive(Clone, Copy, Debug)]
pub struct Brdf {
    kd: DVec3,
    ks: DVec3,
    s: f64,
    model: SpecularModel,
    /// Unit, on the side of `wo`.
    pub n: DVec3,
    wo: DVec3,
    /// The chance of sampling the diffuse lobe rather than the specular.
    diffuse_share: f64,
}

impl Brdf {
    pub fn new(
        kd: DVec3,
        ks: DVec3,
        s: f64,
        model: SpecularModel,
        n: DVec3,
        wo: DVec3,
    ) -> Option<Self> {
        let (wd, ws) = (
            kd.max(DVec3::ZERO).element_sum(),
            ks.max(DVec3::ZERO).element_sum(),
        );
        (wd + ws > 0.0).then(|| Self {
            kd,
            ks,
            s: s.max(0.0),
            model,
            n,
            wo,
            diffuse_share: wd / (wd + ws),
        })
    }

    /// Whether `Ks` is not black: without a glossy lobe nothing of it is
    /// evaluated (its `pow` was a sixth of a path's time on the Cornell
    /// box, whose every `Ks` is 0).
    fn has_glossy(&self) -> bool {
        self.ks != DVec3::ZERO
    }

    /// Whether both the diffuse and the glossy lobe are there, so that
    /// [`Self::sample`] chooses between them by its third number.
    pub fn has_two_lobes(&self) -> bool {
        self.diffuse_share > 0.0 && self.diffuse_share < 1.0
    }

    /// `(s + 8) / 8π` (Blinn-Phong) or `(s + 2) / 2π` (Phong).
    fn lobe_scale(&self) -> f64 {
        match self.model {
            SpecularModel::BlinnPhong => (self.s + 8.0) / (8.0 * PI),
            SpecularModel::Phong => (self.s + 2.0) / (2.0 * PI),
        }
    }

    /// `f_r(wi, wo)`.
    pub fn eval(&self, wi: DVec3) -> DVec3 {
        if self.has_glossy() {
            self.diffuse() + self.glossy(wi)
        } else {
            self.diffuse()
        }
    }

    /// `Kd/π`, the diffuse part of [`Self::eval`].
    pub fn diffuse(&self) -> DVec3 {
        self.kd * FRAC_1_PI
    }

    /// `Ks · lobe`, the glossy part of [`Self::eval`].
    pub fn glossy(&self, wi: DVec3) -> DVec3 {
        self.ks * self.lobe_scale() * specular(self.model, self.n, wi, self.wo, self.s)
    }

    /// The density (per solid angle) with which [`Self::sample`] gives `wi`.
    pub fn pdf(&self, wi: DVec3) -> f64 {
        let cos = self.n.dot(wi);
        if cos <= 0.0 {
            return 0.0;
        }
        if self.diffuse_share == 1.0 {
            return cos * FRAC_1_PI;
        }
        let power_pdf = |c: f64| (self.s + 1.0) / (2.0 * PI) * power(c.max(0.0), self.s);
        let specular = match self.model {
            SpecularModel::Phong => power_pdf(reflect(-self.wo, self.n).dot(wi)),
            SpecularModel::BlinnPhong => {
                let h = (wi + self.wo).normalize_or_zero();
                let wo_h = self.wo.dot(h);
                if wo_h <= 0.0 {
                    0.0
                } else {
                    power_pdf(self.n.dot(h)) / (4.0 * wo_h)
                }
            }
        };
        self.diffuse_share * cos * FRAC_1_PI + (1.0 - self.diffuse_share) * specular
    }

    /// A direction `wi` from three uniform numbers (the first two place it
    /// in its lobe, the third picks the lobe), its density, and the
    /// estimate's weight `f_r · cos / pdf`; `None` where the sample leaves
    /// below the surface (it carries nothing).
    pub fn sample(&self, [u, v, lobe]: [f64; 3]) -> Option<(DVec3, f64, DVec3)> {
        let wi = if lobe < self.diffuse_share {
            cosine_around(self.n, u, v)
        } else {
            let cos = u.powf(1.0 / (self.s + 1.0));
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            let phi = 2.0 * PI * v;
            match self.model {
                SpecularModel::Phong => around(
                    reflect(-self.wo, self.n),
                    sin * phi.cos(),
                    sin * phi.sin(),
                    cos,
                ),
                SpecularModel::BlinnPhong => {
                    let h = around(self.n, sin * phi.cos(), sin * phi.sin(), cos);
                    if self.wo.dot(h) <= 0.0 {
                        return None;
                    }
                    reflect(-self.wo, h)
                }
            }
        };
        let pdf = self.pdf(wi);
        if !self.has_glossy() && pdf > 0.0 {
            // `Kd/π · cos / (cos/π)`: the weight of a cosine sample is Kd.
            return Some((wi, pdf, self.kd));
        }
        (pdf > 0.0).then(|| (wi, pdf, self.eval(wi) * (self.n.dot(wi) / pdf)))
    }
}

/// `c^s`, by squaring where `s` is a whole number (as a material's
/// shininess usually is): a few multiplications instead of `pow`'s `exp2`
/// and `log2`, to within an ulp or two.
pub fn power(c: f64, s: f64) -> f64 {
    if s.fract() == 0.0 && s <= 1024.0 {
        c.powi(s as i32)
    } else {
        c.powf(s)
    }
}

/// The unit vector `x · t + y · b + z · axis` in an orthonormal frame
/// `(t, b, axis)` around the unit `axis` (Duff et al., "Building an
/// orthonormal basis, revisited", 2017), for `(x, y, z)` of unit length:
/// the frame keeps it unit to rounding, and every caller's is (a sine and
/// cosine pair), so no square root and division renormalize it.
pub fn around(axis: DVec3, x: f64, y: f64, z: f64) -> DVec3 {
    let sign = 1.0f64.copysign(axis.z);
    let a = -1.0 / (sign + axis.z);
    let b = axis.x * axis.y * a;
    let t = DVec3::new(1.0 + sign * axis.x * axis.x * a, sign * b, -sign * axis.x);
    let bt = DVec3::new(b, sign + axis.y * axis.y * a, -axis.y);
    x * t + y * bt + z * axis
}

/// A direction about the unit `axis` of density `cos θ / π` from two
/// uniform numbers: a uniform point on the unit disc, lifted onto the
/// hemisphere (Malley's method).
pub fn cosine_around(axis: DVec3, u: f64, v: f64) -> DVec3 {
    let r = u.sqrt();
    // The angle in f32: its sine and cosine are a third of a path's libm
    // time in f64, and a direction good to 1e-7 is far inside the noise.
    let (sin, cos) = (std::f32::consts::TAU * v as f32).sin_cos();
    around(
        axis,
        r * f64::from(cos),
        r * f64::from(sin),
        (1.0 - u).sqrt(),
    )
}

/// The power heuristic (β = 2) of a strategy of density `a` beside one of `b`.
pub fn power_heuristic(a: f64, b: f64) -> f64 {
    let (a, b) = (a * a, b * b);
    if a + b > 0.0 { a / (a + b) } else { 0.0 }
}

/// The mirror direction of a unit `dir` about the unit normal `n`.
pub fn reflect(dir: DVec3, n: DVec3) -> DVec3 {
    dir - 2.0 * dir.dot(n) * n
}

/// The direction Snell's law bends a unit `dir` into, through a surface of
/// unit normal `n` facing it (`dir · n < 0`), with `eta` the index of the
/// side it leaves over that of the side it enters; `None` past the critical
/// angle (total internal reflection).
pub fn refract(dir: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    let cos_i = -dir.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    Some(eta * dir + (eta * cos_i - (1.0 - sin2_t).sqrt()) * n)
}
