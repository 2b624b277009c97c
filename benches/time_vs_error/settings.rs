//! The cache runs' settings: one [`CacheRun`] of the study, turned into render settings.

use crate::variant::Variant;
use irradiance_cache::CacheConfig;
use irradiance_cache_tracer::camera::Camera;
use irradiance_cache_tracer::render::{IntegratorKind, RenderOutput, RenderSettings, render};
use irradiance_cache_tracer::scene::Scene;

/// One cache configuration of the study.
#[derive(Clone, Copy, Debug)]
pub struct CacheRun {
    pub accuracy: f32,
    pub polar: u32,
    pub azimuthal: u32,
    /// Light samples at each record ray's hit.
    pub light_samples: u32,
    /// Accuracy of a secondary cache for record rays; 0: none (rays continue as paths).
    pub secondary: f32,
    /// Light samples per pixel at the primary hit; 0: the tracer's default (64). Once the
    /// cache's error is low, the direct light's noise rules the whole image.
    pub pixel_light_samples: u32,
    /// The contrast rule's threshold ([`irradiance_cache::CacheConfig::contrast_threshold`]);
    /// 0: off.
    pub contrast: f32,
}

/// A run of accuracy `a`, M × N hemisphere cells, `light_samples` per record ray and a
/// secondary cache of accuracy `secondary` (0: none).
pub const fn cache_run(
    accuracy: f32,
    polar: u32,
    azimuthal: u32,
    light_samples: u32,
    secondary: f32,
) -> CacheRun {
    CacheRun {
        accuracy,
        polar,
        azimuthal,
        light_samples,
        secondary,
        pixel_light_samples: 0,
        contrast: 0.0,
    }
}

impl CacheRun {
    /// The same run with `n` light samples per pixel at the primary hit.
    pub const fn with_pixel_light_samples(self, n: u32) -> Self {
        Self {
            pixel_light_samples: n,
            ..self
        }
    }

    /// The same run with the contrast rule at threshold `t` (0: off).
    pub const fn with_contrast(self, t: f32) -> Self {
        Self {
            contrast: t,
            ..self
        }
    }

    /// The default cache runs: record rays continued as paths (the tracer's default), then
    /// with a secondary cache for their hits (`a2`).
    pub fn defaults(quick: bool) -> Vec<Self> {
        if quick {
            vec![
                cache_run(0.2, 16, 50, 1, 0.0),
                cache_run(0.2, 16, 50, 1, 0.3),
                cache_run(0.15, 24, 75, 2, 0.2).with_pixel_light_samples(256),
            ]
        } else {
            vec![
                cache_run(0.2, 16, 50, 1, 0.0),
                cache_run(0.2, 32, 100, 4, 0.0),
                cache_run(0.2, 16, 50, 1, 0.3),
                cache_run(0.15, 24, 75, 2, 0.2),
                cache_run(0.1, 32, 100, 4, 0.15).with_pixel_light_samples(256),
                // Once the indirect error is this low, the direct light rules the whole
                // image: 1024 light samples for the most accurate run.
                cache_run(0.07, 48, 150, 4, 0.1).with_pixel_light_samples(1024),
            ]
        }
    }

    /// The configuration the ablations and the Hessian comparison start from: low enough
    /// record noise (a secondary cache for record rays) that the heuristics' effects are not
    /// drowned in it; in quick mode a cheaper one.
    pub const fn study_baseline(quick: bool) -> Self {
        if quick {
            cache_run(0.2, 16, 50, 1, 0.3)
        } else {
            cache_run(0.15, 24, 75, 2, 0.2)
        }
    }

    /// Render settings for this run: the library's defaults, then `variants` in order, then
    /// the run's own secondary cache, pixel light samples and contrast threshold.
    pub fn settings(&self, variants: &[Variant]) -> RenderSettings {
        let mut settings = cache_settings(self, variants);
        if self.pixel_light_samples > 0 {
            settings.light_samples = self.pixel_light_samples;
        }
        if self.contrast > 0.0 {
            settings.cache.config.contrast_threshold = Some(self.contrast);
        }
        if self.secondary > 0.0 {
            settings.cache.secondary = Some(irradiance_cache_tracer::render::SecondarySettings {
                accuracy: self.secondary,
                ..Default::default()
            });
        }
        settings
    }
}

impl std::str::FromStr for CacheRun {
    type Err = String;

