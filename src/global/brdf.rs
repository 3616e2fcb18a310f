//! SPEC.md 8.1's BRDF, `f_r = Kd/π + Ks · lobe`, with its importance
//! sampling, and the directions the tracers bend rays into: the mirror
//! ([`reflect`]), Snell's law ([`refract`]), frames about a normal, and the
//! power heuristic that weighs two ways of sampling one light.
//!
//! In f32 on glam's SIMD `Vec3A`: the Monte Carlo methods' noise is far
//! above its rounding. The mirror and Snell's law are written once for
//! either precision ([`Vector`]), since Whitted's exact image bends its
//! rays in f64.

use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, PI, TAU};
use std::ops::{Add, Mul, Neg, Sub};

use glam::{DVec3, Vec3A};
use num_traits::{Float, One, Zero};

use crate::scene::SpecularModel;

/// What [`reflect`], [`refract`] and [`super::surface::Side`] need of a
/// vector: f64's `DVec3` where Whitted's image must be the reference's to
/// 1e-6, f32's SIMD `Vec3A` in the Monte Carlo methods.
pub trait Vector:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<Self::Scalar, Output = Self>
{
    type Scalar: Float;
    fn dot(self, other: Self) -> Self::Scalar;
}

impl Vector for DVec3 {
    type Scalar = f64;
    fn dot(self, other: Self) -> f64 {
        DVec3::dot(self, other)
    }
}

impl Vector for Vec3A {
    type Scalar = f32;
    fn dot(self, other: Self) -> f32 {
        Vec3A::dot(self, other)
    }
}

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
    lobes: Lobes,
    /// Unit, on the side of `wo`.
    pub n: Vec3A,
    wo: Vec3A,
}

/// What of a [`Brdf`] does not depend on where it is seen from: `Kd`
/// (tinted), `Ks`, the shininess and model, and the share by which the
/// diffuse lobe is sampled; made once per material where no vertex colour
/// tints it, rather than at every hit.
#[derive(Clone, Copy, Debug)]
pub struct Lobes {
    kd: Vec3A,
    ks: Vec3A,
    s: f32,
    model: SpecularModel,
    /// The chance of sampling the diffuse lobe rather than the specular.
    diffuse_share: f32,
    /// The channels of `Kd + Ks` summed.
    weight: f32,
}

impl Lobes {
    /// `None` where `Kd` and `Ks` are black.
    pub fn new(kd: Vec3A, ks: Vec3A, s: f32, model: SpecularModel) -> Option<Self> {
        let (wd, ws) = (
            kd.max(Vec3A::ZERO).element_sum(),
            ks.max(Vec3A::ZERO).element_sum(),
        );
        (wd + ws > 0.0).then(|| Self {
            kd,
            ks,
            s: s.max(0.0),
            model,
            diffuse_share: wd / (wd + ws),
            weight: wd + ws,
        })
    }

    /// The BRDF at a point of unit normal `n`, seen from `wo` (on the side
    /// of `n`).
    pub fn at(self, n: Vec3A, wo: Vec3A) -> Brdf {
        Brdf { lobes: self, n, wo }
    }
}

impl Brdf {
    pub fn new(
        kd: Vec3A,
        ks: Vec3A,
        s: f32,
        model: SpecularModel,
        n: Vec3A,
        wo: Vec3A,
    ) -> Option<Self> {
        Lobes::new(kd, ks, s, model).map(|lobes| lobes.at(n, wo))
    }

    /// The channels of `Kd + Ks` summed: the weight by which the BRDF is
    /// chosen beside mirror and glass.
    pub fn weight(&self) -> f32 {
        self.lobes.weight
    }

    /// Whether `Ks` is not black: without a glossy lobe nothing of it is
    /// evaluated (its `pow` was a sixth of a path's time on the Cornell
    /// box, whose every `Ks` is 0).
    fn has_glossy(&self) -> bool {
        self.lobes.ks != Vec3A::ZERO
    }

    /// Whether both the diffuse and the glossy lobe are there, so that
    /// [`Self::sample`] chooses between them by its third number.
    pub fn has_two_lobes(&self) -> bool {
        self.lobes.diffuse_share > 0.0 && self.lobes.diffuse_share < 1.0
    }

    /// `(s + 8) / 8π` (Blinn-Phong) or `(s + 2) / 2π` (Phong).
    fn lobe_scale(&self) -> f32 {
        match self.lobes.model {
            SpecularModel::BlinnPhong => (self.lobes.s + 8.0) / (8.0 * PI),
            SpecularModel::Phong => (self.lobes.s + 2.0) / (2.0 * PI),
        }
    }

