//! The global methods' ray caster: f32, a binned-SAH BVH over world-space
//! triangles, collapsed to four children a node whose boxes are tested
//! together in SIMD lanes, with nearest-hit and any-hit (shadow) queries
//! that allocate nothing per ray.
//!
//! There are two casters on purpose. The reference renderer's (in
//! `src/reference/`) works in f64 and checks the GPU to 1e-6; Monte Carlo
//! methods cast millions of rays for an answer whose noise is far above
//! f32's rounding, and need the speed instead.

use glam::{Vec3, Vec4};

/// The nearest hit a ray may have (in units of its direction's length),
/// and the smallest determinant a ray and a triangle it is not parallel
/// to have.
const T_EPSILON: f32 = 1e-6;
const DET_EPSILON: f32 = 1e-12;
/// Triangles per leaf at most (one packet), and the SAH's bins per axis.
const LEAF_SIZE: usize = 4;
const BINS: usize = 12;
/// Deep enough for any tree a budgeted scene builds (the build stops
/// splitting at this depth).
const MAX_DEPTH: usize = 60;
/// A traversal's stack: each wide node visited leaves at most three
/// children waiting, and the wide tree is no deeper than the binary one.
const STACK: usize = 3 * MAX_DEPTH + 4;
/// A tree no deeper than this (the bunny's wide tree is 10 deep, the
/// Cornell box's 3) is traversed with a stack of `3 · depth + 1`, a third
/// of [`STACK`]: the stack is zeroed for every ray, and that was about a
/// tenth of the caster's time in a profile of `tools/bvh-compare`.
const SHALLOW_DEPTH: usize = 20;
const SHALLOW_STACK: usize = 3 * SHALLOW_DEPTH + 1;
/// A room's tree (the Cornell box's) takes a stack small enough to be
/// zeroed in a few vector stores rather than by `memset`, which was 5 % of
/// the path tracer's time there with the shallow stack.
const SMALL_DEPTH: usize = 5;
const SMALL_STACK: usize = 3 * SMALL_DEPTH + 1;

/// Which stack a tree's traversal takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Depth {
    Small,
    Shallow,
    Deep,
}

/// A triangle laid out for the intersection test: a corner and the edges
/// from it.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
}

impl Triangle {
    pub fn new([a, b, c]: [Vec3; 3]) -> Self {
        Self {
            v0: a,
            e1: b - a,
            e2: c - a,
        }
    }

    /// Möller–Trumbore: `(t, u, v)` for a hit with `t` in `(T_EPSILON,
    /// t_max)` (the test the caster makes; public for tools that compare
    /// other BVHs with the same test).
    #[inline]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<(f32, f32, f32)> {
        intersect(self, origin, dir, t_max)
    }
}

/// A node of the binary tree the build makes: its bounds, and either its
/// children (`count == 0`: the left child follows it, the right one is at
/// `offset`) or its triangles (`order[offset..offset + count]`).
#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    offset: u32,
    count: u32,
}

/// Four triangles of a leaf laid out by coordinate, so that one SIMD
/// operation tests all four (lane `k` is the `k`-th); a leaf's last packet
/// is padded with degenerate triangles, which no ray hits.
#[derive(Clone, Copy, Debug)]
struct Packet {
    v0: [Vec4; 3],
    e1: [Vec4; 3],
    e2: [Vec4; 3],
}

/// A node of the traversed tree: up to four children, their boxes laid out
/// by axis so that one SIMD operation handles all four (lane `k` is child
/// `k`). A child is a wide node (`count[k] == 0`, `child[k]` its index), a
/// leaf (`count[k]` triangles in packets from `packets[child[k]]` on), or
/// absent (its bit clear in `lanes`).
#[derive(Clone, Copy, Debug)]
struct Wide {
    min: [Vec4; 3],
    max: [Vec4; 3],
    child: [u32; 4],
    count: [u32; 4],
    /// One bit a child present.
    lanes: u32,
}

