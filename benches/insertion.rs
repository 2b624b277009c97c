//! Worst-case insertion cost: how long one insertion holds the write lock.
//!
//! `cargo bench --bench insertion`. Near-coincident records (10⁴ within 1.2·10⁻⁶ of one point)
//! inserted with decreasing R, so every insertion lowers the R of every record already
//! cached (neighbor clamping's worst case). The insertions run single-threaded, so the time
//! of one `insert` call is the time it holds the write lock. Printed first: a table of the
//! slowest and the median insertion while the cache fills, per slice of 1000 records; then
//! criterion measures one more such insertion into the filled cache (`insert/worst-case`).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use irradiance_cache::glam::Vec3;
use irradiance_cache::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint, SpacingLimits};

const RECORDS: usize = 10_000;

fn cache() -> IrradianceCache {
    IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
        .limits(SpacingLimits::World {
            min: 0.001,
            max: 0.5,
        })
        .build()
        .unwrap()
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

fn bench_insertion(c: &mut Criterion) {
    let cache = cache();
    let mut times = Vec::with_capacity(RECORDS);
    for i in 0..RECORDS {
        let (point, estimate) = insertion(i);
        let start = Instant::now();
        cache.insert(&point, &estimate).unwrap();
        times.push(start.elapsed());
    }
    println!("insertions of near-coincident records with decreasing R (single thread)");
    println!("| records | slowest insertion | median insertion |");
    println!("|---:|---:|---:|");
    for (slice, chunk) in times.chunks(1000).enumerate() {
        let worst = chunk.iter().max().unwrap();
        let mut sorted = chunk.to_vec();
        println!(
            "| {}–{} | {:.1} µs | {:.1} µs |",
            slice * 1000,
            slice * 1000 + chunk.len(),
            worst.as_secs_f64() * 1e6,
            median(&mut sorted).as_secs_f64() * 1e6
        );
    }
    let worst = times.iter().max().unwrap();
    println!(
        "worst write-lock hold over {RECORDS} insertions: {:.1} µs; re-clamps {}",
        worst.as_secs_f64() * 1e6,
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
            worst.as_secs_f64() * 1e6,
            median(&mut extra).as_secs_f64() * 1e6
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
