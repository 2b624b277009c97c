//! The fingerprint: the parameters a cache file's records were made with.

use std::fmt;

use crate::cache::IrradianceCache;
use crate::config::{CacheConfig, DistanceMeasure, ErrorControl, SpacingConfig, SpacingLimits};
use crate::geometry::Aabb;
use crate::weight::{HatProduct, TabellionLamorlette, Ward, WeightFunction, Weighting};

/// The parameters that shape a cache's records, stored in every cache file so that a stale
/// file is refused instead of silently reused.
///
/// Records depend on
/// * the accuracy a: neighbor clamping compares footprints a·R';
/// * the weight function: its support radius decides which records clamp each other, and
///   lookups interpolate the records with it;
/// * every insertion heuristic ([`SpacingConfig`], brightness spacing aside);
/// * the scene bounds: world-space limits are fractions of the scene size;
/// * renderer-side parameters the cache cannot see, such as the hemisphere sampler's cell
///   counts and seed, which the caller folds into `user` (see [`UserFingerprint`]).
///
/// Left out because they only affect lookups: the second-pass multiplier and the gradient
/// terms (`crate::GradientTerms`); and because they only decide where the first pass puts
/// records, not what a record holds: the contrast rule and brightness spacing.
///
/// Two fingerprints are equal when every part is equal bit for bit (so +0.0 and −0.0
/// differ): a renderer that computes its parameters the same way gets the same fingerprint.
#[derive(Clone, Copy, Debug)]
pub struct Fingerprint {
    /// The accuracy a.
    pub accuracy: f32,
    /// The weight function and its parameters.
    pub weight: WeightId,
    /// The insertion heuristics (`brightness` always `None`).
    pub spacing: SpacingConfig,
    /// The scene bounds.
    pub bounds: Aabb,
    /// The caller's fingerprint of renderer-side parameters.
    pub user: u64,
}

impl Fingerprint {
    /// The fingerprint of `cache`'s configuration, with the caller's `user` part.
    pub fn of<W>(cache: &IrradianceCache<W>, user: u64) -> Self
    where
        W: WeightFunction + WeightFingerprint,
    {
        Self::from_config(cache.config(), cache.scene_bounds(), user)
    }

    /// The fingerprint of a configuration for a scene inside `bounds`.
    pub fn from_config<W: WeightFingerprint>(
        config: &CacheConfig<W>,
        bounds: Aabb,
        user: u64,
    ) -> Self {
        Self {
            accuracy: config.accuracy,
            weight: config.weighting.weight_id(),
            spacing: SpacingConfig {
                brightness: None,
                ..config.spacing
            },
            bounds,
            user,
        }
    }

    /// Checks that the fingerprint describes a configuration a cache accepts: finite
    /// positive accuracy, valid spacing limits, finite bounds with `min <= max` and a
    /// positive size, and a defined weight function ([`WeightId::validate`]). Writing,
    /// [`crate::persist::read_from`], [`crate::persist::read_file`] and
    /// [`crate::persist::load_into`] all run it.
    pub fn validate(&self) -> Result<(), &'static str> {
        if !(self.accuracy.is_finite() && self.accuracy > 0.0) {
            return Err("accuracy is not finite and positive");
        }
        if self.spacing.limits.validate().is_err() {
            return Err("spacing limits are not finite, positive and ordered");
        }
        if !self.bounds.is_valid() || !(self.bounds.longest_edge() > 0.0) {
            return Err("scene bounds are not finite with positive size");
        }
        self.weight.validate()
    }

    /// The names of the parts that differ from `other`'s (empty when equal).
    pub fn differing_parts(&self, other: &Self) -> Vec<&'static str> {
        const NAMES: [&str; 5] = [
            "accuracy",
            "weight function",
            "spacing heuristics",
            "scene bounds",
            "user fingerprint",
        ];
        NAMES
            .into_iter()
            .zip(self.parts_equal(other))
            .filter_map(|(name, equal)| (!equal).then_some(name))
            .collect()
    }

    /// Bit-exact equality of each part, in the order of [`Self::differing_parts`].
    fn parts_equal(&self, other: &Self) -> [bool; 5] {
        let bounds_bits =
            |b: &Aabb| [b.min.to_array(), b.max.to_array()].map(|v| v.map(f32::to_bits));
        [
            self.accuracy.to_bits() == other.accuracy.to_bits(),
            self.weight == other.weight,
            spacing_bits(&self.spacing) == spacing_bits(&other.spacing),
            bounds_bits(&self.bounds) == bounds_bits(&other.bounds),
            self.user == other.user,
        ]
    }
}

