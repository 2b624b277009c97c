//! Bad input gets a typed error or a documented sanitisation: never a panic, never NaN or
//! infinity in an output.

mod common;

use common::surface_point;
use irradiance_cache::HemisphereSampler;
use irradiance_cache::config::SpacingLimits;
use irradiance_cache::glam::Vec3;
use irradiance_cache::{
    Aabb, CacheError, CacheMode, ConfigError, EstimateError, HemisphereEstimate, IrradianceCache,
    QueryError, QueryPoint,
};
use proptest::prelude::*;

/// A test double: returns the same estimate everywhere and counts its calls.
struct FixedSampler {
    estimate: HemisphereEstimate,
    calls: u64,
}

impl FixedSampler {
    fn new(estimate: HemisphereEstimate) -> Self {
        Self { estimate, calls: 0 }
    }
}

impl HemisphereSampler for FixedSampler {
    fn sample(&mut self, _point: &QueryPoint) -> HemisphereEstimate {
        self.calls += 1;
        self.estimate
    }
}

fn cache() -> IrradianceCache {
    IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
        .limits(SpacingLimits::World {
            min: 0.01,
            max: 0.2,
        })
        .build()
        .unwrap()
}

fn good_point() -> QueryPoint {
    QueryPoint::new(Vec3::splat(5.0), Vec3::Z)
}

#[test]
fn bad_queries_are_refused_before_sampling() {
    let cache = cache();
    let mut sampler = FixedSampler::new(HemisphereEstimate::uniform(Vec3::ONE, 1.0));
    for (position, normal, error) in [
        (
            Vec3::new(f32::NAN, 0.0, 0.0),
            Vec3::Z,
            QueryError::NonFinitePosition,
        ),
        (
            Vec3::new(0.0, f32::INFINITY, 0.0),
            Vec3::Z,
            QueryError::NonFinitePosition,
        ),
        (Vec3::ONE, Vec3::ZERO, QueryError::DegenerateNormal),
        (
            Vec3::ONE,
            Vec3::new(f32::NAN, 1.0, 0.0),
            QueryError::DegenerateNormal,
        ),
        (
            Vec3::ONE,
            Vec3::new(0.0, f32::NEG_INFINITY, 0.0),
            QueryError::DegenerateNormal,
        ),
    ] {
        let mut q = QueryPoint::new(position, Vec3::Z);
        q.normal = normal;
        assert_eq!(cache.lookup(&q), Err(error));
        assert_eq!(
            cache.get_or_insert_with(&q, &mut sampler),
            Err(CacheError::Query(error))
        );
        assert_eq!(
            cache.insert(&q, &sampler.estimate),
            Err(CacheError::Query(error))
        );
    }
    assert_eq!(sampler.calls, 0);
    assert!(cache.is_empty());
}

#[test]
fn invalid_estimates_are_refused_and_counted() {
    let cache = cache();
    let mut nan = HemisphereEstimate::uniform(Vec3::ONE, 1.0);
    nan.irradiance.y = f32::NAN;
    let mut inf = HemisphereEstimate::uniform(Vec3::ONE, 1.0);
    inf.irradiance.z = f32::INFINITY;
    let mut nan_distance = HemisphereEstimate::uniform(Vec3::ONE, 1.0);
    nan_distance.harmonic_mean_distance = f32::NAN;
    for (estimate, error) in [
        (nan, EstimateError::NonFiniteIrradiance),
        (inf, EstimateError::NonFiniteIrradiance),
        (nan_distance, EstimateError::NanDistance),
    ] {
        assert_eq!(
            cache.insert(&good_point(), &estimate),
            Err(CacheError::Estimate(error))
        );
        let mut sampler = FixedSampler::new(estimate);
        assert_eq!(
            cache.get_or_insert_with(&good_point(), &mut sampler),
            Err(CacheError::Estimate(error))
        );
    }
    assert!(cache.is_empty());
    assert_eq!(cache.stats().rejected_estimates, 6);
}

#[test]
fn sanitised_estimates_are_usable_and_counted() {
    let cache = cache();
    let mut e = HemisphereEstimate::uniform(Vec3::new(-1.0, 2.0, 3.0), -5.0);
    e.rotational_gradient[1] = Vec3::new(f32::NAN, 0.0, 0.0);
    e.translational_gradient[2] = Vec3::splat(f32::INFINITY);
    let id = cache.insert(&good_point(), &e).unwrap();
    let r = cache.records()[id.index()];
    assert_eq!(r.irradiance, Vec3::new(0.0, 2.0, 3.0));
    assert_eq!(r.rotational_gradient[1], Vec3::ZERO);
    assert_eq!(r.translational_gradient[2], Vec3::ZERO);
    // Negative distance → R = 0 → R' = Rmin, gradient scale 0.
    assert_eq!(r.radius_unclamped, 0.0);
    assert_eq!(r.radius, r.radius_min);
    assert_eq!(cache.stats().sanitised_estimates, 1);
    let hit = cache.lookup(&good_point()).unwrap().unwrap();
    assert_eq!(hit.irradiance, Vec3::new(0.0, 2.0, 3.0));
}

