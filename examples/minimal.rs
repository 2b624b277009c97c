//! The smallest complete integration: an analytic scene (a ground plane and a sphere under a
//! white sky), a pinhole camera, and the cache answering the indirect irradiance.
//!
//! `cargo run --release --example minimal` prints the cache statistics and a small ASCII
//! rendering of the ground's irradiance (the sphere's contact shadow).

use std::f32::consts::PI;

use irradiance_cache::glam::Vec3;
use irradiance_cache::{
    Aabb, CacheMode, IrradianceCache, QueryPoint, RayCaster, SampleRay, SampleResult,
    StratifiedParams, StratifiedSampler,
};

/// A unit sphere resting on the plane z = 0.
const SPHERE_CENTER: Vec3 = Vec3::new(0.0, 0.0, 1.0);

/// The renderer's scene: closest hit against the plane and the sphere.
struct Scene;

impl Scene {
    /// Distance to the closest hit and the normal there, if any.
    fn intersect(&self, origin: Vec3, direction: Vec3) -> Option<(f32, Vec3)> {
        let mut best: Option<(f32, Vec3)> = None;
        if direction.z < 0.0 {
            let t = -origin.z / direction.z;
            if t > 1e-4 {
                best = Some((t, Vec3::Z));
            }
        }
        let oc = origin - SPHERE_CENTER;
        let b = oc.dot(direction);
        let disc = b * b - (oc.length_squared() - 1.0);
        if disc > 0.0 {
            let t = -b - disc.sqrt();
            if t > 1e-4 && best.is_none_or(|(tb, _)| t < tb) {
                best = Some((t, (origin + direction * t - SPHERE_CENTER).normalize()));
            }
        }
        best
    }
}

/// The glue: the cache's hemisphere sampler asks the renderer to trace a ray.
/// Here every surface is black (albedo 0) and the sky white, so E is the sky's visibility.
impl RayCaster for Scene {
    fn trace(&self, ray: &SampleRay) -> SampleResult {
        let origin = ray.origin + ray.geometric_normal * 1e-4;
        match self.intersect(origin, ray.direction) {
            Some((t, _)) => SampleResult::hit(t, Vec3::ZERO),
            None => SampleResult::escaped(Vec3::ONE),
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = Scene;
    let bounds = Aabb::new(Vec3::new(-4.0, -4.0, 0.0), Vec3::new(4.0, 4.0, 2.0));
    let cache = IrradianceCache::builder(bounds).accuracy(0.25).build()?;
    let caster = |ray: &SampleRay| scene.trace(ray);
    let mut sampler = StratifiedSampler::new(caster, StratifiedParams::default())?;

    // A camera above the ground looking down; 48 × 24 "pixels".
    let (width, height) = (48u32, 24u32);
    let eye = Vec3::new(0.0, -6.0, 5.0);
    let pixel_angle = 0.9 / width as f32;
    let mut image = vec![0.0f32; (width * height) as usize];
    for pass in [CacheMode::Fill, CacheMode::ReadOnly] {
        cache.set_mode(pass);
        for y in 0..height {
            for x in 0..width {
                let u = (x as f32 + 0.5) / width as f32 - 0.5;
                let v = (y as f32 + 0.5) / height as f32 - 0.5;
                let forward = (Vec3::new(0.0, 0.0, 0.5) - eye).normalize();
                let right = forward.cross(Vec3::Z).normalize();
                let up = right.cross(forward);
                let direction = (forward + right * (0.9 * u) - up * (0.45 * v)).normalize();
                let Some((t, normal)) = scene.intersect(eye, direction) else {
                    continue;
                };
                // The query: position, normal, and the pixel's footprint at the hit.
                let query = QueryPoint::new(eye + direction * t, normal)
                    .with_pixel_size(t * pixel_angle / normal.dot(-direction).max(0.1))
                    .with_pixel([x, y]);
                let e = cache.get_or_insert_with(&query, &mut sampler)?.irradiance();
                image[(y * width + x) as usize] = e.x / PI;
            }
        }
    }
    let ramp = b" .:-=+*#%@";
    for row in image.chunks(width as usize) {
        let line: String = row
            .iter()
            .map(|&f| ramp[((f * 9.99) as usize).min(9)] as char)
            .collect();
        println!("{line}");
    }
    println!("{:?}", cache.stats());
    Ok(())
}
