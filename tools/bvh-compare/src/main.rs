//! shadelab's BVH (`global::caster`) against the BVHs of `obvhs` (PLOC
//! binary BVH and its compressed 8-wide CWBVH) and of `bvh` (binned SAH,
//! binary), on the bunny and the Cornell box: the build time, then
//! primary, incoherent and shadow rays per second on the very rays
//! `shadelab bench` casts (`bench::rays::Workload`), and whether each finds
//! the hits ours finds. Every BVH calls the same triangle test (ours), so
//! only the trees and their traversals differ.
//!
//! Run from the repository root: `cargo run --release --manifest-path
//! tools/bvh-compare/Cargo.toml [-- --quick]`.

use std::time::{Duration, Instant};

use glam::Vec3;
use rayon::prelude::*;
use shadelab::bench::rays::{self, Kind, Ray, Workload};
use shadelab::global::caster::{Caster, Triangle};

/// As pinned in Cargo.toml.
const OBVHS_VERSION: &str = "0.4.0";
const BVH_VERSION: &str = "0.13.0";

/// A nearest hit: the caller's triangle index and the distance.
type Hit = Option<(u32, f32)>;

trait Bvh: Sync {
    fn nearest(&self, ray: &Ray) -> Hit;
    fn occluded(&self, ray: &Ray) -> bool;
}

struct Ours(Caster);

impl Bvh for Ours {
    fn nearest(&self, r: &Ray) -> Hit {
        (self.0.nearest(r.origin, r.dir, r.t_max)).map(|h| (h.triangle, h.t))
    }
    fn occluded(&self, r: &Ray) -> bool {
        self.0.occluded(r.origin, r.dir, r.t_max)
    }
}

/// Triangles in a BVH's leaf order, and the caller's index of each.
struct Ordered {
    triangles: Vec<Triangle>,
    index: Vec<u32>,
}

impl Ordered {
    fn new(triangles: &[[Vec3; 3]], order: &[u32]) -> Self {
        Self {
            triangles: order
                .iter()
                .map(|&i| Triangle::new(triangles[i as usize]))
                .collect(),
            index: order.to_vec(),
        }
    }

    /// Our test on the BVH's `k`-th primitive: the distance, or infinity.
    fn t(&self, k: usize, r: &Ray, t_max: f32) -> f32 {
        self.triangles[k]
            .intersect(r.origin, r.dir, t_max)
            .map_or(f32::INFINITY, |h| h.0)
    }
}

fn obvhs_ray(r: &Ray) -> obvhs::ray::Ray {
    let v = |v: Vec3| glam34::Vec3A::new(v.x, v.y, v.z);
    obvhs::ray::Ray::new(v(r.origin), v(r.dir), 0.0, r.t_max)
}

struct ObvhsCw(obvhs::cwbvh::CwBvh, Ordered);

impl Bvh for ObvhsCw {
    fn nearest(&self, r: &Ray) -> Hit {
        let mut hit = obvhs::ray::RayHit::none();
        self.0
            .ray_traverse(obvhs_ray(r), &mut hit, |ray, k| self.1.t(k, r, ray.tmax))
            .then(|| (self.1.index[hit.primitive_id as usize], hit.t))
    }
    fn occluded(&self, r: &Ray) -> bool {
        !self
            .0
            .ray_traverse_miss(obvhs_ray(r), |ray, k| self.1.t(k, r, ray.tmax))
    }
}

struct Obvhs2(obvhs::bvh2::Bvh2, Ordered);

impl Bvh for Obvhs2 {
    fn nearest(&self, r: &Ray) -> Hit {
        let mut hit = obvhs::ray::RayHit::none();
        self.0
            .ray_traverse(obvhs_ray(r), &mut hit, |ray, k| self.1.t(k, r, ray.tmax))
            .then(|| (self.1.index[hit.primitive_id as usize], hit.t))
    }
    fn occluded(&self, r: &Ray) -> bool {
        !self
            .0
            .ray_traverse_miss(obvhs_ray(r), |ray, k| self.1.t(k, r, ray.tmax))
    }
}

/// A triangle as the `bvh` crate holds it: its box and its node.
struct Shape {
    index: u32,
    triangle: Triangle,
    aabb: bvh::aabb::Aabb<f32, 3>,
    node: usize,
}

impl bvh::aabb::Bounded<f32, 3> for Shape {
    fn aabb(&self) -> bvh::aabb::Aabb<f32, 3> {
        self.aabb
    }
}

impl bvh::bounding_hierarchy::BHShape<f32, 3> for Shape {
    fn set_bh_node_index(&mut self, node: usize) {
        self.node = node;
    }
    fn bh_node_index(&self) -> usize {
        self.node
    }
}

struct BvhCrate(bvh::bvh::Bvh<f32, 3>, Vec<Shape>);

fn bvh_ray(r: &Ray) -> bvh::ray::Ray<f32, 3> {
    let p = |v: Vec3| nalgebra::Point3::new(v.x, v.y, v.z);
    bvh::ray::Ray::new(
        p(r.origin),
        nalgebra::Vector3::new(r.dir.x, r.dir.y, r.dir.z),
    )
}

