//! Cache configuration, its documented defaults, and the builder.

use crate::cache::IrradianceCache;
use crate::error::ConfigError;
use crate::geometry::Aabb;
use crate::index::{Octree, RecordIndex};
use crate::record::GradientTerms;
use crate::spacing::{DistanceMeasure, ErrorControl, SpacingConfig, SpacingLimits};
use crate::weight::{WeightFunction, Weighting};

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
}

impl Default for CacheConfig<Weighting> {
    fn default() -> Self {
        Self {
            accuracy: 0.2,
            second_pass_multiplier: 1.5,
            weighting: Weighting::default(),
            gradients: GradientTerms::BOTH,
            spacing: SpacingConfig::default(),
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
        self.spacing.limits.validate()
    }

    /// The largest accuracy any lookup uses: a · `second_pass_multiplier`. Records are
    /// indexed with their support at this accuracy.
    pub fn max_lookup_accuracy(&self) -> f32 {
        self.accuracy * self.second_pass_multiplier
    }
}

/// Builds an [`IrradianceCache`]; every setter documents its default in [`CacheConfig`].
///
/// ```
/// use irradiance_cache::{Aabb, IrradianceCache, SpacingLimits, glam::Vec3};
/// let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
///     .accuracy(0.15)
///     .limits(SpacingLimits::World { min: 0.01, max: 0.5 })
///     .neighbor_clamping(false)
///     .build()
///     .unwrap();
/// assert_eq!(cache.config().accuracy, 0.15);
/// ```
#[derive(Clone, Debug)]
pub struct CacheBuilder<W = Weighting> {
    bounds: Aabb,
    config: CacheConfig<W>,
}

impl CacheBuilder<Weighting> {
    /// A builder with the default configuration for a scene inside `bounds`.
    pub fn new(bounds: Aabb) -> Self {
        Self {
            bounds,
            config: CacheConfig::default(),
        }
    }
}

impl<W: WeightFunction> CacheBuilder<W> {
    /// Replaces the whole configuration.
    pub fn config<V: WeightFunction>(self, config: CacheConfig<V>) -> CacheBuilder<V> {
        CacheBuilder {
            bounds: self.bounds,
            config,
        }
    }

    /// The accuracy a.
    pub fn accuracy(mut self, accuracy: f32) -> Self {
        self.config.accuracy = accuracy;
        self
    }

    /// The second-pass multiplier on a.
    pub fn second_pass_multiplier(mut self, multiplier: f32) -> Self {
        self.config.second_pass_multiplier = multiplier;
        self
    }

    /// The weight function: a [`Weighting`] or your own [`WeightFunction`].
    pub fn weighting<V: WeightFunction>(self, weighting: V) -> CacheBuilder<V> {
        let c = self.config;
        CacheBuilder {
            bounds: self.bounds,
            config: CacheConfig {
                accuracy: c.accuracy,
                second_pass_multiplier: c.second_pass_multiplier,
                weighting,
                gradients: c.gradients,
                spacing: c.spacing,
            },
        }
    }

    /// Which gradients extrapolation uses.
    pub fn gradients(mut self, gradients: GradientTerms) -> Self {
        self.config.gradients = gradients;
        self
    }

    /// All insertion heuristics at once.
    pub fn spacing(mut self, spacing: SpacingConfig) -> Self {
        self.config.spacing = spacing;
        self
    }

    /// Split-sphere heuristics or Hessian-based error control.
    pub fn error_control(mut self, control: ErrorControl) -> Self {
        self.config.spacing.error_control = control;
        self
    }

    /// Harmonic-mean or minimum ray length for R.
    pub fn distance(mut self, distance: DistanceMeasure) -> Self {
        self.config.spacing.distance = distance;
        self
    }

    /// The gradient limit R = min(R, 1/‖∇t E/E‖).
    pub fn gradient_limit(mut self, on: bool) -> Self {
        self.config.spacing.gradient_limit = on;
        self
    }

    /// The spacing limits \[Rmin, Rmax\].
    pub fn limits(mut self, limits: SpacingLimits) -> Self {
        self.config.spacing.limits = limits;
        self
    }

    /// Scaling the translational gradient by R/R' when R < R'.
    pub fn gradient_scaling(mut self, on: bool) -> Self {
        self.config.spacing.gradient_scaling = on;
        self
    }

    /// Neighbor clamping.
    pub fn neighbor_clamping(mut self, on: bool) -> Self {
        self.config.spacing.neighbor_clamping = on;
        self
    }

    /// The cache, indexed by the PBRT-style [`Octree`].
    pub fn build(self) -> Result<IrradianceCache<W, Octree>, ConfigError> {
        IrradianceCache::new(self.bounds, self.config)
    }

    /// The cache over another spatial index (for tests and benchmarks).
    pub fn build_with_index<I: RecordIndex>(self) -> Result<IrradianceCache<W, I>, ConfigError> {
        IrradianceCache::new(self.bounds, self.config)
    }
}
