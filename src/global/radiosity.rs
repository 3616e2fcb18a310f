//! Radiosity (SPEC.md 8.2): the lecture's full matrix `(I − diag(ρ) F) B = E`
//! over patches cut from the scene's triangles, solved directly (LU) and
//! iteratively (Jacobi, Gauss-Seidel, progressive refinement by shooting).
//!
//! Form factors: for each patch `i`, stratified points `x` on it; at each,
//! the exact form factor from the point to patch `j` (Lambert's polygon
//! formula, with `j` clipped to the hemisphere above `x`), times the share
//! of visibility rays from `x` to points of `j` that nothing blocks. The
//! polygon formula has no `1/r²` singularity, so neighbouring patches
//! (a wall meeting the floor) come out right without special cases; its
//! error is the outer integral's, over the points of `i`, and the
//! visibility rays' where something half hides `j` (each ray weighted by
//! the kernel `cosθ_i cosθ_j / r²`). Measured in `tests/radiosity.rs` at
//! 16 points a patch: 0.6 % on two parallel unit squares, 0.15 % on two
//! perpendicular ones; with 4 rays a point, in a closed box around a
//! floating block, reciprocity `A_i F_ij = A_j F_ji` holds to 0.5 % and
//! the rows sum to 1 within 0.1 %.

use std::collections::HashMap;
use std::f32::consts::FRAC_1_PI;
use std::sync::Arc;
use std::time::Instant;

use glam::{DVec3, Vec3, Vec3A};
use rayon::prelude::*;

use super::caster::Caster;
use super::lights::triangle_area;
use crate::jobs::Progress;
use crate::mesh::SceneMeshes;
use crate::render::radiance::RadianceVertex;
use crate::scene::{OutputEncoding, Scene};
use crate::shading::{ShadingLight, encode_output, light_direction, light_falloff, saturate};

/// The most patches a solve takes: the matrix holds `n²` form factors
/// (8,192 patches: 256 MiB in f32).
pub const MAX_PATCHES: usize = 8_192;

/// A triangle of the scene in world space, with its diffuse reflectance
/// `Kd` and emitted radiance `Ke` (from its front, counter-clockwise side).
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    pub corners: [DVec3; 3],
    pub reflectance: DVec3,
    pub emission: DVec3,
    /// The scene object it belongs to.
    pub object: usize,
}

impl Surface {
    pub fn area(&self) -> f64 {
        triangle_area(&self.corners)
    }
}

/// One patch of the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    pub corners: [DVec3; 3],
    pub normal: DVec3,
    pub centroid: DVec3,
    pub area: f64,
    /// `ρ = Kd`.
    pub reflectance: DVec3,
    /// `E = Ke + D`: emission plus the delta lights' reflected radiance at
    /// the centroid (SPEC.md 8.1 with `f_r = Kd / π`).
    pub emission: DVec3,
    /// The surface it was cut from, and that surface's object.
    pub surface: usize,
    pub object: usize,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RadiosityError {
    #[error("the patch area must be a positive number of square units, not {0}")]
    PatchArea(f64),
    #[error(
        "{count} patches or more at a maximum patch area of {area}: at most {MAX_PATCHES} \
         (raise the patch area)"
    )]
    TooManyPatches { count: usize, area: f64 },
    #[error("the scene has {objects} objects but {meshes} meshes")]
    MeshCount { objects: usize, meshes: usize },
}

/// The largest reflectance a patch gets. A surface that reflects all it
/// receives (or more: files may hold `Kd > 1`) has no finite solution in a
/// closed room; [`energy_warnings`] says so in words.
pub const MAX_REFLECTANCE: f64 = 0.999;

/// The energy rule in words, per object: SPEC.md 8.1's for every material
/// that breaks it ([`crate::scene::Material::energy_warning`]), then, where
/// radiosity cannot honour `Kd` itself, what it uses instead.
pub fn energy_warnings(scene: &Scene) -> Vec<String> {
    let mut warnings = Vec::new();
    for o in &scene.objects {
        if let Some(warning) = o.material.energy_warning() {
            warnings.push(format!("{}: {warning}", o.name));
        }
        let kd = o.material.diffuse;
        if kd.max_element() > MAX_REFLECTANCE as f32 {
            warnings.push(format!(
                "{}: Kd = ({}, {}, {}) reflects more light than it receives; radiosity \
                 uses at most {MAX_REFLECTANCE} per channel",
                o.name, kd.x, kd.y, kd.z
            ));
        }
    }
    warnings
}

/// The scene's triangles in world space with their materials (the vertex
/// colors, a local-model feature, are left out; reflectance is clamped to
/// `[0, MAX_REFLECTANCE]`). Degenerate triangles, which bound no area, are
/// dropped.
pub fn surfaces(scene: &Scene, meshes: &SceneMeshes) -> Result<Vec<Surface>, RadiosityError> {
    if meshes.0.len() != scene.objects.len() {
        return Err(RadiosityError::MeshCount {
            objects: scene.objects.len(),
            meshes: meshes.0.len(),
        });
    }
    let mut out = Vec::new();
    for (index, (object, mesh)) in scene.objects.iter().zip(&meshes.0).enumerate() {
        let world = object.transform.world_from_local().as_dmat4();
        let (reflectance, emission) = (
            object
                .material
                .diffuse
                .as_dvec3()
                .clamp(DVec3::ZERO, DVec3::splat(MAX_REFLECTANCE)),
            object.material.emissive.as_dvec3(),
        );
        for triangle in &mesh.triangles {
            let corners =
                triangle.map(|i| world.transform_point3(mesh.positions[i as usize].as_dvec3()));
            if triangle_area(&corners) > 0.0 {
                out.push(Surface {
                    corners,
                    reflectance,
                    emission,
                    object: index,
                });
            }
        }
    }
    Ok(out)
}

