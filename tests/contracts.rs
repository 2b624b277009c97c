//! Regression tests for issue 25: contracts the docs made and the code did not keep, tested
//! through the public API only — hostile ray casters, clustered records, panicking
//! callbacks, the statistics — and a property test over every configuration the builder
//! accepts.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicU64, Ordering};

use common::check_invariants;
use irradiance_cache::config::{SpacingLimits, WeightFunction, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::persist;
use irradiance_cache::record::Record;
use irradiance_cache::sampler::{SampleRay, SampleResult};
use irradiance_cache::{
    Aabb, CacheError, CacheMode, EstimateError, HemisphereEstimate, IrradianceCache, Outcome,
    QueryPoint, StratifiedParams, StratifiedSampler,
};
use proptest::prelude::*;

fn bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::splat(10.0))
}

fn cache() -> IrradianceCache {
    IrradianceCache::builder(bounds())
        .limits(SpacingLimits::World {
            min: 0.01,
            max: 5.0,
        })
        .build()
        .unwrap()
}

fn point() -> QueryPoint {
    QueryPoint::new(Vec3::splat(5.0), Vec3::Z)
}

fn sampler(
    caster: impl Fn(&SampleRay) -> SampleResult,
) -> StratifiedSampler<impl Fn(&SampleRay) -> SampleResult> {
    StratifiedSampler::new(caster, StratifiedParams::default()).unwrap()
}

// Defect 1: a caster returning NaN or ±∞ radiance on every ray made a silent black record.
#[test]
fn a_caster_without_a_finite_ray_is_refused_and_counted() {
    let bad = [
        [f32::NAN; 3],
        [f32::INFINITY; 3],
        [f32::NEG_INFINITY; 3],
        [1.0, f32::NAN, 1.0],
    ];
    for radiance in bad {
        let cache = cache();
        let mut s = sampler(move |_: &SampleRay| SampleResult::hit(1.0, radiance));
        let got = cache.get_or_insert_with(&point(), &mut s);
        assert!(
            matches!(got, Err(CacheError::Estimate(EstimateError::NoValidRays))),
            "{radiance:?}: {got:?}"
        );
        let stats = cache.stats();
        assert_eq!(cache.len(), 0);
        assert_eq!(
            (stats.rejected_estimates, stats.sanitised_estimates),
            (1, 0)
        );
    }
}

// Defect 1: rays with non-finite radiance are dropped (the others stand in for them), not
// read as black, and the estimate is counted as sanitised.
#[test]
fn non_finite_rays_are_dropped_not_black() {
    let cache = cache();
    let mut s = sampler(|ray: &SampleRay| {
        let radiance = if ray.direction.x > 0.0 { f32::NAN } else { 1.0 };
        SampleResult::hit(2.0, [radiance; 3])
    });
    let got = cache.get_or_insert_with(&point(), &mut s).unwrap();
    assert!(matches!(got, Outcome::Inserted { .. }), "{got:?}");
    // Radiance 1 on every kept ray: E = π, not the π/2 of black rays.
    let e = cache.records()[0].irradiance;
    assert!(
        (e - Vec3::splat(std::f32::consts::PI)).abs().max_element() < 1e-4,
        "{e:?}"
    );
    let stats = cache.stats();
    assert_eq!(
        (stats.sanitised_estimates, stats.rejected_estimates),
        (1, 0)
    );
}

// The NaN-distance decision: a NaN distance is a ray the caster could not trace. It is
// dropped like a non-finite radiance, never read as escaped (which gave R' = Rmax, the
// record that spreads farthest).
#[test]
fn nan_distances_are_dropped_rays_not_escaped_ones() {
    let cache = cache();
    let mut all = sampler(|_: &SampleRay| SampleResult::hit(f32::NAN, [1.0; 3]));
    let got = cache.get_or_insert_with(&point(), &mut all);
    assert!(
        matches!(got, Err(CacheError::Estimate(EstimateError::NoValidRays))),
        "{got:?}"
    );
    assert_eq!(cache.len(), 0);
    // Half the rays untraceable, the others hit at 0.5: the harmonic mean of the traced
    // rays, 0.5 (read as escaped, they made it 1.0).
    let mut half = sampler(|ray: &SampleRay| {
        let distance = if ray.direction.y > 0.0 { f32::NAN } else { 0.5 };
        SampleResult::hit(distance, [1.0; 3])
    });
    cache.get_or_insert_with(&point(), &mut half).unwrap();
    let r = cache.records()[0];
    assert!((r.radius_unclamped - 0.5).abs() < 1e-4, "{r:?}");
    let stats = cache.stats();
    assert_eq!(
        (stats.rejected_estimates, stats.sanitised_estimates),
        (1, 1)
    );
}

