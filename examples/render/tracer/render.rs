//! The render entry point: [`render`] runs the passes and returns images, timings and
//! cache statistics.
//!
//! # Passes (`ic`)
//! * **Two passes** (the class, ch. 3). The first pass makes no image: it visits the pixels
//!   in a [`PixelOrder`], one primary ray through each pixel centre, and queries the cache
//!   at every hit with a diffuse lobe, in waves of `wave_size` pixels answered by
//!   [`IrradianceCache::fill_wave`] (deterministic whatever the thread count). The second
//!   pass renders the image in parallel tiles with the cache in [`CacheMode::InterpolateAndSample`]
//!   (misses sampled, not stored) or [`CacheMode::InterpolateAndFill`] (misses inserted), both
//!   at a · `second_pass_multiplier`.
//! * **One pass**: the image is shaded while the cache fills, in scanline order — waves of
//!   `wave_size` pixels, every camera sample queried through `fill_wave` and shaded with the
//!   answer — which shows the artifacts the first pass removes.
//!
//! # Features enabled only when needed
//! * glossy materials → records are shaded diffuse only ([`SampleRay::diffuse_only`]);
//! * a moving object → queries carry the sample time and hits on the object are reprojected
//!   to t = 0 ([`Reprojection`]);
//! * more than one sample per pixel → last-query reuse ([`QueryReuse`]) per tile worker.
//!
//! [`SampleRay::diffuse_only`]: irradiance_cache::SampleRay::diffuse_only

use std::time::{Duration, Instant};

use irradiance_cache::config::{
    BrightnessSpacing, ErrorControl, SpacingConfig, SpacingLimits, Weighting,
};
use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::passes::{PixelOrder, pixel_order};
use irradiance_cache::persist::UserFingerprint;
use irradiance_cache::query::NoMotion;
use irradiance_cache::record::{GradientTerms, Record};
use irradiance_cache::sampler::{Pcg32, mix64};
use irradiance_cache::{
    CacheMode, CacheStats, HemisphereSampler, IrradianceCache, Outcome, QueryPoint, QueryReuse,
    Reprojection, StratifiedParams, StratifiedSampler,
};
use rayon::prelude::*;

use super::camera::Camera;
use super::image::Image;
use super::integrator::{Integrator, Radiance, RecordCaster, SecondaryCache};
use super::ray::{Hit, Ray};
use super::sampling::Kronecker;
use super::scene::Scene;

/// Which integrator renders the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Brute-force path tracing with NEE: the reference.
    Path,
    /// Path tracing with the indirect diffuse term from the irradiance cache.
    IrradianceCache,
}

/// What the second pass may do with misses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SecondPass {
    /// [`CacheMode::InterpolateAndSample`]: sample misses, never insert (deterministic, but every miss
    /// is a full-cost sample thrown away).
    ReadOnly,
    /// [`CacheMode::InterpolateAndFill`]: insert misses (the default).
    Insert,
}

/// The cache's configuration and how the passes use it.
#[derive(Clone, Copy, Debug)]
pub struct CacheSettings {
    /// a.
    pub accuracy: f32,
    pub second_pass_multiplier: f32,
    /// The contrast rule ([`irradiance_cache::CacheConfig::contrast_threshold`]).
    pub contrast_threshold: Option<f32>,
    /// Brightness spacing ([`irradiance_cache::config::SpacingConfig::brightness`]).
    pub brightness_spacing: Option<BrightnessSpacing>,
    pub weighting: Weighting,
    pub gradients: GradientTerms,
    pub spacing: SpacingConfig,
    /// Hemisphere cells: M polar × N azimuthal.
    pub polar_cells: u32,
    pub azimuthal_cells: u32,
    /// 1 (shade while filling, scanline) or 2 (first pass, then image).
    pub passes: u32,
    pub first_pass_order: PixelOrder,
    pub second_pass: SecondPass,
    /// Pixels per wave of `fill_wave` (`None`: 256 for a best-candidate first pass, 32 for the
    /// other orders, 1 in one-pass mode).
    ///
    /// Every miss of a wave is sampled in parallel, but a miss that an earlier record of the
    /// same wave covers is not inserted: its sample is wasted. Waves therefore pay off when
    /// consecutive pixels are far apart, as in best-candidate order; in scanline and
    /// hierarchical order (at its finer levels) they are neighbours, so smaller waves waste
    /// less.
    pub wave_size: Option<usize>,
    /// Use the cache as it is: no first pass, a lookup-only image pass (for a cache loaded
    /// from a file that must not change).
    pub readonly: bool,
    /// Light samples at the hit of each hemisphere ray of a record.
    pub record_light_samples: u32,
    /// Shade the hits of record rays with a secondary cache ([`SecondarySettings`]);
    /// `None`: continue every record ray as a path.
    pub secondary: Option<SecondarySettings>,
    /// Rmin in pixels when the records carry the sky (with pixel limits; `None`: the
    /// limits as set). Direct sky light casts contact shadows at column feet, under ledges
    /// and along door jambs that change several-fold within a pixel or two, where indirect
    /// light is smooth: records must be allowed smaller there (see docs/tuning.md).
    pub sky_min_pixels: Option<f32>,
}