/// The smallest largest-patch area at which `surfaces` make at most
/// `budget` patches: where the patch-area range ends. The count only grows
/// as the area shrinks, so bisection in log area finds it (to 1e-9 of it,
/// rounded up so that it is within the budget). `None` when even uncut the
/// surfaces are more than `budget`.
pub fn smallest_patch_area(surfaces: &[Surface], budget: usize) -> Option<f64> {
    let total: f64 = surfaces.iter().map(Surface::area).sum();
    let fits = |area: f64| patches(surfaces, area).is_ok_and(|p| p.len() <= budget);
    if total.is_nan() || total <= 0.0 || !fits(total) {
        return None;
    }
    // At `lo` every patch is at most a quarter of the budget's share, so
    // there are more than `budget`.
    let (mut lo, mut hi) = (total / (4.0 * budget.max(1) as f64), total);
    while hi / lo > 1.0 + 1e-9 {
        let mid = (lo * hi).sqrt();
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The patches of `surfaces`: each cut in halves across its longest edge
/// until it is at most `max_area`. Emission is `Ke` alone; add the delta
/// lights with [`add_direct_light`].
pub fn patches(surfaces: &[Surface], max_area: f64) -> Result<Vec<Patch>, RadiosityError> {
    if !(max_area.is_finite() && max_area > 0.0) {
        return Err(RadiosityError::PatchArea(max_area));
    }
    let mut out = Vec::new();
    for (index, surface) in surfaces.iter().enumerate() {
        let mut pending = vec![surface.corners];
        while let Some(c) = pending.pop() {
            let area = triangle_area(&c);
            if area > max_area {
                let edges = [(0, 1), (1, 2), (2, 0)];
                let &(a, b) = edges
                    .iter()
                    .max_by(|x, y| {
                        (c[x.0] - c[x.1])
                            .length_squared()
                            .total_cmp(&(c[y.0] - c[y.1]).length_squared())
                    })
                    .unwrap_or(&edges[0]);
                let mid = (c[a] + c[b]) * 0.5;
                // Both halves keep the parent's winding (its front side).
                let mut first = c;
                first[b] = mid;
                let mut second = c;
                second[a] = mid;
                pending.push(first);
                pending.push(second);
                if out.len() + pending.len() > MAX_PATCHES {
                    return Err(RadiosityError::TooManyPatches {
                        count: out.len() + pending.len(),
                        area: max_area,
                    });
                }
                continue;
            }
            let normal = (c[1] - c[0]).cross(c[2] - c[0]).normalize_or_zero();
            out.push(Patch {
                corners: c,
                normal,
                centroid: (c[0] + c[1] + c[2]) / 3.0,
                area,
                reflectance: surface.reflectance,
                emission: surface.emission,
                surface: index,
                object: surface.object,
            });
        }
    }
    Ok(out)
}

/// The caster over the patches' triangles, for visibility.
pub fn caster(patches: &[Patch]) -> Caster {
    let triangles: Vec<[Vec3; 3]> = patches
        .iter()
        .map(|p| p.corners.map(|c| c.as_vec3()))
        .collect();
    Caster::new(&triangles)
}

/// How far a ray leaves its surface before it may hit something, relative
/// to the scene's size.
const RAY_OFFSET: f64 = 1e-5;

/// Adds to each patch's emission the radiance its centroid reflects from
/// the scene's delta lights at `time`: `Kd ⊙ C · att · spot · max(0, N·L) ·
/// vis` (SPEC.md 8.1, the `π` of the BRDF's `Kd / π` cancelled).
pub fn add_direct_light(patches: &mut [Patch], caster: &Caster, scene: &Scene, time: f32) {
    let lights: Vec<ShadingLight> = scene
        .lights
        .iter()
        .filter_map(|l| ShadingLight::from_light(l, time))
        .collect();
    let offset = RAY_OFFSET * scene_size(patches);
    patches.par_iter_mut().for_each(|patch| {
        let (p, n) = (patch.centroid, patch.normal);
        for light in &lights {
            let (l, d) = light_direction(light, p, n);
            let n_dot_l = n.dot(l);
            if n_dot_l <= 0.0 {
                continue;
            }
            let reach = if d > 0.0 { d - offset } else { f64::INFINITY };
            let origin = p + n * offset;
            if caster.occluded(origin.as_vec3(), l.as_vec3(), reach as f32) {
                continue;
            }
            patch.emission +=
                patch.reflectance * light.color * light_falloff(light, l, d) * n_dot_l;
        }
    });
}

fn scene_size(patches: &[Patch]) -> f64 {
    let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for c in patches.iter().flat_map(|p| p.corners) {
        min = min.min(c);
        max = max.max(c);
    }
    (max - min).max_element().max(1e-9)
}

/// The estimator's sample counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FormFactorOptions {
    /// Stratified points on each patch `i`: 4 to the power of this.
    pub point_levels: u32,
    /// Visibility rays from each point to patch `j`.
    pub visibility_rays: u32,
}

impl Default for FormFactorOptions {
    fn default() -> Self {
        Self {
            point_levels: 1,
            visibility_rays: 1,
        }
    }
}

/// The `n × n` form factors, row `i` holding `F_ij`.
#[derive(Clone, Debug)]
pub struct FormFactors {
    pub n: usize,
    values: Vec<f32>,
    /// Visibility rays cast.
    pub rays: u64,
}

impl FormFactors {
    pub fn get(&self, i: usize, j: usize) -> f64 {
        f64::from(self.values[i * self.n + j])
    }

    pub fn row(&self, i: usize) -> &[f32] {
        &self.values[i * self.n..(i + 1) * self.n]
    }
}

/// Barycentric points at the centroids of the triangle cut `levels` times
/// into four: stratified and deterministic.
fn stratified_points(levels: u32) -> Vec<[f64; 3]> {
    let mut triangles = vec![[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]];
    for _ in 0..levels {
        triangles = triangles
            .into_iter()
            .flat_map(|[a, b, c]: [[f64; 3]; 3]| {
                let mid = |p: [f64; 3], q: [f64; 3]| [0, 1, 2].map(|k| (p[k] + q[k]) * 0.5);
                let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
    }
    triangles
        .iter()
        .map(|[a, b, c]| [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0))
        .collect()
}

fn at(c: &[Vec3A; 3], w: Vec3A) -> Vec3A {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}

/// The form factor from a differential area at `x` with unit normal `n`
/// to the convex polygon `q` (Lambert): `(1/2π) Σ_k γ_k · n`, with `γ_k`
/// the angle subtended by edge `k` along the normal of its plane through
/// `x`. The polygon must lie in front of `x`.
fn point_to_polygon(x: Vec3A, n: Vec3A, q: &[Vec3A]) -> f32 {
    // Each corner's direction once (a triangle clipped has at most four).
    let mut directions = [Vec3A::ZERO; 4];
    for (d, &c) in directions.iter_mut().zip(q) {
        *d = (c - x).normalize_or_zero();
    }
    let directions = &directions[..q.len()];
    let mut sum = 0.0;
    for (k, &a) in directions.iter().enumerate() {
        let b = directions[(k + 1) % directions.len()];
        let cross = a.cross(b);
        let len = cross.length();
        if len > 1e-12 {
            let angle = len.atan2(a.dot(b));
            sum += angle * n.dot(cross) / len;
        }
    }
    (sum * 0.5 * FRAC_1_PI).abs()
}

/// `q` clipped to the half-space in front of the plane through `x` with
/// normal `n`: its corners (at most four for a triangle) and their count.
fn clip_to_front(x: Vec3A, n: Vec3A, q: &[Vec3A; 3], epsilon: f32) -> ([Vec3A; 4], usize) {
    let (mut out, mut count) = ([Vec3A::ZERO; 4], 0);
    let mut push = |p| {
        out[count] = p;
        count += 1;
    };
    for k in 0..3 {
        let (a, b) = (q[k], q[(k + 1) % 3]);
        let (da, db) = (n.dot(a - x) - epsilon, n.dot(b - x) - epsilon);
        if da >= 0.0 {
            push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            push(a + (b - a) * (da / (da - db)));
        }
    }
    (out, count)
}

/// All form factors of `patches`, rows in parallel; each row done advances
/// `progress` by one. Once `progress` is cancelled the remaining rows are
/// left empty: the caller drops such a result. Which pairs face each other
/// is decided in f64 (coplanar patches must be told apart from ones that
/// meet at an edge); the kernel and the visibility rays, most of the time,
/// are f32 (the matrix is stored in f32 anyway).
pub fn form_factors(
    patches: &[Patch],
    caster: &Caster,
    options: FormFactorOptions,
    progress: &Progress,
) -> FormFactors {
    let n = patches.len();
    let weights = |levels| -> Vec<Vec3A> {
        (stratified_points(levels).iter())
            .map(|&w| DVec3::from(w).as_vec3a())
            .collect()
    };
    let (points, targets) = (
        weights(options.point_levels),
        weights(options.point_levels.max(1)),
    );
    let facing: Vec<([Vec3A; 3], Vec3A)> = (patches.iter())
        .map(|p| (p.corners.map(|c| c.as_vec3a()), p.normal.as_vec3a()))
        .collect();
    let size = scene_size(patches);
    let plane_epsilon = 1e-9 * size;
    // Some ten f32 roundings of the scene's size.
    let (offset, clip_epsilon) = ((RAY_OFFSET * size) as f32, (1e-6 * size) as f32);
    let mut values = vec![0.0f32; n * n];
    let rays = values
        .par_chunks_mut(n.max(1))
        .enumerate()
        .map(|(i, row)| {
            let pi = &patches[i];
            let mut rays = 0u64;
            if progress.is_cancelled() {
                return rays;
            }
            for (j, pj) in patches.iter().enumerate() {
                if i == j
                    || pj
                        .corners
                        .iter()
                        .all(|&c| pi.normal.dot(c - pi.centroid) <= plane_epsilon)
                    || pi
                        .corners
                        .iter()
                        .all(|&c| pj.normal.dot(c - pj.centroid) <= plane_epsilon)
                {
                    continue;
                }
                let ((corners_i, normal_i), (corners_j, normal_j)) = (&facing[i], &facing[j]);
                let mut sum = 0.0;
                for (s, w) in points.iter().enumerate() {
                    let x = at(corners_i, *w);
                    let (clipped, corners) = clip_to_front(x, *normal_i, corners_j, clip_epsilon);
                    if corners < 3 {
                        continue;
                    }
                    let unoccluded = point_to_polygon(x, *normal_i, &clipped[..corners]);
                    if unoccluded <= 0.0 {
                        continue;
                    }
                    let origin = x + *normal_i * offset;
                    // The visible share, each ray weighted by the form
                    // factor's kernel cosθ_i cosθ_j / r² towards its point:
                    // where only part of j is hidden, the part that counts.
                    let (mut seen, mut weight) = (0.0, 0.0);
                    for r in 0..options.visibility_rays as usize {
                        let target = at(corners_j, targets[(s + r * 7 + i) % targets.len()]);
                        let dir = target - origin;
                        let r2 = dir.length_squared().max(f32::MIN_POSITIVE);
                        let kernel = (normal_i.dot(dir) * -normal_j.dot(dir)).max(0.0) / (r2 * r2);
                        rays += 1;
                        // Stops short of j's own triangle.
                        let reach = 1.0 - offset / r2.sqrt().max(offset * 2.0);
                        if !caster.occluded(origin.into(), dir.into(), reach) {
                            seen += kernel;
                        }
                        weight += kernel;
                    }
                    if weight > 0.0 {
                        sum += unoccluded * seen / weight;
                    }
                }
                row[j] = sum / points.len() as f32;
            }
            progress.advance(1);
            rays
        })
        .sum();
    FormFactors { n, values, rays }
}

/// The four ways of the lecture to solve the system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Solver {
    /// LU with partial pivoting, one factorisation per distinct channel.
    Lu,
    Jacobi,
    GaussSeidel,
    /// Progressive refinement: the patch with the most unshot power shoots it.
    Progressive,
}

impl Solver {
    pub const ALL: [Self; 4] = [Self::Lu, Self::Jacobi, Self::GaussSeidel, Self::Progressive];

    /// Its name in words, for menus, reports and plots.
    pub fn name(self) -> &'static str {
        match self {
            Self::Lu => "Direct (LU)",
            Self::Jacobi => "Jacobi",
            Self::GaussSeidel => "Gauss-Seidel",
            Self::Progressive => "Progressive refinement",
        }
    }
}

/// One point of a solver's convergence: after `iteration` sweeps (for
/// progressive refinement, `n` shots make one), at `seconds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidualPoint {
    pub iteration: usize,
    pub seconds: f64,
    pub residual: f64,
}

