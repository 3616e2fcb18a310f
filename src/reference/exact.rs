//! The true surfaces the procedural meshes approximate, for the reference's
//! exact image: a ray meets the analytic shape in the object's local space
//! and is shaded with its exact position and normal.

use glam::DVec3;

use crate::scene::MeshSource;

/// A procedural shape in its local space, with the dimensions its mesh uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Radius 1 around the origin.
    Sphere,
    /// Around +Y: `major` from the axis to the tube's center, tube radius `minor`.
    Torus { major: f64, minor: f64 },
    /// The square `|x|, |z| <= half` in `y = 0`, seen only from above (+Y).
    Plane { half: f64 },
    /// `[-0.5, 0.5]³`.
    Cube,
}

/// Where a ray enters a shape: the ray parameter, the outward normal (not
/// unit), and which face (a cube has 6; the others 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    pub t: f64,
    pub normal: DVec3,
    pub face: u32,
}

impl Shape {
    /// The shape a mesh source is built from; `None` for OBJ files, which
    /// have no surface but their mesh.
    pub fn of(source: &MeshSource) -> Option<Self> {
        match *source {
            MeshSource::Sphere { .. } => Some(Self::Sphere),
            MeshSource::Torus {
                major_radius,
                minor_radius,
                ..
            } => Some(Self::Torus {
                major: major_radius.into(),
                minor: minor_radius.into(),
            }),
            MeshSource::Plane { size, .. } => Some(Self::Plane {
                half: f64::from(size) / 2.0,
            }),
            MeshSource::Cube { .. } => Some(Self::Cube),
            MeshSource::Obj { .. } => None,
        }
    }

    /// How many faces [`ShapeHit::face`] numbers.
    pub fn face_count(self) -> u32 {
        match self {
            Self::Cube => 6,
            _ => 1,
        }
    }

    /// The nearest point with `t` in `[t_min, t_max]` where `origin + t·dir`
    /// enters the shape from outside: back faces are culled, as for meshes.
    pub fn intersect(self, origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let hit = match self {
            Self::Sphere => sphere(origin, dir),
            Self::Torus { major, minor } => torus(major, minor, origin, dir, t_min, t_max),
            Self::Plane { half } => plane(half, origin, dir),
            Self::Cube => cube(origin, dir),
        }?;
        (hit.t >= t_min && hit.t <= t_max).then_some(hit)
    }
}

fn sphere(o: DVec3, d: DVec3) -> Option<ShapeHit> {
    // |o + t d|² = 1, the entry root in the cancellation-free form.
    let (a, b, c) = (d.dot(d), o.dot(d), o.dot(o) - 1.0);
    let disc = b * b - a * c;
    if disc < 0.0 || c < 0.0 {
        // A miss, or an origin inside: the exit is a back face.
        return None;
    }
    let q = -(b + disc.sqrt().copysign(b));
    if q == 0.0 {
        return None;
    }
    let t = (q / a).min(c / q);
    Some(ShapeHit {
        t,
        normal: o + t * d,
        face: 0,
    })
}

fn plane(half: f64, o: DVec3, d: DVec3) -> Option<ShapeHit> {
    if d.y >= 0.0 || o.y < 0.0 {
        return None;
    }
    let t = -o.y / d.y;
    let p = o + t * d;
    (p.x.abs() <= half && p.z.abs() <= half).then_some(ShapeHit {
        t,
        normal: DVec3::Y,
        face: 0,
    })
}

/// The entry `(t, axis, sign of the face normal)` into the box `[lo, hi]`.
fn box_entry(lo: DVec3, hi: DVec3, o: DVec3, d: DVec3) -> Option<(f64, usize, f64, f64)> {
    let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for k in 0..3 {
        let inv = 1.0 / d[k];
        let (t0, t1) = ((lo[k] - o[k]) * inv, (hi[k] - o[k]) * inv);
        let (entry, exit) = (t0.min(t1), t0.max(t1));
        // NaN (a ray in a slab's plane) neither moves nor rejects.
        if entry > near {
            (near, axis) = (entry, k);
        }
        far = far.min(exit);
    }
    (near <= far).then_some((near, axis, -d[axis].signum(), far))
}

