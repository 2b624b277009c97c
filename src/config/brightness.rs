//! Brightness spacing's parameters (the rule is in `crate::brightness`).

use crate::error::ConfigError;

/// Brightness spacing: the first pass's accuracy at a point scaled by
/// `clamp(√(E_ref / E), min_scale, 1)`, E the irradiance interpolated there at the second
/// pass's accuracy (`crate::brightness`). Records are placed up to 1/`min_scale`² times as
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

#[cfg(test)]
mod tests {
    use super::*;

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
