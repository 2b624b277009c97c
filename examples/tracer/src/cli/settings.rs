//! The render settings a command line asks for: the tracer's defaults, then each option that
//! is given.

use irradiance_cache::config::{BrightnessSpacing, ReferenceIrradiance, SpacingLimits};

use super::Args;
use super::values::{SpacingArg, Switch};
use crate::render::{CacheSettings, IntegratorKind, RenderSettings, SecondarySettings};
use crate::scene::Scene;

/// The settings of a render of `scene` as `args` ask for it, checked.
///
/// # Errors
/// A message for an option the library refuses (its [`CacheConfig::validate`]), a
/// hemisphere grid under 2 × 3 cells, a malformed `--brightness-spacing`, or
/// `--cache-readonly` without `--cache-in` or with `--cache-out`.
///
/// [`CacheConfig::validate`]: irradiance_cache::CacheConfig::validate
pub fn render_settings(args: &Args, scene: &Scene) -> Result<RenderSettings, String> {
    let mut s = RenderSettings::new(args.integrator);
    apply_sampling(args, scene, &mut s);
    apply_library_config(args, &mut s.cache)?;
    apply_spacing_limits(args, &mut s.cache);
    apply_tracer_cache(args, &mut s.cache);
    check(args, &s.cache)?;
    Ok(s)
}

/// Camera samples, depths, light and glossy samples, and the features to force.
fn apply_sampling(args: &Args, scene: &Scene, s: &mut RenderSettings) {
    if s.integrator == IntegratorKind::IrradianceCache
        && let Some(spp) = scene.suggested_spp
    {
        s.spp = spp;
    }
    s.spp = args.spp.unwrap_or(s.spp).max(1);
    s.jitter = args.jitter.map(Switch::on);
    s.max_depth = args.max_depth;
    s.seed = args.seed;
    if let Some(factor) = args.edge_spp {
        s.edge_spp_factor = factor.max(1);
    }
    if let Some(min) = args.edge_min_spp {
        s.edge_min_spp = min;
    }
    if let Some(n) = args.light_samples {
        s.light_samples = n;
    }
    s.adaptive_light_samples = args.adaptive_light_samples.on();
    if let Some(n) = args.glossy_samples {
        s.glossy_samples = n;
    }
    if let Some(switch) = args.diffuse_only_records {
        s.diffuse_only_records = Some(switch.on());
    }
    s.sky_in_cache = args.sky_in_cache.map(Switch::on);
}

/// The options of the library's [`CacheConfig`](irradiance_cache::CacheConfig) but its
/// spacing limits.
fn apply_library_config(args: &Args, c: &mut CacheSettings) -> Result<(), String> {
    let config = &mut c.config;
    if let Some(a) = args.accuracy {
        config.accuracy = a;
    }
    if let Some(m) = args.second_pass_multiplier {
        config.second_pass_multiplier = m;
    }
    if let Some(t) = args.contrast {
        config.contrast_threshold = (t != 0.0).then_some(t);
    }
    if let Some(b) = &args.brightness_spacing {
        config.spacing.brightness = brightness_spacing(b)?;
    }
    if let Some(w) = args.weight {
        config.weighting = w.into();
    }
    let spacing = &mut config.spacing;
    if let Some(on) = args.neighbor_clamping {
        spacing.neighbor_clamping = on.on();
    }
    if let Some(on) = args.gradient_limit {
        spacing.gradient_limit = on.on();
    }
    if let Some(d) = args.distance {
        spacing.distance = d.into();
    }
    if let Some(e) = args.error_control {
        spacing.error_control = e.into();
    }
    if let Some(g) = args.gradients {
        config.gradients = g.into();
    }
    Ok(())
}

/// `--brightness-spacing`: `off`, `mean` (the records' mean irradiance as the reference) or
/// a fixed reference irradiance.
fn brightness_spacing(value: &str) -> Result<Option<BrightnessSpacing>, String> {
    Ok(match value {
        "off" => None,
        "mean" => Some(BrightnessSpacing::default()),
        e => Some(BrightnessSpacing {
            reference: ReferenceIrradiance::Fixed(e.parse().map_err(|_| {
                format!("--brightness-spacing takes mean, off or a number, got '{e}'")
            })?),
            ..BrightnessSpacing::default()
        }),
    })
}

/// `--spacing`, `--rmin`, `--rmax`: the limits' space is the option's, else the default's;
/// a bound not given is the default's in that space. An explicit Rmin also holds when the
/// records carry the sky (no [`CacheSettings::sky_min_pixels`]).
fn apply_spacing_limits(args: &Args, c: &mut CacheSettings) {
    let limits = &mut c.config.spacing.limits;
    let pixels = match args.spacing {
        Some(kind) => kind == SpacingArg::Pixels,
        None => matches!(limits, SpacingLimits::Pixels { .. }),
    };
    if args.spacing.is_none() && args.rmin.is_none() && args.rmax.is_none() {
        return;
    }
    let base = match (pixels, *limits) {
        (true, l @ SpacingLimits::Pixels { .. }) | (false, l @ SpacingLimits::World { .. }) => l,
        (true, _) => SpacingLimits::PIXELS_DEFAULT,
        (false, _) => SpacingLimits::WORLD_DEFAULT,
    };
    let (SpacingLimits::Pixels { min, max } | SpacingLimits::World { min, max }) = base;
    let (min, max) = (args.rmin.unwrap_or(min), args.rmax.unwrap_or(max));
    *limits = if pixels {
        SpacingLimits::Pixels { min, max }
    } else {
        SpacingLimits::World { min, max }
    };
    if args.rmin.is_some() {
        c.sky_min_pixels = None;
    }
}

/// The tracer's own cache options: record light samples, the secondary cache, the passes,
/// the hemisphere grid, waves and a read-only cache.
fn apply_tracer_cache(args: &Args, c: &mut CacheSettings) {
    if let Some(n) = args.record_light_samples {
        c.record_light_samples = n.max(1);
    }
    if args.secondary.is_some_and(Switch::on) || args.secondary_accuracy.is_some() {
        let mut s = SecondarySettings::default();
        if let Some(a) = args.secondary_accuracy {
            s.accuracy = a;
        }
        c.secondary = Some(s);
    }
    if args.secondary.is_some_and(|s| !s.on()) {
        c.secondary = None;
    }
    c.first_pass_order = args.first_pass.into();
    if let Some(edges) = args.first_pass_edges {
        c.first_pass_edge_queries = edges.on();
    }
    c.passes = args.passes;
    c.second_pass = args.second_pass;
    if let Some(m) = args.polar {
        c.polar_cells = m;
    }
    if let Some(n) = args.azimuthal {
        c.azimuthal_cells = n;
    }
    c.wave_size = args.wave_size;
    c.readonly = args.cache_readonly;
}

/// What the library does not check: the cache file options and the hemisphere grid; then
/// the library's own validation.
fn check(args: &Args, c: &CacheSettings) -> Result<(), String> {
    if args.cache_readonly && (args.cache_in.is_none() || args.cache_out.is_some()) {
        return Err("--cache-readonly needs --cache-in and excludes --cache-out".into());
    }
    if c.polar_cells < 2 || c.azimuthal_cells < 3 {
        return Err("the hemisphere needs at least 2 × 3 cells (--polar, --azimuthal)".into());
    }
    c.config
        .validate()
        .map_err(|e| format!("invalid cache configuration: {e}"))
}
