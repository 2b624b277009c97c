//! The two passes as calls: a first pass from the renderer's camera paths, then the image.

use super::{PixelOrder, pixel_order};
use crate::cache::IrradianceCache;
use crate::mode::CacheMode;
use crate::query::CacheQuery;
use crate::sampler::HemisphereSampler;
use crate::stats::CacheStats;
use crate::weight::WeightFunction;

/// How [`fill_first_pass`] and [`render_two_pass`] visit the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassSettings {
    /// The first pass's pixel order. Default: best-candidate.
    pub order: PixelOrder,
    /// Seed of the best-candidate order. Default 0.
    pub seed: u64,
    /// First-pass camera paths per pixel: the renderer's first-vertex function is called with
    /// path indices `0..paths_per_pixel` for every pixel. 1 (the default) suits a camera hit
    /// that is the first diffuse vertex; a renderer that picks a lobe at random at its camera
    /// hit (a Fresnel coat, glass) should take about as many paths as the second pass has
    /// samples per pixel that reach a diffuse vertex through another lobe (4–16), so that
    /// the points seen through mirrors get their records in the first pass, not the second.
    /// 0 counts as 1.
    pub paths_per_pixel: u32,
    /// Pixels per wave ([`IrradianceCache::fill_wave`]); 0 counts as 1. Default 256.
    pub wave_pixels: usize,
    /// The image pass's mode. Default [`CacheMode::InterpolateAndFill`] (misses inserted,
    /// counted in [`CacheStats::second_pass_inserts`]); [`CacheMode::InterpolateAndSample`]
    /// keeps the cache as the first pass left it.
    pub image_mode: CacheMode,
}

impl Default for PassSettings {
    fn default() -> Self {
        Self {
            order: PixelOrder::BestCandidate,
            seed: 0,
            paths_per_pixel: 1,
            wave_pixels: 256,
            image_mode: CacheMode::InterpolateAndFill,
        }
    }
}

/// What [`fill_first_pass`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FirstPass {
    /// The cache's counters over the pass ([`CacheStats::since`]).
    pub stats: CacheStats,
    /// Queries the cache refused (a NaN position or a degenerate normal; see
    /// [`crate::CacheError::Query`]); their pixels are shaded without a record.
    pub refused: u64,
}

/// The image of [`render_two_pass`] and the statistics of both passes.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoPassImage<C> {
    /// What the renderer's pixel function returned for each pixel, row-major.
    pub pixels: Vec<C>,
    /// The first pass.
    pub first_pass: FirstPass,
    /// The cache's counters over the image pass; its inserts are the records the first pass
    /// missed ([`CacheStats::second_pass_inserts`]).
    pub image_pass: CacheStats,
}

