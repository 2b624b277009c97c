//! The contrast rule (`CacheConfig::contrast_threshold`): where the records covering a point
//! disagree by more than 1 + t, the filling modes give the point its own record instead of
//! a blend of both sides.

mod common;

use common::plain_record;
use irradiance_cache::record::Record;
use irradiance_cache::{
    Aabb, CacheMode, ConfigError, HemisphereEstimate, IrradianceCache, Outcome, QueryPoint,
    glam::Vec3,
};
use proptest::prelude::*;

/// The projected pixel size of every query here.
const PIXEL: f32 = 0.01;

fn cache(threshold: Option<f32>) -> IrradianceCache {
    IrradianceCache::builder(Aabb::cube(Vec3::ZERO, 2.0))
        .accuracy(0.2)
        .contrast_threshold(threshold)
        .build()
        .unwrap()
}

/// A record on the plane z = 0 at `x` with irradiance `e`, R = 0.5.
fn record(x: f32, e: f32) -> Record {
    Record {
        position: Vec3::new(x, 0.0, 0.0),
        normal: Vec3::Z,
        irradiance: Vec3::splat(e),
        ..plain_record()
    }
}

/// Two records 0.1 apart, darker on the left, both covering the origin equally.
fn step(threshold: Option<f32>, left: f32, right: f32) -> IrradianceCache {
    let cache = cache(threshold);
    cache.insert_record(record(-0.05, left)).unwrap();
    cache.insert_record(record(0.05, right)).unwrap();
    cache
}

fn origin() -> QueryPoint {
    QueryPoint::new(Vec3::ZERO, Vec3::Z).with_pixel_size(PIXEL)
}

/// A sampler that answers `e` everywhere, all rays at distance 1.
fn uniform(e: f32) -> impl FnMut(&QueryPoint) -> HemisphereEstimate {
    move |_: &QueryPoint| HemisphereEstimate::uniform(Vec3::splat(e), 1.0)
}

fn lookup_value(cache: &IrradianceCache, q: &QueryPoint) -> Option<f32> {
    cache.lookup(q).unwrap().map(|i| i.irradiance.x)
}

#[test]
fn disagreeing_records_make_a_miss_that_is_answered_by_its_own_sample() {
    let cache = step(Some(0.5), 1.0, 3.0);
    assert_eq!(lookup_value(&cache, &origin()), None);
    assert_eq!(cache.stats().contrast_misses, 1);

    let outcome = cache
        .get_or_insert_with(&origin(), &mut uniform(5.0))
        .unwrap();
    assert!(matches!(outcome, Outcome::Inserted { .. }), "{outcome:?}");
    assert_eq!(
        outcome.irradiance(),
        Vec3::splat(5.0),
        "not a blend of 1 and 3"
    );
    assert_eq!(cache.len(), 3);

    // The point now has its own record: it answers with it alone, and nothing is sampled.
    let again = cache
        .get_or_insert_with(&origin(), &mut uniform(9.0))
        .unwrap();
    assert!(matches!(again, Outcome::Hit(_)), "{again:?}");
    assert_eq!(again.irradiance(), Vec3::splat(5.0));
    // So does a point within half a pixel of it.
    let beside = QueryPoint::new(Vec3::new(0.4 * PIXEL, 0.0, 0.0), Vec3::Z).with_pixel_size(PIXEL);
    assert_eq!(lookup_value(&cache, &beside), Some(5.0));
    assert_eq!(cache.len(), 3);
}

#[test]
fn agreeing_records_interpolate() {
    let cache = step(Some(0.5), 1.0, 1.4);
    let value = lookup_value(&cache, &origin()).expect("a hit");
    assert!((value - 1.2).abs() < 1e-5, "{value}");
    assert_eq!(cache.stats().contrast_misses, 0);
}

#[test]
fn the_rule_applies_only_to_filling_lookups_with_a_pixel_size() {
    // Off: the blend of both sides (equal weights by symmetry).
    let blend = |v: Option<f32>| (v.expect("a hit") - 2.0).abs() < 1e-5;
    assert!(blend(lookup_value(&step(None, 1.0, 3.0), &origin())));
    // A query without a pixel size.
    let no_pixel = QueryPoint::new(Vec3::ZERO, Vec3::Z);
    assert!(blend(lookup_value(&step(Some(0.5), 1.0, 3.0), &no_pixel)));
    // The second pass never makes a miss of it (it would insert in thread order): both
    // of its modes blend.
    let cache = step(Some(0.5), 1.0, 3.0);
    for mode in [
        CacheMode::InterpolateAndSample,
        CacheMode::InterpolateAndFill,
    ] {
        cache.set_mode(mode);
        assert!(blend(lookup_value(&cache, &origin())), "{mode:?}");
    }
    // An explicit-accuracy lookup is a plain interpolation.
    cache.set_mode(CacheMode::Fill);
    let i = cache
        .lookup_with_accuracy(&origin(), 0.2)
        .unwrap()
        .expect("a hit");
    assert!((i.irradiance.x - 2.0).abs() < 1e-5);
    let judged = i.contributors().expect("the rule judged it");
    assert_eq!(judged.darkest, 1.0);
    assert_eq!(judged.brightest, 3.0);
    assert!((judged.nearest_distance - 0.05).abs() < 1e-6);
    // Without the rule nothing is judged (and nothing is tracked).
    let plain = step(None, 1.0, 3.0)
        .lookup_with_accuracy(&origin(), 0.2)
        .unwrap()
        .unwrap();
    assert_eq!(plain.contributors(), None);
}

