//! Many threads inserting and querying at once: no deadlock, and every invariant holds after.

use std::sync::mpsc;
use std::time::Duration;

use irradiance_cache::config::SpacingLimits;
use irradiance_cache::glam::Vec3;
use irradiance_cache::record::Record;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{Aabb, CacheMode, HemisphereEstimate, IrradianceCache, QueryPoint};

const ROOM: f32 = 10.0;

/// A point on one of the six walls of a 10-unit room.
fn wall_point(rng: &mut Pcg32) -> QueryPoint {
    let (u, v) = (rng.next_f32() * ROOM, rng.next_f32() * ROOM);
    let (p, n) = match rng.next_u32() % 6 {
        0 => (Vec3::new(u, v, 0.0), Vec3::Z),
        1 => (Vec3::new(u, v, ROOM), -Vec3::Z),
        2 => (Vec3::new(u, 0.0, v), Vec3::Y),
        3 => (Vec3::new(u, ROOM, v), -Vec3::Y),
        4 => (Vec3::new(0.0, u, v), Vec3::X),
        _ => (Vec3::new(ROOM, u, v), -Vec3::X),
    };
    QueryPoint::new(p, n).with_pixel_size(0.01)
}

/// A deterministic stand-in for hemisphere sampling: a ray length that jumps from point to
/// point (one point in twenty sees a small occluder nearby), so neighbor clamping has plenty
/// to do, a smoothly varying irradiance, and a small gradient towards the room's centre.
fn estimate(p: &QueryPoint) -> HemisphereEstimate {
    let q = p.position;
    let bits = q.to_array().map(f32::to_bits);
    let mut rng = Pcg32::new(
        u64::from(bits[0]) << 32 | u64::from(bits[1]),
        u64::from(bits[2]),
    );
    let distance = if rng.next_u32() % 20 == 0 {
        0.02 + 0.1 * rng.next_f32()
    } else {
        0.5 + 3.0 * rng.next_f32()
    };
    let e = Vec3::new(1.0, 0.8, 0.6) * (1.0 + 0.05 * q.x);
    let mut estimate = HemisphereEstimate::uniform(e, distance);
    estimate.translational_gradient = [(Vec3::splat(ROOM / 2.0) - q) * 0.01; 3];
    estimate.minimum_distance = 0.5 * distance;
    estimate
}

fn cache() -> IrradianceCache {
    IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(ROOM)))
        .limits(SpacingLimits::World {
            min: 0.004,
            max: 0.1,
        })
        .accuracy(0.3)
        .build()
        .unwrap()
}

/// Every overlapping pair (‖pⱼ − pₖ‖ < a·R'ⱼ + a·R'ₖ, the test neighbor clamping uses)
/// satisfies the neighbor-clamping inequality (up to f32 rounding, 2⁻²⁰), every record its
/// clamp.
fn check_invariants(records: &[Record], accuracy: f32) {
    for r in records {
        assert_eq!(
            r.radius,
            r.radius_unclamped.clamp(r.radius_min, r.radius_max)
        );
    }
    for r in records {
        for k in records {
            let d = r.position.distance(k.position);
            let overlapping = d < accuracy * r.radius + accuracy * k.radius;
            assert!(
                !overlapping
                    || r.radius_unclamped <= (k.radius_unclamped + d) * (1.0 + 1.0 / 1_048_576.0),
                "R = {} > {} + {d}",
                r.radius_unclamped,
                k.radius_unclamped
            );
        }
    }
}

#[test]
fn a_million_concurrent_operations_keep_every_invariant() {
    let threads = 4;
    let per_thread = 250_000;
    let cache = std::sync::Arc::new(cache());
    let (done, finished) = mpsc::channel();
    let worker = {
        let cache = cache.clone();
        std::thread::spawn(move || {
            std::thread::scope(|s| {
                for t in 0..threads {
                    let cache = &cache;
                    s.spawn(move || {
                        let mut rng = Pcg32::new(42, t);
                        let mut sampler = |p: &QueryPoint| estimate(p);
                        for i in 0..per_thread {
                            let q = wall_point(&mut rng);
                            match i % 50 {
                                // Mostly what a renderer does: look up, sample on a miss.
                                0..=47 => {
                                    let e = cache.get_or_insert_with(&q, &mut sampler).unwrap();
                                    assert!(e.irradiance().is_finite());
                                }
                                48 => {
                                    if let Some(hit) = cache.lookup(&q).unwrap() {
                                        assert!(hit.irradiance.is_finite());
                                    }
                                }
                                // Forced inserts: overlapping (sometimes coincident) records.
                                _ => {
                                    cache.insert(&q, &estimate(&q)).unwrap();
                                }
                            }
                        }
                    });
                }
            });
            done.send(()).unwrap();
        })
    };
    // A deadlock shows up as a timeout, not as a hung test run.
    finished
        .recv_timeout(Duration::from_secs(600))
        .expect("the workers did not finish within 10 minutes: deadlock?");
    worker.join().unwrap();
    let stats = cache.stats();
    assert_eq!(stats.lookups, threads * per_thread * 49 / 50);
    assert_eq!(stats.hits + stats.misses, stats.lookups);
    assert_eq!(stats.records, stats.inserts);
    assert!(stats.reclamps > 0 && stats.neighbor_clamps > 0, "{stats:?}");
    eprintln!("{stats:?}");
    check_invariants(&cache.records(), cache.config().accuracy);
}

#[test]
fn waves_build_the_same_cache_with_one_or_two_threads() {
    let build = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let cache = cache();
            let mut rng = Pcg32::new(7, 7);
            let queries: Vec<QueryPoint> = (0..20_000).map(|_| wall_point(&mut rng)).collect();
            let mut answers = Vec::new();
            for wave in queries.chunks(256) {
                let outcomes = cache.fill_wave(wave, || |p: &QueryPoint| estimate(p));
                answers.extend(outcomes.into_iter().map(|o| o.unwrap().irradiance()));
            }
            cache.set_mode(CacheMode::InterpolateAndSample);
            (cache.records(), answers)
        })
    };
    let (records_1, answers_1) = build(1);
    let (records_2, answers_2) = build(2);
    assert!(records_1.len() > 100);
    // Bit for bit.
    let bits = |v: &[Vec3]| {
        v.iter()
            .flat_map(|e| e.to_array().map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    // Debug prints the shortest round-trip form of every float, so equal strings mean equal
    // bits (including the sign of zero).
    assert_eq!(format!("{records_1:?}"), format!("{records_2:?}"));
    assert_eq!(bits(&answers_1), bits(&answers_2));
    check_invariants(&records_1, 0.3);
}