/// The default weighting, counting calls of `support_radius` and panicking at the call
/// numbered `panic_at` (0: never).
#[derive(Default)]
struct Hostile {
    inner: Weighting,
    calls: AtomicU64,
    panic_at: AtomicU64,
}

impl Hostile {
    fn arm(&self, calls_from_now: u64) {
        let now = self.calls.load(Ordering::Relaxed);
        self.panic_at.store(now + calls_from_now, Ordering::Relaxed);
    }

    fn disarm(&self) {
        self.panic_at.store(0, Ordering::Relaxed);
    }
}

impl WeightFunction for Hostile {
    fn weight(&self, record: &Record, point: &QueryPoint, accuracy: f32) -> f32 {
        self.inner.weight(record, point, accuracy)
    }

    fn support_radius(&self, record: &Record, accuracy: f32) -> f32 {
        let call = self.calls.fetch_add(1, Ordering::Relaxed) + 1;
        if call == self.panic_at.load(Ordering::Relaxed) {
            panic!("support_radius: call {call}");
        }
        self.inner.support_radius(record, accuracy)
    }
}

fn hostile_cache() -> IrradianceCache<Hostile> {
    IrradianceCache::builder(bounds())
        .weighting(Hostile::default())
        .limits(SpacingLimits::World {
            min: 1e-4,
            max: 0.8,
        })
        .build()
        .unwrap()
}

/// Insertion `i` of `n` into a cluster within 10⁻⁵ of (5, 5, 5), R falling from 5 to 10⁻⁴
/// (so every insertion lowers the R of every record cached).
fn clustered(i: usize, n: usize) -> (QueryPoint, HemisphereEstimate) {
    let frac = |a: f64| ((i as f64 + 1.0) * a).fract() as f32;
    let jitter = Vec3::new(frac(0.754_877_666), frac(0.569_840_291), frac(0.362_436_9)) * 1e-5;
    let r = 5.0 - (5.0 - 1e-4) * i as f32 / (n - 1) as f32;
    (
        QueryPoint::new(Vec3::splat(5.0) + jitter, Vec3::Z),
        HemisphereEstimate::uniform(Vec3::ONE, r),
    )
}

// Defect 5: an insertion into n clustered records lowered all of them and queried the
// neighbours of each, n² work. The weight function is called a bounded number of times per
// record the insertion looks at (work counted, not timed).
#[test]
fn inserting_into_a_cluster_is_linear_in_the_cluster() {
    let cache = hostile_cache();
    let n = 400;
    let mut worst = 0.0_f64;
    for i in 0..n {
        let (q, e) = clustered(i, n);
        let before = cache.config().weighting.calls.load(Ordering::Relaxed);
        cache.insert(&q, &e).unwrap();
        let calls = cache.config().weighting.calls.load(Ordering::Relaxed) - before;
        worst = worst.max(calls as f64 / (i + 1) as f64);
    }
    // Every insertion lowers every record: all of them re-clamped, each once.
    assert_eq!(cache.stats().reclamps, (n * (n - 1) / 2) as u64);
    assert!(worst <= 8.0, "{worst} weight calls per record cached");
    check_invariants(&cache.records(), cache.config().accuracy).unwrap();
}

/// Panics at the first, second, … weight call of `insert`, and checks after each panic that
/// the cache is exactly as before. Returns how many panics it checked: at the first call
/// that does not panic the insertion went through.
fn panic_at_every_call(cache: &IrradianceCache<Hostile>, insert: impl Fn()) -> u64 {
    let before = (cache.records(), cache.stats());
    for k in 1.. {
        cache.config().weighting.arm(k);
        let result = catch_unwind(AssertUnwindSafe(&insert));
        cache.config().weighting.disarm();
        if result.is_ok() {
            return k - 1;
        }
        assert_eq!(cache.records(), before.0, "panic at call {k}");
        assert_eq!(cache.stats(), before.1, "panic at call {k}");
    }
    unreachable!()
}

