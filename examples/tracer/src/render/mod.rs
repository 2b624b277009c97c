//! The render entry point: [`render`] runs the passes and returns images, timings and
//! cache statistics.
//!
//! Execution lives here, shading in [`integrator`](crate::integrator): `settings.rs` says
//! what to do ([`RenderSettings`]), the passes (`passes.rs`: the overture, the first pass,
//! one-pass rendering) fill the cache (`cache.rs`: [`build_cache`]), and the image pass
//! (`tiles.rs`) renders in pbrt-v4's layers, tile loop → pixel sample → `Li`; `renderer.rs`
//! holds a render's state, `output.rs` what it produced ([`RenderOutput`]).
//!
//! # Passes (`ic`)
//! * **Two passes** (the class, ch. 3). The first pass makes no image: it visits the pixels
//!   in a [`PixelOrder`], one primary ray through each pixel centre, and queries the cache
//!   at every hit with a diffuse lobe, in waves of `wave_size` pixels answered by
//!   [`IrradianceCache::fill_wave`] (deterministic whatever the thread count). The second
//!   pass renders the image in parallel tiles with the cache in [`CacheMode::InterpolateAndSample`]
//!   (misses sampled, not stored) or [`CacheMode::InterpolateAndFill`] (misses inserted),
//!   both at a · `second_pass_multiplier`.
//! * **One pass**: the image is shaded while the cache fills, in scanline order — waves of
//!   `wave_size` pixels, every camera sample queried through `fill_wave` and shaded with the
//!   answer — which shows the artifacts the first pass removes.
//!
//! # Features enabled only when needed
//! * records shaded diffuse only ([`SampleRay::diffuse_only`]) only when asked for
//!   (`diffuse_only_records`): it drops the glossy and specular light record rays carry;
//! * a moving object → queries carry the sample time and hits on the object are reprojected
//!   to t = 0 ([`Reprojection`]);
//! * more than one sample per pixel → last-query reuse ([`QueryReuse`]) per tile worker.
//!
//! [`PixelOrder`]: irradiance_cache::passes::PixelOrder
//! [`CacheMode::InterpolateAndSample`]: irradiance_cache::CacheMode::InterpolateAndSample
//! [`CacheMode::InterpolateAndFill`]: irradiance_cache::CacheMode::InterpolateAndFill
//! [`SampleRay::diffuse_only`]: irradiance_cache::SampleRay::diffuse_only
//! [`Reprojection`]: irradiance_cache::Reprojection
//! [`QueryReuse`]: irradiance_cache::QueryReuse

mod cache;
mod frames;
mod output;
mod passes;
mod progress;
mod region;
mod renderer;
mod settings;
mod tiles;

use irradiance_cache::IrradianceCache;

use crate::camera::Camera;
use crate::scene::Scene;
use renderer::Renderer;

pub use cache::{build_cache, cache_fingerprint};
pub use frames::{
    CameraPath, Frame, FrameCache, FramesError, Prepass, read_camera_path, render_frames,
};
pub use output::{Features, RenderOutput, Timings};
pub use progress::ProgressBars;
pub use region::{Region, RegionError, RegionOutput, default_margin, render_region};
pub use settings::{
    CacheSettings, IntegratorKind, RenderSettings, SECOND_PASS_MULTIPLIER, SKY_MIN_PIXELS,
    SecondPass, SecondarySettings,
};

/// Receives progress reports ([`ProgressBars`] in the `render` example; tests ignore them).
pub trait Progress: Sync {
    /// A pass of `total` pixels begins.
    fn begin(&self, _pass: &str, _total: u64) {}
    /// `n` more pixels are done.
    fn advance(&self, _n: u64) {}
    /// The pass is finished.
    fn end(&self) {}
}

/// No progress reports.
pub struct Silent;

impl Progress for Silent {}

/// Renders `scene` through `camera`.
pub fn render(scene: &Scene, camera: &Camera, settings: &RenderSettings) -> RenderOutput {
    render_with_progress(scene, camera, settings, &Silent)
}

/// [`render`] with progress reports.
///
/// # Panics
/// If the cache configuration is invalid (the CLI validates it first).
pub fn render_with_progress(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderSettings,
    progress: &dyn Progress,
) -> RenderOutput {
    render_with_cache(scene, camera, settings, progress, None).0
}

/// [`render_with_progress`] with a cache of the caller's (e.g. loaded from a file; built
/// with [`build_cache`]), which is handed back with the output so it can be saved or used
/// for the next frame. `None` makes a new one; the `path` integrator ignores it.
pub fn render_with_cache(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderSettings,
    progress: &dyn Progress,
    cache: Option<IrradianceCache>,
) -> (RenderOutput, Option<IrradianceCache>) {
    let renderer = Renderer::new(scene, camera, settings, cache);
    let output = renderer.run(progress);
    (output, renderer.cache)
}
