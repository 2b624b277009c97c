//! Every index against the brute-force list: the same candidates, the same records, the
//! same answers (the octree's defects an outside suite found, issue 12, and the classes of
//! input they belong to).

use glam::Vec3;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

mod generators;

use super::{BruteForce, Octree, RecordIndex, SingleReferenceOctree};
use crate::algorithm::CacheCore;
use crate::config::{CacheConfig, OctreeParams, SpacingLimits, Ward, WeightFunction, Weighting};
use crate::error::{CacheError, QueryError};
use crate::geometry::{Aabb, in_support};
use crate::record::{GradientTerms, Record, RecordId};
use crate::stats::CacheStats;
use crate::store::{Interpolation, RecordStore};
use crate::{CacheBuilder, CacheMode, HemisphereEstimate, IrradianceCache, QueryPoint};
use generators::*;

fn bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::splat(10.0))
}

/// A cache over index `I`, called like the public facade.
struct Cache<I>(CacheCore<Weighting, I>);

fn over<I: RecordIndex>(builder: CacheBuilder) -> Cache<I> {
    Cache(builder.build_core().unwrap())
}

impl<I: RecordIndex> Cache<I> {
    fn insert(&self, q: &QueryPoint, e: &HemisphereEstimate) -> Result<RecordId, CacheError> {
        self.0.insert(&QueryPoint::from_query(q)?, e)
    }

    fn lookup(&self, q: &QueryPoint) -> Result<Option<Interpolation>, QueryError> {
        Ok(self.0.lookup(&QueryPoint::from_query(q)?))
    }

    fn records(&self) -> Vec<Record> {
        self.0.records()
    }

    fn config(&self) -> &CacheConfig {
        &self.0.config
    }

    fn set_mode(&self, mode: CacheMode) {
        self.0.set_mode(mode);
    }

    fn stats(&self) -> CacheStats {
        self.0.stats()
    }
}

// Defect 1: growing the octree's root towards a far record hid earlier records.
#[test]
fn a_far_record_does_not_hide_earlier_records() {
    let e = HemisphereEstimate::uniform(Vec3::ONE, 1.0);
    for far in [3e8_f32, 6e8, 1e9, 1e12, 1e15, 1e18, 1e20, 1e30] {
        let octree = over::<Octree>(IrradianceCache::builder(bounds()));
        let brute = over::<BruteForce>(IrradianceCache::builder(bounds()));
        for p in [Vec3::splat(5.0), Vec3::new(far, 5.0, 5.0)] {
            let q = QueryPoint::new(p, Vec3::Z);
            octree.insert(&q, &e).unwrap();
            brute.insert(&q, &e).unwrap();
        }
        let q = QueryPoint::new(Vec3::new(5.01, 5.0, 5.0), Vec3::Z);
        let expected = brute.lookup(&q).unwrap();
        assert!(expected.is_some(), "far = {far}");
        assert_eq!(octree.lookup(&q).unwrap(), expected, "far = {far}");
    }
}

// Defect 1, neighbor clamping: a record inserted after the far one must clamp its neighbour.
#[test]
fn a_far_record_does_not_stop_neighbor_clamping() {
    for far in [6e8_f32, 1e9, 1e15, 1e20] {
        let build = || {
            IrradianceCache::builder(bounds()).limits(SpacingLimits::World {
                min: 0.001,
                max: 0.5,
            })
        };
        let octree = over::<Octree>(build());
        let brute = over::<BruteForce>(build());
        for (p, r) in [
            (Vec3::splat(5.0), 2.345),
            (Vec3::new(far, 5.0, 5.0), 1.0),
            (Vec3::new(5.05, 5.0, 5.0), 0.02),
        ] {
            let q = QueryPoint::new(p, Vec3::Z);
            let e = HemisphereEstimate::uniform(Vec3::ONE, r);
            octree.insert(&q, &e).unwrap();
            brute.insert(&q, &e).unwrap();
        }
        let records = octree.records();
        assert!(
            records[0].radius_unclamped <= 0.02 + 0.05 + 1e-6,
            "far = {far}: {:?}",
            records[0]
        );
        assert_eq!(records, brute.records(), "far = {far}");
    }
}

