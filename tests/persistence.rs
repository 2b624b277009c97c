//! Cache files: bit-exact round trips, stale files, truncation and corruption, atomic saves,
//! and merges from many machines.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::path::PathBuf;

use common::{clustered_point, crc32c, estimate, plain_record, surface_point};
use irradiance_cache::config::{
    DistanceMeasure, HatProduct, SpacingLimits, TabellionLamorlette, Ward, Weighting,
};
use irradiance_cache::glam::Vec3;
use irradiance_cache::persist::{
    self, CacheFile, Fingerprint, HEADER_LEN, MAX_RECORDS, PersistError, UserFingerprint,
};
use irradiance_cache::record::{GradientTerms, Record};
use irradiance_cache::{Aabb, CacheBuilder, HemisphereEstimate, IrradianceCache, QueryPoint};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestRunner};

const USER: u64 = 0x5EED_0001;

fn bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::splat(10.0))
}

fn builder() -> CacheBuilder {
    IrradianceCache::builder(bounds())
}

fn cache() -> IrradianceCache {
    builder().build().unwrap()
}

/// `cache`'s records with its fingerprint, as [`persist::save`] writes them.
fn snapshot(cache: &IrradianceCache) -> CacheFile {
    CacheFile {
        fingerprint: Fingerprint::of(cache, USER),
        records: cache.records(),
    }
}

/// What neighbor clamping does to a record whose R shrinks to `radius_unclamped`: R' and
/// the gradient scale min(1, R/R') re-derived (docs/design.md, step 5).
fn reclamp(record: &mut Record, radius_unclamped: f32) {
    let scale = |r: &Record| (r.radius_unclamped / r.radius).min(1.0);
    let old_scale = scale(record);
    record.radius_unclamped = radius_unclamped;
    record.radius = radius_unclamped.clamp(record.radius_min, record.radius_max);
    let ratio = if old_scale > 0.0 {
        scale(record) / old_scale
    } else {
        0.0
    };
    if ratio < 1.0 {
        record.translational_gradient = record.translational_gradient.map(|g| g * ratio);
    }
}

/// Every field of a record as bits, so comparisons see −0.0 and infinities exactly.
fn bits(r: &Record) -> Vec<u32> {
    let vectors = [r.position, r.normal, r.irradiance]
        .into_iter()
        .chain(r.rotational_gradient)
        .chain(r.translational_gradient);
    vectors
        .flat_map(|v| v.to_array())
        .chain([r.radius_unclamped, r.radius, r.radius_min, r.radius_max])
        .map(f32::to_bits)
        .collect()
}

fn all_bits(records: &[Record]) -> Vec<Vec<u32>> {
    records.iter().map(bits).collect()
}

fn encode(file: &CacheFile) -> Vec<u8> {
    let mut bytes = Vec::new();
    file.write_to(&mut bytes).unwrap();
    bytes
}

/// One deterministic draw from a strategy.
fn draw<S: Strategy>(strategy: S, runner: &mut TestRunner) -> S::Value {
    strategy.new_tree(runner).unwrap().current()
}

/// Inserts estimates through the public API, plus records whose rays all escaped (R = ∞).
fn fill(cache: &IrradianceCache, inputs: &[(QueryPoint, HemisphereEstimate)]) {
    for (point, estimate) in inputs {
        cache.insert(point, estimate).unwrap();
    }
    for x in [1.5, 8.5] {
        let point = QueryPoint::new(Vec3::new(x, x, 5.0), Vec3::Y);
        let escaped = HemisphereEstimate::uniform(Vec3::splat(0.25), f32::INFINITY);
        cache.insert(&point, &escaped).unwrap();
    }
}

/// A cache filled with `n` random estimates (fixed seed) and its file's bytes.
fn filled(n: usize) -> (IrradianceCache, Vec<u8>) {
    let mut runner = TestRunner::deterministic();
    let inputs = draw(
        prop::collection::vec((surface_point(), estimate()), n),
        &mut runner,
    );
    let cache = cache();
    fill(&cache, &inputs);
    let mut bytes = Vec::new();
    persist::write_to(&cache, &mut bytes, USER).unwrap();
    (cache, bytes)
}