/// The default [`CacheSettings::sky_min_pixels`]: 3 pixels against the library's 7.5. On the
/// courtyard (128², sky in the records) it takes the whole image's error from 2.29 % to
/// 1.75 % for 30 % more records (docs/benchmarks.md).
pub const SKY_MIN_PIXELS: f32 = 3.0;

/// The secondary cache for the hits of record rays ([`SecondaryCache`]).
///
/// It uses world-space limits (its queries are not seen through a pixel). An overture pass
/// before the first pass fills it: from every `overture_stride`-th pixel in best-candidate
/// order, `overture_rays` cosine-distributed rays find the surfaces record rays will hit, and
/// their hits are sampled in deterministic waves. The cache is read-only afterwards; a record
/// ray whose hit it does not cover is continued as a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondarySettings {
    pub accuracy: f32,
    pub polar_cells: u32,
    pub azimuthal_cells: u32,
    pub overture_stride: u32,
    pub overture_rays: u32,
}

impl Default for SecondarySettings {
    fn default() -> Self {
        Self {
            accuracy: 0.3,
            polar_cells: 12,
            azimuthal_cells: 38,
            overture_stride: 16,
            overture_rays: 16,
        }
    }
}

impl Default for CacheSettings {
    /// The library's defaults, two passes in best-candidate order, lookup-only second pass.
    fn default() -> Self {
        let config = irradiance_cache::CacheConfig::default();
        let params = StratifiedParams::default();
        Self {
            accuracy: config.accuracy,
            second_pass_multiplier: config.second_pass_multiplier,
            contrast_threshold: config.contrast_threshold,
            brightness_spacing: config.spacing.brightness,
            weighting: config.weighting,
            gradients: config.gradients,
            spacing: config.spacing,
            polar_cells: params.polar_cells,
            azimuthal_cells: params.azimuthal_cells,
            passes: 2,
            first_pass_order: PixelOrder::BestCandidate,
            second_pass: SecondPass::Insert,
            wave_size: None,
            readonly: false,
            record_light_samples: 1,
            secondary: None,
            sky_min_pixels: Some(SKY_MIN_PIXELS),
        }
    }
}

/// Everything that controls a render besides the scene and the camera.
#[derive(Clone, Copy, Debug)]
pub struct RenderSettings {
    pub integrator: IntegratorKind,
    /// Camera samples per pixel.
    pub spp: u32,
    /// Jitter camera samples over the pixel (`None`: only when spp > 1). Without jitter
    /// every sample goes through the pixel centre, the footprint of a 1-spp render, so a
    /// high-spp reference can be compared with it pixel by pixel.
    pub jitter: Option<bool>,
    /// Maximum reflections along a path.
    pub max_depth: u32,
    /// Reflections before Russian roulette.
    pub rr_depth: u32,
    /// Light samples per pixel at the primary hit, split over the camera samples (at
    /// least one per sample).
    pub light_samples: u32,
    /// Glossy paths per pixel at the primary hit (`ic`), split like `light_samples`.
    pub glossy_samples: u32,
    /// Shade record rays diffuse only (`None`: when the scene has glossy materials).
    pub diffuse_only_records: Option<bool>,
    /// `ic`: records carry the sky's dome ([`Integrator::sky_in_cache`]; `None`: when the
    /// scene has a sky). The indirect image then holds the cached term, Kd/π · E, dome
    /// included, so compare it with a path tracer's only with this off.
    pub sky_in_cache: Option<bool>,
    /// `ic`: light samples at the primary hit follow a pilot's spread
    /// ([`Integrator::direct_adaptive`]), `light_samples` on average.
    pub adaptive_light_samples: bool,
    pub seed: u64,
    /// Tile edge in pixels for the image pass.
    pub tile_size: u32,
    /// Camera samples at edge pixels, as a multiple of `spp` (1: none extra). A pixel is an
    /// edge if rays through its four corners see different materials, an emitter and a
    /// non-emitter, the sky and a surface, or depths more than 10 % apart: the emitter's and
    /// objects' outlines, which rule a jittered image's error. The test uses its own rays,
    /// not the pixel's samples, so the refined estimate stays unbiased.
    pub edge_spp_factor: u32,
    pub cache: CacheSettings,
}

