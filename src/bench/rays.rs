//! The ray caster's speed (issue 13 §1): rays per second of
//! [`Caster`] on the Cornell box and on the Stanford bunny, for three kinds
//! of ray a renderer casts, all made before the clock starts so that only
//! the casting is timed:
//!
//! - primary: one camera ray through each pixel center, nearest hit;
//! - incoherent: from each primary hit, a cosine-distributed diffuse bounce
//!   about the facet's normal, nearest hit (what path tracing casts past
//!   the first bounce: directions and origins scattered);
//! - shadow: from each primary hit to a point on a light, any hit.
//!
//! Each set is cast on every thread and on one, to report the total and
//! what one core does alone. `tools/bvh-compare` casts the same sets
//! through other crates' BVHs.

use std::path::Path;
use std::time::Instant;

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::geometry::{PixelRays, world_triangles};
use crate::global::brdf::around;
use crate::global::caster::Caster;
use crate::global::sampler::Rng;
use crate::mesh::SceneMeshes;
use crate::scene::Scene;
use crate::scene::preset::{Preset, builtin_preset};

/// Where the bunny is read from (never copied into the repository).
pub const BUNNY: &str = "/work/shared/models/stanford-bunny.obj";

/// One ray: `origin + t · dir` for `t` in `(0, t_max)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub t_max: f32,
}

/// What the sets are made for and of.
pub struct Workload {
    pub name: String,
    /// World space, in the scene's object order.
    pub triangles: Vec<[Vec3; 3]>,
    pub primary: Vec<Ray>,
    pub incoherent: Vec<Ray>,
    pub shadow: Vec<Ray>,
}

/// The built-in Cornell box (`presets/cornell-box.toml`, compiled in).
pub fn cornell_box() -> Result<(Scene, SceneMeshes), String> {
    builtin_scene("cornell-box")
}

/// The built-in scene preset `name` and its meshes: compiled in, so the
/// bench runs from any folder.
pub fn builtin_scene(name: &str) -> Result<(Scene, SceneMeshes), String> {
    let scene = match builtin_preset(name) {
        Some((_, Preset::Scene(scene))) => scene,
        _ => return Err(format!("no built-in scene preset {name}")),
    };
    let meshes = SceneMeshes::build(&scene).map_err(|e| e.to_string())?;
    Ok((scene, meshes))
}

/// The default scene with the Stanford bunny ([`BUNNY`]) on its plane,
/// placed as `shadelab render --object` places a model.
pub fn bunny() -> Result<(Scene, SceneMeshes), String> {
    crate::mesh::with_object(Scene::default(), Some(BUNNY)).map_err(|e| e.to_string())
}

impl Workload {
    /// The three sets for `scene` seen at `size × size`, random numbers
    /// from `seed`.
    pub fn new(name: &str, scene: &Scene, meshes: &SceneMeshes, size: u32, seed: u64) -> Self {
        let world = world_triangles(scene, meshes, |_| true);
        let triangles: Vec<[Vec3; 3]> = world
            .iter()
            .map(|t| t.positions.map(|p| p.as_vec3()))
            .collect();
        // Lights to aim shadow rays at: emissive triangles, else point lights.
        let emitters: Vec<[DVec3; 3]> = world
            .iter()
            .filter(|t| scene.objects[t.object].material.emissive.max_element() > 0.0)
            .map(|t| t.positions)
            .collect();
        let points: Vec<DVec3> = (scene.lights.iter())
            .filter_map(|l| l.position_at(0.0))
            .map(|p| p.as_dvec3())
            .collect();
        let caster = Caster::new(&triangles);
        let rays = PixelRays::new(&scene.camera, size, size);
        let mut primary = Vec::new();
        let mut incoherent = Vec::new();
        let mut shadow = Vec::new();
        for y in 0..size {
            for x in 0..size {
                let (origin, dir) = rays.ray(x, y);
                let ray = Ray {
                    origin: origin.as_vec3(),
                    dir: dir.as_vec3(),
                    t_max: 1.0,
                };
                primary.push(ray);
                let Some(hit) = caster.nearest(ray.origin, ray.dir, ray.t_max) else {
                    continue;
                };
                let mut rng = Rng::new([seed, x.into(), y.into(), 0]);
                // Just short of the surface, on the ray's side of it.
                let p = origin + dir * (f64::from(hit.t) * (1.0 - 1e-5));
                let [a, b, c] = world[hit.triangle as usize].positions;
                let n = (b - a).cross(c - a).normalize_or_zero();
                let n = if n.dot(dir) > 0.0 { -n } else { n };
                let (u1, u2) = (rng.next() as f32, rng.next() as f32);
                let (r, phi) = (u1.sqrt(), std::f32::consts::TAU * u2);
                let (x, y, z) = (r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
                let bounce = around(n.as_vec3a(), x, y, z);
                incoherent.push(Ray {
                    origin: p.as_vec3(),
                    dir: bounce.into(),
                    t_max: f32::INFINITY,
                });
                let target = if emitters.is_empty() {
                    points
                        .get(rng.next_u64() as usize % points.len().max(1))
                        .copied()
                } else {
                    let [a, b, c] = emitters[rng.next_u64() as usize % emitters.len()];
                    let (su, sv) = (rng.next().sqrt(), rng.next());
                    Some(a * (1.0 - su) + b * (su * (1.0 - sv)) + c * (su * sv))
                };
                if let Some(target) = target {
                    shadow.push(Ray {
                        origin: p.as_vec3(),
                        dir: (target - p).as_vec3(),
                        // Stop short of an emitter's own surface.
                        t_max: 1.0 - 1e-4,
                    });
                }
            }
        }
        Self {
            name: name.into(),
            triangles,
            primary,
            incoherent,
            shadow,
        }
    }

    /// The sets by kind, in the report's order.
    pub fn sets(&self) -> [(Kind, &[Ray]); 3] {
        [
            (Kind::Primary, &self.primary),
            (Kind::Incoherent, &self.incoherent),
            (Kind::Shadow, &self.shadow),
        ]
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Primary,
    Incoherent,
    Shadow,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Primary => "primary (nearest)",
            Self::Incoherent => "incoherent diffuse bounce (nearest)",
            Self::Shadow => "shadow (any hit)",
        }
    }

