//! Cache files: saving, loading and merging records, across frames and machines.
//!
//! A cache file (layout in `docs/file-format.md`) holds a cache's records, bit for bit,
//! behind a header with a [`Fingerprint`] of the parameters that shaped them, and ends in a
//! CRC-32C over everything. Loading verifies all of it before handing out a single record:
//! a truncated, corrupt, foreign or stale file is a typed [`PersistError`], never a panic
//! and never a partial load.
//!
//! * [`save`] / [`write_to`] — a cache's records to a file (atomically) or any writer;
//! * [`load_into`] — a file's records into a cache, refused if the file is stale;
//! * [`read_file`] / [`read_from`] / [`read_header`] — a file as a [`CacheFile`];
//! * [`merge`] — many machines' files into one, deterministically;
//! * `replace_atomically` — the temporary-file-and-rename primitive [`save`] uses.
//!
//! The free functions are the one way to save, write and load a cache; a [`CacheFile`] is
//! the file in memory (read, merged or built from records), with its own
//! [`save`](CacheFile::save), [`write_to`](CacheFile::write_to) and
//! [`insert_into`](CacheFile::insert_into).
//!
//! ```
//! use irradiance_cache::persist::{self, PersistError, UserFingerprint};
//! use irradiance_cache::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint, glam::Vec3};
//!
//! let bounds = Aabb::new(Vec3::ZERO, Vec3::splat(10.0));
//! let cache = IrradianceCache::builder(bounds).accuracy(0.2).build()?;
//! for i in 0..10 {
//!     let point = QueryPoint::new(Vec3::new(i as f32, 5.0, 0.0), Vec3::Z);
//!     cache.insert(&point, &HemisphereEstimate::uniform(Vec3::ONE, 2.0))?;
//! }
//! // Renderer-side parameters the cache cannot see (sampler cells, seed, …).
//! let user = UserFingerprint::new().u32(16).u32(50).u64(7).finish();
//!
//! let path = std::env::temp_dir().join(format!("doc-{}.irc", std::process::id()));
//! persist::save(&cache, &path, user)?;
//!
//! // Next frame, or another machine: the same parameters reuse the records...
//! let next = IrradianceCache::builder(bounds).accuracy(0.2).build()?;
//! let report = persist::load_into(&next, &path, user)?;
//! assert_eq!(report.inserted, 10);
//! assert_eq!(next.records(), cache.records());
//!
//! // ...other parameters refuse them as stale.
//! let finer = IrradianceCache::builder(bounds).accuracy(0.1).build()?;
//! let stale = persist::load_into(&finer, &path, user);
//! assert!(matches!(stale, Err(PersistError::FingerprintMismatch { .. })));
//! assert!(finer.is_empty());
//! # std::fs::remove_file(&path)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod atomic;
mod checksum;
mod error;
mod fingerprint;
mod format;
mod merge;
mod stream;

use std::fs::File;
use std::io::{BufReader, Read, Write};
use std::path::Path;

use crate::cache::IrradianceCache;
use crate::error::CacheError;
use crate::record::Record;
use crate::weight::WeightFunction;

use atomic::replace_atomically;
pub use error::PersistError;
pub use fingerprint::{Fingerprint, UserFingerprint, WeightFingerprint, WeightId};
pub use format::{FORMAT_VERSION, HEADER_LEN, Header, MAX_RECORDS};
use format::{RECORD_LEN, TRAILER_LEN};
pub use merge::{MergeReport, merge};

/// Buffer size for reading files.
const READ_BUFFER: usize = 1 << 16;

/// The content of a cache file: the fingerprint and the records, in cache order.
///
/// Files read by this module hold only records that pass [`Record::validate`]; writing and
/// inserting check it again, since the fields are public.
#[derive(Clone, Debug)]
pub struct CacheFile {
    /// The parameters the records were made with.
    pub fingerprint: Fingerprint,
    /// The records.
    pub records: Vec<Record>,
}