    /// `f_r(wi, wo)`.
    pub fn eval(&self, wi: Vec3A) -> Vec3A {
        if self.has_glossy() {
            self.diffuse() + self.glossy(wi)
        } else {
            self.diffuse()
        }
    }

    /// `Kd/π`, the diffuse part of [`Self::eval`].
    pub fn diffuse(&self) -> Vec3A {
        self.lobes.kd * FRAC_1_PI
    }

    /// `Ks · lobe`, the glossy part of [`Self::eval`].
    pub fn glossy(&self, wi: Vec3A) -> Vec3A {
        // SPEC.md 8.1's specular factor, `max(0, N·H)^s` or `max(0, R·V)^s`.
        let cos = match self.lobes.model {
            SpecularModel::BlinnPhong => {
                let h = wi + self.wo;
                let length = h.length();
                if length < ZERO_LENGTH {
                    return Vec3A::ZERO;
                }
                self.n.dot(h) / length
            }
            SpecularModel::Phong => reflect(-wi, self.n).dot(self.wo),
        };
        self.lobes.ks * (self.lobe_scale() * power(cos, self.lobes.s))
    }

    /// The density (per solid angle) with which [`Self::sample`] gives `wi`.
    pub fn pdf(&self, wi: Vec3A) -> f32 {
        let cos = self.n.dot(wi);
        if cos <= 0.0 {
            return 0.0;
        }
        if self.lobes.diffuse_share == 1.0 {
            return cos * FRAC_1_PI;
        }
        let power_pdf = |c: f32| (self.lobes.s + 1.0) / TAU * power(c, self.lobes.s);
        let specular = match self.lobes.model {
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
        self.lobes.diffuse_share * cos * FRAC_1_PI + (1.0 - self.lobes.diffuse_share) * specular
    }

    /// A direction `wi` from three uniform numbers (the first two place it
    /// in its lobe, the third picks the lobe), its density, and the
    /// estimate's weight `f_r · cos / pdf`; `None` where the sample leaves
    /// below the surface (it carries nothing).
    pub fn sample(&self, [u, v, lobe]: [f32; 3]) -> Option<(Vec3A, f32, Vec3A)> {
        let wi = if lobe < self.lobes.diffuse_share {
            cosine_around(self.n, u, v)
        } else {
            let cos = u.powf(1.0 / (self.lobes.s + 1.0));
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            let (sin_phi, cos_phi) = sin_cos_turns(v);
            match self.lobes.model {
                SpecularModel::Phong => {
                    around(reflect(-self.wo, self.n), sin * cos_phi, sin * sin_phi, cos)
                }
                SpecularModel::BlinnPhong => {
                    let h = around(self.n, sin * cos_phi, sin * sin_phi, cos);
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
            return Some((wi, pdf, self.lobes.kd));
        }
        (pdf > 0.0).then(|| (wi, pdf, self.eval(wi) * (self.n.dot(wi) / pdf)))
    }
}

/// `max(0, c)^s` as SPEC.md's specular power takes it (`x^0 = 1`), by
/// squaring where `s` is a whole number (as a material's shininess
/// usually is): a few multiplications instead of `pow`'s `exp2` and
/// `log2`, to within an ulp or two.
pub fn power(c: f32, s: f32) -> f32 {
    let c = c.max(0.0);
    if s.fract() == 0.0 && s <= 1024.0 {
        c.powi(s as i32)
    } else {
        c.powf(s)
    }
}

/// How short `L + V` may be and still give a half vector (SPEC.md's).
const ZERO_LENGTH: f32 = crate::shading::ZERO_LENGTH as f32;

/// The unit vector `x · t + y · b + z · axis` in an orthonormal frame
/// `(t, b, axis)` around the unit `axis` (Duff et al., "Building an
/// orthonormal basis, revisited", 2017), for `(x, y, z)` of unit length:
/// the frame keeps it unit to rounding, and every caller's is (a sine and
/// cosine pair), so no square root and division renormalize it.
pub fn around(axis: Vec3A, x: f32, y: f32, z: f32) -> Vec3A {
    let sign = 1.0f32.copysign(axis.z);
    let a = -1.0 / (sign + axis.z);
    let b = axis.x * axis.y * a;
    let t = Vec3A::new(1.0 + sign * axis.x * axis.x * a, sign * b, -sign * axis.x);
    let bt = Vec3A::new(b, sign + axis.y * axis.y * a, -axis.y);
    x * t + y * bt + z * axis
}

/// A direction about the unit `axis` of density `cos θ / π` from two
/// uniform numbers: a uniform point on the unit disc, lifted onto the
/// hemisphere (Malley's method).
pub fn cosine_around(axis: Vec3A, u: f32, v: f32) -> Vec3A {
    let r = u.sqrt();
    let (sin, cos) = sin_cos_turns(v);
    around(axis, r * cos, r * sin, (1.0 - u).max(0.0).sqrt())
}

/// `sin` and `cos` of `2π · turns`, for `turns` in `[0, 1]`, to within
/// 4e-7: the quarter turn nearest, then Taylor polynomials over the eighth
/// of a turn either side of it, without a branch on the quadrant. libm's
/// `sincosf` was a twentieth of a path's time, where every diffuse bounce
/// takes one, and the directions need no better than f32's own rounding.
pub fn sin_cos_turns(turns: f32) -> (f32, f32) {
    let x = turns * 4.0;
    let quadrant = (x + 0.5) as u32;
    let a = (x - quadrant as f32) * FRAC_PI_2;
    let a2 = a * a;
    let sin = a * (1.0 + a2 * (-1.0 / 6.0 + a2 * (1.0 / 120.0 + a2 * (-1.0 / 5040.0))));
    let cos = 1.0 + a2 * (-0.5 + a2 * (1.0 / 24.0 + a2 * (-1.0 / 720.0 + a2 * (1.0 / 40_320.0))));
    // A quarter turn on swaps them; the sine is negative in the second
    // half turn, the cosine in the middle two quarters.
    let swap = 0u32.wrapping_sub(quadrant & 1);
    let (s, c) = (sin.to_bits(), cos.to_bits());
    let sin = (s & !swap) | (c & swap);
    let cos = (c & !swap) | (s & swap);
    let sin_sign = (quadrant >> 1 & 1) << 31;
    let cos_sign = ((quadrant + 1) >> 1 & 1) << 31;
    (
        f32::from_bits(sin ^ sin_sign),
        f32::from_bits(cos ^ cos_sign),
    )
}

/// The power heuristic (β = 2) of a strategy of density `a` beside one of `b`.
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a, b) = (a * a, b * b);
    if a + b > 0.0 { a / (a + b) } else { 0.0 }
}

/// The mirror direction of a unit `dir` about the unit normal `n`.
pub fn reflect<V: Vector>(dir: V, n: V) -> V {
    let two = V::Scalar::one() + V::Scalar::one();
    dir - n * (two * dir.dot(n))
}

/// The direction Snell's law bends a unit `dir` into, through a surface of
/// unit normal `n` facing it (`dir · n < 0`), with `eta` the index of the
/// side it leaves over that of the side it enters; `None` past the critical
/// angle (total internal reflection).
pub fn refract<V: Vector>(dir: V, n: V, eta: V::Scalar) -> Option<V> {
    let (zero, one) = (V::Scalar::zero(), V::Scalar::one());
    let cos_i = -dir.dot(n);
    let sin2_t = eta * eta * (one - cos_i * cos_i).max(zero);
    if sin2_t > one {
        return None;
    }
    Some(dir * eta + n * (eta * cos_i - (one - sin2_t).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_turns_sine_and_cosine_are_libms_to_4e_7_over_the_whole_turn() {
        let mut worst = 0.0f64;
        for i in 0..=100_000 {
            let turns = i as f32 / 100_000.0;
            let (sin, cos) = sin_cos_turns(turns);
            let angle = std::f64::consts::TAU * f64::from(turns);
            let error = (f64::from(sin) - angle.sin())
                .abs()
                .max((f64::from(cos) - angle.cos()).abs());
            worst = worst.max(error);
        }
        assert!(worst < 4e-7, "{worst:e}");
    }

    #[test]
    fn every_quadrant_takes_its_signs_and_the_quarter_turns_are_exact() {
        for (turns, expected) in [
            (0.0, (0.0, 1.0)),
            (0.25, (1.0, 0.0)),
            (0.5, (0.0, -1.0)),
            (0.75, (-1.0, 0.0)),
            (1.0, (0.0, 1.0)),
        ] {
            let (sin, cos) = sin_cos_turns(turns);
            assert!(
                (sin - expected.0).abs() < 1e-7 && (cos - expected.1).abs() < 1e-7,
                "{turns}: ({sin}, {cos})"
            );
        }
        let (sin, cos) = sin_cos_turns(0.625);
        assert!(sin < 0.0 && cos < 0.0, "({sin}, {cos})");
    }
}