#[test]
fn escaped_rays_and_zero_distances_clamp_to_the_limits() {
    let cache = cache();
    let escaped = HemisphereEstimate::uniform(Vec3::ONE, f32::INFINITY);
    let corner = HemisphereEstimate::uniform(Vec3::ONE, 0.0);
    let a = cache.insert(&good_point(), &escaped).unwrap();
    let b = cache
        .insert(&QueryPoint::new(Vec3::new(1.0, 1.0, 0.0), Vec3::Z), &corner)
        .unwrap();
    let records = cache.records();
    assert_eq!(records[a.index()].radius, records[a.index()].radius_max);
    assert!((records[a.index()].radius - 2.0).abs() < 1e-6); // Rmax = 0.2 · 10
    assert_eq!(records[b.index()].radius, records[b.index()].radius_min);
    assert!((records[b.index()].radius - 0.1).abs() < 1e-6); // Rmin = 0.01 · 10
    assert!(records.iter().all(|r| r.radius.is_finite()));
}

#[test]
fn coincident_records_interpolate_finitely() {
    let cache = cache();
    for i in 0..10 {
        let e = HemisphereEstimate::uniform(Vec3::splat(i as f32), 1.0);
        cache.insert(&good_point(), &e).unwrap();
    }
    assert_eq!(cache.len(), 10);
    let hit = cache.lookup(&good_point()).unwrap().unwrap();
    assert_eq!(hit.records_used, 10);
    assert!((hit.irradiance.x - 4.5).abs() < 1e-5);
    assert!(hit.weight_sum.is_finite());
}

#[test]
fn bad_configurations_are_refused() {
    let bounds = Aabb::new(Vec3::ZERO, Vec3::ONE);
    let err = |b: irradiance_cache::CacheBuilder| b.build().err();
    assert!(matches!(
        err(IrradianceCache::builder(bounds).accuracy(f32::NAN)),
        Some(ConfigError::InvalidAccuracy(_))
    ));
    assert!(matches!(
        err(IrradianceCache::builder(bounds).accuracy(0.0)),
        Some(ConfigError::InvalidAccuracy(_))
    ));
    assert!(matches!(
        err(IrradianceCache::builder(bounds).second_pass_multiplier(0.5)),
        Some(ConfigError::InvalidMultiplier(_))
    ));
    assert!(matches!(
        err(IrradianceCache::builder(bounds).limits(SpacingLimits::World { min: 0.5, max: 0.1 })),
        Some(ConfigError::InvalidSpacingLimits { .. })
    ));
    assert!(matches!(
        err(
            IrradianceCache::builder(bounds).limits(SpacingLimits::Pixels {
                min: 1.0,
                max: f32::INFINITY
            })
        ),
        Some(ConfigError::InvalidSpacingLimits { .. })
    ));
    for b in [
        Aabb {
            min: Vec3::ONE,
            max: Vec3::ZERO,
        },
        Aabb::new(Vec3::ZERO, Vec3::new(f32::NAN, 1.0, 1.0)),
        Aabb::new(Vec3::ONE, Vec3::ONE),
    ] {
        assert!(matches!(
            IrradianceCache::builder(b).build().err(),
            Some(ConfigError::InvalidBounds)
        ));
    }
}

/// Limits whose products with the scene or pixel size overflow or underflow f32 still make
/// valid records, which a cache file accepts and gives back.
#[test]
fn extreme_limits_make_valid_saveable_records() {
    let cases = [
        (
            1e-30,
            SpacingLimits::World {
                min: 1e-20,
                max: 1e-10,
            },
            None,
        ),
        (
            1e30,
            SpacingLimits::World {
                min: 1.0,
                max: 1e10,
            },
            None,
        ),
        (
            1.0,
            SpacingLimits::Pixels {
                min: 1e-20,
                max: 1e-10,
            },
            Some(1e-30),
        ),
    ];
    for (size, limits, pixel) in cases {
        let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(size)))
            .limits(limits)
            .build()
            .unwrap();
        let mut point = QueryPoint::new(Vec3::ZERO, Vec3::Z);
        if let Some(pixel) = pixel {
            point = point.with_pixel_size(pixel);
        }
        for distance in [0.0, 1.0, f32::INFINITY] {
            cache
                .insert(&point, &HemisphereEstimate::uniform(Vec3::ONE, distance))
                .unwrap();
        }
        assert!(
            cache.records().iter().all(|r| r.validate().is_ok()),
            "{limits:?}"
        );
        let mut bytes = Vec::new();
        irradiance_cache::persist::write_to(&cache, &mut bytes, 0).unwrap();
        let file = irradiance_cache::persist::read_from(bytes.as_slice()).unwrap();
        assert_eq!(file.records.len(), 3);
    }
}

