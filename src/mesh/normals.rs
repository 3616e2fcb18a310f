//! Smooth vertex normals with a crease angle: the faces around a vertex are
//! averaged only across edges where they meet at no more than the crease
//! angle, so a model's hard edges (fandisk's, a block's) stay sharp while a
//! scanned surface (the bunny) stays smooth.
//!
//! - Faces are neighbours across an edge when they share its two end
//!   positions: vertices at the same place are one for this, so that a
//!   model split at its texture seams (`v/vt` faces) is smoothed across them.
//! - An edge of three or more faces (non-manifold) is a crease.
//! - A place is split into one vertex per group of its faces that smooth
//!   edges connect (and per color, where vertices there differ); each group's normal is the mean of its faces' normals weighted
//!   by the face's angle at the vertex, which does not depend on how a
//!   polygon was cut into triangles (a cube's corner is exactly the diagonal).

use std::collections::HashMap;

use glam::Vec3;

/// A mesh's vertices split along its creases, each with its normal.
pub(super) struct Creased {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub colors: Option<Vec<Vec3>>,
    /// The same triangles in the same order, indexing the split vertices.
    pub triangles: Vec<[u32; 3]>,
}

/// Normals for `triangles` (none degenerate) over `positions` (and their
/// `colors`, carried to the split vertices), smooth except across edges
/// whose faces' normals are more than `crease_deg` apart. Vertices no
/// triangle uses are dropped.
pub(super) fn crease_normals(
    positions: &[Vec3],
    colors: Option<&[Vec3]>,
    triangles: &[[u32; 3]],
    crease_deg: f32,
) -> Creased {
    let face_normals: Vec<Vec3> = triangles
        .iter()
        .map(|&t| doubled_area_vector(positions, t).normalize_or_zero())
        .collect();
    // One id per distinct position (-0 and 0 alike).
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let place: Vec<u32> = positions
        .iter()
        .map(|p| {
            let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect();
    let place_of = |corner: usize| place[triangles[corner / 3][corner % 3] as usize];

    // Each edge as (its two places, the corner it starts from), sorted so
    // that the faces of one edge are side by side.
    let mut edges: Vec<(u64, u32)> = (0..triangles.len() * 3)
        .map(|corner| {
            let next = corner - corner % 3 + (corner + 1) % 3;
            let (a, b) = (place_of(corner), place_of(next));
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            (key, corner as u32)
        })
        .collect();
    edges.sort_unstable();

    // Corners joined across smooth edges, per place.
    let mut groups = Groups::new(triangles.len() * 3);
    // Past 180° every edge is smooth; the margin keeps coplanar faces
    // (whose normals' dot product may round below 1) together at 0°.
    let smooth_cos = crease_deg.to_radians().cos() - 1e-6;
    for run in edges.chunk_by(|x, y| x.0 == y.0) {
        let &[(_, c1), (_, c2)] = run else {
            continue;
        };
        let (c1, c2) = (c1 as usize, c2 as usize);
        if face_normals[c1 / 3].dot(face_normals[c2 / 3]) < smooth_cos {
            continue;
        }
        let next = |c: usize| c - c % 3 + (c + 1) % 3;
        for a in [c1, next(c1)] {
            if let Some(b) = [c2, next(c2)]
                .into_iter()
                .find(|&b| place_of(b) == place_of(a))
            {
                groups.join(a, b);
            }
        }
    }

    let mut sums = vec![Vec3::ZERO; triangles.len() * 3];
    for (t, &triangle) in triangles.iter().enumerate() {
        let [a, b, c] = triangle.map(|i| positions[i as usize]);
        for (k, (from, to1, to2)) in [(a, b, c), (b, c, a), (c, a, b)].into_iter().enumerate() {
            let (u, v) = (to1 - from, to2 - from);
            let angle = u.cross(v).length().atan2(u.dot(v));
            let root = groups.root(3 * t + k);
            sums[root] += angle * face_normals[t];
        }
    }

    // One vertex per place, group and color, in the order corners meet
    // them: input vertices at one place (a seam) are welded where their
    // colors agree.
    let mut split: HashMap<(u32, usize, [u32; 3]), u32> = HashMap::new();
    let mut out = Creased {
        positions: Vec::new(),
        normals: Vec::new(),
        colors: colors.map(|_| Vec::new()),
        triangles: Vec::with_capacity(triangles.len()),
    };
    for (t, triangle) in triangles.iter().enumerate() {
        let mut indices = [0; 3];
        for (k, &vertex) in triangle.iter().enumerate() {
            let root = groups.root(3 * t + k);
            let color = colors.map_or([0; 3], |c| c[vertex as usize].to_array().map(f32::to_bits));
            let key = (place[vertex as usize], root, color);
            indices[k] = *split.entry(key).or_insert_with(|| {
                out.positions.push(positions[vertex as usize]);
                out.normals.push(sums[root].normalize_or_zero());
                if let (Some(out), Some(colors)) = (out.colors.as_mut(), colors) {
                    out.push(colors[vertex as usize]);
                }
                // No more than the corners, which the caller's u32 indices count.
                (out.positions.len() - 1) as u32
            });
        }
        out.triangles.push(indices);
    }
    out
}

/// Union-find over the corners of a mesh.
struct Groups(Vec<usize>);

impl Groups {
    fn new(count: usize) -> Self {
        Self((0..count).collect())
    }

    fn root(&mut self, mut corner: usize) -> usize {
        while self.0[corner] != corner {
            // Path halving keeps the trees shallow.
            self.0[corner] = self.0[self.0[corner]];
            corner = self.0[corner];
        }
        corner
    }

    fn join(&mut self, a: usize, b: usize) {
        let (a, b) = (self.root(a), self.root(b));
        self.0[a.max(b)] = a.min(b);
    }
}

/// `(b - a) × (c - a)`: twice the area, along the outward normal.
pub(super) fn doubled_area_vector(positions: &[Vec3], [a, b, c]: [u32; 3]) -> Vec3 {
    let [a, b, c] = [a, b, c].map(|i| positions[i as usize]);
    (b - a).cross(c - a)
}

#[cfg(test)]
mod tests {
    use super::super::Mesh;
    use super::*;

    /// A cube of 8 shared corners and 12 triangles, wound outwards, with
    /// each face's diagonal chosen so that corners meet 1 or 2 of its
    /// triangles (which area weighting would skew).
    fn welded_cube() -> Mesh {
        let positions = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2) as f32) * 2.0 - 1.0)
            .collect();
        let quads = [
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
        ];
        let triangles = quads
            .iter()
            .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
            .collect();
        Mesh::new(positions, None, None, triangles).expect("a cube")
    }

    #[test]
    fn at_30_degrees_a_cube_keeps_its_faces_flat() {
        let cube = welded_cube();
        // 8 corners, each split into its 3 faces.
        assert_eq!(cube.positions.len(), 24);
        for corner in cube.corners() {
            assert!(
                (corner.normal - corner.face_normal).length() < 1e-6,
                "{} at {}, face {}",
                corner.normal,
                corner.position,
                corner.face_normal
            );
        }
    }

    #[test]
    fn at_180_degrees_a_cube_corner_is_the_mean_of_its_faces() {
        let cube = welded_cube().with_crease_normals(180.0);
        assert_eq!(cube.positions.len(), 8);
        for (position, normal) in cube.positions.iter().zip(&cube.normals) {
            // Each face meets a corner at 90° in all, however it is cut.
            let diagonal = position.normalize();
            assert!(
                (*normal - diagonal).length() < 1e-6,
                "{normal} at {position}"
            );
        }
        // 90° is not past 90°: smooth too; just under, sharp again.
        assert_eq!(welded_cube().with_crease_normals(90.0).positions.len(), 8);
        assert_eq!(welded_cube().with_crease_normals(89.0).positions.len(), 24);
    }

    #[test]
    fn coplanar_faces_stay_together_at_0_degrees_and_colors_follow_the_split() {
        // A square of two triangles, folded up along x = 1 into a second one.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::Z,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 1.0),
        ];
        let colors: Vec<Vec3> = (0..6).map(|i| Vec3::splat(i as f32)).collect();
        let triangles = vec![[0, 2, 1], [0, 3, 2], [1, 2, 5], [1, 5, 4]];
        let mesh = Mesh::new(positions, None, Some(colors), triangles).expect("valid");
        let flat = mesh.with_crease_normals(0.0);
        // The fold's two vertices split; the square's diagonal does not.
        assert_eq!(flat.positions.len(), 8);
        assert_eq!(mesh.positions.len(), 8, "90° is past the default 30°");
        let colors = flat.colors.as_ref().expect("colors");
        for (i, position) in flat.positions.iter().enumerate() {
            assert_eq!(
                colors[i],
                Vec3::splat(match position.to_array() {
                    [0.0, 0.0, 0.0] => 0.0,
                    [1.0, 0.0, 0.0] => 1.0,
                    [1.0, 0.0, 1.0] => 2.0,
                    [0.0, 0.0, 1.0] => 3.0,
                    [1.0, 1.0, 0.0] => 4.0,
                    _ => 5.0,
                })
            );
        }
        // Smooth across the fold at 180°: the fold's normal is halfway.
        let smooth = mesh.with_crease_normals(180.0);
        assert_eq!(smooth.positions.len(), 6);
        let fold = smooth.normals[smooth
            .positions
            .iter()
            .position(|&p| p == Vec3::X)
            .expect("x")];
        assert!(
            (fold - Vec3::new(-1.0, 1.0, 0.0).normalize()).length() < 1e-6,
            "{fold}"
        );
    }
}
