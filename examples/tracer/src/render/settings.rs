//! Everything that controls a render besides the scene and the camera.

use clap::ValueEnum;
use irradiance_cache::passes::PixelOrder;
use irradiance_cache::{CacheConfig, StratifiedParams};

/// Which integrator renders the image (`--integrator path|ic`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum IntegratorKind {
    /// Brute-force path tracing with next-event estimation (the reference).
    Path,
    /// Irradiance caching for the indirect diffuse term.
    #[value(name = "ic")]
    IrradianceCache,
}

/// What the second pass does with misses (`--second-pass sample|insert`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SecondPass {
    /// Misses are sampled but not stored ([`CacheMode::InterpolateAndSample`]): the cache
    /// stays fixed, and each miss is a full-cost sample thrown away.
    ///
    /// [`CacheMode::InterpolateAndSample`]: irradiance_cache::CacheMode::InterpolateAndSample
    Sample,
    /// Misses are inserted ([`CacheMode::InterpolateAndFill`]; the default).
    ///
    /// [`CacheMode::InterpolateAndFill`]: irradiance_cache::CacheMode::InterpolateAndFill
    Insert,
}

/// The cache's configuration and how the passes use it.
///
/// The library's settings are [`config`](Self::config), as the library defines and validates
/// them; the other fields are the tracer's: the hemisphere sampler's grid, the passes, the
/// secondary cache and the records' light samples.
#[derive(Clone, Copy, Debug)]
pub struct CacheSettings {
    /// The cache's own configuration ([`build_cache`](super::build_cache) passes it on, with
    /// Rmin lowered to [`sky_min_pixels`](Self::sky_min_pixels) when the records carry the
    /// sky).
    pub config: CacheConfig,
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
    /// First-pass queries at the four quarter-pixel points of edge pixels (those whose
    /// corner rays see different surfaces, [`RenderSettings::edge_spp_factor`]'s test),
    /// besides the pixel centre: the surfaces an anti-aliased image sees inside such a
    /// pixel get their records in the first pass, in its order, instead of from the image
    /// pass's jittered samples. Only for jittered images (through the pixel centres the
    /// centre query is all the image sees).
    pub first_pass_edge_queries: bool,
}

/// The default [`CacheSettings::sky_min_pixels`]: 3 pixels against the library's 7.5. On the
/// courtyard (128², sky in the records) it takes the whole image's error from 2.29 % to
/// 1.75 % for 30 % more records (docs/benchmarks.md).
pub const SKY_MIN_PIXELS: f32 = 3.0;

/// The tracer's default [`CacheConfig::second_pass_multiplier`]: 2.5 against the library's
/// 1.5. The image pass then interpolates over more of the first pass's records, which
/// smooths their noise and leaves fewer misses to insert; chosen over the suite of
/// docs/benchmarks.md, where it lowered every scene's error.
pub const SECOND_PASS_MULTIPLIER: f32 = 2.5;

/// The secondary cache for the hits of record rays
/// ([`SecondaryCache`](crate::integrator::SecondaryCache)).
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
    /// The library's defaults but [`SECOND_PASS_MULTIPLIER`], two passes in best-candidate
    /// order with edge-pixel queries, misses of the second pass inserted.
    fn default() -> Self {
        let params = StratifiedParams::default();
        Self {
            config: CacheConfig {
                second_pass_multiplier: SECOND_PASS_MULTIPLIER,
                ..CacheConfig::default()
            },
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
            first_pass_edge_queries: true,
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
    /// Shade record rays diffuse only (`None`: when the scene has glossy materials; default
    /// `Some(false)`). The class's shortcut drops the glossy and specular light that record
    /// rays would carry, which biases the records where that light matters (Modern Hall:
    /// −1 % on the whole image).
    pub diffuse_only_records: Option<bool>,
    /// `ic`: records carry the sky's dome ([`Integrator::sky_in_cache`]; `None`: when the
    /// scene has a sky). The indirect image then holds the cached term, Kd/π · E, dome
    /// included, so compare it with a path tracer's only with this off.
    ///
    /// [`Integrator::sky_in_cache`]: crate::integrator::Integrator::sky_in_cache
    pub sky_in_cache: Option<bool>,
    /// `ic`: light samples at the primary hit follow a pilot's spread
    /// (`Integrator::direct_adaptive`), `light_samples` on average.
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
    /// At least this many camera samples at an edge pixel when the samples are jittered (0:
    /// `edge_spp_factor` alone decides). The outlines' coverage noise does not fall with the
    /// cache's other errors, so a 4-spp `ic` image would otherwise be ruled by it.
    pub edge_min_spp: u32,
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
    /// Defaults for an integrator: `ic` anti-aliased at 16 jittered spp with 256 light
    /// samples per pixel (16 per camera sample), 256 glossy paths per pixel (16 per
    /// camera sample) and 16 × the samples, at least 256, at edge pixels, 4 × that at a
    /// light's outline (its camera samples are cheap: the outlines then no longer rule its
    /// error); `path` at 64 spp with one light sample per camera sample and 4 × the samples
    /// at edges.
    pub fn new(integrator: IntegratorKind) -> Self {
        let ic = integrator == IntegratorKind::IrradianceCache;
        Self {
            integrator,
            spp: if ic { 16 } else { 64 },
            jitter: None,
            max_depth: 16,
            rr_depth: 3,
            light_samples: if ic { 256 } else { 1 },
            glossy_samples: if ic { 256 } else { 0 },
            diffuse_only_records: Some(false),
            sky_in_cache: None,
            adaptive_light_samples: true,
            seed: 0,
            tile_size: 16,
            edge_spp_factor: if ic { 16 } else { 4 },
            edge_min_spp: if ic { 256 } else { 0 },
            cache: CacheSettings::default(),
        }
    }

    /// Per camera sample of a pixel that takes `camera_samples` of them: ⌈n / camera_samples⌉,
    /// at least 1, so an edge pixel's extra samples share its light and glossy samples.
    pub(super) fn per_sample(n: u32, camera_samples: u32) -> u32 {
        n.div_ceil(camera_samples.max(1)).max(1)
    }
}
