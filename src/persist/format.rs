//! The byte layout of format version 1 (see `docs/file-format.md`): pure encoding and
//! decoding of byte buffers, no I/O.

use glam::Vec3;

use crate::config::{DistanceMeasure, ErrorControl, SpacingConfig, SpacingLimits};
use crate::geometry::Aabb;
use crate::record::{Anisotropy, Gradient, Record};

use super::error::PersistError;
use super::fingerprint::{Fingerprint, WeightId};

/// The first eight bytes of every cache file: a non-ASCII byte (catches 7-bit transfers),
/// "IRC", CR LF (catches line-ending conversion), ^Z and LF — the PNG recipe.
pub const MAGIC: [u8; 8] = [0x89, b'I', b'R', b'C', b'\r', b'\n', 0x1A, b'\n'];

/// The format version this crate writes, and the only one it reads so far.
pub const FORMAT_VERSION: u32 = 1;

/// Bytes of the header: magic, version, fingerprint, record count and header checksum.
pub const HEADER_LEN: usize = 84;

/// Bytes of one record: 35 little-endian `f32`s.
pub const RECORD_LEN: usize = 140;

/// Bytes of the trailer: the CRC-32C of everything before it.
pub const TRAILER_LEN: usize = 4;

/// The most records a file may hold: as many as a cache can (ids are `u32`, `u32::MAX` is
/// never one).
pub const MAX_RECORDS: u64 = u32::MAX as u64;

/// Offset of the header checksum: it covers bytes `0..HEADER_CHECKSUM_AT`.
pub(super) const HEADER_CHECKSUM_AT: usize = 80;

const DISTANCE_HARMONIC_MEAN: u8 = 0;
const DISTANCE_MINIMUM: u8 = 1;
const CONTROL_SPLIT_SPHERE: u8 = 0;
const CONTROL_HESSIAN: u8 = 1;
const LIMITS_WORLD: u8 = 0;
const LIMITS_PIXELS: u8 = 1;
const SWITCH_GRADIENT_LIMIT: u8 = 1;
const SWITCH_GRADIENT_SCALING: u8 = 2;
const SWITCH_NEIGHBOR_CLAMPING: u8 = 4;
const KNOWN_SWITCHES: u8 =
    SWITCH_GRADIENT_LIMIT | SWITCH_GRADIENT_SCALING | SWITCH_NEIGHBOR_CLAMPING;

/// What a cache file's header says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    /// The parameters the records were made with.
    pub fingerprint: Fingerprint,
    /// How many records follow.
    pub record_count: u64,
}

/// The header's bytes, checksum included (`count` at most [`MAX_RECORDS`]).
pub(super) fn encode_header(fingerprint: &Fingerprint, count: u64) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN);
    out.extend_from_slice(&MAGIC);
    put_u32(&mut out, FORMAT_VERSION);
    put_f32(&mut out, fingerprint.accuracy);
    put_u32(&mut out, fingerprint.weight.kind);
    put_u64(&mut out, fingerprint.weight.parameters);
    encode_spacing(&mut out, &fingerprint.spacing);
    put_vec3(&mut out, fingerprint.bounds.min);
    put_vec3(&mut out, fingerprint.bounds.max);
    put_u64(&mut out, fingerprint.user);
    put_u64(&mut out, count);
    let checksum = super::checksum::crc32c(&out);
    put_u32(&mut out, checksum);
    out
}

fn encode_spacing(out: &mut Vec<u8>, spacing: &SpacingConfig) {
    out.push(match spacing.distance {
        DistanceMeasure::HarmonicMean => DISTANCE_HARMONIC_MEAN,
        DistanceMeasure::Minimum => DISTANCE_MINIMUM,
    });
    let (kind, min, max) = match spacing.limits {
        SpacingLimits::World { min, max } => (LIMITS_WORLD, min, max),
        SpacingLimits::Pixels { min, max } => (LIMITS_PIXELS, min, max),
    };
    out.push(kind);
    let switch = |on: bool, bit: u8| if on { bit } else { 0 };
    out.push(
        switch(spacing.gradient_limit, SWITCH_GRADIENT_LIMIT)
            | switch(spacing.gradient_scaling, SWITCH_GRADIENT_SCALING)
            | switch(spacing.neighbor_clamping, SWITCH_NEIGHBOR_CLAMPING),
    );
    out.push(match spacing.error_control {
        ErrorControl::SplitSphere => CONTROL_SPLIT_SPHERE,
        ErrorControl::Hessian => CONTROL_HESSIAN,
    });
    put_f32(out, min);
    put_f32(out, max);
}

