//! The global methods' ray caster: f32, a binned-SAH BVH over world-space
//! triangles, flattened, with nearest-hit and any-hit (shadow) queries that
//! allocate nothing per ray.
//!
//! There are two casters on purpose. The reference renderer's (in
//! `src/reference/`) works in f64 and checks the GPU to 1e-6; Monte Carlo
//! methods cast millions of rays for an answer whose noise is far above
//! f32's rounding, and need the speed instead.

use glam::Vec3;

/// Triangles per leaf at most, and the SAH's bins per axis.
const LEAF_SIZE: usize = 4;
const BINS: usize = 12;
/// Deep enough for any tree a budgeted scene builds (the build stops
/// splitting at this depth).
const MAX_DEPTH: usize = 60;

/// A triangle laid out for the intersection test.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
}

/// A node: its bounds, and either its children (`count == 0`: the left
/// child follows it, the right one is at `offset`) or its triangles
/// (`order[offset..offset + count]`).
#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    offset: u32,
    count: u32,
}

/// Where a ray meets a triangle: its distance along the ray (in units of
/// the direction's length), the triangle, and the barycentric weights of
/// its second and third corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub triangle: u32,
    pub u: f32,
    pub v: f32,
}

pub struct Caster {
    nodes: Vec<Node>,
    /// In leaf order; `order` maps back to the caller's indices.
    triangles: Vec<Triangle>,
    order: Vec<u32>,
}

#[derive(Clone, Copy)]
struct Bounds {
    min: Vec3,
    max: Vec3,
}