/// What [`load_into`] or [`CacheFile::insert_into`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadReport {
    /// How many records were inserted: all of the file's.
    pub inserted: usize,
}

impl CacheFile {
    /// A copy of `cache`'s records with its fingerprint (`user`: see [`Fingerprint`]).
    fn snapshot<W>(cache: &IrradianceCache<W>, user: u64) -> Self
    where
        W: WeightFunction + WeightFingerprint,
    {
        Self {
            fingerprint: Fingerprint::of(cache, user),
            records: cache.records(),
        }
    }

    /// The size of the encoded file in bytes.
    pub fn encoded_len(&self) -> u64 {
        let records = (self.records.len() as u64).saturating_mul(RECORD_LEN as u64);
        records.saturating_add((HEADER_LEN + TRAILER_LEN) as u64)
    }

    /// Writes the file to `out` (buffer it if writes are expensive) and flushes it.
    ///
    /// # Errors
    /// [`PersistError::InvalidFingerprint`], [`PersistError::InvalidRecord`] or
    /// [`PersistError::TooManyRecords`] before anything is written; [`PersistError::Io`]
    /// if writing fails.
    pub fn write_to(&self, out: impl Write) -> Result<(), PersistError> {
        stream::write_file(&self.fingerprint, &self.records, out)
    }

    /// Saves the file at `path` atomically (`replace_atomically`): an interrupted save
    /// leaves the previous file intact.
    ///
    /// # Errors
    /// As [`write_to`](Self::write_to), plus [`PersistError::Io`] for failing file
    /// operations.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), PersistError> {
        replace_atomically(path, |out| self.write_to(out))
    }

    /// Inserts every record into `cache` with [`IrradianceCache::insert_record`] (which
    /// runs neighbor clamping against the records already there), after checking the
    /// fingerprint against `cache`'s with `user`, every record, and that the cache has
    /// room for all of them. On error nothing was inserted, except as
    /// [`PersistError::Insert`] describes.
    ///
    /// # Errors
    /// [`PersistError::FingerprintMismatch`] for a stale file,
    /// [`PersistError::InvalidRecord`], [`PersistError::Insert`] when the cache is full.
    pub fn insert_into<W>(
        &self,
        cache: &IrradianceCache<W>,
        user: u64,
    ) -> Result<LoadReport, PersistError>
    where
        W: WeightFunction + WeightFingerprint,
    {
        check_fingerprint(&Fingerprint::of(cache, user), &self.fingerprint)?;
        stream::validate_records(&self.records)?;
        let free = MAX_RECORDS.saturating_sub(cache.len() as u64);
        if self.records.len() as u64 > free {
            return Err(PersistError::Insert {
                inserted: 0,
                error: CacheError::Full,
            });
        }
        for (inserted, record) in self.records.iter().enumerate() {
            cache
                .insert_record(*record)
                .map_err(|error| PersistError::Insert { inserted, error })?;
        }
        Ok(LoadReport {
            inserted: self.records.len(),
        })
    }
}

/// Saves `cache`'s records at `path` atomically, with its fingerprint and the caller's
/// `user` part (see [`Fingerprint`]). Records are copied first, so inserts by other
/// threads wait only for the copy, not for the disk.
///
/// # Errors
/// As [`CacheFile::save`].
pub fn save<W>(
    cache: &IrradianceCache<W>,
    path: impl AsRef<Path>,
    user: u64,
) -> Result<(), PersistError>
where
    W: WeightFunction + WeightFingerprint,
{
    CacheFile::snapshot(cache, user).save(path)
}

/// Writes `cache`'s records to `out` as a cache file (see [`save`]).
///
/// # Errors
/// As [`CacheFile::write_to`].
pub fn write_to<W>(
    cache: &IrradianceCache<W>,
    out: impl Write,
    user: u64,
) -> Result<(), PersistError>
where
    W: WeightFunction + WeightFingerprint,
{
    CacheFile::snapshot(cache, user).write_to(out)
}