impl CacheSettings {
    /// The wave size in force (see [`CacheSettings::wave_size`]).
    pub fn effective_wave_size(&self) -> usize {
        let default = match (self.passes, self.first_pass_order) {
            (1, _) => 1,
            (_, PixelOrder::BestCandidate) => 256,
            _ => 32,
        };
        self.wave_size.unwrap_or(default).max(1)
    }
}

impl RenderSettings {
    /// Defaults for an integrator: `ic` at 1 spp with 64 light and 64 glossy samples per
    /// pixel; `path` at 64 spp with one light sample per camera sample.
    pub fn new(integrator: IntegratorKind) -> Self {
        let ic = integrator == IntegratorKind::IrradianceCache;
        Self {
            integrator,
            spp: if ic { 1 } else { 64 },
            jitter: None,
            max_depth: 16,
            rr_depth: 3,
            light_samples: if ic { 64 } else { 1 },
            glossy_samples: if ic { 64 } else { 0 },
            diffuse_only_records: None,
            sky_in_cache: None,
            adaptive_light_samples: true,
            seed: 0,
            tile_size: 16,
            edge_spp_factor: 4,
            cache: CacheSettings::default(),
        }
    }

    /// Per camera sample: ⌈n / spp⌉, at least 1.
    fn per_sample(&self, n: u32) -> u32 {
        n.div_ceil(self.spp.max(1)).max(1)
    }
}

/// The features a render turned on (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// Records shade their hits diffuse only (the scene has glossy materials).
    pub diffuse_only_records: bool,
    /// Records carry the sky's dome (the scene has a sky).
    pub sky_in_cache: bool,
    /// Queries are reprojected to t = 0 (the scene has a moving object).
    pub reprojection: bool,
    /// Last-query reuse (spp > 1).
    pub query_reuse: bool,
}

/// Wall-clock time of each pass.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    /// Filling the secondary cache (zero without one).
    pub overture: Duration,
    pub first_pass: Duration,
    pub image_pass: Duration,
}

impl Timings {
    /// Every pass together.
    pub fn total(&self) -> Duration {
        self.overture + self.first_pass + self.image_pass
    }
}

/// What a render produced.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// The final image (linear radiance).
    pub image: Image,
    /// Its indirect part (light that reflected at least twice).
    pub indirect: Image,
    pub timings: Timings,
    pub features: Features,
    /// Pixels whose first-pass query (or, in one pass, any sample's query) created a
    /// record.
    pub record_pixels: Vec<[u32; 2]>,
    /// Every record at the end of the render.
    pub records: Vec<Record>,
    /// Cache statistics of the first pass (two passes only).
    pub first_pass_stats: Option<CacheStats>,
    /// Cache statistics of the image pass.
    pub image_pass_stats: Option<CacheStats>,
    /// Queries answered by last-query reuse, and queries computed.
    pub reuse: (u64, u64),
    /// Cache calls that failed (reported, shaded without indirect diffuse).
    pub cache_errors: u64,
    /// Records of the secondary cache (0 without one).
    pub secondary_records: usize,
    /// Its statistics after the overture: lookups by record rays, misses sampled on the spot.
    pub secondary_stats: Option<CacheStats>,
}

/// Receives progress reports (the example's progress bars; tests ignore them).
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

/// An empty cache configured by `settings` for `scene`.
///
/// # Panics
/// If the cache configuration is invalid (the CLI validates it first).
pub fn build_cache(scene: &Scene, settings: &RenderSettings) -> IrradianceCache {
    let c = &settings.cache;
    let mut spacing = c.spacing;
    // The sky alone decides the default; `scene.features()` would walk every triangle.
    let sky_in_cache = settings
        .sky_in_cache
        .unwrap_or(scene.lights.sky().is_some());
    if let (true, Some(sky_min), SpacingLimits::Pixels { min, max }) =
        (sky_in_cache, c.sky_min_pixels, spacing.limits)
    {
        spacing.limits = SpacingLimits::Pixels {
            min: min.min(sky_min),
            max,
        };
    }
    IrradianceCache::builder(scene.bounds)
        .accuracy(c.accuracy)
        .second_pass_multiplier(c.second_pass_multiplier)
        .contrast_threshold(c.contrast_threshold)
        .gradients(c.gradients)
        .spacing(spacing)
        .brightness_spacing(c.brightness_spacing)
        .weighting(c.weighting)
        .build()
        .expect("invalid cache configuration")
}

