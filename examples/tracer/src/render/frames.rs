//! Animations along a camera path that share one cache (V-Ray's irradiance-map modes):
//! every frame on its own, incrementally (frame k starts from frame k − 1's cache and adds
//! only what it misses), or a prepass every n-th frame, merged, then every frame rendered
//! read-only from the merged cache.
//!
//! Pixel spacing limits are per frame: a record's \[Rmin, Rmax\] is fixed in world units by
//! the pixel footprint of the query that made it, so a record of an earlier frame stays a
//! valid world-space estimate when the camera has moved on.

use std::fmt;
use std::path::Path;
use std::time::{Duration, Instant};

use irradiance_cache::IrradianceCache;
use irradiance_cache::glam::Vec3;
use irradiance_cache::persist::{self, CacheFile, Fingerprint, PersistError};

use super::{Region, RegionError};
use super::{
    RenderOutput, RenderSettings, Silent, build_cache, cache_fingerprint, render_region,
    render_with_cache,
};
use crate::camera::{Camera, CameraPose};
use crate::scene::Scene;

/// The camera poses of an animation, one per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraPath {
    pub poses: Vec<CameraPose>,
}

/// Why an animation cannot be rendered.
#[derive(Debug)]
pub enum FramesError {
    /// A camera path line is not six numbers (`line` counts from 1).
    PathSyntax { line: usize, text: String },
    /// The camera path has no frame.
    NoFrames,
    /// `prepass_every` is 0.
    ZeroStride,
    /// A frame's prepass failed.
    Region(RegionError),
    /// The prepasses' caches did not merge.
    Merge(PersistError),
}

impl fmt::Display for FramesError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::PathSyntax { line, text } => write!(
                f,
                "camera path line {line}: expected 'ex ey ez tx ty tz', got '{text}'"
            ),
            Self::NoFrames => write!(f, "the camera path has no frame"),
            Self::ZeroStride => write!(f, "a prepass every 0 frames"),
            Self::Region(e) => write!(f, "prepass: {e}"),
            Self::Merge(e) => write!(f, "merging the prepasses: {e}"),
        }
    }
}

impl std::error::Error for FramesError {}

impl CameraPath {
    /// Parses one frame per line, `ex ey ez tx ty tz` (eye, then target; commas or spaces
    /// between the numbers); blank lines and `#` comments are skipped. Up and field of view
    /// are `base`'s.
    ///
    /// # Errors
    /// [`FramesError::PathSyntax`], [`FramesError::NoFrames`].
    pub fn parse(text: &str, base: CameraPose) -> Result<Self, FramesError> {
        let mut poses = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let content = line.split('#').next().unwrap_or("").trim();
            if content.is_empty() {
                continue;
            }
            let bad = || FramesError::PathSyntax {
                line: i + 1,
                text: line.into(),
            };
            let values: Vec<f32> = content
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|w| !w.is_empty())
                .map(|w| w.parse::<f32>().map_err(|_| bad()))
                .collect::<Result<_, _>>()?;
            let [ex, ey, ez, tx, ty, tz] = values[..] else {
                return Err(bad());
            };
            let (eye, target) = (Vec3::new(ex, ey, ez), Vec3::new(tx, ty, tz));
            if !(eye.is_finite() && target.is_finite()) || eye == target {
                return Err(bad());
            }
            poses.push(CameraPose {
                eye,
                target,
                ..base
            });
        }
        if poses.is_empty() {
            return Err(FramesError::NoFrames);
        }
        Ok(Self { poses })
    }

    /// A fly-through of `frames` frames from `base`: the eye moves 40 % of the way to the
    /// target while the target swings sideways and back by a quarter of that distance
    /// (t = k / (frames − 1): eye + 0.4·t·(target − eye), target + 0.25·d·sin(πt)·right),
    /// then `hold` more frames at the last pose (a static segment, where any frame-to-frame
    /// change is flicker).
    pub fn flythrough(base: CameraPose, frames: u32, hold: u32) -> Self {
        let view = base.target - base.eye;
        let right = view.cross(base.up).normalize_or_zero();
        let steps = frames.saturating_sub(1).max(1) as f32;
        let pose = |k: u32| {
            let t = k.min(frames.saturating_sub(1)) as f32 / steps;
            CameraPose {
                eye: base.eye + 0.4 * t * view,
                target: base.target
                    + 0.25 * view.length() * (std::f32::consts::PI * t).sin() * right,
                ..base
            }
        };
        Self {
            poses: (0..frames + hold).map(pose).collect(),
        }
    }
}

/// How the frames share the cache.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameCache {
    /// Every frame renders from an empty cache.
    Independent,
    /// Frame k starts from frame k − 1's cache (both passes add what is missing).
    Incremental,
    /// A first pass (no image) at every n-th frame, each into its own cache as a farm's
    /// nodes would, merged ([`persist::merge`]); then every frame renders read-only from
    /// the merged cache (misses are sampled, not stored).
    PrepassEvery(u32),
}