/// A solve: the radiance `B` leaving each patch and the residual history.
#[derive(Clone, Debug)]
pub struct Solution {
    pub radiance: Vec<DVec3>,
    pub history: Vec<ResidualPoint>,
}

/// `max_i |E_i − (B_i − ρ_i Σ_j F_ij B_j)|` over every channel, divided by
/// the largest emission: 1e-4 means the equation holds to 0.01 % of the
/// brightest light.
pub fn residual(patches: &[Patch], factors: &FormFactors, radiance: &[DVec3]) -> f64 {
    let scale = patches
        .iter()
        .map(|p| p.emission.max_element())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    (0..patches.len())
        .into_par_iter()
        .map(|i| {
            let gathered = gather(factors.row(i), radiance);
            let r = patches[i].emission - (radiance[i] - patches[i].reflectance * gathered);
            r.abs().max_element()
        })
        .reduce(|| 0.0, f64::max)
        / scale
}

/// `Σ_j F_ij B_j` for one row.
fn gather(row: &[f32], radiance: &[DVec3]) -> DVec3 {
    row.iter()
        .zip(radiance)
        .filter(|(f, _)| **f != 0.0)
        .map(|(&f, b)| *b * f64::from(f))
        .sum()
}

/// Solves the system with `solver` until the residual is at most
/// `tolerance` or `max_iterations` sweeps have run, or `progress` is
/// cancelled (checked after every sweep).
pub fn solve(
    patches: &[Patch],
    factors: &FormFactors,
    solver: Solver,
    tolerance: f64,
    max_iterations: usize,
    progress: &Progress,
) -> Solution {
    let limits = (solver, tolerance, max_iterations);
    solve_from(patches, factors, limits, None, 0, progress).0
}

