//! Run time against error: brute-force path tracing and the irradiance cache, each timed on
//! the same threads and measured against a converged path-traced reference.
//!
//! ```text
//! cargo bench --bench time_vs_error                        # Cornell box, 256², the full study
//! cargo bench --bench time_vs_error -- --quick             # 128², fewer points: ~2 minutes
//! cargo bench --bench time_vs_error -- --scene atrium      # any scene the example tracer loads
//! cargo bench --bench time_vs_error -- --scene my.obj --width 320 --height 240
//! cargo bench --bench time_vs_error -- --scene veach-ajar --quick  # 176×99, ≈ 5–10 minutes
//! cargo bench --bench time_vs_error -- --scene my.obj --eye 1,1.7,6 --target 20,4,6 --fov 60
//! ```
//!
//! Prints a table (method, settings, wall s, records, relative RMSE of the indirect and of
//! the full image; for the indirect image also the bias mean(x)/mean(ref) − 1, the share of
//! the squared error in the worst 1 % of the pixels — and how much of that sits where the
//! reference, not the render, is the local outlier — and the relative RMSE after a 9 × 9 box
//! blur of the signed difference, see [`metrics`]), ablations at equal record count, the
//! record counts of the first-pass orders, the Hessian against the split sphere at equal
//! records, writes the table as CSV and a log-log plot under `target/time_vs_error/`, and
//! prints `equal-error speedup vs path tracing: <X>x`: the time path tracing needs (from a
//! c/√t fit of its points) to reach the indirect error of the most accurate cache run,
//! divided by that run's time; then `whole-image equal-error speedup vs path tracing: <X>x`,
//! the same for the full image and the cache run with the lowest full-image error. In a
//! scene with a sky every cache run is repeated with the sky in the records (`ic+sky`, the
//! tracer's default there): its indirect columns stay empty, since its cache term holds the
//! direct sky light too, and the whole-image line takes the best run of either kind. Both fits
//! are checked against log-log interpolation between the measured path points (printed
//! beside them). The run ends with `<scene> bias: <X>%` (the cache run whose bias is largest
//! in magnitude) and `<scene> equal-error speedup vs path tracing: <X>x` (the indirect one).
//!
//! In quick mode the reference has 1024 spp and path tracing runs at 4, 16 and 64 spp; for
//! the interiors `veach-ajar` and `courtyard`, whose path-tracing noise is heavy-tailed,
//! 4096 spp and 16, 64, 256 spp. The image is 256² (quick: 128²), or as many pixels at the aspect ratio of the scene's
//! film (Veach Ajar, 16:9: 352×198, quick 176×99). `--eye x,y,z --target x,y,z --up x,y,z
//! --fov f` override the scene's camera (fov vertical, degrees).
//!
//! Errors are relative RMSE (RMSE / mean of the reference) with the reference's own noise
//! subtracted ([`metrics`]).
//!
//! More options: `--width W --height H`, `--reference-spp N`, `--runs a:M:N:rls[:a2[:ls[:t]]],…`
//! (the cache runs: accuracy, hemisphere cells, light samples per record ray, accuracy of a
//! secondary cache for record rays, light samples per pixel at the primary hit, the contrast
//! rule's threshold), `--multiplier m` (second pass), `--seed N` (of the cache runs),
//! `--study a:M:N:rls[:a2]`
//! (the setting the ablations and the Hessian comparison start from), `--no-ablations`,
//! `--no-hessian`; for scenes whose reference noise rivals the cache's error (Veach Ajar),
//! `--deep-spp N` renders the candidates for each cache run's worst 1 % of pixels again by
//! path tracing at N spp, `--deep-stratified M,N` by stratified hemisphere sampling (purely
//! diffuse scenes), `--deep-candidates F` takes each run's worst share F of the pixels as
//! candidates (default 0.04), `--deep-window x0,y0,x1,y1` adds every pixel of a window, and the
//! worst-1 % share is measured with them ([`deep_check`]; cached per pixel under
//! `target/time_vs_error/`). For studies, the environment variable `TIME_VS_ERROR_VARIANT` switches
//! heuristics in every cache run (`nograd`, `norot`, `notrans`, `nolimit`, `world`, `noclamp`,
//! `mult1`, `hat`, `ward`, `hessian`; `cap150`: R' from 1.5 to 150 px, the regime of
//! Schwarzhaupt et al.; `rminX`: Rmin of X pixels; `fixedls`: the same light samples at every pixel;
//! `contrast`, `contrast=T`: the contrast rule at t = 0.5 or T; `bright`, `bright=E`: brightness
//! spacing from the records' mean irradiance or with E_ref = E, `bmin=S` after it: its least
//! scale S; `none`: nothing;
//! comma-separated) and `TIME_VS_ERROR_DUMP` writes the best run's and the
//! reference's indirect and full images as raw `f32` next to the CSV.

#[path = "../../examples/render/tracer/mod.rs"]
mod tracer;

mod metrics;
mod plot;
mod reference;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use irradiance_cache::config::{
    BrightnessSpacing, DistanceMeasure, ErrorControl, HatProduct, ReferenceIrradiance,
    SpacingLimits, Ward, Weighting,
};
use irradiance_cache::passes::PixelOrder;
use irradiance_cache::record::GradientTerms;

use irradiance_cache::glam::Vec3;
use metrics::{
    Reference, bias, bias_noise, blurred_relative_rmse, dynamic_range_share, errors,
    fit_inverse_sqrt, interpolated_time, noise_worst_percent_share, power_noise_share,
    reference_noise, reference_spike_share, worst_percent_share,
};
use tracer::camera::{Camera, CameraPose};
use tracer::light::LightSelection;
use tracer::mitsuba::{Conductors, load_mitsuba};
use tracer::render::{IntegratorKind, RenderOutput, RenderSettings, render};
use tracer::scene::Scene;

/// One cache configuration of the study.
#[derive(Clone, Copy, Debug)]
struct CacheRun {
    accuracy: f32,
    polar: u32,
    azimuthal: u32,
    /// Light samples at each record ray's hit.
    light_samples: u32,
    /// Accuracy of a secondary cache for record rays; 0: none (rays continue as paths).
    secondary: f32,
    /// Light samples per pixel at the primary hit; 0: the tracer's default (64). Once the
    /// cache's error is low, the direct light's noise rules the whole image.
    pixel_light_samples: u32,
    /// The contrast rule's threshold ([`irradiance_cache::CacheConfig::contrast_threshold`]);
    /// 0: off.
    contrast: f32,
}