impl Bvh for BvhCrate {
    fn nearest(&self, r: &Ray) -> Hit {
        // Shapes come nearest box first (one shape a leaf): past the best
        // hit's distance (the crate's ray is unit) none can be nearer.
        let ray = bvh_ray(r);
        let scale = r.dir.length();
        let mut best: Hit = None;
        for shape in self.0.nearest_traverse_iterator(&ray, &self.1) {
            let limit = best.map_or(r.t_max, |b| b.1);
            if let Some((entry, _)) = ray.intersection_slice_for_aabb(&shape.aabb)
                && entry > limit * scale
            {
                break;
            }
            if let Some(h) = shape.triangle.intersect(r.origin, r.dir, limit) {
                best = Some((shape.index, h.0));
            }
        }
        best
    }
    fn occluded(&self, r: &Ray) -> bool {
        let ray = bvh_ray(r);
        self.0
            .traverse_iterator(&ray, &self.1)
            .any(|s| s.triangle.intersect(r.origin, r.dir, r.t_max).is_some())
    }
}

/// Rays that find another triangle than ours, or ours at another
/// distance (relative 1e-5): ties on a shared edge may pick either.
fn disagreements(ours: &dyn Bvh, other: &dyn Bvh, kind: Kind, rays: &[Ray]) -> (usize, usize) {
    rays.par_iter()
        .map(|r| {
            if kind.any_hit() {
                return (usize::from(ours.occluded(r) != other.occluded(r)), 0);
            }
            match (ours.nearest(r), other.nearest(r)) {
                (Some(a), Some(b)) if a.0 == b.0 => (0, 0),
                (Some(a), Some(b)) if (a.1 - b.1).abs() <= 1e-5 * a.1 => (0, 1),
                (None, None) => (0, 0),
                _ => (1, 0),
            }
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

fn main() -> Result<(), String> {
    let quick = std::env::args().any(|a| a == "--quick");
    let (size, seconds) = if quick { (128, 0.1) } else { (512, 1.0) };
    let threads = rayon::current_num_threads();
    println!(
        "rays made at {size}×{size}, each set cast for at least {seconds} s on {threads} threads \
         and on 1; obvhs {}, bvh {}\n",
        OBVHS_VERSION, BVH_VERSION
    );
    println!(
        "| scene | BVH | build ms | kind | Mrays/s ({threads} threads) | Mrays/s (1 thread) | \
         Mrays per CPU s (1 thread) | other hit | tie on an edge |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for w in rays::workloads(size)? {
        compare(&w, seconds)?;
    }
    Ok(())
}

fn timed<T>(build: impl FnOnce() -> T) -> (T, Duration) {
    let started = Instant::now();
    let built = build();
    (built, started.elapsed())
}

fn compare(w: &Workload, seconds: f64) -> Result<(), String> {
    let tris = &w.triangles;
    let (ours, ours_build) = timed(|| Ours(Caster::new(tris)));
    let obvhs_tris: Vec<obvhs::triangle::Triangle> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|p| glam34::Vec3A::new(p.x, p.y, p.z));
            obvhs::triangle::Triangle {
                v0: a,
                v1: b,
                v2: c,
            }
        })
        .collect();
    let params = obvhs::BvhBuildParams::medium_build();
    let (cw, cw_build) = timed(|| {
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &obvhs_tris,
            params,
            &mut Duration::default(),
        );
        let ordered = Ordered::new(tris, &bvh.primitive_indices);
        ObvhsCw(bvh, ordered)
    });
    let (b2, b2_build) = timed(|| {
        let bvh = obvhs::bvh2::builder::build_bvh2_from_tris(
            &obvhs_tris,
            params,
            &mut Duration::default(),
        );
        let ordered = Ordered::new(tris, &bvh.primitive_indices);
        Obvhs2(bvh, ordered)
    });
    let (bc, bc_build) = timed(|| {
        let mut shapes: Vec<Shape> = tris
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let p = t.map(|v| nalgebra::Point3::new(v.x, v.y, v.z));
                let aabb = bvh::aabb::Aabb::empty().grow(&p[0]).grow(&p[1]).grow(&p[2]);
                Shape {
                    index: i as u32,
                    triangle: Triangle::new(*t),
                    aabb,
                    node: 0,
                }
            })
            .collect();
        let bvh = bvh::bvh::Bvh::build(&mut shapes);
        BvhCrate(bvh, shapes)
    });
    let all: [(&str, &dyn Bvh, Duration); 4] = [
        ("shadelab (binned SAH, 4 wide)", &ours, ours_build),
        ("obvhs CWBVH (PLOC, 8 wide), medium", &cw, cw_build),
        ("obvhs BVH2 (PLOC), medium", &b2, b2_build),
        ("bvh (binned SAH, binary)", &bc, bc_build),
    ];
    for (kind, set) in w.sets() {
        for &(name, bvh, build) in &all {
            let cast = |r: &Ray| {
                if kind.any_hit() {
                    bvh.occluded(r)
                } else {
                    bvh.nearest(r).is_some()
                }
            };
            let rate = rays::time_cast(set, seconds, cast).rays_per_second;
            let one = rays::on_threads(1, || rays::time_cast(set, seconds, cast))?;
            let cpu = one
                .rays_per_cpu_second
                .map_or("—".into(), |c| format!("{:.2}", c / 1e6));
            let (other, ties) = disagreements(&ours, bvh, kind, set);
            println!(
                "| {} ({} tris) | {name} | {:.1} | {} | {:.2} | {:.2} | {cpu} | {other} of {} | {ties} |",
                w.name,
                tris.len(),
                build.as_secs_f64() * 1e3,
                kind.name(),
                rate / 1e6,
                one.rays_per_second / 1e6,
                set.len()
            );
        }
    }
    Ok(())
}
