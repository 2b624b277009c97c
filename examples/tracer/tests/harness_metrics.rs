//! The time-vs-error harness's measures (`irradiance_cache_tracer::measure`): the worst-1 %
//! share measures of an image's dynamic range, the noise-subtracted relative RMSE and its
//! 9 × 9-blurred form, against values known in closed form; the suite's scenes, sizes and
//! summary line (`irradiance_cache_tracer::measure::suite`).

use irradiance_cache::glam::Vec3;
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::measure::metrics::{
    BatchStatistics, blurred_relative_rmse, dynamic_range_share, equal_error_speedup,
    fit_inverse_sqrt, noise_of_average, power_noise_share, relative_rmse, relative_rmse_with_noise,
};
use irradiance_cache_tracer::measure::suite::{
    DEFAULTS_SPP, DefaultsSpeedup, SUITE, SuiteKind, minimum_per_scene, path_ladder, summary_line,
};
use irradiance_cache_tracer::scene::procedural::SCENE_NAMES;

/// A `width` × `height` image of one grey value, with `bright` pixels of `bright_value`.
fn image(width: u32, height: u32, bright: usize, bright_value: f32) -> Image {
    let mut image = Image::new(width, height);
    for (i, p) in image.pixels.iter_mut().enumerate() {
        *p = Vec3::splat(if i < bright { bright_value } else { 1.0 });
    }
    image
}

#[test]
fn a_flat_image_puts_one_percent_of_a_relative_error_in_its_worst_percent() {
    let share = dynamic_range_share(&image(100, 100, 0, 1.0));
    assert!((share - 0.01).abs() < 1e-12, "{share}");
}

#[test]
fn the_brightest_percent_carries_its_share_of_the_squares() {
    // 100 of 10 000 pixels at 10: their squares 100 · 100 = 10⁴ of 10⁴ + 9 900.
    let share = dynamic_range_share(&image(100, 100, 100, 10.0));
    let expected = 1.0e4 / (1.0e4 + 9.9e3);
    assert!(
        (share - expected).abs() < 1e-9,
        "{share} against {expected}"
    );
}

#[test]
fn gaussian_noise_on_a_flat_image_matches_the_chi_square_tail() {
    // Σ_c z_c² is χ² with 3 degrees of freedom; E[X · 1{X > q}] = 3 · P(χ²₅ > q), so the top
    // 1 % (q = 11.345) carries P(χ²₅ > 11.345) = 0.0449 of the sum.
    let flat = image(300, 300, 0, 2.0);
    for exponent in [0.0, 0.5, 1.0] {
        let share = power_noise_share(&flat, exponent, 4);
        assert!((share - 0.0449).abs() < 0.002, "α = {exponent}: {share}");
    }
}

#[test]
fn the_share_falls_as_the_error_follows_the_value_less() {
    // 1 % of the pixels 8× brighter: relative error concentrates there, absolute does not.
    let contrast = image(200, 200, 400, 8.0);
    let shares: Vec<f64> = [1.0, 0.5, 0.0]
        .iter()
        .map(|&a| power_noise_share(&contrast, a, 4))
        .collect();
    // Deterministic relative error: the bright 1 % hold 64 · 400 of 64 · 400 + 39 600.
    let expected = 64.0 * 400.0 / (64.0 * 400.0 + 39_600.0);
    assert!((dynamic_range_share(&contrast) - expected).abs() < 1e-9);
    // Gaussian relative error: about as much (the bright pixels' squares scatter too).
    assert!(
        (shares[0] - expected).abs() < 0.03,
        "{shares:?} against {expected}"
    );
    assert!(shares[0] > shares[1] && shares[1] > shares[2], "{shares:?}");
    assert!((shares[2] - 0.0449).abs() < 0.003, "{shares:?}");
}

