//! The `render` example's animations: `--camera-path` or `--flythrough`, the frames
//! sharing the cache as `--frame-cache` says ([`render_frames`]).

use std::fmt::Write as _;

use irradiance_cache::{IrradianceCache, persist};

use super::Args;
use super::values::FrameCacheArg;
use crate::camera::CameraPose;
use crate::render::{CameraPath, FrameCache, RenderSettings, read_camera_path, render_frames};
use crate::scene::Scene;

/// The camera path `--camera-path` or `--flythrough` asks for, if any; `base` gives the
/// up vector and field of view (and the fly-through's start).
///
/// # Errors
/// A message for a file that cannot be read or parsed, or a fly-through of no frame.
pub fn requested_path(args: &Args, base: CameraPose) -> Result<Option<CameraPath>, String> {
    match (&args.camera_path, args.flythrough) {
        (Some(file), _) => read_camera_path(file, base).map(Some),
        (None, Some(0)) => Err("--flythrough needs at least one frame".into()),
        (None, Some(n)) => Ok(Some(CameraPath::flythrough(base, n, 0))),
        (None, None) => Ok(None),
    }
}

/// The [`FrameCache`] of `--frame-cache` and `--prepass-every`.
///
/// # Errors
/// A message for `--prepass-every 0`, or `--cache-in` with a mode that does not start from
/// it.
pub fn frame_cache(args: &Args) -> Result<FrameCache, String> {
    if args.cache_in.is_some() && args.frame_cache != FrameCacheArg::Incremental {
        return Err("--cache-in starts an animation only with --frame-cache incremental".into());
    }
    Ok(match args.frame_cache {
        FrameCacheArg::Independent => FrameCache::Independent,
        FrameCacheArg::Incremental => FrameCache::Incremental,
        FrameCacheArg::Prepass if args.prepass_every == 0 => {
            return Err("--prepass-every must be at least 1".into());
        }
        FrameCacheArg::Prepass => FrameCache::PrepassEvery(args.prepass_every),
    })
}

/// Renders the frames of `path`, writes each to `--out` and, with `--cache-out`, saves the
/// last cache; returns the lines to print and keep in `stats.txt` (one per frame).
///
/// # Errors
/// A message for bad options, a failed prepass or merge, or a file that cannot be written.
pub fn run_frames(
    args: &Args,
    scene: &Scene,
    settings: &RenderSettings,
    size: (u32, u32),
    (path, start): (CameraPath, Option<IrradianceCache>),
    fingerprint: u64,
) -> Result<String, String> {
    let mode = frame_cache(args)?;
    let dir = &args.out;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut lines = String::new();
    let mut failure = None;
    let (prepass, cache) =
        render_frames(scene, &path, size, settings, (mode, start), &mut |k, f| {
            let o = &f.output;
            let written = o
                .image
                .write_exr(&dir.join(format!("frame-{k:04}.exr")))
                .and_then(|()| {
                    o.image
                        .to_srgb8(args.exposure)
                        .write_png(&dir.join(format!("frame-{k:04}.png")))
                })
                .and_then(|()| {
                    o.indirect
                        .write_exr(&dir.join(format!("indirect-{k:04}.exr")))
                });
            if let Err(e) = written {
                failure.get_or_insert(e);
            }
            let line = format!(
                "frame {k}: {:.2} s, {} records added, {} records\n",
                f.time.as_secs_f64(),
                f.records_added,
                o.records.len()
            );
            print!("{line}");
            lines.push_str(&line);
        })
        .map_err(|e| e.to_string())?;
    if let Some(e) = failure {
        return Err(e);
    }
    let mut s = String::new();
    if prepass.records > 0 {
        let _ = writeln!(
            s,
            "prepasses: {:.2} s, {} merged records",
            prepass.time.as_secs_f64(),
            prepass.records
        );
    }
    if let (Some(out), Some(cache)) = (&args.cache_out, &cache) {
        persist::save(cache, out, fingerprint).map_err(|e| format!("{}: {e}", out.display()))?;
        let _ = writeln!(
            s,
            "cache: saved {} records to {}",
            cache.len(),
            out.display()
        );
    }
    let _ = writeln!(
        s,
        "wrote {} frames (frame-NNNN.exr/.png, indirect-NNNN.exr) in {}",
        path.poses.len(),
        dir.display()
    );
    print!("{s}");
    Ok(lines + &s)
}
