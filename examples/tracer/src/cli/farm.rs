//! The render farm's commands: a region's first pass (`--region`, `--tile`) and
//! `render merge`, which merges cache files through [`persist::merge`] (docs/farm.md).

use std::ffi::OsString;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use irradiance_cache::IrradianceCache;
use irradiance_cache::persist::{self, MergeReport};

use super::Args;
use crate::camera::Camera;
use crate::render::{Region, RenderSettings, default_margin, render_region};
use crate::scene::Scene;

/// The region `--region` or `--tile` asks for, if any, checked against the image.
///
/// # Errors
/// A message for bad syntax or a rectangle outside the image.
pub fn requested_region(args: &Args, width: u32, height: u32) -> Result<Option<Region>, String> {
    let region = match (&args.region, &args.tile) {
        (Some(r), _) => Region::parse(r),
        (None, Some(t)) => Region::tile(t, width, height),
        (None, None) => return Ok(None),
    };
    region
        .and_then(|r| r.check(width, height))
        .map(Some)
        .map_err(|e| e.to_string())
}

/// Renders a region's first pass into `cache` and saves it to `--cache-out`; returns the
/// lines to print and keep in `stats.txt`.
///
/// # Errors
/// A message without `--cache-out`, with `--cache-readonly`, for the `path` integrator, or
/// when the file cannot be saved.
pub fn run_region(
    args: &Args,
    scene: &Scene,
    camera: &Camera,
    settings: &RenderSettings,
    (region, cache): (Region, IrradianceCache),
    fingerprint: u64,
) -> Result<String, String> {
    let Some(path) = &args.cache_out else {
        return Err("--region and --tile save their records: give --cache-out".into());
    };
    let margin = args
        .region_margin
        .unwrap_or_else(|| default_margin(settings));
    let (output, cache) = render_region(scene, camera, settings, region, margin, Some(cache))
        .map_err(|e| e.to_string())?;
    persist::save(&cache, path, fingerprint).map_err(|e| format!("{}: {e}", path.display()))?;
    let st = &output.stats;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "region {} (first pass over {}, margin {margin} px): {:.2} s, {} lookups, {} inserts, \
         {} cache errors",
        output.region,
        output.sampled,
        output.time.as_secs_f64(),
        st.lookups,
        st.inserts,
        output.cache_errors
    );
    let _ = writeln!(
        s,
        "cache: saved {} records to {}",
        cache.len(),
        path.display()
    );
    Ok(s)
}

/// `render merge`: merges cache files made with the same parameters into one.
#[derive(Debug, Parser)]
#[command(name = "render merge")]
pub struct MergeArgs {
    /// The merged file (saved atomically; may be one of the inputs).
    #[arg(long, short)]
    pub out: PathBuf,
    /// The cache files to merge, in any order: the result is the same, bit for bit.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
}

/// Reads every file of `inputs`, merges them ([`persist::merge`]) and saves the result at
/// `out`.
///
/// # Errors
/// A message naming the file that cannot be read, or the merge's or the save's error (e.g.
/// files made with different parameters).
pub fn merge_files(inputs: &[PathBuf], out: &Path) -> Result<MergeReport, String> {
    let files = inputs
        .iter()
        .map(|p| persist::read_file(p).map_err(|e| format!("{}: {e}", p.display())))
        .collect::<Result<Vec<_>, _>>()?;
    let report = persist::merge(files).map_err(|e| format!("merge: {e}"))?;
    report
        .file
        .save(out)
        .map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(report)
}

/// `render merge --out FILE INPUT…`'s `main`; `args` are the words after `merge`.
pub fn merge_main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let args = MergeArgs::parse_from(std::iter::once(OsString::from("render merge")).chain(args));
    match merge_files(&args.inputs, &args.out) {
        Ok(r) => {
            println!(
                "merged {} files, {} records ({} duplicates dropped) into {}: {} records",
                r.inputs,
                r.records_read,
                r.duplicates,
                args.out.display(),
                r.file.records.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