/// [`solve`], the iterative solvers starting from `start` (the last
/// solution of the same patches) where given, else from `E`; and the LU
/// factors where they fit `keep_bytes`.
fn solve_from(
    patches: &[Patch],
    factors: &FormFactors,
    (solver, tolerance, max_iterations): (Solver, f64, usize),
    start: Option<&[DVec3]>,
    keep_bytes: usize,
    progress: &Progress,
) -> (Solution, Option<LuFactors>) {
    let started = Instant::now();
    let n = patches.len();
    let emission: Vec<DVec3> = patches.iter().map(|p| p.emission).collect();
    let first = || start.map_or_else(|| emission.clone(), <[DVec3]>::to_vec);
    let mut kept = None;
    let mut history = Vec::new();
    let mut record = |iteration, radiance: &[DVec3]| {
        let r = residual(patches, factors, radiance);
        history.push(ResidualPoint {
            iteration,
            seconds: started.elapsed().as_secs_f64(),
            residual: r,
        });
        progress.advance(1);
        // Whether to stop.
        r <= tolerance || progress.is_cancelled()
    };
    let radiance = match solver {
        Solver::Lu => {
            let (radiance, factored) = solve_lu(patches, factors, keep_bytes);
            kept = factored;
            record(1, &radiance);
            radiance
        }
        Solver::Jacobi => {
            let mut b = first();
            for iteration in 1..=max_iterations {
                b = (0..n)
                    .into_par_iter()
                    .map(|i| emission[i] + patches[i].reflectance * gather(factors.row(i), &b))
                    .collect();
                if record(iteration, &b) {
                    break;
                }
            }
            b
        }
        Solver::GaussSeidel => {
            let mut b = first();
            for iteration in 1..=max_iterations {
                for i in 0..n {
                    b[i] = emission[i] + patches[i].reflectance * gather(factors.row(i), &b);
                }
                if record(iteration, &b) {
                    break;
                }
            }
            b
        }
        Solver::Progressive => {
            let (mut b, mut unshot) = (emission.clone(), emission.clone());
            'sweeps: for iteration in 1..=max_iterations {
                for _ in 0..n.max(1) {
                    let Some(i) = (0..n).max_by(|&x, &y| {
                        let power = |k: usize| unshot[k].element_sum() * patches[k].area;
                        power(x).total_cmp(&power(y))
                    }) else {
                        break 'sweeps;
                    };
                    let shot = unshot[i];
                    if shot.max_element() <= 0.0 {
                        break;
                    }
                    unshot[i] = DVec3::ZERO;
                    // j receives ρ_j F_ji ΔB_i: F's column, not F_ij A_i / A_j,
                    // so that shooting solves the very system the others do
                    // (the estimated F is reciprocal only within its error).
                    for (j, patch) in patches.iter().enumerate() {
                        let f_ji = factors.get(j, i);
                        if f_ji != 0.0 {
                            let received = patch.reflectance * shot * f_ji;
                            b[j] += received;
                            unshot[j] += received;
                        }
                    }
                }
                if record(iteration, &b) {
                    break;
                }
            }
            b
        }
    };
    (Solution { radiance, history }, kept)
}

