//! Integration for a renderer that shades from a hit: it has `intersect(ray) -> hit` and a
//! shading function at a hit (here the host of `examples/common/host.rs`, a small path
//! tracer). The cache answers the diffuse lobe's indirect light at camera hits; hemisphere
//! rays are shaded by the host's own `shade`, one closest-hit search each.
//!
//! `cargo run --release --example host_shade_from_hit` renders 160×120 and prints the image
//! mean against the host's own path tracing, and both passes' statistics. Everything below
//! "The integration" is cache code (docs/integration.md, shape 1).

#[path = "common/host.rs"]
pub mod host;

use std::error::Error;
use std::f32::consts::PI;

use host::{Camera, Hit, Rng};
use irradiance_cache::glam::Vec3;

fn main() -> Result<(), Box<dyn Error>> {
    host::compare_with_path_tracing(render)
}

// ---- The integration ----------------------------------------------------------------------
use irradiance_cache::passes::{PixelOrder, pixel_order};
use irradiance_cache::{Aabb, CacheMode, CacheStats, IrradianceCache, QueryPoint};
use irradiance_cache::{SampleRay, SampleResult, StratifiedParams, StratifiedSampler};
use rayon::prelude::*;

/// The image, row-major, and the statistics of its two passes.
type Rendered = (Vec<Vec3>, CacheStats, CacheStats);

/// The query of the camera hit of pixel `[x, y]` (normal facing the camera).
fn camera_query(camera: &Camera, hit: &Hit, dir: Vec3, pixel: [u32; 2]) -> QueryPoint {
    QueryPoint::new(hit.position, hit.normal)
        .with_pinhole_pixel_size(hit.t, camera.pixel_angle(), hit.normal.dot(-dir))
        .with_pixel(pixel)
}

/// Renders `spp` jittered samples per pixel, two passes, on rayon's threads; `seed` picks
/// the camera samples and the hemisphere rays.
pub fn render(camera: &Camera, spp: u32, seed: u64) -> Result<Rendered, Box<dyn Error>> {
    // Hemisphere rays: what the host's shading says leaves their hit (the sky if none).
    let caster = |ray: &SampleRay| {
        let start = ray.origin + ray.geometric_normal * 1e-4;
        let Some(hit) = host::intersect(start, ray.direction) else {
            return SampleResult::escaped(host::sky(ray.direction));
        };
        let radiance = host::shade(&hit, ray.direction, ray.depth + 1, &mut Rng::new(ray.seed));
        let mut result = SampleResult::hit(hit.t, radiance);
        result.back_face = hit.back_face;
        result
    };
    let cache = IrradianceCache::builder(Aabb::new([-4.0, -4.0, 0.0], [4.0, 4.0, 2.0])).build()?;
    // The host's path tracer keeps its mirror lobe at every bounce: so do hemisphere rays.
    let mut params = StratifiedParams::default();
    (params.diffuse_only, params.seed) = (false, seed);
    let samplers = StratifiedSampler::per_thread(caster, params)?;
    // Pass 1: the pixel centres in best-candidate order, in waves, the pool shared.
    let (w, h) = (camera.width, camera.height);
    for wave in pixel_order(PixelOrder::BestCandidate, w, h, 0).chunks(256) {
        let hit = |&[x, y]: &[u32; 2]| {
            let dir = camera.direction(x as f32 + 0.5, y as f32 + 0.5);
            host::intersect(camera.eye, dir).map(|hit| camera_query(camera, &hit, dir, [x, y]))
        };
        let queries: Vec<QueryPoint> = wave.iter().filter_map(hit).collect();
        cache.fill_wave(&queries, || &samplers);
    }
    let first_pass = cache.stats();
    // Pass 2: the image, the diffuse lobe's indirect light from the cache.
    cache.set_mode(CacheMode::InterpolateAndFill);
    let pixel = |x: u32, y: u32| {
        let sample = |s: u32| {
            let mut rng = Rng::new(host::pixel_seed(x, y, s) ^ seed);
            let dir = camera.direction(x as f32 + rng.next_f32(), y as f32 + rng.next_f32());
            let Some(hit) = host::intersect(camera.eye, dir) else {
                return host::sky(dir);
            };
            let (others, diffuse) = host::shade_without_diffuse(&hit, dir, 1, &mut rng);
            let e = cache
                .get_or_insert_with_shared(&camera_query(camera, &hit, dir, [x, y]), &samplers);
            others + diffuse / PI * e.map_or(Vec3::ZERO, |e| e.irradiance())
        };
        (0..spp).map(sample).sum::<Vec3>() / spp as f32
    };
    let image = (0..w * h).into_par_iter().map(|i| pixel(i % w, i / w));
    let image: Vec<Vec3> = image.collect();
    Ok((image, first_pass, cache.stats().since(&first_pass)))
}
