//! Invariants of the insertion heuristics over random record sets and insertion orders.

mod common;

use common::{check_invariants, clustered_point, estimate, surface_point};
use irradiance_cache::config::{ErrorControl, HatProduct, SpacingLimits, Ward, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::record::Record;
use irradiance_cache::sampler::TangentHessian;
use irradiance_cache::sampler::tangent_frame;
use irradiance_cache::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint};
use proptest::collection::vec;
use proptest::prelude::*;

fn bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::splat(10.0))
}

fn weighting(kind: u8) -> Weighting {
    match kind {
        0 => Weighting::Ward(Ward),
        1 => Weighting::default(),
        _ => Weighting::HatProduct(HatProduct::default()),
    }
}

fn limits(pixels: bool) -> SpacingLimits {
    if pixels {
        SpacingLimits::PIXELS_DEFAULT
    } else {
        SpacingLimits::World {
            min: 0.002,
            max: 0.2,
        }
    }
}

fn fill(
    inserts: &[(QueryPoint, HemisphereEstimate)],
    kind: u8,
    pixels: bool,
    accuracy: f32,
) -> Vec<Record> {
    fill_with(inserts, kind, pixels, accuracy, ErrorControl::SplitSphere)
}

fn fill_with(
    inserts: &[(QueryPoint, HemisphereEstimate)],
    kind: u8,
    pixels: bool,
    accuracy: f32,
    control: ErrorControl,
) -> Vec<Record> {
    let cache = IrradianceCache::builder(bounds())
        .weighting(weighting(kind))
        .limits(limits(pixels))
        .accuracy(accuracy)
        .error_control(control)
        .build()
        .unwrap();
    for (q, e) in inserts {
        cache.insert(q, e).unwrap();
    }
    assert_eq!(cache.len(), inserts.len());
    cache.records()
}

fn inserts() -> impl Strategy<Value = Vec<(QueryPoint, HemisphereEstimate)>> {
    vec(
        (prop_oneof![surface_point(), clustered_point()], estimate()),
        1..120,
    )
}

/// Estimates with a Hessian in the tangent plane of their point: eigenvalues over eight
/// decades, either sign, any orientation.
fn hessian_inserts() -> impl Strategy<Value = Vec<(QueryPoint, HemisphereEstimate)>> {
    vec(
        (
            prop_oneof![surface_point(), clustered_point()],
            estimate(),
            0.0f32..std::f32::consts::TAU,
            -6.0f32..2.0,
            -6.0f32..2.0,
            any::<(bool, bool)>(),
        )
            .prop_map(|(point, mut estimate, angle, l1, l2, (s1, s2))| {
                let (t, b) = tangent_frame(point.normal);
                let minor = t * angle.cos() + b * angle.sin();
                let sign = |negative: bool| if negative { -1.0 } else { 1.0 };
                estimate.hessian = Some(TangentHessian {
                    major_axis: point.normal.cross(minor),
                    minor_axis: minor,
                    major_eigenvalue: sign(s1) * 10f32.powf(l1.min(l2)),
                    minor_eigenvalue: sign(s2) * 10f32.powf(l1.max(l2)),
                });
                (point, estimate)
            }),
        1..120,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn hessian_records_keep_every_invariant(
        inserts in hessian_inserts(),
        kind in 0u8..3,
        pixels in any::<bool>(),
        accuracy in 0.05f32..0.6,
    ) {
        let records = fill_with(&inserts, kind, pixels, accuracy, ErrorControl::Hessian);
        prop_assert!(records.iter().all(|r| r.anisotropy.is_some()));
        check_invariants(&records, accuracy)?;
    }

    #[test]
    fn spacing_and_neighbor_clamping_invariants_hold(
        inserts in inserts(),
        kind in 0u8..3,
        pixels in any::<bool>(),
        accuracy in 0.05f32..0.6,
    ) {
        let records = fill(&inserts, kind, pixels, accuracy);
        check_invariants(&records, accuracy)?;
    }

    #[test]
    fn invariants_hold_for_every_insertion_order(
        (original, shuffled) in inserts().prop_flat_map(|v| (Just(v.clone()), Just(v).prop_shuffle())),
        pixels in any::<bool>(),
    ) {
        for order in [&original, &shuffled] {
            let records = fill(order, 1, pixels, 0.2);
            check_invariants(&records, 0.2)?;
        }
    }
}

/// A record with a small R next to records with large R: the clamp reaches all of them,
/// also those that overlap the new record only through a chain of neighbours.
#[test]
fn neighbor_clamping_propagates_along_a_chain() {
    let accuracy = 0.5;
    let cache = IrradianceCache::builder(bounds())
        .limits(SpacingLimits::World {
            min: 0.001,
            max: 1.0,
        })
        .accuracy(accuracy)
        .build()
        .unwrap();
    // Six records 0.5 apart with R = R' = 4 (footprint 2).
    let far = HemisphereEstimate::uniform(Vec3::ONE, 4.0);
    for i in 0..6 {
        let q = QueryPoint::new(Vec3::new(1.0 + 0.5 * i as f32, 5.0, 0.0), Vec3::Z);
        cache.insert(&q, &far).unwrap();
    }
    // A record with R = 0.05 at x = 0.9: its footprint reaches only the first four.
    let near = HemisphereEstimate::uniform(Vec3::ONE, 0.05);
    let new = QueryPoint::new(Vec3::new(0.9, 5.0, 0.0), Vec3::Z);
    cache.insert(&new, &near).unwrap();
    let records = cache.records();
    let small = records[6];
    let direct = records[..6]
        .iter()
        .filter(|r| r.position.distance(small.position) < accuracy * (4.0 + small.radius))
        .count();
    assert_eq!(
        direct, 4,
        "the last two records must be reachable only through the chain"
    );
    // Along a line the chain bound equals the direct one: R ≤ 0.05 + d for all six.
    for r in &records[..6] {
        let d = r.position.distance(small.position);
        assert!((r.radius_unclamped - (0.05 + d)).abs() < 1e-5, "{r:?}");
    }
    assert_eq!(cache.stats().reclamps, 6);
    check_invariants(&records, accuracy).unwrap();
}
