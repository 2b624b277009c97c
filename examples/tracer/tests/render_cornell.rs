//! End-to-end check of the example tracer: on a small Cornell box, the irradiance-cached
//! render agrees with a brute-force path-traced reference, and no pixel is NaN or infinite.

use irradiance_cache_tracer::camera::Camera;
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::render::{
    IntegratorKind, RenderOutput, RenderSettings, SecondarySettings, render,
};
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::procedural::{CORNELL_CAMERA, cornell};

const SIZE: u32 = 32;

fn scene() -> Scene {
    Scene::build(
        cornell().expect("cornell-box.obj loads"),
        LightSelection::Power,
    )
}

fn camera() -> Camera {
    Camera::new(CORNELL_CAMERA, SIZE, SIZE)
}

/// The path-traced reference at `spp` samples through each pixel centre (no jitter, the
/// footprint of the 1-spp `ic` render, so edges compare pixel by pixel).
fn path(scene: &Scene, spp: u32, seed: u64) -> RenderOutput {
    let mut s = RenderSettings::new(IntegratorKind::Path);
    s.spp = spp;
    s.jitter = Some(false);
    s.seed = seed;
    render(scene, &camera(), &s)
}

fn ic(scene: &Scene) -> RenderOutput {
    ic_with(scene, None)
}

/// `ic`, optionally shading the record rays' hits with a secondary cache.
fn ic_with(scene: &Scene, secondary: Option<SecondarySettings>) -> RenderOutput {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    // One sample through each pixel centre, as the path-traced reference.
    s.spp = 1;
    // Enough light samples that the direct term's noise is negligible next to the cache's.
    s.light_samples = 256;
    s.cache.secondary = secondary;
    render(scene, &camera(), &s)
}