/// A point above the record's plane at distance just above `support` from `center`
/// (exactly, in f64) that a plain f32 distance test puts inside, searched on the f32 grid
/// around the sphere.
fn f32_only_inside(center: Vec3, support: f32) -> Option<Vec3> {
    let support64 = f64::from(support);
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..50_000 {
        let (u, phi) = (uniform(), uniform() * std::f64::consts::TAU);
        let side = (1.0 - u * u).sqrt();
        let x = center.x + (support64 * side * phi.cos()) as f32;
        let z = center.z + (support64 * u) as f32;
        let (dx, dz) = (f64::from(x - center.x), f64::from(z - center.z));
        let rest = support64 * support64 - dx * dx - dz * dz;
        let mut y = center.y + rest.max(0.0).sqrt() as f32;
        for _ in 0..6 {
            let p = Vec3::new(x, y, z);
            let f32_inside = p.distance_squared(center) < support * support;
            let exact = (p.as_dvec3() - center.as_dvec3()).length_squared();
            if f32_inside && exact >= support64 * support64 {
                return Some(p);
            }
            y = f32::from_bits(y.to_bits() + 1);
        }
    }
    None
}

// Defect 2: the store's f32 test and the octree's f64 test disagreed at the support border.
#[test]
fn the_support_border_is_one_rule_for_every_index_and_weight() {
    let center = Vec3::new(0.3, 0.4, 0.5);
    let build = || {
        IrradianceCache::builder(bounds())
            .weighting(Weighting::Ward(Ward))
            .limits(SpacingLimits::World {
                min: 0.01,
                max: 0.3,
            })
    };
    let octree = over::<Octree>(build());
    let brute = over::<BruteForce>(build());
    let q = QueryPoint::new(center, Vec3::Z);
    // R' = 2: Ward's ε = ‖p − pᵢ‖/R' then rounds like the f32 distance test, so at the
    // points the f32 and f64 tests disagree on the old code gave the weight 1/ε ≈ 1/a.
    let e = HemisphereEstimate::uniform(Vec3::ONE, 2.0);
    octree.insert(&q, &e).unwrap();
    brute.insert(&q, &e).unwrap();
    let record = octree.records()[0];
    let accuracy = octree.config().max_lookup_accuracy();
    let support = accuracy * record.radius;
    let p = f32_only_inside(center, support).expect("a border point exists");
    // At the largest lookup accuracy the footprint is the index support.
    octree.set_mode(CacheMode::InterpolateAndFill);
    brute.set_mode(CacheMode::InterpolateAndFill);
    let at = QueryPoint::new(p, Vec3::Z);
    // Outside in exact arithmetic: no record contributes, whatever the index.
    assert_eq!(brute.lookup(&at).unwrap(), None);
    assert_eq!(octree.lookup(&at).unwrap(), None);
}

fn same_interpolation(
    a: Option<Interpolation>,
    b: Option<Interpolation>,
) -> Result<(), TestCaseError> {
    match (a, b) {
        (None, None) => Ok(()),
        (Some(a), Some(b)) => {
            prop_assert_eq!(a.records_used, b.records_used);
            let scale = a
                .irradiance
                .abs()
                .max(b.irradiance.abs())
                .max_element()
                .max(1e-30);
            prop_assert!((a.irradiance - b.irradiance).abs().max_element() / scale <= 1e-6);
            Ok(())
        }
        (a, b) => {
            prop_assert!(false, "{a:?} vs {b:?}");
            Ok(())
        }
    }
}

