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

use host::{Camera, Hit, Rng};
use irradiance_cache::glam::Vec3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (camera, spp) = (Camera::new(host::WIDTH, host::HEIGHT), host::SPP);
    let start = std::time::Instant::now();
    let rendered = render(&camera, spp, 0)?;
    println!(
        "with the cache: mean {:.4} in {:.2?}",
        rendered.mean,
        start.elapsed()
    );
    let start = std::time::Instant::now();
    let (mean, error) = host::path_traced(&camera, spp);
    println!(
        "path traced: mean {mean:.4} ± {error:.4} in {:.2?}",
        start.elapsed()
    );
    println!(
        "first pass {:?}\nimage pass {:?}",
        rendered.first_pass, rendered.image_pass
    );
    Ok(())
}

// ---- The integration ----------------------------------------------------------------------
use irradiance_cache::passes::{PassSettings, render_two_pass};
use irradiance_cache::sampler::{FirstHit, SampleRay, TraceColour};
use irradiance_cache::{Aabb, CacheStats, IrradianceCache, QueryPoint};
use irradiance_cache::{StratifiedParams, StratifiedSampler};

/// An image rendered with the cache and the statistics of its two passes.
pub struct Rendered {
    pub mean: f64,
    pub first_pass: CacheStats,
    pub image_pass: CacheStats,
}

/// Where a camera path first reaches a diffuse lobe: its throughput, hit and query; or the
/// radiance it carried out of the scene first.
enum FirstDiffuse {
    Vertex(Vec3, Hit, QueryPoint),
    Escaped(Vec3),
}

/// The host's camera path of `pixel` with `rng` (a jittered camera ray, its lobes picked as
/// the host picks them), followed to its first diffuse vertex.
fn first_diffuse(camera: &Camera, [x, y]: [u32; 2], rng: &mut Rng) -> FirstDiffuse {
    let mut dir = camera.direction(x as f32 + rng.next_f32(), y as f32 + rng.next_f32());
    let (mut origin, mut beta, mut travelled) = (camera.eye, Vec3::ONE, 0.0);
    for _ in 1..host::MAX_DEPTH {
        let Some(hit) = host::intersect(origin, dir) else {
            return FirstDiffuse::Escaped(beta * host::sky(dir));
        };
        travelled += hit.t;
        let Some((next, weight)) = host::pick_lobe(&hit, dir, rng) else {
            // Pixel size from the whole path's length (ray differentials would be exact).
            let query = QueryPoint::new(hit.position, hit.normal)
                .with_pinhole_pixel_size(travelled, camera.pixel_angle(), hit.normal.dot(-dir))
                .with_pixel([x, y]);
            return FirstDiffuse::Vertex(beta, hit, query);
        };
        (origin, dir, beta) = (hit.position + hit.normal * 1e-4, next, beta * weight);
    }
    FirstDiffuse::Escaped(Vec3::ZERO)
}

/// Renders `spp` jittered samples per pixel, two passes; `seed` picks the camera samples
/// and the hemisphere rays.
pub fn render(
    camera: &Camera,
    spp: u32,
    seed: u64,
) -> Result<Rendered, Box<dyn std::error::Error>> {
    // Hemisphere rays: the host's `trace`, its first hit reported (one search a ray).
    let caster = TraceColour(|ray: &SampleRay, first: &mut FirstHit| {
        let start = ray.origin + ray.geometric_normal * 1e-4;
        host::trace(
            start,
            ray.direction,
            ray.depth + 1,
            &mut Rng::new(ray.seed),
            first,
        )
    });
    let cache = IrradianceCache::builder(Aabb::new([-4.0, -4.0, 0.0], [4.0, 4.0, 2.0])).build()?;
    let params = StratifiedParams {
        diffuse_only: false,
        seed,
        ..StratifiedParams::default()
    };
    let samplers = StratifiedSampler::per_thread(caster, params)?;
    let path_rng = |[x, y]: [u32; 2], s: u32| Rng::new(host::pixel_seed(x, y, s) ^ seed);
    // Pass 1: the first diffuse vertices of the first `spp` camera paths of every pixel,
    // the very paths the image will follow.
    let first_vertex = |pixel, path| match first_diffuse(camera, pixel, &mut path_rng(pixel, path))
    {
        FirstDiffuse::Vertex(_, _, query) => Some(query),
        FirstDiffuse::Escaped(_) => None,
    };
    let pixel = |pixel: [u32; 2]| {
        let sample = |s| match first_diffuse(camera, pixel, &mut path_rng(pixel, s)) {
            FirstDiffuse::Escaped(radiance) => radiance,
            FirstDiffuse::Vertex(beta, hit, query) => {
                let e = cache.get_or_insert_with_shared(&query, &samplers);
                beta * hit.albedo() / std::f32::consts::PI
                    * e.map_or(Vec3::ZERO, |e| e.irradiance())
            }
        };
        (0..spp).map(sample).sum::<Vec3>() / spp as f32
    };
    let settings = PassSettings {
        paths_per_pixel: spp,
        ..PassSettings::default()
    };
    let (w, h) = (camera.width, camera.height);
    let image = render_two_pass(&cache, w, h, &settings, &samplers, first_vertex, pixel);
    Ok(Rendered {
        mean: host::mean(&image.pixels),
        first_pass: image.first_pass.stats,
        image_pass: image.image_pass,
    })
}