/// The most bytes of LU factors a solve keeps for the next: three channels
/// to about 4,700 patches, one (a grey scene) to past 8,000. Past it only F
/// is kept, and a change of light is a new factorization.
pub const MAX_KEPT_FACTOR_BYTES: usize = 512 << 20;

/// The direct solve's factors: `(I − diag(ρ_c) F) = P L U` by LU with
/// partial pivoting (faer), factored in place, one per group of channels
/// whose reflectance agrees on every patch (a grey scene needs one, not
/// three). They depend on the geometry and the reflectances alone: a new
/// `E` (lights moved, emission changed) is a forward and a back
/// substitution, O(n²), not a new O(n³) factorization.
pub struct LuFactors {
    groups: Vec<FactoredGroup>,
}

struct FactoredGroup {
    channels: Vec<usize>,
    /// L (unit diagonal, below) and U (above) in one block.
    lu: faer::Mat<f64>,
    permutation: faer::perm::Perm<usize>,
}

impl LuFactors {
    /// The channel groups: channels whose reflectance agrees on every patch.
    fn groups(patches: &[Patch]) -> Vec<Vec<usize>> {
        let mut grouped = [false; 3];
        let mut groups = Vec::new();
        for channel in 0..3 {
            if grouped[channel] {
                continue;
            }
            let group: Vec<usize> = (channel..3)
                .filter(|&c| (patches.iter()).all(|p| p.reflectance[c] == p.reflectance[channel]))
                .collect();
            for &c in &group {
                grouped[c] = true;
            }
            groups.push(group);
        }
        groups
    }

    /// The bytes the factors of `patches` take.
    pub fn bytes_for(patches: &[Patch]) -> usize {
        Self::group_bytes(Self::groups(patches).len(), patches.len())
    }

    /// The bytes of `groups` factored `n × n` blocks of f64.
    fn group_bytes(groups: usize, n: usize) -> usize {
        groups * n * n * size_of::<f64>()
    }

    pub fn bytes(&self) -> usize {
        (self.groups.iter())
            .map(|g| g.lu.nrows() * g.lu.ncols() * size_of::<f64>())
            .sum()
    }

    /// Factors one channel group's matrix.
    fn factor_group(
        patches: &[Patch],
        factors: &FormFactors,
        channels: Vec<usize>,
    ) -> FactoredGroup {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::factor;
        let n = patches.len();
        let par = faer::get_global_parallelism();
        let channel = channels[0];
        let mut lu = faer::Mat::<f64>::from_fn(n, n, |i, j| {
            let identity = if i == j { 1.0 } else { 0.0 };
            identity - patches[i].reflectance[channel] * factors.get(i, j)
        });
        let (mut forward, mut backward) = (vec![0usize; n], vec![0usize; n]);
        factor::lu_in_place(
            lu.as_mut(),
            &mut forward,
            &mut backward,
            par,
            MemStack::new(&mut MemBuffer::new(
                factor::lu_in_place_scratch::<usize, f64>(n, n, par, Default::default()),
            )),
            Default::default(),
        );
        let permutation = faer::perm::Perm::new_checked(
            forward.into_boxed_slice(),
            backward.into_boxed_slice(),
            n,
        );
        FactoredGroup {
            channels,
            lu,
            permutation,
        }
    }