impl Bounds {
    const EMPTY: Self = Self {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    fn merge(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    fn half_area(self) -> f32 {
        let d = (self.max - self.min).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

impl Caster {
    /// The caster over `triangles` (world space); hits name them by index.
    pub fn new(triangles: &[[Vec3; 3]]) -> Self {
        let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
        let bounds: Vec<Bounds> = triangles
            .iter()
            .map(|t| {
                let mut b = Bounds::EMPTY;
                t.iter().for_each(|&p| b.grow(p));
                b
            })
            .collect();
        let centroids: Vec<Vec3> = triangles
            .iter()
            .map(|t| (t[0] + t[1] + t[2]) / 3.0)
            .collect();
        let mut nodes = Vec::with_capacity(triangles.len().max(1) * 2);
        if !triangles.is_empty() {
            build(&mut nodes, &mut order, 0, &bounds, &centroids, 0);
        }
        // Triangles stored in leaf order: a leaf reads one contiguous run.
        let laid_out = order
            .iter()
            .map(|&i| {
                let [a, b, c] = triangles[i as usize];
                Triangle {
                    v0: a,
                    e1: b - a,
                    e2: c - a,
                }
            })
            .collect();
        Self {
            nodes,
            triangles: laid_out,
            order,
        }
    }

    /// The nearest hit with `t` in `(0, t_max)` along `origin + t · dir`.
    pub fn nearest(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        self.traverse(origin, dir, &mut t_best, |index, triangle, t_limit| {
            let hit = intersect(triangle, origin, dir, t_limit)?;
            best = Some(Hit {
                t: hit.0,
                triangle: index,
                u: hit.1,
                v: hit.2,
            });
            Some(hit.0)
        });
        best.map(|mut hit| {
            hit.triangle = self.order_of(hit.triangle);
            hit
        })
    }

    /// Whether anything lies along `origin + t · dir` for `t` in `(0, t_max)`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        let mut found = false;
        let mut t_limit = t_max;
        self.traverse(origin, dir, &mut t_limit, |_, triangle, limit| {
            if intersect(triangle, origin, dir, limit).is_some() {
                found = true;
                // Any hit ends the search: shrink the interval to nothing.
                return Some(0.0);
            }
            None
        });
        found
    }

    /// The triangle count.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    fn order_of(&self, laid_out: u32) -> u32 {
        self.order[laid_out as usize]
    }

    /// Visits the triangles of every leaf the ray reaches before `t_limit`,
    /// nearer child first; `visit` returns a new, smaller limit on a hit.
    fn traverse(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_limit: &mut f32,
        mut visit: impl FnMut(u32, &Triangle, f32) -> Option<f32>,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let inv = dir.recip();
        let mut stack = [0u32; MAX_DEPTH + 2];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if slab(node, origin, inv, *t_limit).is_none() {
                continue;
            }
            if node.count > 0 {
                let first = node.offset as usize;
                for index in first..first + node.count as usize {
                    if let Some(t) = visit(index as u32, &self.triangles[index], *t_limit) {
                        *t_limit = t;
                    }
                }
                continue;
            }
            let (left, right) = (stack[top] + 1, node.offset);
            let near_left = {
                let (l, r) = (&self.nodes[left as usize], &self.nodes[right as usize]);
                let entry = |n: &Node| slab(n, origin, inv, *t_limit).unwrap_or(f32::INFINITY);
                entry(l) <= entry(r)
            };
            let (near, far) = if near_left {
                (left, right)
            } else {
                (right, left)
            };
            stack[top] = far;
            stack[top + 1] = near;
            top += 2;
        }
    }
}

/// The entry distance of the ray into `node`'s box, if it enters before `t_max`.
fn slab(node: &Node, origin: Vec3, inv: Vec3, t_max: f32) -> Option<f32> {
    let t0 = (node.min - origin) * inv;
    let t1 = (node.max - origin) * inv;
    let near = t0.min(t1).max_element().max(0.0);
    let far = t0.max(t1).min_element().min(t_max);
    // NaN (a zero direction component on the slab's plane) compares false.
    (near <= far).then_some(near)
}

/// Möller–Trumbore: `(t, u, v)` for a hit with `t` in `(T_EPSILON, t_max)`.
fn intersect(tri: &Triangle, origin: Vec3, dir: Vec3, t_max: f32) -> Option<(f32, f32, f32)> {
    const T_EPSILON: f32 = 1e-6;
    let p = dir.cross(tri.e2);
    let det = tri.e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = origin - tri.v0;
    let u = s.dot(p) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(tri.e1);
    let v = dir.dot(q) * inv_det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = tri.e2.dot(q) * inv_det;
    (t > T_EPSILON && t < t_max).then_some((t, u, v))
}

/// Builds the subtree over `order[first..]` of this call's length into
/// `nodes`, splitting by the binned surface-area heuristic.
fn build(
    nodes: &mut Vec<Node>,
    order: &mut [u32],
    first: usize,
    bounds: &[Bounds],
    centroids: &[Vec3],
    depth: usize,
) {
    let mut node_bounds = Bounds::EMPTY;
    let mut centroid_bounds = Bounds::EMPTY;
    for &i in order.iter() {
        node_bounds = node_bounds.merge(bounds[i as usize]);
        centroid_bounds.grow(centroids[i as usize]);
    }
    let index = nodes.len();
    nodes.push(Node {
        min: node_bounds.min,
        max: node_bounds.max,
        offset: first as u32,
        count: order.len() as u32,
    });
    if order.len() <= LEAF_SIZE || depth >= MAX_DEPTH {
        return;
    }
    let Some(split) = best_split(order, bounds, centroids, centroid_bounds, node_bounds) else {
        return;
    };
    let mid = partition(order, |i| split.goes_left(centroids[i as usize]));
    if mid == 0 || mid == order.len() {
        return;
    }
    let (left, right) = order.split_at_mut(mid);
    build(nodes, left, first, bounds, centroids, depth + 1);
    let right_index = nodes.len();
    build(nodes, right, first + mid, bounds, centroids, depth + 1);
    nodes[index].count = 0;
    nodes[index].offset = right_index as u32;
}

#[derive(Clone, Copy)]
struct Split {
    axis: usize,
    min: f32,
    scale: f32,
    bin: usize,
}

impl Split {
    fn bin_of(axis: usize, min: f32, scale: f32, c: Vec3) -> usize {
        (((c[axis] - min) * scale) as usize).min(BINS - 1)
    }

