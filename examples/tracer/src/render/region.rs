//! A region of the image for a render farm: the first pass over one rectangle (grown by a
//! margin), whose cache a node saves; the files are then merged
//! ([`irradiance_cache::persist::merge`]) and the whole image rendered from the result.
//!
//! The region's first pass visits the pixels of the grown rectangle in the whole image's
//! [`PixelOrder`](irradiance_cache::passes::PixelOrder), so a region's records are those a
//! one-process first pass would make there had it seen only those pixels.

use std::fmt;
use std::time::{Duration, Instant};

use irradiance_cache::config::SpacingLimits;
use irradiance_cache::{CacheMode, CacheStats, IrradianceCache};

use super::renderer::Renderer;
use super::{IntegratorKind, RenderOutput, RenderSettings, Silent};
use crate::camera::Camera;
use crate::scene::Scene;

/// A rectangle of pixels, `x0 ≤ x < x1`, `y0 ≤ y < y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

/// Why a region cannot be rendered.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RegionError {
    /// `--region` is not four comma-separated integers.
    Syntax(String),
    /// `--tile` is not `i/n` with `i < n` and `n ≥ 1`.
    Tile(String),
    /// The rectangle is empty or leaves the image.
    OutsideImage {
        region: Region,
        width: u32,
        height: u32,
    },
    /// Regions fill a cache: the `path` integrator has none.
    NotCached,
}

impl fmt::Display for RegionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Syntax(s) => write!(f, "--region takes x0,y0,x1,y1 (integers), got '{s}'"),
            Self::Tile(s) => write!(f, "--tile takes i/n with 0 ≤ i < n, got '{s}'"),
            Self::OutsideImage {
                region,
                width,
                height,
            } => write!(
                f,
                "region {region} is empty or leaves the {width}×{height} image"
            ),
            Self::NotCached => write!(f, "a region renders the cache: it needs --integrator ic"),
        }
    }
}

impl std::error::Error for RegionError {}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