// Defect 6: a panic in a custom `support_radius` during neighbor clamping left the cache
// half-updated (len 51, 50 inserts counted, pairs breaking the triangle inequality).
#[test]
fn a_panicking_weight_leaves_the_cache_unchanged() {
    let cache = hostile_cache();
    let n = 50;
    for i in 0..n {
        let (q, e) = clustered(i, n + 1);
        cache.insert(&q, &e).unwrap();
    }
    let (q, e) = clustered(n, n + 1);
    let panics = panic_at_every_call(&cache, || {
        cache.insert(&q, &e).unwrap();
    });
    // Every call of the insertion's clamping: ≥ 2 per record it lowers.
    assert!(panics > 2 * n as u64, "{panics}");
    // Still usable: the last attempt went through and kept every invariant.
    assert_eq!(cache.len(), n + 1);
    assert_eq!(cache.stats().reclamps, (n * (n + 1) / 2) as u64);
    assert_eq!(cache.stats().inserts, (n + 1) as u64);
    check_invariants(&cache.records(), cache.config().accuracy).unwrap();
}

// Defect 6, for the ray caster and for `fill_wave` (its sampler factory, its samplers and
// the weight function of its insertions).
#[test]
fn panicking_casters_and_wave_callbacks_leave_the_cache_consistent() {
    let cache = hostile_cache();
    for i in 0..20 {
        let (q, e) = clustered(i, 40);
        cache.insert(&q, &e).unwrap();
    }
    let before = (cache.records(), cache.stats().inserts);
    let far = QueryPoint::new(Vec3::new(2.0, 2.0, 2.0), Vec3::Z);
    let rays = AtomicU64::new(0);
    let mut s = sampler(|_: &SampleRay| {
        assert!(rays.fetch_add(1, Ordering::Relaxed) < 10, "caster panics");
        SampleResult::hit(1.0, [1.0; 3])
    });
    assert!(catch_unwind(AssertUnwindSafe(|| cache.get_or_insert_with(&far, &mut s))).is_err());
    assert_eq!((cache.records(), cache.stats().inserts), before);

    let queries: Vec<QueryPoint> = (0..8)
        .map(|i| QueryPoint::new(Vec3::new(1.0 + i as f32, 3.0, 3.0), Vec3::Z))
        .collect();
    let uniform = |_: &QueryPoint| HemisphereEstimate::uniform(Vec3::ONE, 0.5);
    let factory = || -> fn(&QueryPoint) -> HemisphereEstimate { panic!("factory panics") };
    assert!(catch_unwind(AssertUnwindSafe(|| cache.fill_wave(&queries, factory))).is_err());
    assert_eq!((cache.records(), cache.stats().inserts), before);
    let picky = || {
        |q: &QueryPoint| {
            assert!(q.position.x < 5.0, "sampler panics");
            HemisphereEstimate::uniform(Vec3::ONE, 0.5)
        }
    };
    assert!(catch_unwind(AssertUnwindSafe(|| cache.fill_wave(&queries, picky))).is_err());
    assert_eq!((cache.records(), cache.stats().inserts), before);

    // The weight panics while the wave inserts: the records inserted before the panic stay,
    // each whole, and are counted.
    cache.config().weighting.arm(8);
    assert!(catch_unwind(AssertUnwindSafe(|| cache.fill_wave(&queries, || uniform))).is_err());
    cache.config().weighting.disarm();
    assert!((21..28).contains(&cache.len()), "{}", cache.len());
    assert_eq!(cache.stats().inserts, cache.len() as u64);
    assert_eq!(cache.records()[..20], before.0[..]);
    check_invariants(&cache.records(), cache.config().accuracy).unwrap();
    for result in cache.fill_wave(&queries, || uniform) {
        result.unwrap();
    }
    check_invariants(&cache.records(), cache.config().accuracy).unwrap();
}