/// What a visit to a triangle found.
enum Visit {
    Miss,
    /// A hit nearer than the limit: the new limit.
    Nearer(f32),
    /// The search is over.
    Stop,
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
    nodes: Vec<Wide>,
    /// In leaf order; `indices` maps each lane back to the caller's index.
    packets: Vec<Packet>,
    indices: Vec<u32>,
    len: usize,
    /// How deep the wide tree is.
    depth: Depth,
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
        let mut binary = Vec::with_capacity(triangles.len().max(1) * 2);
        let mut nodes = Vec::new();
        if !triangles.is_empty() {
            build(&mut binary, &mut order, 0, &bounds, &centroids, 0);
            collapse(&binary, 0, &mut nodes);
        }
        // Each leaf's triangles in packets of four, one contiguous run.
        let (mut packets, mut indices) = (Vec::new(), Vec::new());
        for node in &mut nodes {
            for lane in 0..4 {
                if node.count[lane] == 0 {
                    continue;
                }
                let first = node.child[lane] as usize;
                node.child[lane] = packets.len() as u32;
                for chunk in order[first..first + node.count[lane] as usize].chunks(4) {
                    let mut packet = Packet {
                        v0: [Vec4::ZERO; 3],
                        e1: [Vec4::ZERO; 3],
                        e2: [Vec4::ZERO; 3],
                    };
                    for k in 0..4 {
                        let index = chunk.get(k).copied();
                        indices.push(index.unwrap_or(u32::MAX));
                        let Some(i) = index else { continue };
                        let t = Triangle::new(triangles[i as usize]);
                        for axis in 0..3 {
                            packet.v0[axis][k] = t.v0[axis];
                            packet.e1[axis][k] = t.e1[axis];
                            packet.e2[axis][k] = t.e2[axis];
                        }
                    }
                    packets.push(packet);
                }
            }
        }
        // Nodes come before their children: one pass gives every depth.
        let mut depths = vec![1; nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            for lane in 0..4 {
                if node.lanes & (1 << lane) != 0 && node.count[lane] == 0 {
                    depths[node.child[lane] as usize] = depths[i] + 1;
                }
            }
        }
        let deepest = depths.iter().copied().max().unwrap_or(0);
        Self {
            depth: if deepest <= SMALL_DEPTH {
                Depth::Small
            } else if deepest <= SHALLOW_DEPTH {
                Depth::Shallow
            } else {
                Depth::Deep
            },
            nodes,
            packets,
            indices,
            len: triangles.len(),
        }
    }

    /// The nearest hit with `t` in `(0, t_max)` along `origin + t · dir`.
    pub fn nearest(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        let ray = PacketRay::new(origin, dir);
        let mut best: Option<Hit> = None;
        let visit = |index: usize, t_limit: f32| {
            let (mut lanes, t, u, v) = self.packets[index].intersect(&ray, t_limit);
            let mut limit = t_limit;
            // Lane by lane, each kept only if nearer than the last: what a
            // test of one triangle after another keeps.
            while lanes != 0 {
                let k = lanes.trailing_zeros() as usize;
                lanes &= lanes - 1;
                if t[k] < limit {
                    limit = t[k];
                    best = Some(Hit {
                        t: t[k],
                        triangle: self.indices[index * 4 + k],
                        u: u[k],
                        v: v[k],
                    });
                }
            }
            if limit < t_limit {
                Visit::Nearer(limit)
            } else {
                Visit::Miss
            }
        };
        self.traverse(origin, dir, t_max, visit);
        best
    }

    /// Whether anything lies along `origin + t · dir` for `t` in `(0, t_max)`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        let ray = PacketRay::new(origin, dir);
        let mut found = false;
        let visit = |index: usize, limit: f32| {
            if self.packets[index].intersect(&ray, limit).0 != 0 {
                found = true;
                return Visit::Stop;
            }
            Visit::Miss
        };
        self.traverse(origin, dir, t_max, visit);
        found
    }

    /// The triangle count.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// [`Self::traverse_with`] on the stack the tree's depth needs.
    fn traverse(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        visit: impl FnMut(usize, f32) -> Visit,
    ) {
        match self.depth {
            Depth::Small => self.traverse_with::<SMALL_STACK>(origin, dir, t_max, visit),
            Depth::Shallow => self.traverse_with::<SHALLOW_STACK>(origin, dir, t_max, visit),
            Depth::Deep => self.traverse_with::<STACK>(origin, dir, t_max, visit),
        }
    }

    /// Visits the packets of every leaf the ray reaches before the limit
    /// (`t_max`, then each nearer hit's), nearer boxes first. Each box is
    /// tested once, with its siblings, and its entry distance kept on the
    /// stack: one entered beyond a limit that shrank since is skipped.
    /// `N`, the stack's length, is at least `3 · depth + 1` for the tree's
    /// depth: each wide node on the way down leaves at most three siblings.
    fn traverse_with<const N: usize>(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        mut visit: impl FnMut(usize, f32) -> Visit,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let ray = SlabRay::new(origin, dir);
        let mut t_limit = t_max;
        // (child, count, entry): a wide node when count is 0, else a leaf.
        let mut stack = [(0u32, 0u32, 0.0f32); N];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (child, count, entry) = stack[top];
            if entry > t_limit {
                continue;
            }
            if count > 0 {
                let first = child as usize;
                for index in first..first + (count as usize).div_ceil(4) {
                    match visit(index, t_limit) {
                        Visit::Miss => {}
                        Visit::Nearer(t) => t_limit = t,
                        Visit::Stop => return,
                    }
                }
                continue;
            }
            let node = &self.nodes[child as usize];
            let (entries, mut hits) = ray.enter(node, t_limit);
            // Pushed farthest first, so that the nearest is popped next.
            let mut order = [(0usize, 0.0f32); 4];
            let mut found = 0;
            while hits != 0 {
                let lane = hits.trailing_zeros() as usize;
                hits &= hits - 1;
                let t = entries[lane];
                let mut k = found;
                while k > 0 && order[k - 1].1 < t {
                    order[k] = order[k - 1];
                    k -= 1;
                }
                order[k] = (lane, t);
                found += 1;
            }
            for &(lane, t) in &order[..found] {
                stack[top] = (node.child[lane], node.count[lane], t);
                top += 1;
            }
        }
    }
}

