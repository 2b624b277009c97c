//! The last step: the CSV, the equal-error speedups against path tracing, the plots and
//! the summary lines.

use std::path::Path;

use plotters::style::RGBColor;

use crate::options::Options;
use crate::plot::{self, Series};
use crate::row::{self, Row, SKY_RUN};
use crate::setup::View;
use crate::study::CacheRuns;
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::measure::metrics::{
    self, Reference, fit_inverse_sqrt, interpolated_time,
};

/// Path tracing's time to reach the error of the most accurate cache run, from a c/√t fit.
struct EqualError<'r> {
    /// The fit's c: error = c/√t.
    c: f64,
    /// The cache run with the lowest (positive) error.
    best: &'r Row,
    /// The error measure (the indirect or the full image's).
    error: fn(&Row) -> f64,
    /// Path tracing's time to reach `best`'s error.
    path_time: f64,
    /// The fit's time checked against log-log interpolation between the path points.
    check: String,
}

impl<'r> EqualError<'r> {
    /// From path tracing's (seconds, error) points and the cache runs to pick the best of.
    fn new(path: &[(f64, f64)], cache: &[&'r Row], error: fn(&Row) -> f64) -> Result<Self, String> {
        let c = fit_inverse_sqrt(path);
        let best = cache
            .iter()
            .copied()
            .filter(|r| error(r) > 0.0)
            .min_by(|a, b| error(a).total_cmp(&error(b)))
            .ok_or("no cache run")?;
        let path_time = (c / error(best)).powi(2);
        let check = interpolation_check(path, error(best), path_time, best.seconds);
        Ok(Self {
            c,
            best,
            error,
            path_time,
            check,
        })
    }

    /// Path tracing's time over the cache run's, at equal error.
    fn speedup(&self) -> f64 {
        self.path_time / self.best.seconds
    }
}

/// The equal-error time by log-log interpolation between the path points, against the
/// fit's `fit_time`.
fn interpolation_check(points: &[(f64, f64)], error: f64, fit_time: f64, seconds: f64) -> String {
    interpolated_time(points, error).map_or_else(
        || "log-log interpolation: not enough points".to_owned(),
        |(t, extrapolated)| {
            format!(
                "log-log {}: {t:.1} s, {:.1}x (fit/interpolation time {:.2})",
                if extrapolated {
                    "extrapolation beyond the measured points"
                } else {
                    "interpolation"
                },
                t / seconds,
                fit_time / t
            )
        },
    )
}

/// Path tracing's (seconds, error) points for one error measure.
fn path_curve(rows: &[Row], error: fn(&Row) -> f64) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| r.method == "path")
        .map(|r| (r.seconds, error(r)))
        .collect()
}

/// Writes the CSV, the error image (and the raw images with `--dump`) and the plot, and
/// prints the speedups, the bias and the Hessian comparison's `hessian_line`.
pub fn write(
    options: &Options,
    view: &View,
    reference: &Reference,
    rows: &[Row],
    cache: &CacheRuns,
    hessian_line: &str,
) -> Result<(), String> {
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|e| e.to_string())?;
    let stem = view.stem();
    let csv_path = out.join(format!("{stem}.csv"));
    std::fs::write(&csv_path, row::csv(rows)).map_err(|e| e.to_string())?;

    let main_cache: Vec<&Row> = rows.iter().filter(|r| r.method == "ic").collect();
    // The whole image: every cache run, the sky's ones too.
    let whole_image_cache: Vec<&Row> = rows
        .iter()
        .filter(|r| r.method == "ic" || r.method == SKY_RUN)
        .collect();
    let indirect = EqualError::new(&path_curve(rows, |r| r.indirect), &main_cache, |r| {
        r.indirect
    })?;
    let full = EqualError::new(&path_curve(rows, |r| r.full), &whole_image_cache, |r| {
        r.full
    })?;

    write_images(options, &stem, reference, cache)?;
    let plot_path = out.join(format!("{stem}.png"));
    let (width, height) = (view.camera.width, view.camera.height);
    let title = format!(
        "{}: run time against error ({width}x{height})",
        view.scene.name
    );
    if let Err(e) = plot::time_vs_error(&plot_path, &title, &series(rows, &indirect, &full)) {
        eprintln!("warning: no plot: {e}");
    }
    println!("\nwrote {} and {}", csv_path.display(), plot_path.display());
    print_fits(&indirect, &full);
    print_bias(&main_cache);
    println!("{hessian_line}");
    let speedup = indirect.speedup();
    println!("equal-error speedup vs path tracing: {speedup:.1}x");
    println!(
        "whole-image equal-error speedup vs path tracing: {:.1}x",
        full.speedup()
    );
    // The bias line: the main cache run whose bias is largest in magnitude.
    let worst_bias = main_cache
        .iter()
        .map(|r| r.bias)
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(0.0);
    let scene = &view.scene.name;
    println!("{scene} bias: {:.2}%", 100.0 * worst_bias);
    println!("{scene} equal-error speedup vs path tracing: {speedup:.1}x");
    Ok(())
}

