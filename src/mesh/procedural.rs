//! Procedural shapes with exact outward normals. Each takes a tessellation
//! level `n >= 1` (clamped up to 1): the number of subdivisions along its
//! shortest parametric direction.
//!
//! Sizes and radii that validation accepts always build; others (a plane
//! whose cells are below the degenerate-triangle threshold, radii whose sum
//! overflows `f32`) are an error, never a panic.

use std::f32::consts::{PI, TAU};

use glam::Vec3;

use super::indexed::{Mesh, MeshError};

/// Builds a grid of `(u_steps + 1) × (v_steps + 1)` vertices from a surface
/// function `(u, v) in [0, 1]² -> (position, normal)`, two triangles a cell,
/// wound counter-clockwise when seen from the side the normal points to.
fn grid(
    u_steps: u32,
    v_steps: u32,
    surface: impl Fn(f32, f32) -> (Vec3, Vec3),
) -> Result<Mesh, MeshError> {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..=v_steps {
        for i in 0..=u_steps {
            let (p, n) = surface(i as f32 / u_steps as f32, j as f32 / v_steps as f32);
            positions.push(p);
            normals.push(n);
        }
    }
    let row = u_steps + 1;
    let mut triangles = Vec::new();
    for j in 0..v_steps {
        for i in 0..u_steps {
            let a = j * row + i;
            let (b, c, d) = (a + 1, a + row, a + row + 1);
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
    }
    // Poles of a sphere collapse one triangle of each cell there; they are
    // dropped (and counted) by `Mesh::new`, so discount them again.
    let mut mesh = Mesh::new(positions, Some(normals), None, triangles)?;
    mesh.dropped_degenerate = 0;
    Ok(mesh)
}

/// Merges meshes into one index space.
fn merge(parts: impl IntoIterator<Item = Mesh>) -> Result<Mesh, MeshError> {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut triangles = Vec::new();
    for part in parts {
        let base = positions.len() as u32;
        positions.extend(part.positions);
        normals.extend(part.normals);
        triangles.extend(part.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    Mesh::new(positions, Some(normals), None, triangles)
}

/// A unit cube centred on the origin, each face an `n × n` grid with the
/// face's own normal (flat faces, as in the lecture).
pub fn cube(n: u32) -> Result<Mesh, MeshError> {
    let n = n.max(1);
    let faces = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z].map(|normal| {
        // (u, v, normal) right-handed, so u × v = normal: the grid winds outward.
        let u = normal.any_orthonormal_vector();
        let v = normal.cross(u);
        grid(n, n, move |s, t| {
            (0.5 * normal + (s - 0.5) * u + (t - 0.5) * v, normal)
        })
    });
    merge(faces.into_iter().collect::<Result<Vec<_>, _>>()?)
}

/// A square of side `size` in the XZ plane, facing +Y, `n × n` cells.
pub fn plane(size: f32, n: u32) -> Result<Mesh, MeshError> {
    let n = n.max(1);
    grid(n, n, |s, t| {
        (Vec3::new((s - 0.5) * size, 0.0, (0.5 - t) * size), Vec3::Y)
    })
}

/// A UV sphere of radius 1 with `n` rings and `2n` segments.
pub fn sphere(n: u32) -> Result<Mesh, MeshError> {
    let n = n.max(2);
    grid(2 * n, n, |s, t| {
        // Exact poles and seam, so that the pole cells' collapsed triangles
        // are exactly degenerate and the seam closes without a crack.
        let normal = if t == 0.0 || t == 1.0 {
            Vec3::Y * (2.0 * t - 1.0)
        } else {
            let (phi, theta) = (s.fract() * TAU, (1.0 - t) * PI);
            Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            )
        };
        (normal, normal)
    })
}

/// A torus around the Y axis with major radius `major`, tube radius `minor`,
/// `2n` segments around the axis and `n` around the tube.
pub fn torus(major: f32, minor: f32, n: u32) -> Result<Mesh, MeshError> {
    let n = n.max(3);
    grid(2 * n, n, |s, t| {
        // fract: the seams (s or t = 1) land exactly on their start.
        let (phi, theta) = (s.fract() * TAU, t.fract() * TAU);
        let ring = Vec3::new(phi.cos(), 0.0, -phi.sin());
        let normal = theta.cos() * ring + theta.sin() * Vec3::Y;
        (major * ring + minor * normal, normal)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::MeshSource;
    use crate::scene::validate::procedural_triangles;

    /// Every vertex normal is unit, and every face normal agrees with its
    /// vertices' normals (outward winding).
    fn assert_outward(mesh: &Mesh, what: &str) {
        assert!(mesh.triangle_count() > 0, "{what}: no triangles");
        for (i, n) in mesh.normals.iter().enumerate() {
            assert!((n.length() - 1.0).abs() < 1e-5, "{what}: normal {i} = {n}");
        }
        for &tri in &mesh.triangles {
            let face = mesh.face_normal(tri);
            for i in tri {
                let n = mesh.normals[i as usize];
                assert!(face.dot(n) > 0.0, "{what}: triangle {tri:?} winds inward");
            }
        }
    }

    #[test]
    fn shapes_have_outward_unit_normals() {
        for n in [1, 2, 7] {
            assert_outward(&cube(n).expect("valid"), "cube");
            assert_outward(&plane(10.0, n).expect("valid"), "plane");
            assert_outward(&sphere(n + 2).expect("valid"), "sphere");
            assert_outward(&torus(1.0, 0.3, n + 3).expect("valid"), "torus");
        }
    }

    #[test]
    fn tessellation_sets_the_triangle_count() {
        assert_eq!(cube(3).expect("valid").triangle_count(), 6 * 2 * 9);
        assert_eq!(plane(1.0, 4).expect("valid").triangle_count(), 2 * 16);
        // Two triangles a cell except one at each pole cell.
        assert_eq!(
            sphere(8).expect("valid").triangle_count(),
            2 * 16 * 8 - 2 * 16
        );
        assert_eq!(
            torus(1.0, 0.25, 6).expect("valid").triangle_count(),
            2 * 12 * 6
        );
    }

    #[test]
    fn the_count_from_the_parameters_is_the_built_count() {
        let sources = [
            MeshSource::Cube { tessellation: 3 },
            MeshSource::Plane {
                size: 2.0,
                tessellation: 5,
            },
            MeshSource::Sphere { tessellation: 7 },
            MeshSource::Torus {
                major_radius: 1.0,
                minor_radius: 0.5,
                tessellation: 4,
            },
        ];
        for source in sources {
            let built = crate::mesh::build_mesh(&source).expect("valid");
            assert_eq!(
                procedural_triangles(&source),
                Some(built.triangle_count() as u64),
                "{source:?}"
            );
        }
    }

    #[test]
    fn shapes_have_their_nominal_size() {
        let (lo, hi) = cube(2).expect("valid").bounds();
        assert_eq!((lo, hi), (Vec3::splat(-0.5), Vec3::splat(0.5)));
        for p in &sphere(9).expect("valid").positions {
            assert!((p.length() - 1.0).abs() < 1e-6);
        }
        let (lo, hi) = torus(2.0, 0.5, 8).expect("valid").bounds();
        assert!((hi.x - 2.5).abs() < 1e-5 && (lo.y + 0.5).abs() < 1e-5);
    }

    #[test]
    fn shapes_that_cannot_be_built_are_errors() {
        // Every cell below the degenerate-triangle threshold.
        assert_eq!(plane(1e-6, 1), Err(MeshError::Empty { dropped: 2 }));
        assert!(matches!(
            torus(1e-20, 1e-21, 3),
            Err(MeshError::Empty { .. })
        ));
        // major + minor overflows f32.
        assert!(matches!(
            torus(3e38, 1e38, 3),
            Err(MeshError::NonFinitePosition { .. })
        ));
    }
}