/// A ray splatted across four lanes for [`Packet::intersect`].
struct PacketRay {
    origin: [Vec4; 3],
    dir: [Vec4; 3],
}

impl PacketRay {
    fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin: [0, 1, 2].map(|a| Vec4::splat(origin[a])),
            dir: [0, 1, 2].map(|a| Vec4::splat(dir[a])),
        }
    }
}

/// `a × b` by lanes, in the order of glam's `Vec3::cross`.
fn cross4(a: &[Vec4; 3], b: &[Vec4; 3]) -> [Vec4; 3] {
    [
        a[1] * b[2] - b[1] * a[2],
        a[2] * b[0] - b[2] * a[0],
        a[0] * b[1] - b[0] * a[1],
    ]
}

/// `a · b` by lanes, in the order of glam's `Vec3::dot`.
fn dot4(a: &[Vec4; 3], b: &[Vec4; 3]) -> Vec4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Packet {
    /// [`intersect`] on the four lanes at once, operation for operation
    /// (so each lane's result is the scalar test's to the bit): a bit for
    /// each lane hit, and the lanes' `t`, `u` and `v`.
    fn intersect(&self, ray: &PacketRay, t_max: f32) -> (u32, [f32; 4], [f32; 4], [f32; 4]) {
        let p = cross4(&ray.dir, &self.e2);
        let det = dot4(&self.e1, &p);
        let mut lanes = !det.abs().cmplt(Vec4::splat(DET_EPSILON)).bitmask();
        let inv_det = Vec4::ONE / det;
        let s = [0, 1, 2].map(|a| ray.origin[a] - self.v0[a]);
        let u = dot4(&s, &p) * inv_det;
        lanes &= u.cmpge(Vec4::ZERO).bitmask() & u.cmple(Vec4::ONE).bitmask();
        let q = cross4(&s, &self.e1);
        let v = dot4(&ray.dir, &q) * inv_det;
        lanes &= !(v.cmplt(Vec4::ZERO).bitmask() | (u + v).cmpgt(Vec4::ONE).bitmask());
        let t = dot4(&self.e2, &q) * inv_det;
        lanes &= t.cmpgt(Vec4::splat(T_EPSILON)).bitmask() & t.cmplt(Vec4::splat(t_max)).bitmask();
        (lanes & 0xf, t.to_array(), u.to_array(), v.to_array())
    }
}

/// A ray set up for slab tests against four boxes at once.
struct SlabRay {
    origin: [Vec4; 3],
    inv: [Vec4; 3],
}

impl SlabRay {
    fn new(origin: Vec3, dir: Vec3) -> Self {
        let inv = dir.recip();
        Self {
            origin: [0, 1, 2].map(|a| Vec4::splat(origin[a])),
            inv: [0, 1, 2].map(|a| Vec4::splat(inv[a])),
        }
    }

    /// Each child's entry distance, and a bit for each present child the
    /// ray enters before `t_max`.
    fn enter(&self, node: &Wide, t_max: f32) -> ([f32; 4], u32) {
        let mut near = Vec4::ZERO;
        let mut far = Vec4::splat(t_max);
        for axis in 0..3 {
            let t0 = (node.min[axis] - self.origin[axis]) * self.inv[axis];
            let t1 = (node.max[axis] - self.origin[axis]) * self.inv[axis];
            near = near.max(t0.min(t1));
            far = far.min(t0.max(t1));
        }
        (near.to_array(), near.cmple(far).bitmask() & node.lanes)
    }
}