#[test]
fn the_first_pass_judges_the_records_the_second_pass_will_blend() {
    // At a = 0.2 (footprints 0.1) only the left record covers the origin; the right one
    // reaches it at a · 1.5, where the image pass will look.
    let cache = cache(Some(0.5));
    cache.insert_record(record(-0.05, 1.0)).unwrap();
    cache.insert_record(record(0.12, 3.0)).unwrap();
    let narrow = cache
        .lookup_with_accuracy(&origin(), 0.2)
        .unwrap()
        .expect("covered at a");
    assert_eq!(narrow.records_used, 1);
    assert_eq!(
        lookup_value(&cache, &origin()),
        None,
        "a miss in the first pass"
    );
}

#[test]
fn a_point_with_its_own_record_is_answered_by_it_alone_in_every_mode() {
    let cache = step(Some(0.5), 1.0, 3.0);
    let own = Vec3::new(0.2 * PIXEL, 0.0, 0.0);
    cache
        .insert_record(Record {
            position: own,
            ..record(0.0, 7.0)
        })
        .unwrap();
    for mode in [
        CacheMode::Fill,
        CacheMode::InterpolateAndFill,
        CacheMode::InterpolateAndSample,
    ] {
        cache.set_mode(mode);
        assert_eq!(lookup_value(&cache, &origin()), Some(7.0), "{mode:?}");
    }
    // Without the rule the three blend.
    let plain = step(None, 1.0, 3.0);
    plain
        .insert_record(Record {
            position: own,
            ..record(0.0, 7.0)
        })
        .unwrap();
    let v = lookup_value(&plain, &origin()).unwrap();
    assert!(v > 1.0 && v < 7.0, "{v}");
}

#[test]
fn a_wave_across_a_step_adds_at_most_one_record_per_half_pixel() {
    let cache = step(Some(0.5), 1.0, 3.0);
    // 401 queries 0.05 px apart across the step, in one wave: the sampler sees the step.
    let queries: Vec<QueryPoint> = (0..=400)
        .map(|i| {
            let x = (i as f32 - 200.0) * 0.05 * PIXEL;
            QueryPoint::new(Vec3::new(x, 0.0, 0.0), Vec3::Z).with_pixel_size(PIXEL)
        })
        .collect();
    let sampler = || {
        |q: &QueryPoint| {
            HemisphereEstimate::uniform(
                Vec3::splat(if q.position.x < 0.0 { 1.0 } else { 3.0 }),
                1.0,
            )
        }
    };
    let outcomes = cache.fill_wave(&queries, sampler);
    assert!(
        outcomes
            .iter()
            .all(|o| o.as_ref().is_ok_and(|o| o.irradiance().is_finite()))
    );
    let added: Vec<Vec3> = cache.records()[2..].iter().map(|r| r.position).collect();
    // The queries span 20 pixels: at most 2 records a pixel, and never closer than half of one.
    assert!(
        !added.is_empty() && added.len() <= 41,
        "{} records",
        added.len()
    );
    for (i, a) in added.iter().enumerate() {
        for b in &added[i + 1..] {
            assert!(a.distance(*b) > 0.5 * PIXEL - 1e-6, "{a} {b}");
        }
    }
}

#[test]
fn bad_thresholds_are_refused() {
    for t in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let built = IrradianceCache::builder(Aabb::cube(Vec3::ZERO, 1.0))
            .contrast_threshold(Some(t))
            .build();
        assert!(
            matches!(built, Err(ConfigError::InvalidContrastThreshold(_))),
            "{t}: {:?}",
            built.err()
        );
    }
}

proptest! {
    /// A filling lookup between two records is a miss exactly when the brighter exceeds
    /// (1 + t) times the darker, and otherwise the usual interpolation.
    #[test]
    fn a_miss_exactly_when_the_records_disagree(
        left in 0.0f32..10.0,
        right in 0.0f32..10.0,
        t in 0.05f32..2.0,
    ) {
        let cache = step(Some(t), left, right);
        let found = lookup_value(&cache, &origin());
        let disagree = left.max(right) > (1.0 + t) * left.min(right);
        prop_assert_eq!(found.is_none(), disagree);
        if let Some(v) = found {
            prop_assert!((v - 0.5 * (left + right)).abs() <= 1e-5 * (1.0 + left + right));
        }
    }
}