/// An accuracy whose second-pass product overflows is refused when the cache is built, not
/// by the cache's own second-pass lookups later.
#[test]
fn an_overflowing_second_pass_accuracy_is_refused() {
    let bounds = Aabb::new(Vec3::ZERO, Vec3::ONE);
    let built = IrradianceCache::builder(bounds)
        .accuracy(3e38)
        .second_pass_multiplier(1.5)
        .build();
    assert!(matches!(built, Err(ConfigError::InvalidMultiplier(_))));
    let largest = IrradianceCache::builder(bounds)
        .accuracy(3e38)
        .second_pass_multiplier(1.0)
        .build()
        .unwrap();
    let accuracy = largest.lookup_accuracy(CacheMode::InterpolateAndSample);
    assert!(accuracy.is_finite());
    assert!(
        largest
            .lookup_with_accuracy(&good_point(), accuracy)
            .is_ok()
    );
}

/// Last-query reuse acts only on pixel sizes the cache accepts (finite and positive): with
/// an infinite, NaN, zero or negative one, nothing is reused.
#[test]
fn reuse_ignores_pixel_sizes_the_cache_ignores() {
    use irradiance_cache::query::{ImageReuse, QueryReuse};
    for size in [f32::INFINITY, f32::NAN, 0.0, -0.1, f32::NEG_INFINITY] {
        let stored = QueryPoint::new(Vec3::ZERO, Vec3::Z)
            .with_pixel([1, 1])
            .with_shader_id(1)
            .with_pixel_size(size);
        let nearby = QueryPoint {
            position: Vec3::new(0.05, 0.0, 0.0),
            ..stored
        };
        let mut reuse = QueryReuse::new();
        let mut image = ImageReuse::new(4, 4);
        let mut computed = 0;
        for point in [stored, nearby] {
            let mut compute = || -> Result<Vec3, ()> {
                computed += 1;
                Ok(Vec3::ONE)
            };
            reuse.get_or_compute(&point, &mut compute).unwrap();
            image.get_or_compute(&point, &mut compute).unwrap();
        }
        assert_eq!(computed, 4, "pixel size {size}: reused");
        assert_eq!((reuse.reused(), image.reused()), (0, 0));
    }
}

fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -1e3f32..1e3,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(0.0f32),
        1 => Just(-0.0f32),
        1 => Just(1e30f32),
        1 => Just(-1e-30f32),
        1 => Just(f32::MAX),
        1 => Just(f32::MIN_POSITIVE),
    ]
}

fn any_vec3() -> impl Strategy<Value = Vec3> {
    (any_f32(), any_f32(), any_f32()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn any_estimate() -> impl Strategy<Value = HemisphereEstimate> {
    (
        any_vec3(),
        [any_vec3(), any_vec3(), any_vec3()],
        [any_vec3(), any_vec3(), any_vec3()],
        any_f32(),
        any_f32(),
    )
        .prop_map(|(e, r, t, h, m)| HemisphereEstimate {
            irradiance: e,
            rotational_gradient: r,
            translational_gradient: t,
            harmonic_mean_distance: h,
            minimum_distance: m,
            ray_count: 1,
            invalid_samples: 0,
            contact_resampled: false,
            hessian: None,
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_floats_never_panic_or_leak_non_finite_values(
        ops in proptest::collection::vec(
            (prop_oneof![
                surface_point(),
                (any_vec3(), any_vec3(), any_f32()).prop_map(|(p, n, s)| {
                    let mut q = QueryPoint::new(p, Vec3::Z).with_pixel_size(s);
                    q.normal = n;
                    q
                }),
            ], any_estimate(), 0u8..3),
            1..60,
        ),
    ) {
        let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
            .build()
            .unwrap();
        for (q, e, mode) in ops {
            cache.set_mode(match mode { 0 => CacheMode::Fill, 1 => CacheMode::InterpolateAndFill, _ => CacheMode::InterpolateAndSample });
            let mut sampler = FixedSampler::new(e);
            if let Ok(outcome) = cache.get_or_insert_with(&q, &mut sampler) {
                let e = outcome.irradiance();
                prop_assert!(e.is_finite() && e.min_element() >= 0.0, "{outcome:?}");
            }
            if let Ok(Some(hit)) = cache.lookup(&q) {
                prop_assert!(hit.irradiance.is_finite() && hit.weight_sum.is_finite());
            }
        }
        for r in cache.records() {
            prop_assert!(r.position.is_finite() && r.normal.is_finite() && r.irradiance.is_finite());
            prop_assert!(r.radius.is_finite() && r.radius > 0.0);
            prop_assert!(r.translational_gradient.iter().chain(&r.rotational_gradient).all(|g| g.is_finite()));
        }
    }
}
