//! A bounding volume hierarchy over world-space triangles, for casting one
//! ray per pixel: median splits on the longest axis, small leaves.

use glam::DVec3;

const LEAF_SIZE: usize = 4;
/// Below this `|det|`, a ray runs parallel to the triangle's plane.
const PARALLEL: f64 = 1e-18;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: DVec3,
    max: DVec3,
    /// Leaf: index of the first triangle in `order`; inner: index of the right child.
    start: usize,
    /// Leaf: number of triangles; inner: 0 (the left child follows directly).
    count: usize,
}

pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangle indices in leaf order.
    order: Vec<usize>,
    triangles: Vec<[DVec3; 3]>,
}

/// The nearest front-facing hit: which triangle, the ray parameter, and the
/// barycentric weights of its three corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub triangle: usize,
    pub t: f64,
    pub barycentric: DVec3,
}

impl Bvh {
    pub fn new(triangles: Vec<[DVec3; 3]>) -> Self {
        let mut order: Vec<usize> = (0..triangles.len()).collect();
        let centroids: Vec<DVec3> = triangles
            .iter()
            .map(|t| (t[0] + t[1] + t[2]) / 3.0)
            .collect();
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF_SIZE + 1);
        if !triangles.is_empty() {
            build(&mut nodes, &mut order, 0, &triangles, &centroids);
        }
        Self {
            nodes,
            order,
            triangles,
        }
    }

    /// The nearest hit with `t` in `[t_min, t_max]` along `origin + t·dir`
    /// on a triangle that faces the ray (counter-clockwise seen from it).
    pub fn intersect(&self, origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv_dir = dir.recip();
        let mut best: Option<Hit> = None;
        let mut limit = t_max;
        let mut stack = vec![0usize];
        while let Some(index) = stack.pop() {
            let node = self.nodes[index];
            if !slab_hit(node.min, node.max, origin, inv_dir, t_min, limit) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.start);
                stack.push(index + 1);
                continue;
            }
            for &triangle in &self.order[node.start..node.start + node.count] {
                if let Some((t, barycentric)) =
                    intersect_triangle(&self.triangles[triangle], origin, dir)
                    && t >= t_min
                    && t <= limit
                {
                    limit = t;
                    best = Some(Hit {
                        triangle,
                        t,
                        barycentric,
                    });
                }
            }
        }
        best
    }
}

fn build(
    nodes: &mut Vec<Node>,
    order: &mut [usize],
    offset: usize,
    triangles: &[[DVec3; 3]],
    centroids: &[DVec3],
) {
    let (min, max) = order
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &i| {
            let [a, b, c] = triangles[i];
            (lo.min(a).min(b).min(c), hi.max(a).max(b).max(c))
        });
    let index = nodes.len();
    nodes.push(Node {
        min,
        max,
        start: offset,
        count: order.len(),
    });
    if order.len() <= LEAF_SIZE {
        return;
    }
    let extent = max - min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a][axis].total_cmp(&centroids[b][axis])
    });
    let (left, right) = order.split_at_mut(mid);
    build(nodes, left, offset, triangles, centroids);
    let right_index = nodes.len();
    build(nodes, right, offset + mid, triangles, centroids);
    nodes[index].start = right_index;
    nodes[index].count = 0;
}

fn slab_hit(min: DVec3, max: DVec3, origin: DVec3, inv_dir: DVec3, t_min: f64, t_max: f64) -> bool {
    let t0 = (min - origin) * inv_dir;
    let t1 = (max - origin) * inv_dir;
    // NaN (0 · inf, a ray in a slab's plane) must not reject: max/min skip it.
    let near = t0.min(t1).max_element().max(t_min);
    let far = t0.max(t1).min_element().min(t_max);
    near <= far
}

/// Möller–Trumbore, front faces only: `(t, barycentric)`.
fn intersect_triangle([a, b, c]: &[DVec3; 3], origin: DVec3, dir: DVec3) -> Option<(f64, DVec3)> {
    let e1 = *b - *a;
    let e2 = *c - *a;
    let p = dir.cross(e2);
    // det = -dir · (e1 × e2): positive when the triangle faces the ray.
    let det = e1.dot(p);
    if det <= PARALLEL {
        return None;
    }
    let s = origin - *a;
    let u = s.dot(p) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(q) / det, DVec3::new(1.0 - u - v, u, v)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_force(triangles: &[[DVec3; 3]], origin: DVec3, dir: DVec3) -> Option<(usize, f64)> {
        triangles
            .iter()
            .enumerate()
            .filter_map(|(i, t)| intersect_triangle(t, origin, dir).map(|(t, _)| (i, t)))
            .filter(|&(_, t)| t >= 0.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    #[test]
    fn agrees_with_brute_force_on_a_triangle_soup() {
        // A deterministic soup of triangles facing +Z, at many depths.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let triangles: Vec<[DVec3; 3]> = (0..500)
            .map(|_| {
                let base = DVec3::new(next() * 10.0, next() * 10.0, -next() * 10.0);
                [
                    base,
                    base + DVec3::new(1.0, 0.0, 0.0),
                    base + DVec3::new(0.0, 1.0, 0.1),
                ]
            })
            .collect();
        let bvh = Bvh::new(triangles.clone());
        let mut hits = 0;
        for i in 0..40 {
            for j in 0..40 {
                let origin = DVec3::new(i as f64 * 0.27, j as f64 * 0.27, 5.0);
                let dir = DVec3::new(0.01, -0.02, -1.0);
                let expected = brute_force(&triangles, origin, dir);
                let got = bvh
                    .intersect(origin, dir, 0.0, f64::INFINITY)
                    .map(|h| (h.triangle, h.t));
                assert_eq!(got.map(|g| g.1), expected.map(|e| e.1), "ray {i},{j}");
                hits += usize::from(got.is_some());
            }
        }
        assert!(hits > 500, "the rays should mostly hit ({hits})");
    }

    #[test]
    fn back_faces_are_not_hit_and_barycentrics_sum_to_one() {
        let tri = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let bvh = Bvh::new(vec![tri]);
        let hit = bvh
            .intersect(DVec3::new(0.25, 0.25, 1.0), -DVec3::Z, 0.0, 10.0)
            .expect("front face");
        assert_eq!(hit.t, 1.0);
        assert!((hit.barycentric - DVec3::new(0.5, 0.25, 0.25)).length() < 1e-12);
        assert_eq!(
            bvh.intersect(DVec3::new(0.25, 0.25, -1.0), DVec3::Z, 0.0, 10.0),
            None
        );
        assert_eq!(
            bvh.intersect(DVec3::new(0.25, 0.25, 1.0), -DVec3::Z, 0.0, 0.5),
            None
        );
    }
}