/// The best cache run's indirect error as a false-colour PNG; with `--dump` the raw images
/// too ([`dump`]).
fn write_images(
    options: &Options,
    stem: &str,
    reference: &Reference,
    cache: &CacheRuns,
) -> Result<(), String> {
    let Some((_, best)) = &cache.best else {
        return Ok(());
    };
    let error_path = options.out.join(format!("{stem}-error.png"));
    metrics::error_image(&best.indirect, &reference.indirect)
        .to_srgb8(0.0)
        .write_png(&error_path)
        .map_err(|e| e.to_string())?;
    println!(
        "wrote {} (indirect error of the best cache run)",
        error_path.display()
    );
    if options.dump {
        let best_full = &cache.best_full_image.as_ref().expect("a cache run").1;
        dump(&options.out, stem, &best.indirect, best_full, reference)?;
    }
    Ok(())
}

/// Raw little-endian f32 RGB of the best run's and the reference's images, next to the CSV.
fn dump(
    out: &Path,
    stem: &str,
    best_indirect: &Image,
    best_full: &Image,
    reference: &Reference,
) -> Result<(), String> {
    for (name, image) in [
        ("best-indirect", best_indirect),
        ("reference-indirect", &reference.indirect),
        ("best-full", best_full),
        ("reference-full", &reference.full),
    ] {
        let mut bytes = Vec::new();
        for y in 0..image.height {
            for x in 0..image.width {
                for c in image.get(x, y).to_array() {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        let path = out.join(format!("{stem}-{name}.f32"));
        std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The plot's series: path tracing's fits and points, the cache runs' points.
fn series(rows: &[Row], indirect: &EqualError, full: &EqualError) -> Vec<Series<'static>> {
    let (c, c_full) = (indirect.c, full.c);
    let t0 = rows.iter().map(|r| r.seconds).fold(f64::MAX, f64::min) / 2.0;
    let t1 = indirect
        .path_time
        .max(rows.iter().map(|r| r.seconds).fold(0.0, f64::max))
        * 2.0;
    let fit: Vec<(f64, f64)> = (0..=32)
        .map(|i| {
            let t = t0 * (t1 / t0).powf(f64::from(i) / 32.0);
            (t, c / t.sqrt())
        })
        .collect();
    let points = |method: &str, error: fn(&Row) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.method == method)
            .map(|r| (r.seconds, error(r)))
            .collect()
    };
    let full_fit = fit
        .iter()
        .map(|&(t, e)| (t, e * c_full / c.max(1e-30)))
        .collect();
    let mut series = vec![
        Series::line("path tracing: c/√t fit", fit, RGBColor(150, 150, 150)),
        Series::line(
            "path tracing (full image): c/√t fit",
            full_fit,
            RGBColor(200, 200, 200),
        ),
        Series::markers(
            "path tracing (indirect)",
            points("path", indirect.error),
            RGBColor(30, 90, 200),
        ),
        Series::markers(
            "path tracing (full image)",
            points("path", full.error),
            RGBColor(120, 170, 230),
        ),
        Series::markers(
            "irradiance cache (indirect)",
            points("ic", indirect.error),
            RGBColor(220, 60, 30),
        ),
        Series::markers(
            "irradiance cache (full image)",
            points("ic", full.error),
            RGBColor(240, 170, 40),
        ),
    ];
    let sky_runs = points(SKY_RUN, full.error);
    if !sky_runs.is_empty() {
        series.push(Series::markers(
            "irradiance cache, sky in the records (full image)",
            sky_runs,
            RGBColor(40, 160, 90),
        ));
    }
    series
}

/// Both fits, and the best runs' times against path tracing's.
fn print_fits(indirect: &EqualError, full: &EqualError) {
    println!(
        "path tracing fit: rel. RMSE indirect = {:.4}/√t; the best cache run ({}, {:.3}%) \
         takes {:.2} s, path tracing would take {:.1} s",
        indirect.c,
        indirect.best.settings,
        100.0 * indirect.best.indirect,
        indirect.best.seconds,
        indirect.path_time
    );
    println!("  check, indirect: {}", indirect.check);
    println!(
        "path tracing fit, full image: rel. RMSE full = {:.4}/√t; the cache run with the \
         lowest full-image error ({}, {:.3}%) takes {:.2} s, path tracing would take {:.1} s",
        full.c,
        full.best.settings,
        100.0 * full.best.full,
        full.best.seconds,
        full.path_time
    );
    println!("  check, full image: {}", full.check);
}

/// The bias of each main cache run.
fn print_bias(main_cache: &[&Row]) {
    println!(
        "bias (mean indirect / reference - 1) of the cache runs: {}",
        main_cache
            .iter()
            .map(|r| format!("{:+.2}%", 100.0 * r.bias))
            .collect::<Vec<_>>()
            .join(", ")
    );
}
