//! Where a traced ray meets a triangle, one implementation for the ray
//! tracer, the path tracer and photon mapping, so that the three see the
//! same side, shade and bend by the same normal and leave by the same
//! offset: their images differ only by what the methods themselves do.

use glam::DVec3;

use super::brdf::{Brdf, reflect, refract};
use super::caster;
use crate::geometry::WorldTriangle;
use crate::scene::{Material, Scene};
use crate::shading::ShadingMaterial;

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
pub(crate) struct Side {
    /// The side the facet normal faces (a triangle without one, too thin
    /// to have a plane, is met from the front).
    pub front: bool,
    /// 1 on the front, −1 on the back.
    pub sign: f64,
    /// The facet normal.
    pub face: DVec3,
    /// The interpolated vertex normal, where the triangle has them.
    pub interpolated: Option<DVec3>,
    /// The normal that bends rays (and shades, in the Monte Carlo
    /// methods): the interpolated one where it faces the ray; past a
    /// silhouette, where it does not, the facet's.
    pub n: DVec3,
}

impl Side {
    /// The side of a triangle of facet normal `face` that a ray of unit
    /// direction `dir` meets, `interpolated` its vertex normal at the hit
    /// (both on the front).
    pub fn of(face: Option<DVec3>, interpolated: Option<DVec3>, dir: DVec3) -> Self {
        let face = face.unwrap_or(-dir);
        let front = face.dot(dir) < 0.0;
        let sign = if front { 1.0 } else { -1.0 };
        let (face, interpolated) = (face * sign, interpolated.map(|n| n * sign));
        Self {
            front,
            sign,
            face,
            interpolated,
            n: interpolated.filter(|n| n.dot(dir) < 0.0).unwrap_or(face),
        }
    }

    /// The mirror direction of the unit `dir`: about `n`, or about the
    /// facet where that would go into the surface.
    pub fn reflect(&self, dir: DVec3) -> DVec3 {
        let r = reflect(dir, self.n);
        if r.dot(self.face) > 0.0 {
            r
        } else {
            reflect(dir, self.face)
        }
    }

    /// The direction Snell's law bends the unit `dir` into through a
    /// surface of index `ior` (entering by the front, leaving by the
    /// back): by `n`, or by the facet where that would leave by the wrong
    /// side; `None` on total internal reflection.
    pub fn refract(&self, dir: DVec3, ior: f32) -> Option<DVec3> {
        let ior = f64::from(ior);
        let eta = if self.front { ior.recip() } else { ior };
        refract(dir, self.n, eta).and_then(|t| {
            if t.dot(self.face) < 0.0 {
                Some(t)
            } else {
                refract(dir, self.face, eta)
            }
        })
    }
}

/// A ray's hit as the path tracer and photon mapping light and bounce it.
pub(crate) struct Surface<'a> {
    pub p: DVec3,
    pub side: Side,
    /// The unit direction the ray travelled.
    pub dir: DVec3,
    /// [`ray_offset`] of the triangle.
    pub offset: f64,
    pub material: &'a Material,
    pub shading: ShadingMaterial,
    /// The diffuse and glossy lobes seen from `-dir`; `None` where `Kd`
    /// and `Ks` are black.
    pub brdf: Option<Brdf>,
}

impl<'a> Surface<'a> {
    /// Where the caster's `hit` lies on `triangle` of `scene`, met by a
    /// ray of unit direction `dir`.
    pub fn at(scene: &'a Scene, triangle: &WorldTriangle, hit: &caster::Hit, dir: DVec3) -> Self {
        let b = DVec3::new(
            1.0 - f64::from(hit.u) - f64::from(hit.v),
            hit.u.into(),
            hit.v.into(),
        );
        let side = Side::of(triangle.face_normal, triangle.normal(b), dir);
        let material = &scene.objects[triangle.object].material;
        let shading = ShadingMaterial::tinted(material, || triangle.color(b));
        let brdf = Brdf::new(
            shading.kd,
            shading.ks,
            shading.s,
            scene.specular_model,
            side.n,
            -dir,
        );
        Self {
            p: triangle.point(b),
            side,
            dir,
            offset: ray_offset(triangle),
            material,
            shading,
            brdf,
        }
    }

    /// Where rays leaving by the side the ray came from start.
    pub fn above(&self) -> DVec3 {
        self.p + self.side.face * self.offset
    }

    /// The channels of `Kd + Ks` summed: the weight by which the BRDF is
    /// chosen beside mirror and glass (0 without one).
    pub fn brdf_weight(&self) -> f64 {
        self.brdf.map_or(0.0, |_| {
            (self.shading.kd.max(DVec3::ZERO) + self.shading.ks.max(DVec3::ZERO)).element_sum()
        })
    }

    /// `Km` and `Kt`, and the sum of their channels (0: no delta lobe).
    pub fn delta_weights(&self) -> (DVec3, DVec3, f64) {
        let (km, kt) = (
            self.material.mirror.as_dvec3().max(DVec3::ZERO),
            self.material.transmission.as_dvec3().max(DVec3::ZERO),
        );
        (km, kt, km.element_sum() + kt.element_sum())
    }

    /// The mirrored (`glass` false) or refracted ray's start and unit
    /// direction; total internal reflection mirrors (the transmitted share
    /// is reflected).
    pub fn delta(&self, glass: bool) -> (DVec3, DVec3) {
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