/// Decodes the header fields after the version, from bytes `12..HEADER_CHECKSUM_AT`
/// (whose checksum has been verified).
pub(super) fn decode_header_fields(bytes: &[u8]) -> Result<Header, PersistError> {
    let mut d = Decoder::new(bytes);
    let accuracy = d.f32()?;
    let weight = WeightId {
        kind: d.u32()?,
        parameters: d.u64()?,
    };
    let distance = match d.u8()? {
        DISTANCE_HARMONIC_MEAN => DistanceMeasure::HarmonicMean,
        DISTANCE_MINIMUM => DistanceMeasure::Minimum,
        _ => return Err(PersistError::InvalidFingerprint("unknown distance measure")),
    };
    let limits_kind = d.u8()?;
    let switches = d.u8()?;
    if switches & !KNOWN_SWITCHES != 0 {
        return Err(PersistError::InvalidFingerprint("unknown spacing switch"));
    }
    let error_control = match d.u8()? {
        CONTROL_SPLIT_SPHERE => ErrorControl::SplitSphere,
        CONTROL_HESSIAN => ErrorControl::Hessian,
        _ => return Err(PersistError::InvalidFingerprint("unknown error control")),
    };
    let (min, max) = (d.f32()?, d.f32()?);
    let limits = match limits_kind {
        LIMITS_WORLD => SpacingLimits::World { min, max },
        LIMITS_PIXELS => SpacingLimits::Pixels { min, max },
        _ => {
            return Err(PersistError::InvalidFingerprint(
                "unknown kind of spacing limits",
            ));
        }
    };
    let spacing = SpacingConfig {
        error_control,
        distance,
        gradient_limit: switches & SWITCH_GRADIENT_LIMIT != 0,
        limits,
        gradient_scaling: switches & SWITCH_GRADIENT_SCALING != 0,
        neighbor_clamping: switches & SWITCH_NEIGHBOR_CLAMPING != 0,
        brightness: None,
    };
    // Not `Aabb::new`, which would silently reorder the corners.
    let bounds = Aabb {
        min: d.vec3()?,
        max: d.vec3()?,
    };
    let fingerprint = Fingerprint {
        accuracy,
        weight,
        spacing,
        bounds,
        user: d.u64()?,
    };
    fingerprint
        .validate()
        .map_err(PersistError::InvalidFingerprint)?;
    let record_count = d.u64()?;
    if record_count > MAX_RECORDS {
        return Err(PersistError::TooManyRecords(record_count));
    }
    d.finish()?;
    Ok(Header {
        fingerprint,
        record_count,
    })
}

/// Appends a record's [`RECORD_LEN`] bytes.
pub(super) fn encode_record(out: &mut Vec<u8>, r: &Record) {
    put_vec3(out, r.position);
    put_vec3(out, r.normal);
    put_vec3(out, r.irradiance);
    put_gradient(out, &r.rotational_gradient);
    put_gradient(out, &r.translational_gradient);
    for value in [r.radius_unclamped, r.radius, r.radius_min, r.radius_max] {
        put_f32(out, value);
    }
    // A spherical record writes an all-zero anisotropy (ratio 0 is never valid otherwise).
    let (axis, ratio) = r
        .anisotropy
        .map_or((Vec3::ZERO, 0.0), |a| (a.minor_axis, a.ratio));
    put_vec3(out, axis);
    put_f32(out, ratio);
}

/// Decodes one record from exactly [`RECORD_LEN`] bytes (not validated).
pub(super) fn decode_record(bytes: &[u8]) -> Result<Record, PersistError> {
    let mut d = Decoder::new(bytes);
    let record = Record {
        position: d.vec3()?,
        normal: d.vec3()?,
        irradiance: d.vec3()?,
        rotational_gradient: d.gradient()?,
        translational_gradient: d.gradient()?,
        radius_unclamped: d.f32()?,
        radius: d.f32()?,
        radius_min: d.f32()?,
        radius_max: d.f32()?,
        anisotropy: None,
    };
    let (minor_axis, ratio) = (d.vec3()?, d.f32()?);
    d.finish()?;
    // All-zero bits mark a spherical record (ratio 0 is never valid for an ellipse).
    let spherical = ratio.to_bits() == 0 && minor_axis.to_array().iter().all(|v| v.to_bits() == 0);
    Ok(Record {
        anisotropy: (!spherical).then_some(Anisotropy { minor_axis, ratio }),
        ..record
    })
}

