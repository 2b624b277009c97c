//! Typed errors. Bad input never panics and never reaches an output as NaN or infinity.

use std::fmt;

/// A query the cache cannot use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum QueryError {
    /// A position coordinate is NaN or infinite.
    NonFinitePosition,
    /// The normal is zero or not finite.
    DegenerateNormal,
    /// The accuracy given to [`crate::IrradianceCache::lookup_with_accuracy`] is not finite and
    /// positive.
    InvalidAccuracy,
}

impl fmt::Display for QueryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinitePosition => "query position is not finite",
            Self::DegenerateNormal => "query normal is zero or not finite",
            Self::InvalidAccuracy => "lookup accuracy is not finite and positive",
        })
    }
}

impl std::error::Error for QueryError {}

/// A hemisphere estimate that cannot become a record.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum EstimateError {
    /// An irradiance channel is NaN or infinite.
    NonFiniteIrradiance,
    /// The distance that sets the record radius is NaN.
    NanDistance,
    /// Every ray of the estimate was dropped — its radiance NaN or infinite, or its distance
    /// NaN (a ray the caster could not trace): the estimate reports
    /// [`invalid_samples`](crate::HemisphereEstimate::invalid_samples) but a
    /// [`ray_count`](crate::HemisphereEstimate::ray_count) of 0.
    NoValidRays,
}

impl fmt::Display for EstimateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFiniteIrradiance => "estimated irradiance is NaN or infinite",
            Self::NanDistance => "estimated ray distance is NaN",
            Self::NoValidRays => "every ray's radiance was NaN or infinite or its distance NaN",
        })
    }
}

impl std::error::Error for EstimateError {}

/// Why a lookup or an insertion failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CacheError {
    /// The query was rejected.
    Query(QueryError),
    /// The sampler's estimate was rejected.
    Estimate(EstimateError),
    /// A record given to [`crate::IrradianceCache::insert_record`] breaks an invariant
    /// (the text says which).
    InvalidRecord(&'static str),
    /// The cache holds the maximum number of records (2³² − 1).
    Full,
}

impl fmt::Display for CacheError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Query(e) => write!(f, "invalid query: {e}"),
            Self::Estimate(e) => write!(f, "invalid estimate: {e}"),
            Self::InvalidRecord(why) => write!(f, "invalid record: {why}"),
            Self::Full => f.write_str("the cache holds the maximum number of records"),
        }
    }
}

impl std::error::Error for CacheError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Query(e) => Some(e),
            Self::Estimate(e) => Some(e),
            Self::InvalidRecord(_) | Self::Full => None,
        }
    }
}

impl From<QueryError> for CacheError {
    fn from(e: QueryError) -> Self {
        Self::Query(e)
    }
}

impl From<EstimateError> for CacheError {
    fn from(e: EstimateError) -> Self {
        Self::Estimate(e)
    }
}

/// A configuration the cache refuses.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ConfigError {
    /// The scene bounds are not finite, inverted, or of zero size.
    InvalidBounds,
    /// The accuracy `a` must be finite and positive.
    InvalidAccuracy(f32),
    /// The second-pass multiplier on `a` must be finite and ≥ 1, with a · multiplier finite.
    InvalidMultiplier(f32),
    /// The contrast threshold, when set, must be finite and positive.
    InvalidContrastThreshold(f32),
    /// Brightness spacing needs a fixed reference irradiance that is finite and positive and
    /// a least scale in (0, 1].
    InvalidBrightnessSpacing,
    /// Spacing limits must be finite, positive and `min <= max`.
    InvalidSpacingLimits {
        /// The lower limit given.
        min: f32,
        /// The upper limit given.
        max: f32,
    },
    /// A weight-function parameter is out of range.
    InvalidWeight(&'static str),
    /// A hemisphere sampler parameter is out of range (the text says which).
    InvalidSampler(&'static str),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidBounds => f.write_str("scene bounds must be finite with positive size"),
            Self::InvalidAccuracy(a) => write!(f, "accuracy must be finite and > 0, got {a}"),
            Self::InvalidMultiplier(m) => {
                write!(
                    f,
                    "second-pass multiplier must be finite and >= 1 (and a * it finite), got {m}"
                )
            }
            Self::InvalidContrastThreshold(t) => {
                write!(f, "contrast threshold must be finite and > 0, got {t}")
            }
            Self::InvalidBrightnessSpacing => write!(
                f,
                "brightness spacing needs a finite, positive reference and a least scale in (0, 1]"
            ),
            Self::InvalidSpacingLimits { min, max } => write!(
                f,
                "spacing limits must be finite, positive and min <= max, got [{min}, {max}]"
            ),
            Self::InvalidWeight(what) => write!(f, "invalid weight parameter: {what}"),
            Self::InvalidSampler(what) => write!(f, "invalid sampler parameter: {what}"),
        }
    }
}

impl std::error::Error for ConfigError {}
