//! Sampling the area lights: a triangle's area, a uniform point on it,
//! picking one entry of a table by its weight, and the table of a scene's
//! emitting triangles that next-event estimation picks from by power.

use glam::DVec3;

use crate::geometry::WorldTriangle;
use crate::scene::Scene;

/// The area of the triangle `[a, b, c]`.
pub fn triangle_area([a, b, c]: &[DVec3; 3]) -> f64 {
    0.5 * (*b - *a).cross(*c - *a).length()
}

/// A point uniform over the triangle `[a, b, c]` from two uniform numbers.
pub fn point_on_triangle([a, b, c]: &[DVec3; 3], su: f64, sv: f64) -> DVec3 {
    let su = su.sqrt();
    *a * (1.0 - su) + *b * (su * (1.0 - sv)) + *c * (su * sv)
}

/// The entry of a running sum of weights that the uniform `u` picks, each
/// with chance its weight over the total (the last where rounding reaches
/// past it); `None` when there is none.
pub fn pick_from(cumulative: &[f64], u: f64) -> Option<usize> {
    Some(pick_and_rescale(cumulative, u)?.0)
}

/// [`pick_from`], and where `u` fell within the entry's share, again
/// uniform in `[0, 1)`: one number picks the entry and starts what comes
/// next, so that a stratified pair stays stratified over the union of the
/// entries (the two triangles of a quad light, say).
pub fn pick_and_rescale(cumulative: &[f64], u: f64) -> Option<(usize, f64)> {
    let total = *cumulative.last()?;
    let at = u * total;
    let k = (cumulative.partition_point(|&c| c <= at)).min(cumulative.len() - 1);
    let start = if k == 0 { 0.0 } else { cumulative[k - 1] };
    let width = cumulative[k] - start;
    let within = if width > 0.0 {
        (at - start) / width
    } else {
        0.0
    };
    Some((k, within.clamp(0.0, 1.0 - f64::EPSILON)))
}

/// A scene's emitting triangles (those with a plane whose `Ke` has power;
/// they emit from the front), each picked with chance its power `ΣKe ·
/// area` over the total, the point then uniform over it.
pub(crate) struct Emitters {
    /// Indices into the scene's world triangles.
    pub indices: Vec<usize>,
    cumulative: Vec<f64>,
    /// Per world triangle: the chance of picking it over its area (0 for
    /// one that does not emit).
    pick_per_area: Vec<f64>,
}

impl Emitters {
    pub fn new(scene: &Scene, triangles: &[WorldTriangle]) -> Self {
        let power_per_area = |t: &WorldTriangle| {
            let ke = scene.objects[t.object].material.emissive.as_dvec3();
            ke.max(DVec3::ZERO).element_sum()
        };
        let mut indices = Vec::new();
        let mut cumulative = Vec::new();
        let mut total = 0.0;
        for (i, t) in triangles.iter().enumerate() {
            let power = power_per_area(t) * triangle_area(&t.positions);
            if t.face_normal.is_some() && power > 0.0 {
                total += power;
                indices.push(i);
                cumulative.push(total);
            }
        }
        let mut pick_per_area = vec![0.0; triangles.len()];
        for &i in &indices {
            pick_per_area[i] = power_per_area(&triangles[i]) / total;
        }
        Self {
            indices,
            cumulative,
            pick_per_area,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// A point on an emitter from two uniform numbers: the triangle
    /// picked by power (by the first, rescaled to start the point), the
    /// point uniform over it; the triangle's index and the point, `None` in
    /// a scene without emitters.
    pub fn point(&self, triangles: &[WorldTriangle], [u, v]: [f64; 2]) -> Option<(usize, DVec3)> {
        let (k, su) = pick_and_rescale(&self.cumulative, u)?;
        let index = self.indices[k];
        Some((index, point_on_triangle(&triangles[index].positions, su, v)))
    }

    /// A shadow ray's target seen from `p`: a point picked as by
    /// [`Self::point`] from two uniform numbers, with the unit direction
    /// to it, its squared distance and the cosine at the emitter; `None`
    /// without emitters, on `p` itself, or where the point's front faces
    /// away from `p` (it emits nothing that way).
    pub fn sample(
        &self,
        triangles: &[WorldTriangle],
        p: DVec3,
        u: [f64; 2],
    ) -> Option<LightSample> {
        let (index, q) = self.point(triangles, u)?;
        let to = q - p;
        let d2 = to.length_squared();
        if d2 == 0.0 {
            return None;
        }
        let wi = to * d2.sqrt().recip();
        let cos_light = -triangles[index].face_normal.map_or(0.0, |f| f.dot(wi));
        (cos_light > 0.0).then_some(LightSample {
            index,
            q,
            wi,
            d2,
            cos_light,
        })
    }

    /// The density per unit area with which [`Self::point`] picks a point
    /// of triangle `index`.
    pub fn pick_per_area(&self, index: usize) -> f64 {
        self.pick_per_area[index]
    }

    /// The density per solid angle, seen from `from`, with which
    /// [`Self::point`] picks the point `q` of triangle `index`.
    pub fn pdf(&self, triangles: &[WorldTriangle], index: usize, from: DVec3, q: DVec3) -> f64 {
        let pick = self.pick_per_area[index];
        let Some(face) = triangles[index].face_normal else {
            return 0.0;
        };
        let to = q - from;
        let d2 = to.length_squared();
        let cos = -face.dot(to) / d2.sqrt();
        if pick == 0.0 || cos <= 0.0 {
            0.0
        } else {
            pick * d2 / cos
        }
    }
}

/// A point on an emitter and how it is seen from the point that sampled it.
pub(crate) struct LightSample {
    /// The emitting world triangle.
    pub index: usize,
    pub q: DVec3,
    /// Unit, from the sampling point to `q`.
    pub wi: DVec3,
    pub d2: f64,
    /// `cos θ_Q` at the emitter, positive.
    pub cos_light: f64,
}