const fn cache_run(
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
    const fn with_pixel_light_samples(self, n: u32) -> Self {
        Self {
            pixel_light_samples: n,
            ..self
        }
    }

    /// The same run with the contrast rule at threshold `t` (0: off).
    const fn with_contrast(self, t: f32) -> Self {
        Self {
            contrast: t,
            ..self
        }
    }
}

/// A study variant: a name and how it changes the settings.
type Variant = (&'static str, Box<dyn Fn(&mut RenderSettings)>);

/// What to run.
struct Options {
    quick: bool,
    scene: String,
    /// Image size if given (else from the scene's film aspect, see [`image_size`]).
    width: Option<u32>,
    height: Option<u32>,
    /// Camera overrides.
    eye: Option<Vec3>,
    target: Option<Vec3>,
    up: Option<Vec3>,
    fov: Option<f32>,
    reference_spp: u32,
    path_spp: Vec<u32>,
    cache_runs: Vec<CacheRun>,
    ablations: bool,
    /// Compare Hessian-based error control with the split sphere.
    hessian: bool,
    /// Second-pass multiplier of the cache runs (`None`: the library's default).
    multiplier: Option<f32>,
    /// Seed of the cache runs (`None`: the tracer's default), to tell a run's noise from a
    /// bias.
    seed: Option<u64>,
    /// The setting the ablations and the Hessian comparison start from (`None`: the
    /// built-in low-noise baseline).
    study: Option<CacheRun>,
    /// Samples per pixel of the deep reference at the cache runs' worst-pixel candidates
    /// (0: none), see [`deep_check`].
    deep_spp: u32,
    /// Hemisphere cells M × N of a second, stratified deep reference (see [`deep_check`]).
    deep_stratified: Option<[u32; 2]>,
    /// A window `[x0, y0, x1, y1)` the deep reference also covers, every pixel of it (to
    /// see the structure of a render's error there).
    deep_window: Option<[u32; 4]>,
    /// Each run's share of candidate pixels for the deep references
    /// (`--deep-candidates`, default [`DEEP_CANDIDATES`]).
    deep_candidates: f64,
    out: PathBuf,
}

impl Options {
    fn parse() -> Result<Self, String> {
        let mut args = std::env::args().skip(1);
        let mut quick = false;
        let mut scene = "cornell".to_owned();
        let (mut width, mut height, mut reference_spp) = (None, None, None);
        let mut ablations = true;
        let mut hessian = true;
        let mut runs = None;
        let mut multiplier = None;
        let mut seed = None;
        let mut study = None;
        let mut deep_spp = 0;
        let mut deep_window = None;
        let mut deep_stratified = None;
        let mut deep_candidates = DEEP_CANDIDATES;
        let (mut eye, mut target, mut up, mut fov) = (None, None, None, None);
        while let Some(arg) = args.next() {
            let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
            match arg.as_str() {
                "--quick" => quick = true,
                "--scene" => scene = value("--scene")?,
                "--width" => width = Some(parse(&value("--width")?)?),
                "--height" => height = Some(parse(&value("--height")?)?),
                "--reference-spp" => reference_spp = Some(parse(&value("--reference-spp")?)?),
                "--eye" => eye = Some(parse_vec3(&value("--eye")?)?),
                "--target" => target = Some(parse_vec3(&value("--target")?)?),
                "--up" => up = Some(parse_vec3(&value("--up")?)?),
                "--fov" => fov = Some(parse(&value("--fov")?)?),
                "--no-ablations" => ablations = false,
                "--no-hessian" => hessian = false,
                "--seed" => seed = Some(parse(&value("--seed")?)?),
                "--deep-spp" => deep_spp = parse(&value("--deep-spp")?)?,
                "--deep-stratified" => {
                    deep_stratified = match parse_list(&value("--deep-stratified")?)?.as_slice() {
                        &[m, n] if m >= 1.0 && n >= 1.0 => Some([m as u32, n as u32]),
                        _ => return Err("--deep-stratified takes M,N (at least 1 each)".into()),
                    }
                }
                "--deep-candidates" => {
                    deep_candidates = match parse(&value("--deep-candidates")?)? {
                        f if f > 0.0 && f <= 1.0 => f,
                        _ => return Err("--deep-candidates takes a share in (0, 1]".into()),
                    }
                }
                "--deep-window" => match parse_list(&value("--deep-window")?)?.as_slice() {
                    &[x0, y0, x1, y1] => deep_window = Some([x0, y0, x1, y1].map(|v| v as u32)),
                    _ => return Err("--deep-window takes x0,y0,x1,y1".into()),
                },
                "--runs" => runs = Some(parse_runs(&value("--runs")?)?),
                "--multiplier" => multiplier = Some(parse(&value("--multiplier")?)?),
                "--study" => match parse_runs(&value("--study")?)?.as_slice() {
                    [one] => study = Some(*one),
                    _ => return Err("--study takes one run a:M:N:light-samples[:a2]".into()),
                },
                // cargo bench passes --bench; criterion-style filters are not used here.
                "--bench" => {}
                other => return Err(format!("unknown argument '{other}'")),
            }
        }
        // The interiors lit through openings (issue 10) have heavy-tailed path-tracing noise:
        // in quick mode a 4× longer reference and path runs up to 256 spp.
        let interior = INTERIORS.contains(&scene.as_str());
        let spp = match (quick, interior) {
            (true, false) => 1024,
            (true, true) => 4096,
            (false, _) => 8192,
        };
        let cache_runs = runs.unwrap_or_else(|| {
            // Record rays continued as paths (the tracer's default), then with a secondary
            // cache for their hits (`a2`).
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
        });
        Ok(Self {
            quick,
            scene,
            width,
            height,
            eye,
            target,
            up,
            fov,
            reference_spp: reference_spp.unwrap_or(spp),
            path_spp: if quick && interior {
                vec![16, 64, 256]
            } else if quick {
                vec![4, 16, 64]
            } else {
                vec![16, 64, 256, 1024]
            },
            cache_runs,
            ablations,
            hessian,
            multiplier,
            seed,
            study,
            deep_spp,
            deep_window,
            deep_stratified,
            deep_candidates,
            out: PathBuf::from(
                std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()),
            )
            .join("time_vs_error"),
        })
    }
}

