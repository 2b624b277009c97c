//! What the contrast rule reads from the records behind an answer.

use glam::Vec3;

/// The records behind an answer ([`crate::Interpolation::contributors`]), as the contrast
/// rule ([`crate::CacheConfig::contrast_threshold`]) sees them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contributors {
    /// The least irradiance (mean of channels) of a contributing record, at its own position.
    pub darkest: f32,
    /// The greatest, likewise.
    pub brightest: f32,
    /// Distance from the point to the nearest contributing record.
    pub nearest_distance: f32,
    /// That record's irradiance extrapolated to the point.
    pub nearest_irradiance: Vec3,
}
