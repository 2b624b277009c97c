//! Brightness spacing: records closer together where the irradiance is high, so that the
//! image's *absolute* error, not only its relative error, is kept down.
//!
//! Ward's accuracy a bounds each record's relative error, so the absolute error of a pixel
//! grows with its irradiance E, and an image's squared error gathers where it is bright (on
//! a room lit through a door, the worst 1 % of the pixels carry a quarter of it whatever a
//! is: docs/benchmarks.md). For a given number of records the squared error is least when a
//! falls as E^−½: a pixel's error is about E·a, records per area grow as 1/a², and minimising
//! Σ E²a² at fixed Σ 1/a² (Lagrange) gives a² ∝ 1/E.
//!
//! With [`BrightnessSpacing`], a first-pass lookup ([`crate::CacheMode::Fill`]) at a point
//! whose irradiance, interpolated from the records around it at the second pass's accuracy,
//! is E (mean of channels) is covered only at the accuracy
//!
//! a · s,   s = clamp(√(E_ref / E), s_min, 1)   ([`brightness_scale`]),
//!
//! so records are placed up to 1/s_min² times as densely where E > E_ref, and none
//! differently elsewhere. The second pass still blends at a · multiplier, so a pixel there
//! averages about 1/s² times the records and their noise shrinks by about s (the blend's
//! footprints, and so its interpolation error, stay as they were). The scale comes from the
//! records already cached, never from the record about to be made, so a record's own noise
//! cannot choose its footprint; what is left is a second-order bias (docs/design.md).

use crate::error::ConfigError;

/// Brightness spacing: the first pass's accuracy at a point scaled by
/// `clamp(√(E_ref / E), min_scale, 1)`, E the irradiance interpolated there at the second
/// pass's accuracy ([`brightness_scale`]). Records are placed up to 1/`min_scale`² times as
/// densely where the irradiance exceeds E_ref and the second pass blends more of them at each
/// pixel, which keeps the image's absolute error down where it is bright; a applies as set
/// elsewhere. For a given record count the squared error is least for a ∝ E^−½
/// (docs/design.md, "Brightness spacing").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrightnessSpacing {
    /// E_ref, the irradiance at and below which a applies unchanged.
    pub reference: ReferenceIrradiance,
    /// s_min, the least scale (records at most 1/s_min² times as dense). Default 0.35.
    pub min_scale: f32,
}

impl Default for BrightnessSpacing {
    fn default() -> Self {
        Self {
            reference: ReferenceIrradiance::RecordMean,
            min_scale: 0.35,
        }
    }
}

impl BrightnessSpacing {
    /// Checks the parameters: a fixed reference finite and positive, `min_scale` in (0, 1].
    pub fn validate(&self) -> Result<(), ConfigError> {
        let fixed_ok = match self.reference {
            ReferenceIrradiance::Fixed(e) => e.is_finite() && e > 0.0,
            ReferenceIrradiance::RecordMean => true,
        };
        let s = self.min_scale;
        if fixed_ok && s > 0.0 && s <= 1.0 {
            Ok(())
        } else {
            Err(ConfigError::InvalidBrightnessSpacing)
        }
    }
}

/// Where [`BrightnessSpacing`]'s E_ref comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ReferenceIrradiance {
    /// The mean irradiance (mean of channels) of the records cached so far, once there are
    /// 16: records get denser where the irradiance is above the cache's average. Needs no
    /// knowledge of the scene; in a first pass whose order spreads its first records over the
    /// image (hierarchical, best-candidate) it settles early.
    RecordMean,
    /// A fixed E_ref (mean of channels), e.g. the view's average irradiance from a preview.
    Fixed(f32),
}

/// Records a [`ReferenceIrradiance::RecordMean`] waits for before it tightens anything.
pub const RECORD_MEAN_MIN_RECORDS: usize = 16;

/// The scale s = clamp(√(E_ref / E), `min_scale`, 1) on the first pass's accuracy at a point
/// of interpolated irradiance `irradiance` (mean of channels). 1 (no change) for an
/// irradiance or reference that is not positive and finite.
///
/// ```
/// use irradiance_cache::config::brightness_scale;
///
/// assert_eq!(brightness_scale(2.0, 4.0, 0.35), 1.0); // darker than E_ref: a as set
/// assert_eq!(brightness_scale(16.0, 4.0, 0.35), 0.5); // 4 × E_ref: a / 2, 4 × the records
/// assert_eq!(brightness_scale(400.0, 4.0, 0.35), 0.35); // capped at s_min
/// ```
pub fn brightness_scale(irradiance: f32, reference: f32, min_scale: f32) -> f32 {
    let valid = |v: f32| v.is_finite() && v > 0.0;
    if !(valid(irradiance) && valid(reference)) {
        return 1.0;
    }
    (reference / irradiance).sqrt().clamp(min_scale.min(1.0), 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_is_the_square_root_of_the_ratio_between_its_clamps() {
        assert_eq!(brightness_scale(9.0, 1.0, 0.1), 1.0 / 3.0);
        assert_eq!(brightness_scale(1.0, 1.0, 0.1), 1.0);
        assert_eq!(brightness_scale(0.5, 1.0, 0.1), 1.0);
        assert_eq!(brightness_scale(1e6, 1.0, 0.1), 0.1);
    }

    #[test]
    fn degenerate_inputs_leave_the_accuracy_alone() {
        for (e, r) in [
            (0.0, 1.0),
            (-1.0, 1.0),
            (f32::NAN, 1.0),
            (f32::INFINITY, 1.0),
            (1.0, 0.0),
            (1.0, f32::NAN),
        ] {
            assert_eq!(brightness_scale(e, r, 0.35), 1.0, "E = {e}, E_ref = {r}");
        }
    }

    #[test]
    fn validation_rejects_what_cannot_scale() {
        assert!(BrightnessSpacing::default().validate().is_ok());
        for bad in [
            BrightnessSpacing {
                min_scale: 0.0,
                ..BrightnessSpacing::default()
            },
            BrightnessSpacing {
                min_scale: 1.5,
                ..BrightnessSpacing::default()
            },
            BrightnessSpacing {
                min_scale: f32::NAN,
                ..BrightnessSpacing::default()
            },
            BrightnessSpacing {
                reference: ReferenceIrradiance::Fixed(0.0),
                ..BrightnessSpacing::default()
            },
            BrightnessSpacing {
                reference: ReferenceIrradiance::Fixed(f32::INFINITY),
                ..BrightnessSpacing::default()
            },
        ] {
            assert_eq!(bad.validate(), Err(ConfigError::InvalidBrightnessSpacing));
        }
    }
}