/// A directory of its own under the system's temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("irc-persist-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// The names of the entries, sorted.
    fn entries(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

// ---------------------------------------------------------------------------------------
// Round trips

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn filled_caches_round_trip_bit_exact(
        inputs in prop::collection::vec((surface_point(), estimate()), 0..60),
        user in any::<u64>(),
    ) {
        let original = cache();
        fill(&original, &inputs);
        let records = original.records();
        prop_assert!(records.iter().any(|r| r.radius_unclamped == f32::INFINITY));
        let mut bytes = Vec::new();
        persist::write_to(&original, &mut bytes, user).unwrap();

        let file = persist::read_from(bytes.as_slice()).unwrap();
        prop_assert_eq!(file.fingerprint, Fingerprint::of(&original, user));
        prop_assert_eq!(all_bits(&file.records), all_bits(&records));
        prop_assert_eq!(bytes.len() as u64, file.encoded_len());
        prop_assert_eq!(encode(&file), bytes);

        // The records already satisfy neighbor clamping: loading them into an empty cache
        // with the same configuration changes no bit.
        let loaded = cache();
        let report = file.insert_into(&loaded, user).unwrap();
        prop_assert_eq!(report.inserted, records.len());
        prop_assert_eq!(all_bits(&loaded.records()), all_bits(&records));
    }
}

/// Records at the edges of what [`Record::validate`] accepts.
fn edge_records() -> Vec<Record> {
    let plain = plain_record();
    let tiny = f32::from_bits(1); // the smallest subnormal
    vec![
        // All rays escaped: R = +inf, R' = Rmax.
        Record {
            radius_unclamped: f32::INFINITY,
            radius: 1.0,
            ..plain
        },
        // Negative zeros everywhere a sign can hide; R = 0 clamps to Rmin.
        Record {
            position: Vec3::new(-0.0, 0.0, -0.0),
            normal: Vec3::new(-0.0, 0.0, -1.0),
            irradiance: Vec3::new(-0.0, 0.0, -0.0),
            rotational_gradient: [Vec3::splat(-0.0); 3],
            translational_gradient: [Vec3::new(-0.0, 0.0, -0.0); 3],
            radius_unclamped: 0.0,
            radius: 0.1,
            ..plain
        },
        Record {
            position: Vec3::new(4.0, 4.0, 4.0),
            radius_unclamped: -0.0,
            radius: 0.1,
            ..plain
        },
        // Subnormals.
        Record {
            position: Vec3::new(tiny, 5.0, 5.0),
            normal: Vec3::new(0.6, 0.0, 0.8),
            irradiance: Vec3::new(tiny, f32::MIN_POSITIVE, 1e-30),
            rotational_gradient: [Vec3::splat(tiny), Vec3::splat(-tiny), Vec3::ZERO],
            translational_gradient: [Vec3::splat(f32::MIN_POSITIVE); 3],
            radius_unclamped: tiny,
            radius: tiny,
            radius_min: tiny,
            radius_max: tiny,
            anisotropy: None,
        },
        // Huge finite values.
        Record {
            position: Vec3::new(9.0, 9.0, 9.0),
            normal: -Vec3::X,
            irradiance: Vec3::splat(f32::MAX),
            rotational_gradient: [Vec3::splat(f32::MAX), Vec3::splat(f32::MIN), Vec3::ONE],
            translational_gradient: [Vec3::splat(f32::MIN); 3],
            radius_unclamped: 1e38,
            radius: 1e38,
            radius_min: 1e-3,
            radius_max: f32::MAX,
            anisotropy: None,
        },
    ]
}

#[test]
fn edge_records_round_trip_bit_exact() {
    let dir = TempDir::new("edge");
    let path = dir.file("edge.irc");
    // No neighbor clamping, so the cache keeps the records as they are.
    let cache = builder().neighbor_clamping(false).build().unwrap();
    let records = edge_records();
    for r in &records {
        r.validate().unwrap();
    }
    let file = CacheFile {
        fingerprint: Fingerprint::of(&cache, USER),
        records: records.clone(),
    };
    file.save(&path).unwrap();
    let back = persist::read_file(&path).unwrap();
    assert_eq!(all_bits(&back.records), all_bits(&records));
    assert_eq!(back.fingerprint, file.fingerprint);
    assert_eq!(dir.entries(), ["edge.irc"]);

    let report = persist::load_into(&cache, &path, USER).unwrap();
    assert_eq!(report.inserted, records.len());
    assert_eq!(all_bits(&cache.records()), all_bits(&records));
    // Saving the cache again gives the same bytes.
    let again = dir.file("again.irc");
    persist::save(&cache, &again, USER).unwrap();
    assert_eq!(fs::read(&again).unwrap(), fs::read(&path).unwrap());
}

