//! The command line's names for library settings: one `ValueEnum` per library type that
//! cannot derive it, each with its conversion beside it.

use clap::ValueEnum;
use irradiance_cache::config::{
    DistanceMeasure, ErrorControl, HatProduct, TabellionLamorlette, Ward, Weighting,
};
use irradiance_cache::passes::PixelOrder;
use irradiance_cache::record::GradientTerms;

/// `on` or `off`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Switch {
    On,
    Off,
}

impl Switch {
    /// Whether it is `on`.
    pub fn on(self) -> bool {
        self == Self::On
    }
}

/// The weight function ([`Weighting`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WeightArg {
    /// Ward et al. 1988 (1/ε).
    Ward,
    /// Tabellion & Lamorlette 2004 (bounded).
    Tl,
    /// Product of hat functions (Radiance-style).
    Hat,
}

impl From<WeightArg> for Weighting {
    fn from(w: WeightArg) -> Self {
        match w {
            WeightArg::Ward => Weighting::Ward(Ward),
            WeightArg::Tl => Weighting::TabellionLamorlette(TabellionLamorlette::default()),
            WeightArg::Hat => Weighting::HatProduct(HatProduct::default()),
        }
    }
}

/// The space of the spacing limits ([`SpacingLimits`](irradiance_cache::config::SpacingLimits)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SpacingArg {
    /// Rmin/Rmax as fractions of the scene size.
    World,
    /// Rmin/Rmax as footprints in projected pixels.
    Pixels,
}

/// The gradients extrapolation uses ([`GradientTerms`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum GradientsArg {
    None,
    Rot,
    Trans,
    Both,
}

impl From<GradientsArg> for GradientTerms {
    fn from(g: GradientsArg) -> Self {
        GradientTerms {
            rotational: matches!(g, GradientsArg::Rot | GradientsArg::Both),
            translational: matches!(g, GradientsArg::Trans | GradientsArg::Both),
        }
    }
}

/// The error control that sizes records ([`ErrorControl`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ErrorControlArg {
    /// The split-sphere heuristics of the class (R from ray lengths).
    Split,
    /// Hessian-based error control with elliptical records (Schwarzhaupt et al. 2012).
    Hessian,
}

impl From<ErrorControlArg> for ErrorControl {
    fn from(e: ErrorControlArg) -> Self {
        match e {
            ErrorControlArg::Split => ErrorControl::SplitSphere,
            ErrorControlArg::Hessian => ErrorControl::Hessian,
        }
    }
}

/// The ray length that sets R ([`DistanceMeasure`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DistanceArg {
    /// Harmonic mean of the ray lengths.
    Mean,
    /// Minimum ray length.
    Min,
}

impl From<DistanceArg> for DistanceMeasure {
    fn from(d: DistanceArg) -> Self {
        match d {
            DistanceArg::Mean => DistanceMeasure::HarmonicMean,
            DistanceArg::Min => DistanceMeasure::Minimum,
        }
    }
}

/// The pixel order of the first pass ([`PixelOrder`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FirstPassArg {
    Scanline,
    Hierarchical,
    Best,
}

impl From<FirstPassArg> for PixelOrder {
    fn from(o: FirstPassArg) -> Self {
        match o {
            FirstPassArg::Scanline => PixelOrder::Scanline,
            FirstPassArg::Hierarchical => PixelOrder::Hierarchical,
            FirstPassArg::Best => PixelOrder::BestCandidate,
        }
    }
}

/// How the frames of an animation share the cache
/// ([`FrameCache`](crate::render::FrameCache), with `--prepass-every`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FrameCacheArg {
    /// Every frame from an empty cache.
    Independent,
    /// Frame k starts from frame k − 1's cache.
    Incremental,
    /// A first pass every n-th frame, merged; every frame read-only from the result.
    Prepass,
}