fn relative_difference(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

/// # The bounds
///
/// Errors are RMSEs relative to the reference's mean (all pixels, all channels).
///
/// **Reference noise, measured.** The reference averages two independent path renders A
/// and B of `HALF` spp each. Their difference has variance 2σ²(HALF) and the average's is
/// σ²(HALF)/2, so the reference's own noise is σ_ref = RMSE(A, B) / 2 — no guess needed.
/// At 2 × 4096 spp it is ≈ 0.7% of the full image and ≈ 2.8% of the indirect image (the
/// light is small and indirect paths are long). RMSE(ic, ref)² ≈ σ_ref² + σ_ic² + bias².
///
/// **Cache error, estimated.** Two terms, both in the indirect diffuse light (a quarter of
/// this image; the rest is direct light computed identically by both integrators):
/// * *record noise*: a record averages 16 × 50 = 800 path-traced hemisphere rays whose
///   radiance varies with a coefficient of variation of about 1.5 here (a ray sees the lit
///   ceiling or a dim wall), so each record's E is off by ≈ 1.5/√800 ≈ 5%. Measured: at
///   32 × 32 px, 4× the rays (32 × 100 cells) lowers the indirect error from 8.4% to
///   7.3%, which splits it into ≈ 4.8% noise and ≈ 6.9% interpolation;
/// * *interpolation*: at 32 × 32 px the records' footprints are clamped to at least 1.5
///   projected pixels, i.e. 1/20 of the image, so most records sit at Rmin and the
///   second-order error left after the gradients (≈ (d/R')² of the curvature of E) reaches
///   several percent near the walls' corners: the ≈ 7% above. (At 256 × 256 the same
///   scene measures ≈ 3.7% indirect error: the footprints shrink with the pixels.)
/// * the direct term (256 light samples per pixel): well below 1% of the full image.
///
/// So ic's own indirect error is ≈ 8.5%; the bound allows 12% (≈ 1.4 ×) on top of σ_ref.
/// For the full image, 8.5% of a quarter plus the direct term's noise is ≈ 2.2%; the bound
/// allows 3.5%. A real bug is far outside: counting direct light in the records (the classic
/// double counting) would multiply the indirect image by about 3, and dropping the indirect
/// diffuse term would remove a quarter of the full image — the mean checks alone (1% on the
/// full mean, 4% on the indirect mean, both measured at ≈ 0.2% and ≈ 1%) catch either.
#[test]
fn ic_converges_to_the_path_traced_reference() {
    const HALF: u32 = 4096;
    let scene = scene();
    let cached = ic(&scene);
    let (a, b) = (path(&scene, HALF, 1), path(&scene, HALF, 2));

    for (name, image) in [
        ("ic", &cached.image),
        ("ic indirect", &cached.indirect),
        ("path", &a.image),
        ("path indirect", &a.indirect),
    ] {
        assert_eq!(image.non_finite_count(), 0, "{name} has NaN/inf pixels");
        assert!(
            image.pixels.iter().all(|p| p.min_element() >= 0.0),
            "{name}"
        );
    }
    assert!(
        cached.records.len() > 50,
        "{} records",
        cached.records.len()
    );

    let reference = a.image.average(&b.image);
    let reference_indirect = a.indirect.average(&b.indirect);
    let noise = a.image.rmse(&b.image) / 2.0 / reference.mean();
    let noise_indirect = a.indirect.rmse(&b.indirect) / 2.0 / reference_indirect.mean();
    let error = cached.image.relative_rmse(&reference);
    let error_indirect = cached.indirect.relative_rmse(&reference_indirect);
    let bound = (noise * noise + 0.035 * 0.035).sqrt();
    let bound_indirect = (noise_indirect * noise_indirect + 0.12 * 0.12).sqrt();
    println!(
        "reference noise: full {noise:.4}, indirect {noise_indirect:.4}; ic error: full \
         {error:.4} (bound {bound:.4}), indirect {error_indirect:.4} (bound {bound_indirect:.4}); \
         {} records",
        cached.records.len()
    );
    // The reference must itself be good enough for the comparison to mean something.
    assert!(
        noise < 0.015 && noise_indirect < 0.05,
        "reference too noisy"
    );
    assert!(error <= bound, "full image: {error} > {bound}");
    assert!(
        error_indirect <= bound_indirect,
        "indirect image: {error_indirect} > {bound_indirect}"
    );
    let mean_error = relative_difference(cached.image.mean(), reference.mean());
    let mean_error_indirect =
        relative_difference(cached.indirect.mean(), reference_indirect.mean());
    println!("mean error: full {mean_error:.4}, indirect {mean_error_indirect:.4}");
    assert!(mean_error < 0.01, "full mean off by {mean_error}");
    assert!(
        mean_error_indirect < 0.04,
        "indirect mean off by {mean_error_indirect}"
    );
}

/// The first pass fills the cache in waves, so the records — and the image — do not depend
/// on the number of threads.
#[test]
fn ic_is_deterministic_across_thread_counts() {
    let scene = scene();
    let with = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool")
            .install(|| ic(&scene))
    };
    let (one, two) = (with(1), with(2));
    assert_eq!(one.records, two.records);
    assert_eq!(one.image, two.image);
}

/// With a secondary cache (filled by the overture in waves, read-only afterwards) the render
/// stays deterministic, and agrees with the render without one to within the cache's noise.
#[test]
fn the_secondary_cache_is_deterministic_and_unbiased() {
    let scene = scene();
    let secondary = Some(SecondarySettings::default());
    let with = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool")
            .install(|| ic_with(&scene, secondary))
    };
    let (one, two) = (with(1), with(2));
    assert!(one.secondary_records > 0);
    assert_eq!(one.records, two.records);
    assert_eq!(one.image, two.image);
    // Both estimate the same indirect light: the means agree to a few percent (each render's
    // indirect mean carries the records' noise, ~1% at this size).
    let plain = ic(&scene);
    let (a, b) = (one.indirect.mean(), plain.indirect.mean());
    assert!(relative_difference(a, b) < 0.03, "{a} vs {b}");
}

