//! The three integration examples (`examples/host_*.rs`, docs/integration.md) render their
//! scene with the cache, and each image's mean matches the host's own path tracing at the
//! same resolution and samples per pixel, within that path tracing's noise.
// Each example includes the host module; the test takes the examples as they are.
#![allow(clippy::duplicate_mod)]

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
const REFERENCE_SPP: u32 = 256;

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
    let (width, height, spp) = (host::WIDTH, host::HEIGHT, host::SPP);
    let camera = Camera::new(width, height);
    let (mean, error) = host::path_traced(&camera, REFERENCE_SPP);
    let reference = (mean, error * f64::from(REFERENCE_SPP / spp).sqrt());
    let shade =
        mean_over_seeds(|seed| host::mean(&shade_from_hit::render(&camera, spp, seed).unwrap().0));
    assert_matches("shade from hit", shade, reference);
    let camera = trace_returns_colour::host::Camera::new(width, height);
    let trace = mean_over_seeds(|seed| {
        host::mean(&trace_returns_colour::render(&camera, spp, seed).unwrap().0)
    });
    assert_matches("trace returns colour", trace, reference);
    let camera = whole_image::host::Camera::new(width, height);
    let whole =
        mean_over_seeds(|seed| host::mean(&whole_image::render(&camera, spp, seed).unwrap().0));
    assert_matches("whole image", whole, reference);
}

#[test]
fn the_image_passes_insert_few_records() {
    // Each example's first pass queries what its image pass shades: the image pass adds at
    // most 5 % to the first pass's records, and its inserts are all second-pass inserts.
    let (width, height, spp) = (host::WIDTH, host::HEIGHT, host::SPP);
    let (_, first, image) = shade_from_hit::render(&Camera::new(width, height), spp, 1).unwrap();
    let camera = trace_returns_colour::host::Camera::new(width, height);
    let (_, first_2, image_2) = trace_returns_colour::render(&camera, spp, 1).unwrap();
    let camera = whole_image::host::Camera::new(width, height);
    let (_, first_3, image_3) = whole_image::render(&camera, spp, 1).unwrap();
    for (first, image) in [(first, image), (first_2, image_2), (first_3, image_3)] {
        assert!(
            first.inserts > 100 && first.second_pass_inserts == 0,
            "{first:?}"
        );
        assert_eq!(image.inserts, image.second_pass_inserts);
        assert!(20 * image.second_pass_inserts <= first.inserts, "{image:?}");
    }
}