/// The renderer-side parameters that shape records, for cache files
/// ([`irradiance_cache::persist`]): a cache saved under other values is stale.
///
/// The sampler's cells, diffuse-only records, whether records carry the sky, the path depths
/// and light samples decide what a record's rays measure; the scene's name and geometry decide where. The seed does not:
/// records with another jitter are as valid.
pub fn cache_fingerprint(scene: &Scene, settings: &RenderSettings) -> u64 {
    let c = &settings.cache;
    let features = scene.features();
    let diffuse_only = settings.diffuse_only_records.unwrap_or(features.glossy);
    let sky_in_cache = settings.sky_in_cache.unwrap_or(features.sky);
    let mut fingerprint = UserFingerprint::new()
        .bytes(b"irradiance-cache example tracer 2")
        .bytes(scene.name.as_bytes())
        .u32(c.polar_cells)
        .u32(c.azimuthal_cells)
        .u32(u32::from(diffuse_only))
        .u32(u32::from(sky_in_cache))
        .u32(settings.max_depth)
        .u32(settings.rr_depth)
        .u32(c.record_light_samples)
        .u64(scene.triangles.len() as u64);
    for t in scene
        .triangles
        .iter()
        .step_by((scene.triangles.len() / 64).max(1))
    {
        for v in t.vertices {
            fingerprint = fingerprint.f32(v.x).f32(v.y).f32(v.z);
        }
    }
    fingerprint.finish()
}

/// A camera sample traced to its first hit, with its cache query.
#[derive(Clone, Copy, Debug)]
struct Primary {
    ray: Ray,
    hit: Option<Hit>,
    query: Option<QueryPoint>,
}

/// Per-worker state of the image pass (the hemisphere samplers are shared: a
/// [`irradiance_cache::sampler::SamplerPool`]).
struct Worker {
    reuse: QueryReuse,
    errors: u64,
}

struct Renderer<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    settings: &'a RenderSettings,
    integrator: Integrator<'a>,
    cache: Option<IrradianceCache>,
    /// The secondary cache for record rays' hits, if enabled.
    secondary: Option<IrradianceCache>,
    params: StratifiedParams,
    features: Features,
}

impl<'a> Renderer<'a> {
    fn new(
        scene: &'a Scene,
        camera: &'a Camera,
        settings: &'a RenderSettings,
        cache: Option<IrradianceCache>,
    ) -> Self {
        let scene_features = scene.features();
        let ic = settings.integrator == IntegratorKind::IrradianceCache;
        let features = Features {
            diffuse_only_records: ic
                && settings
                    .diffuse_only_records
                    .unwrap_or(scene_features.glossy),
            sky_in_cache: ic && settings.sky_in_cache.unwrap_or(scene_features.sky),
            reprojection: ic && scene_features.motion,
            query_reuse: ic && settings.spp > 1,
        };
        let c = &settings.cache;
        let cache = ic.then(|| cache.unwrap_or_else(|| build_cache(scene, settings)));
        let params = StratifiedParams {
            polar_cells: c.polar_cells,
            azimuthal_cells: c.azimuthal_cells,
            seed: settings.seed,
            diffuse_only: features.diffuse_only_records,
            hessian: c.spacing.error_control == ErrorControl::Hessian,
            ..StratifiedParams::default()
        };
        let secondary = c.secondary.filter(|_| ic).map(|s| {
            IrradianceCache::builder(scene.bounds)
                .accuracy(s.accuracy)
                .limits(irradiance_cache::config::SpacingLimits::WORLD_DEFAULT)
                .build()
                .expect("invalid secondary cache configuration")
        });
        Self {
            scene,
            camera,
            settings,
            integrator: Integrator {
                sky_in_cache: features.sky_in_cache,
                adaptive_light_samples: ic && settings.adaptive_light_samples,
                ..Integrator::new(scene, settings.max_depth, settings.rr_depth)
            },
            cache,
            secondary,
            params,
            features,
        }
    }

