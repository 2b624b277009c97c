//! Regression tests for the defects an outside suite found through the public API (issue 12),
//! and property tests over the classes of input they belong to. Public API only.

mod common;

use common::{TRIANGLE_ROUNDING, check_invariants, crc32c, plain_record};
use irradiance_cache::config::{SpacingLimits, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::persist::{self, CacheFile, Fingerprint, PersistError};
use irradiance_cache::record::{Anisotropy, Record};
use irradiance_cache::sampler::{HemisphereGrid, SampleRay, SampleResult};
use irradiance_cache::{
    Aabb, CacheConfig, ConfigError, HemisphereEstimate, HemisphereSampler, IrradianceCache,
    QueryError, QueryPoint, StratifiedParams, StratifiedSampler,
};

fn bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::splat(10.0))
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

// Defect 6: lookup_with_accuracy trusted its input.
#[test]
fn lookup_with_accuracy_checks_its_input() {
    let cache = IrradianceCache::builder(bounds()).build().unwrap();
    let q = QueryPoint::new(Vec3::splat(5.0), Vec3::Z);
    cache
        .insert(&q, &HemisphereEstimate::uniform(Vec3::ONE, 1.0))
        .unwrap();
    // Above the record's plane, so the in-front test does not hide the bad accuracy.
    let near = QueryPoint::new(Vec3::new(5.01, 5.0, 5.01), Vec3::Z);
    assert!(cache.lookup_with_accuracy(&near, 0.2).unwrap().is_some());
    for bad in [-0.1, 0.0, -0.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(
            cache.lookup_with_accuracy(&near, bad),
            Err(QueryError::InvalidAccuracy)
        );
    }
    let mut nan = near;
    nan.normal = Vec3::new(f32::NAN, 0.0, 1.0);
    assert_eq!(
        cache.lookup_with_accuracy(&nan, 0.2),
        Err(QueryError::DegenerateNormal)
    );
    let mut far = near;
    far.position.x = f32::INFINITY;
    assert_eq!(
        cache.lookup_with_accuracy(&far, 0.2),
        Err(QueryError::NonFinitePosition)
    );
    // A hand-built normal that is not unit length is normalised, as lookup does.
    let mut long = near;
    long.normal = Vec3::new(0.0, 0.0, 7.0);
    assert_eq!(
        cache.lookup_with_accuracy(&long, 0.2),
        cache.lookup_with_accuracy(&near, 0.2)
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
                assert!(rj.radius_unclamped <= (rk.radius_unclamped + d) * TRIANGLE_ROUNDING);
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
        let header_crc = crc32c(&bytes[..80]);
        bytes[80..84].copy_from_slice(&header_crc.to_le_bytes());
        let end = bytes.len() - 4;
        let file_crc = crc32c(&bytes[..end]);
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
// Property tests over the classes of input the defects belong to. The index's defects
// (1, 2) and their classes are unit tests, compared against the brute-force list:
// src/index/against_brute_force.rs.

use irradiance_cache::config::{HatProduct, TabellionLamorlette};
use proptest::collection::vec;
use proptest::prelude::*;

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
            if let Ok(Some(i)) = cache.lookup_with_accuracy(&q, accuracy) {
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