impl Region {
    /// The whole `width` × `height` image.
    pub fn whole(width: u32, height: u32) -> Self {
        Self {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    /// Parses `x0,y0,x1,y1` (`--region`); [`check`](Self::check) it against the image.
    ///
    /// # Errors
    /// [`RegionError::Syntax`].
    pub fn parse(s: &str) -> Result<Self, RegionError> {
        let values: Vec<u32> = s
            .split(',')
            .map(|v| v.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| RegionError::Syntax(s.into()))?;
        match values[..] {
            [x0, y0, x1, y1] => Ok(Self { x0, y0, x1, y1 }),
            _ => Err(RegionError::Syntax(s.into())),
        }
    }

    /// Tile `i` of `n` (`--tile i/n`): the image cut into ⌈n / ⌈√n⌉⌉ rows of ⌈√n⌉ tiles,
    /// numbered row by row; the last row holds the remaining tiles, as wide as it takes to
    /// fill the row, so the n tiles cover every pixel once for any n.
    ///
    /// # Errors
    /// [`RegionError::Tile`] for bad syntax or `i ≥ n`.
    pub fn tile(spec: &str, width: u32, height: u32) -> Result<Self, RegionError> {
        let bad = || RegionError::Tile(spec.into());
        let (i, n) = spec.split_once('/').ok_or_else(bad)?;
        let i: u32 = i.trim().parse().map_err(|_| bad())?;
        let n: u32 = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || i >= n {
            return Err(bad());
        }
        let columns = (n as f64).sqrt().ceil() as u32;
        let rows = n.div_ceil(columns);
        let (cx, cy) = (i % columns, i / columns);
        let in_row = if cy + 1 == rows {
            n - columns * (rows - 1)
        } else {
            columns
        };
        let edge = |c: u32, cells: u32, size: u32| {
            (u64::from(c) * u64::from(size) / u64::from(cells)) as u32
        };
        Ok(Self {
            x0: edge(cx, in_row, width),
            x1: edge(cx + 1, in_row, width),
            y0: edge(cy, rows, height),
            y1: edge(cy + 1, rows, height),
        })
    }

    /// The region, checked to be non-empty and inside a `width` × `height` image.
    ///
    /// # Errors
    /// [`RegionError::OutsideImage`].
    pub fn check(self, width: u32, height: u32) -> Result<Self, RegionError> {
        if self.x0 < self.x1 && self.y0 < self.y1 && self.x1 <= width && self.y1 <= height {
            Ok(self)
        } else {
            Err(RegionError::OutsideImage {
                region: self,
                width,
                height,
            })
        }
    }

    /// The region grown by `margin` pixels on every side, within the image.
    pub fn grown(self, margin: u32, width: u32, height: u32) -> Self {
        Self {
            x0: self.x0.saturating_sub(margin),
            y0: self.y0.saturating_sub(margin),
            x1: self.x1.saturating_add(margin).min(width),
            y1: self.y1.saturating_add(margin).min(height),
        }
    }

    /// Whether pixel `[x, y]` is inside.
    pub fn contains(&self, [x, y]: [u32; 2]) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    /// Its pixel count.
    pub fn area(&self) -> u64 {
        u64::from(self.x1 - self.x0) * u64::from(self.y1 - self.y0)
    }
}

/// The default margin of a region, in pixels: the first pass's record footprint at Rmax,
/// ⌈a · Rmax⌉ with pixel limits (10 pixels at the defaults a = 0.2, Rmax = 50); with world
/// limits, whose footprint in pixels depends on the distance, the pixel default's.
pub fn default_margin(settings: &RenderSettings) -> u32 {
    let config = &settings.cache.config;
    let max = match config.spacing.limits {
        SpacingLimits::Pixels { max, .. } => max,
        SpacingLimits::World { .. } => match SpacingLimits::PIXELS_DEFAULT {
            SpacingLimits::Pixels { max, .. } | SpacingLimits::World { max, .. } => max,
        },
    };
    (config.accuracy * max).ceil().max(0.0) as u32
}

/// What a region's first pass did.
#[derive(Clone, Debug)]
pub struct RegionOutput {
    /// The region asked for.
    pub region: Region,
    /// The pixels the first pass visited: the region grown by the margin.
    pub sampled: Region,
    /// Wall-clock time of the first pass.
    pub time: Duration,
    /// Cache statistics of the first pass.
    pub stats: CacheStats,
    /// Pixels whose query created a record.
    pub record_pixels: Vec<[u32; 2]>,
    /// Cache calls that failed.
    pub cache_errors: u64,
}

/// The first pass over `region` grown by `margin` pixels, into `cache` (or a new one, as
/// [`build_cache`](super::build_cache) makes it), which is handed back to be saved. No image
/// is made, and no secondary cache (it is not saved in cache files): a region's records
/// continue record rays as paths.
///
/// # Errors
/// [`RegionError::NotCached`] for the `path` integrator, [`RegionError::OutsideImage`].
pub fn render_region(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderSettings,
    region: Region,
    margin: u32,
    cache: Option<IrradianceCache>,
) -> Result<(RegionOutput, IrradianceCache), RegionError> {
    if settings.integrator != IntegratorKind::IrradianceCache {
        return Err(RegionError::NotCached);
    }
    let (w, h) = (camera.width, camera.height);
    let region = region.check(w, h)?;
    let sampled = region.grown(margin, w, h);
    let mut settings = *settings;
    settings.cache.secondary = None;
    let renderer = Renderer::new(scene, camera, &settings, cache);
    let mut output = RenderOutput::empty(0, 0, renderer.features);
    let start = Instant::now();
    let cache = renderer.cache();
    cache.set_mode(CacheMode::Fill);
    renderer.first_pass_within(&mut output, &Silent, &|p| sampled.contains(p));
    let region_output = RegionOutput {
        region,
        sampled,
        time: start.elapsed(),
        stats: cache.stats(),
        record_pixels: output.record_pixels,
        cache_errors: output.cache_errors,
    };
    let cache = renderer.cache.expect("the ic integrator has a cache");
    Ok((region_output, cache))
}