#[test]
fn a_black_image_has_no_share_and_no_nan() {
    let black = image(50, 50, 2_500, 0.0);
    for share in [
        dynamic_range_share(&black),
        power_noise_share(&black, 1.0, 2),
        power_noise_share(&black, 0.0, 2),
    ] {
        assert!(share.is_finite(), "{share}");
    }
    assert_eq!(dynamic_range_share(&black), 0.0);
    assert_eq!(power_noise_share(&black, 1.0, 2), 0.0);
}

/// A `width` × `height` image of one grey value.
fn flat(width: u32, height: u32, value: f32) -> Image {
    image(width, height, (width * height) as usize, value)
}

#[test]
fn the_relative_rmse_subtracts_the_reference_noise() {
    // Every channel 0.1 above a reference of 1: mean squared difference 0.01.
    let reference = flat(20, 10, 1.0);
    let render = flat(20, 10, 1.1);
    let channels = 3 * 20 * 10;
    let exact = relative_rmse(&render, &reference, &vec![0.0; channels]);
    assert!((exact - 0.1).abs() < 1e-6, "{exact}");
    // A reference noise of variance 0.0036 per channel leaves √(0.01 − 0.0036) = 0.08.
    let corrected = relative_rmse(&render, &reference, &vec![0.0036; channels]);
    assert!((corrected - 0.08).abs() < 1e-6, "{corrected}");
    let known = relative_rmse_with_noise(&render, &reference, 0.0036);
    assert!(
        (known - corrected).abs() < 1e-12,
        "{known} against {corrected}"
    );
    // More noise than difference: zero, not NaN.
    assert_eq!(
        relative_rmse(&render, &reference, &vec![0.02; channels]),
        0.0
    );
}

#[test]
fn two_renders_give_the_noise_of_their_average() {
    // A − B = 0.4 everywhere: E[(A − B)²] = Var A + Var B, so Var((A + B)/2) = 0.16 / 4.
    let (a, b) = (flat(8, 8, 1.2), flat(8, 8, 0.8));
    assert!((noise_of_average(&a, &b) - 0.04).abs() < 1e-6);
}

#[test]
fn batches_give_their_mean_and_the_variance_of_that_mean() {
    // Batches 1 and 3: mean 2, sample variance 2, variance of the mean 2 / 2 = 1.
    let mut statistics = BatchStatistics::new(4);
    statistics.add(&flat(2, 2, 1.0));
    statistics.add(&flat(2, 2, 3.0));
    let (mean, variance) = statistics.finish(2, 2);
    assert!(mean.pixels.iter().all(|&p| p == Vec3::splat(2.0)));
    assert_eq!(variance.len(), 12);
    assert!(
        variance.iter().all(|&v| (v - 1.0).abs() < 1e-12),
        "{variance:?}"
    );
}

#[test]
fn the_blur_keeps_an_offset_and_removes_a_checkerboard() {
    let reference = image(90, 90, 0, 1.0);
    let none = vec![0.0; 3 * 90 * 90];
    let mut offset = reference.clone();
    for p in &mut offset.pixels {
        *p += Vec3::splat(0.1);
    }
    let kept = blurred_relative_rmse(&offset, &reference, &none, 4);
    assert!((kept - 0.1).abs() < 1e-6, "{kept}");
    let mut checker = reference.clone();
    for (i, p) in checker.pixels.iter_mut().enumerate() {
        let sign = if (i % 90 + i / 90) % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        *p += Vec3::splat(0.1 * sign);
    }
    let raw = relative_rmse(&checker, &reference, &none);
    let blurred = blurred_relative_rmse(&checker, &reference, &none, 4);
    assert!((raw - 0.1).abs() < 1e-6, "{raw}");
    // A 9 × 9 window holds one unpaired sign: 0.1 / 81 inside, more at the clipped borders.
    assert!(
        blurred < raw / 20.0 && blurred > 0.0,
        "{blurred} against {raw}"
    );
    // The reference's noise is subtracted: its variance of 0.01 per channel, over 81 pixels
    // a window's mean carries 0.01/81, which takes the offset's 0.1 to √(0.01 − 0.01/81).
    let noisy = vec![0.01; 3 * 90 * 90];
    let subtracted = blurred_relative_rmse(&offset, &reference, &noisy, 4);
    assert!(subtracted < kept && subtracted > 0.099, "{subtracted}");
}