/// Edge refinement (more camera samples where rays through a pixel's corners see different
/// things) lowers the jittered image's error against a jittered reference and keeps its mean:
/// the decision uses its own rays, not the samples it refines.
#[test]
fn edge_refinement_lowers_the_error_and_keeps_the_mean() {
    let scene = scene();
    let jittered = |spp: u32, factor: u32, seed: u64| {
        let mut s = RenderSettings::new(IntegratorKind::Path);
        s.spp = spp;
        s.jitter = Some(true);
        s.edge_spp_factor = factor;
        s.seed = seed;
        render(&scene, &camera(), &s)
    };
    let reference = jittered(1024, 1, 100).image;
    let plain = jittered(16, 1, 1).image;
    let refined = jittered(16, 8, 1).image;
    let (e_plain, e_refined) = (
        plain.relative_rmse(&reference),
        refined.relative_rmse(&reference),
    );
    let mean_error = relative_difference(refined.mean(), reference.mean());
    println!(
        "16 spp: error {e_plain:.4} plain, {e_refined:.4} with edges × 8; mean off by {mean_error:.4}"
    );
    assert!(e_refined < 0.7 * e_plain, "{e_refined} vs {e_plain}");
    assert!(mean_error < 0.01, "mean off by {mean_error}");
}

/// The allocation rule of adaptive light samples: a quarter of the budget as the pilot, the
/// nominal budget at the reference spread, at least budget/8 more and at most 4 × budget.
#[test]
fn adaptive_light_samples_follow_the_spread() {
    use irradiance_cache_tracer::integrator::{ADAPTIVE_SPREAD, adaptive_sample_count};
    let budget = 256;
    assert_eq!(adaptive_sample_count(budget, ADAPTIVE_SPREAD), budget);
    assert_eq!(
        adaptive_sample_count(budget, 0.0),
        64 + 32,
        "full shadow or flat light"
    );
    assert_eq!(
        adaptive_sample_count(budget, 100.0),
        4 * budget,
        "a penumbra, capped"
    );
    assert!(adaptive_sample_count(budget, 0.5 * ADAPTIVE_SPREAD) < budget);
    assert!(adaptive_sample_count(budget, 2.0 * ADAPTIVE_SPREAD) > budget);
    assert_eq!(
        adaptive_sample_count(budget, f32::NAN),
        64 + 32,
        "NaN spread: the minimum"
    );
}

/// Adaptive light samples keep the direct light's mean: over the Cornell box's visible
/// points (penumbrae of both blocks included), 256 light samples per point with and without
/// adaptation agree within their seed-to-seed noise.
#[test]
fn adaptive_light_samples_keep_the_mean() {
    use irradiance_cache::glam::Vec2;
    use irradiance_cache::sampler::Pcg32;
    use irradiance_cache_tracer::integrator::Integrator;
    use irradiance_cache_tracer::ray::Ray;
    let scene = scene();
    let camera = Camera::new(CORNELL_CAMERA, 12, 12);
    let seeds = 6;
    let mut means = [Vec::new(), Vec::new()];
    for (adaptive, mean) in [false, true].into_iter().zip(&mut means) {
        let integrator = Integrator {
            adaptive_light_samples: adaptive,
            ..Integrator::new(&scene, 16, 3)
        };
        for seed in 0..seeds {
            let mut sum = 0.0f64;
            for y in 0..camera.height {
                for x in 0..camera.width {
                    let d = camera.direction(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
                    let ray = Ray::new(camera.pose.eye, d, 0.0);
                    let Some(hit) = scene.intersect(&ray) else {
                        continue;
                    };
                    let mut rng = Pcg32::new(seed * 1000 + u64::from(y * 12 + x), 9);
                    let out = integrator.irradiance_cached(&ray, &hit, None, 256, 0, &mut rng);
                    assert!(out.direct.is_finite());
                    sum += f64::from(out.direct.x + out.direct.y + out.direct.z);
                }
            }
            mean.push(sum);
        }
    }
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (m, var / v.len() as f64)
    };
    let ((fixed, var_fixed), (adaptive, var_adaptive)) = (stats(&means[0]), stats(&means[1]));
    let sigma = (var_fixed + var_adaptive).sqrt();
    assert!(
        // Measured: 0.0007 % apart with σ = 0.005 %; dividing by n + 2 instead of n (a bias
        // of 0.2 %) fails.
        (adaptive - fixed).abs() <= 4.0 * sigma + 1e-4 * fixed,
        "adaptive {adaptive} against fixed {fixed} (σ {sigma})"
    );
}

