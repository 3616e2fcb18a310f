//! Where a traced ray meets a triangle, one implementation for the ray
//! tracer, the path tracer and photon mapping, so that the three see the
//! same side, shade and bend by the same normal and leave by the same
//! offset: their images differ only by what the methods themselves do.
//!
//! The Monte Carlo methods trace in f32 ([`Traced`], [`TracedMaterial`],
//! [`Surface`]); Whitted's image must be the reference's to 1e-6 and
//! recomputes its hits in f64 from the world's triangles, sharing only
//! [`Side`], which is written for either.

use glam::{DVec3, Vec3A};
use num_traits::{Float, One, Zero};

use super::brdf::{Brdf, Lobes, Vector, reflect, refract};
use super::caster;
use crate::geometry::WorldTriangle;
use crate::scene::{Material, SpecularModel};

/// How far a secondary ray starts off its surface, as a share of the
/// largest coordinate of the triangle it leaves: some hundred f32
/// roundings, so that the f32 caster does not find that surface again.
pub(crate) const RAY_OFFSET: f64 = 1e-5;

/// [`RAY_OFFSET`] of `triangle`, in metres.
pub(crate) fn ray_offset(triangle: &WorldTriangle) -> f64 {
    RAY_OFFSET * triangle.reach.max(f64::MIN_POSITIVE)
}

/// The side of a triangle a ray meets, and its normals turned to that
/// side: both sides of a surface are surfaces.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Side<V: Vector> {
    /// The side the facet normal faces (a triangle without one, too thin
    /// to have a plane, is met from the front).
    pub front: bool,
    /// 1 on the front, −1 on the back.
    pub sign: V::Scalar,
    /// The facet normal.
    pub face: V,
    /// The interpolated vertex normal, where the triangle has them.
    pub interpolated: Option<V>,
    /// The normal that bends rays (and shades, in the Monte Carlo
    /// methods): the interpolated one where it faces the ray; past a
    /// silhouette, where it does not, the facet's.
    pub n: V,
}

impl<V: Vector> Side<V> {
    /// The side of a triangle of facet normal `face` that a ray of unit
    /// direction `dir` meets, `interpolated` its vertex normal at the hit
    /// (both on the front).
    pub fn of(face: Option<V>, interpolated: Option<V>, dir: V) -> Self {
        let zero = V::Scalar::zero();
        let face = face.unwrap_or(-dir);
        let front = face.dot(dir) < zero;
        let sign = if front {
            V::Scalar::one()
        } else {
            -V::Scalar::one()
        };
        let (face, interpolated) = (face * sign, interpolated.map(|n| n * sign));
        Self {
            front,
            sign,
            face,
            interpolated,
            n: interpolated.filter(|n| n.dot(dir) < zero).unwrap_or(face),
        }
    }

    /// The mirror direction of the unit `dir`: about `n`, or about the
    /// facet where that would go into the surface.
    pub fn reflect(&self, dir: V) -> V {
        let r = reflect(dir, self.n);
        if r.dot(self.face) > V::Scalar::zero() {
            r
        } else {
            reflect(dir, self.face)
        }
    }

    /// The direction Snell's law bends the unit `dir` into through a
    /// surface of index `ior` (entering by the front, leaving by the
    /// back): by `n`, or by the facet where that would leave by the wrong
    /// side; `None` on total internal reflection.
    pub fn refract(&self, dir: V, ior: V::Scalar) -> Option<V> {
        let eta = if self.front { ior.recip() } else { ior };
        refract(dir, self.n, eta).and_then(|t| {
            if t.dot(self.face) < V::Scalar::zero() {
                Some(t)
            } else {
                refract(dir, self.face, eta)
            }
        })
    }
}

/// A world triangle as the Monte Carlo methods shade it: f32, and only
/// what a hit reads (a third of a [`WorldTriangle`]'s bytes).
pub(crate) struct Traced {
    positions: [Vec3A; 3],
    /// Unit per-corner normals; `None` for a flat facet (every corner's
    /// normal the facet's: nothing to interpolate).
    normals: Option<[Vec3A; 3]>,
    face: Option<Vec3A>,
    colors: [Vec3A; 3],
    pub object: usize,
    /// [`ray_offset`] of the triangle.
    offset: f32,
}