#[test]
fn invalid_records_are_not_written() {
    let cache = cache();
    let mut records = edge_records();
    records[2].radius = 0.2; // R' must be clamp(R) = Rmin
    records.push(Record {
        irradiance: Vec3::new(f32::NAN, 0.0, 0.0),
        ..records[0]
    });
    let file = CacheFile {
        fingerprint: Fingerprint::of(&cache, USER),
        records,
    };
    let mut out = Vec::new();
    let error = file.write_to(&mut out).unwrap_err();
    assert!(
        matches!(error, PersistError::InvalidRecord { index: 2, .. }),
        "{error}"
    );
    assert!(out.is_empty());
    let error = file.insert_into(&cache, USER).unwrap_err();
    assert!(matches!(
        error,
        PersistError::InvalidRecord { index: 2, .. }
    ));
    assert!(cache.is_empty());
}

// ---------------------------------------------------------------------------------------
// Stale files

#[test]
fn stale_files_are_refused_and_insert_nothing() {
    let dir = TempDir::new("stale");
    let path = dir.file("cache.irc");
    let (saved, _) = filled(20);
    persist::save(&saved, &path, USER).unwrap();

    let stale: Vec<(&str, IrradianceCache, u64)> = vec![
        ("accuracy", builder().accuracy(0.15).build().unwrap(), USER),
        (
            "weight function",
            builder().weighting(Weighting::Ward(Ward)).build().unwrap(),
            USER,
        ),
        (
            "weight function",
            builder()
                .weighting(Weighting::TabellionLamorlette(
                    TabellionLamorlette::new(20f32.to_radians()).unwrap(),
                ))
                .build()
                .unwrap(),
            USER,
        ),
        (
            "weight function",
            builder()
                .weighting(Weighting::HatProduct(HatProduct::default()))
                .build()
                .unwrap(),
            USER,
        ),
        (
            "spacing heuristics",
            builder().neighbor_clamping(false).build().unwrap(),
            USER,
        ),
        (
            "spacing heuristics",
            builder()
                .distance(DistanceMeasure::Minimum)
                .build()
                .unwrap(),
            USER,
        ),
        (
            "spacing heuristics",
            builder()
                .limits(SpacingLimits::Pixels {
                    min: 1.5,
                    max: 12.0,
                })
                .build()
                .unwrap(),
            USER,
        ),
        (
            "scene bounds",
            IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(20.0)))
                .build()
                .unwrap(),
            USER,
        ),
        ("user fingerprint", cache(), USER + 1),
    ];
    for (part, target, user) in &stale {
        // A record already there must stay the only one.
        let point = QueryPoint::new(Vec3::splat(5.0), Vec3::Z);
        target
            .insert(&point, &HemisphereEstimate::uniform(Vec3::ONE, 1.0))
            .unwrap();
        let error = persist::load_into(target, &path, *user).unwrap_err();
        let PersistError::FingerprintMismatch { expected, found } = &error else {
            panic!("{part}: expected a fingerprint mismatch, got {error}");
        };
        assert_eq!(found.differing_parts(expected), [*part], "{error}");
        assert!(error.to_string().contains(part), "{error}");
        assert_eq!(target.len(), 1, "{part}");
        // The same check on a file already read.
        let file = persist::read_file(&path).unwrap();
        assert!(matches!(
            file.insert_into(target, *user),
            Err(PersistError::FingerprintMismatch { .. })
        ));
        assert_eq!(target.len(), 1, "{part}");
    }

    // Lookup-only parameters do not make a file stale.
    let lookup_only = [
        builder().second_pass_multiplier(1.2).build().unwrap(),
        builder().gradients(GradientTerms::NONE).build().unwrap(),
    ];
    for target in &lookup_only {
        let report = persist::load_into(target, &path, USER).unwrap();
        assert_eq!(report.inserted, saved.len());
    }
    // A weight function used directly, not through `Weighting`, has the same identity.
    let ward_file = dir.file("ward.irc");
    let through_enum = builder().weighting(Weighting::Ward(Ward)).build().unwrap();
    fill(&through_enum, &[]);
    persist::save(&through_enum, &ward_file, USER).unwrap();
    let direct = builder().weighting(Ward).build().unwrap();
    assert_eq!(
        persist::load_into(&direct, &ward_file, USER)
            .unwrap()
            .inserted,
        2
    );
}

