//! Why saving, loading or merging a cache file failed.

use std::{fmt, io};

use crate::error::CacheError;

use super::fingerprint::Fingerprint;

/// Why saving, loading or merging a cache file failed.
///
/// Every malformed input maps to one of these; none panics, and a failed load inserts
/// nothing (see [`super::CacheFile::insert_into`] for the one exception).
#[derive(Debug)]
#[non_exhaustive]
pub enum PersistError {
    /// Reading, writing, syncing or renaming failed.
    Io(io::Error),
    /// The data does not start with `super::MAGIC`: not a cache file.
    BadMagic,
    /// A format version this crate cannot read (it reads [`super::FORMAT_VERSION`]).
    UnsupportedVersion(u32),
    /// The data ends before the file does: a partial copy or an interrupted write.
    Truncated,
    /// The header's bytes do not match its checksum: the header is corrupt.
    HeaderChecksumMismatch,
    /// The file's bytes do not match its final checksum: the records are corrupt.
    ChecksumMismatch,
    /// More bytes follow the end of the file.
    TrailingData,
    /// The fingerprint holds a value no cache accepts (the text says which); a header with a
    /// valid checksum has it only if its writer was broken.
    InvalidFingerprint(&'static str),
    /// More records than a cache can hold ([`super::MAX_RECORDS`]).
    TooManyRecords(u64),
    /// A record breaks an invariant of `crate::Record::validate`.
    InvalidRecord {
        /// Its index in its file.
        index: usize,
        /// The invariant it breaks.
        reason: &'static str,
    },
    /// A stale cache: the file was made with other parameters than the cache it should
    /// fill (or, in [`super::merge`], than the first file).
    FingerprintMismatch {
        /// What the cache (or the first file) has.
        expected: Box<Fingerprint>,
        /// What the file has.
        found: Box<Fingerprint>,
    },
    /// [`super::merge`] was given no file.
    NothingToMerge,
    /// The cache refused a record after `inserted` of the file's records went in: it is
    /// full. Checked before the first insertion, so `inserted` is 0 unless other threads
    /// fill the cache at the same time.
    Insert {
        /// How many of the file's records were inserted.
        inserted: usize,
        /// The cache's error.
        error: CacheError,
    },
}

impl fmt::Display for PersistError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(e) => write!(f, "cache file I/O failed: {e}"),
            Self::BadMagic => f.write_str("not an irradiance cache file (bad magic bytes)"),
            Self::UnsupportedVersion(v) => write!(f, "unsupported cache file version {v}"),
            Self::Truncated => f.write_str("cache file is truncated"),
            Self::HeaderChecksumMismatch => f.write_str("cache file header is corrupt (checksum)"),
            Self::ChecksumMismatch => f.write_str("cache file is corrupt (checksum)"),
            Self::TrailingData => f.write_str("cache file has data after its end"),
            Self::InvalidFingerprint(why) => write!(f, "cache file fingerprint is invalid: {why}"),
            Self::TooManyRecords(n) => write!(f, "{n} records are more than a cache can hold"),
            Self::InvalidRecord { index, reason } => {
                write!(f, "cache file record {index} is invalid: {reason}")
            }
            Self::FingerprintMismatch { expected, found } => write!(
                f,
                "stale cache file: made with a different {} (file: {found}; expected: {expected})",
                found.differing_parts(expected).join(", ")
            ),
            Self::NothingToMerge => f.write_str("no cache file to merge"),
            Self::Insert { inserted, error } => {
                write!(f, "loading stopped after {inserted} records: {error}")
            }
        }
    }
}

impl std::error::Error for PersistError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io(e) => Some(e),
            Self::Insert { error, .. } => Some(error),
            _ => None,
        }
    }
}

impl From<io::Error> for PersistError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}
