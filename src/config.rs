//! Cache configuration and its documented defaults: [`CacheConfig`], set through the
//! [`CacheBuilder`](crate::CacheBuilder), and the types its fields take.

pub use crate::brightness::{BrightnessSpacing, ReferenceIrradiance, brightness_scale};
use crate::error::ConfigError;
pub use crate::index::OctreeParams;
pub use crate::record::GradientTerms;
pub use crate::spacing::{DistanceMeasure, ErrorControl, SpacingConfig, SpacingLimits};
pub use crate::weight::{
    HatProduct, TabellionLamorlette, Ward, WeightFunction, WeightVisitor, Weighting,
};

/// Everything that shapes records and lookups.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheConfig<W = Weighting> {
    /// The accuracy a (Ward et al. 1988): a record's footprint is a·R'. Smaller means more
    /// records and less error. Default 0.2.
    pub accuracy: f32,
    /// Multiplier on a for the second pass ([`crate::CacheMode::InterpolateAndFill`] and
    /// [`crate::CacheMode::ReadOnly`]): larger footprints smooth the interpolation once
    /// the first pass has filled the cache (the class: 1.1–1.8). Default 1.5.
    pub second_pass_multiplier: f32,
    /// The weight function. Default: [`Weighting::default`] (Tabellion & Lamorlette, 10°).
    pub weighting: W,
    /// Which gradients extrapolation uses. Default: both.
    pub gradients: GradientTerms,
    /// The insertion heuristics. Default: [`SpacingConfig::default`].
    pub spacing: SpacingConfig,
    /// The contrast rule (in the spirit of V-Ray's irradiance-map colour threshold), for
    /// queries with a pixel size: where the records the second pass will blend at a point
    /// disagree, the brightest more than (1 + t) times the darkest (mean of channels, each at
    /// its own position), a record within half a projected pixel answers alone (every mode),
    /// and without one the point is a miss of the first pass ([`crate::CacheMode::Fill`])
    /// and gets its own record. Where the irradiance changes within a record's footprint — a
    /// sharp indirect shadow, a concave corner held at Rmin — a pixel then takes its own value
    /// instead of a blend of both sides; at most about one record a pixel, nothing changes
    /// where neighbours agree, and the later passes never insert for it (docs/design.md).
    /// Only for records whose noise is well below t: noisy records disagree everywhere and
    /// the rule then makes a record of nearly every pixel (docs/tuning.md). Default `None`
    /// (off); 0.5 is a good value.
    pub contrast_threshold: Option<f32>,
    /// Brightness spacing ([`BrightnessSpacing`]): first-pass records closer together where
    /// the irradiance is above a reference, so a bright part of the image does not carry
    /// most of its squared error. Default `None` (a applies everywhere).
    pub brightness_spacing: Option<BrightnessSpacing>,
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
            brightness_spacing: None,
        }
    }
}

impl<W> CacheConfig<W> {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.accuracy.is_finite() && self.accuracy > 0.0) {
            return Err(ConfigError::InvalidAccuracy(self.accuracy));
        }
        let m = self.second_pass_multiplier;
        if !(m.is_finite() && m >= 1.0) {
            return Err(ConfigError::InvalidMultiplier(m));
        }
        if let Some(t) = self.contrast_threshold
            && !(t.is_finite() && t > 0.0)
        {
            return Err(ConfigError::InvalidContrastThreshold(t));
        }
        if let Some(b) = &self.brightness_spacing {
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
