//! Shading normals: the cache's records and the path tracer estimate the same integral on
//! meshes with vertex normals.
//!
//! The scene (`smooth`) has coarse smooth-normal meshes and a room and pedestal whose vertex
//! normals are *averaged* across their edges, as many exported models have: near an edge the
//! shading normal tilts up to 54.7° from the face, so a sizeable part of the shading
//! hemisphere lies below the geometric surface. A path tracer cannot continue a diffuse
//! reflection into the surface and drops those directions; a record must drop them too
//! (the query's geometric normal, `QueryPoint::with_geometric_normal`). Records that traced
//! them instead saw the surface itself from just above it and came out 2.4% too bright on
//! this scene (and on a public architectural model with `vn` normals).
//!
//! The comparison is made point by point where it matters — camera hits whose shading normal
//! differs from the face normal by more than 10° — between
//! * `path`: the indirect radiance of many paths through the pixel centre, and
//! * `ic`: Kd/π · E of a record sampled at that hit with the example tracer's ray caster,
//!
//! which estimate the same quantity with independent noise; their sums over all such points
//! must agree to within a bound derived from the measured noise.

use std::f32::consts::FRAC_1_PI;

use irradiance_cache::glam::Vec2;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{HemisphereSampler, QueryPoint, StratifiedParams, StratifiedSampler};

use irradiance_cache_tracer::camera::Camera;
use irradiance_cache_tracer::integrator::{Integrator, RecordCaster};
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::ray::Ray;
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::procedural::smooth;

const SIZE: u32 = 24;
const PATHS: u32 = 1024;

/// Sums over the compared points of the indirect radiance (channels added): the path
/// tracer's means with the variance of their sum, and the cache's estimates.
struct Comparison {
    points: usize,
    path: f64,
    path_variance: f64,
    cache: f64,
}

impl Comparison {
    /// The cache's sum relative to the path tracer's, minus one.
    fn bias(&self) -> f64 {
        self.cache / self.path - 1.0
    }
    /// One standard deviation of the path sum, relative.
    fn path_sigma(&self) -> f64 {
        self.path_variance.sqrt() / self.path
    }
}

/// Compares `ic` records and path tracing at the smooth-normal camera hits, with records
/// sampled with or without the geometric normal.
fn compare(max_depth: u32, geometric_normal: bool) -> Comparison {
    let scene = Scene::build(smooth(), LightSelection::Power);
    let camera = Camera::new(scene.camera.expect("smooth has a camera"), SIZE, SIZE);
    let integrator = Integrator::new(&scene, max_depth, 3);
    let caster = RecordCaster {
        integrator,
        light_samples: 1,
        secondary: None,
    };
    let params = StratifiedParams {
        polar_cells: 24,
        azimuthal_cells: 75,
        ..StratifiedParams::default()
    };
    let mut sampler = StratifiedSampler::new(caster, params).expect("valid sampler parameters");
    let mut out = Comparison {
        points: 0,
        path: 0.0,
        path_variance: 0.0,
        cache: 0.0,
    };
    for y in 0..SIZE {
        for x in 0..SIZE {
            let center = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let ray = Ray::new(camera.pose.eye, camera.direction(center), 0.0);
            let Some(hit) = scene.intersect(&ray) else {
                continue;
            };
            if hit.shading_normal.dot(hit.geometric_normal) > 10.0_f32.to_radians().cos() {
                continue;
            }
            let mut query = QueryPoint::new(hit.position, hit.shading_normal);
            if geometric_normal {
                query = query.with_geometric_normal(hit.geometric_normal);
            }
            let e = sampler.sample(&query).irradiance;
            let albedo = scene.material(&hit).diffuse;
            out.cache += f64::from((albedo * FRAC_1_PI * e).element_sum());

            let mut rng = Pcg32::new(u64::from(y * SIZE + x), 3);
            let (mut sum, mut sum2) = (0.0_f64, 0.0_f64);
            for _ in 0..PATHS {
                let l = f64::from(integrator.path(ray, 1, &mut rng).indirect.element_sum());
                sum += l;
                sum2 += l * l;
            }
            let mean = sum / f64::from(PATHS);
            out.path += mean;
            out.path_variance += (sum2 / f64::from(PATHS) - mean * mean) / f64::from(PATHS);
            out.points += 1;
        }
    }
    out
}

