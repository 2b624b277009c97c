//! Regression tests for the defects an outside suite found through the public API (issue 12),
//! and property tests over the classes of input they belong to. Public API only.

mod common;

use common::{check_invariants, plain_record};
use irradiance_cache::config::{SpacingLimits, Ward, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::index::BruteForce;
use irradiance_cache::persist::{self, CacheFile, Fingerprint, PersistError};
use irradiance_cache::record::{Anisotropy, Record};
use irradiance_cache::sampler::{HemisphereGrid, SampleRay, SampleResult};
use irradiance_cache::{
    Aabb, CacheConfig, CacheMode, ConfigError, HemisphereEstimate, HemisphereSampler,
    IrradianceCache, QueryError, QueryPoint, StratifiedParams, StratifiedSampler,
};

fn bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::splat(10.0))
}

// Defect 1: growing the octree's root towards a far record hid earlier records.
#[test]
fn a_far_record_does_not_hide_earlier_records() {
    let e = HemisphereEstimate::uniform(Vec3::ONE, 1.0);
    for far in [3e8_f32, 6e8, 1e9, 1e12, 1e15, 1e18, 1e20, 1e30] {
        let octree = IrradianceCache::builder(bounds()).build().unwrap();
        let brute = IrradianceCache::builder(bounds())
            .build_with_index::<BruteForce>()
            .unwrap();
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
        let octree = build().build().unwrap();
        let brute = build().build_with_index::<BruteForce>().unwrap();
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
    let octree = build().build().unwrap();
    let brute = build().build_with_index::<BruteForce>().unwrap();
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

// Defect 3: huge cell counts overflowed u32 and panicked while sampling.
#[test]
fn huge_cell_counts_do_not_panic() {
    let sky = |_: &SampleRay| SampleResult::escaped(Vec3::ONE);
    let params = StratifiedParams {
        polar_cells: 65536,
        azimuthal_cells: 65536,
        ..StratifiedParams::default()
    };
    assert!(matches!(
        params.validate(),
        Err(ConfigError::InvalidSampler(_))
    ));
    assert!(matches!(
        StratifiedSampler::new(sky, params),
        Err(ConfigError::InvalidSampler(_))
    ));
    assert!(HemisphereGrid::new(65536, 65536).is_err());
    // The largest grid allowed still samples.
    let mut sampler = StratifiedSampler::new(
        sky,
        StratifiedParams {
            polar_cells: 1,
            azimuthal_cells: StratifiedParams::MAX_CELLS,
            ..params
        },
    )
    .unwrap();
    let e = sampler.sample(&QueryPoint::new(Vec3::ZERO, Vec3::Z));
    assert!(
        (e.irradiance - Vec3::splat(std::f32::consts::PI))
            .abs()
            .max_element()
            < 1e-3
    );
}

// Defect 4: a NaN corner silently became another box.
#[test]
fn a_nan_corner_is_refused() {
    for corner in [
        Vec3::new(f32::NAN, 0.0, 0.0),
        Vec3::new(0.0, f32::NAN, 10.0),
        Vec3::splat(f32::NAN),
    ] {
        let b = Aabb::new(corner, Vec3::splat(10.0));
        assert!(!b.is_valid());
        assert!(b.min.is_nan() && b.max.is_nan());
        assert_eq!(
            IrradianceCache::builder(b).build().err(),
            Some(ConfigError::InvalidBounds)
        );
        let b = Aabb::new(Vec3::splat(-1.0), corner);
        assert_eq!(
            IrradianceCache::builder(b).build().err(),
            Some(ConfigError::InvalidBounds)
        );
        assert_eq!(
            Aabb::try_new(corner, Vec3::ONE),
            Err(ConfigError::InvalidBounds)
        );
        assert!(
            !Aabb::from_points([Vec3::ZERO, corner, Vec3::ONE])
                .unwrap()
                .is_valid()
        );
    }
}

// Defect 5: huge, tiny and subnormal normals are rescaled, not degenerate.
#[test]
fn huge_tiny_and_subnormal_normals_are_rescaled() {
    let cache = IrradianceCache::builder(bounds()).build().unwrap();
    let e = HemisphereEstimate::uniform(Vec3::ONE, 1.0);
    let subnormal = f32::from_bits(1);
    for n in [
        Vec3::splat(1e30),
        Vec3::new(0.0, 0.0, 3e38),
        Vec3::splat(1e-30),
        Vec3::new(0.0, 0.0, subnormal),
        Vec3::new(subnormal, subnormal, subnormal),
    ] {
        let q = QueryPoint::new(Vec3::splat(5.0), n);
        assert!(
            (q.normal.length() - 1.0).abs() < 1e-6,
            "{n:?} -> {:?}",
            q.normal
        );
        let direction = (n / n.max_element()).normalize();
        assert!(
            (q.normal - direction).length() < 1e-6,
            "{n:?} -> {:?}",
            q.normal
        );
        cache.insert(&q, &e).unwrap();
        assert!(cache.lookup(&q).unwrap().is_some());
    }
}

// Defect 6: lookup_point trusted its input.
#[test]
fn lookup_point_checks_its_input() {
    let cache = IrradianceCache::builder(bounds()).build().unwrap();
    let q = QueryPoint::new(Vec3::splat(5.0), Vec3::Z);
    cache
        .insert(&q, &HemisphereEstimate::uniform(Vec3::ONE, 1.0))
        .unwrap();
    // Above the record's plane, so the in-front test does not hide the bad accuracy.
    let near = QueryPoint::new(Vec3::new(5.01, 5.0, 5.01), Vec3::Z);
    assert!(cache.lookup_point(&near, 0.2).unwrap().is_some());
    for bad in [-0.1, 0.0, -0.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(
            cache.lookup_point(&near, bad),
            Err(QueryError::InvalidAccuracy)
        );
    }
    let mut nan = near;
    nan.normal = Vec3::new(f32::NAN, 0.0, 1.0);
    assert_eq!(
        cache.lookup_point(&nan, 0.2),
        Err(QueryError::DegenerateNormal)
    );
    let mut far = near;
    far.position.x = f32::INFINITY;
    assert_eq!(
        cache.lookup_point(&far, 0.2),
        Err(QueryError::NonFinitePosition)
    );
    // A hand-built normal that is not unit length is normalised, as lookup does.
    let mut long = near;
    long.normal = Vec3::new(0.0, 0.0, 7.0);
    assert_eq!(
        cache.lookup_point(&long, 0.2),
        cache.lookup_point(&near, 0.2)
    );
}

// Defect 7: each insertion's clamping work is bounded: every record is re-clamped at most
// once per insertion (work counted, not timed).
#[test]
fn near_coincident_records_are_reclamped_at_most_once_per_insertion() {
    let cache = IrradianceCache::builder(bounds())
        .limits(SpacingLimits::World {
            min: 0.001,
            max: 0.5,
        })
        .build()
        .unwrap();
    let n = 150;
    for i in 0..n {
        let jitter = Vec3::new((i % 7) as f32, (i % 5) as f32, 0.0) * 1e-6;
        let q = QueryPoint::new(Vec3::splat(5.0) + jitter, Vec3::Z);
        let r = 2.0 - i as f32 * (1.9 / n as f32);
        let before = cache.stats().reclamps;
        cache
            .insert(&q, &HemisphereEstimate::uniform(Vec3::ONE, r))
            .unwrap();
        let reclamps = cache.stats().reclamps - before;
        assert!(reclamps <= i as u64, "insertion {i}: {reclamps} re-clamps");
    }
    let records = cache.records();
    let a = cache.config().accuracy;
    for rj in &records {
        for rk in &records {
            let d = rj.position.distance(rk.position);
            if d < a * (rj.radius + rk.radius) {
                assert!(rj.radius_unclamped <= rk.radius_unclamped + d);
            }
        }
    }
}

fn one_record_file(anisotropy: Anisotropy) -> CacheFile {
    let record = Record {
        anisotropy: Some(anisotropy),
        ..plain_record()
    };
    CacheFile {
        fingerprint: Fingerprint::from_config(&CacheConfig::default(), bounds(), 0),
        records: vec![record],
    }
}

fn encode(file: &CacheFile) -> Vec<u8> {
    let mut bytes = Vec::new();
    file.write_to(&mut bytes).unwrap();
    bytes
}

// Defect 8: read_from accepted an undefined weight kind behind valid checksums.
#[test]
fn read_from_refuses_an_undefined_weight_kind() {
    let file = one_record_file(Anisotropy {
        minor_axis: Vec3::X,
        ratio: 0.6,
    });
    for kind in [0_u32, 4, 0x7fff_ffff] {
        let mut bytes = encode(&file);
        bytes[16..20].copy_from_slice(&kind.to_le_bytes());
        let header_crc = persist::crc32c(&bytes[..80]);
        bytes[80..84].copy_from_slice(&header_crc.to_le_bytes());
        let end = bytes.len() - 4;
        let file_crc = persist::crc32c(&bytes[..end]);
        bytes[end..].copy_from_slice(&file_crc.to_le_bytes());
        let read = persist::read_from(bytes.as_slice());
        assert!(
            matches!(read, Err(PersistError::InvalidFingerprint(_))),
            "kind {kind}: {read:?}"
        );
    }
}

// Defect 9: merging elliptical records depended on the order of the files.
#[test]
fn merging_elliptical_records_does_not_depend_on_file_order() {
    let a = one_record_file(Anisotropy {
        minor_axis: Vec3::X,
        ratio: 0.6,
    });
    let b = one_record_file(Anisotropy {
        minor_axis: Vec3::Y,
        ratio: 0.9,
    });
    let ab = persist::merge([a.clone(), b.clone()]).unwrap();
    let ba = persist::merge([b, a]).unwrap();
    assert_eq!(encode(&ab.file), encode(&ba.file));
}

// ---------------------------------------------------------------------------------------
// Property tests over the classes of input the defects belong to.

use irradiance_cache::config::{HatProduct, TabellionLamorlette, WeightFunction};
use irradiance_cache::geometry::in_support;
use irradiance_cache::index::{Octree, OctreeParams, RecordIndex, SingleReferenceOctree};
use irradiance_cache::record::{GradientTerms, RecordId};
use irradiance_cache::store::RecordStore;
use proptest::collection::vec;
use proptest::prelude::*;

/// A coordinate inside the bounds, or ±10^e for e in [−30, 30]: around and far outside them.
fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        2 => 0.0f32..10.0,
        1 => (any::<bool>(), -30.0f32..30.0).prop_map(|(negative, e)| {
            let v = 10f32.powf(e);
            if negative { -v } else { v }
        }),
        1 => (0.0f32..10.0, -30.0f32..0.0).prop_map(|(x, e)| x + 10f32.powf(e)),
    ]
}