#[test]
fn the_equal_error_speedup_inverts_the_fit() {
    // Path tracing on e = 0.2/√t exactly; a render of error 0.02 in 10 s: path tracing
    // needs (0.2/0.02)² = 100 s.
    let path: Vec<(f64, f64)> = [1.0, 4.0, 16.0]
        .iter()
        .map(|&t: &f64| (t, 0.2 / t.sqrt()))
        .collect();
    let c = fit_inverse_sqrt(&path);
    assert!((c - 0.2).abs() < 1e-12, "{c}");
    assert!((equal_error_speedup(c, 0.02, 10.0) - 10.0).abs() < 1e-9);
    assert!(equal_error_speedup(c, 0.0, 10.0).is_infinite());
}

#[test]
fn the_suite_runs_five_named_scenes_at_their_sizes() {
    let labels: Vec<&str> = SUITE.iter().map(|s| s.label).collect();
    assert_eq!(
        labels,
        [
            "cornell",
            "veach-ajar",
            "courtyard",
            "modern-hall",
            "studio"
        ]
    );
    for s in SUITE.iter().filter_map(|s| s.procedural) {
        assert!(SCENE_NAMES.contains(&s), "{s} is not a procedural scene");
    }
    // The files the repository ships are there; Modern Hall's is loaded from its path.
    for s in &SUITE[..2] {
        assert_eq!(s.missing_file(), None, "{}", s.label);
    }
    let hall = &SUITE[3];
    assert!(hall.load_name().ends_with("modern-hall/scene.xml"));
    let cornell = &SUITE[0];
    assert_eq!(cornell.kind, SuiteKind::Cornell);
    assert_eq!(cornell.size(false, None, None), (512, 512));
    assert_eq!(cornell.size(true, None, None), (256, 256));
    assert_eq!(cornell.size(true, Some(48), None), (48, 48));
    let veach = &SUITE[1];
    let film = Some((1280, 720));
    assert_eq!(veach.size(false, None, film), (640, 360));
    assert_eq!(veach.size(true, None, film), (320, 180));
    assert_eq!(veach.size(true, Some(64), film), (64, 36));
    // Without a film, square.
    assert_eq!(SUITE[2].size(true, None, None), (320, 320));
    assert!(DEFAULTS_SPP.iter().all(|&spp| spp >= 4));
    assert!(path_ladder(false).len() > path_ladder(true).len());
}

#[test]
fn the_summary_line_takes_the_least_scene_minimum_from_4_spp() {
    let row = |scene: &str, spp, speedup| DefaultsSpeedup {
        scene: scene.into(),
        spp,
        speedup,
    };
    let rows = [
        row("a", 4, 0.5),
        row("a", 16, 2.0),
        row("a", 64, 3.0),
        row("b", 1, 0.1),
        row("b", 4, 5.0),
        row("b", 16, 1.5),
    ];
    let minima = minimum_per_scene(&rows, 4);
    assert_eq!(minima, vec![row("a", 4, 0.5), row("b", 16, 1.5)]);
    assert_eq!(
        summary_line(&minima),
        "defaults: minimum whole-image equal-error speedup over 2 scenes: 0.50x"
    );
    assert_eq!(
        summary_line(&minimum_per_scene(&rows[3..], 4)),
        "defaults: minimum whole-image equal-error speedup over 1 scenes: 1.50x"
    );
    assert_eq!(
        summary_line(&[]),
        "defaults: minimum whole-image equal-error speedup over 0 scenes: n/a"
    );
}