/// Reads a whole cache file from `input`, which must end where the file ends, and verifies
/// it: magic, version, both checksums, the fingerprint's values and every record. Memory
/// is allocated as data arrives, never for a declared record count alone.
///
/// # Errors
/// [`PersistError::BadMagic`], [`PersistError::UnsupportedVersion`],
/// [`PersistError::Truncated`], [`PersistError::HeaderChecksumMismatch`],
/// [`PersistError::ChecksumMismatch`], [`PersistError::TrailingData`],
/// [`PersistError::InvalidFingerprint`], [`PersistError::TooManyRecords`],
/// [`PersistError::InvalidRecord`], [`PersistError::Io`].
pub fn read_from(mut input: impl Read) -> Result<CacheFile, PersistError> {
    let (header, checksum) = stream::read_header(&mut input)?;
    let records = stream::read_records(&mut input, &header, checksum, None)?;
    Ok(CacheFile {
        fingerprint: header.fingerprint,
        records,
    })
}

/// Reads and verifies only the header (the first `HEADER_LEN` bytes), e.g. to tell
/// whether a file is stale without reading its records.
///
/// # Errors
/// As [`read_from`], for the header's part.
pub fn read_header(input: impl Read) -> Result<Header, PersistError> {
    stream::read_header(input).map(|(header, _)| header)
}

/// Reads and verifies the cache file at `path` (see [`read_from`]); a length that does
/// not match the header's record count fails before the records are read.
///
/// # Errors
/// As [`read_from`].
pub fn read_file(path: impl AsRef<Path>) -> Result<CacheFile, PersistError> {
    read_file_checked(path.as_ref(), |_| Ok(()))
}

/// Loads the cache file at `path` into `cache`: refuses a stale file
/// ([`PersistError::FingerprintMismatch`], checked right after the header), verifies the
/// whole file, then inserts every record ([`CacheFile::insert_into`]). A bad file inserts
/// nothing.
///
/// # Errors
/// As [`read_file`] and [`CacheFile::insert_into`].
pub fn load_into<W>(
    cache: &IrradianceCache<W>,
    path: impl AsRef<Path>,
    user: u64,
) -> Result<LoadReport, PersistError>
where
    W: WeightFunction + WeightFingerprint,
{
    let expected = Fingerprint::of(cache, user);
    let file = read_file_checked(path.as_ref(), |header| {
        check_fingerprint(&expected, &header.fingerprint)
    })?;
    file.insert_into(cache, user)
}

/// [`read_file`], with `check_header` run on the verified header before the records are
/// read.
fn read_file_checked(
    path: &Path,
    check_header: impl FnOnce(&Header) -> Result<(), PersistError>,
) -> Result<CacheFile, PersistError> {
    let (mut input, len) = open(path)?;
    let (header, checksum) = stream::read_header(&mut input)?;
    check_header(&header)?;
    let remaining = len.map(|len| len.saturating_sub(HEADER_LEN as u64));
    let records = stream::read_records(&mut input, &header, checksum, remaining)?;
    Ok(CacheFile {
        fingerprint: header.fingerprint,
        records,
    })
}

/// Opens a file for reading, with its length if it is a regular file (a pipe or a device
/// has no length to check against).
fn open(path: &Path) -> Result<(BufReader<File>, Option<u64>), PersistError> {
    let file = File::open(path)?;
    let metadata = file.metadata()?;
    let len = metadata.is_file().then_some(metadata.len());
    Ok((BufReader::with_capacity(READ_BUFFER, file), len))
}

fn check_fingerprint(expected: &Fingerprint, found: &Fingerprint) -> Result<(), PersistError> {
    if expected == found {
        Ok(())
    } else {
        Err(PersistError::FingerprintMismatch {
            expected: Box::new(*expected),
            found: Box::new(*found),
        })
    }
}
