//! A flat, balanced kd-tree for photon mapping's k-nearest queries: the
//! points sorted in place so that the median of every range `[lo, hi)` sits
//! at its middle, split on the axis of the range's largest extent. No node
//! structs, no pointers; a query's stack is a fixed array, and its
//! neighbours a heap of at most `k` that a caller may reuse.
//!
//! The build is deterministic: a range's order depends on its contents
//! alone, whichever thread sorts it.

use glam::Vec3;

/// The most neighbours one query may gather.
pub const MAX_K: usize = 1000;
/// Ranges at least this long are split on two threads.
const PARALLEL: usize = 1 << 14;
/// A query's stack: each level pushes at most one range more than it pops,
/// and a tree of `u32` indices is at most 32 levels deep.
const STACK: usize = 64;
/// Ranges this short are scanned point by point rather than split: the
/// last levels' pushes and pops cost more than the few distances.
const SCAN: u32 = 8;

pub struct KdTree<T> {
    points: Vec<Vec3>,
    items: Vec<T>,
    /// The splitting axis of the range whose middle is at this index.
    axes: Vec<u8>,
}

/// The neighbours a query found: a max-heap on squared distance, so that
/// the farthest is at the root. Its room is taken as a query needs it, not
/// zeroed up front (a thousand entries zeroed for every estimate were 4 %
/// of photon mapping's time).
pub struct Nearest {
    heap: Vec<(f32, u32)>,
}

impl Default for Nearest {
    fn default() -> Self {
        Self::new()
    }
}

impl Nearest {
    pub fn new() -> Self {
        Self { heap: Vec::new() }
    }

    /// `(squared distance, index)` of each neighbour; the farthest first.
    pub fn found(&self) -> &[(f32, u32)] {
        &self.heap
    }

    /// The squared distance a point must be nearer than to be kept.
    fn limit(&self, k: usize, r2_max: f32) -> f32 {
        if self.heap.len() == k {
            self.heap[0].0
        } else {
            r2_max
        }
    }

    fn push(&mut self, k: usize, d2: f32, index: u32) {
        let len = self.heap.len();
        if len < k {
            let mut at = len;
            self.heap.push((d2, index));
            while at > 0 {
                let parent = (at - 1) / 2;
                if self.heap[parent].0 >= d2 {
                    break;
                }
                self.heap[at] = self.heap[parent];
                at = parent;
            }
            self.heap[at] = (d2, index);
        } else {
            // Replaces the farthest and sifts it down.
            let mut at = 0;
            loop {
                let (l, r) = (2 * at + 1, 2 * at + 2);
                let mut child = l;
                if r < len && self.heap[r].0 > self.heap[l].0 {
                    child = r;
                }
                if l >= len || self.heap[child].0 <= d2 {
                    break;
                }
                self.heap[at] = self.heap[child];
                at = child;
            }
            self.heap[at] = (d2, index);
        }
    }
}

impl<T: Send> KdTree<T> {
    pub fn build(mut entries: Vec<(Vec3, T)>) -> Self {
        let mut axes = vec![0u8; entries.len()];
        split(&mut entries, &mut axes);
        let (points, items) = entries.into_iter().unzip();
        Self {
            points,
            items,
            axes,
        }
    }
}

impl<T> KdTree<T> {
    pub(crate) fn len(&self) -> usize {
        self.points.len()
    }

    pub(crate) fn iter(&self) -> impl Iterator<Item = (Vec3, &T)> {
        self.points.iter().copied().zip(&self.items)
    }

    pub(crate) fn item(&self, index: u32) -> &T {
        &self.items[index as usize]
    }

