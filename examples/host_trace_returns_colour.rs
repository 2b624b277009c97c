//! Integration for a renderer whose tracing function takes a ray and returns a colour (here
//! `host::trace` of `examples/common/host.rs`, a path tracer that picks a lobe at random at
//! each hit and reaches its sky only by bouncing). The function reports its first hit
//! through a `FirstHit`, so each hemisphere ray costs one closest-hit search; the host
//! changes nothing else. Both passes run through `passes::render_two_pass`.
//!
//! `cargo run --release --example host_trace_returns_colour` renders 160×120, prints the
//! image mean against the host's path tracing, and times the records with this caster and
//! with a caster that calls the host's `intersect` for the distance and then `trace` (two
//! searches a ray). Everything below "The integration" is cache code (docs/integration.md,
//! shape 2).

#[path = "common/host.rs"]
pub mod host;

use std::error::Error;
use std::time::Instant;

use host::{Camera, Rng};
use irradiance_cache::glam::Vec3;

fn main() -> Result<(), Box<dyn Error>> {
    host::compare_with_path_tracing(render)?;
    // The caster shapes, timed over the same 400 records (one thread).
    let two_searches = |ray: &SampleRay, first: &mut FirstHit| {
        let start = ray.origin + ray.geometric_normal * 1e-4;
        if let Some(hit) = host::intersect(start, ray.direction) {
            first.hit(hit.t, hit.back_face);
        }
        let mut unused = FirstHit::default();
        host::trace(
            start,
            ray.direction,
            ray.depth + 1,
            &mut Rng::new(ray.seed),
            &mut unused,
        )
    };
    for (name, time) in [
        (
            "one search (FirstHit)",
            time_records(TraceColour(one_search)),
        ),
        (
            "intersect, then trace",
            time_records(TraceColour(two_searches)),
        ),
    ] {
        println!(
            "{name}: {:.1} µs a record, {:.2} M rays/s",
            time * 1e6,
            800.0 / time / 1e6
        );
    }
    Ok(())
}

/// Seconds per record of a default sampler with `caster`, over 400 points of the ground.
fn time_records(caster: impl RayCaster) -> f64 {
    let mut sampler = StratifiedSampler::new(caster, StratifiedParams::default()).unwrap();
    let start = Instant::now();
    for i in 0..400 {
        let p = Vec3::new(-2.0 + 0.01 * i as f32, -1.5, 0.0);
        std::hint::black_box(sampler.sample(&QueryPoint::new(p, Vec3::Z)));
    }
    start.elapsed().as_secs_f64() / 400.0
}

// ---- The integration ----------------------------------------------------------------------
use irradiance_cache::passes::{PassSettings, render_two_pass};
use irradiance_cache::sampler::{FirstHit, RayCaster, SampleRay, TraceColour};
use irradiance_cache::{Aabb, CacheStats, HemisphereSampler, IrradianceCache, QueryPoint};
use irradiance_cache::{StratifiedParams, StratifiedSampler};

/// The image, row-major, and the statistics of its two passes.
type Rendered = (Vec<Vec3>, CacheStats, CacheStats);

/// Hemisphere rays: the host's `trace` from the record's vertex on, its first hit reported.
fn one_search(ray: &SampleRay, first: &mut FirstHit) -> Vec3 {
    let start = ray.origin + ray.geometric_normal * 1e-4;
    host::trace(
        start,
        ray.direction,
        ray.depth + 1,
        &mut Rng::new(ray.seed),
        first,
    )
}

/// Renders `spp` jittered samples per pixel, two passes; `seed` picks the camera samples
/// and the hemisphere rays.
pub fn render(camera: &Camera, spp: u32, seed: u64) -> Result<Rendered, Box<dyn Error>> {
    let cache = IrradianceCache::builder(Aabb::new([-4.0, -4.0, 0.0], [4.0, 4.0, 2.0])).build()?;
    // The host's path tracer keeps its mirror lobe at every bounce: so do hemisphere rays.
    let params = StratifiedParams {
        diffuse_only: false,
        seed,
        ..StratifiedParams::default()
    };
    let samplers = StratifiedSampler::per_thread(TraceColour(one_search), params)?;
    // The camera hit through image point (x + jx, y + jy), and its query.
    let camera_hit = |[x, y]: [u32; 2], jx: f32, jy: f32| {
        let dir = camera.direction(x as f32 + jx, y as f32 + jy);
        let Some(hit) = host::intersect(camera.eye, dir) else {
            return Err(host::sky(dir));
        };
        let query = QueryPoint::new(hit.position, hit.normal)
            .with_pinhole_pixel_size(hit.t, camera.pixel_angle(), hit.normal.dot(-dir))
            .with_pixel([x, y]);
        Ok((dir, hit, query))
    };
    // The image: the host's first lobe choice at the camera hit; the diffuse lobe's
    // indirect light from the cache, the other lobe traced by the host.
    let pixel = |[x, y]: [u32; 2]| {
        let sample = |s: u32| {
            let mut rng = Rng::new(host::pixel_seed(x, y, s) ^ seed);
            let (dir, hit, query) = match camera_hit([x, y], rng.next_f32(), rng.next_f32()) {
                Ok(found) => found,
                Err(sky) => return sky,
            };
            if let Some((next, weight)) = host::pick_lobe(&hit, dir, &mut rng) {
                let start = hit.position + hit.normal * 1e-4;
                return weight * host::trace(start, next, 2, &mut rng, &mut FirstHit::default());
            }
            let e = cache.get_or_insert_with_shared(&query, &samplers);
            hit.albedo() / std::f32::consts::PI * e.map_or(Vec3::ZERO, |e| e.irradiance())
        };
        (0..spp).map(sample).sum::<Vec3>() / spp as f32
    };
    // Pass 1 at the pixel centres' camera hits.
    let first_vertex = |pixel, _path| camera_hit(pixel, 0.5, 0.5).ok().map(|(.., query)| query);
    let (w, h, settings) = (camera.width, camera.height, PassSettings::default());
    let image = render_two_pass(&cache, w, h, &settings, &samplers, first_vertex, pixel);
    Ok((image.pixels, image.first_pass.stats, image.image_pass))
}