    /// `a:M:N:rls[:a2[:ls[:t]]]` — a2 the accuracy of a secondary cache for record rays
    /// (none if absent or 0), ls the light samples per pixel at the primary hit (the default
    /// if absent or 0), t the contrast rule's threshold (off if absent or 0).
    fn from_str(run: &str) -> Result<Self, String> {
        let v: Vec<&str> = run.split(':').collect();
        if !(4..=7).contains(&v.len()) {
            return Err(format!(
                "a run is a:M:N:light-samples[:a2[:pixel-light-samples[:contrast]]], got '{run}'"
            ));
        }
        let secondary = if v.len() >= 5 { parse(v[4])? } else { 0.0 };
        let pixel_light_samples = if v.len() >= 6 { parse(v[5])? } else { 0 };
        let contrast = if v.len() == 7 { parse(v[6])? } else { 0.0 };
        Ok(cache_run(
            parse(v[0])?,
            parse(v[1])?,
            parse(v[2])?,
            parse(v[3])?,
            secondary,
        )
        .with_pixel_light_samples(pixel_light_samples)
        .with_contrast(contrast))
    }
}

fn parse<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    s.parse().map_err(|_| format!("cannot parse '{s}'"))
}

/// Light samples per pixel at the primary hit of the study's cache rows.
const STUDY_LIGHT_SAMPLES: u32 = 64;

/// The cache settings of a run, from the library's defaults, with `variants` switched.
fn cache_settings(r: &CacheRun, variants: &[Variant]) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    // The study's rows are single samples through the pixel centres, the footprint of the
    // pixel-centre references, with the library's second-pass multiplier and 64 light
    // samples per pixel: the settings their figures in docs/benchmarks.md were measured with.
    // The suite (`--suite`) measures the tracer's defaults.
    s.spp = 1;
    s.light_samples = STUDY_LIGHT_SAMPLES;
    s.cache.config.second_pass_multiplier = CacheConfig::default().second_pass_multiplier;
    s.cache.config.accuracy = r.accuracy;
    s.cache.polar_cells = r.polar;
    s.cache.azimuthal_cells = r.azimuthal;
    s.cache.record_light_samples = r.light_samples;
    // The indirect image is comparable with path tracing's only while the sky stays direct
    // light; scenes with a sky repeat each run with the sky in the records
    // ([`crate::row::SKY_RUN`]).
    s.sky_in_cache = Some(false);
    for variant in variants {
        variant.apply(&mut s);
    }
    s
}

/// The settings column of a cache run: `a=… M×N rls=…[ a2=…][ ls=…][ t=…]`.
pub fn describe(s: &RenderSettings) -> String {
    let c = &s.cache;
    let secondary = c
        .secondary
        .map_or(String::new(), |s| format!(" a2={}", s.accuracy));
    let pixel_light_samples = if s.light_samples == STUDY_LIGHT_SAMPLES {
        String::new()
    } else {
        format!(" ls={}", s.light_samples)
    };
    let contrast = c
        .config
        .contrast_threshold
        .map_or(String::new(), |t| format!(" t={t}"));
    format!(
        "a={} {}x{} rls={}{secondary}{pixel_light_samples}{contrast}",
        c.config.accuracy, c.polar_cells, c.azimuthal_cells, c.record_light_samples
    )
}

/// Renders `settings` with its accuracy adjusted until the record count is within 3% of
/// `target` (at most six renders): a secant search on log(records) against log(a).
pub fn at_record_count(
    scene: &Scene,
    camera: &Camera,
    mut settings: RenderSettings,
    target: usize,
) -> (RenderSettings, RenderOutput) {
    let mut previous: Option<(f64, f64)> = None;
    let mut best: Option<(f64, RenderSettings, RenderOutput)> = None;
    for _ in 0..6 {
        let out = render(scene, camera, &settings);
        let records = out.records.len().max(1) as f64;
        let miss = (records / target as f64).ln();
        let a = f64::from(settings.cache.config.accuracy);
        if best.as_ref().is_none_or(|(m, _, _)| miss.abs() < m.abs()) {
            best = Some((miss, settings, out));
        }
        if miss.abs() < 0.03 {
            break;
        }
        // Slope d log(records) / d log(a): measured once two points exist, else −2
        // (records ∝ 1/a² when the footprint sets the spacing).
        let slope = match previous {
            Some((pa, pm)) if (a.ln() - pa).abs() > 1e-6 => {
                ((miss - pm) / (a.ln() - pa)).clamp(-4.0, -0.25)
            }
            _ => -2.0,
        };
        previous = Some((a.ln(), miss));
        settings.cache.config.accuracy = (a.ln() - miss / slope).exp().clamp(0.01, 2.0) as f32;
    }
    let (_, settings, out) = best.expect("at least one render");
    (settings, out)
}
