//! The smallest complete integration, threads included: an analytic scene (a ground plane and
//! a sphere under a white sky), a pinhole camera, and the cache answering the indirect
//! irradiance, two passes rendered by four threads.
//!
//! `cargo run --release --example minimal` prints the cache statistics and a small ASCII
//! rendering of the ground's irradiance (the sphere's contact shadow). Everything below
//! "The integration" is the cache's glue (≤ 60 lines); above it is the tracer's own scene.

use std::f32::consts::PI;

use irradiance_cache::glam::Vec3;

/// A unit sphere resting on the plane z = 0: distance to the closest hit and its normal.
fn intersect(origin: Vec3, direction: Vec3) -> Option<(f32, Vec3)> {
    let mut best: Option<(f32, Vec3)> = None;
    if direction.z < 0.0 && -origin.z / direction.z > 1e-4 {
        best = Some((-origin.z / direction.z, Vec3::Z));
    }
    let oc = origin - Vec3::Z;
    let (b, c) = (oc.dot(direction), oc.length_squared() - 1.0);
    let t = -b - (b * b - c).max(0.0).sqrt();
    if b * b > c && t > 1e-4 && best.is_none_or(|(tb, _)| t < tb) {
        best = Some((t, (origin + direction * t - Vec3::Z).normalize()));
    }
    best
}

/// The camera ray of pixel (x, y) of a `w` × `h` image, from above the ground looking down.
fn camera_ray(x: u32, y: u32, w: u32, h: u32) -> (Vec3, Vec3) {
    let eye = Vec3::new(0.0, -6.0, 5.0);
    let forward = (Vec3::new(0.0, 0.0, 0.5) - eye).normalize();
    let right = forward.cross(Vec3::Z).normalize();
    let (u, v) = (
        (x as f32 + 0.5) / w as f32 - 0.5,
        (y as f32 + 0.5) / h as f32 - 0.5,
    );
    let dir = forward + right * (0.9 * u) - right.cross(forward) * (0.45 * v);
    (eye, dir.normalize())
}

/// The irradiance of each pixel relative to the open sky, as ASCII art.
fn print_ascii(image: &[f32], width: usize) {
    let ramp = b" .:-=+*#%@";
    for row in image.chunks(width) {
        let line = row
            .iter()
            .map(|&f| ramp[((f * 9.99) as usize).min(9)] as char);
        println!("{}", line.collect::<String>());
    }
}

// ---- The integration ----------------------------------------------------------------------
use irradiance_cache::{Aabb, CacheMode, IrradianceCache, QueryPoint, SampleRay, SampleResult};
use irradiance_cache::{StratifiedParams, StratifiedSampler};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Hemisphere rays: every surface black, the sky white, so E is the sky's visibility.
    // Start off the surface along the geometric normal; report every hit.
    let caster = |ray: &SampleRay| {
        let start = ray.origin + ray.geometric_normal * 1e-4;
        match intersect(start, ray.direction) {
            Some((t, _)) => SampleResult::hit(t, [0.0; 3]),
            None => SampleResult::escaped([1.0; 3]),
        }
    };
    let bounds = Aabb::new([-4.0, -4.0, 0.0], [4.0, 4.0, 2.0]);
    let cache = IrradianceCache::builder(bounds).accuracy(0.25).build()?;
    // One sampler per thread, built on its first miss.
    let samplers = StratifiedSampler::per_thread(caster, StratifiedParams::default())?;
    let (width, height, threads) = (48u32, 24u32, 4u32);
    let pixel_angle = 0.9 / width as f32; // radians per pixel
    let mut image = vec![0.0f32; (width * height) as usize];
    for pass in [CacheMode::Fill, CacheMode::InterpolateAndSample] {
        cache.set_mode(pass);
        let band = (width * height / threads) as usize;
        std::thread::scope(|s| {
            for (k, pixels) in image.chunks_mut(band).enumerate() {
                let (cache, samplers) = (&cache, &samplers);
                s.spawn(move || {
                    for (i, pixel) in pixels.iter_mut().enumerate() {
                        let i = (k * band + i) as u32;
                        let (x, y) = (i % width, i / width);
                        let (eye, dir) = camera_ray(x, y, width, height);
                        let Some((t, normal)) = intersect(eye, dir) else {
                            continue;
                        };
                        // Pixel footprint: world distance × pixel angle / √cos(view angle),
                        // the stretch capped at √2 (docs/integration.md).
                        let query = QueryPoint::new(eye + dir * t, normal)
                            .with_pinhole_pixel_size(t, pixel_angle, normal.dot(-dir))
                            .with_pixel([x, y]);
                        let e = cache.get_or_insert_with_shared(&query, samplers);
                        *pixel = e.map_or(0.0, |e| e.irradiance().x / PI);
                    }
                });
            }
        });
    }
    print_ascii(&image, width as usize);
    println!("{:?}", cache.stats());
    Ok(())
}