/// With the sky in the records the tracer lowers Rmin to `sky_min_pixels`; without a sky,
/// or with an explicit Rmin (`sky_min_pixels = None`), the limits stay as set.
#[test]
fn records_that_carry_the_sky_get_a_smaller_rmin() {
    use irradiance_cache::config::SpacingLimits;
    use irradiance_cache_tracer::render::{SKY_MIN_PIXELS, build_cache};
    let courtyard = Scene::build(
        irradiance_cache_tracer::scene::procedural::procedural_scene("courtyard")
            .expect("a procedural scene")
            .expect("it builds"),
        LightSelection::Power,
    );
    let min_of = |scene: &Scene, settings: &RenderSettings| match build_cache(scene, settings)
        .config()
        .spacing
        .limits
    {
        SpacingLimits::Pixels { min, .. } => min,
        SpacingLimits::World { .. } => panic!("pixel limits expected"),
    };
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    let default_min = match s.cache.config.spacing.limits {
        SpacingLimits::Pixels { min, .. } => min,
        SpacingLimits::World { .. } => panic!("pixel limits by default"),
    };
    assert!(SKY_MIN_PIXELS < default_min);
    assert_eq!(
        min_of(&courtyard, &s),
        SKY_MIN_PIXELS,
        "a sky: in the records"
    );
    assert_eq!(min_of(&scene(), &s), default_min, "no sky");
    s.sky_in_cache = Some(false);
    assert_eq!(
        min_of(&courtyard, &s),
        default_min,
        "the sky as direct light"
    );
    s.sky_in_cache = None;
    s.cache.sky_min_pixels = None;
    assert_eq!(min_of(&courtyard, &s), default_min, "an explicit Rmin");
}

/// At the tracer's defaults the image is anti-aliased (16 jittered samples per pixel), the
/// records stay sparse (at most one per 4 pixels) and the image pass adds few of them (at
/// most 10 %): the first pass's records, with its edge-pixel queries, cover what the
/// jittered samples see.
#[test]
fn defaults_render_anti_aliased_with_sparse_first_pass_records() {
    let s = RenderSettings::new(IntegratorKind::IrradianceCache);
    assert!(s.spp >= 16 && s.jitter.unwrap_or(s.spp > 1));
    let output = render(&scene(), &Camera::new(CORNELL_CAMERA, 64, 64), &s);
    let records = output.records.len() as f64;
    assert!(
        output.records_per_pixel() <= 0.25,
        "{} per pixel",
        output.records_per_pixel()
    );
    assert!(
        output.image_pass_inserts() as f64 <= 0.1 * records,
        "{} of {records} records from the image pass",
        output.image_pass_inserts()
    );
    assert_eq!(
        output.records_per_pixel(),
        records / (64.0 * 64.0),
        "records per pixel counts every record"
    );
    assert_eq!(output.image.non_finite_count(), 0);
}

/// The first pass's edge-pixel queries move records from the image pass into the first
/// pass: with them the image pass inserts fewer records than without.
#[test]
fn edge_pixel_queries_take_records_out_of_the_image_pass() {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    let camera = Camera::new(CORNELL_CAMERA, 48, 48);
    let with = render(&scene(), &camera, &s);
    s.cache.first_pass_edge_queries = false;
    let without = render(&scene(), &camera, &s);
    assert!(
        with.image_pass_inserts() < without.image_pass_inserts(),
        "image-pass inserts {} with edge queries, {} without",
        with.image_pass_inserts(),
        without.image_pass_inserts()
    );
    let first_pass = |o: &RenderOutput| o.first_pass_stats.map_or(0, |st| st.lookups);
    assert!(first_pass(&with) > first_pass(&without));
}