    fn goes_left(self, c: Vec3) -> bool {
        Self::bin_of(self.axis, self.min, self.scale, c) < self.bin
    }
}

/// The cheapest binned split, if one beats keeping the triangles in a leaf.
fn best_split(
    order: &[u32],
    bounds: &[Bounds],
    centroids: &[Vec3],
    centroid_bounds: Bounds,
    node_bounds: Bounds,
) -> Option<Split> {
    let mut best: Option<(f32, Split)> = None;
    for axis in 0..3 {
        let (min, max) = (centroid_bounds.min[axis], centroid_bounds.max[axis]);
        if max - min <= f32::EPSILON * max.abs().max(1.0) {
            continue;
        }
        let scale = BINS as f32 / (max - min);
        let mut bins = [(Bounds::EMPTY, 0usize); BINS];
        for &i in order {
            let b = &mut bins[Split::bin_of(axis, min, scale, centroids[i as usize])];
            b.0 = b.0.merge(bounds[i as usize]);
            b.1 += 1;
        }
        // Sweeps from both ends: the cost of cutting before each bin.
        let mut right_cost = [0.0f32; BINS];
        let (mut acc, mut count) = (Bounds::EMPTY, 0);
        for k in (1..BINS).rev() {
            acc = acc.merge(bins[k].0);
            count += bins[k].1;
            right_cost[k] = if count > 0 {
                acc.half_area() * count as f32
            } else {
                0.0
            };
        }
        let (mut acc, mut count) = (Bounds::EMPTY, 0);
        for k in 1..BINS {
            acc = acc.merge(bins[k - 1].0);
            count += bins[k - 1].1;
            let left_cost = if count > 0 {
                acc.half_area() * count as f32
            } else {
                0.0
            };
            let cost = left_cost + right_cost[k];
            if count > 0 && count < order.len() && best.is_none_or(|(c, _)| cost < c) {
                best = Some((
                    cost,
                    Split {
                        axis,
                        min,
                        scale,
                        bin: k,
                    },
                ));
            }
        }
    }
    let leaf_cost = node_bounds.half_area() * order.len() as f32;
    // A traversal step costs about one triangle test.
    best.filter(|(cost, _)| {
        *cost + node_bounds.half_area() < leaf_cost || order.len() > 4 * LEAF_SIZE
    })
    .map(|(_, split)| split)
}

/// Moves the elements for which `left` holds to the front; returns how many.
fn partition(order: &mut [u32], left: impl Fn(u32) -> bool) -> usize {
    let mut mid = 0;
    for k in 0..order.len() {
        if left(order[k]) {
            order.swap(k, mid);
            mid += 1;
        }
    }
    mid
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over every triangle: what the BVH must find.
    fn brute_nearest(triangles: &[[Vec3; 3]], origin: Vec3, dir: Vec3) -> Option<(f32, u32)> {
        triangles
            .iter()
            .enumerate()
            .filter_map(|(i, &[a, b, c])| {
                let t = Triangle {
                    v0: a,
                    e1: b - a,
                    e2: c - a,
                };
                intersect(&t, origin, dir, f32::INFINITY).map(|h| (h.0, i as u32))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    #[test]
    fn the_bvh_finds_what_brute_force_finds() {
        let mesh = crate::mesh::sphere(24).expect("a sphere");
        let mut triangles: Vec<[Vec3; 3]> = mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| mesh.positions[i as usize]))
            .collect();
        // A second, shifted copy: rays meet nested and overlapping boxes.
        let shifted: Vec<[Vec3; 3]> = triangles
            .iter()
            .map(|t| t.map(|p| p * 0.5 + Vec3::new(0.3, 0.1, 0.0)))
            .collect();
        triangles.extend(shifted);
        let caster = Caster::new(&triangles);
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let mut hits = 0;
        for _ in 0..2000 {
            let origin = Vec3::new(next(), next(), next()) * 3.0;
            // Aimed at points near the spheres: most rays hit, some graze.
            let dir = Vec3::new(next(), next(), next()) * 1.2 - origin;
            let expected = brute_nearest(&triangles, origin, dir);
            let found = caster.nearest(origin, dir, f32::INFINITY);
            assert_eq!(
                found.map(|h| h.triangle),
                expected.map(|e| e.1),
                "{origin} {dir}"
            );
            if let (Some(h), Some(e)) = (found, expected) {
                assert_eq!(h.t, e.0);
                hits += 1;
                assert!(caster.occluded(origin, dir, e.0 * 1.001));
                assert!(!caster.occluded(origin, dir, e.0 * 0.999));
            } else {
                assert!(!caster.occluded(origin, dir, f32::INFINITY));
            }
        }
        assert!(hits > 1000, "most rays hit ({hits})");
    }

    #[test]
    fn an_empty_scene_is_never_hit() {
        let caster = Caster::new(&[]);
        assert!(caster.is_empty());
        assert_eq!(caster.nearest(Vec3::ZERO, Vec3::X, 1e9), None);
        assert!(!caster.occluded(Vec3::ZERO, Vec3::X, 1e9));
    }
}
