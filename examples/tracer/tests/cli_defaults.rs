//! The `render` command line without options gives the tracer's defaults
//! (`RenderSettings::new`), which the suite measures: no option's `None` may switch a
//! feature the defaults leave off.

use clap::Parser;
use irradiance_cache_tracer::cli::Args;
use irradiance_cache_tracer::cli::settings::render_settings;
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::render::{IntegratorKind, RenderSettings};
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::procedural::cornell;

fn settings(args: &[&str]) -> RenderSettings {
    let scene = Scene::build(cornell().expect("cornell loads"), LightSelection::Power);
    let args = Args::parse_from(std::iter::once("render").chain(args.iter().copied()));
    render_settings(&args, &scene).expect("valid options")
}

fn assert_same(cli: &RenderSettings, defaults: &RenderSettings) {
    assert_eq!(cli.spp, defaults.spp);
    assert_eq!(cli.jitter, defaults.jitter);
    assert_eq!(cli.light_samples, defaults.light_samples);
    assert_eq!(cli.glossy_samples, defaults.glossy_samples);
    assert_eq!(cli.diffuse_only_records, defaults.diffuse_only_records);
    assert_eq!(cli.sky_in_cache, defaults.sky_in_cache);
    assert_eq!(cli.adaptive_light_samples, defaults.adaptive_light_samples);
    assert_eq!(cli.edge_spp_factor, defaults.edge_spp_factor);
    assert_eq!(cli.edge_min_spp, defaults.edge_min_spp);
    assert_eq!(cli.max_depth, defaults.max_depth);
    let (c, d) = (&cli.cache, &defaults.cache);
    assert_eq!(c.config, d.config);
    assert_eq!(c.first_pass_edge_queries, d.first_pass_edge_queries);
    assert_eq!(c.sky_min_pixels, d.sky_min_pixels);
    assert_eq!((c.passes, c.second_pass), (d.passes, d.second_pass));
    assert_eq!(
        (c.polar_cells, c.azimuthal_cells),
        (d.polar_cells, d.azimuthal_cells)
    );
    assert_eq!(c.secondary, d.secondary);
}

#[test]
fn no_options_give_the_tracers_defaults() {
    assert_same(
        &settings(&[]),
        &RenderSettings::new(IntegratorKind::IrradianceCache),
    );
    assert_same(
        &settings(&["--integrator", "path"]),
        &RenderSettings::new(IntegratorKind::Path),
    );
}

#[test]
fn options_reach_the_settings() {
    let s = settings(&[
        "--diffuse-only-records",
        "on",
        "--edge-min-spp",
        "32",
        "--first-pass-edges",
        "off",
        "--second-pass-multiplier",
        "1.5",
    ]);
    assert_eq!(s.diffuse_only_records, Some(true));
    assert_eq!(s.edge_min_spp, 32);
    assert!(!s.cache.first_pass_edge_queries);
    assert_eq!(s.cache.config.second_pass_multiplier, 1.5);
}
