//! Cache configuration and its documented defaults: [`CacheConfig`], set through the
//! [`CacheBuilder`](crate::CacheBuilder), and the types its fields take.

mod brightness;
mod octree;
mod spacing;

pub use brightness::{BrightnessSpacing, ReferenceIrradiance};
pub use octree::OctreeParams;
pub use spacing::{DistanceMeasure, ErrorControl, SpacingConfig, SpacingLimits};

use crate::error::ConfigError;
pub use crate::record::GradientTerms;
pub use crate::weight::{HatProduct, TabellionLamorlette, Ward, WeightFunction, Weighting};

/// Everything that shapes records and lookups.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheConfig<W = Weighting> {
    /// The accuracy a (Ward et al. 1988): a record's footprint is a·R'. Smaller means more
    /// records and less error. Default 0.2.
    pub accuracy: f32,
    /// Multiplier on a for the second pass ([`crate::CacheMode::InterpolateAndFill`] and
    /// [`crate::CacheMode::InterpolateAndSample`]): larger footprints smooth the
    /// interpolation once the first pass has filled the cache (the class: 1.1–1.8). Default
    /// 1.5.
    pub second_pass_multiplier: f32,
    /// The weight function. Default: [`Weighting::default`] (Tabellion & Lamorlette, 10°).
    pub weighting: W,
    /// Which gradients extrapolation uses. Default: both.
    pub gradients: GradientTerms,
    /// The insertion heuristics and brightness spacing. Default: [`SpacingConfig::default`].
    pub spacing: SpacingConfig,
    /// The contrast rule's threshold t, for queries with a pixel size: where the records the
    /// second pass will blend at a point disagree, the brightest more than (1 + t) times the
    /// darkest (mean of channels, each at its own position), a record within half a
    /// projected pixel answers alone (every mode), and without one the point is a miss of
    /// the first pass ([`crate::CacheMode::Fill`]) and gets its own record; the later passes
    /// never insert for it (docs/design.md). Must be finite and positive; meant for records
    /// whose noise is well below t (docs/tuning.md). Default `None` (off).
    pub contrast_threshold: Option<f32>,
}

impl Default for CacheConfig<Weighting> {
    fn default() -> Self {
        Self {
            accuracy: 0.2,
            second_pass_multiplier: 1.5,
            weighting: Weighting::default(),
            gradients: GradientTerms::BOTH,
            spacing: SpacingConfig::default(),
            contrast_threshold: None,
        }
    }
}

impl<W> CacheConfig<W> {
    /// Checks every parameter.
    ///
    /// # Errors
    /// The [`ConfigError`] of the first invalid parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.accuracy.is_finite() && self.accuracy > 0.0) {
            return Err(ConfigError::InvalidAccuracy(self.accuracy));
        }
        let m = self.second_pass_multiplier;
        // a · m must stay finite: it is the accuracy of every second-pass lookup.
        if !(m.is_finite() && m >= 1.0 && (self.accuracy * m).is_finite()) {
            return Err(ConfigError::InvalidMultiplier(m));
        }
        if let Some(t) = self.contrast_threshold
            && !(t.is_finite() && t > 0.0)
        {
            return Err(ConfigError::InvalidContrastThreshold(t));
        }
        if let Some(b) = &self.spacing.brightness {
            b.validate()?;
        }
        self.spacing.limits.validate()
    }

    /// The largest accuracy any lookup uses: a · `second_pass_multiplier`. Records are
    /// indexed with their support at this accuracy.
    pub fn max_lookup_accuracy(&self) -> f32 {
        self.accuracy * self.second_pass_multiplier
    }
}