impl Options {
    /// Whether any deep reference is asked for ([`deep_check`]).
    fn deep_check(&self) -> bool {
        self.deep_spp > 0 || self.deep_stratified.is_some()
    }
}

/// Scenes whose quick run takes a longer reference and longer path runs.
const INTERIORS: [&str; 4] = [
    "veach-ajar",
    "veach-ajar-glossy",
    "courtyard",
    "courtyard-smooth",
];

/// `a:M:N:rls[:a2[:ls[:t]]],…` — a2 the accuracy of a secondary cache for record rays (none
/// if absent or 0), ls the light samples per pixel at the primary hit (the default if absent
/// or 0), t the contrast rule's threshold (off if absent or 0).
fn parse_runs(s: &str) -> Result<Vec<CacheRun>, String> {
    s.split(',')
        .map(|run| {
            let v: Vec<&str> = run.split(':').collect();
            if !(4..=7).contains(&v.len()) {
                return Err(format!(
                    "a run is a:M:N:light-samples[:a2[:pixel-light-samples[:contrast]]], \
                     got '{run}'"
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
        })
        .collect()
}

fn parse_vec3(s: &str) -> Result<Vec3, String> {
    match parse_list(s)?[..] {
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("expected x,y,z, got '{s}'")),
    }
}

fn parse_list(s: &str) -> Result<Vec<f32>, String> {
    s.split(',').map(|c| parse(c.trim())).collect()
}

fn parse<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    s.parse().map_err(|_| format!("cannot parse '{s}'"))
}

fn load_scene(name: &str) -> Result<Scene, String> {
    let data = match tracer::procedural::procedural_scene(name) {
        Some(scene) => scene?,
        None if name.ends_with(".xml") => load_mitsuba(Path::new(name), Conductors::Diffuse)?.0,
        None => tracer::obj::load_obj(Path::new(name))?.0,
    };
    Ok(Scene::build(data, LightSelection::Power))
}

/// The image size: the options', else `side`² pixels at the aspect ratio of the scene's
/// film (width rounded to a multiple of 16), `side` = 128 quick, 256 otherwise.
fn image_size(options: &Options, scene: &Scene) -> (u32, u32) {
    let side = if options.quick { 128.0 } else { 256.0 };
    let aspect = scene
        .resolution
        .filter(|&(w, h)| w > 0 && h > 0)
        .map_or(1.0, |(w, h)| f64::from(w) / f64::from(h));
    let w = options
        .width
        .unwrap_or(((side * aspect.sqrt() / 16.0).round() * 16.0) as u32)
        .max(1);
    let h = options
        .height
        .unwrap_or(((f64::from(w) / aspect).round() as u32).max(1));
    (w, h)
}

/// The scene's camera (or one framing its bounds) with the options' overrides.
fn camera_for(scene: &Scene, options: &Options, width: u32, height: u32) -> Camera {
    let fov = options
        .fov
        .or(scene.camera.map(|c| c.fov_degrees))
        .unwrap_or(50.0);
    let base = scene
        .camera
        .unwrap_or_else(|| CameraPose::framing(&scene.bounds, fov));
    let pose = CameraPose {
        eye: options.eye.unwrap_or(base.eye),
        target: options.target.unwrap_or(base.target),
        up: options.up.unwrap_or(base.up),
        fov_degrees: fov,
    };
    Camera::new(pose, width, height)
}

/// One measured render.
#[derive(Clone)]
struct Run {
    method: &'static str,
    settings: String,
    seconds: f64,
    records: usize,
    indirect: f64,
    full: f64,
    /// mean(indirect) / mean(reference) − 1.
    bias: f64,
    /// Share of the indirect squared error in the worst 1 % of the pixels.
    worst: f64,
    /// Of that, the share in pixels where the reference is the local outlier.
    reference_spikes: f64,
    /// Relative RMSE of the blurred indirect difference.
    blurred: f64,
}

/// The run of `cache` with the lowest positive `error` (the indirect or the full image's).
fn most_accurate<'r>(cache: &[&'r Run], error: fn(&Run) -> f64) -> Result<&'r Run, &'static str> {
    cache
        .iter()
        .copied()
        .filter(|r| error(r) > 0.0)
        .min_by(|a, b| error(a).total_cmp(&error(b)))
        .ok_or("no cache run")
}

/// The method name of a cache run whose records carry the sky (scenes with a sky only).
const SKY_RUN: &str = "ic+sky";

/// Radius of the box blur of the low-frequency error, pixels (a 9 × 9 window).
const BLUR_RADIUS: u32 = 4;

fn measure(
    method: &'static str,
    settings: String,
    output: &RenderOutput,
    reference: &Reference,
) -> Run {
    let (indirect, full) = errors(&output.image, &output.indirect, reference);
    if let Some(st) = output.first_pass_stats.filter(|st| st.contrast_misses > 0) {
        eprintln!(
            "  {settings}: contrast rule in the first pass: {} misses",
            st.contrast_misses
        );
    }
    let t = output.timings;
    let r = &reference.indirect;
    Run {
        method,
        settings,
        seconds: t.total().as_secs_f64(),
        records: output.records.len(),
        indirect,
        full,
        bias: bias(&output.indirect, r),
        worst: worst_percent_share(&output.indirect, r),
        reference_spikes: reference_spike_share(&output.indirect, r),
        blurred: blurred_relative_rmse(
            &output.indirect,
            r,
            &reference.indirect_variance,
            BLUR_RADIUS,
        ),
    }
}

/// The configuration the ablations and the Hessian comparison start from: low enough record
/// noise (a secondary cache for record rays) that the heuristics' effects are not drowned in
/// it; in quick mode a cheaper one.
fn study_baseline(quick: bool) -> RenderSettings {
    let r = if quick {
        cache_run(0.2, 16, 50, 1, 0.3)
    } else {
        cache_run(0.15, 24, 75, 2, 0.2)
    };
    settings_for(&r)
}