fn position() -> impl Strategy<Value = Vec3> {
    (coordinate(), coordinate(), coordinate()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn weighting(kind: u8) -> Weighting {
    match kind {
        0 => Weighting::Ward(Ward),
        1 => Weighting::TabellionLamorlette(TabellionLamorlette::default()),
        _ => Weighting::HatProduct(HatProduct::default()),
    }
}

fn same_interpolation(
    a: Option<irradiance_cache::Interpolation>,
    b: Option<irradiance_cache::Interpolation>,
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
        let octree = build().build().unwrap();
        let brute = build().build_with_index::<BruteForce>().unwrap();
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

/// Floats at the edges: NaN, infinities, signed zeros, subnormals, tiny, huge, negative.
fn extreme_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f32::from_bits(1)),
        Just(f32::MIN_POSITIVE),
        Just(1e-30),
        Just(1e30),
        Just(f32::MAX),
        Just(f32::MIN),
        Just(-1.0),
        Just(0.5),
        Just(1.0),
        Just(2.0),
        -1e3f32..1e3,
    ]
}

fn extreme_vec3() -> impl Strategy<Value = Vec3> {
    (extreme_f32(), extreme_f32(), extreme_f32()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn extreme_u32() -> impl Strategy<Value = u32> {
    prop_oneof![
        Just(0),
        Just(1),
        Just(2),
        Just(65535),
        Just(65536),
        Just(StratifiedParams::MAX_CELLS),
        Just(StratifiedParams::MAX_CELLS + 1),
        Just(u32::MAX),
        1u32..64,
    ]
}

fn finite_interpolation(i: &irradiance_cache::Interpolation) -> bool {
    i.irradiance.is_finite()
        && i.irradiance.min_element() >= 0.0
        && i.weight_sum.is_finite()
        && i.weight_sum > 0.0
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Every public constructor of the cache's configuration, with extreme parameters: a
    /// typed error or a working cache whose answers are finite, never a panic.
    #[test]
    fn cache_constructors_take_extreme_parameters(
        corners in (extreme_vec3(), extreme_vec3()),
        center in extreme_vec3(),
        half in extreme_f32(),
        accuracy in extreme_f32(),
        multiplier in extreme_f32(),
        limits in (extreme_f32(), extreme_f32(), any::<bool>()),
        angle in extreme_f32(),
        query in (extreme_vec3(), extreme_vec3(), extreme_f32()),
        estimate in (extreme_vec3(), extreme_f32()),
    ) {
        let boxes = [
            Aabb::new(corners.0, corners.1),
            Aabb::cube(center, half),
            Aabb::from_points([corners.0, center, corners.1]).unwrap(),
        ];
        prop_assert_eq!(Aabb::try_new(corners.0, corners.1).is_ok(), boxes[0].is_valid());
        let limits = if limits.2 {
            SpacingLimits::World { min: limits.0, max: limits.1 }
        } else {
            SpacingLimits::Pixels { min: limits.0, max: limits.1 }
        };
        let weights = [
            TabellionLamorlette::new(angle).map(Weighting::TabellionLamorlette),
            HatProduct::new(angle).map(Weighting::HatProduct),
        ];
        for (b, w) in boxes.into_iter().zip(weights.iter().cycle()) {
            let Ok(weight) = w.clone() else {
                prop_assert!(matches!(w, Err(ConfigError::InvalidWeight(_))));
                continue;
            };
            let built = IrradianceCache::builder(b)
                .weighting(weight)
                .accuracy(accuracy)
                .second_pass_multiplier(multiplier)
                .limits(limits)
                .build();
            let Ok(cache) = built else { continue };
            let q = QueryPoint::new(query.0, query.1).with_pixel_size(query.2);
            let e = HemisphereEstimate::uniform(estimate.0, estimate.1);
            if cache.insert(&q, &e).is_ok() {
                prop_assert!(cache.records()[0].validate().is_ok());
            }
            if let Ok(Some(i)) = cache.lookup(&q) {
                prop_assert!(finite_interpolation(&i));
            }
            if let Ok(Some(i)) = cache.lookup_point(&q, accuracy) {
                prop_assert!(finite_interpolation(&i));
            }
        }
    }

    /// The sampler's constructors with extreme cell counts and angles: a typed error, or a
    /// sampler whose estimate is finite.
    #[test]
    fn sampler_constructors_take_extreme_parameters(
        polar in extreme_u32(),
        azimuthal in extreme_u32(),
        grazing in extreme_f32(),
        normal in extreme_vec3(),
    ) {
        let params = StratifiedParams {
            polar_cells: polar,
            azimuthal_cells: azimuthal,
            grazing_angle: grazing,
            ..StratifiedParams::default()
        };
        let cells = u64::from(polar) * u64::from(azimuthal);
        let cells_ok = polar > 0 && azimuthal > 0 && cells <= u64::from(StratifiedParams::MAX_CELLS);
        prop_assert_eq!(HemisphereGrid::new(polar, azimuthal).is_ok(), cells_ok);
        let sky = |_: &SampleRay| SampleResult::escaped(Vec3::ONE);
        match StratifiedSampler::new(sky, params) {
            Err(e) => prop_assert!(matches!(e, ConfigError::InvalidSampler(_))),
            Ok(mut sampler) => {
                prop_assert!(cells_ok);
                // Keep the test quick: sample only modest grids.
                if cells <= 4096 {
                    let point = QueryPoint::new(Vec3::ZERO, normal);
                    if let Ok(point) = QueryPoint::from_query(&point) {
                        let e = sampler.sample(&point);
                        prop_assert!(e.irradiance.is_finite());
                        prop_assert!(!e.minimum_distance.is_nan());
                    }
                }
            }
        }
    }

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

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Clusters of near-coincident records (the case neighbor clamping shortcuts) mixed with
    /// spread ones, in any order: every overlapping pair keeps the triangle inequality
    /// exactly, and R' = clamp(R) within [Rmin, Rmax].
    #[test]
    fn near_coincident_clusters_keep_the_clamping_invariants(
        inserts in vec(
            (0usize..3, -1.0f32..1.0, -1.0f32..1.0, prop_oneof![Just(1e-7f32), Just(1e-6), Just(1e-5), Just(1e-3), Just(0.3)], 0.0f32..3.0),
            1..80,
        ),
        accuracy in 0.05f32..0.6,
    ) {
        let cache = IrradianceCache::builder(bounds())
            .accuracy(accuracy)
            .limits(SpacingLimits::World { min: 0.002, max: 0.2 })
            .build()
            .unwrap();
        let centers = [Vec3::splat(5.0), Vec3::new(5.001, 5.0, 5.0), Vec3::new(2.0, 3.0, 4.0)];
        for &(c, u, v, scale, r) in &inserts {
            let p = centers[c] + Vec3::new(u, v, 0.0) * scale;
            cache
                .insert(&QueryPoint::new(p, Vec3::Z), &HemisphereEstimate::uniform(Vec3::ONE, r))
                .unwrap();
        }
        check_invariants(&cache.records(), accuracy)?;
    }
}
