//! `--suite`: every suite scene ([`SUITE`]) at the tracer's defaults against an
//! anti-aliased reference, path tracing's ladder for the equal-error times, one table and
//! the line `defaults: minimum whole-image equal-error speedup over <N> scenes: <X>x`.

use std::path::Path;

use crate::options::{Options, SuiteOptions};
use crate::setup::View;
use crate::suite_table::{self, SuiteRow};
use irradiance_cache_tracer::cli::{CameraOverrides, camera_for, load_scene};
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::measure::metrics::{
    Reference, equal_error_speedup, fit_inverse_sqrt, interpolated_time, reference_noise,
};
use irradiance_cache_tracer::measure::reference::{get_jittered, jittered_path_settings};
use irradiance_cache_tracer::measure::suite::{
    DEFAULTS_SPP, DefaultsSpeedup, PICTURE_SPP, SUITE, SuiteScene, minimum_per_scene, path_ladder,
    summary_line,
};
use irradiance_cache_tracer::render::{IntegratorKind, RenderSettings, render};
use irradiance_cache_tracer::scene::Scene;

/// The least sample count of the defaults rows in the summary line.
const SUMMARY_FROM_SPP: u32 = 4;

/// The suite, scene by scene, then the table, each scene's least speedup and the summary
/// line; the table as CSV and each scene's 16-spp default render and reference as PNGs
/// under `target/time_vs_error/suite/`.
pub fn run(options: &Options, suite: &SuiteOptions) -> Result<(), String> {
    let dir = options.out.join("suite");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    if let Some(names) = &suite.scenes
        && let Some(unknown) = names.iter().find(|n| SUITE.iter().all(|s| s.label != *n))
    {
        return Err(format!("'{unknown}' is not a suite scene"));
    }
    let mut rows = Vec::new();
    for scene in SUITE.iter().filter(|s| {
        suite
            .scenes
            .as_ref()
            .is_none_or(|names| names.iter().any(|n| n == s.label))
    }) {
        if let Some(file) = scene.missing_file() {
            println!(
                "suite: skipping '{}': {} does not exist",
                scene.label,
                file.display()
            );
            continue;
        }
        rows.extend(run_scene(options, suite, scene, &dir)?);
    }
    let csv_path = dir.join("suite.csv");
    std::fs::write(&csv_path, suite_table::csv(&rows)).map_err(|e| e.to_string())?;
    print!("{}", suite_table::table(&rows));
    println!("\nwrote {}", csv_path.display());
    let speedups: Vec<DefaultsSpeedup> = rows
        .iter()
        .filter_map(|r| {
            r.speedup.map(|speedup| DefaultsSpeedup {
                scene: r.scene.clone(),
                spp: r.spp,
                speedup,
            })
        })
        .collect();
    let minima = minimum_per_scene(&speedups, SUMMARY_FROM_SPP);
    for m in &minima {
        println!(
            "{} defaults: minimum whole-image equal-error speedup: {:.2}x (at {} spp)",
            m.scene, m.speedup, m.spp
        );
    }
    println!("{}", summary_line(&minima));
    Ok(())
}

/// One scene: its reference, the defaults rows, the path ladder, and the speedups.
fn run_scene(
    options: &Options,
    suite: &SuiteOptions,
    entry: &SuiteScene,
    dir: &Path,
) -> Result<Vec<SuiteRow>, String> {
    let scene = Scene::build(load_scene(&entry.load_name())?, LightSelection::default());
    let (width, height) = entry.size(options.quick, options.width, scene.resolution);
    let camera = camera_for(&scene, &CameraOverrides::default(), width, height);
    let view = View { scene, camera };
    println!(
        "\nsuite scene '{}' ({} triangles), {width}x{height}, {} threads{}",
        entry.label,
        view.scene.triangle_count(),
        rayon::current_num_threads(),
        if options.quick { ", quick" } else { "" }
    );
    let reference = get_jittered(
        &options.out,
        &view.scene,
        &view.camera,
        suite.reference_spp_per_half,
    );
    println!(
        "reference: 2 × {} jittered spp; own noise {:.3}% (full), subtracted below",
        reference.spp / 2,
        100.0 * reference_noise(&reference.full, &reference.full_variance)
    );
    let (mut rows, picture) = defaults_rows(entry.label, &view, &reference);
    let path: Vec<SuiteRow> = path_ladder(options.quick)
        .iter()
        .map(|&spp| {
            let out = render(&view.scene, &view.camera, &jittered_path_settings(spp, 1));
            let row = SuiteRow::measure(
                entry.label,
                "path",
                spp,
                format!("{spp} spp"),
                &out,
                &reference,
            );
            row.print();
            row
        })
        .collect();
    let points: Vec<(f64, f64)> = path.iter().map(|r| (r.row.seconds, r.row.full)).collect();
    let c = fit_inverse_sqrt(&points);
    for r in &mut rows {
        let speedup = equal_error_speedup(c, r.row.full, r.row.seconds);
        r.speedup = Some(speedup);
        let check = interpolated_time(&points, r.row.full).map_or(String::new(), |(t, _)| {
            format!(" (log-log interpolation {:.2}x)", t / r.row.seconds)
        });
        println!(
            "  {} defaults {} spp: {speedup:.2}x path tracing at equal whole-image error{check}",
            entry.label, r.spp
        );
    }
    write_pictures(dir, &view, entry.label, picture.as_ref(), &reference)?;
    rows.extend(path);
    Ok(rows)
}

/// The defaults rows: `RenderSettings::new(IrradianceCache)` with only the sample count
/// changed, each of [`DEFAULTS_SPP`]; and the [`PICTURE_SPP`] run's image.
fn defaults_rows(
    label: &str,
    view: &View,
    reference: &Reference,
) -> (Vec<SuiteRow>, Option<Image>) {
    let mut picture = None;
    let rows = DEFAULTS_SPP
        .iter()
        .map(|&spp| {
            let mut settings = RenderSettings::new(IntegratorKind::IrradianceCache);
            settings.spp = spp;
            let out = render(&view.scene, &view.camera, &settings);
            let row = SuiteRow::measure(
                label,
                "ic",
                spp,
                format!("defaults {spp} spp"),
                &out,
                reference,
            );
            row.print();
            if spp == PICTURE_SPP {
                picture = Some(out.image);
            }
            row
        })
        .collect();
    (rows, picture)
}

/// The defaults' picture and the reference as PNGs, `<scene>-<w>x<h>-defaults-16spp.png` and
/// `…-reference.png`.
fn write_pictures(
    dir: &Path,
    view: &View,
    label: &str,
    picture: Option<&Image>,
    reference: &Reference,
) -> Result<(), String> {
    let stem = format!("{label}-{}x{}", view.camera.width, view.camera.height);
    let mut images = vec![(format!("{stem}-reference.png"), &reference.full)];
    if let Some(image) = picture {
        images.push((format!("{stem}-defaults-{PICTURE_SPP}spp.png"), image));
    }
    for (name, image) in images {
        let path = dir.join(name);
        image.to_srgb8(0.0).write_png(&path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