/// Render settings for one cache run.
fn settings_for(r: &CacheRun) -> RenderSettings {
    let mut settings = cache_settings(r.accuracy, r.polar, r.azimuthal, r.light_samples);
    if r.pixel_light_samples > 0 {
        settings.light_samples = r.pixel_light_samples;
    }
    if r.contrast > 0.0 {
        settings.cache.contrast_threshold = Some(r.contrast);
    }
    if r.secondary > 0.0 {
        settings.cache.secondary = Some(tracer::render::SecondarySettings {
            accuracy: r.secondary,
            ..Default::default()
        });
    }
    settings
}

/// The cache settings of a run, from the library's defaults.
fn cache_settings(a: f32, polar: u32, azimuthal: u32, light_samples: u32) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    s.cache.accuracy = a;
    s.cache.polar_cells = polar;
    s.cache.azimuthal_cells = azimuthal;
    s.cache.record_light_samples = light_samples;
    // The indirect image is comparable with path tracing's only while the sky stays direct
    // light; scenes with a sky repeat each run with the sky in the records ([`SKY_RUN`]).
    s.sky_in_cache = Some(false);
    if let Ok(t) = std::env::var("TIME_VS_ERROR_VARIANT") {
        for t in t.split(',') {
            match t {
                // Schwarzhaupt et al.'s regime: footprints from 1.5 up to 150 pixels.
                "cap150" => {
                    s.cache.spacing.limits = SpacingLimits::Pixels {
                        min: 1.5,
                        max: 150.0,
                    }
                }
                // rminX: Rmin of X pixels (the default is 7.5).
                rmin if rmin.starts_with("rmin") => {
                    match (rmin[4..].parse(), s.cache.spacing.limits) {
                        (Ok(min), SpacingLimits::Pixels { max, .. }) => {
                            s.cache.spacing.limits = SpacingLimits::Pixels { min, max }
                        }
                        _ => eprintln!(
                            "TIME_VS_ERROR_VARIANT: '{rmin}' needs pixel limits and a number"
                        ),
                    }
                }
                "fixedls" => s.adaptive_light_samples = false,
                "nograd" => s.cache.gradients = GradientTerms::NONE,
                "norot" => s.cache.gradients.rotational = false,
                "notrans" => s.cache.gradients.translational = false,
                "nolimit" => s.cache.spacing.gradient_limit = false,
                "world" => s.cache.spacing.limits = SpacingLimits::WORLD_DEFAULT,
                "noclamp" => s.cache.spacing.neighbor_clamping = false,
                "mult1" => s.cache.second_pass_multiplier = 1.0,
                "contrast" => s.cache.contrast_threshold = Some(0.5),
                // contrast=T: the contrast rule with threshold T.
                t if t.starts_with("contrast=") => match t[9..].parse() {
                    Ok(t) => s.cache.contrast_threshold = Some(t),
                    Err(_) => eprintln!("TIME_VS_ERROR_VARIANT: '{t}' needs a number"),
                },
                // bright, bright=E: brightness spacing from the records' mean, or E_ref = E.
                "bright" => s.cache.brightness_spacing = Some(BrightnessSpacing::default()),
                t if t.starts_with("bright=") => match t[7..].parse() {
                    Ok(e) => {
                        s.cache.brightness_spacing = Some(BrightnessSpacing {
                            reference: ReferenceIrradiance::Fixed(e),
                            ..BrightnessSpacing::default()
                        })
                    }
                    Err(_) => eprintln!("TIME_VS_ERROR_VARIANT: '{t}' needs a number"),
                },
                // bmin=S: brightness spacing's least scale S (after `bright` or `bright=E`).
                t if t.starts_with("bmin=") => {
                    match (t[5..].parse(), &mut s.cache.brightness_spacing) {
                        (Ok(m), Some(b)) => b.min_scale = m,
                        _ => eprintln!("TIME_VS_ERROR_VARIANT: '{t}' needs a number, after bright"),
                    }
                }
                "hat" => s.cache.weighting = Weighting::HatProduct(HatProduct::default()),
                "ward" => s.cache.weighting = Weighting::Ward(Ward),
                "hessian" => s.cache.spacing.error_control = ErrorControl::Hessian,
                "none" => {}
                other => eprintln!("TIME_VS_ERROR_VARIANT: unknown variant '{other}'"),
            }
        }
    }
    s
}

fn describe(s: &RenderSettings) -> String {
    let c = &s.cache;
    let secondary = c
        .secondary
        .map_or(String::new(), |s| format!(" a2={}", s.accuracy));
    let pixel_light_samples = if s.light_samples == RenderSettings::new(s.integrator).light_samples
    {
        String::new()
    } else {
        format!(" ls={}", s.light_samples)
    };
    let contrast = c
        .contrast_threshold
        .map_or(String::new(), |t| format!(" t={t}"));
    format!(
        "a={} {}x{} rls={}{secondary}{pixel_light_samples}{contrast}",
        c.accuracy, c.polar_cells, c.azimuthal_cells, c.record_light_samples
    )
}

/// Renders `settings` with its accuracy adjusted until the record count is within 3% of
/// `target` (at most six renders): a secant search on log(records) against log(a).
fn at_record_count(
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
        let a = f64::from(settings.cache.accuracy);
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
        settings.cache.accuracy = (a.ln() - miss / slope).exp().clamp(0.01, 2.0) as f32;
    }
    let (_, settings, out) = best.expect("at least one render");
    (settings, out)
}

fn main() {
    let options = match Options::parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("time_vs_error: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(&options) {
        eprintln!("time_vs_error: {e}");
        std::process::exit(1);
    }
}

