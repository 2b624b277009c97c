//! The timed runs: path tracing at each sample count, then each cache run.

use crate::options::Options;
use crate::row::{Row, SKY_RUN};
use crate::settings::{CacheRun, describe};
use crate::setup::{NOISE_SHARE_DRAWS, View};
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::measure::metrics::{
    Reference, dynamic_range_share, power_noise_share,
};
use irradiance_cache_tracer::measure::reference;
use irradiance_cache_tracer::render::{RenderOutput, render};

/// Path tracing at each of the options' sample counts.
pub fn path_runs(options: &Options, view: &View, reference: &Reference) -> Vec<Row> {
    options
        .path_spp
        .iter()
        .map(|&spp| {
            let settings = reference::path_settings(spp, 1);
            let out = render(&view.scene, &view.camera, &settings);
            let row = Row::measure("path", format!("{spp} spp"), &out, reference);
            row.print();
            row
        })
        .collect()
}

/// A cache run's worst-1 % share at uniform relative error: from its image's dynamic range
/// alone, and as independent Gaussian noise.
pub struct RelativeFloor {
    pub settings: String,
    pub dynamic_range: f64,
    pub gaussian: f64,
}

/// What the cache runs leave besides their rows.
#[derive(Default)]
pub struct CacheRuns {
    pub rows: Vec<Row>,
    /// The main run with the lowest indirect error, and that error.
    pub best: Option<(f64, RenderOutput)>,
    /// The full image with the lowest full-image error of any cache run (kept to be dumped
    /// only).
    pub best_full_image: Option<(f64, Image)>,
    /// The main runs' indirect images, for the deep check (when asked for).
    pub indirect_images: Vec<(String, Image)>,
    pub relative_floors: Vec<RelativeFloor>,
}

impl CacheRuns {
    /// Keeps `image` if it has the lowest full-image error so far (and a dump is asked for).
    fn keep_if_best_full(&mut self, dump: bool, error: f64, image: &Image) {
        if dump
            && self
                .best_full_image
                .as_ref()
                .is_none_or(|(e, _)| error < *e)
        {
            self.best_full_image = Some((error, image.clone()));
        }
    }
}

/// Every cache run of the options; in a scene with a sky each is repeated with the sky in
/// the records ([`SKY_RUN`]).
pub fn cache_runs(options: &Options, view: &View, reference: &Reference) -> CacheRuns {
    let mut runs = CacheRuns::default();
    for r in &options.cache_runs {
        cache_run(options, view, reference, r, &mut runs);
    }
    runs
}

/// One cache run (and its sky twin) into `runs`.
fn cache_run(
    options: &Options,
    view: &View,
    reference: &Reference,
    r: &CacheRun,
    runs: &mut CacheRuns,
) {
    let mut settings = r.settings(&options.variants);
    if let Some(multiplier) = options.multiplier {
        settings.cache.config.second_pass_multiplier = multiplier;
    }
    if let Some(seed) = options.seed {
        settings.seed = seed;
    }
    let out = render(&view.scene, &view.camera, &settings);
    let row = Row::measure("ic", describe(&settings), &out, reference);
    row.print();
    let (error, full_error) = (row.indirect, row.full);
    runs.rows.push(row);
    runs.keep_if_best_full(options.dump, full_error, &out.image);
    runs.relative_floors.push(RelativeFloor {
        settings: describe(&settings),
        dynamic_range: dynamic_range_share(&out.indirect),
        gaussian: power_noise_share(&out.indirect, 1.0, NOISE_SHARE_DRAWS),
    });
    if options.deep.any() {
        runs.indirect_images
            .push((describe(&settings), out.indirect.clone()));
    }
    if runs.best.as_ref().is_none_or(|(e, _)| error < *e) {
        runs.best = Some((error, out));
    }
    if view.scene.features().sky {
        // The tracer's default for a sky: the records carry it. Only the full image
        // compares (the cache's term then holds direct sky light too).
        settings.sky_in_cache = Some(true);
        let out = render(&view.scene, &view.camera, &settings);
        let row = Row::measure(SKY_RUN, describe(&settings), &out, reference).without_indirect();
        runs.keep_if_best_full(options.dump, row.full, &out.image);
        row.print();
        runs.rows.push(row);
    }
}

/// The relative floors as a report section (empty without cache runs).
pub fn relative_floors(floors: &[RelativeFloor]) -> String {
    if floors.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "\nworst-1 % share of an error of the same relative size at every pixel, from each \
         cache run's image (its dynamic range alone / as independent Gaussian noise):\n",
    );
    for f in floors {
        out.push_str(&format!(
            "  {}: {:.1}% / {:.1}%\n",
            f.settings,
            100.0 * f.dynamic_range,
            100.0 * f.gaussian
        ));
    }
    out
}
