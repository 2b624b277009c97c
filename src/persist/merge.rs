//! Merging cache files from many machines into one.

use std::cmp::Ordering;

use glam::Vec3;

use crate::record::Record;

use super::CacheFile;
use super::error::PersistError;
use super::format::MAX_RECORDS;
use super::stream::validate_records;

/// The result of [`merge`].
#[derive(Clone, Debug)]
pub struct MergeReport {
    /// The merged file.
    pub file: CacheFile,
    /// How many files were merged.
    pub inputs: usize,
    /// How many records they held together.
    pub records_read: usize,
    /// How many of those were copies of another record and were dropped.
    pub duplicates: usize,
}

/// Merges cache files made with the same fingerprint (e.g. by the machines of a render farm
/// that all started from the same base cache) into one.
///
/// # The rule
/// * **Sample identity.** Two records are copies of one sample when they agree bit for bit
///   in everything fixed when the hemisphere was sampled: position, normal, irradiance,
///   rotational gradient, Rmin and Rmax, and the ellipse of a Hessian record (its minor axis
///   and ratio, fixed by the sampled Hessian). The unclamped radius R, the clamped R' and the
///   translational gradient are left out: neighbor clamping lowers R in each process
///   independently, which re-derives R' and, with gradient scaling, rescales the
///   translational gradient by min(1, R/R').
/// * **Smallest R wins.** Of the copies, the one with the smallest R is kept, whole: its R'
///   and translational gradient were derived from that R by the same re-clamp that made
///   them, so the record stays consistent. Every
///   bound neighbor clamping put on R is a triangle inequality over real ray lengths, so the
///   smallest R is the best-informed one. Copies with the same R are ordered by all their
///   bits, so the choice never depends on the input order.
/// * **Canonical order.** The result is sorted by sample identity. It is therefore the same,
///   bit for bit, whatever the order of `files` (and of the records inside them).
///
/// Records of different machines that never met were not clamped against each other;
/// [`CacheFile::insert_into`] runs neighbor clamping again as it inserts them, so the
/// loaded cache satisfies it across machines too.
///
/// # Errors
/// [`PersistError::NothingToMerge`] for no files; [`PersistError::FingerprintMismatch`]
/// when a file's fingerprint differs from the first one's; [`PersistError::InvalidRecord`]
/// (index within its file) for a record that breaks an invariant;
/// [`PersistError::TooManyRecords`] when the result would not fit a cache.
pub fn merge(files: impl IntoIterator<Item = CacheFile>) -> Result<MergeReport, PersistError> {
    let mut files = files.into_iter();
    let first = files.next().ok_or(PersistError::NothingToMerge)?;
    let fingerprint = first.fingerprint;
    validate_records(&first.records)?;
    let mut records = first.records;
    let mut inputs = 1;
    for file in files {
        if file.fingerprint != fingerprint {
            return Err(PersistError::FingerprintMismatch {
                expected: Box::new(fingerprint),
                found: Box::new(file.fingerprint),
            });
        }
        validate_records(&file.records)?;
        records.extend_from_slice(&file.records);
        inputs += 1;
    }
    let records_read = records.len();
    records.sort_unstable_by(merge_order);
    records.dedup_by(|later, kept| sample_identity(later) == sample_identity(kept));
    if records.len() as u64 > MAX_RECORDS {
        return Err(PersistError::TooManyRecords(records.len() as u64));
    }
    Ok(MergeReport {
        duplicates: records_read - records.len(),
        file: CacheFile {
            fingerprint,
            records,
        },
        inputs,
        records_read,
    })
}

/// Sample identity, then smallest R, then all bits: a total order on distinct records in
/// which the copy to keep comes first.
fn merge_order(a: &Record, b: &Record) -> Ordering {
    sample_identity(a)
        .cmp(&sample_identity(b))
        .then(a.radius_unclamped.total_cmp(&b.radius_unclamped))
        .then_with(|| all_bits(a).cmp(&all_bits(b)))
}

/// The bits fixed when the record's hemisphere was sampled: position, normal, irradiance
/// and rotational gradient, then Rmin and Rmax, then the ellipse (minor axis and ratio; a
/// sphere sorts first).
type SampleIdentity = ([[u32; 3]; 6], [u32; 2], Option<([u32; 3], u32)>);

fn sample_identity(r: &Record) -> SampleIdentity {
    let [g0, g1, g2] = r.rotational_gradient;
    let vectors = [r.position, r.normal, r.irradiance, g0, g1, g2];
    (
        vectors.map(vec3_bits),
        [r.radius_min.to_bits(), r.radius_max.to_bits()],
        r.anisotropy
            .map(|a| (vec3_bits(a.minor_axis), a.ratio.to_bits())),
    )
}

/// Every field's bits: the identity, the translational gradient, R and R'.
fn all_bits(r: &Record) -> (SampleIdentity, [[u32; 3]; 3], [u32; 2]) {
    (
        sample_identity(r),
        r.translational_gradient.map(vec3_bits),
        [r.radius_unclamped.to_bits(), r.radius.to_bits()],
    )
}

fn vec3_bits(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}