impl Traced {
    pub fn new(t: &WorldTriangle) -> Self {
        let normals = t.normals.map(|n| n.unwrap_or(DVec3::ZERO).as_vec3a());
        Self {
            positions: t.positions.map(|p| p.as_vec3a()),
            normals: (!t.flat).then_some(normals),
            face: t.face_normal.map(|n| n.as_vec3a()),
            colors: t.colors.map(|c| c.as_vec3a()),
            object: t.object,
            offset: ray_offset(t) as f32,
        }
    }

    /// The facet normal, where the triangle has a plane.
    pub fn face(&self) -> Option<Vec3A> {
        self.face
    }

    pub fn offset(&self) -> f32 {
        self.offset
    }

    /// The interpolated normal at barycentric `b`, made unit (the facet's
    /// where that is degenerate, as [`WorldTriangle::normal`]).
    fn normal(&self, b: Vec3A) -> Option<Vec3A> {
        let Some(normals) = self.normals else {
            return self.face;
        };
        let n = mix(normals, b);
        let length = n.length();
        if length >= crate::shading::ZERO_LENGTH as f32 {
            Some(n * length.recip())
        } else {
            self.face
        }
    }
}

/// The corners' values `v` weighted by the barycentric `b`.
fn mix(v: [Vec3A; 3], b: Vec3A) -> Vec3A {
    v[0] * b.x + v[1] * b.y + v[2] * b.z
}

/// An object's material as the Monte Carlo methods read it at every hit:
/// f32, clamped and summed once per world rather than per hit.
pub(crate) struct TracedMaterial {
    /// The diffuse and glossy lobes; `None` where they are black. Where
    /// vertex colours tint `Kd`, made again at each hit from `kd`.
    lobes: Option<Lobes>,
    tinted: bool,
    kd: Vec3A,
    ks: Vec3A,
    s: f32,
    model: SpecularModel,
    pub ke: Vec3A,
    /// `Km` and `Kt`, not negative, and the sum of their channels (0: no
    /// delta lobe).
    km: Vec3A,
    kt: Vec3A,
    delta_weight: f32,
    /// How many of mirror and glass the material has.
    pub delta_lobes: usize,
    ior: f32,
}

impl TracedMaterial {
    pub fn new(material: &Material, model: SpecularModel) -> Self {
        let km = Vec3A::from(material.mirror).max(Vec3A::ZERO);
        let kt = Vec3A::from(material.transmission).max(Vec3A::ZERO);
        let (kd, ks) = (material.diffuse.into(), material.specular.into());
        Self {
            lobes: Lobes::new(kd, ks, material.shininess, model),
            tinted: material.use_vertex_colors,
            kd,
            ks,
            s: material.shininess,
            model,
            ke: material.emissive.into(),
            km,
            kt,
            delta_weight: km.element_sum() + kt.element_sum(),
            delta_lobes: usize::from(km.element_sum() > 0.0) + usize::from(kt.element_sum() > 0.0),
            ior: material.ior,
        }
    }
}

/// A ray's hit as the path tracer and photon mapping light and bounce it.
pub(crate) struct Surface<'a> {
    pub p: Vec3A,
    pub side: Side<Vec3A>,
    /// The unit direction the ray travelled.
    pub dir: Vec3A,
    /// [`ray_offset`] of the triangle.
    pub offset: f32,
    pub material: &'a TracedMaterial,
    /// The diffuse and glossy lobes seen from `-dir`; `None` where `Kd`
    /// and `Ks` are black.
    pub brdf: Option<Brdf>,
}

