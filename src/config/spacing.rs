//! How records are spaced: the switches of the insertion pipeline and their limits.

use super::BrightnessSpacing;
use crate::error::ConfigError;

/// Which ray length sets the radius R.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum DistanceMeasure {
    /// Harmonic mean of the ray lengths (Ward 1988): smooth, the classical choice.
    #[default]
    HarmonicMean,
    /// Minimum ray length, grazing rays excluded (Tabellion & Lamorlette 2004; Mitsuba):
    /// denser records near small occluders.
    Minimum,
}

/// Which model sets a new record's radius (steps 1–2 of the pipeline).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorControl {
    /// Ward's split-sphere model with the class's heuristics: R from the ray lengths
    /// ([`DistanceMeasure`]), limited by the gradient.
    #[default]
    SplitSphere,
    /// Second-order error control (Schwarzhaupt, Jensen & Jarosz 2012, as in Radiance since
    /// 4.2): an elliptical record whose semi-axes follow the eigen-decomposition of the
    /// tangent-plane Hessian of the relative irradiance,
    ///
    /// rᵢ = (4 S² / |λᵢ|)^{1/4},
    ///
    /// S the scene size (the fourth root comes from bounding the error *integrated* over the
    /// record's area, ∝ λ r⁴; S² makes it independent of the scene's units). Each semi-axis is
    /// then capped by the translational gradient along it (rᵢ ≤ E_c/|∇t E_c · uᵢ|), the
    /// anisotropy limited to 2:1, R = the major semi-axis clamped to \[Rmin, Rmax\] as usual, and
    /// the gradient capped so that it changes no channel by more than 100% over the ellipse.
    /// Neighbor clamping and the pixel limits act on the major semi-axis, the ellipse keeping
    /// its shape. Needs estimates that carry a Hessian ([`crate::StratifiedParams::hessian`]);
    /// an estimate without one falls back to the split sphere.
    Hessian,
}

/// The limits \[Rmin, Rmax\] that clamp R to R'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpacingLimits {
    /// Fractions of the scene size (the longest edge of the scene bounds):
    /// Rmin = `min`·S, Rmax = `max`·S. Radiance and Mitsuba use Rmax = 64·Rmin.
    World {
        /// Rmin as a fraction of the scene size.
        min: f32,
        /// Rmax as a fraction of the scene size.
        max: f32,
    },
    /// Multiples of the query's projected pixel size s (Tabellion & Lamorlette 2004):
    /// Rmin = `min`·s, Rmax = `max`·s, with Rmax at most the scene size. The record's footprint
    /// a·R' then spans a·`min` to a·`max` pixels: the defaults (7.5, 50) give Tabellion &
    /// Lamorlette's 1.5 to 10 pixels at a = 0.2, and the accuracy still scales the density
    /// everywhere, also where the limits are in force.
    ///
    /// Queries without a pixel size fall back to [`SpacingLimits::WORLD_DEFAULT`].
    Pixels {
        /// Rmin, in projected pixels.
        min: f32,
        /// Rmax, in projected pixels.
        max: f32,
    },
}

impl SpacingLimits {
    /// World-space default: Rmin = 0.005·S, Rmax = 64·Rmin = 0.32·S (the Radiance/Mitsuba ratio).
    pub const WORLD_DEFAULT: Self = Self::World {
        min: 0.005,
        max: 0.32,
    };
    /// Pixel default: R' between 7.5 and 50 pixels, footprints a·R' between 1.5 and 10 pixels
    /// at the default a = 0.2 (Tabellion & Lamorlette 2004).
    pub const PIXELS_DEFAULT: Self = Self::Pixels {
        min: 7.5,
        max: 50.0,
    };

    /// Checks that both limits are finite, positive and ordered.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let (min, max) = match *self {
            Self::World { min, max } | Self::Pixels { min, max } => (min, max),
        };
        if min.is_finite() && max.is_finite() && min > 0.0 && min <= max {
            Ok(())
        } else {
            Err(ConfigError::InvalidSpacingLimits { min, max })
        }
    }

    /// \[Rmin, Rmax\] for a query, in world units: finite, positive and ordered for valid
    /// limits and a positive finite scene size. Products that overflow or underflow f32 are
    /// clamped into \[`f32::MIN_POSITIVE`, `f32::MAX`\], so every record stays valid and
    /// saveable whatever the scale of the scene.
    pub fn radius_range(&self, projected_pixel_size: Option<f32>, scene_size: f32) -> (f32, f32) {
        let (r_min, r_max) = match (*self, projected_pixel_size) {
            (Self::World { min, max }, _) => (min * scene_size, max * scene_size),
            (Self::Pixels { min, max }, Some(pixel)) => {
                ((min * pixel), (max * pixel).min(scene_size))
            }
            (Self::Pixels { .. }, None) => {
                return Self::WORLD_DEFAULT.radius_range(None, scene_size);
            }
        };
        let representable = |r: f32| {
            if r.is_nan() {
                f32::MIN_POSITIVE
            } else {
                r.clamp(f32::MIN_POSITIVE, f32::MAX)
            }
        };
        let r_max = representable(r_max);
        (representable(r_min).min(r_max), r_max)
    }
}

impl Default for SpacingLimits {
    fn default() -> Self {
        Self::PIXELS_DEFAULT
    }
}

/// The switches of the insertion pipeline (`crate::spacing`, steps 1–5) and brightness
/// spacing, which decides where the first pass places records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpacingConfig {
    /// Steps 1–2: the split-sphere heuristics or Hessian-based error control. Default: split
    /// sphere.
    pub error_control: ErrorControl,
    /// Step 1: harmonic mean or minimum ray length. Default: harmonic mean.
    pub distance: DistanceMeasure,
    /// Step 2: R = min(R, 1/‖∇t E/E‖). Default: on.
    pub gradient_limit: bool,
    /// Step 3: the limits \[Rmin, Rmax\]. Default: [`SpacingLimits::PIXELS_DEFAULT`].
    pub limits: SpacingLimits,
    /// Step 4: ∇t E ← ∇t E · R/R' when R < R'. Default: on.
    pub gradient_scaling: bool,
    /// Step 5: neighbor clamping. Default: on.
    pub neighbor_clamping: bool,
    /// Brightness spacing: first-pass records closer together where the irradiance is above
    /// a reference ([`BrightnessSpacing`]). Default `None` (a applies everywhere).
    pub brightness: Option<BrightnessSpacing>,
}

impl Default for SpacingConfig {
    fn default() -> Self {
        Self {
            error_control: ErrorControl::SplitSphere,
            distance: DistanceMeasure::HarmonicMean,
            gradient_limit: true,
            limits: SpacingLimits::default(),
            gradient_scaling: true,
            neighbor_clamping: true,
            brightness: None,
        }
    }
}
