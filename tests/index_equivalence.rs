//! The octrees propose exactly the records the brute-force list finds.

mod common;

use common::{clustered_point, estimate, near, surface_point, unit_offsets};
use irradiance_cache::config::{WeightFunction, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::index::{BruteForce, Octree, RecordIndex, SingleReferenceOctree};
use irradiance_cache::record::GradientTerms;
use irradiance_cache::store::RecordStore;
use irradiance_cache::{Aabb, IrradianceCache, QueryPoint};
use proptest::collection::vec;
use proptest::prelude::*;

fn relative_difference(a: Vec3, b: Vec3) -> f32 {
    let scale = a.abs().max(b.abs()).max_element().max(1e-30);
    (a - b).abs().max_element() / scale
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn octrees_match_brute_force(
        inserts in vec((prop_oneof![1 => surface_point(), 3 => clustered_point()], estimate()), 1..200),
        queries in vec((0usize..200, unit_offsets(), 0.0f32..3.0), 1..100),
        second_pass in any::<bool>(),
    ) {
        // The records as the cache makes them (heuristics and neighbor clamping) ...
        let source = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
            .build()
            .unwrap();
        for (q, e) in &inserts {
            source.insert(q, e).unwrap();
        }
        let config = *source.config();
        let weighting: Weighting = config.weighting;
        let max_accuracy = config.max_lookup_accuracy();
        let records = source.records();

        // ... pushed unchanged into three indices (bounds smaller than the scene: they grow).
        fn build<I: RecordIndex>(records: &[irradiance_cache::record::Record], w: &Weighting, a: f32) -> RecordStore<I> {
            let mut store = RecordStore::<I>::new(Aabb::new(Vec3::splat(2.0), Vec3::splat(3.0)));
            for r in records {
                store.push(*r, w.support_radius(r, a)).unwrap();
            }
            store
        }
        let octree = build::<Octree>(&records, &weighting, max_accuracy);
        let single = build::<SingleReferenceOctree>(&records, &weighting, max_accuracy);
        let brute = build::<BruteForce>(&records, &weighting, max_accuracy);

        let accuracy = if second_pass { max_accuracy } else { config.accuracy };
        for (i, (offset, tilt), reach) in queries {
            let p = &inserts[i % inserts.len()].0;
            let q: QueryPoint = near(p, offset, tilt, reach * p.projected_pixel_size.unwrap());
            let expected = brute.contributions(&q, accuracy, &weighting);
            prop_assert_eq!(&octree.contributions(&q, accuracy, &weighting), &expected);
            prop_assert_eq!(&single.contributions(&q, accuracy, &weighting), &expected);
            let e = brute.interpolate(&q, accuracy, &weighting, GradientTerms::BOTH);
            for store_result in [
                octree.interpolate(&q, accuracy, &weighting, GradientTerms::BOTH),
                single.interpolate(&q, accuracy, &weighting, GradientTerms::BOTH),
            ] {
                match (store_result, e) {
                    (Some(a), Some(b)) => {
                        prop_assert!(relative_difference(a.irradiance, b.irradiance) <= 1e-6);
                        prop_assert_eq!(a.records_used, b.records_used);
                    }
                    (None, None) => {}
                    (a, b) => prop_assert!(false, "{a:?} vs {b:?}"),
                }
            }
        }
    }

    #[test]
    fn caches_over_different_indices_build_identical_records(
        inserts in vec((prop_oneof![1 => surface_point(), 3 => clustered_point()], estimate()), 1..150),
    ) {
        let bounds = Aabb::new(Vec3::ZERO, Vec3::splat(10.0));
        let octree = IrradianceCache::builder(bounds).build().unwrap();
        let brute = IrradianceCache::builder(bounds).build_with_index::<BruteForce>().unwrap();
        for (q, e) in &inserts {
            octree.insert(q, e).unwrap();
            brute.insert(q, e).unwrap();
        }
        prop_assert_eq!(octree.records(), brute.records());
        prop_assert_eq!(octree.stats().reclamps, brute.stats().reclamps);
    }
}