fn cube(o: DVec3, d: DVec3) -> Option<ShapeHit> {
    let (t, axis, sign, _) = box_entry(DVec3::splat(-0.5), DVec3::splat(0.5), o, d)?;
    // An origin inside (entry behind it) sees only back faces.
    if t < 0.0 {
        return None;
    }
    let mut normal = DVec3::ZERO;
    normal[axis] = sign;
    Some(ShapeHit {
        t,
        normal,
        face: 2 * axis as u32 + u32::from(sign > 0.0),
    })
}

/// The torus's quartic `(|p|² + R² - r²)² - 4R²(x² + z²) = 0` along the ray,
/// solved inside its bounding box, from the box entry (for conditioning).
fn torus(major: f64, minor: f64, o: DVec3, d: DVec3, t_min: f64, t_max: f64) -> Option<ShapeHit> {
    let extent = DVec3::new(major + minor, minor, major + minor);
    let (entry, _, _, exit) = box_entry(-extent, extent, o, d)?;
    let (start, end) = (entry.max(t_min), exit.min(t_max));
    if start > end {
        return None;
    }
    // s in [0, (end - start)·|d|] along the unit direction u from q.
    let scale = d.length();
    let (q, u) = (o + start * d, d / scale);
    let (qu, qq) = (q.dot(u), q.dot(q));
    let k = qq + major * major - minor * minor;
    let r4 = 4.0 * major * major;
    let poly = [
        k * k - r4 * (q.x * q.x + q.z * q.z),
        4.0 * qu * k - 2.0 * r4 * (q.x * u.x + q.z * u.z),
        4.0 * qu * qu + 2.0 * k - r4 * (u.x * u.x + u.z * u.z),
        4.0 * qu,
        1.0,
    ];
    // The surface is entered where the quartic falls through zero (it is
    // positive outside the tube); a tangent graze is a silhouette, skipped.
    let s = real_roots(&poly, 0.0, (end - start) * scale)
        .into_iter()
        .find(|&s| eval(&derivative(&poly), s) < 0.0)?;
    let p = q + s * u;
    let ring = DVec3::new(p.x, 0.0, p.z).normalize_or_zero();
    Some(ShapeHit {
        t: start + s / scale,
        normal: p - major * ring,
        face: 0,
    })
}

