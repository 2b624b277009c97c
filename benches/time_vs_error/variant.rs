//! Study variants (`--variant a,b,…`): heuristics switched in every cache run.

use std::fmt;
use std::str::FromStr;

use irradiance_cache::config::{
    BrightnessSpacing, ErrorControl, HatProduct, ReferenceIrradiance, SpacingLimits, Ward,
    Weighting,
};
use irradiance_cache::record::GradientTerms;

use irradiance_cache_tracer::render::RenderSettings;

/// One heuristic switched from the tracer's defaults, named as on the command line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Variant {
    /// `nograd`: no gradient terms.
    NoGradients,
    /// `norot`: no rotational gradient.
    NoRotationalGradient,
    /// `notrans`: no translational gradient.
    NoTranslationalGradient,
    /// `nolimit`: no gradient limit on the spacing.
    NoGradientLimit,
    /// `world`: world-space spacing limits.
    WorldSpacing,
    /// `noclamp`: no neighbor clamping.
    NoNeighborClamping,
    /// `mult1`: second-pass multiplier 1.
    SecondPassMultiplierOne,
    /// `hat`: the hat-product weight.
    HatWeight,
    /// `ward`: Ward's weight.
    WardWeight,
    /// `hessian`: Hessian-based error control.
    Hessian,
    /// `cap150`: footprints from 1.5 to 150 pixels (Schwarzhaupt et al.'s regime).
    Cap150,
    /// `rminX`: Rmin of X pixels (needs pixel limits).
    MinPixels(f32),
    /// `fixedls`: the same light samples at every pixel.
    FixedLightSamples,
    /// `contrast` (t = 0.5), `contrast=T`: the contrast rule at threshold T.
    Contrast(f32),
    /// `bright`: brightness spacing from the records' mean irradiance; `bright=E`: with
    /// E_ref = E.
    Bright(Option<f32>),
    /// `bmin=S`: brightness spacing's least scale S (after `bright` or `bright=E`).
    BrightMinScale(f32),
    /// `none`: nothing.
    None,
}

/// The contrast rule's threshold of a plain `contrast`.
const DEFAULT_CONTRAST: f32 = 0.5;

impl FromStr for Variant {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let number = |value: &str| -> Result<f32, String> {
            value
                .parse()
                .map_err(|_| format!("variant '{s}' needs a number"))
        };
        Ok(match s {
            "nograd" => Self::NoGradients,
            "norot" => Self::NoRotationalGradient,
            "notrans" => Self::NoTranslationalGradient,
            "nolimit" => Self::NoGradientLimit,
            "world" => Self::WorldSpacing,
            "noclamp" => Self::NoNeighborClamping,
            "mult1" => Self::SecondPassMultiplierOne,
            "hat" => Self::HatWeight,
            "ward" => Self::WardWeight,
            "hessian" => Self::Hessian,
            "cap150" => Self::Cap150,
            "fixedls" => Self::FixedLightSamples,
            "contrast" => Self::Contrast(DEFAULT_CONTRAST),
            "bright" => Self::Bright(None),
            "none" => Self::None,
            _ => {
                if let Some(x) = s.strip_prefix("rmin") {
                    Self::MinPixels(number(x)?)
                } else if let Some(t) = s.strip_prefix("contrast=") {
                    Self::Contrast(number(t)?)
                } else if let Some(e) = s.strip_prefix("bright=") {
                    Self::Bright(Some(number(e)?))
                } else if let Some(m) = s.strip_prefix("bmin=") {
                    Self::BrightMinScale(number(m)?)
                } else {
                    return Err(format!("unknown variant '{s}'"));
                }
            }
        })
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoGradients => f.write_str("nograd"),
            Self::NoRotationalGradient => f.write_str("norot"),
            Self::NoTranslationalGradient => f.write_str("notrans"),
            Self::NoGradientLimit => f.write_str("nolimit"),
            Self::WorldSpacing => f.write_str("world"),
            Self::NoNeighborClamping => f.write_str("noclamp"),
            Self::SecondPassMultiplierOne => f.write_str("mult1"),
            Self::HatWeight => f.write_str("hat"),
            Self::WardWeight => f.write_str("ward"),
            Self::Hessian => f.write_str("hessian"),
            Self::Cap150 => f.write_str("cap150"),
            Self::MinPixels(x) => write!(f, "rmin{x}"),
            Self::FixedLightSamples => f.write_str("fixedls"),
            Self::Contrast(t) => write!(f, "contrast={t}"),
            Self::Bright(None) => f.write_str("bright"),
            Self::Bright(Some(e)) => write!(f, "bright={e}"),
            Self::BrightMinScale(m) => write!(f, "bmin={m}"),
            Self::None => f.write_str("none"),
        }
    }
}

impl Variant {
    /// Switches this heuristic in `s`. `rminX` without pixel limits and `bmin=S` without
    /// brightness spacing (from an earlier variant) leave `s` as it is, with a warning.
    pub fn apply(self, s: &mut RenderSettings) {
        let c = &mut s.cache.config;
        match self {
            Self::NoGradients => c.gradients = GradientTerms::NONE,
            Self::NoRotationalGradient => c.gradients.rotational = false,
            Self::NoTranslationalGradient => c.gradients.translational = false,
            Self::NoGradientLimit => c.spacing.gradient_limit = false,
            Self::WorldSpacing => c.spacing.limits = SpacingLimits::WORLD_DEFAULT,
            Self::NoNeighborClamping => c.spacing.neighbor_clamping = false,
            Self::SecondPassMultiplierOne => c.second_pass_multiplier = 1.0,
            Self::HatWeight => c.weighting = Weighting::HatProduct(HatProduct::default()),
            Self::WardWeight => c.weighting = Weighting::Ward(Ward),
            Self::Hessian => c.spacing.error_control = ErrorControl::Hessian,
            Self::Cap150 => {
                c.spacing.limits = SpacingLimits::Pixels {
                    min: 1.5,
                    max: 150.0,
                }
            }
            Self::MinPixels(min) => match c.spacing.limits {
                SpacingLimits::Pixels { max, .. } => {
                    c.spacing.limits = SpacingLimits::Pixels { min, max }
                }
                _ => eprintln!("--variant: '{self}' needs pixel limits"),
            },
            Self::FixedLightSamples => s.adaptive_light_samples = false,
            Self::Contrast(t) => c.contrast_threshold = Some(t),
            Self::Bright(None) => c.spacing.brightness = Some(BrightnessSpacing::default()),
            Self::Bright(Some(e)) => {
                c.spacing.brightness = Some(BrightnessSpacing {
                    reference: ReferenceIrradiance::Fixed(e),
                    ..BrightnessSpacing::default()
                })
            }
            Self::BrightMinScale(m) => match &mut c.spacing.brightness {
                Some(b) => b.min_scale = m,
                None => eprintln!("--variant: '{self}' needs brightness spacing (bright) first"),
            },
            Self::None => {}
        }
    }
}