/// Pass 1: fills the cache from the renderer's first diffuse vertices, in waves of pixels in
/// `settings.order`, deterministically (the same cache with any number of threads).
///
/// `first_vertex(pixel, path)` follows the renderer's camera path `path` of `pixel` (seed
/// its random choices from both) to its first diffuse vertex and describes it, or returns
/// `None` where the path leaves the scene or ends first. It is called for every path index
/// in `0..settings.paths_per_pixel`, one sweep over the image per index. `samplers` is shared
/// by every worker (a [`SamplerPool`](crate::sampler::SamplerPool), as for
/// [`IrradianceCache::get_or_insert_with_shared`]). Sets the cache's mode to
/// [`CacheMode::Fill`].
///
/// ```
/// use irradiance_cache::passes::{PassSettings, fill_first_pass};
/// use irradiance_cache::{Aabb, IrradianceCache, QueryPoint, SampleRay, SampleResult};
/// use irradiance_cache::{StratifiedParams, StratifiedSampler};
///
/// let cache = IrradianceCache::builder(Aabb::new([-1.0; 3], [1.0; 3])).build()?;
/// let sky = |_: &SampleRay| SampleResult::escaped([1.0; 3]);
/// let samplers = StratifiedSampler::per_thread(sky, StratifiedParams::default())?;
/// // A floor seen from above, one pixel a centimetre.
/// let floor = |[x, y]: [u32; 2], _path: u32| {
///     let p = [x as f32 * 0.01 - 0.16, y as f32 * 0.01 - 0.16, 0.0];
///     Some(QueryPoint::new(p, [0.0, 0.0, 1.0]).with_pixel_size(0.01))
/// };
/// let pass = fill_first_pass(&cache, 32, 32, &PassSettings::default(), floor, &samplers);
/// assert_eq!(pass.stats.lookups, 32 * 32);
/// assert!(pass.stats.inserts > 0 && pass.stats.inserts < 32 * 32 / 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fill_first_pass<W, Q, V, P>(
    cache: &IrradianceCache<W>,
    width: u32,
    height: u32,
    settings: &PassSettings,
    first_vertex: V,
    samplers: &P,
) -> FirstPass
where
    W: WeightFunction,
    Q: CacheQuery + Send + Sync,
    V: Fn([u32; 2], u32) -> Option<Q> + Sync,
    P: Sync + ?Sized,
    for<'a> &'a P: HemisphereSampler,
{
    cache.set_mode(CacheMode::Fill);
    let before = cache.stats();
    let order = pixel_order(settings.order, width, height, settings.seed);
    let mut refused = 0;
    for path in 0..settings.paths_per_pixel.max(1) {
        for wave in order.chunks(settings.wave_pixels.max(1)) {
            let queries = map_pixels(wave, |&pixel| first_vertex(pixel, path));
            let queries: Vec<Q> = queries.into_iter().flatten().collect();
            let outcomes = cache.fill_wave(&queries, || samplers);
            refused += outcomes.iter().filter(|o| o.is_err()).count() as u64;
        }
    }
    FirstPass {
        stats: cache.stats().since(&before),
        refused,
    }
}

/// Both passes in one call: [`fill_first_pass`], then the image in `settings.image_mode`,
/// `pixel([x, y])` for every pixel (in parallel with the `rayon` feature).
///
/// `pixel` is the renderer's whole per-pixel work (all its samples); it looks the cache up
/// where its paths reach a diffuse vertex
/// ([`get_or_insert_with_shared`](IrradianceCache::get_or_insert_with_shared) with the same
/// `samplers`). With [`CacheMode::InterpolateAndFill`] the order of the image pass's inserts
/// depends on thread timing; [`CacheMode::InterpolateAndSample`] makes the image
/// bit-reproducible.
///
/// ```
/// use irradiance_cache::passes::{PassSettings, render_two_pass};
/// use irradiance_cache::{Aabb, IrradianceCache, QueryPoint, SampleRay, SampleResult};
/// use irradiance_cache::{StratifiedParams, StratifiedSampler};
///
/// let cache = IrradianceCache::builder(Aabb::new([-1.0; 3], [1.0; 3])).build()?;
/// let sky = |_: &SampleRay| SampleResult::escaped([1.0; 3]);
/// let samplers = StratifiedSampler::per_thread(sky, StratifiedParams::default())?;
/// let floor = |[x, y]: [u32; 2]| {
///     let p = [x as f32 * 0.01 - 0.16, y as f32 * 0.01 - 0.16, 0.0];
///     QueryPoint::new(p, [0.0, 0.0, 1.0]).with_pixel_size(0.01)
/// };
/// let image = render_two_pass(
///     &cache, 32, 32, &PassSettings::default(), &samplers,
///     |pixel, _path| Some(floor(pixel)),
///     |pixel| {
///         let e = cache.get_or_insert_with_shared(&floor(pixel), &samplers);
///         0.5 / std::f32::consts::PI * e.map_or(0.0, |e| e.irradiance().x)
///     },
/// );
/// // A white sky over a floor of albedo 0.5: radiance 0.5 everywhere.
/// assert!(image.pixels.iter().all(|&l| (l - 0.5).abs() < 1e-3));
/// assert_eq!(image.image_pass.second_pass_inserts, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn render_two_pass<W, Q, V, P, G, C>(
    cache: &IrradianceCache<W>,
    width: u32,
    height: u32,
    settings: &PassSettings,
    samplers: &P,
    first_vertex: V,
    pixel: G,
) -> TwoPassImage<C>
where
    W: WeightFunction,
    Q: CacheQuery + Send + Sync,
    V: Fn([u32; 2], u32) -> Option<Q> + Sync,
    P: Sync + ?Sized,
    for<'a> &'a P: HemisphereSampler,
    G: Fn([u32; 2]) -> C + Sync,
    C: Send,
{
    let first_pass = fill_first_pass(cache, width, height, settings, first_vertex, samplers);
    cache.set_mode(settings.image_mode);
    let before = cache.stats();
    let all: Vec<[u32; 2]> = (0..height)
        .flat_map(|y| (0..width).map(move |x| [x, y]))
        .collect();
    let pixels = map_pixels(&all, |&p| pixel(p));
    TwoPassImage {
        pixels,
        first_pass,
        image_pass: cache.stats().since(&before),
    }
}