/// `Σ c[i] x^i`, coefficients from the constant term up.
fn eval(poly: &[f64], x: f64) -> f64 {
    poly.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

fn derivative(poly: &[f64]) -> Vec<f64> {
    poly.iter()
        .enumerate()
        .skip(1)
        .map(|(i, &c)| i as f64 * c)
        .collect()
}

/// The real roots of `poly` in `[lo, hi]`, ascending. Between consecutive
/// roots of the derivative the polynomial is monotonic, so each sign change
/// there brackets exactly one root, found by bisection.
fn real_roots(poly: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    match poly.len() {
        0 | 1 => return Vec::new(),
        2 => {
            let x = -poly[0] / poly[1];
            return if (lo..=hi).contains(&x) {
                vec![x]
            } else {
                Vec::new()
            };
        }
        _ => {}
    }
    let mut bounds = vec![lo];
    bounds.extend(real_roots(&derivative(poly), lo, hi));
    bounds.push(hi);
    let mut roots = Vec::new();
    for pair in bounds.windows(2) {
        let (mut a, mut b) = (pair[0], pair[1]);
        let (fa, fb) = (eval(poly, a), eval(poly, b));
        if fa == 0.0 {
            roots.push(a);
            continue;
        }
        if fa.signum() == fb.signum() {
            continue;
        }
        // 100 halvings reach adjacent doubles from any finite bracket.
        for _ in 0..100 {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            if eval(poly, mid).signum() == fa.signum() {
                a = mid;
            } else {
                b = mid;
            }
        }
        roots.push(0.5 * (a + b));
    }
    roots.dedup();
    roots
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-9;

    #[test]
    fn a_ray_enters_the_sphere_at_its_near_side() {
        let hit = Shape::Sphere
            .intersect(DVec3::new(0.0, 0.0, 5.0), -DVec3::Z * 2.0, 0.0, 10.0)
            .expect("hit");
        assert!((hit.t - 2.0).abs() < EPS, "{hit:?}");
        assert!((hit.normal - DVec3::Z).length() < EPS);
        // From inside, only the back face is in front: culled.
        assert_eq!(
            Shape::Sphere.intersect(DVec3::ZERO, DVec3::Z, 0.0, 10.0),
            None
        );
        assert_eq!(
            Shape::Sphere.intersect(DVec3::new(2.0, 0.0, 5.0), -DVec3::Z, 0.0, 10.0),
            None
        );
    }

    #[test]
    fn the_torus_is_hit_on_its_tube() {
        let torus = Shape::Torus {
            major: 1.0,
            minor: 0.25,
        };
        // Straight down through the tube's center line at x = 1.
        let hit = torus
            .intersect(DVec3::new(1.0, 3.0, 0.0), -DVec3::Y, 0.0, 10.0)
            .expect("hit");
        assert!((hit.t - 2.75).abs() < EPS, "{hit:?}");
        assert!((hit.normal.normalize() - DVec3::Y).length() < EPS);
        // Through the hole: a miss.
        assert_eq!(
            torus.intersect(DVec3::new(0.0, 3.0, 0.0), -DVec3::Y, 0.0, 10.0),
            None
        );
        // Along the X axis from outside: the outer rim at x = 1.25.
        let hit = torus
            .intersect(DVec3::new(4.0, 0.0, 0.0), -DVec3::X, 0.0, 10.0)
            .expect("hit");
        assert!((hit.t - 2.75).abs() < EPS, "{hit:?}");
        assert!((hit.normal.normalize() - DVec3::X).length() < EPS);
        // The same ray cut short before the rim.
        assert_eq!(
            torus.intersect(DVec3::new(4.0, 0.0, 0.0), -DVec3::X, 0.0, 2.5),
            None
        );
    }

    #[test]
    fn every_torus_hit_lies_on_the_surface() {
        let (major, minor) = (1.0, 0.35);
        let torus = Shape::Torus { major, minor };
        let mut hits = 0;
        for i in 0..50 {
            for j in 0..50 {
                let origin = DVec3::new(-2.0 + i as f64 * 0.08, 3.0, -2.0 + j as f64 * 0.08);
                let dir = DVec3::new(0.1, -1.0, 0.05);
                if let Some(hit) = torus.intersect(origin, dir, 0.0, 100.0) {
                    let p = origin + hit.t * dir;
                    let tube = (DVec3::new(p.x, 0.0, p.z).length() - major).hypot(p.y);
                    assert!((tube - minor).abs() < 1e-9, "{p} is {tube} from the ring");
                    assert!(hit.normal.dot(dir) < 0.0, "front faces only");
                    hits += 1;
                }
            }
        }
        assert!(hits > 300, "{hits} hits");
    }

    #[test]
    fn plane_and_cube_are_one_sided_and_bounded() {
        let plane = Shape::Plane { half: 2.0 };
        let hit = plane
            .intersect(DVec3::new(1.0, 2.0, -1.5), -DVec3::Y, 0.0, 10.0)
            .expect("hit");
        assert_eq!((hit.t, hit.normal), (2.0, DVec3::Y));
        assert_eq!(
            plane.intersect(DVec3::new(1.0, -2.0, 0.0), DVec3::Y, 0.0, 10.0),
            None
        );
        assert_eq!(
            plane.intersect(DVec3::new(3.0, 2.0, 0.0), -DVec3::Y, 0.0, 10.0),
            None
        );

        let hit = Shape::Cube
            .intersect(DVec3::new(0.2, 0.1, -3.0), DVec3::Z, 0.0, 10.0)
            .expect("hit");
        assert_eq!((hit.t, hit.normal, hit.face), (2.5, -DVec3::Z, 4));
        assert_eq!(
            Shape::Cube.intersect(DVec3::ZERO, DVec3::Z, 0.0, 10.0),
            None
        );
    }

    #[test]
    fn roots_are_isolated_and_ascending() {
        // (x - 1)(x - 2)(x - 3)(x - 4) = x⁴ - 10x³ + 35x² - 50x + 24.
        let roots = real_roots(&[24.0, -50.0, 35.0, -10.0, 1.0], 0.0, 10.0);
        assert_eq!(roots.len(), 4, "{roots:?}");
        for (root, expected) in roots.iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((root - expected).abs() < 1e-12, "{roots:?}");
        }
        assert_eq!(
            real_roots(&[24.0, -50.0, 35.0, -10.0, 1.0], 1.5, 2.5).len(),
            1
        );
        assert!(real_roots(&[1.0, 0.0, 1.0], -5.0, 5.0).is_empty());
    }
}
