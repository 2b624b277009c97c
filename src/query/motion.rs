//! Motion blur: reprojecting a moving hit to the cache's reference time.

use super::QueryPoint;

/// Maps a shading point at its sample time to where the same surface point is at the cache's
/// reference time — the hook a renderer implements for motion blur (Tabellion & Lamorlette
/// 2004; the class, "temporal reprojection").
///
/// A moving object's records are computed and looked up in the reference configuration
/// (t = 0): reproject the hit before querying the cache, and trace the hemisphere rays of new
/// records in the reference scene. The irradiance then belongs to the surface point, not to
/// a place in space, and one cache serves every time in the shutter interval.
pub trait Reprojection {
    /// `point` (with its [`QueryPoint::time`]) moved to the reference time.
    fn to_reference(&self, point: &QueryPoint) -> QueryPoint;
}

/// No motion: every point is already at the reference time.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoMotion;

impl Reprojection for NoMotion {
    fn to_reference(&self, point: &QueryPoint) -> QueryPoint {
        *point
    }
}