    /// Whether its query is any-hit.
    pub fn any_hit(self) -> bool {
        self == Self::Shadow
    }
}

/// What [`time_cast`] measured.
#[derive(Clone, Copy, Debug)]
pub struct Timed {
    /// Of one pass.
    pub hits: u64,
    /// Over all passes, by the wall clock.
    pub rays_per_second: f64,
    /// Over all passes, by the calling thread's own CPU time: on a pool of
    /// one thread, what a core does whatever else the machine runs (Linux's
    /// schedstat; `None` elsewhere).
    pub rays_per_cpu_second: Option<f64>,
}

/// The CPU time the calling thread has run, in seconds.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanos: u64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(nanos as f64 * 1e-9)
}

/// Casts `rays` with `cast` (true: a hit) in parallel chunks over and over
/// until at least `min_seconds` have passed.
pub fn time_cast(rays: &[Ray], min_seconds: f64, cast: impl Fn(&Ray) -> bool + Sync) -> Timed {
    let pass = || -> u64 {
        rays.par_chunks(1024)
            .map(|chunk| chunk.iter().filter(|r| cast(r)).count() as u64)
            .sum()
    };
    // One pass unmeasured: caches and the thread pool warm.
    let hits = pass();
    let cpu = thread_cpu_seconds();
    let started = Instant::now();
    let mut passes = 0u64;
    while passes == 0 || started.elapsed().as_secs_f64() < min_seconds {
        std::hint::black_box(pass());
        passes += 1;
    }
    let seconds = started.elapsed().as_secs_f64();
    let cast = (passes * rays.len() as u64) as f64;
    let cpu = thread_cpu_seconds()
        .zip(cpu)
        .map(|(end, start)| end - start);
    Timed {
        hits,
        rays_per_second: cast / seconds,
        rays_per_cpu_second: cpu.filter(|&c| c > 0.0).map(|c| cast / c),
    }
}

/// `work` on a pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, work: impl FnOnce() -> T + Send) -> Result<T, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    Ok(pool.install(work))
}

/// One set's speed.
#[derive(Clone, Debug)]
pub struct Row {
    pub scene: String,
    pub triangles: usize,
    pub build_seconds: f64,
    pub kind: Kind,
    pub rays: usize,
    pub hits: u64,
    /// On every thread of the global pool.
    pub rays_per_second: f64,
    pub one_thread_rays_per_second: f64,
    /// On one thread, by its CPU time.
    pub one_thread_rays_per_cpu_second: Option<f64>,
}

/// Casts every set of every workload through [`Caster`].
pub fn measure(workloads: &[Workload], min_seconds: f64) -> Result<Vec<Row>, String> {
    let mut rows = Vec::new();
    for w in workloads {
        let started = Instant::now();
        let caster = Caster::new(&w.triangles);
        let build_seconds = started.elapsed().as_secs_f64();
        for (kind, rays) in w.sets() {
            let cast = |r: &Ray| {
                if kind.any_hit() {
                    caster.occluded(r.origin, r.dir, r.t_max)
                } else {
                    caster.nearest(r.origin, r.dir, r.t_max).is_some()
                }
            };
            let all = time_cast(rays, min_seconds, cast);
            let one = on_threads(1, || time_cast(rays, min_seconds, cast))?;
            rows.push(Row {
                scene: w.name.clone(),
                triangles: w.triangles.len(),
                build_seconds,
                kind,
                rays: rays.len(),
                hits: all.hits,
                rays_per_second: all.rays_per_second,
                one_thread_rays_per_second: one.rays_per_second,
                one_thread_rays_per_cpu_second: one.rays_per_cpu_second,
            });
        }
    }
    Ok(rows)
}