// `CacheStats::lookups` counts every lookup: `lookup`, `lookup_with_accuracy`,
// `get_or_insert_with` and the queries of `fill_wave` (the docs named only two of them).
#[test]
fn every_kind_of_lookup_is_counted() {
    let cache = cache();
    let q = point();
    let mut uniform = |_: &QueryPoint| HemisphereEstimate::uniform(Vec3::ONE, 1.0);
    cache.get_or_insert_with(&q, &mut uniform).unwrap();
    cache.lookup(&q).unwrap();
    cache.lookup_with_accuracy(&q, 0.1).unwrap();
    cache.fill_wave(&[q, q], || uniform);
    let stats = cache.stats();
    assert_eq!(stats.lookups, 5);
    assert_eq!(stats.lookups, stats.hits + stats.misses);
    assert_eq!((stats.hits, stats.misses), (4, 1));
}

// ---------------------------------------------------------------------------------------
// Every configuration the builder accepts, from 10⁻³⁰ to 10³⁰.

fn log_uniform() -> impl Strategy<Value = f32> {
    (-30.0f32..30.0).prop_map(|e| 10f32.powf(e))
}

#[derive(Clone, Copy, Debug)]
struct Setup {
    center: f32,
    half: f32,
    accuracy: f32,
    multiplier: f32,
    limits: (f32, f32, bool),
}

impl Setup {
    fn build(&self) -> Option<IrradianceCache> {
        let (min, max, pixels) = self.limits;
        let limits = if pixels {
            SpacingLimits::Pixels { min, max }
        } else {
            SpacingLimits::World { min, max }
        };
        IrradianceCache::builder(Aabb::cube(Vec3::splat(self.center), self.half))
            .accuracy(self.accuracy)
            .second_pass_multiplier(self.multiplier)
            .limits(limits)
            .build()
            .ok()
    }
}

fn setup() -> impl Strategy<Value = Setup> {
    (
        prop_oneof![Just(0.0f32), log_uniform(), log_uniform().prop_map(|x| -x)],
        log_uniform(),
        log_uniform(),
        prop_oneof![Just(1.0f32), 1.0f32..4.0, log_uniform()],
        (log_uniform(), log_uniform(), any::<bool>()),
    )
        .prop_map(|(center, half, accuracy, multiplier, limits)| Setup {
            center,
            half,
            accuracy,
            multiplier,
            limits,
        })
}

/// Insertions inside the bounds: an offset in half-sizes, a pixel size, E, a distance.
fn inserts() -> impl Strategy<Value = Vec<(Vec3, f32, f32, f32)>> {
    proptest::collection::vec(
        (
            (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
            log_uniform(),
            log_uniform(),
            prop_oneof![log_uniform(), Just(f32::INFINITY), Just(0.0)],
        ),
        1..6,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Any accepted configuration makes only records that validate; the cache saves, loads
    /// into a cache of the same configuration, and answers lookups at its own accuracy in
    /// every mode with finite values.
    #[test]
    fn every_accepted_configuration_saves_loads_and_looks_up(
        setup in setup(),
        inserts in inserts(),
    ) {
        let Some(cache) = setup.build() else { return Ok(()) };
        let center = Vec3::splat(setup.center);
        let mut queries = Vec::new();
        for &(offset, pixel, e, distance) in &inserts {
            let p = (center + offset * setup.half).clamp(
                cache.scene_bounds().min,
                cache.scene_bounds().max,
            );
            let q = QueryPoint::new(p, Vec3::Z).with_pixel_size(pixel);
            let estimate = HemisphereEstimate::uniform(Vec3::splat(e), distance);
            prop_assert!(cache.insert(&q, &estimate).is_ok());
            queries.push(q);
        }
        for r in cache.records() {
            prop_assert!(r.validate().is_ok(), "{:?}", r);
        }
        let mut bytes = Vec::new();
        persist::write_to(&cache, &mut bytes, 0).unwrap();
        let file = persist::read_from(bytes.as_slice()).unwrap();
        let loaded = setup.build().unwrap();
        file.insert_into(&loaded, 0).unwrap();
        prop_assert_eq!(loaded.len(), cache.len());
        for mode in [CacheMode::Fill, CacheMode::InterpolateAndFill, CacheMode::InterpolateAndSample] {
            let accuracy = loaded.lookup_accuracy(mode);
            for q in &queries {
                let found = loaded.lookup_with_accuracy(q, accuracy).unwrap();
                if let Some(i) = found {
                    prop_assert!(i.irradiance.is_finite() && i.weight_sum.is_finite());
                }
                loaded.set_mode(mode);
                let _ = loaded.lookup(q).unwrap();
            }
        }
    }
}