    /// Solves one group's channels for `emission` into `radiance`.
    fn solve_group(group: &FactoredGroup, emission: &[DVec3], radiance: &mut [DVec3]) {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::solve;
        let n = emission.len();
        let par = faer::get_global_parallelism();
        let channels = &group.channels;
        let mut rhs = faer::Mat::<f64>::from_fn(n, channels.len(), |i, k| emission[i][channels[k]]);
        solve::solve_in_place(
            group.lu.as_ref(),
            group.lu.as_ref(),
            group.permutation.as_ref(),
            rhs.as_mut(),
            par,
            MemStack::new(&mut MemBuffer::new(solve::solve_in_place_scratch::<
                usize,
                f64,
            >(n, channels.len(), par))),
        );
        for (k, &c) in channels.iter().enumerate() {
            for (i, b) in radiance.iter_mut().enumerate() {
                b[c] = rhs[(i, k)];
            }
        }
    }

    /// The radiance for the emission `patches` hold, by forward and back
    /// substitution.
    pub fn solve(&self, patches: &[Patch]) -> Vec<DVec3> {
        let emission: Vec<DVec3> = patches.iter().map(|p| p.emission).collect();
        let mut radiance = vec![DVec3::ZERO; patches.len()];
        for group in &self.groups {
            Self::solve_group(group, &emission, &mut radiance);
        }
        radiance
    }
}

/// The direct solve, `(I − diag(ρ_c) F) B_c = E_c` per channel `c`, and its
/// factors where they are within `keep_bytes`; past it each group's block
/// is freed before the next is factored (one `n²` block of f64 at a time).
fn solve_lu(
    patches: &[Patch],
    factors: &FormFactors,
    keep_bytes: usize,
) -> (Vec<DVec3>, Option<LuFactors>) {
    let emission: Vec<DVec3> = patches.iter().map(|p| p.emission).collect();
    let mut radiance = vec![DVec3::ZERO; patches.len()];
    let groups = LuFactors::groups(patches);
    let keep = LuFactors::group_bytes(groups.len(), patches.len()) <= keep_bytes;
    let mut kept = Vec::new();
    for channels in groups {
        let group = LuFactors::factor_group(patches, factors, channels);
        LuFactors::solve_group(&group, &emission, &mut radiance);
        if keep {
            kept.push(group);
        }
    }
    (radiance, keep.then_some(LuFactors { groups: kept }))
}

/// How a radiosity render is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The largest patch, in square world units; `None`: a thousandth of
    /// the scene's surface.
    pub max_patch_area: Option<f64>,
    pub solver: Solver,
    pub form_factors: FormFactorOptions,
    /// The residual a solver stops at (see [`residual`]).
    pub tolerance: f64,
    pub max_iterations: usize,
    /// The most bytes of LU factors a solve keeps for the next
    /// ([`MAX_KEPT_FACTOR_BYTES`]); past it a change that keeps the
    /// geometry is solved by Gauss-Seidel from the last solution instead.
    pub kept_factor_bytes: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            max_patch_area: None,
            solver: Solver::Lu,
            form_factors: FormFactorOptions::default(),
            tolerance: 1e-4,
            max_iterations: 1000,
            kept_factor_bytes: MAX_KEPT_FACTOR_BYTES,
        }
    }
}

/// What a solve kept of the one before it, by what changed (the lecture's
/// point: `(I − diag(ρ) F)` depends on the geometry and the reflectances,
/// not on the lights or the camera).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reuse {
    /// Nothing kept: the first solve, or the geometry, the patch area or
    /// the form-factor settings changed. Patches, caster, F, the solve.
    Nothing,
    /// The reflectances changed: patches, caster and F kept; `E`, the
    /// factorization and the solve redone.
    FormFactors,
    /// Only the lights or the emission changed: everything kept but `E`,
    /// which one forward and back substitution with the kept factors solves.
    Factorization,
    /// An iterative solver, or the direct one's factors past the budget
    /// ([`Settings::kept_factor_bytes`]): F kept, Gauss-Seidel's sweeps
    /// started from the last solution, so a small change converges in a
    /// sweep or two.
    LastSolution,
}

impl Reuse {
    /// What the change cost, in the panel's words.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Nothing => "full solve: patches, form factors, solve",
            Self::FormFactors => "reflectance changed: new factorization and solve (F kept)",
            Self::Factorization => "light changed: E + back-substitution (F and LU kept)",
            Self::LastSolution => "E + sweeps from the last solution (F kept)",
        }
    }
}

/// A scene's radiosity, view-independent: what the editor draws and the
/// CLI renders from.
pub struct Solved {
    /// Unique to this solve in the process: what views made from a
    /// solution are keyed by (an address may be reused once it is freed).
    pub id: u64,
    /// See [`energy_warnings`].
    pub warnings: Vec<String>,
    pub patches: Vec<Patch>,
    /// The patches, indexed as they are: a hit's triangle is its patch.
    pub caster: Arc<Caster>,
    pub factors: Arc<FormFactors>,
    /// The settings F was estimated with.
    pub form_factor_options: FormFactorOptions,
    /// The direct solve's factors, where they fit [`MAX_KEPT_FACTOR_BYTES`].
    pub lu: Option<Arc<LuFactors>>,
    pub solution: Solution,
    pub form_factor_seconds: f64,
    pub solve_seconds: f64,
    /// What this solve kept of the one before, and what it took in all.
    pub reuse: Reuse,
    pub seconds: f64,
}

impl Solved {
    /// The bytes kept for the next solve: F (f32) and the LU factors.
    pub fn kept_bytes(&self) -> (usize, usize) {
        let n = self.factors.n;
        (
            n * n * size_of::<f32>(),
            self.lu.as_ref().map_or(0, |lu| lu.bytes()),
        )
    }
}

