//! The three integration examples (`examples/host_*.rs`, docs/integration.md) render their
//! scene with the cache, and each image's mean matches the host's own path tracing at the
//! same resolution and samples per pixel, within that path tracing's noise.

#[allow(dead_code)]
#[path = "../examples/host_shade_from_hit.rs"]
mod shade_from_hit;
#[allow(dead_code)]
#[path = "../examples/host_trace_returns_colour.rs"]
mod trace_returns_colour;
#[allow(dead_code)]
#[path = "../examples/host_whole_image.rs"]
mod whole_image;

use shade_from_hit::host::{self, Camera};

/// Cache renders per shape, with different sampler and camera seeds.
const SEEDS: u64 = 2;
/// Reference paths per pixel (its standard error is rescaled to the examples' `SPP`).
const REFERENCE_SPP: u32 = 64;

/// The mean of `render` over [`SEEDS`] seeds and the standard error of that mean.
fn mean_over_seeds(render: impl Fn(u64) -> f64) -> (f64, f64) {
    let means: Vec<f64> = (0..SEEDS).map(|seed| render(seed + 1)).collect();
    let n = SEEDS as f64;
    let mean = means.iter().sum::<f64>() / n;
    let variance = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (variance / n).sqrt())
}

/// The cache's mean (± its spread over seeds) within 3 standard errors of the path-traced
/// image at `host::SPP` paths per pixel.
fn assert_matches(
    shape: &str,
    (cached, cached_error): (f64, f64),
    (traced, traced_error): (f64, f64),
) {
    let sigma = cached_error.hypot(traced_error);
    let off = cached - traced;
    println!(
        "{shape}: cache {cached:.5} ± {cached_error:.5}, path traced {traced:.5}, σ at {} spp \
         {traced_error:.5}: {:+.3} %",
        host::SPP,
        100.0 * off / traced
    );
    assert!(
        off.abs() < 3.0 * sigma,
        "{shape}: off by {off:.5}, σ = {sigma:.5}"
    );
}

#[test]
fn every_host_shape_matches_its_path_tracer() {
    let camera = Camera::new(host::WIDTH, host::HEIGHT);
    let (mean, error) = host::path_traced(&camera, REFERENCE_SPP);
    let reference = (mean, error * f64::from(REFERENCE_SPP / host::SPP).sqrt());
    let shade = mean_over_seeds(|seed| {
        shade_from_hit::render(&camera, host::SPP, seed)
            .unwrap()
            .mean
    });
    assert_matches("shade from hit", shade, reference);
    let camera = trace_returns_colour::host::Camera::new(host::WIDTH, host::HEIGHT);
    let trace = mean_over_seeds(|seed| {
        trace_returns_colour::render(&camera, host::SPP, seed)
            .unwrap()
            .mean
    });
    assert_matches("trace returns colour", trace, reference);
    let camera = whole_image::host::Camera::new(host::WIDTH, host::HEIGHT);
    let whole = mean_over_seeds(|seed| whole_image::render(&camera, host::SPP, seed).unwrap().mean);
    assert_matches("whole image", whole, reference);
}

#[test]
fn the_second_pass_inserts_few_records() {
    // Every example's first pass queries what its image pass shades: the image pass adds
    // at most 5 % to the first pass's records.
    let camera = whole_image::host::Camera::new(host::WIDTH, host::HEIGHT);
    let whole = whole_image::render(&camera, host::SPP, 1).unwrap();
    assert_eq!(
        whole.image_pass.inserts,
        whole.image_pass.second_pass_inserts
    );
    assert!(whole.first_pass.inserts > 0);
    assert!(
        20 * whole.image_pass.second_pass_inserts <= whole.first_pass.inserts,
        "{:?}",
        whole.image_pass
    );
    let camera = Camera::new(host::WIDTH, host::HEIGHT);
    let shade = shade_from_hit::render(&camera, host::SPP, 1).unwrap();
    assert!(
        20 * shade.image_pass.second_pass_inserts <= shade.first_pass.inserts,
        "{:?}",
        shade.image_pass
    );
}