#[test]
fn user_fingerprints_are_stable_and_sensitive() {
    // Fixed value: the hash must never change between releases or machines.
    assert_eq!(UserFingerprint::new().finish(), 0xCBF2_9CE4_8422_2325);
    let a = UserFingerprint::new().u32(16).u32(50).u64(7).finish();
    assert_eq!(a, UserFingerprint::new().u32(16).u32(50).u64(7).finish());
    assert_ne!(a, UserFingerprint::new().u32(16).u32(51).u64(7).finish());
    assert_ne!(a, UserFingerprint::new().u32(50).u32(16).u64(7).finish());
    // Length prefixes keep byte strings apart.
    assert_ne!(
        UserFingerprint::new().bytes(b"ab").bytes(b"c").finish(),
        UserFingerprint::new().bytes(b"a").bytes(b"bc").finish()
    );
}

// ---------------------------------------------------------------------------------------
// Truncation, corruption, hostile headers

#[test]
fn every_truncation_is_a_typed_error_and_inserts_nothing() {
    let dir = TempDir::new("truncated");
    let path = dir.file("cut.irc");
    let (_, bytes) = filled(24);
    let target = cache();
    let point = QueryPoint::new(Vec3::splat(5.0), Vec3::Z);
    target
        .insert(&point, &HemisphereEstimate::uniform(Vec3::ONE, 1.0))
        .unwrap();
    for len in 0..bytes.len() {
        let prefix = &bytes[..len];
        let error = persist::read_from(prefix).unwrap_err();
        assert!(matches!(error, PersistError::Truncated), "{len}: {error}");
        assert_eq!(
            persist::read_header(prefix).is_ok(),
            len >= HEADER_LEN,
            "{len}"
        );

        fs::write(&path, prefix).unwrap();
        let error = persist::load_into(&target, &path, USER).unwrap_err();
        assert!(matches!(error, PersistError::Truncated), "{len}: {error}");
        assert!(matches!(
            persist::read_file(&path),
            Err(PersistError::Truncated)
        ));
        assert_eq!(target.len(), 1, "{len}");
    }
    fs::write(&path, &bytes).unwrap();
    assert!(persist::load_into(&target, &path, USER).unwrap().inserted > 20);
}

#[derive(Clone, Debug)]
enum Corruption {
    FlipBit { at: usize, bit: u8 },
    Replace { at: usize, xor: u8 },
    Insert { at: usize, byte: u8 },
    Delete { at: usize },
    Overwrite { at: usize, bytes: Vec<u8> },
    Append { bytes: Vec<u8> },
}

impl Corruption {
    fn apply(&self, data: &mut Vec<u8>) {
        let wrap = |at: usize, len: usize| if len == 0 { 0 } else { at % len };
        match self {
            Self::FlipBit { at, bit } if !data.is_empty() => {
                let at = wrap(*at, data.len());
                data[at] ^= 1 << bit;
            }
            Self::Replace { at, xor } if !data.is_empty() => {
                let at = wrap(*at, data.len());
                data[at] ^= xor;
            }
            Self::Insert { at, byte } => data.insert(wrap(*at, data.len() + 1), *byte),
            Self::Delete { at } if !data.is_empty() => {
                data.remove(wrap(*at, data.len()));
            }
            Self::Overwrite { at, bytes } if !data.is_empty() => {
                let at = wrap(*at, data.len());
                let end = (at + bytes.len()).min(data.len());
                data[at..end].copy_from_slice(&bytes[..end - at]);
            }
            Self::Append { bytes } => data.extend_from_slice(bytes),
            _ => {}
        }
    }
}

/// Positions in the header, anywhere, and near the end.
fn position(len: usize) -> impl Strategy<Value = usize> {
    prop_oneof![0..HEADER_LEN, 0..len, len.saturating_sub(8)..len]
}