    fn run(&self, progress: &dyn Progress) -> RenderOutput {
        let (w, h) = (self.camera.width, self.camera.height);
        let mut output = RenderOutput {
            image: Image::new(w, h),
            indirect: Image::new(w, h),
            timings: Timings::default(),
            features: self.features,
            record_pixels: Vec::new(),
            records: Vec::new(),
            first_pass_stats: None,
            image_pass_stats: None,
            reuse: (0, 0),
            cache_errors: 0,
            secondary_records: 0,
            secondary_stats: None,
        };
        let Some(cache) = &self.cache else {
            let start = Instant::now();
            self.tiles(&mut output, progress);
            output.timings.image_pass = start.elapsed();
            return output;
        };
        if !self.settings.cache.readonly {
            self.overture(&mut output);
        }
        if self.settings.cache.readonly {
            let start = Instant::now();
            cache.set_mode(CacheMode::InterpolateAndSample);
            self.tiles(&mut output, progress);
            output.timings.image_pass = start.elapsed();
        } else if self.settings.cache.passes >= 2 {
            let start = Instant::now();
            cache.set_mode(CacheMode::Fill);
            self.first_pass(&mut output, progress);
            output.timings.first_pass = start.elapsed();
            output.first_pass_stats = Some(cache.stats());
            cache.reset_stats();

            let start = Instant::now();
            cache.set_mode(match self.settings.cache.second_pass {
                SecondPass::ReadOnly => CacheMode::InterpolateAndSample,
                SecondPass::Insert => CacheMode::InterpolateAndFill,
            });
            self.tiles(&mut output, progress);
            output.timings.image_pass = start.elapsed();
        } else {
            let start = Instant::now();
            cache.set_mode(CacheMode::Fill);
            self.one_pass(&mut output, progress);
            output.timings.image_pass = start.elapsed();
        }
        output.image_pass_stats = Some(cache.stats());
        output.records = cache.records();
        if let Some(secondary) = &self.secondary {
            output.secondary_records = secondary.len();
            output.secondary_stats = Some(secondary.stats());
        }
        output
    }

    fn cache(&self) -> &IrradianceCache {
        self.cache.as_ref().expect("the ic integrator has a cache")
    }

