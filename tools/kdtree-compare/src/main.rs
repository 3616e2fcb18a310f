//! shadelab's photon kd-tree (`shadelab::global::kdtree`) against kiddo's
//! (`KdTree` and `ImmutableKdTree`, f32, buckets of 32) on the queries
//! photon mapping makes: the k = 50 nearest photons within the estimate's
//! radius, at the points where a second map's photons landed (points on the
//! Cornell box's surfaces, as camera hits are). Single-threaded; every tree
//! must find the same neighbour distances.

use std::num::NonZero;
use std::time::Instant;

use glam::Vec3;
use kiddo::SquaredEuclidean;
use shadelab::global::kdtree::{KdTree, Nearest};
use shadelab::global::photon::{self, PhotonMaps};
use shadelab::jobs::Progress;

const K: usize = 50;

fn photons(seed: u64, count: u32) -> Vec<Vec3> {
    let (scene, meshes) = shadelab::bench::rays::cornell_box().expect("the Cornell box");
    let settings = photon::Settings {
        photons: count,
        seed,
        ..photon::Settings::default()
    };
    let maps = PhotonMaps::build(&scene, &meshes, 0.0, &settings, &Progress::default())
        .expect("maps")
        .expect("not cancelled");
    maps.global_positions().map(|(p, _)| p).collect()
}

/// Seconds per call of `f`, over enough calls to fill `min_seconds`.
fn timed<T>(min_seconds: f64, mut f: impl FnMut() -> T) -> (T, f64) {
    let started = Instant::now();
    let mut out = f();
    let mut calls = 1;
    while started.elapsed().as_secs_f64() < min_seconds {
        out = f();
        calls += 1;
    }
    (out, started.elapsed().as_secs_f64() / f64::from(calls))
}

fn main() {
    // Photon maps build on every thread; the trees on one.
    let quick = std::env::args().any(|a| a == "--quick");
    let count = if quick { 50_000 } else { 200_000 };
    let (stored, queries) = (photons(0, count), photons(1, count / 4));
    shadelab::bench::rays::on_threads(1, || compare(&stored, &queries)).expect("one thread");
}

fn compare(stored: &[Vec3], queries: &[Vec3]) {
    // The camera pass's radius on the box: 5 % of its diagonal.
    let r = 0.05 * (0.556f32 * 0.556 + 0.5488 * 0.5488 + 0.5592 * 0.5592).sqrt();
    let r2 = r * r;
    println!(
        "{} photons stored, {} queries, k = {K}, radius {r:.4} m, one thread\n",
        stored.len(),
        queries.len()
    );

    let entries = || {
        stored
            .iter()
            .enumerate()
            .map(|(i, &p)| (p, i as u32))
            .collect()
    };
    let (ours, ours_build) = timed(0.5, || KdTree::build(entries()));
    let (mutable, mutable_build) = timed(0.5, || {
        let mut tree: kiddo::KdTree<f32, 3> = kiddo::KdTree::with_capacity(stored.len());
        for (i, p) in stored.iter().enumerate() {
            tree.add(&p.to_array(), i as u64);
        }
        tree
    });
    let points: Vec<[f32; 3]> = stored.iter().map(|p| p.to_array()).collect();
    let (immutable, immutable_build) = timed(0.5, || {
        kiddo::ImmutableKdTree::<f32, 3>::new_from_slice(&points)
    });

    let k = NonZero::new(K).expect("k > 0");
    let mut near = Nearest::new();
    let (ours_d, ours_query) = timed(1.0, || {
        let mut sum = 0.0f64;
        for &q in queries {
            ours.nearest(q, K, r2, |_, _| true, &mut near);
            sum += near.found().iter().map(|f| f64::from(f.0)).sum::<f64>();
        }
        sum
    });
    // kiddo's two trees answer through one closure each: the sum of the
    // squared distances a query finds.
    let kiddo_sum = |found: Vec<kiddo::NearestNeighbour<f32, u64>>| {
        found.iter().map(|f| f64::from(f.distance)).sum::<f64>()
    };
    let over_queries = |query: &dyn Fn(&[f32; 3]) -> f64| {
        timed(1.0, || {
            queries.iter().map(|q| query(&q.to_array())).sum::<f64>()
        })
    };
    let (mutable_d, mutable_query) =
        over_queries(&|q| kiddo_sum(mutable.nearest_n_within::<SquaredEuclidean>(q, r2, k, false)));
    let (immutable_d, immutable_query) = over_queries(&|q| {
        kiddo_sum(immutable.nearest_n_within::<SquaredEuclidean>(q, r2, k, false))
    });
    // Neighbour sets compared by their distances, query by query.
    let mut differ = 0;
    for &q in queries {
        ours.nearest(q, K, r2, |_, _| true, &mut near);
        let mut a: Vec<f32> = near.found().iter().map(|f| f.0).collect();
        let mut b: Vec<f32> =
            (immutable.nearest_n_within::<SquaredEuclidean>(&q.to_array(), r2, k, true))
                .iter()
                .map(|f| f.distance)
                .collect();
        a.sort_by(f32::total_cmp);
        b.sort_by(f32::total_cmp);
        differ += usize::from(a != b);
    }
    let per_second = |s: f64| queries.len() as f64 / s / 1e6;
    println!("| tree | build | queries/s | sum of squared distances |");
    println!("| --- | --- | --- | --- |");
    for (name, build, query, d) in [
        ("shadelab::global::kdtree", ours_build, ours_query, ours_d),
        (
            "kiddo 5.3.3 KdTree",
            mutable_build,
            mutable_query,
            mutable_d,
        ),
        (
            "kiddo 5.3.3 ImmutableKdTree",
            immutable_build,
            immutable_query,
            immutable_d,
        ),
    ] {
        println!(
            "| {name} | {:.1} ms | {:.3} M | {d:.6} |",
            build * 1e3,
            per_second(query)
        );
    }
    println!("\nQueries whose neighbour distances differ from ours (ImmutableKdTree): {differ}");
}