/// The spacing configuration as comparable bits:
/// (error control, distance, limits kind, switches, min, max).
fn spacing_bits(s: &SpacingConfig) -> (ErrorControl, DistanceMeasure, bool, [bool; 3], u32, u32) {
    let (pixels, min, max) = match s.limits {
        SpacingLimits::World { min, max } => (false, min, max),
        SpacingLimits::Pixels { min, max } => (true, min, max),
    };
    let switches = [s.gradient_limit, s.gradient_scaling, s.neighbor_clamping];
    (
        s.error_control,
        s.distance,
        pixels,
        switches,
        min.to_bits(),
        max.to_bits(),
    )
}

impl PartialEq for Fingerprint {
    fn eq(&self, other: &Self) -> bool {
        self.parts_equal(other).iter().all(|&equal| equal)
    }
}

impl Eq for Fingerprint {}

impl fmt::Display for Fingerprint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.spacing;
        let limits = match s.limits {
            SpacingLimits::World { min, max } => format!("world [{min}, {max}]·S"),
            SpacingLimits::Pixels { min, max } => format!("pixels [{min}, {max}]"),
        };
        write!(
            f,
            "a = {}, weight {}, {:?} error control, {:?} distance, limits {limits}, \
             gradient limit {}, gradient scaling {}, neighbor clamping {}, bounds {:?}..{:?}, \
             user {:#018x}",
            self.accuracy,
            self.weight,
            s.error_control,
            s.distance,
            on_off(s.gradient_limit),
            on_off(s.gradient_scaling),
            on_off(s.neighbor_clamping),
            self.bounds.min.to_array(),
            self.bounds.max.to_array(),
            self.user,
        )
    }
}

fn on_off(on: bool) -> &'static str {
    if on { "on" } else { "off" }
}

/// A weight function and its parameters, as a cache file records them.
///
/// `kind` names the function ([`WeightId::WARD`] and the other built-in constants, or a value
/// from [`WeightId::FIRST_CUSTOM`] on for your own); `parameters` identifies its parameters
/// (the built-ins store the bits of their maximum normal angle).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct WeightId {
    /// Which weight function.
    pub kind: u32,
    /// Its parameters, e.g. a stable hash of them ([`UserFingerprint`] makes one).
    pub parameters: u64,
}

impl WeightId {
    /// [`Ward`].
    pub const WARD: u32 = 1;
    /// [`TabellionLamorlette`].
    pub const TABELLION_LAMORLETTE: u32 = 2;
    /// [`HatProduct`].
    pub const HAT_PRODUCT: u32 = 3;
    /// The first kind free for custom weight functions; smaller kinds are reserved.
    pub const FIRST_CUSTOM: u32 = 0x8000_0000;

    /// Checks that the id names a weight function: one of the built-in kinds with the
    /// parameters it stores (0 for [`Ward`], the bits of a normal angle in (0, π/2] for the
    /// others), or a custom kind ≥ [`WeightId::FIRST_CUSTOM`] (any parameters). Kind 0 and
    /// the other reserved kinds are undefined.
    pub fn validate(&self) -> Result<(), &'static str> {
        let angle = || {
            u32::try_from(self.parameters)
                .ok()
                .map(f32::from_bits)
                .filter(|a| *a > 0.0 && *a <= std::f32::consts::FRAC_PI_2)
        };
        match self.kind {
            Self::WARD if self.parameters == 0 => Ok(()),
            Self::WARD => Err("the Ward weight has no parameters"),
            Self::TABELLION_LAMORLETTE | Self::HAT_PRODUCT if angle().is_some() => Ok(()),
            Self::TABELLION_LAMORLETTE | Self::HAT_PRODUCT => {
                Err("weight parameters are not a normal angle in (0, π/2]")
            }
            kind if kind >= Self::FIRST_CUSTOM => Ok(()),
            _ => Err("undefined (reserved) weight function kind"),
        }
    }

    fn with_angle(kind: u32, max_normal_angle: f32) -> Self {
        Self {
            kind,
            parameters: u64::from(max_normal_angle.to_bits()),
        }
    }
}

