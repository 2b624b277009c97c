//! The `render` example from its command line to the files it writes.

use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use irradiance_cache::{IrradianceCache, persist};

use super::Args;
use super::farm::{merge_main, requested_region, run_region};
use super::frames::{requested_path, run_frames};
use super::output::write_outputs;
use super::scene::{DefaultSize, camera_for, image_size, load_scene};
use super::settings::render_settings;
use super::summary::{camera_line, scene_line, summarize};
use crate::render::{
    IntegratorKind, ProgressBars, RegionError, RenderSettings, build_cache, cache_fingerprint,
    render_with_cache,
};
use crate::scene::Scene;
use crate::scene::obj::export_obj;

/// The `render` example's `main`: parses the command line, runs it, and reports an error on
/// stderr.
pub fn main() -> ExitCode {
    let mut words = std::env::args_os().skip(1).peekable();
    if words.peek().is_some_and(|w| w == "merge") {
        return merge_main(words.skip(1));
    }
    match run(&Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Loads the scene, renders it as `args` say (with `--export-obj`, writes it instead), prints
/// the summary and writes the images and `stats.txt` to `--out`.
///
/// # Errors
/// A message for invalid options, a scene or cache file that cannot be read, or an output
/// that cannot be written.
pub fn run(args: &Args) -> Result<(), String> {
    if args.width == Some(0) || args.height == Some(0) {
        return Err("--width and --height must be positive".into());
    }
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| e.to_string())?;
    }
    let start = Instant::now();
    let data = load_scene(&args.scene)?;
    if let Some(path) = &args.export_obj {
        export_obj(&data, path).map_err(|e| format!("{}: {e}", path.display()))?;
        println!(
            "exported '{}' ({} triangles) to {} (+ .mtl)",
            data.name,
            data.triangles.len(),
            path.display()
        );
        return Ok(());
    }
    let scene = Scene::build(data, args.light_selection);
    let setup = start.elapsed();
    let settings = render_settings(args, &scene)?;
    let (width, height) = image_size(
        args.width,
        args.height,
        scene.resolution,
        DefaultSize::Width(256),
    );
    let camera = camera_for(&scene, &args.camera_overrides(), width, height);
    let features = scene.features();

    let mut report = scene_line(&scene, &features, setup) + &camera_line(&camera, &settings);
    print!("{report}");
    let fingerprint = cache_fingerprint(&scene, &settings);
    let cache = if settings.integrator == IntegratorKind::IrradianceCache {
        Some(load_cache(
            args,
            &scene,
            &settings,
            fingerprint,
            &mut report,
        )?)
    } else {
        None
    };
    if let Some(region) = requested_region(args, width, height)? {
        let cache = cache.ok_or_else(|| RegionError::NotCached.to_string())?;
        let lines = run_region(
            args,
            &scene,
            &camera,
            &settings,
            (region, cache),
            fingerprint,
        )?;
        print!("{lines}");
        return write_stats(args, &(report + &lines));
    }
    if let Some(path) = requested_path(args, camera.pose)? {
        let size = (width, height);
        let lines = run_frames(args, &scene, &settings, size, (path, cache), fingerprint)?;
        return write_stats(args, &(report + &lines));
    }
    let progress = ProgressBars::default();
    let (output, cache) = render_with_cache(&scene, &camera, &settings, &progress, cache);
    if let (Some(path), Some(cache)) = (&args.cache_out, &cache) {
        persist::save(cache, path, fingerprint).map_err(|e| format!("{}: {e}", path.display()))?;
        let line = format!(
            "cache: saved {} records to {}\n",
            cache.len(),
            path.display()
        );
        print!("{line}");
        report.push_str(&line);
    }

    let summary = summarize(&settings, &output, &features);
    print!("{summary}");
    report.push_str(&summary);
    write_outputs(args, &camera, &output, &mut report)?;
    write_stats(args, &report)
}

/// Writes `report` to `--out`/stats.txt.
fn write_stats(args: &Args, report: &str) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    std::fs::write(args.out.join("stats.txt"), report)
        .map_err(|e| format!("{}: {e}", args.out.display()))
}

/// The cache the render starts from: empty, or `--cache-in`'s records (a missing file starts
/// empty unless `--cache-readonly`). Prints and reports what it loaded.
fn load_cache(
    args: &Args,
    scene: &Scene,
    settings: &RenderSettings,
    fingerprint: u64,
    report: &mut String,
) -> Result<IrradianceCache, String> {
    let cache = build_cache(scene, settings);
    let Some(path) = &args.cache_in else {
        return Ok(cache);
    };
    let line = if path.exists() {
        let loaded = persist::load_into(&cache, path, fingerprint)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        // The pass statistics count the render's work, not the loading.
        cache.reset_stats();
        format!(
            "cache: loaded {} records from {}\n",
            loaded.inserted,
            path.display()
        )
    } else if args.cache_readonly {
        return Err(format!("{}: no such cache file", path.display()));
    } else {
        format!(
            "cache: {} does not exist yet, starting empty\n",
            path.display()
        )
    };
    print!("{line}");
    report.push_str(&line);
    Ok(cache)
}