/// Möller–Trumbore: `(t, u, v)` for a hit with `t` in `(T_EPSILON, t_max)`.
#[inline]
fn intersect(tri: &Triangle, origin: Vec3, dir: Vec3, t_max: f32) -> Option<(f32, f32, f32)> {
    let p = dir.cross(tri.e2);
    let det = tri.e1.dot(p);
    if det.abs() < DET_EPSILON {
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

/// Collapses the binary subtree at `index` into wide nodes appended to
/// `wide`; returns its index there. Each wide node takes the binary node's
/// children and opens the largest inner one among them until it has four.
fn collapse(binary: &[Node], index: usize, wide: &mut Vec<Wide>) -> u32 {
    let node = &binary[index];
    let mut children = if node.count > 0 {
        // A tree that is one leaf.
        vec![index]
    } else {
        vec![index + 1, node.offset as usize]
    };
    while children.len() < 4 {
        let area = |&k: &usize| {
            let n = &binary[k];
            Bounds {
                min: n.min,
                max: n.max,
            }
            .half_area()
        };
        let Some(open) = (0..children.len())
            .filter(|&k| binary[children[k]].count == 0)
            .max_by(|&a, &b| area(&children[a]).total_cmp(&area(&children[b])))
        else {
            break;
        };
        let k = children.swap_remove(open);
        children.push(k + 1);
        children.push(binary[k].offset as usize);
    }
    let at = wide.len();
    wide.push(Wide {
        min: [Vec4::ZERO; 3],
        max: [Vec4::ZERO; 3],
        child: [0; 4],
        count: [0; 4],
        lanes: 0,
    });
    let mut built = wide[at];
    for (lane, &k) in children.iter().enumerate() {
        let n = &binary[k];
        for axis in 0..3 {
            built.min[axis][lane] = n.min[axis];
            built.max[axis][lane] = n.max[axis];
        }
        built.lanes |= 1 << lane;
        if n.count > 0 {
            built.child[lane] = n.offset;
            built.count[lane] = n.count;
        } else {
            built.child[lane] = collapse(binary, k, wide);
        }
    }
    wide[at] = built;
    at as u32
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
            .filter_map(|(i, &t)| {
                Triangle::new(t)
                    .intersect(origin, dir, f32::INFINITY)
                    .map(|h| (h.0, i as u32))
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
        assert_eq!(caster.depth, Depth::Shallow);
        // The same tree through the long stack deep trees take.
        let deep = Caster {
            depth: Depth::Deep,
            ..Caster::new(&triangles)
        };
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
            assert_eq!(found, deep.nearest(origin, dir, f32::INFINITY));
            assert_eq!(
                found.map(|h| h.triangle),
                expected.map(|e| e.1),
                "{origin} {dir}"
            );
            if let (Some(h), Some(e)) = (found, expected) {
                assert_eq!(h.t, e.0);
                hits += 1;
                assert!(caster.occluded(origin, dir, e.0 * 1.001));
                assert!(deep.occluded(origin, dir, e.0 * 1.001));
                assert!(!caster.occluded(origin, dir, e.0 * 0.999));
            } else {
                assert!(!caster.occluded(origin, dir, f32::INFINITY));
            }
        }
        assert!(hits > 1000, "most rays hit ({hits})");
    }

    #[test]
    fn a_small_tree_on_its_small_stack_finds_what_the_long_stack_finds() {
        let mesh = crate::mesh::sphere(6).expect("a sphere");
        let triangles: Vec<[Vec3; 3]> = (mesh.triangles.iter())
            .map(|t| t.map(|i| mesh.positions[i as usize]))
            .collect();
        let small = Caster::new(&triangles);
        assert_eq!(small.depth, Depth::Small);
        let deep = Caster {
            depth: Depth::Deep,
            ..Caster::new(&triangles)
        };
        let mut hits = 0;
        for k in 0..500 {
            let a = k as f32 * 0.37;
            let origin = Vec3::new(a.cos(), a.sin(), (a * 0.3).cos()) * 3.0;
            let dir = Vec3::new((a * 1.7).sin(), (a * 2.3).cos(), a.sin()) * 0.4 - origin;
            let found = small.nearest(origin, dir, f32::INFINITY);
            assert_eq!(found, deep.nearest(origin, dir, f32::INFINITY));
            assert_eq!(
                found.map(|h| h.triangle),
                brute_nearest(&triangles, origin, dir).map(|e| e.1)
            );
            hits += usize::from(found.is_some());
        }
        assert!(hits > 250, "most rays hit ({hits})");
    }

    #[test]
    fn an_empty_scene_is_never_hit() {
        let caster = Caster::new(&[]);
        assert!(caster.is_empty());
        assert_eq!(caster.nearest(Vec3::ZERO, Vec3::X, 1e9), None);
        assert!(!caster.occluded(Vec3::ZERO, Vec3::X, 1e9));
    }
}