fn put_u32(out: &mut Vec<u8>, value: u32) {
    out.extend_from_slice(&value.to_le_bytes());
}

fn put_u64(out: &mut Vec<u8>, value: u64) {
    out.extend_from_slice(&value.to_le_bytes());
}

/// `f32`s are stored bit for bit: −0.0, infinities and subnormals survive.
fn put_f32(out: &mut Vec<u8>, value: f32) {
    put_u32(out, value.to_bits());
}

fn put_vec3(out: &mut Vec<u8>, v: Vec3) {
    for value in v.to_array() {
        put_f32(out, value);
    }
}

fn put_gradient(out: &mut Vec<u8>, gradient: &Gradient) {
    for v in gradient {
        put_vec3(out, *v);
    }
}

/// Reads little-endian values from the front of a byte slice. Running out of bytes is
/// [`PersistError::Truncated`], never a panic.
pub(super) struct Decoder<'a> {
    rest: &'a [u8],
}

impl<'a> Decoder<'a> {
    pub(super) fn new(bytes: &'a [u8]) -> Self {
        Self { rest: bytes }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], PersistError> {
        let (head, rest) = self
            .rest
            .split_first_chunk::<N>()
            .ok_or(PersistError::Truncated)?;
        self.rest = rest;
        Ok(*head)
    }

    fn u8(&mut self) -> Result<u8, PersistError> {
        Ok(self.take::<1>()?[0])
    }

    pub(super) fn u32(&mut self) -> Result<u32, PersistError> {
        self.take().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Result<u64, PersistError> {
        self.take().map(u64::from_le_bytes)
    }

    fn f32(&mut self) -> Result<f32, PersistError> {
        self.u32().map(f32::from_bits)
    }

    fn vec3(&mut self) -> Result<Vec3, PersistError> {
        Ok(Vec3::new(self.f32()?, self.f32()?, self.f32()?))
    }

    fn gradient(&mut self) -> Result<Gradient, PersistError> {
        Ok([self.vec3()?, self.vec3()?, self.vec3()?])
    }

    /// Checks that every byte was used (a layout bug otherwise, reported as trailing data).
    fn finish(self) -> Result<(), PersistError> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(PersistError::TrailingData)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::CacheConfig;
    use crate::weight::Weighting;

    #[test]
    fn header_and_record_lengths_match_the_layout() {
        let config = CacheConfig::<Weighting>::default();
        let fingerprint = Fingerprint::from_config(&config, Aabb::new(Vec3::ZERO, Vec3::ONE), 7);
        let header = encode_header(&fingerprint, 3);
        assert_eq!(header.len(), HEADER_LEN);
        let decoded = decode_header_fields(&header[12..HEADER_CHECKSUM_AT]).unwrap();
        assert_eq!(decoded.fingerprint, fingerprint);
        assert_eq!(decoded.record_count, 3);

        let record = Record {
            position: Vec3::new(-0.0, 1.0, 2.0),
            normal: Vec3::Z,
            irradiance: Vec3::ONE,
            rotational_gradient: [Vec3::X; 3],
            translational_gradient: [Vec3::Y; 3],
            radius_unclamped: f32::INFINITY,
            radius: 2.0,
            radius_min: 1.0,
            radius_max: 2.0,
            anisotropy: None,
        };
        let mut bytes = Vec::new();
        encode_record(&mut bytes, &record);
        assert_eq!(bytes.len(), RECORD_LEN);
        let back = decode_record(&bytes).unwrap();
        assert_eq!(back.position.x.to_bits(), (-0.0f32).to_bits());
        assert_eq!(back, record);
        let elliptical = Record {
            anisotropy: Some(Anisotropy {
                minor_axis: Vec3::X,
                ratio: 0.5,
            }),
            ..record
        };
        let mut bytes = Vec::new();
        encode_record(&mut bytes, &elliptical);
        assert_eq!(decode_record(&bytes).unwrap(), elliptical);
        assert!(matches!(
            decode_record(&bytes[1..]),
            Err(PersistError::Truncated)
        ));
    }
}
