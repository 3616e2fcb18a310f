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

/// A point uniform over the triangle `[a, b, c]` from two uniform numbers,
/// by Heitz's low-distortion map ("A Low-Distortion Map Between Triangle
/// and Square", 2019): no square root, and a stratified pair stays
/// stratified over the triangle.
pub fn point_on_triangle([a, b, c]: &[Vec3A; 3], u: f32, v: f32) -> Vec3A {
    let (wa, wb) = if v > u {
        (u * 0.5, v - u * 0.5)
    } else {
        (u - v * 0.5, v * 0.5)
    };
    *a * wa + *b * wb + *c * (1.0 - wa - wb)
}

/// Entries picked by their weights with one uniform number, without a
/// branch or a division per pick (the emitters' pick was one of the
/// heaviest steps of a path).
pub(crate) struct Picker {
    /// The running sum of the weights before each entry, then the total;
    /// in f64, since the differences of a sum of many small weights are
    /// the chances.
    starts: Vec<f64>,
    /// Per entry, 1 / its weight (0 for a weight of 0).
    inverse_weights: Vec<f64>,
}

impl Picker {
    pub fn new(weights: impl IntoIterator<Item = f64>) -> Self {
        let (mut starts, mut inverse_weights) = (vec![0.0], Vec::new());
        for w in weights {
            starts.push(starts[starts.len() - 1] + w);
            inverse_weights.push(if w > 0.0 { w.recip() } else { 0.0 });
        }
        Self {
            starts,
            inverse_weights,
        }
    }

    /// The weights' sum.
    pub fn total(&self) -> f64 {
        self.starts[self.starts.len() - 1]
    }

    /// The entry `u` picks, each with chance its weight over the total
    /// (the last where rounding reaches past it), and where `u` fell
    /// within the entry's share, again uniform in `[0, 1)`: one number
    /// picks the entry and starts what comes next, so that a stratified
    /// pair stays stratified over the union of the entries (the two
    /// triangles of a quad light, say). `None` without entries.
    pub fn pick(&self, u: f64) -> Option<(usize, f64)> {
        let last = self.inverse_weights.len().checked_sub(1)?;
        let at = u * self.total();
        let k = self.starts[1..].partition_point(|&c| c <= at).min(last);
        let within = (at - self.starts[k]) * self.inverse_weights[k];
        Some((k, within.clamp(0.0, 1.0 - f64::EPSILON)))
    }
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
    /// Picks an entry of `table` by power.
    picker: Picker,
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
        let mut powers = Vec::new();
        for (i, t) in triangles.iter().enumerate() {
            let power = power_per_area(t) * triangle_area(&t.positions);
            if t.face_normal.is_some() && power > 0.0 {
                indices.push(i);
                powers.push(power);
            }
        }
        let picker = Picker::new(powers);
        let total = picker.total();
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
            picker,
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
    pub fn point(&self, u: [f64; 2]) -> Option<(usize, Vec3A)> {
        let (k, q) = self.pick_point(u)?;
        Some((self.indices[k], q))
    }

    /// [`Self::point`] by the entry of `table` it picked.
    fn pick_point(&self, [u, v]: [f64; 2]) -> Option<(usize, Vec3A)> {
        let (k, su) = self.picker.pick(u)?;
        let corners = &self.table[k].corners;
        Some((k, point_on_triangle(corners, su as f32, v as f32)))
    }

    /// A shadow ray's target seen from `p`: a point picked as by
    /// [`Self::point`] from two uniform numbers, with the unit direction
    /// to it, its squared distance, the cosine at the emitter, its `Ke`
    /// and the density of picking it per unit area; `None` without
    /// emitters, on `p` itself, or where the point's front faces away from
    /// `p` (it emits nothing that way).
    pub fn sample(&self, p: Vec3A, u: [f64; 2]) -> Option<LightSample> {
        let (k, q) = self.pick_point(u)?;
        let emitter = &self.table[k];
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_picker_picks_by_weight_and_rescales_within_the_entry() {
        let picker = Picker::new([1.0, 0.0, 3.0]);
        assert_eq!(picker.total(), 4.0);
        assert_eq!(picker.pick(0.0), Some((0, 0.0)));
        assert_eq!(picker.pick(0.125), Some((0, 0.5)));
        // The empty entry is never picked: 0.25 starts the third.
        assert_eq!(picker.pick(0.25), Some((2, 0.0)));
        assert_eq!(picker.pick(0.625), Some((2, 0.5)));
        let (k, within) = picker.pick(1.0).expect("an entry");
        assert_eq!(k, 2);
        assert!(within < 1.0);
        assert_eq!(Picker::new([]).pick(0.5), None);
    }

    #[test]
    fn heitz_map_is_uniform_over_the_triangle() {
        // A grid over the square lands evenly on the four triangles of
        // the midpoint subdivision, and inside the triangle.
        let corners = [Vec3A::ZERO, Vec3A::X, Vec3A::Y];
        let mut cells = [0u32; 4];
        let n = 200;
        for i in 0..n {
            for j in 0..n {
                let (u, v) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let p = point_on_triangle(&corners, u, v);
                assert!(p.x >= 0.0 && p.y >= 0.0 && p.x + p.y <= 1.0 + 1e-6, "{p}");
                let cell = match (p.x > 0.5, p.y > 0.5) {
                    (true, _) => 0,
                    (_, true) => 1,
                    _ if p.x + p.y < 0.5 => 2,
                    _ => 3,
                };
                cells[cell] += 1;
            }
        }
        let quarter = (n * n / 4) as f64;
        for c in cells {
            assert!((f64::from(c) - quarter).abs() < 0.02 * quarter, "{cells:?}");
        }
    }
}