impl<'a> Surface<'a> {
    /// Where the caster's `hit` lies on `triangle` of material
    /// `material`, met by a ray of unit direction `dir`.
    pub fn at(
        triangle: &Traced,
        material: &'a TracedMaterial,
        hit: &caster::Hit,
        dir: Vec3A,
    ) -> Self {
        let b = Vec3A::new(1.0 - hit.u - hit.v, hit.u, hit.v);
        let side = Side::of(triangle.face, triangle.normal(b), dir);
        let m = material;
        let lobes = match m.tinted {
            true => Lobes::new(m.kd * mix(triangle.colors, b), m.ks, m.s, m.model),
            false => m.lobes,
        };
        let brdf = lobes.map(|lobes| lobes.at(side.n, -dir));
        Self {
            p: mix(triangle.positions, b),
            side,
            dir,
            offset: triangle.offset,
            material,
            brdf,
        }
    }

    /// Where rays leaving by the side the ray came from start.
    pub fn above(&self) -> Vec3A {
        self.p + self.side.face * self.offset
    }

    /// Whether the surface emits towards the ray (emission leaves the
    /// front only, SPEC.md 8.1).
    pub fn emits(&self) -> bool {
        self.side.front && self.material.ke != Vec3A::ZERO
    }

    /// The weight by which the BRDF is chosen beside mirror and glass (0
    /// without one).
    pub fn brdf_weight(&self) -> f32 {
        self.brdf.map_or(0.0, |b| b.weight())
    }

    /// `Km` and `Kt`, and the sum of their channels (0: no delta lobe).
    pub fn delta_weights(&self) -> (Vec3A, Vec3A, f32) {
        let m = self.material;
        (m.km, m.kt, m.delta_weight)
    }

    /// The mirrored (`glass` false) or refracted ray's start and unit
    /// direction; total internal reflection mirrors (the transmitted share
    /// is reflected).
    pub fn delta(&self, glass: bool) -> (Vec3A, Vec3A) {
        if glass && let Some(t) = self.side.refract(self.dir, self.material.ior) {
            return (self.p - self.side.face * self.offset, t);
        }
        (self.above(), self.side.reflect(self.dir))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_from_behind_meets_the_back_with_both_normals_turned() {
        let tilted = DVec3::new(0.6, 0.0, 0.8);
        let side = Side::of(Some(DVec3::Z), Some(tilted), DVec3::Z);
        assert!(!side.front);
        assert_eq!(side.sign, -1.0);
        assert_eq!(side.face, -DVec3::Z);
        assert_eq!((side.interpolated, side.n), (Some(-tilted), -tilted));
        // Without a plane the triangle faces the ray.
        assert!(Side::of(None, None, DVec3::Z).front);
    }

    #[test]
    fn past_a_silhouette_the_facet_shades_and_bends() {
        // Grazing the facet from above, towards where the vertex normal leans.
        let dir = DVec3::new(1.0, 0.0, -0.2).normalize();
        let leaning = DVec3::new(0.8, 0.0, 0.6);
        let side = Side::of(Some(DVec3::Z), Some(leaning), dir);
        assert_eq!((side.interpolated, side.n), (Some(leaning), DVec3::Z));
        // Leaning less, the vertex normal faces the ray but would mirror it
        // into the surface: the facet mirrors it instead.
        let slight = DVec3::new(0.15, 0.0, (1.0f64 - 0.15 * 0.15).sqrt());
        let side = Side::of(Some(DVec3::Z), Some(slight), dir);
        assert_eq!(side.n, slight);
        assert!(reflect(dir, slight).z < 0.0);
        assert_eq!(side.reflect(dir), reflect(dir, DVec3::Z));
    }

    #[test]
    fn glass_bends_in_and_reflects_totally_past_the_critical_angle_out() {
        let face = Some(DVec3::Z);
        let down = DVec3::new(0.0, 0.0, -1.0);
        assert_eq!(Side::of(face, None, down).refract(down, 1.5), Some(down));
        // Leaving at 60° from inside index 1.5: past the critical 41.8°.
        let out = DVec3::new(3f64.sqrt() / 2.0, 0.0, 0.5);
        assert_eq!(Side::of(face, None, out).refract(out, 1.5), None);
        let steep = DVec3::new(0.5, 0.0, 3f64.sqrt() / 2.0);
        let bent = Side::of(face, None, steep).refract(steep, 1.5);
        assert!(bent.is_some_and(|t| (t.x - 0.75).abs() < 1e-12), "{bent:?}");
    }
}