/// The workloads of the bench: the Cornell box and, where the shared
/// models are on this machine ([`BUNNY`]), the bunny, at `size`.
pub fn workloads(size: u32) -> Result<Vec<Workload>, String> {
    let (box_scene, box_meshes) = cornell_box()?;
    let mut workloads = vec![Workload::new(
        "Cornell box",
        &box_scene,
        &box_meshes,
        size,
        1,
    )];
    if Path::new(BUNNY).is_file() {
        let (bunny_scene, bunny_meshes) = bunny()?;
        workloads.push(Workload::new("bunny", &bunny_scene, &bunny_meshes, size, 1));
    }
    Ok(workloads)
}

/// The report's table.
pub fn table(rows: &[Row]) -> String {
    let threads = rayon::current_num_threads();
    let mut out = format!(
        "| scene | triangles | BVH build ms | rays | kind | hit % | Mrays/s on {threads} threads | \
         Mrays/s per core ({threads} threads / {threads}) | Mrays/s on 1 thread | \
         Mrays per CPU second on 1 thread |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
    );
    for r in rows {
        out.push_str(&format!(
            "| {} | {} | {:.1} | {} | {} | {:.1} | {:.2} | {:.2} | {:.2} | {} |\n",
            r.scene,
            r.triangles,
            r.build_seconds * 1e3,
            r.rays,
            r.kind.name(),
            100.0 * r.hits as f64 / r.rays.max(1) as f64,
            r.rays_per_second / 1e6,
            r.rays_per_second / 1e6 / threads as f64,
            r.one_thread_rays_per_second / 1e6,
            r.one_thread_rays_per_cpu_second
                .map_or("—".into(), |c| format!("{:.2}", c / 1e6)),
        ));
    }
    out
}

const CSV_HEADER: &str = "scene,triangles,build_s,kind,rays,hits,threads,rays_per_s,rays_per_s_per_core,one_thread_rays_per_s,one_thread_rays_per_cpu_s";

pub fn csv(rows: &[Row]) -> String {
    let threads = rayon::current_num_threads();
    let mut out = format!("{CSV_HEADER}\n");
    for r in rows {
        out.push_str(&format!(
            "{},{},{:.6},{:?},{},{},{threads},{:.0},{:.0},{:.0},{}\n",
            r.scene,
            r.triangles,
            r.build_seconds,
            r.kind,
            r.rays,
            r.hits,
            r.rays_per_second,
            r.rays_per_second / threads as f64,
            r.one_thread_rays_per_second,
            r.one_thread_rays_per_cpu_second
                .map_or(String::new(), |c| format!("{c:.0}")),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_sets_hit_where_they_must() {
        let (scene, meshes) = cornell_box().expect("the Cornell box");
        let w = Workload::new("box", &scene, &meshes, 16, 3);
        assert_eq!(w.primary.len(), 256);
        let caster = Caster::new(&w.triangles);
        // Nearly every camera ray meets the box (its walls fill the view);
        // a bounce leaves it only through the open front, behind the camera.
        let primary = w
            .primary
            .iter()
            .filter(|r| caster.nearest(r.origin, r.dir, r.t_max).is_some());
        assert_eq!(w.incoherent.len(), primary.count());
        assert!(w.incoherent.len() > 200, "{}", w.incoherent.len());
        let bounced = (w.incoherent.iter())
            .filter(|r| caster.nearest(r.origin, r.dir, r.t_max).is_some())
            .count();
        assert!(
            bounced * 100 >= w.incoherent.len() * 60 && bounced < w.incoherent.len(),
            "{bounced}"
        );
        // Shadow rays go to the light under the ceiling: unit-free, they
        // end there, some are blocked by the blocks, most are not.
        assert_eq!(w.shadow.len(), w.incoherent.len());
        let blocked = (w.shadow.iter())
            .filter(|r| caster.occluded(r.origin, r.dir, r.t_max))
            .count();
        assert!(blocked > 0 && blocked * 2 < w.shadow.len(), "{blocked}");
    }

    #[test]
    fn timing_counts_the_hits_of_one_pass() {
        let rays = vec![
            Ray {
                origin: Vec3::ZERO,
                dir: Vec3::X,
                t_max: 1.0,
            };
            10
        ];
        let timed = time_cast(&rays, 0.01, |r| r.t_max > 0.5);
        assert_eq!(timed.hits, 10);
        assert!(timed.rays_per_second > 0.0);
        // Linux counts the thread's CPU time; the cast is all it did.
        let cpu = timed.rays_per_cpu_second.expect("schedstat");
        assert!(cpu >= timed.rays_per_second * 0.5, "{cpu} {timed:?}");
        assert_eq!(time_cast(&rays, 0.0, |_| false).hits, 0);
    }
}