/// One frame of [`render_frames`].
#[derive(Clone, Debug)]
pub struct Frame {
    pub output: RenderOutput,
    /// Records the frame's render added to the cache it started from.
    pub records_added: usize,
    /// Wall-clock time of the frame's render.
    pub time: Duration,
}

/// What [`render_frames`] did besides the frames: the prepasses' time and records.
#[derive(Clone, Debug, Default)]
pub struct Prepass {
    pub time: Duration,
    /// Records of the merged cache (0 without prepasses).
    pub records: usize,
}

/// Renders `path` at `width` × `height`, frame k with seed `settings.seed + k`, sharing the
/// cache as `mode` says; `each` sees every frame as it is done (to write it), then the frames
/// are dropped. `start` is the cache the first incremental frame starts from (e.g. loaded
/// from a file; ignored by the other modes). Returns the prepasses and the last cache.
///
/// # Errors
/// [`FramesError::ZeroStride`]; the prepasses' [`FramesError::Region`] (the `path`
/// integrator) and [`FramesError::Merge`].
pub fn render_frames(
    scene: &Scene,
    path: &CameraPath,
    (width, height): (u32, u32),
    settings: &RenderSettings,
    (mode, start): (FrameCache, Option<IrradianceCache>),
    each: &mut dyn FnMut(usize, &Frame),
) -> Result<(Prepass, Option<IrradianceCache>), FramesError> {
    let frame_settings = |k: usize| RenderSettings {
        seed: settings.seed.wrapping_add(k as u64),
        ..*settings
    };
    let camera = |k: usize| Camera::new(path.poses[k], width, height);
    let (prepass, mut cache) = match mode {
        FrameCache::PrepassEvery(0) => return Err(FramesError::ZeroStride),
        FrameCache::PrepassEvery(n) => {
            let start = Instant::now();
            let merged = prepass_every(scene, path, (width, height), settings, n as usize)?;
            let prepass = Prepass {
                time: start.elapsed(),
                records: merged.len(),
            };
            (prepass, Some(merged))
        }
        FrameCache::Incremental => (Prepass::default(), start),
        FrameCache::Independent => (Prepass::default(), None),
    };
    for k in 0..path.poses.len() {
        let mut s = frame_settings(k);
        s.cache.readonly = matches!(mode, FrameCache::PrepassEvery(_));
        let start_cache = match mode {
            FrameCache::Independent => None,
            FrameCache::Incremental | FrameCache::PrepassEvery(_) => cache.take(),
        };
        // Each frame's statistics are its own.
        if let Some(c) = &start_cache {
            c.reset_stats();
        }
        let before = start_cache.as_ref().map_or(0, IrradianceCache::len);
        let start = Instant::now();
        let (output, after) = render_with_cache(scene, &camera(k), &s, &Silent, start_cache);
        let frame = Frame {
            records_added: after.as_ref().map_or(0, |c| c.len().saturating_sub(before)),
            time: start.elapsed(),
            output,
        };
        each(k, &frame);
        cache = after;
    }
    Ok((prepass, cache))
}

/// The prepasses of [`FrameCache::PrepassEvery`]: the first pass of frames 0, n, 2n, … and
/// the last frame, each into a cache of its own, merged into one.
fn prepass_every(
    scene: &Scene,
    path: &CameraPath,
    (width, height): (u32, u32),
    settings: &RenderSettings,
    n: usize,
) -> Result<IrradianceCache, FramesError> {
    let last = path.poses.len() - 1;
    let mut frames: Vec<usize> = (0..=last).step_by(n).collect();
    if frames.last() != Some(&last) {
        frames.push(last);
    }
    let user = cache_fingerprint(scene, settings);
    let mut files = Vec::new();
    for k in frames {
        let camera = Camera::new(path.poses[k], width, height);
        let region = Region::whole(width, height);
        let (_, cache) = render_region(scene, &camera, settings, region, 0, None)
            .map_err(FramesError::Region)?;
        files.push(CacheFile {
            fingerprint: Fingerprint::of(&cache, user),
            records: cache.records(),
        });
    }
    let merged = persist::merge(files).map_err(FramesError::Merge)?;
    let cache = build_cache(scene, settings);
    merged
        .file
        .insert_into(&cache, user)
        .map_err(FramesError::Merge)?;
    cache.reset_stats();
    Ok(cache)
}

/// Reads a camera path file ([`CameraPath::parse`]).
///
/// # Errors
/// A message for a file that cannot be read or parsed.
pub fn read_camera_path(path: &Path, base: CameraPose) -> Result<CameraPath, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    CameraPath::parse(&text, base).map_err(|e| format!("{}: {e}", path.display()))
}