/// `f` over `items` in order, in parallel with the `rayon` feature.
fn map_pixels<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items.par_iter().map(&f).collect()
    }
    #[cfg(not(feature = "rayon"))]
    {
        items.iter().map(f).collect()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicU64, Ordering};

    use super::*;
    use crate::geometry::Aabb;
    use crate::query::QueryPoint;
    use crate::sampler::{SampleRay, SampleResult, StratifiedParams, StratifiedSampler};

    #[test]
    fn the_first_pass_follows_every_path_and_the_image_pass_counts_its_inserts() {
        let cache = IrradianceCache::builder(Aabb::new([-1.0; 3], [1.0; 3]))
            .build()
            .unwrap();
        let sky = |_: &SampleRay| SampleResult::escaped([1.0; 3]);
        let samplers = StratifiedSampler::per_thread(sky, StratifiedParams::default()).unwrap();
        // Path 1 of each pixel reaches a second floor, 10 cm higher (seen in a mirror).
        let vertex = |[x, y]: [u32; 2], path: u32| {
            let p = [x as f32 * 0.01, y as f32 * 0.01, 0.1 * path as f32];
            QueryPoint::new(p, [0.0, 0.0, 1.0]).with_pixel_size(0.01)
        };
        let settings = PassSettings {
            paths_per_pixel: 2,
            ..PassSettings::default()
        };
        let calls = AtomicU64::new(0);
        let first_vertex = |pixel, path| {
            calls.fetch_add(1, Ordering::Relaxed);
            (path < 2).then(|| vertex(pixel, path))
        };
        let pass = fill_first_pass(&cache, 16, 8, &settings, first_vertex, &samplers);
        assert_eq!(calls.load(Ordering::Relaxed), 2 * 16 * 8);
        assert_eq!((pass.stats.lookups, pass.refused), (2 * 16 * 8, 0));
        assert_eq!(pass.stats.second_pass_inserts, 0);
        // Both floors got records: the image finds both without inserting.
        let image = render_two_pass(&cache, 16, 8, &settings, &samplers, first_vertex, |p| {
            let e = |path| cache.get_or_insert_with_shared(&vertex(p, path), &samplers);
            (e(0).unwrap().is_hit(), e(1).unwrap().is_hit())
        });
        assert!(image.pixels.iter().all(|&hits| hits == (true, true)));
        assert_eq!(image.image_pass.lookups, 2 * 16 * 8);
        // A third floor the first pass never saw: every record it needs is a second-pass insert.
        cache.set_mode(CacheMode::InterpolateAndFill);
        let before = cache.stats();
        for x in 0..16 {
            let q = QueryPoint::new([x as f32 * 0.01, 0.0, 0.5], [0.0, 0.0, 1.0]);
            cache
                .get_or_insert_with_shared(&q.with_pixel_size(0.01), &samplers)
                .unwrap();
        }
        let third = cache.stats().since(&before);
        assert!(third.inserts > 0);
        assert_eq!(third.second_pass_inserts, third.inserts);
    }
}
