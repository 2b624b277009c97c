//! Properties of the weighting functions and of interpolation.

mod common;

use common::{estimate, near, surface_point, unit_offsets};
use irradiance_cache::config::{HatProduct, TabellionLamorlette, WeightFunction, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::record::{GradientTerms, Record};
use irradiance_cache::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint};
use proptest::collection::vec;
use proptest::prelude::*;

fn record(position: Vec3, normal: Vec3, radius: f32) -> Record {
    Record {
        position,
        normal: normal.normalize(),
        irradiance: Vec3::ONE,
        rotational_gradient: [Vec3::ZERO; 3],
        translational_gradient: [Vec3::ZERO; 3],
        radius_unclamped: radius,
        radius,
        radius_min: radius * 0.5,
        radius_max: radius * 2.0,
        anisotropy: None,
    }
}

fn unit(v: Vec3) -> Vec3 {
    v.try_normalize().unwrap_or(Vec3::Z)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn bounded_weights_lie_in_unit_interval_and_vanish_at_the_border(
        n_record in (-1.0f32..1.0, -1.0f32..1.0, 0.05f32..1.0),
        offset in (-2.0f32..2.0, -2.0f32..2.0, -0.3f32..0.3),
        n_query in (-1.0f32..1.0, -1.0f32..1.0, 0.0f32..1.0),
        radius in 0.01f32..100.0,
        accuracy in 0.01f32..1.0,
        angle_deg in 1.0f32..90.0,
    ) {
        let nr = unit(Vec3::new(n_record.0, n_record.1, n_record.2));
        let r = record(Vec3::new(1.0, 2.0, 3.0), nr, radius);
        let footprint = accuracy * radius;
        let p = r.position + Vec3::new(offset.0, offset.1, offset.2) * footprint;
        let nq = unit(Vec3::new(n_query.0, n_query.1, n_query.2));
        let q = QueryPoint::new(p, nq);
        let angle = angle_deg.to_radians();
        let weights: [(&dyn WeightFunction, f32); 2] = [
            (&TabellionLamorlette::new(angle).unwrap(), angle),
            (&HatProduct::new(angle).unwrap(), angle),
        ];
        let beyond = p.distance(r.position) >= footprint;
        let tilted = nq.dot(nr).clamp(-1.0, 1.0).acos() >= angle * (1.0 + 1e-3);
        for (w, _) in weights {
            let value = w.weight(&r, &q, accuracy);
            prop_assert!((0.0..=1.0).contains(&value), "weight {value}");
            if beyond || tilted {
                prop_assert_eq!(value, 0.0);
            }
        }
    }

    #[test]
    fn constant_records_interpolate_to_exactly_their_value(
        points in vec(surface_point(), 1..80),
        queries in vec((0usize..80, unit_offsets()), 1..40),
        e in (0.0f32..1e6, 0.0f32..1e6, 0.0f32..1e6),
        kind in 0u8..3,
    ) {
        let irradiance = Vec3::new(e.0, e.1, e.2);
        let weighting = match kind {
            0 => Weighting::Ward(irradiance_cache::config::Ward),
            1 => Weighting::default(),
            _ => Weighting::HatProduct(HatProduct::default()),
        };
        let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
            .weighting(weighting)
            .build()
            .unwrap();
        let estimate = HemisphereEstimate::uniform(irradiance, 3.0);
        for p in &points {
            cache.insert(p, &estimate).unwrap();
        }
        for (i, (offset, tilt)) in queries {
            let p = &points[i % points.len()];
            let q = near(p, offset, tilt, 0.3 * p.projected_pixel_size.unwrap());
            if let Some(hit) = cache.lookup(&q).unwrap() {
                prop_assert_eq!(hit.irradiance, irradiance);
            }
        }
    }

    #[test]
    fn interpolation_is_finite_and_bounded(
        inserts in vec((surface_point(), estimate()), 1..60),
        queries in vec((0usize..60, unit_offsets()), 1..40),
    ) {
        let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
            .build()
            .unwrap();
        for (q, e) in &inserts {
            cache.insert(q, e).unwrap();
        }
        let records = cache.records();
        let brightest = records.iter().map(|r| r.irradiance.max_element()).fold(0.0, f32::max);
        for (i, (offset, tilt)) in queries {
            let p = &inserts[i % inserts.len()].0;
            let q = near(p, offset, tilt, 2.0 * p.projected_pixel_size.unwrap());
            if let Some(hit) = cache.lookup(&q).unwrap() {
                prop_assert!(hit.irradiance.is_finite() && hit.irradiance.min_element() >= 0.0);
                prop_assert!(hit.weight_sum.is_finite() && hit.weight_sum > 0.0);
                // Gradient limit: the translational term adds at most a·E, the rotational one
                // is bounded by sin θ · ‖∇r‖ (≤ 5·√3 here): extrapolation stays bounded.
                prop_assert!(hit.irradiance.max_element() <= 2.0 * brightest + 10.0);
            }
        }
    }
}

#[test]
fn gradients_move_the_interpolated_value_linearly() {
    // One record with a pure x-gradient: interpolation reproduces E + x·g exactly inside the
    // footprint (a single record has weight sum = its weight).
    let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
        .gradients(GradientTerms::BOTH)
        .gradient_limit(false)
        .build()
        .unwrap();
    let mut estimate = HemisphereEstimate::uniform(Vec3::splat(2.0), 5.0);
    estimate.translational_gradient = [Vec3::new(0.5, 0.0, 0.0); 3];
    let q = QueryPoint::new(Vec3::new(5.0, 5.0, 0.0), Vec3::Z).with_pixel_size(0.02);
    cache.insert(&q, &estimate).unwrap();
    let p = QueryPoint::new(Vec3::new(5.05, 5.0, 0.0), Vec3::Z).with_pixel_size(0.02);
    let hit = cache.lookup(&p).unwrap().unwrap();
    assert!(
        (hit.irradiance.x - (2.0 + 0.05 * 0.5)).abs() < 1e-6,
        "{hit:?}"
    );
}