    /// The (at most `k`) nearest points to `x` strictly within squared
    /// distance `r2_max` that `keep` accepts (given the point and its
    /// item), into `out`.
    pub fn nearest(
        &self,
        x: Vec3,
        k: usize,
        r2_max: f32,
        keep: impl Fn(Vec3, &T) -> bool,
        out: &mut Nearest,
    ) {
        let k = k.min(MAX_K);
        out.heap.clear();
        if k == 0 || self.points.is_empty() {
            return;
        }
        out.heap.reserve(k);
        // (lo, hi, a lower bound on the squared distance to the range).
        let mut stack = [(0u32, 0u32, 0.0f32); STACK];
        stack[0] = (0, self.points.len() as u32, 0.0);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (lo, hi, bound) = stack[top];
            if bound >= out.limit(k, r2_max) || lo >= hi {
                continue;
            }
            if hi - lo <= SCAN {
                for i in lo..hi {
                    let p = self.points[i as usize];
                    let d2 = (p - x).length_squared();
                    if d2 < out.limit(k, r2_max) && keep(p, &self.items[i as usize]) {
                        out.push(k, d2, i);
                    }
                }
                continue;
            }
            let mid = lo + (hi - lo) / 2;
            let p = self.points[mid as usize];
            let d2 = (p - x).length_squared();
            if d2 < out.limit(k, r2_max) && keep(p, &self.items[mid as usize]) {
                out.push(k, d2, mid);
            }
            let axis = usize::from(self.axes[mid as usize]);
            let delta = x[axis] - p[axis];
            let (near, far) = if delta < 0.0 {
                ((lo, mid), (mid + 1, hi))
            } else {
                ((mid + 1, hi), (lo, mid))
            };
            stack[top] = (far.0, far.1, bound.max(delta * delta));
            stack[top + 1] = (near.0, near.1, bound);
            top += 2;
        }
    }
}

/// Puts the median of `entries` on the axis of their largest extent at the
/// middle, the smaller before it and the larger after, and recurses.
fn split<T: Send>(entries: &mut [(Vec3, T)], axes: &mut [u8]) {
    let n = entries.len();
    if n <= 1 {
        return;
    }
    let (min, max) = entries.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), (p, _)| (lo.min(*p), hi.max(*p)),
    );
    let extent = max - min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = n / 2;
    entries.select_nth_unstable_by(mid, |a, b| a.0[axis].total_cmp(&b.0[axis]));
    axes[mid] = axis as u8;
    let (left, rest) = entries.split_at_mut(mid);
    let (left_axes, rest_axes) = axes.split_at_mut(mid);
    let (right, right_axes) = (&mut rest[1..], &mut rest_axes[1..]);
    if n >= PARALLEL {
        rayon::join(|| split(left, left_axes), || split(right, right_axes));
    } else {
        split(left, left_axes);
        split(right, right_axes);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_are_those_brute_force_finds() {
        let mut state = 0x9e37_79b9_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        // Clustered on a plane and spread in space, with repeated points.
        let mut points: Vec<Vec3> = (0..3000)
            .map(|i| {
                let p = Vec3::new(next(), next(), next());
                if i % 3 == 0 {
                    p * Vec3::new(1.0, 0.0, 1.0)
                } else {
                    p
                }
            })
            .collect();
        points.extend_from_within(..50);
        let tree = KdTree::build(points.iter().map(|&p| (p, p)).collect());
        assert_eq!(tree.len(), points.len());
        let mut out = Nearest::new();
        for q in 0..200 {
            let x = Vec3::new(next(), next() * 0.2, next());
            let (k, r2) = (1 + q % 60, if q % 2 == 0 { 0.01 } else { f32::INFINITY });
            let keep = |p: Vec3, item: &Vec3| p == *item && p.x < 0.8;
            tree.nearest(x, k, r2, keep, &mut out);
            let mut brute: Vec<f32> = (points.iter())
                .filter(|p| keep(**p, p))
                .map(|p| (*p - x).length_squared())
                .filter(|&d2| d2 < r2)
                .collect();
            brute.sort_by(f32::total_cmp);
            brute.truncate(k);
            let mut found: Vec<f32> = out.found().iter().map(|f| f.0).collect();
            found.sort_by(f32::total_cmp);
            assert_eq!(found, brute, "query {q} at {x}");
            for &(d2, index) in out.found() {
                assert_eq!((*tree.item(index) - x).length_squared(), d2);
            }
            if let Some(&(far, _)) = out.found().first() {
                assert!(
                    out.found().iter().all(|f| f.0 <= far),
                    "the root is the farthest"
                );
            }
        }
    }
}