fn corruption(len: usize) -> impl Strategy<Value = Corruption> {
    prop_oneof![
        (position(len), 0u8..8).prop_map(|(at, bit)| Corruption::FlipBit { at, bit }),
        (position(len), 1u8..=255).prop_map(|(at, xor)| Corruption::Replace { at, xor }),
        (position(len + 1), any::<u8>()).prop_map(|(at, byte)| Corruption::Insert { at, byte }),
        position(len).prop_map(|at| Corruption::Delete { at }),
        (position(len), prop::collection::vec(any::<u8>(), 1..48))
            .prop_map(|(at, bytes)| Corruption::Overwrite { at, bytes }),
        prop::collection::vec(any::<u8>(), 1..8).prop_map(|bytes| Corruption::Append { bytes }),
    ]
}

#[test]
fn random_corruption_is_always_a_typed_error() {
    let (_, bytes) = filled(16);
    let target = cache();
    let mut runner = TestRunner::new(Config {
        cases: 12_000,
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = prop::collection::vec(corruption(bytes.len()), 1..4);
    runner
        .run(&strategy, |corruptions| {
            let mut data = bytes.clone();
            for c in &corruptions {
                c.apply(&mut data);
            }
            if data == bytes {
                return Ok(()); // the corruptions cancelled out
            }
            let result = persist::read_from(data.as_slice());
            prop_assert!(result.is_err(), "undetected: {corruptions:?}");
            // Nothing reaches the cache.
            let loaded = result.and_then(|file| file.insert_into(&target, USER));
            prop_assert!(loaded.is_err());
            prop_assert!(target.is_empty());
            Ok(())
        })
        .unwrap();
}

/// A header claiming `count` records, with a valid header checksum.
fn header_claiming(count: u64) -> Vec<u8> {
    let file = CacheFile {
        fingerprint: Fingerprint::of(&cache(), USER),
        records: Vec::new(),
    };
    let mut bytes = encode(&file);
    bytes.truncate(HEADER_LEN);
    bytes[72..80].copy_from_slice(&count.to_le_bytes());
    let checksum = crc32c(&bytes[..80]);
    bytes[80..84].copy_from_slice(&checksum.to_le_bytes());
    bytes
}

#[test]
fn huge_declared_record_counts_allocate_nothing_ahead() {
    let dir = TempDir::new("huge");
    let path = dir.file("huge.irc");
    // 2³² − 1 records would be 532 GB: pre-allocating them would abort the test.
    let mut bytes = header_claiming(MAX_RECORDS);
    bytes.extend_from_slice(&[0u8; 1000]);
    let header = persist::read_header(bytes.as_slice()).unwrap();
    assert_eq!(header.record_count, MAX_RECORDS);
    assert!(matches!(
        persist::read_from(bytes.as_slice()),
        Err(PersistError::Truncated)
    ));
    fs::write(&path, &bytes).unwrap();
    assert!(matches!(
        persist::read_file(&path),
        Err(PersistError::Truncated)
    ));
    let target = cache();
    assert!(matches!(
        persist::load_into(&target, &path, USER),
        Err(PersistError::Truncated)
    ));

    let bytes = header_claiming(MAX_RECORDS + 1);
    assert!(matches!(
        persist::read_from(bytes.as_slice()),
        Err(PersistError::TooManyRecords(n)) if n == MAX_RECORDS + 1
    ));
    // Fewer records than the header claims, then the checksum: truncated.
    let (cache, mut bytes) = filled(4);
    let count = cache.len() as u64 + 2;
    bytes[72..80].copy_from_slice(&count.to_le_bytes());
    let checksum = crc32c(&bytes[..80]);
    bytes[80..84].copy_from_slice(&checksum.to_le_bytes());
    assert!(matches!(
        persist::read_from(bytes.as_slice()),
        Err(PersistError::Truncated)
    ));
}

#[test]
fn foreign_and_future_files_are_named() {
    let (_, bytes) = filled(2);
    assert!(matches!(
        persist::read_from(&b"P6\n640 480\n255\n"[..]),
        Err(PersistError::BadMagic)
    ));
    let mut future = bytes.clone();
    future[8..12].copy_from_slice(&2u32.to_le_bytes());
    assert!(matches!(
        persist::read_from(future.as_slice()),
        Err(PersistError::UnsupportedVersion(2))
    ));
    let mut extra = bytes.clone();
    extra.push(0);
    assert!(matches!(
        persist::read_from(extra.as_slice()),
        Err(PersistError::TrailingData)
    ));
    let mut corrupt = bytes.clone();
    corrupt[HEADER_LEN + 5] ^= 0x10;
    assert!(matches!(
        persist::read_from(corrupt.as_slice()),
        Err(PersistError::ChecksumMismatch)
    ));
    let mut corrupt = bytes;
    corrupt[20] ^= 0x10;
    assert!(matches!(
        persist::read_from(corrupt.as_slice()),
        Err(PersistError::HeaderChecksumMismatch)
    ));
    // A device has no length to check against: read like any stream.
    #[cfg(unix)]
    assert!(matches!(
        persist::read_file("/dev/null"),
        Err(PersistError::Truncated)
    ));
    assert!(matches!(
        persist::read_file("/nonexistent/cache.irc"),
        Err(PersistError::Io(_))
    ));
}

// Atomic saves: unit tests in src/persist/atomic.rs.

// ---------------------------------------------------------------------------------------
// Merging

/// A render farm: every machine loads the same base cache and adds its own records, some
/// close enough to base records that neighbor clamping shrinks their R.
fn farm(machines: usize) -> (CacheFile, Vec<CacheFile>) {
    let farm_builder = || {
        builder().limits(SpacingLimits::World {
            min: 0.01,
            max: 0.2,
        })
    };
    let mut runner = TestRunner::deterministic();
    let base_inputs = draw(
        prop::collection::vec((clustered_point(), estimate()), 40),
        &mut runner,
    );
    let base_cache = farm_builder().build().unwrap();
    for (point, estimate) in &base_inputs {
        base_cache.insert(point, estimate).unwrap();
    }
    let base = snapshot(&base_cache);
    let files = (0..machines)
        .map(|_| {
            let machine = farm_builder().build().unwrap();
            base.insert_into(&machine, USER).unwrap();
            let own = draw(
                prop::collection::vec((clustered_point(), estimate()), 15),
                &mut runner,
            );
            for (point, estimate) in own {
                // Short rays: small R that clamps the neighbours.
                let close = HemisphereEstimate {
                    harmonic_mean_distance: 0.002,
                    minimum_distance: 0.001,
                    ..estimate
                };
                machine.insert(&point, &close).unwrap();
            }
            snapshot(&machine)
        })
        .collect();
    (base, files)
}

/// Sample identity as the merge documents it (everything but R, R' and ∇t E).
fn identity(r: &Record) -> Vec<u32> {
    let mut key = bits(r);
    key.drain(18..29); // translational gradient, R, R'
    key
}

fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for rest in permutations(n - 1) {
        for at in 0..=rest.len() {
            let mut p = rest.clone();
            p.insert(at, n - 1);
            out.push(p);
        }
    }
    out
}

#[test]
fn merges_are_deterministic_and_keep_the_smallest_radius() {
    let (base, files) = farm(3);
    // The farm is meaningful: copies of base records differ in R, and in ∇t E (gradient
    // scaling after R fell below Rmin).
    let mut copies: BTreeMap<Vec<u32>, Vec<Record>> = BTreeMap::new();
    for file in &files {
        for r in &file.records {
            copies.entry(identity(r)).or_default().push(*r);
        }
    }
    let shared: Vec<&Vec<Record>> = copies.values().filter(|c| c.len() > 1).collect();
    assert_eq!(shared.len(), base.records.len());
    assert!(shared.iter().any(|c| {
        c.iter()
            .any(|r| r.radius_unclamped != c[0].radius_unclamped)
    }));
    assert!(
        shared
            .iter()
            .any(|c| { c.iter().any(|r| bits(r)[18..27] != bits(&c[0])[18..27]) })
    );

    let merged: Vec<Vec<u8>> = permutations(files.len())
        .into_iter()
        .map(|order| {
            let report = persist::merge(order.iter().map(|&i| files[i].clone())).unwrap();
            assert_eq!(report.inputs, 3);
            assert_eq!(report.duplicates, 2 * base.records.len());
            encode(&report.file)
        })
        .collect();
    assert!(
        merged.iter().all(|m| *m == merged[0]),
        "order changed the merge"
    );

    let report = persist::merge(files.clone()).unwrap();
    let own: usize = files
        .iter()
        .map(|f| f.records.len() - base.records.len())
        .sum();
    assert_eq!(report.file.records.len(), base.records.len() + own);
    assert_eq!(
        report.records_read,
        files.iter().map(|f| f.records.len()).sum()
    );
    for r in &report.file.records {
        let group = &copies[&identity(r)];
        let smallest = group
            .iter()
            .min_by(|a, b| a.radius_unclamped.total_cmp(&b.radius_unclamped))
            .unwrap();
        assert_eq!(bits(r), bits(smallest), "not the copy with the smallest R");
    }

    // Records in another order inside the files, or a file given twice: the same result.
    let mut shuffled = files.clone();
    for f in &mut shuffled {
        f.records.reverse();
    }
    shuffled.push(files[1].clone());
    assert_eq!(encode(&persist::merge(shuffled).unwrap().file), merged[0]);

    // The merge loads into a cache, which re-runs neighbor clamping across machines.
    let target = builder()
        .limits(SpacingLimits::World {
            min: 0.01,
            max: 0.2,
        })
        .build()
        .unwrap();
    let loaded = report.file.insert_into(&target, USER).unwrap();
    assert_eq!(loaded.inserted, report.file.records.len());
    for r in target.records() {
        r.validate().unwrap();
    }
}

#[test]
fn merges_refuse_mixed_fingerprints_and_no_input() {
    let (_, files) = farm(2);
    let mut other = files[1].clone();
    other.fingerprint.user ^= 1;
    let error = persist::merge([files[0].clone(), other]).unwrap_err();
    assert!(
        matches!(error, PersistError::FingerprintMismatch { .. }),
        "{error}"
    );
    assert!(matches!(
        persist::merge(Vec::new()),
        Err(PersistError::NothingToMerge)
    ));
    let mut invalid = files[0].clone();
    invalid.records[1].radius_min = -1.0;
    assert!(matches!(
        persist::merge([invalid]),
        Err(PersistError::InvalidRecord { index: 1, .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Random copies of base records spread over files, each copy's R shrunk or not as
    /// neighbor clamping might have: the merge keeps, for every sample, the copy with the
    /// smallest R, whatever the order of files and records.
    #[test]
    fn merges_keep_one_best_copy_of_every_sample(
        spread in prop::collection::vec(
            (1u8..8, prop::collection::vec(0.0f32..1.0, 3)),
            20,
        ),
        order in Just((0..3).collect::<Vec<usize>>()).prop_shuffle(),
        seed in any::<u64>(),
    ) {
        let (base, _) = farm(0);
        let mut files: Vec<CacheFile> = (0..3)
            .map(|_| CacheFile { fingerprint: base.fingerprint, records: Vec::new() })
            .collect();
        let mut expected = Vec::new();
        for (original, (present, shrink)) in base.records.iter().zip(&spread) {
            let mut best = *original;
            for f in 0..3 {
                if present & (1 << f) == 0 {
                    continue;
                }
                let mut copy = *original;
                // A factor ≥ 0.5 keeps the original R.
                if shrink[f] < 0.5 {
                    reclamp(&mut copy, original.radius_unclamped * shrink[f]);
                }
                if copy.radius_unclamped < best.radius_unclamped {
                    best = copy;
                }
                files[f].records.push(copy);
            }
            expected.push(best);
        }
        // Shuffle the records inside each file with a simple seeded permutation.
        for (i, file) in files.iter_mut().enumerate() {
            let n = file.records.len();
            for j in (1..n).rev() {
                let k = (seed.rotate_left(i as u32 * 7 + j as u32) % (j as u64 + 1)) as usize;
                file.records.swap(j, k);
            }
        }
        let merged = persist::merge(order.iter().map(|&i| files[i].clone())).unwrap();
        let in_order = persist::merge(files.clone()).unwrap();
        prop_assert_eq!(encode(&merged.file), encode(&in_order.file));
        let mut got = all_bits(&merged.file.records);
        let mut want = all_bits(&expected);
        got.sort();
        want.sort();
        prop_assert_eq!(got, want);
    }
}
