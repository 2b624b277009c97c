//! What a render produced: images, timings, statistics.

use std::time::Duration;

use irradiance_cache::CacheStats;
use irradiance_cache::record::Record;

use crate::image::Image;

/// The features a render turned on (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// Records shade their hits diffuse only (the scene has glossy materials).
    pub diffuse_only_records: bool,
    /// Records carry the sky's dome (the scene has a sky).
    pub sky_in_cache: bool,
    /// Queries are reprojected to t = 0 (the scene has a moving object).
    pub reprojection: bool,
    /// Last-query reuse (spp > 1).
    pub query_reuse: bool,
}

/// Wall-clock time of each pass.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    /// Filling the secondary cache (zero without one).
    pub overture: Duration,
    pub first_pass: Duration,
    pub image_pass: Duration,
}

impl Timings {
    /// Every pass together.
    pub fn total(&self) -> Duration {
        self.overture + self.first_pass + self.image_pass
    }
}

/// What a render produced.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// The final image (linear radiance).
    pub image: Image,
    /// Its indirect part (light that reflected at least twice).
    pub indirect: Image,
    pub timings: Timings,
    pub features: Features,
    /// Pixels whose first-pass query (or, in one pass, any sample's query) created a
    /// record.
    pub record_pixels: Vec<[u32; 2]>,
    /// Every record at the end of the render.
    pub records: Vec<Record>,
    /// Cache statistics of the first pass (two passes only).
    pub first_pass_stats: Option<CacheStats>,
    /// Cache statistics of the image pass.
    pub image_pass_stats: Option<CacheStats>,
    /// Queries answered by last-query reuse, and queries computed.
    pub reuse: (u64, u64),
    /// Cache calls that failed (reported, shaded without indirect diffuse).
    pub cache_errors: u64,
    /// Records of the secondary cache (0 without one).
    pub secondary_records: usize,
    /// Its statistics after the overture: lookups by record rays, misses sampled on the spot.
    pub secondary_stats: Option<CacheStats>,
}

impl RenderOutput {
    /// A `width` × `height` output with black images and nothing counted yet, for the passes
    /// to report into.
    pub(super) fn empty(width: u32, height: u32, features: Features) -> Self {
        Self {
            image: Image::new(width, height),
            indirect: Image::new(width, height),
            timings: Timings::default(),
            features,
            record_pixels: Vec::new(),
            records: Vec::new(),
            first_pass_stats: None,
            image_pass_stats: None,
            reuse: (0, 0),
            cache_errors: 0,
            secondary_records: 0,
            secondary_stats: None,
        }
    }

    /// Records per image pixel at the end of the render (the density a user pays for).
    pub fn records_per_pixel(&self) -> f64 {
        let pixels = (self.image.width as u64 * self.image.height as u64).max(1);
        self.records.len() as f64 / pixels as f64
    }

    /// Records the image pass inserted (in one pass: every record).
    pub fn image_pass_inserts(&self) -> u64 {
        self.image_pass_stats.map_or(0, |s| s.inserts)
    }
}
