//! The builder of an [`IrradianceCache`].

use crate::cache::IrradianceCache;
use crate::config::{
    BrightnessSpacing, CacheConfig, DistanceMeasure, ErrorControl, GradientTerms, OctreeParams,
    SpacingConfig, SpacingLimits,
};
use crate::error::ConfigError;
use crate::geometry::Aabb;
use crate::index::Octree;
use crate::weight::{WeightFunction, Weighting};

impl IrradianceCache<Weighting> {
    /// A builder with the default configuration for a scene inside `bounds`.
    pub fn builder(bounds: Aabb) -> CacheBuilder<Weighting> {
        CacheBuilder::new(bounds)
    }
}

/// Builds an [`IrradianceCache`]; every setter documents its default in [`CacheConfig`].
///
/// ```
/// use irradiance_cache::{Aabb, IrradianceCache, glam::Vec3};
/// use irradiance_cache::config::{SpacingLimits};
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
    octree: OctreeParams,
}

impl CacheBuilder<Weighting> {
    /// A builder with the default configuration for a scene inside `bounds`.
    #[must_use]
    pub fn new(bounds: Aabb) -> Self {
        Self {
            bounds,
            config: CacheConfig::default(),
            octree: OctreeParams::default(),
        }
    }
}

impl<W: WeightFunction> CacheBuilder<W> {
    /// Replaces the whole configuration.
    #[must_use]
    pub fn config<V: WeightFunction>(self, config: CacheConfig<V>) -> CacheBuilder<V> {
        CacheBuilder {
            bounds: self.bounds,
            config,
            octree: self.octree,
        }
    }

    /// The accuracy a.
    #[must_use]
    pub fn accuracy(mut self, accuracy: f32) -> Self {
        self.config.accuracy = accuracy;
        self
    }

    /// The second-pass multiplier on a.
    #[must_use]
    pub fn second_pass_multiplier(mut self, multiplier: f32) -> Self {
        self.config.second_pass_multiplier = multiplier;
        self
    }

    /// The contrast rule's threshold ([`CacheConfig::contrast_threshold`]); `None` turns it
    /// off.
    #[must_use]
    pub fn contrast_threshold(mut self, threshold: Option<f32>) -> Self {
        self.config.contrast_threshold = threshold;
        self
    }

    /// Brightness spacing ([`SpacingConfig::brightness`]); `None` turns it off.
    #[must_use]
    pub fn brightness_spacing(mut self, spacing: Option<BrightnessSpacing>) -> Self {
        self.config.spacing.brightness = spacing;
        self
    }

    /// The weight function: a [`Weighting`] or your own [`WeightFunction`].
    #[must_use]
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
                contrast_threshold: c.contrast_threshold,
            },
            octree: self.octree,
        }
    }

    /// Which gradients extrapolation uses.
    #[must_use]
    pub fn gradients(mut self, gradients: GradientTerms) -> Self {
        self.config.gradients = gradients;
        self
    }

    /// All insertion heuristics at once (brightness spacing included).
    #[must_use]
    pub fn spacing(mut self, spacing: SpacingConfig) -> Self {
        self.config.spacing = spacing;
        self
    }

    /// Split-sphere heuristics or Hessian-based error control.
    #[must_use]
    pub fn error_control(mut self, control: ErrorControl) -> Self {
        self.config.spacing.error_control = control;
        self
    }

    /// Harmonic-mean or minimum ray length for R.
    #[must_use]
    pub fn distance(mut self, distance: DistanceMeasure) -> Self {
        self.config.spacing.distance = distance;
        self
    }

    /// The gradient limit R = min(R, 1/‖∇t E/E‖).
    #[must_use]
    pub fn gradient_limit(mut self, on: bool) -> Self {
        self.config.spacing.gradient_limit = on;
        self
    }

    /// The spacing limits \[Rmin, Rmax\].
    #[must_use]
    pub fn limits(mut self, limits: SpacingLimits) -> Self {
        self.config.spacing.limits = limits;
        self
    }

    /// Scaling the translational gradient by R/R' when R < R'.
    #[must_use]
    pub fn gradient_scaling(mut self, on: bool) -> Self {
        self.config.spacing.gradient_scaling = on;
        self
    }

    /// Neighbor clamping.
    #[must_use]
    pub fn neighbor_clamping(mut self, on: bool) -> Self {
        self.config.spacing.neighbor_clamping = on;
        self
    }

    /// The octree's depth and growth limits (default [`OctreeParams::default`]).
    #[must_use]
    pub fn octree(mut self, params: OctreeParams) -> Self {
        self.octree = params;
        self
    }

    /// The cache, indexed by a PBRT-style octree with the [`octree`](Self::octree)
    /// parameters.
    ///
    /// # Errors
    /// [`ConfigError`] for invalid bounds or parameters ([`CacheConfig::validate`]).
    pub fn build(self) -> Result<IrradianceCache<W>, ConfigError> {
        let index = Octree::with_params(self.bounds, self.octree);
        IrradianceCache::with_index(self.bounds, self.config, index)
    }

    /// The cache's state over another index, for the crate's own comparisons.
    #[cfg(test)]
    pub(crate) fn build_core<I: crate::index::RecordIndex>(
        self,
    ) -> Result<crate::algorithm::CacheCore<W, I>, ConfigError> {
        let index = I::with_bounds(self.bounds);
        crate::algorithm::CacheCore::new(self.bounds, self.config, index)
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::index::RecordIndex;
    use crate::record::RecordId;

    #[test]
    fn octree_params_reach_the_index() {
        let bounds = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let params = OctreeParams {
            max_depth: 0,
            max_growth: 0,
        };
        let cache = IrradianceCache::builder(bounds)
            .octree(params)
            .build()
            .unwrap();
        // No growth allowed: a record far outside the root goes to the oversized list, and
        // depth 0 keeps every record at the root, so the tree never splits.
        cache.core().with_store(|store| {
            let mut index = store.index().clone();
            index.insert(RecordId(0), Vec3::splat(1e6), 0.1);
            index.insert(RecordId(1), Vec3::splat(0.5), 1e-4);
            assert_eq!(index.node_count(), 1);
            assert_eq!(index.bounds(), Octree::with_params(bounds, params).bounds());
        });
        let default = IrradianceCache::builder(bounds).build().unwrap();
        default.core().with_store(|store| {
            let mut index = store.index().clone();
            index.insert(RecordId(0), Vec3::splat(0.5), 1e-4);
            assert!(index.node_count() > 1);
        });
    }
}