impl fmt::Display for WeightId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let angle_degrees = || {
            u32::try_from(self.parameters)
                .map(|bits| f32::from_bits(bits).to_degrees())
                .unwrap_or(f32::NAN)
        };
        match self.kind {
            Self::WARD => f.write_str("Ward"),
            Self::TABELLION_LAMORLETTE => {
                write!(f, "Tabellion-Lamorlette (θmax {}°)", angle_degrees())
            }
            Self::HAT_PRODUCT => write!(f, "hat product (θmax {}°)", angle_degrees()),
            kind => write!(f, "kind {kind:#x} (parameters {:#018x})", self.parameters),
        }
    }
}

/// A weight function that names itself in a cache file's fingerprint.
///
/// Implemented by the built-in weights; implement it for your own [`WeightFunction`] to
/// save and load its caches, returning a kind from [`WeightId::FIRST_CUSTOM`] on. Equal ids
/// must mean equal weights.
pub trait WeightFingerprint {
    /// This weight function and its parameters.
    fn weight_id(&self) -> WeightId;
}

impl WeightFingerprint for Ward {
    fn weight_id(&self) -> WeightId {
        WeightId {
            kind: WeightId::WARD,
            parameters: 0,
        }
    }
}

impl WeightFingerprint for TabellionLamorlette {
    fn weight_id(&self) -> WeightId {
        WeightId::with_angle(WeightId::TABELLION_LAMORLETTE, self.max_normal_angle())
    }
}

impl WeightFingerprint for HatProduct {
    fn weight_id(&self) -> WeightId {
        WeightId::with_angle(WeightId::HAT_PRODUCT, self.max_normal_angle())
    }
}

impl WeightFingerprint for Weighting {
    fn weight_id(&self) -> WeightId {
        match self {
            Self::Ward(w) => w.weight_id(),
            Self::TabellionLamorlette(w) => w.weight_id(),
            Self::HatProduct(w) => w.weight_id(),
        }
    }
}

/// Builds the `user` part of a [`Fingerprint`] from renderer-side parameters.
///
/// A 64-bit FNV-1a hash of the values fed, which — unlike `std`'s `DefaultHasher` — is the
/// same on every machine and in every release. Feed every parameter that changes what a
/// sample returns (sampler cell counts and seed, scene revision, …) in a fixed order.
///
/// ```
/// use irradiance_cache::StratifiedParams;
/// use irradiance_cache::persist::UserFingerprint;
///
/// let params = StratifiedParams::default();
/// let user = UserFingerprint::new()
///     .u32(params.polar_cells)
///     .u32(params.azimuthal_cells)
///     .u64(params.seed)
///     .bool(params.diffuse_only)
///     .f32(params.grazing_angle)
///     .bytes(b"scene revision 42")
///     .finish();
/// assert_ne!(user, UserFingerprint::new().finish());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UserFingerprint(u64);

impl UserFingerprint {
    const OFFSET_BASIS: u64 = 0xCBF2_9CE4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01B3;

    /// The hash of nothing yet.
    #[must_use]
    pub fn new() -> Self {
        Self(Self::OFFSET_BASIS)
    }

    fn raw(mut self, bytes: &[u8]) -> Self {
        for &byte in bytes {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(Self::PRIME);
        }
        self
    }

    /// Feeds a byte string, prefixed with its length so that consecutive strings cannot run
    /// into each other.
    #[must_use]
    pub fn bytes(self, bytes: &[u8]) -> Self {
        self.u64(bytes.len() as u64).raw(bytes)
    }

    /// Feeds a `u32` (little-endian).
    #[must_use]
    pub fn u32(self, value: u32) -> Self {
        self.raw(&value.to_le_bytes())
    }

    /// Feeds a `u64` (little-endian).
    #[must_use]
    pub fn u64(self, value: u64) -> Self {
        self.raw(&value.to_le_bytes())
    }

    /// Feeds an `f32`'s bits.
    #[must_use]
    pub fn f32(self, value: f32) -> Self {
        self.u32(value.to_bits())
    }

    /// Feeds a flag as one byte.
    #[must_use]
    pub fn bool(self, value: bool) -> Self {
        self.raw(&[u8::from(value)])
    }

    /// The hash.
    pub fn finish(self) -> u64 {
        self.0
    }
}

impl Default for UserFingerprint {
    fn default() -> Self {
        Self::new()
    }
}
