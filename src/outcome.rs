//! The answer of a lookup that may sample.

use glam::Vec3;

use crate::record::RecordId;
use crate::store::Interpolation;

/// The answer of [`IrradianceCache::get_or_insert_with`](crate::IrradianceCache::get_or_insert_with).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Interpolated from the records already cached.
    Hit(Interpolation),
    /// A miss: sampled, inserted as record `id`, then interpolated at the point with the new
    /// record included.
    Inserted {
        /// The new record.
        id: RecordId,
        /// The interpolation at the query point after the insertion.
        interpolation: Interpolation,
    },
    /// A miss in [`crate::CacheMode::InterpolateAndSample`]: the sampled irradiance, not stored.
    Sampled {
        /// The (sanitised) irradiance of the estimate.
        irradiance: Vec3,
    },
}

impl Outcome {
    /// The irradiance to shade with: finite and non-negative.
    pub fn irradiance(&self) -> Vec3 {
        match self {
            Self::Hit(i)
            | Self::Inserted {
                interpolation: i, ..
            } => i.irradiance,
            Self::Sampled { irradiance } => *irradiance,
        }
    }

    /// Whether the lookup found cached records.
    pub fn is_hit(&self) -> bool {
        matches!(self, Self::Hit(_))
    }
}