/// One store per index over the same records, indexed like the cache does.
fn stores(
    records: &[Record],
    weight: &Weighting,
    accuracy: f32,
) -> (
    RecordStore<Octree>,
    RecordStore<SingleReferenceOctree>,
    RecordStore<BruteForce>,
) {
    fn build<I: RecordIndex>(records: &[Record], w: &Weighting, a: f32) -> RecordStore<I> {
        let mut store = RecordStore::<I>::new(bounds());
        for r in records {
            store.push(*r, w.support_radius(r, a)).unwrap();
        }
        store
    }
    (
        build(records, weight, accuracy),
        build(records, weight, accuracy),
        build(records, weight, accuracy),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Records and queries with coordinates from 1e-30 to 1e30, inside, around and far
    /// outside the bounds: the octree cache builds the same records as the brute-force one
    /// (neighbor clamping sees the same neighbours) and answers every lookup the same.
    #[test]
    fn huge_coordinate_ranges_match_brute_force(
        inserts in vec((position(), 0.0f32..3.0), 1..40),
        offsets in vec((0usize..40, -1.0f32..1.0, -1.0f32..1.0, 0.0f32..1.3), 1..40),
        kind in 0u8..3,
    ) {
        let build = || IrradianceCache::builder(bounds())
            .weighting(weighting(kind))
            .limits(SpacingLimits::World { min: 0.001, max: 0.5 });
        let octree = over::<Octree>(build());
        let brute = over::<BruteForce>(build());
        for &(p, r) in &inserts {
            let q = QueryPoint::new(p, Vec3::Z);
            let e = HemisphereEstimate::uniform(Vec3::ONE, r);
            prop_assert_eq!(octree.insert(&q, &e).is_ok(), brute.insert(&q, &e).is_ok());
        }
        let records = octree.records();
        prop_assert_eq!(&records, &brute.records());
        let reach = octree.config().max_lookup_accuracy();
        for mode in [CacheMode::Fill, CacheMode::InterpolateAndFill] {
            octree.set_mode(mode);
            brute.set_mode(mode);
            for &(i, u, v, t) in &offsets {
                let r = &records[i % records.len()];
                let offset = Vec3::new(u, v, 0.0).normalize_or_zero() * (t * reach * r.radius);
                let q = QueryPoint::new(r.position + offset, Vec3::Z);
                same_interpolation(octree.lookup(&q).unwrap(), brute.lookup(&q).unwrap())?;
            }
        }
    }

    /// Queries on the support borders (a few f32 steps either side of a·R', at both
    /// accuracies, for every built-in weight): every index yields the records the brute-force
    /// list yields, and each of them is inside its footprint in exact arithmetic.
    #[test]
    fn support_borders_match_brute_force_for_every_weight(
        records in vec((position(), 0.01f32..3.0, -0.3f32..0.3), 1..30),
        queries in vec((0usize..30, 0.0f32..std::f32::consts::TAU, -1.0f32..1.0, -4i32..=4), 1..60),
        kind in 0u8..3,
    ) {
        let weight = weighting(kind);
        let (accuracy, max_accuracy) = (0.2_f32, 0.3_f32);
        let records: Vec<Record> = records
            .into_iter()
            .map(|(p, r, tilt)| Record {
                position: p,
                normal: Vec3::new(tilt, 0.0, 1.0).normalize(),
                irradiance: Vec3::ONE,
                rotational_gradient: [Vec3::ZERO; 3],
                translational_gradient: [Vec3::ZERO; 3],
                radius_unclamped: r,
                radius: r,
                radius_min: 0.01,
                radius_max: 3.0,
                anisotropy: None,
            })
            .collect();
        let (octree, single, brute) = stores(&records, &weight, max_accuracy);
        for (i, angle, z, steps) in queries {
            let r = &records[i % records.len()];
            for a in [accuracy, max_accuracy] {
                let footprint = a * r.radius;
                let dir = Vec3::new(angle.cos() * (1.0 - z * z).sqrt(), angle.sin() * (1.0 - z * z).sqrt(), z.abs());
                let p = r.position + dir * (footprint * (1.0 + steps as f32 * f32::EPSILON));
                let q = QueryPoint::new(p, Vec3::Z);
                let expected = brute.contributions(&q, a, &weight);
                prop_assert_eq!(&octree.contributions(&q, a, &weight), &expected);
                prop_assert_eq!(&single.contributions(&q, a, &weight), &expected);
                for &(id, _) in &expected {
                    let record: &Record = &records[id.index()];
                    prop_assert!(in_support(record.position, a * record.radius, q.position));
                }
                same_interpolation(
                    octree.interpolate(&q, a, &weight, GradientTerms::BOTH),
                    brute.interpolate(&q, a, &weight, GradientTerms::BOTH),
                )?;
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The octree's parameters at their extremes, with records anywhere in f32 range: no
    /// panic, no runaway allocation, and every record found where brute force finds it.
    #[test]
    fn octree_parameters_take_extremes(
        max_depth in prop_oneof![Just(0u32), Just(1), Just(20), Just(u32::MAX)],
        max_growth in prop_oneof![Just(0u32), Just(1), Just(64), Just(u32::MAX)],
        records in vec((position(), prop_oneof![Just(f32::from_bits(1)), 1e-30f32..1e-20, 0.001f32..10.0, 1e20f32..1e30]), 1..12),
        corners in (extreme_vec3(), extreme_vec3()),
    ) {
        let params = OctreeParams { max_depth, max_growth };
        // Any initial box, valid or not (an invalid one falls back to a unit cube).
        for initial in [bounds(), Aabb::new(corners.0, corners.1)] {
            let mut tree = Octree::with_params(initial, params);
            let mut single = SingleReferenceOctree::with_bounds(initial);
            for (i, &(p, r)) in records.iter().enumerate() {
                tree.insert(RecordId(i as u32), p, r);
                single.insert(RecordId(i as u32), p, r);
            }
            prop_assert!(tree.node_count() < 100_000);
            for &(p, _) in &records {
                let mut seen = Vec::new();
                tree.visit_point(p, |id| seen.push(id));
                let mut seen_single = Vec::new();
                single.visit_point(p, |id| seen_single.push(id));
                for (i, &(c, r)) in records.iter().enumerate() {
                    if in_support(c, r, p) {
                        let id = RecordId(i as u32);
                        prop_assert!(seen.contains(&id), "record {i} missed at {p:?}");
                        prop_assert!(seen_single.contains(&id), "record {i} missed at {p:?}");
                    }
                }
            }
        }
    }

}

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
        fn build<I: RecordIndex>(records: &[Record], w: &Weighting, a: f32) -> RecordStore<I> {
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
        let octree = over::<Octree>(IrradianceCache::builder(bounds));
        let brute = over::<BruteForce>(IrradianceCache::builder(bounds));
        for (q, e) in &inserts {
            octree.insert(q, e).unwrap();
            brute.insert(q, e).unwrap();
        }
        prop_assert_eq!(octree.records(), brute.records());
        prop_assert_eq!(octree.stats().reclamps, brute.stats().reclamps);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Issue 25, defect 5: a cluster within 10⁻⁵ of one point (where records overlapping the
    /// new one take their direct bound without a query) among records up to a few footprints
    /// away (reached only through chains, so the outer relaxation and Dijkstra's loop run):
    /// the octree cache builds the records the brute-force cache builds, re-clamping each
    /// record at most once per insertion, and keeps the triangle inequality to rounding.
    #[test]
    fn clusters_among_spread_records_match_brute_force(
        inserts in vec(
            (any::<bool>(), (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0), -4.0f32..0.7),
            1..120,
        ),
        descending in any::<bool>(),
    ) {
        let mut inserts = inserts;
        if descending {
            // Each new record the smallest: the most clamping, chains through the cluster.
            inserts.sort_by(|a, b| b.2.total_cmp(&a.2));
        }
        let build = || {
            IrradianceCache::builder(bounds()).limits(SpacingLimits::World { min: 1e-4, max: 0.8 })
        };
        let octree = over::<Octree>(build());
        let brute = over::<BruteForce>(build());
        for (i, &(in_cluster, (x, y, z), log_r)) in inserts.iter().enumerate() {
            let spread = if in_cluster { 1e-5 } else { 0.5 };
            let q = QueryPoint::new(Vec3::splat(5.0) + Vec3::new(x, y, z) * spread, Vec3::Z);
            let e = HemisphereEstimate::uniform(Vec3::ONE, 10f32.powf(log_r));
            let before = octree.stats().reclamps;
            octree.insert(&q, &e).unwrap();
            brute.insert(&q, &e).unwrap();
            prop_assert!(octree.stats().reclamps - before <= i as u64);
        }
        let records = octree.records();
        prop_assert_eq!(&records, &brute.records());
        prop_assert_eq!(octree.stats(), brute.stats());
        let a = octree.config().accuracy;
        for rj in &records {
            for rk in &records {
                let d = rj.position.distance(rk.position);
                if d < a * (rj.radius + rk.radius) {
                    prop_assert!(
                        rj.radius_unclamped <= (rk.radius_unclamped + d) * (1.0 + crate::neighbor::ROUNDING),
                        "{} > {} + {}", rj.radius_unclamped, rk.radius_unclamped, d
                    );
                }
            }
        }
    }
}