fn run(options: &Options) -> Result<(), String> {
    let scene = load_scene(&options.scene)?;
    let (width, height) = image_size(options, &scene);
    let camera = camera_for(&scene, options, width, height);
    let p = camera.pose;
    println!(
        "scene '{}' ({} triangles), {width}x{height}, {} threads{}; camera eye {:?} target {:?} \
         fov {:.2}",
        scene.name,
        scene.triangle_count(),
        rayon::current_num_threads(),
        if options.quick { ", quick" } else { "" },
        p.eye.to_array(),
        p.target.to_array(),
        p.fov_degrees
    );
    let reference = reference::get(&options.out, &scene, &camera, options.reference_spp);
    println!(
        "reference: {} spp; own noise {:.3}% (indirect), {:.3}% (full), subtracted below; \
         its uncertainty on the bias ±{:.3}%; its noisiest 1 % of pixels hold {:.1}% of its \
         indirect noise (a perfect render's worst-1 % share is at least that)",
        reference.spp,
        100.0 * reference_noise(&reference.indirect, &reference.indirect_variance),
        100.0 * reference_noise(&reference.full, &reference.full_variance),
        100.0 * bias_noise(&reference.indirect, &reference.indirect_variance),
        100.0 * noise_worst_percent_share(&reference.indirect_variance)
    );
    let noise_share =
        |exponent| 100.0 * power_noise_share(&reference.indirect, exponent, NOISE_SHARE_DRAWS);
    println!(
        "its dynamic range: an error of the same relative size at every pixel would put \
         {:.1}% of its square in the worst 1 % of the pixels; independent Gaussian noise of \
         size ∝ value^α would put {:.1} / {:.1} / {:.1} / {:.1}% there for α = 1 / 0.75 / 0.5 \
         / 0 (the same relative error everywhere … the same absolute error)",
        100.0 * dynamic_range_share(&reference.indirect),
        noise_share(1.0),
        noise_share(0.75),
        noise_share(0.5),
        noise_share(0.0)
    );

    let mut runs = Vec::new();
    for &spp in &options.path_spp {
        let out = render(&scene, &camera, &reference::path_settings(spp, 1));
        runs.push(measure("path", format!("{spp} spp"), &out, &reference));
        print_run(runs.last().unwrap());
    }
    let mut best_output: Option<(f64, RenderOutput)> = None;
    // The full image of the run with the lowest full-image error, kept only to be dumped.
    let dump = std::env::var_os("TIME_VS_ERROR_DUMP").is_some();
    let mut best_full_image: Option<(f64, tracer::image::Image)> = None;
    let mut keep_if_best = |error: f64, image: &tracer::image::Image| {
        if dump && best_full_image.as_ref().is_none_or(|(e, _)| error < *e) {
            best_full_image = Some((error, image.clone()));
        }
    };
    let sky = scene.features().sky;
    // The main cache runs' indirect images, for the deep check.
    let mut cache_indirect: Vec<(String, tracer::image::Image)> = Vec::new();
    // Each cache run's worst-1 % share at uniform relative error (dynamic range, Gaussian).
    let mut relative_floors: Vec<(String, f64, f64)> = Vec::new();
    for r in &options.cache_runs {
        let mut settings = settings_for(r);
        if let Some(multiplier) = options.multiplier {
            settings.cache.second_pass_multiplier = multiplier;
        }
        if let Some(seed) = options.seed {
            settings.seed = seed;
        }
        let out = render(&scene, &camera, &settings);
        runs.push(measure("ic", describe(&settings), &out, &reference));
        print_run(runs.last().unwrap());
        let (error, full_error) = (runs.last().unwrap().indirect, runs.last().unwrap().full);
        keep_if_best(full_error, &out.image);
        relative_floors.push((
            describe(&settings),
            dynamic_range_share(&out.indirect),
            power_noise_share(&out.indirect, 1.0, NOISE_SHARE_DRAWS),
        ));
        if options.deep_check() {
            cache_indirect.push((describe(&settings), out.indirect.clone()));
        }
        if best_output.as_ref().is_none_or(|(e, _)| error < *e) {
            best_output = Some((error, out));
        }
        if sky {
            // The tracer's default for a sky: the records carry it. Only the full image
            // compares (the cache's term then holds direct sky light too).
            settings.sky_in_cache = Some(true);
            let out = render(&scene, &camera, &settings);
            let mut run = measure(SKY_RUN, describe(&settings), &out, &reference);
            (run.indirect, run.bias, run.blurred) = (f64::NAN, f64::NAN, f64::NAN);
            (run.worst, run.reference_spikes) = (f64::NAN, f64::NAN);
            keep_if_best(run.full, &out.image);
            print_run(&run);
            runs.push(run);
        }
    }

    let mut extra = String::new();
    let baseline = options
        .study
        .as_ref()
        .map_or_else(|| study_baseline(options.quick), settings_for);
    if options.ablations {
        ablations(&scene, &camera, &reference, baseline, &mut runs, &mut extra);
    }
    let hessian_line = if options.hessian {
        hessian_against_split_sphere(&scene, &camera, &reference, baseline, &mut runs)
    } else {
        String::from(
            "hessian/split-sphere rmse ratio at equal records: not measured (--no-hessian)",
        )
    };

    // The table, the CSV and the plot.
    let mut table = String::new();
    let _ = writeln!(
        table,
        "\n| method | settings | wall s | records | rel. RMSE indirect | rel. RMSE full | \
         bias indirect | worst 1 % share | of it, reference spikes | blurred indirect |"
    );
    let _ = writeln!(table, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &runs {
        let _ = writeln!(
            table,
            "| {} | {} | {:.2} | {} | {} | {:.3}% | {} | {} | {} | {} |",
            r.method,
            r.settings,
            r.seconds,
            r.records,
            percent(r.indirect, 3, false),
            100.0 * r.full,
            percent(r.bias, 2, true),
            percent(r.worst, 1, false),
            percent(r.reference_spikes, 0, false),
            percent(r.blurred, 3, false)
        );
    }
    if !relative_floors.is_empty() {
        let _ = writeln!(
            extra,
            "\nworst-1 % share of an error of the same relative size at every pixel, from \
             each cache run's image (its dynamic range alone / as independent Gaussian noise):"
        );
        for (name, range, gaussian) in &relative_floors {
            let _ = writeln!(
                extra,
                "  {name}: {:.1}% / {:.1}%",
                100.0 * range,
                100.0 * gaussian
            );
        }
    }
    if options.deep_check() {
        deep_check(
            options,
            &scene,
            &camera,
            &reference,
            &cache_indirect,
            &mut extra,
        );
    }
    print!("{table}{extra}");
    std::fs::create_dir_all(&options.out).map_err(|e| e.to_string())?;
    let stem = format!(
        "{}-{}x{}",
        scene
            .name
            .replace(|c: char| !c.is_ascii_alphanumeric(), "-"),
        width,
        height
    );
    let mut csv = String::from(
        "method,settings,wall_s,records,rel_rmse_indirect,rel_rmse_full,bias_indirect,\
         worst1_share_indirect,worst1_reference_spikes,blurred_rel_rmse_indirect\n",
    );
    for r in &runs {
        let _ = writeln!(
            csv,
            "{},{},{:.4},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            r.method,
            r.settings,
            r.seconds,
            r.records,
            r.indirect,
            r.full,
            r.bias,
            r.worst,
            r.reference_spikes,
            r.blurred
        );
    }
    let csv_path = options.out.join(format!("{stem}.csv"));
    std::fs::write(&csv_path, csv).map_err(|e| e.to_string())?;

    // Path tracing's (seconds, error) points for one error measure: the indirect or the full
    // image's.
    let path_curve = |error: fn(&Run) -> f64| -> Vec<(f64, f64)> {
        runs.iter()
            .filter(|r| r.method == "path")
            .map(|r| (r.seconds, error(r)))
            .collect()
    };
    let path_points = path_curve(|r| r.indirect);
    let c = fit_inverse_sqrt(&path_points);
    let main_cache: Vec<&Run> = runs.iter().filter(|r| r.method == "ic").collect();
    // The whole image: every cache run, the sky's ones too.
    let whole_image_cache: Vec<&Run> = runs
        .iter()
        .filter(|r| r.method == "ic" || r.method == SKY_RUN)
        .collect();
    let best = most_accurate(&main_cache, |r| r.indirect)?;
    let path_time = (c / best.indirect).powi(2);
    let speedup = path_time / best.seconds;
    // The whole image: the cache run with the lowest full-image error, path tracing's own fit.
    let path_full = path_curve(|r| r.full);
    let c_full = fit_inverse_sqrt(&path_full);
    let best_full = most_accurate(&whole_image_cache, |r| r.full)?;
    let path_time_full = (c_full / best_full.full).powi(2);
    let speedup_full = path_time_full / best_full.seconds;
    let check = |points: &[(f64, f64)], error: f64, fit_time: f64, seconds: f64| {
        interpolated_time(points, error).map_or_else(
            || "log-log interpolation: not enough points".to_owned(),
            |(t, extrapolated)| {
                format!(
                    "log-log {}: {t:.1} s, {:.1}x (fit/interpolation time {:.2})",
                    if extrapolated {
                        "extrapolation beyond the measured points"
                    } else {
                        "interpolation"
                    },
                    t / seconds,
                    fit_time / t
                )
            },
        )
    };
    let check_indirect = check(&path_points, best.indirect, path_time, best.seconds);
    let check_full = check(
        &path_full,
        best_full.full,
        path_time_full,
        best_full.seconds,
    );
    // The bias line: the main cache run whose bias is largest in magnitude.
    let worst_bias = main_cache
        .iter()
        .map(|r| r.bias)
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(0.0);

    let fit: Vec<(f64, f64)> = {
        let t0 = runs.iter().map(|r| r.seconds).fold(f64::MAX, f64::min) / 2.0;
        let t1 = path_time.max(runs.iter().map(|r| r.seconds).fold(0.0, f64::max)) * 2.0;
        (0..=32)
            .map(|i| {
                let t = t0 * (t1 / t0).powf(f64::from(i) / 32.0);
                (t, c / t.sqrt())
            })
            .collect()
    };
    let sky_runs: Vec<(f64, f64)> = runs
        .iter()
        .filter(|r| r.method == SKY_RUN)
        .map(|r| (r.seconds, r.full))
        .collect();
    let mut series = vec![
        plot::Series {
            label: "path tracing: c/√t fit",
            points: fit.clone(),
            color: plotters::style::RGBColor(150, 150, 150),
            line: true,
        },
        plot::Series {
            label: "path tracing (full image): c/√t fit",
            points: fit
                .iter()
                .map(|&(t, e)| (t, e * c_full / c.max(1e-30)))
                .collect(),
            color: plotters::style::RGBColor(200, 200, 200),
            line: true,
        },
        plot::Series {
            label: "path tracing (indirect)",
            points: path_points.clone(),
            color: plotters::style::RGBColor(30, 90, 200),
            line: false,
        },
        plot::Series {
            label: "path tracing (full image)",
            points: path_full.clone(),
            color: plotters::style::RGBColor(120, 170, 230),
            line: false,
        },
        plot::Series {
            label: "irradiance cache (indirect)",
            points: main_cache.iter().map(|r| (r.seconds, r.indirect)).collect(),
            color: plotters::style::RGBColor(220, 60, 30),
            line: false,
        },
        plot::Series {
            label: "irradiance cache (full image)",
            points: main_cache.iter().map(|r| (r.seconds, r.full)).collect(),
            color: plotters::style::RGBColor(240, 170, 40),
            line: false,
        },
    ];
    if !sky_runs.is_empty() {
        series.push(plot::Series {
            label: "irradiance cache, sky in the records (full image)",
            points: sky_runs,
            color: plotters::style::RGBColor(40, 160, 90),
            line: false,
        });
    }
    let plot_path = options.out.join(format!("{stem}.png"));
    if let Some((_, out)) = &best_output {
        let error_path = options.out.join(format!("{stem}-error.png"));
        metrics::error_image(&out.indirect, &reference.indirect)
            .to_srgb8(0.0)
            .write_png(&error_path)
            .map_err(|e| e.to_string())?;
        println!(
            "wrote {} (indirect error of the best cache run)",
            error_path.display()
        );
        if dump {
            // Raw little-endian f32 RGB of the best run's and the reference's images.
            for (name, image) in [
                ("best-indirect", &out.indirect),
                ("reference-indirect", &reference.indirect),
                (
                    "best-full",
                    &best_full_image.as_ref().expect("a cache run").1,
                ),
                ("reference-full", &reference.full),
            ] {
                let mut bytes = Vec::new();
                for y in 0..image.height {
                    for x in 0..image.width {
                        for c in image.get(x, y).to_array() {
                            bytes.extend_from_slice(&c.to_le_bytes());
                        }
                    }
                }
                let path = options.out.join(format!("{stem}-{name}.f32"));
                std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
            }
        }
    }
    let title = format!("{}: run time against error ({width}x{height})", scene.name);
    if let Err(e) = plot::time_vs_error(&plot_path, &title, &series) {
        eprintln!("warning: no plot: {e}");
    }
    println!("\nwrote {} and {}", csv_path.display(), plot_path.display());
    println!(
        "path tracing fit: rel. RMSE indirect = {c:.4}/√t; the best cache run ({}, {:.3}%) \
         takes {:.2} s, path tracing would take {:.1} s",
        best.settings,
        100.0 * best.indirect,
        best.seconds,
        path_time
    );
    println!("  check, indirect: {check_indirect}");
    println!(
        "path tracing fit, full image: rel. RMSE full = {c_full:.4}/√t; the cache run with the \
         lowest full-image error ({}, {:.3}%) takes {:.2} s, path tracing would take {:.1} s",
        best_full.settings,
        100.0 * best_full.full,
        best_full.seconds,
        path_time_full
    );
    println!("  check, full image: {check_full}");
    println!(
        "bias (mean indirect / reference - 1) of the cache runs: {}",
        main_cache
            .iter()
            .map(|r| format!("{:+.2}%", 100.0 * r.bias))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!("{hessian_line}");
    println!("equal-error speedup vs path tracing: {speedup:.1}x");
    println!("whole-image equal-error speedup vs path tracing: {speedup_full:.1}x");
    println!("{} bias: {:.2}%", scene.name, 100.0 * worst_bias);
    println!(
        "{} equal-error speedup vs path tracing: {speedup:.1}x",
        scene.name
    );
    Ok(())
}

/// Draws averaged for [`power_noise_share`].
const NOISE_SHARE_DRAWS: u32 = 8;

/// Each render's default candidate share of pixels for the deep reference
/// (`--deep-candidates`): its worst by the raw squared difference to the full reference.
const DEEP_CANDIDATES: f64 = 0.04;

/// The worst-1 % share against deep references (`--deep-spp`, `--deep-stratified`).
/// Where the full reference's own noise rivals a render's error, its fireflies rule the raw
/// ranking (Veach Ajar); the pixels that could be a render's worst, the top share
/// (`--deep-candidates`, default [`DEEP_CANDIDATES`]) of each run by the raw ranking, are
/// rendered again, by path tracing at `deep_spp` and/or by stratified hemisphere sampling
/// ([`reference::DeepKind`]), and the share is measured with them
/// ([`metrics::deep_worst_percent_share`]). With both, the two
/// are checked against each other, and the pixels the stratified one ranks worst are also
/// summed by the path-traced one: unbiased for them, a lower estimate of the share. The
/// share is also given with half the candidates: if the two agree, the candidates did not
/// cut the worst 1 % short.
fn deep_check(
    options: &Options,
    scene: &Scene,
    camera: &Camera,
    reference: &Reference,
    renders: &[(String, tracer::image::Image)],
    out: &mut String,
) {
    use reference::DeepKind;
    let images: Vec<&tracer::image::Image> = renders.iter().map(|(_, image)| image).collect();
    let share = options.deep_candidates;
    let mut candidates = metrics::deep_candidates(&images, &reference.indirect, share);
    if let Some([x0, y0, x1, y1]) = options.deep_window {
        let w = camera.width;
        candidates.extend(
            (y0..y1.min(camera.height))
                .flat_map(|y| (x0..x1.min(w)).map(move |x| (y * w + x) as usize)),
        );
        candidates.sort_unstable();
        candidates.dedup();
    }
    let half_pixels = metrics::deep_candidates(&images, &reference.indirect, share / 2.0);
    let mut kinds = Vec::new();
    if options.deep_spp > 0 {
        kinds.push(DeepKind::Path {
            spp: options.deep_spp,
        });
    }
    if let Some([polar, azimuthal]) = options.deep_stratified {
        kinds.push(DeepKind::Stratified { polar, azimuthal });
    }
    let deep: Vec<metrics::DeepReference> = kinds
        .iter()
        .map(|&kind| reference::deep(&options.out, scene, camera, &candidates, kind))
        .collect();
    let mean = reference.indirect.mean().max(1e-30);
    // Relative noise over the candidates: √(Σ Var / 3n) / mean of the reference.
    let noise = |variance: &mut dyn Iterator<Item = f64>| {
        (variance.sum::<f64>() / (3.0 * candidates.len().max(1) as f64)).sqrt() / mean
    };
    let _ = writeln!(
        out,
        "\ndeep check: {} candidate pixels (the worst {:.0} % of each cache run against the \
         reference; {} with {:.0} %); the reference's noise there {:.2}%",
        candidates.len(),
        100.0 * share,
        half_pixels.len(),
        50.0 * share,
        100.0
            * noise(
                &mut candidates
                    .iter()
                    .map(|&p| reference.indirect_variance[3 * p..3 * p + 3].iter().sum())
            ),
    );
    for d in &deep {
        let _ = writeln!(
            out,
            "  {}: noise {:.2}%, {:.0} s for the pixels not cached",
            d.kind,
            100.0 * noise(&mut d.variance.iter().copied()),
            d.seconds
        );
    }
    if let [path, stratified] = deep.as_slice() {
        let (ratio, chi2) = metrics::deep_agreement(stratified, path);
        let _ = writeln!(
            out,
            "  stratified / path-traced mean {ratio:.4}; mean squared difference over their \
             variances {chi2:.2} (1 if they differ by their noise alone)"
        );
    }
    let mut header = String::from("\n| method | settings |");
    for d in &deep {
        let _ = write!(
            header,
            " worst 1 %, {} | with half the candidates |",
            d.kind
        );
    }
    if deep.len() == 2 {
        header.push_str(" picked by the stratified, summed by the path-traced |");
    }
    header.push_str(" raw |");
    let columns = header.matches('|').count() - 1;
    let _ = writeln!(out, "{header}\n|---|---|{}", "---:|".repeat(columns - 2));
    let halves: Vec<metrics::DeepReference> =
        deep.iter().map(|d| d.restricted_to(&half_pixels)).collect();
    for (settings, image) in renders {
        let mut row = format!("| ic | {settings} |");
        for (d, h) in deep.iter().zip(&halves) {
            let share = |d| metrics::deep_worst_percent_share(image, reference, d, d);
            let _ = write!(
                row,
                " {:.1}% | {:.1}% |",
                100.0 * share(d),
                100.0 * share(h)
            );
        }
        if let [path, stratified] = deep.as_slice() {
            let cross = metrics::deep_worst_percent_share(image, reference, stratified, path);
            let _ = write!(row, " {:.1}% |", 100.0 * cross);
        }
        let raw = worst_percent_share(image, &reference.indirect);
        let _ = writeln!(out, "{row} {:.1}% |", 100.0 * raw);
    }
}

fn print_run(r: &Run) {
    println!(
        "  {:5} {:28} {:8.2} s {:7} records  indirect {:>8}  full {:7.3}%  bias {:>6}  \
         worst 1% {:>6} (ref. spikes {:>4})  blurred {:>7}",
        r.method,
        r.settings,
        r.seconds,
        r.records,
        percent(r.indirect, 3, false),
        100.0 * r.full,
        percent(r.bias, 2, true),
        percent(r.worst, 1, false),
        percent(r.reference_spikes, 0, false),
        percent(r.blurred, 3, false)
    );
}

/// `x` as a percentage with `decimals` (and a sign if `signed`); "–" for a figure a run does
/// not have (NaN: the indirect columns of a [`SKY_RUN`]).
fn percent(x: f64, decimals: usize, signed: bool) -> String {
    match (x.is_nan(), signed) {
        (true, _) => "–".to_owned(),
        (false, true) => format!("{:+.decimals$}%", 100.0 * x),
        (false, false) => format!("{:.decimals$}%", 100.0 * x),
    }
}

/// The heuristics of the class switched one at a time from `base`, at its record count; and
/// the record counts of the three first-pass orders at equal a.
fn ablations(
    scene: &Scene,
    camera: &Camera,
    reference: &Reference,
    base: RenderSettings,
    runs: &mut Vec<Run>,
    extra: &mut String,
) {
    let base_out = render(scene, camera, &base);
    let target = base_out.records.len();
    let mut rows = vec![(
        "defaults",
        measure("ablation", describe(&base), &base_out, reference),
    )];
    let variants: Vec<Variant> = vec![
        (
            "neighbor clamping off",
            Box::new(|s| s.cache.spacing.neighbor_clamping = false),
        ),
        (
            "gradients off",
            Box::new(|s| s.cache.gradients = GradientTerms::NONE),
        ),
        (
            "gradient limit off",
            Box::new(|s| s.cache.spacing.gradient_limit = false),
        ),
        (
            "weight: Ward",
            Box::new(|s| s.cache.weighting = Weighting::Ward(Ward)),
        ),
        (
            "weight: hat product",
            Box::new(|s| s.cache.weighting = Weighting::HatProduct(HatProduct::default())),
        ),
        (
            "world-space spacing",
            Box::new(|s| s.cache.spacing.limits = SpacingLimits::WORLD_DEFAULT),
        ),
        (
            "minimum distance",
            Box::new(|s| s.cache.spacing.distance = DistanceMeasure::Minimum),
        ),
        (
            "second pass × 1.0",
            Box::new(|s| s.cache.second_pass_multiplier = 1.0),
        ),
        (
            "second pass × 1.8",
            Box::new(|s| s.cache.second_pass_multiplier = 1.8),
        ),
        ("one pass (scanline)", Box::new(|s| s.cache.passes = 1)),
    ];
    for (name, change) in variants {
        let mut settings = base;
        change(&mut settings);
        let (settings, out) = at_record_count(scene, camera, settings, target);
        rows.push((
            name,
            measure("ablation", describe(&settings), &out, reference),
        ));
        let r = &rows.last().unwrap().1;
        println!(
            "  ablation {name:24} {:6} records {:7.3}%",
            r.records,
            100.0 * r.indirect
        );
    }
    let _ = writeln!(
        extra,
        "\nAblations at equal record count (target {target}; a adjusted per row):\n"
    );
    let _ = writeln!(
        extra,
        "| variant | a | records | wall s | rel. RMSE indirect | rel. RMSE full |"
    );
    let _ = writeln!(extra, "|---|---:|---:|---:|---:|---:|");
    for (name, r) in &rows {
        let a = r.settings.split_whitespace().next().unwrap_or("");
        let _ = writeln!(
            extra,
            "| {name} | {} | {} | {:.2} | {:.3}% | {:.3}% |",
            a.trim_start_matches("a="),
            r.records,
            r.seconds,
            100.0 * r.indirect,
            100.0 * r.full
        );
    }
    runs.extend(rows.into_iter().map(|(name, mut r)| {
        r.settings = format!("{name}: {}", r.settings);
        r
    }));

    let _ = writeln!(
        extra,
        "\nFirst-pass orders at equal a = {} (waves of 256):\n",
        base.cache.accuracy
    );
    let _ = writeln!(
        extra,
        "| order | records | samples taken | wall s | rel. RMSE indirect |"
    );
    let _ = writeln!(extra, "|---|---:|---:|---:|---:|");
    for (name, order) in [
        ("scanline", PixelOrder::Scanline),
        ("hierarchical", PixelOrder::Hierarchical),
        ("best candidate", PixelOrder::BestCandidate),
    ] {
        let mut settings = base;
        settings.cache.first_pass_order = order;
        settings.cache.wave_size = Some(256);
        let out = render(scene, camera, &settings);
        let samples = out.first_pass_stats.map_or(0, |s| s.misses);
        let r = measure("order", name.into(), &out, reference);
        let _ = writeln!(
            extra,
            "| {name} | {} | {samples} | {:.2} | {:.3}% |",
            r.records,
            r.seconds,
            100.0 * r.indirect
        );
    }
}

/// Hessian-based error control against the split sphere at equal record counts, both with
/// the `split` settings otherwise. Returns the harness line.
fn hessian_against_split_sphere(
    scene: &Scene,
    camera: &Camera,
    reference: &Reference,
    split: RenderSettings,
    runs: &mut Vec<Run>,
) -> String {
    let split_out = render(scene, camera, &split);
    let split_run = measure("split-sphere", describe(&split), &split_out, reference);
    let mut hessian = split;
    hessian.cache.spacing.error_control = ErrorControl::Hessian;
    let (hessian, hessian_out) = at_record_count(scene, camera, hessian, split_out.records.len());
    let hessian_run = measure("hessian", describe(&hessian), &hessian_out, reference);
    print_run(&split_run);
    print_run(&hessian_run);
    let ratio = hessian_run.indirect / split_run.indirect.max(1e-12);
    runs.push(split_run);
    runs.push(hessian_run);
    format!("hessian/split-sphere rmse ratio at equal records: {ratio:.3}")
}