/// Sweeps an iterative solve is expected to take, for the progress
/// estimate only (the Cornell box needs 9 to 15 to 1e-4).
const EXPECTED_SWEEPS: u64 = 15;

/// Solves `scene` at `time` by radiosity: patches, form factors, then the
/// system. `progress` counts one step a form-factor row and one a sweep;
/// `Ok(None)` when it was cancelled.
pub fn solve_scene(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: Settings,
    progress: &Progress,
) -> Result<Option<Solved>, RadiosityError> {
    solve_scene_after(scene, meshes, time, settings, None, progress)
}

/// [`solve_scene`], keeping from `previous` (a solve of an earlier scene)
/// what the change left valid, as [`Reuse`] says. What decides is the
/// patches themselves: the same corners (and form-factor settings) keep
/// the caster and F; the same reflectances too keep the factors. So no
/// kept part ever serves a scene it does not fit, undo included.
pub fn solve_scene_after(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: Settings,
    previous: Option<&Solved>,
    progress: &Progress,
) -> Result<Option<Solved>, RadiosityError> {
    let started = Instant::now();
    let surfaces = surfaces(scene, meshes)?;
    let area = settings.max_patch_area.unwrap_or_else(|| {
        surfaces
            .iter()
            .map(|s| triangle_area(&s.corners))
            .sum::<f64>()
            / 1000.0
    });
    let mut patches = patches(&surfaces, area)?;
    let same_geometry = previous.filter(|p| {
        p.form_factor_options == settings.form_factors
            && p.patches.len() == patches.len()
            && (p.patches.iter().zip(&patches)).all(|(a, b)| a.corners == b.corners)
    });
    let same_matrix = same_geometry
        .filter(|p| (p.patches.iter().zip(&patches)).all(|(a, b)| a.reflectance == b.reflectance));
    let sweeps = match settings.solver {
        Solver::Lu => 1,
        _ => EXPECTED_SWEEPS,
    };
    let rows = if same_geometry.is_some() {
        0
    } else {
        patches.len() as u64
    };
    progress.set_total(rows + sweeps);
    let (caster, factors, form_factor_seconds) = match same_geometry {
        Some(p) => (Arc::clone(&p.caster), Arc::clone(&p.factors), 0.0),
        None => {
            let caster = caster(&patches);
            let factors = form_factors(&patches, &caster, settings.form_factors, progress);
            (
                Arc::new(caster),
                Arc::new(factors),
                started.elapsed().as_secs_f64(),
            )
        }
    };
    if progress.is_cancelled() {
        return Ok(None);
    }
    add_direct_light(&mut patches, &caster, scene, time);
    let solve_started = Instant::now();
    let kept_lu = same_matrix.and_then(|p| p.lu.clone());
    let (solution, lu, reuse) = match (settings.solver, kept_lu) {
        (Solver::Lu, Some(lu)) => {
            let radiance = lu.solve(&patches);
            let residual = residual(&patches, &factors, &radiance);
            progress.advance(1);
            let history = vec![ResidualPoint {
                iteration: 1,
                seconds: solve_started.elapsed().as_secs_f64(),
                residual,
            }];
            (
                Solution { radiance, history },
                Some(lu),
                Reuse::Factorization,
            )
        }
        (solver, _) => {
            // Factors past the budget are not kept: the same geometry is then
            // solved from the last solution, in a few sweeps.
            let unkept =
                solver == Solver::Lu && LuFactors::bytes_for(&patches) > settings.kept_factor_bytes;
            let solver = match same_geometry {
                Some(_) if unkept => Solver::GaussSeidel,
                _ => solver,
            };
            let start = same_geometry
                .filter(|_| matches!(solver, Solver::Jacobi | Solver::GaussSeidel))
                .map(|p| &p.solution.radiance[..]);
            let limits = (solver, settings.tolerance, settings.max_iterations);
            let (solution, lu) = solve_from(
                &patches,
                &factors,
                limits,
                start,
                settings.kept_factor_bytes,
                progress,
            );
            let reuse = match (same_geometry, start) {
                (None, _) => Reuse::Nothing,
                (Some(_), Some(_)) => Reuse::LastSolution,
                (Some(_), None) => Reuse::FormFactors,
            };
            (solution, lu.map(Arc::new), reuse)
        }
    };
    if progress.is_cancelled() {
        return Ok(None);
    }
    static SOLVES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    Ok(Some(Solved {
        id: SOLVES.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        warnings: energy_warnings(scene),
        patches,
        caster,
        factors,
        form_factor_options: settings.form_factors,
        lu,
        solution,
        form_factor_seconds,
        solve_seconds: solve_started.elapsed().as_secs_f64(),
        reuse,
        seconds: started.elapsed().as_secs_f64(),
    }))
}

/// A solved scene and its image.
pub struct Render {
    pub solved: Solved,
    /// Linear radiance per pixel, row-major, not clamped.
    pub image: Vec<DVec3>,
    pub width: u32,
    pub height: u32,
}

