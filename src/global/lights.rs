//! Sampling the area lights: a triangle's area, a uniform point on it,
//! picking one entry of a table by its weight, and the table of a scene's
//! emitting triangles that next-event estimation picks from by power.

use glam::{DVec3, Vec3A};

use crate::geometry::WorldTriangle;
use crate::scene::Scene;

/// The area of the triangle `[a, b, c]`.
pub fn triangle_area([a, b, c]: &[DVec3; 3]) -> f64 {
    0.5 * (*b - *a).cross(*c - *a).length()
}

/// A point uniform over the triangle `[a, b, c]` from two uniform numbers.
pub fn point_on_triangle([a, b, c]: &[Vec3A; 3], su: f32, sv: f32) -> Vec3A {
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
/// area` over the total, the point then uniform over it. The table keeps
/// what a light sample reads of each in one place (its corners, facet
/// normal, `Ke` and density), in f32: a shadow ray's target is one lookup,
/// not a walk into the world's triangles.
pub(crate) struct Emitters {
    /// Indices into the scene's world triangles.
    pub indices: Vec<usize>,
    /// In f64: the sum of many small powers, whose differences are the
    /// picks' chances.
    cumulative: Vec<f64>,
    table: Vec<Emitter>,
    /// Per world triangle, its entry in `table` ([`NOT_EMITTING`] for one
    /// that does not emit).
    entry: Vec<u32>,
}

/// [`Emitters::entry`] of a triangle that does not emit.
const NOT_EMITTING: u32 = u32::MAX;

/// What a light sample reads of one emitting triangle.
struct Emitter {
    corners: [Vec3A; 3],
    face: Vec3A,
    ke: Vec3A,
    /// The chance of picking it over its area.
    pick_per_area: f32,
}

impl Emitters {
    pub fn new(scene: &Scene, triangles: &[WorldTriangle]) -> Self {
        let ke_of = |t: &WorldTriangle| scene.objects[t.object].material.emissive.as_dvec3();
        let power_per_area = |t: &WorldTriangle| ke_of(t).max(DVec3::ZERO).element_sum();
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
        let mut entry = vec![NOT_EMITTING; triangles.len()];
        let table = (indices.iter().enumerate())
            .map(|(k, &i)| {
                entry[i] = k as u32;
                let t = &triangles[i];
                Emitter {
                    corners: t.positions.map(|p| p.as_vec3a()),
                    face: t.face_normal.unwrap_or_default().as_vec3a(),
                    ke: ke_of(t).as_vec3a(),
                    pick_per_area: (power_per_area(t) / total) as f32,
                }
            })
            .collect();
        Self {
            indices,
            cumulative,
            table,
            entry,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// A point on an emitter from two uniform numbers: the triangle
    /// picked by power (by the first, rescaled to start the point), the
    /// point uniform over it; the triangle's index and the point, `None` in
    /// a scene without emitters.
    pub fn point(&self, [u, v]: [f64; 2]) -> Option<(usize, Vec3A)> {
        let (k, su) = pick_and_rescale(&self.cumulative, u)?;
        let corners = &self.table[k].corners;
        Some((
            self.indices[k],
            point_on_triangle(corners, su as f32, v as f32),
        ))
    }

    /// A shadow ray's target seen from `p`: a point picked as by
    /// [`Self::point`] from two uniform numbers, with the unit direction
    /// to it, its squared distance, the cosine at the emitter, its `Ke`
    /// and the density of picking it per unit area; `None` without
    /// emitters, on `p` itself, or where the point's front faces away from
    /// `p` (it emits nothing that way).
    pub fn sample(&self, p: Vec3A, [u, v]: [f64; 2]) -> Option<LightSample> {
        let (k, su) = pick_and_rescale(&self.cumulative, u)?;
        let emitter = &self.table[k];
        let q = point_on_triangle(&emitter.corners, su as f32, v as f32);
        let to = q - p;
        let d2 = to.length_squared();
        if d2 == 0.0 {
            return None;
        }
        let wi = to * d2.sqrt().recip();
        let cos_light = -emitter.face.dot(wi);
        (cos_light > 0.0).then_some(LightSample {
            q,
            wi,
            d2,
            cos_light,
            ke: emitter.ke,
            pick_per_area: emitter.pick_per_area,
        })
    }

    /// The density per solid angle, seen from `from`, with which
    /// [`Self::point`] picks the point `q` of world triangle `index`.
    pub fn pdf(&self, index: usize, from: Vec3A, q: Vec3A) -> f32 {
        let Some(emitter) = self.table.get(self.entry[index] as usize) else {
            return 0.0;
        };
        let to = q - from;
        let d2 = to.length_squared();
        let cos = -emitter.face.dot(to) / d2.sqrt();
        if cos <= 0.0 {
            0.0
        } else {
            emitter.pick_per_area * d2 / cos
        }
    }
}

/// A point on an emitter and how it is seen from the point that sampled it.
pub(crate) struct LightSample {
    pub q: Vec3A,
    /// Unit, from the sampling point to `q`.
    pub wi: Vec3A,
    pub d2: f32,
    /// `cos θ_Q` at the emitter, positive.
    pub cos_light: f32,
    /// The emitter's `Ke`.
    pub ke: Vec3A,
    /// The density per unit area with which [`Emitters::point`] picks it.
    pub pick_per_area: f32,
}