/// # The bound
/// The path sum's noise is measured (σ from the per-point sample variances); the records'
/// noise is of the same order (≈ 1800 rays against 1024 paths per point, but the records'
/// rays are stratified). 4σ of the path sum plus 0.8% for the records keeps the test clear
/// of noise while a record that traces the directions below the face (measured +2.4% on
/// this scene's whole image, ≈ +4% at these points) fails it.
fn check(max_depth: u32) {
    let with = compare(max_depth, true);
    let without = compare(max_depth, false);
    let bound = 4.0 * with.path_sigma() + 0.008;
    println!(
        "max depth {max_depth}: {} points; cache / path − 1 = {:+.4} with the geometric normal, \
         {:+.4} without; path σ {:.4}; bound {bound:.4}",
        with.points,
        with.bias(),
        without.bias(),
        with.path_sigma()
    );
    assert!(with.points > 40, "{} smooth-normal points", with.points);
    assert!(with.bias().abs() <= bound, "biased: {:+.4}", with.bias());
    // The test can tell: without the geometric normal the records are too bright.
    assert!(without.bias() > bound, "without: {:+.4}", without.bias());
}

#[test]
fn records_and_paths_agree_with_shading_normals_at_one_bounce() {
    check(2);
}

#[test]
fn records_and_paths_agree_with_shading_normals_at_full_depth() {
    check(16);
}

/// Records that carry the sky's dome (`Integrator::sky_in_cache`) estimate the whole image
/// as path tracing does: at every camera hit of the sky-lit scene, the `ic` radiance with
/// the dome in the records (no direct light left to sample: the scene has no sun and no
/// emitter) and with it sampled as direct light both agree with the path tracer's.
#[test]
fn records_that_carry_the_sky_keep_the_whole_image() {
    let scene = Scene::build(smooth(), LightSelection::Power);
    let camera = Camera::new(scene.camera.expect("smooth has a camera"), 12, 12);
    let params = StratifiedParams {
        polar_cells: 24,
        azimuthal_cells: 75,
        ..StratifiedParams::default()
    };
    let (mut path, mut path_variance, mut with, mut without) = (0.0, 0.0, 0.0, 0.0);
    for y in 0..camera.height {
        for x in 0..camera.width {
            let center = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let ray = Ray::new(camera.pose.eye, camera.direction(center), 0.0);
            let Some(hit) = scene.intersect(&ray) else {
                continue;
            };
            let query = QueryPoint::new(hit.position, hit.shading_normal)
                .with_geometric_normal(hit.geometric_normal);
            let mut rng = Pcg32::new(u64::from(y * 64 + x), 5);
            for (sky_in_cache, sum) in [(true, &mut with), (false, &mut without)] {
                let integrator = Integrator {
                    sky_in_cache,
                    ..Integrator::new(&scene, 16, 3)
                };
                let caster = RecordCaster {
                    integrator,
                    light_samples: 1,
                    secondary: None,
                };
                let e = StratifiedSampler::new(caster, params)
                    .expect("valid sampler parameters")
                    .sample(&query)
                    .irradiance;
                let l = integrator.irradiance_cached(&ray, &hit, Some(e), 256, 0, &mut rng);
                *sum += f64::from(l.total().element_sum());
            }
            let integrator = Integrator::new(&scene, 16, 3);
            let (mut sum, mut sum2) = (0.0_f64, 0.0_f64);
            for _ in 0..PATHS {
                let l = f64::from(integrator.path(ray, 1, &mut rng).total().element_sum());
                sum += l;
                sum2 += l * l;
            }
            let mean = sum / f64::from(PATHS);
            path += mean;
            path_variance += (sum2 / f64::from(PATHS) - mean * mean) / f64::from(PATHS);
        }
    }
    let sigma = path_variance.sqrt() / path;
    let bound = 4.0 * sigma + 0.01;
    println!(
        "whole image: ic / path − 1 = {:+.4} with the sky in the records, {:+.4} without; \
         path σ {sigma:.4}; bound {bound:.4}",
        with / path - 1.0,
        without / path - 1.0
    );
    assert!((with / path - 1.0).abs() <= bound);
    assert!((without / path - 1.0).abs() <= bound);
}
