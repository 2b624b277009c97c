//! Records on concave edges with the example tracer's own ray caster: shading points exactly
//! on the floor–wall edges of the `corner` room (as pixel centres land in tracers whose
//! camera lines up with the walls) give records like their neighbours two pixels away, and
//! the contact handling is what makes them so.

use irradiance_cache::glam::Vec3;
use irradiance_cache::{HemisphereSampler, QueryPoint, StratifiedParams, StratifiedSampler};

use irradiance_cache_tracer::integrator::{Integrator, RecordCaster};
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::procedural::corner;

/// A pixel's footprint at the room's scale (4 m across 256 pixels, roughly).
const PIXEL: f32 = 0.015;

/// Mean red-channel-summed irradiance of records at `points` on the floor, and how many were
/// sampled again after touching a wall.
fn mean_irradiance(scene: &Scene, points: &[Vec3], contact_pixels: f32) -> (f64, usize) {
    let caster = RecordCaster {
        integrator: Integrator::new(scene, 16, 3),
        light_samples: 4,
        secondary: None,
    };
    let params = StratifiedParams {
        contact_pixels,
        ..StratifiedParams::default()
    };
    let mut sampler = StratifiedSampler::new(caster, params).expect("valid sampler parameters");
    let mut sum = 0.0;
    let mut resampled = 0;
    for &p in points {
        let query = QueryPoint::new(p, Vec3::Y)
            .with_geometric_normal(Vec3::Y)
            .with_pixel_size(PIXEL);
        let e = sampler.sample(&query);
        sum += f64::from(e.irradiance.element_sum());
        resampled += usize::from(e.contact_resampled);
    }
    (sum / points.len() as f64, resampled)
}

#[test]
fn records_on_concave_edges_match_their_neighbours() {
    let scene = Scene::build(corner(), LightSelection::Power);
    // Along the walls x = 0 (red), x = 4 and z = 0, away from the room's corners.
    let along = |f: &dyn Fn(f32) -> Vec3| -> Vec<Vec3> {
        (0..8).map(|i| f(1.0 + 0.25 * i as f32)).collect()
    };
    let mut edge = along(&|t| Vec3::new(0.0, 0.0, t));
    edge.extend(along(&|t| Vec3::new(4.0, 0.0, t)));
    edge.extend(along(&|t| Vec3::new(t, 0.0, 0.0)));
    let d = 2.0 * PIXEL;
    let mut beside = along(&|t| Vec3::new(d, 0.0, t));
    beside.extend(along(&|t| Vec3::new(4.0 - d, 0.0, t)));
    beside.extend(along(&|t| Vec3::new(t, 0.0, d)));

    let (on_edge, resampled) = mean_irradiance(&scene, &edge, 0.05);
    let (unhandled, _) = mean_irradiance(&scene, &edge, 0.0);
    let (neighbours, _) = mean_irradiance(&scene, &beside, 0.05);
    println!(
        "edge / neighbours: {:.4} handled ({resampled} of {} resampled), {:.4} unhandled",
        on_edge / neighbours,
        edge.len(),
        unhandled / neighbours
    );
    assert!(resampled >= edge.len() / 2, "{resampled} resampled");
    // Without contact handling the edge records see through the wall (half their light).
    assert!(
        unhandled / neighbours < 0.8,
        "the edge does not leak: {unhandled}"
    );
    // 24 records of 800 rays each side: a few percent of noise on each mean.
    assert!(
        (on_edge / neighbours - 1.0).abs() < 0.05,
        "{on_edge} vs {neighbours}"
    );
}

/// The BVH finds what the edge records need: surfaces closer than obvhs's near clip of 10⁻⁴
/// (here 10⁻⁵ away) and rays along the axes, whose −0 direction components its triangle test
/// used to reject.
#[test]
fn the_bvh_finds_near_surfaces_and_axis_aligned_rays() {
    use irradiance_cache_tracer::ray::Ray;
    let scene = Scene::build(corner(), LightSelection::Power);
    let d = Vec3::new(-0.95, 0.29, 0.1).normalize();
    let near = scene.intersect(&Ray::new(Vec3::new(1e-5, 0.5, 2.0), d, 0.0));
    let t = near.expect("the wall 10⁻⁵ away").t;
    assert!((t - 1e-5 / -d.x).abs() < 1e-6, "{t}");
    for axis in [-Vec3::X, Vec3::X, -Vec3::Y, Vec3::Y, -Vec3::Z, Vec3::Z] {
        let hit = scene.intersect(&Ray::new(Vec3::new(2.0, 1.0, 2.0), axis, 0.0));
        assert!(hit.is_some(), "{axis} escapes the closed room");
    }
}

/// The low-discrepancy sequences' steps are φ_d⁻¹ with φ_d the root of x^(d+1) = x + 1 (the
/// tabulated φ₂ and φ₄ included): consecutive points differ by it modulo 1.
#[test]
fn kronecker_steps_are_the_generalised_golden_ratios() {
    use irradiance_cache::sampler::Pcg32;
    use irradiance_cache_tracer::sampling::Kronecker;
    let step = |p: &[f32], q: &[f32]| f64::from((q[0] - p[0]).rem_euclid(1.0));
    let mut rng = Pcg32::new(3, 1);
    let two = Kronecker::<2>::new(&mut rng);
    let four = Kronecker::<4>::new(&mut rng);
    for (d, alpha) in [
        (2, step(&two.point(0), &two.point(1))),
        (4, step(&four.point(0), &four.point(1))),
    ] {
        let phi = 1.0 / alpha;
        assert!(
            (phi.powi(d + 1) - phi - 1.0).abs() < 1e-5,
            "d = {d}: φ = {phi}"
        );
    }
}
