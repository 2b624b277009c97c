//! Integration for a renderer that renders whole images from a per-pixel function and has no
//! per-hit hook, and whose first diffuse vertex is stochastic (here the host of
//! `examples/common/host.rs`: its sphere reflects like a mirror or diffusely, the lobe
//! picked at random, so a pixel's first diffuse vertex may be the ground seen in the
//! sphere). `passes::render_two_pass` runs both passes: the first from several camera
//! paths per pixel, the second around the per-pixel function; no pass or wave loop here.
//!
//! `cargo run --release --example host_whole_image` renders 160×120 and prints the image
//! mean against the host's path tracing and both passes' statistics. Everything below "The
//! integration" is cache code (docs/integration.md, shape 3).

#[path = "common/host.rs"]
pub mod host;

use std::error::Error;

use host::{Camera, Rng};
use irradiance_cache::glam::Vec3;

fn main() -> Result<(), Box<dyn Error>> {
    host::compare_with_path_tracing(render)
}

// ---- The integration ----------------------------------------------------------------------
use irradiance_cache::passes::{PassSettings, render_two_pass};
use irradiance_cache::sampler::{FirstHit, SampleRay, TraceColour};
use irradiance_cache::{Aabb, CacheStats, IrradianceCache, QueryPoint};
use irradiance_cache::{StratifiedParams, StratifiedSampler};

/// The image, row-major, and the statistics of its two passes.
type Rendered = (Vec<Vec3>, CacheStats, CacheStats);

/// Renders `spp` jittered samples per pixel, two passes; `seed` picks the camera samples
/// and the hemisphere rays.
pub fn render(camera: &Camera, spp: u32, seed: u64) -> Result<Rendered, Box<dyn Error>> {
    // Hemisphere rays: the host's `trace`, its first hit reported (one search a ray).
    let caster = TraceColour(|ray: &SampleRay, first: &mut FirstHit| {
        let (start, mut rng) = (ray.origin + ray.geometric_normal * 1e-4, Rng::new(ray.seed));
        host::trace(start, ray.direction, ray.depth + 1, &mut rng, first)
    });
    let cache = IrradianceCache::builder(Aabb::new([-4.0, -4.0, 0.0], [4.0, 4.0, 2.0])).build()?;
    // The host's path tracer keeps its mirror lobe at every bounce: so do hemisphere rays.
    let mut params = StratifiedParams::default();
    (params.diffuse_only, params.seed) = (false, seed);
    let samplers = StratifiedSampler::per_thread(caster, params)?;
    // A camera path: the host's, up to its first diffuse vertex, which becomes a query
    // (pixel size from the whole path's length; ray differentials would be exact).
    let path = |[x, y]: [u32; 2], s: u32| {
        let mut rng = Rng::new(host::pixel_seed(x, y, s) ^ seed);
        let v = host::first_diffuse(camera, x, y, &mut rng)?;
        let query = QueryPoint::new(v.hit.position, v.hit.normal)
            .with_pinhole_pixel_size(v.travelled, camera.pixel_angle(), v.hit.normal.dot(-v.dir))
            .with_pixel([x, y]);
        Ok((v.beta * v.hit.albedo() / std::f32::consts::PI, query))
    };
    // Pass 1 follows the first `spp` paths of every pixel: the very paths the image takes.
    let first_vertex = |pixel, s| path(pixel, s).ok().map(|(_, query)| query);
    let pixel = |pixel: [u32; 2]| {
        let sample = |s| match path(pixel, s) {
            Ok((weight, query)) => {
                let e = cache.get_or_insert_with_shared(&query, &samplers);
                weight * e.map_or(Vec3::ZERO, |e| e.irradiance())
            }
            Err(radiance) => radiance,
        };
        (0..spp).map(sample).sum::<Vec3>() / spp as f32
    };
    let settings = PassSettings {
        paths_per_pixel: spp,
        ..PassSettings::default()
    };
    let (w, h) = (camera.width, camera.height);
    let image = render_two_pass(&cache, w, h, &settings, &samplers, first_vertex, pixel);
    Ok((image.pixels, image.first_pass.stats, image.image_pass))
}