    /// The ray caster of this render's records.
    fn caster(&self) -> RecordCaster<'_> {
        RecordCaster {
            integrator: self.integrator,
            light_samples: self.settings.cache.record_light_samples,
            secondary: self.secondary_cache(),
        }
    }

    fn sampler(&self) -> StratifiedSampler<RecordCaster<'_>> {
        StratifiedSampler::new(self.caster(), self.params).expect("invalid sampler parameters")
    }

    /// The secondary cache as record rays see it.
    fn secondary_cache(&self) -> Option<SecondaryCache<'_>> {
        let (cache, s) = (self.secondary.as_ref()?, self.settings.cache.secondary?);
        Some(SecondaryCache {
            cache,
            params: StratifiedParams {
                polar_cells: s.polar_cells,
                azimuthal_cells: s.azimuthal_cells,
                ..self.params
            },
            light_samples: 1,
        })
    }

    /// Fills the secondary cache where record rays will hit (see [`SecondarySettings`]) and
    /// makes it read-only.
    fn overture(&self, output: &mut RenderOutput) {
        let (Some(secondary), Some(s)) = (&self.secondary, self.settings.cache.secondary) else {
            return;
        };
        let start = Instant::now();
        let (w, h) = (self.camera.width, self.camera.height);
        let order = pixel_order(PixelOrder::BestCandidate, w, h, self.settings.seed);
        let stride = s.overture_stride.max(1) as usize;
        let pixels: Vec<[u32; 2]> = order.iter().copied().step_by(stride).collect();
        let rays = s.overture_rays.max(1);
        let points: Vec<QueryPoint> = pixels
            .par_iter()
            .flat_map_iter(|&pixel| {
                let mut rng = self.pixel_rng(pixel, 7);
                let [x, y] = pixel;
                let center = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let ray = Ray::new(self.camera.pose.eye, self.camera.direction(center), 0.0);
                let hit = self
                    .primary(ray, pixel)
                    .query
                    .and(self.scene.intersect(&ray));
                let mut out = Vec::new();
                if let Some(hit) = hit {
                    for _ in 0..rays {
                        let (u, v) = (rng.next_f32(), rng.next_f32());
                        let local = super::sampling::cosine_hemisphere(Vec2::new(u, v));
                        let frame = super::sampling::Frame::new(hit.shading_normal);
                        let d = frame.to_world(local);
                        if d.dot(hit.geometric_normal) <= 0.0 {
                            continue;
                        }
                        let r = self.scene.offset.spawn(&hit, d, 0.0);
                        if let Some(h2) = self.scene.intersect(&r) {
                            out.push(
                                QueryPoint::new(h2.position, h2.shading_normal)
                                    .with_geometric_normal(h2.geometric_normal),
                            );
                        }
                    }
                }
                out
            })
            .collect();
        let cache = self.secondary_cache().expect("secondary cache present");
        secondary.set_mode(CacheMode::Fill);
        for wave in points.chunks(256) {
            let outcomes = secondary.fill_wave(wave, || cache.sampler(self.integrator));
            output.cache_errors += outcomes.iter().filter(|o| o.is_err()).count() as u64;
        }
        secondary.set_mode(CacheMode::InterpolateAndSample);
        secondary.reset_stats();
        output.timings.overture = start.elapsed();
    }

    /// The random stream of one pixel in one pass.
    fn pixel_rng(&self, [x, y]: [u32; 2], pass: u64) -> Pcg32 {
        let key = (u64::from(y) << 32) | u64::from(x);
        Pcg32::new(mix64(self.settings.seed ^ mix64(key)), pass)
    }

    /// Camera sample `index` of a pixel: the pixel centre without jitter, else point
    /// `index` of a randomly shifted Kronecker sequence over the pixel — low-discrepancy for
    /// any sample count, so 128 spp is as well stratified as 64 or 256 (the shift depends on
    /// the pixel and the seed only); a uniform time in \[0, 1) when the scene moves.
    fn camera_ray(&self, [x, y]: [u32; 2], index: u32, rng: &mut Pcg32) -> Ray {
        let spp = self.settings.spp;
        let offset = if !self.settings.jitter.unwrap_or(spp > 1) {
            Vec2::splat(0.5)
        } else {
            let sequence = Kronecker::<2>::new(&mut self.pixel_rng([x, y], 9));
            Vec2::from_array(sequence.point(index))
        };
        let time = if self.scene.moving.is_some() {
            rng.next_f32()
        } else {
            0.0
        };
        let p = Vec2::new(x as f32, y as f32) + offset;
        Ray::new(self.camera.pose.eye, self.camera.direction(p), time)
    }

    /// Traces a camera ray and builds its cache query if the hit has a diffuse lobe.
    fn primary(&self, ray: Ray, pixel: [u32; 2]) -> Primary {
        let hit = self.scene.intersect(&ray);
        let query = hit.and_then(|hit| {
            let material = self.scene.material(&hit);
            if !material.has_diffuse() || self.settings.max_depth < 2 {
                return None;
            }
            let cos = hit.shading_normal.dot(ray.direction);
            let size = self.camera.projected_pixel_size(ray.direction, hit.t, cos);
            let mut q = QueryPoint::new(hit.position, hit.shading_normal)
                .with_geometric_normal(hit.geometric_normal)
                .with_pixel_size(size)
                .with_pixel(pixel)
                .with_shader_id(hit.material);
            if self.features.reprojection {
                q = q.with_time(ray.time);
                q = match (&self.scene.moving, hit.moving) {
                    (Some(m), true) => m.motion.to_reference(&q),
                    _ => NoMotion.to_reference(&q),
                };
            }
            Some(q)
        });
        Primary { ray, hit, query }
    }

    /// Shades a camera sample given its cached irradiance.
    fn shade(&self, primary: &Primary, irradiance: Option<Vec3>, rng: &mut Pcg32) -> Radiance {
        let Some(hit) = &primary.hit else {
            return self.integrator.path(primary.ray, 1, rng);
        };
        self.integrator.irradiance_cached(
            &primary.ray,
            hit,
            irradiance,
            self.settings.per_sample(self.settings.light_samples),
            self.settings.per_sample(self.settings.glossy_samples),
            rng,
        )
    }

    /// The first pass: records at the pixel centres, in waves, no image.
    fn first_pass(&self, output: &mut RenderOutput, progress: &dyn Progress) {
        let (w, h) = (self.camera.width, self.camera.height);
        let order = pixel_order(
            self.settings.cache.first_pass_order,
            w,
            h,
            self.settings.seed,
        );
        progress.begin("first pass", order.len() as u64);
        let cache = self.cache();
        for wave in order.chunks(self.settings.cache.effective_wave_size()) {
            let queries: Vec<([u32; 2], QueryPoint)> = wave
                .par_iter()
                .filter_map(|&pixel| {
                    let mut rng = self.pixel_rng(pixel, 1);
                    let time = if self.scene.moving.is_some() {
                        rng.next_f32()
                    } else {
                        0.0
                    };
                    let [x, y] = pixel;
                    let center = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let ray = Ray::new(self.camera.pose.eye, self.camera.direction(center), time);
                    self.primary(ray, pixel).query.map(|q| (pixel, q))
                })
                .collect();
            let points: Vec<QueryPoint> = queries.iter().map(|(_, q)| *q).collect();
            let outcomes = cache.fill_wave(&points, || self.sampler());
            for ((pixel, _), outcome) in queries.iter().zip(outcomes) {
                match outcome {
                    Ok(Outcome::Inserted { .. }) => output.record_pixels.push(*pixel),
                    Ok(_) => {}
                    Err(_) => output.cache_errors += 1,
                }
            }
            progress.advance(wave.len() as u64);
        }
        progress.end();
    }

    /// One-pass rendering: shade while the cache fills, scanline waves.
    fn one_pass(&self, output: &mut RenderOutput, progress: &dyn Progress) {
        let (w, h) = (self.camera.width, self.camera.height);
        let order = pixel_order(PixelOrder::Scanline, w, h, 0);
        let spp = self.settings.spp.max(1);
        progress.begin("one pass", order.len() as u64);
        let cache = self.cache();
        for wave in order.chunks(self.settings.cache.effective_wave_size()) {
            let samples: Vec<([u32; 2], Primary, Pcg32)> = wave
                .par_iter()
                .flat_map_iter(|&pixel| {
                    let mut rng = self.pixel_rng(pixel, 2);
                    (0..spp)
                        .map(|i| {
                            let ray = self.camera_ray(pixel, i, &mut rng);
                            let primary = self.primary(ray, pixel);
                            // An independent stream for the shading of this sample.
                            (pixel, primary, Pcg32::new(rng.next_u64(), 4))
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            let (slots, points): (Vec<usize>, Vec<QueryPoint>) = samples
                .iter()
                .enumerate()
                .filter_map(|(i, (_, p, _))| p.query.map(|q| (i, q)))
                .unzip();
            let mut answers: Vec<Option<Vec3>> = vec![None; samples.len()];
            for (slot, outcome) in slots
                .iter()
                .zip(cache.fill_wave(&points, || self.sampler()))
            {
                match outcome {
                    Ok(o) => {
                        if matches!(o, Outcome::Inserted { .. }) {
                            output.record_pixels.push(samples[*slot].0);
                        }
                        answers[*slot] = Some(o.irradiance());
                    }
                    Err(_) => output.cache_errors += 1,
                }
            }
            let shaded: Vec<Radiance> = samples
                .into_par_iter()
                .zip(answers)
                .map(|((_, primary, mut rng), e)| {
                    // A query whose answer failed is shaded without indirect diffuse.
                    let e = primary.query.map(|_| e.unwrap_or(Vec3::ZERO));
                    self.shade(&primary, e, &mut rng)
                })
                .collect();
            for (pixel_samples, &[x, y]) in shaded.chunks(spp as usize).zip(wave) {
                let mut sum = Radiance::default();
                for s in pixel_samples {
                    sum += *s;
                }
                let mean = sum.scaled(1.0 / spp as f32);
                output.image.set(x, y, mean.total());
                output.indirect.set(x, y, mean.indirect);
            }
            progress.advance(wave.len() as u64);
        }
        progress.end();
    }

    /// The image pass in parallel tiles (`path`, or the second pass of `ic`).
    fn tiles(&self, output: &mut RenderOutput, progress: &dyn Progress) {
        let (w, h) = (self.camera.width, self.camera.height);
        let t = self.settings.tile_size.max(1);
        let tiles: Vec<[u32; 4]> = (0..h.div_ceil(t))
            .flat_map(|ty| (0..w.div_ceil(t)).map(move |tx| [tx * t, ty * t]))
            .map(|[x0, y0]| [x0, y0, (x0 + t).min(w), (y0 + t).min(h)])
            .collect();
        progress.begin("render", u64::from(w) * u64::from(h));
        // One sampler per thread, built on its first miss (docs/integration.md).
        let samplers = StratifiedSampler::per_thread(self.caster(), self.params)
            .expect("invalid sampler parameters");
        let results: Vec<_> = tiles
            .par_iter()
            .map_init(
                || Worker {
                    reuse: QueryReuse::new(),
                    errors: 0,
                },
                |worker, &tile| {
                    let before = (
                        worker.reuse.reused(),
                        worker.reuse.computed(),
                        worker.errors,
                    );
                    let pixels = self.render_tile(worker, &samplers, tile);
                    progress.advance(u64::from((tile[2] - tile[0]) * (tile[3] - tile[1])));
                    let after = (
                        worker.reuse.reused(),
                        worker.reuse.computed(),
                        worker.errors,
                    );
                    (
                        tile,
                        pixels,
                        [after.0 - before.0, after.1 - before.1, after.2 - before.2],
                    )
                },
            )
            .collect();
        progress.end();
        for ([x0, y0, x1, _], pixels, counts) in results {
            let width = (x1 - x0) as usize;
            for (i, r) in pixels.iter().enumerate() {
                let (x, y) = (x0 + (i % width) as u32, y0 + (i / width) as u32);
                output.image.set(x, y, r.total());
                output.indirect.set(x, y, r.indirect);
            }
            output.reuse.0 += counts[0];
            output.reuse.1 += counts[1];
            output.cache_errors += counts[2];
        }
    }

    /// Whether rays through the corners of `pixel` see different things
    /// ([`RenderSettings::edge_spp_factor`]).
    fn is_edge(&self, [x, y]: [u32; 2]) -> bool {
        let seen = |dx: u32, dy: u32| {
            let p = Vec2::new((x + dx) as f32, (y + dy) as f32);
            let ray = Ray::new(self.camera.pose.eye, self.camera.direction(p), 0.0);
            self.scene.intersect(&ray).map(|hit| {
                let emits = hit.front_face && self.scene.material(&hit).is_emissive();
                (hit.material, emits, hit.t)
            })
        };
        let first = seen(0, 0);
        [(1, 0), (0, 1), (1, 1)]
            .iter()
            .any(|&(dx, dy)| match (first, seen(dx, dy)) {
                (None, None) => false,
                (Some((m0, e0, t0)), Some((m, e, t))) => {
                    m != m0 || e != e0 || (t - t0).abs() > 0.1 * t.min(t0)
                }
                _ => true,
            })
    }

    /// The mean radiance of every pixel of a tile, row-major.
    fn render_tile<P>(
        &self,
        worker: &mut Worker,
        samplers: &P,
        [x0, y0, x1, y1]: [u32; 4],
    ) -> Vec<Radiance>
    where
        for<'p> &'p P: HemisphereSampler,
    {
        let base_spp = self.settings.spp.max(1);
        let jittered = self.settings.jitter.unwrap_or(base_spp > 1);
        let refine = jittered && self.settings.edge_spp_factor > 1;
        let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
        for y in y0..y1 {
            for x in x0..x1 {
                let pixel = [x, y];
                let spp = if refine && self.is_edge(pixel) {
                    base_spp * self.settings.edge_spp_factor
                } else {
                    base_spp
                };
                let mut rng = self.pixel_rng(pixel, 3);
                let mut sum = Radiance::default();
                for i in 0..spp {
                    let ray = self.camera_ray(pixel, i, &mut rng);
                    sum += match self.settings.integrator {
                        IntegratorKind::Path => self.integrator.path(
                            ray,
                            self.settings.per_sample(self.settings.light_samples),
                            &mut rng,
                        ),
                        IntegratorKind::IrradianceCache => {
                            let primary = self.primary(ray, pixel);
                            let e = primary.query.map(|q| self.irradiance(worker, samplers, &q));
                            self.shade(&primary, e, &mut rng)
                        }
                    };
                }
                worker.reuse.clear();
                out.push(sum.scaled(1.0 / spp as f32));
            }
        }
        out
    }

    /// The cached irradiance at a query (through last-query reuse when enabled).
    fn irradiance<P>(&self, worker: &mut Worker, samplers: &P, query: &QueryPoint) -> Vec3
    where
        for<'p> &'p P: HemisphereSampler,
    {
        let cache = self.cache();
        let Worker { reuse, errors } = worker;
        let compute = || {
            cache
                .get_or_insert_with_shared(query, samplers)
                .map(|o| o.irradiance())
        };
        let result = if self.features.query_reuse {
            reuse.get_or_compute(query, compute)
        } else {
            compute()
        };
        result.unwrap_or_else(|_| {
            *errors += 1;
            Vec3::ZERO
        })
    }
}
