//! The cache a render fills: its configuration and its fingerprint for cache files.

use irradiance_cache::IrradianceCache;
use irradiance_cache::config::SpacingLimits;
use irradiance_cache::persist::UserFingerprint;

use super::RenderSettings;
use crate::scene::Scene;

/// An empty cache configured by `settings` for `scene`.
///
/// # Panics
/// If the cache configuration is invalid (the CLI validates it first).
pub fn build_cache(scene: &Scene, settings: &RenderSettings) -> IrradianceCache {
    let c = &settings.cache;
    let mut config = c.config;
    // The sky alone decides the default; `scene.features()` would walk every triangle.
    let sky_in_cache = settings
        .sky_in_cache
        .unwrap_or(scene.lights.sky().is_some());
    if let (true, Some(sky_min), SpacingLimits::Pixels { min, max }) =
        (sky_in_cache, c.sky_min_pixels, config.spacing.limits)
    {
        config.spacing.limits = SpacingLimits::Pixels {
            min: min.min(sky_min),
            max,
        };
    }
    IrradianceCache::builder(scene.bounds)
        .config(config)
        .build()
        .expect("invalid cache configuration")
}

/// The renderer-side parameters that shape records, for cache files
/// ([`irradiance_cache::persist`]): a cache saved under other values is stale.
///
/// The sampler's cells, diffuse-only records, whether records carry the sky, the path depths
/// and light samples decide what a record's rays measure; the scene's name and geometry decide where. The seed does not:
/// records with another jitter are as valid.
pub fn cache_fingerprint(scene: &Scene, settings: &RenderSettings) -> u64 {
    let c = &settings.cache;
    let features = scene.features();
    let diffuse_only = settings.diffuse_only_records.unwrap_or(features.glossy);
    let sky_in_cache = settings.sky_in_cache.unwrap_or(features.sky);
    let mut fingerprint = UserFingerprint::new()
        .bytes(b"irradiance-cache example tracer 2")
        .bytes(scene.name.as_bytes())
        .u32(c.polar_cells)
        .u32(c.azimuthal_cells)
        .u32(u32::from(diffuse_only))
        .u32(u32::from(sky_in_cache))
        .u32(settings.max_depth)
        .u32(settings.rr_depth)
        .u32(c.record_light_samples)
        .u64(scene.triangles.len() as u64);
    for v in scene.sampled_vertices(64) {
        fingerprint = fingerprint.f32(v.x).f32(v.y).f32(v.z);
    }
    fingerprint.finish()
}
