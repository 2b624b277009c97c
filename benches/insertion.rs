//! Worst-case insertion cost: how long one insertion holds the write lock.
//!
//! `cargo bench --bench insertion`. Near-coincident records (10⁴ within 1.2·10⁻⁶ of one point)
//! inserted with decreasing R, so every insertion lowers the R of every record already
//! cached (neighbor clamping's worst case); the point (5, 5, 5) is a corner of the octree's
//! grid, so every record is referenced from 8 nodes at its level (the octree's worst case).
//! The insertions run single-threaded, so the time of one `insert` call is the time it holds
//! the write lock. Printed first: a table of the slowest and the median insertion while the
//! cache fills, per slice of 1000 records; then criterion measures one more such insertion
//! into the filled cache (`insert/worst-case`; each iteration adds a record).
//!
//! A second scenario (issue 25): 10⁴ records clustered within 10⁻⁵ of one point but not
//! near-coincident (the new record's footprint is only a few times the cluster), R falling
//! linearly from 5 to 10⁻⁴ (`World { min: 1e-4, max: 0.8 }`), so again every insertion lowers
//! the R of every record cached. `IC_CLUSTER_RECORDS=n` runs it with n records instead.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use irradiance_cache::config::SpacingLimits;
use irradiance_cache::glam::Vec3;
use irradiance_cache::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint};

const RECORDS: usize = 10_000;

fn cache() -> IrradianceCache {
    cache_with(0.001, 0.5)
}

fn cache_with(min: f32, max: f32) -> IrradianceCache {
    IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
        .limits(SpacingLimits::World { min, max })
        .build()
        .unwrap()
}

/// Record `i` of `n` of the cluster scenario: a pseudo-random point within 10⁻⁵ of
/// (5, 5, 5), R falling linearly from 5 to 10⁻⁴.
fn clustered(i: usize, n: usize) -> (QueryPoint, HemisphereEstimate) {
    // A Weyl sequence per axis: deterministic, spread over the cube [0, 10⁻⁵)³.
    let frac = |a: f64| ((i as f64 + 1.0) * a).fract() as f32;
    let jitter = Vec3::new(frac(0.754_877_666), frac(0.569_840_291), frac(0.362_436_9)) * 1e-5;
    let point = QueryPoint::new(Vec3::splat(5.0) + jitter, Vec3::Z);
    let t = i as f32 / (n.max(2) - 1) as f32;
    let r = 5.0 - (5.0 - 1e-4) * t;
    (point, HemisphereEstimate::uniform(Vec3::ONE, r))
}

/// The cluster scenario: the slowest and the median insertion, the minimum over `runs` runs.
fn bench_cluster(runs: usize) {
    let n = std::env::var("IC_CLUSTER_RECORDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(RECORDS);
    let mut best = vec![Duration::MAX; n];
    let mut reclamps = 0;
    for _ in 0..runs {
        let cache = cache_with(1e-4, 0.8);
        for (i, slot) in best.iter_mut().enumerate() {
            let (point, estimate) = clustered(i, n);
            let start = Instant::now();
            cache.insert(black_box(&point), &estimate).unwrap();
            *slot = (*slot).min(start.elapsed());
        }
        reclamps = cache.stats().reclamps;
    }
    let worst = best.iter().max().unwrap();
    println!(
        "clustered within 1e-5, R from 5 to 1e-4: worst single insertion among {n} records \
         {:.1} µs, median {:.1} µs (min over {runs} runs); re-clamps per run {reclamps}",
        micros(*worst),
        micros(median(&mut best.clone()))
    );
}

/// Record `i`: within 1.2·10⁻⁶ (a few f32 ulps) of (5, 5, 5), R falling from 2 to 0.1.
fn insertion(i: usize) -> (QueryPoint, HemisphereEstimate) {
    let jitter = Vec3::new((i % 3) as f32, (i % 2) as f32, (i / 2 % 2) as f32) * 4.8e-7;
    let point = QueryPoint::new(Vec3::splat(5.0) + jitter, Vec3::Z);
    let r = 2.0 - 1.9 * i as f32 / RECORDS as f32;
    (point, HemisphereEstimate::uniform(Vec3::ONE, r))
}

fn median(times: &mut [Duration]) -> Duration {
    times.sort_unstable();
    times[times.len() / 2]
}

/// Fills a cache with the [`RECORDS`] insertions, timing each one.
fn fill() -> (IrradianceCache, Vec<Duration>) {
    let cache = cache();
    let mut times = Vec::with_capacity(RECORDS);
    for i in 0..RECORDS {
        let (point, estimate) = insertion(i);
        let start = Instant::now();
        cache.insert(black_box(&point), &estimate).unwrap();
        times.push(start.elapsed());
    }
    (cache, times)
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

fn bench_insertion(c: &mut Criterion) {
    // Insertion i does the same work in every run (the cache is deterministic), so the minimum
    // over runs is its cost without the scheduler's preemptions, which on a shared machine add
    // whole time slices (≈ 4 ms) to a few insertions of every run.
    const RUNS: usize = 3;
    let mut runs: Vec<Vec<Duration>> = Vec::with_capacity(RUNS);
    let mut cache = None;
    for _ in 0..RUNS {
        let (filled, times) = fill();
        runs.push(times);
        cache = Some(filled);
    }
    let cache = cache.unwrap();
    bench_cluster(RUNS);
    let best: Vec<Duration> = (0..RECORDS)
        .map(|i| runs.iter().map(|t| t[i]).min().unwrap())
        .collect();
    println!(
        "insertions of near-coincident records with decreasing R (single thread, {RUNS} runs)"
    );
    println!("| records | slowest (min over runs) | median (min over runs) | slowest in any run |");
    println!("|---:|---:|---:|---:|");
    for slice in 0..RECORDS / 1000 {
        let range = slice * 1000..(slice + 1) * 1000;
        let mut chunk = best[range.clone()].to_vec();
        let worst = *chunk.iter().max().unwrap();
        let raw = runs.iter().flat_map(|t| &t[range.clone()]).max().unwrap();
        println!(
            "| {}–{} | {:.1} µs | {:.1} µs | {:.1} µs |",
            range.start,
            range.end,
            micros(worst),
            micros(median(&mut chunk)),
            micros(*raw)
        );
    }
    let worst = best.iter().max().unwrap();
    let raw = runs.iter().flatten().max().unwrap();
    println!(
        "worst write-lock hold over {RECORDS} insertions: {:.1} µs (min over {RUNS} runs), {:.1} µs \
         in any run; re-clamps per run {}",
        micros(*worst),
        micros(*raw),
        cache.stats().reclamps
    );

    // One more worst-case insertion into the filled cache: an even smaller R.
    let mut k = 0_u32;
    let mut extra = Vec::new();
    c.bench_function("insert/worst-case", |b| {
        b.iter(|| {
            k += 1;
            let (point, _) = insertion(k as usize);
            let estimate = HemisphereEstimate::uniform(Vec3::ONE, 0.1 - 1e-6 * k as f32);
            let start = Instant::now();
            let id = cache.insert(black_box(&point), &estimate).unwrap();
            extra.push(start.elapsed());
            id
        })
    });
    if !extra.is_empty() {
        let worst = *extra.iter().max().unwrap();
        println!(
            "criterion phase: {} insertions into {}+ records, slowest {:.1} µs, median {:.1} µs",
            extra.len(),
            RECORDS,
            micros(worst),
            micros(median(&mut extra))
        );
    }
}

criterion_group! {
    name = benches;
    // Few iterations: each one adds a record, the cache should stay near 10⁴.
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(1));
    targets = bench_insertion
}
criterion_main!(benches);