/// Renders `scene` at `time` by radiosity ([`solve_scene`]), then a ray
/// through each pixel center to the patch it sees; `Ok(None)` when
/// `progress` was cancelled.
pub fn render(
    scene: &Scene,
    meshes: &SceneMeshes,
    time: f32,
    settings: Settings,
    (width, height): (u32, u32),
    progress: &Progress,
) -> Result<Option<Render>, RadiosityError> {
    let Some(solved) = solve_scene(scene, meshes, time, settings, progress)? else {
        return Ok(None);
    };
    let image = image(
        &solved.patches,
        &solved.caster,
        &solved.solution.radiance,
        &crate::geometry::PixelRays::new(&scene.camera, width, height),
        scene.background.as_dvec3(),
    );
    Ok(Some(Render {
        solved,
        image,
        width,
        height,
    }))
}

/// A linear image as the display shows it: clamped to `[0, 1]` and
/// encoded (SPEC.md's output encoding), for a PNG or the error metrics.
pub fn encoded(image: &[DVec3], encoding: OutputEncoding) -> Vec<DVec3> {
    image
        .iter()
        .map(|&c| encode_output(saturate(c), encoding))
        .collect()
}

/// What each pixel center sees: the radiance leaving the front of the
/// patch it meets (one value per patch), nothing from a back side, and the
/// background where the ray meets nothing.
pub fn image(
    patches: &[Patch],
    caster: &Caster,
    radiance: &[DVec3],
    rays: &crate::geometry::PixelRays,
    background: DVec3,
) -> Vec<DVec3> {
    (0..rays.width * rays.height)
        .into_par_iter()
        .map(|index| {
            let (origin, dir) = rays.ray(index % rays.width, index / rays.width);
            // t runs from the near plane (0) to the far plane (1), as on the GPU.
            match caster.nearest(origin.as_vec3(), dir.as_vec3(), 1.0) {
                None => background,
                Some(hit) => {
                    let i = hit.triangle as usize;
                    if patches[i].normal.dot(dir) < 0.0 {
                        radiance[i]
                    } else {
                        DVec3::ZERO
                    }
                }
            }
        })
        .collect()
}

/// How the solution's one value per patch is shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum RadianceDisplay {
    /// Each patch in its own `B`: the solution as solved.
    #[default]
    Flat,
    /// Each corner the area-weighted mean of the patches around it that
    /// face the same way, interpolated across the patch.
    Smooth,
}

/// The corners to draw `radiance` (one per patch) on `patches`.
pub fn radiance_vertices(
    patches: &[Patch],
    radiance: &[DVec3],
    display: RadianceDisplay,
) -> Vec<RadianceVertex> {
    let vertex = |position: DVec3, b: DVec3| RadianceVertex {
        position: position.as_vec3().to_array(),
        radiance: b.as_vec3().to_array(),
    };
    match display {
        RadianceDisplay::Flat => patches
            .iter()
            .zip(radiance)
            .flat_map(|(p, &b)| p.corners.map(|c| vertex(c, b)))
            .collect(),
        RadianceDisplay::Smooth => {
            let size = patches
                .iter()
                .flat_map(|p| p.corners)
                .fold(0.0f64, |m, c| m.max(c.abs().max_element()))
                .max(f64::MIN_POSITIVE);
            // Corners meet where they agree to a millionth of the scene;
            // the normal keeps a wall's light off the floor it stands on.
            let key = |p: &Patch, c: DVec3| {
                let q = |v: DVec3, scale: f64| (v * scale).round().as_i64vec3().to_array();
                (q(c, 1e6 / size), q(p.normal, 1e3))
            };
            let mut sums: HashMap<_, (DVec3, f64)> = HashMap::new();
            for (p, &b) in patches.iter().zip(radiance) {
                for c in p.corners {
                    let sum = sums.entry(key(p, c)).or_default();
                    sum.0 += b * p.area;
                    sum.1 += p.area;
                }
            }
            patches
                .iter()
                .flat_map(|p| {
                    p.corners.map(|c| {
                        let (sum, area) = sums[&key(p, c)];
                        vertex(c, sum / area.max(f64::MIN_POSITIVE))
                    })
                })
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_stratified_inside_the_triangle() {
        for levels in 0..3 {
            let points = stratified_points(levels);
            assert_eq!(points.len(), 4usize.pow(levels));
            for w in &points {
                assert!(w.iter().all(|&x| x > 0.0) && (w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn a_polygon_over_the_whole_hemisphere_has_form_factor_one() {
        // A huge square far above: nearly the whole hemisphere.
        let q = [
            Vec3A::new(-1e4, 1.0, -1e4),
            Vec3A::new(1e4, 1.0, -1e4),
            Vec3A::new(1e4, 1.0, 1e4),
            Vec3A::new(-1e4, 1.0, 1e4),
        ];
        let f = point_to_polygon(Vec3A::ZERO, Vec3A::Y, &q);
        assert!((f - 1.0).abs() < 1e-3, "{f}");
    }

    #[test]
    fn subdivision_keeps_area_and_winding() {
        let surface = Surface {
            corners: [DVec3::ZERO, DVec3::X * 2.0, DVec3::Z * -2.0],
            reflectance: DVec3::splat(0.5),
            emission: DVec3::ZERO,
            object: 0,
        };
        let patches = patches(std::slice::from_ref(&surface), 0.1).expect("patches");
        let total: f64 = patches.iter().map(|p| p.area).sum();
        assert!((total - 2.0).abs() < 1e-12);
        assert!(
            patches
                .iter()
                .all(|p| p.area <= 0.1 && p.normal.dot(DVec3::Y) > 0.999)
        );
        assert!(matches!(
            super::patches(&[surface], 0.0),
            Err(RadiosityError::PatchArea(_))
        ));
    }
}
