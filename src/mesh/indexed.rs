//! The indexed triangle mesh, its invariants and its per-corner stream.

use glam::Vec3;

use super::normals::{crease_normals, doubled_area_vector};
use crate::scene::DEFAULT_CREASE_DEG;

/// Triangles whose doubled area is below this are dropped as degenerate.
const DEGENERATE_AREA: f32 = 1e-12;

/// An indexed triangle mesh in its own (local) space.
///
/// Invariants, established by [`Mesh::new`]: every coordinate is finite, every
/// index is in range, no triangle is degenerate, and `normals` (and `colors`
/// when present) have one entry per position.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub colors: Option<Vec<Vec3>>,
    pub triangles: Vec<[u32; 3]>,
    /// How many degenerate (zero-area) triangles were dropped while building.
    pub dropped_degenerate: usize,
}

/// Why a mesh could not be built from raw arrays.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshError {
    #[error("vertex {index} has a non-finite coordinate")]
    NonFinitePosition { index: usize },
    #[error("vertex {index} has a non-finite normal")]
    NonFiniteNormal { index: usize },
    #[error("vertex {index} has a non-finite or negative color")]
    BadColor { index: usize },
    #[error("triangle {triangle} refers to vertex {index}, but there are only {count}")]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        count: usize,
    },
    #[error("{what} has {got} entries for {expected} vertices")]
    LengthMismatch {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("the mesh has no triangles (after dropping {dropped} degenerate ones)")]
    Empty { dropped: usize },
}

/// One corner of one triangle: everything a shading mode needs there
/// (SPEC.md section 4), with zero-length normals already replaced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    pub position: Vec3,
    /// The vertex normal, or the face normal where the vertex normal has zero length.
    pub normal: Vec3,
    /// The triangle's geometric normal, from its edges (counter-clockwise = outside).
    pub face_normal: Vec3,
    pub centroid: Vec3,
    /// The vertex color, white when the mesh has none.
    pub color: Vec3,
    /// The mean of the triangle's vertex colors: Flat shading's color.
    pub centroid_color: Vec3,
}

impl Mesh {
    /// Builds a mesh, checking the invariants above. Degenerate triangles
    /// are dropped and counted. Missing normals are generated smooth with
    /// the [`DEFAULT_CREASE_DEG`] crease angle, which splits the vertices
    /// on a crease (see [`Mesh::with_crease_normals`]).
    pub fn new(
        positions: Vec<Vec3>,
        normals: Option<Vec<Vec3>>,
        colors: Option<Vec<Vec3>>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Self, MeshError> {
        if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinitePosition { index });
        }
        let count = positions.len();
        if let Some(normals) = &normals {
            check_len("normals", normals.len(), count)?;
            if let Some(index) = normals.iter().position(|n| !n.is_finite()) {
                return Err(MeshError::NonFiniteNormal { index });
            }
        }
        if let Some(colors) = &colors {
            check_len("colors", colors.len(), count)?;
            if let Some(index) = colors
                .iter()
                .position(|c| !c.is_finite() || c.min_element() < 0.0)
            {
                return Err(MeshError::BadColor { index });
            }
        }
        for (triangle, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= count) {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    index,
                    count,
                });
            }
        }
        let before = triangles.len();
        let triangles: Vec<[u32; 3]> = triangles
            .into_iter()
            .filter(|&t| !is_degenerate(&positions, t))
            .collect();
        let dropped_degenerate = before - triangles.len();
        if triangles.is_empty() {
            return Err(MeshError::Empty {
                dropped: dropped_degenerate,
            });
        }
        let mut mesh = match normals {
            Some(normals) => Self {
                positions,
                normals: normals.into_iter().map(unit_or_zero).collect(),
                colors,
                triangles,
                dropped_degenerate: 0,
            },
            None => Self::creased(
                &positions,
                colors.as_deref(),
                &triangles,
                DEFAULT_CREASE_DEG,
            ),
        };
        mesh.dropped_degenerate = dropped_degenerate;
        Ok(mesh)
    }

    /// The same surface with its normals generated anew: smooth, except
    /// across an edge whose faces' normals are more than `crease_deg`
    /// degrees apart, where each side keeps its own (its vertices split
    /// there). The triangles stay in their order; vertices no triangle uses
    /// are dropped.
    pub fn with_crease_normals(&self, crease_deg: f32) -> Self {
        Self {
            dropped_degenerate: self.dropped_degenerate,
            ..Self::creased(
                &self.positions,
                self.colors.as_deref(),
                &self.triangles,
                crease_deg,
            )
        }
    }

    fn creased(
        positions: &[Vec3],
        colors: Option<&[Vec3]>,
        triangles: &[[u32; 3]],
        crease_deg: f32,
    ) -> Self {
        let creased = crease_normals(positions, colors, triangles, crease_deg);
        Self {
            positions: creased.positions,
            normals: creased.normals,
            colors: creased.colors,
            triangles: creased.triangles,
            dropped_degenerate: 0,
        }
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The unit geometric normal of a triangle (zero if degenerate).
    pub fn face_normal(&self, triangle: [u32; 3]) -> Vec3 {
        doubled_area_vector(&self.positions, triangle).normalize_or_zero()
    }

    /// Axis-aligned bounds `(min, max)` of the vertices.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        )
    }

    /// The unwelded stream: three corners per triangle, in triangle order.
    pub fn corners(&self) -> impl Iterator<Item = Corner> + '_ {
        self.triangles.iter().flat_map(move |&tri| {
            let face_normal = self.face_normal(tri);
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            let centroid = (a + b + c) / 3.0;
            let colors = self.colors.as_ref();
            let color_of = |i: u32| colors.map_or(Vec3::ONE, |c| c[i as usize]);
            let centroid_color = tri.map(color_of).iter().sum::<Vec3>() / 3.0;
            tri.map(|i| {
                let i = i as usize;
                let normal = self.normals[i];
                Corner {
                    position: self.positions[i],
                    normal: if normal == Vec3::ZERO {
                        face_normal
                    } else {
                        normal
                    },
                    face_normal,
                    centroid,
                    color: color_of(i as u32),
                    centroid_color,
                }
            })
        })
    }
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), MeshError> {
    if got == expected {
        Ok(())
    } else {
        Err(MeshError::LengthMismatch {
            what,
            got,
            expected,
        })
    }
}

/// `v` made unit, or zero where it has no direction (zero, or not finite).
/// Where its squared length is subnormal (components below about 1e-19) or
/// overflows (above about 1e19), `normalize_or_zero` would give a length of
/// 0.7 to 1 or nothing, so `v` is first scaled by its largest component.
pub fn unit_or_zero(v: Vec3) -> Vec3 {
    if v.length_squared().is_normal() {
        return v.normalize_or_zero();
    }
    let largest = v.abs().max_element();
    if largest > 0.0 && largest.is_finite() {
        (v / largest).normalize_or_zero()
    } else {
        Vec3::ZERO
    }
}

/// Whether a triangle bounds (almost) no area, and is dropped.
pub(super) fn is_degenerate(positions: &[Vec3], triangle: [u32; 3]) -> bool {
    doubled_area_vector(positions, triangle).length() <= DEGENERATE_AREA
}
