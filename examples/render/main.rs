//! An example renderer: a CPU ray tracer with an irradiance cache.
//!
//! ```text
//! cargo run --release --example render                      # Cornell box, ic, 256×256 → out/
//! # A path-traced reference through the pixel centres (the footprint of a 1-spp ic
//! # render), then the relative RMSE of ic against it:
//! cargo run --release --example render -- --integrator path --spp 2048 --jitter off --out out-ref
//! cargo run --release --example render -- --reference out-ref
//! cargo run --release --example render -- --scene glossy --passes 1 --weight ward
//! cargo run --release --example render -- --scene atrium --export-obj atrium.obj
//! cargo run --release --example render -- --scene veach-ajar --width 320   # 320×180
//! cargo run --release --example render -- --scene my-scene.xml             # Mitsuba 0.5 XML
//! ```
//!
//! Writes `render.exr`/`.png` (final image), `indirect.exr`/`.png` (indirect light only)
//! and, with the cache, `records.png` (records over the image, coloured by R') and
//! `first-pass.png` (pixels whose query created a record), plus `stats.txt`.

mod tracer;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use irradiance_cache::config::{
    BrightnessSpacing, DistanceMeasure, ErrorControl, HatProduct, ReferenceIrradiance,
    SpacingLimits, TabellionLamorlette, Ward, Weighting,
};
use irradiance_cache::glam::Vec3;
use irradiance_cache::passes::PixelOrder;
use irradiance_cache::persist;
use irradiance_cache::record::GradientTerms;
use irradiance_cache::{CacheConfig, CacheStats};

use tracer::camera::{Camera, CameraPose};
use tracer::image::{Image, pixels_overlay, radius_range, ramp_legend, records_overlay};
use tracer::light::LightSelection;
use tracer::mitsuba::{Conductors, load_mitsuba};
use tracer::obj::{export_obj, load_obj};
use tracer::procedural::{SCENE_NAMES, procedural_scene};
use tracer::render::{
    IntegratorKind, Progress, RenderOutput, RenderSettings, SecondPass, build_cache,
    cache_fingerprint, render_with_cache,
};
use tracer::scene::{Scene, SceneData};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum IntegratorArg {
    /// Brute-force path tracing with next-event estimation (the reference).
    Path,
    /// Irradiance caching for the indirect diffuse term.
    Ic,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Switch {
    On,
    Off,
}

impl Switch {
    fn on(self) -> bool {
        self == Self::On
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum WeightArg {
    /// Ward et al. 1988 (1/ε).
    Ward,
    /// Tabellion & Lamorlette 2004 (bounded).
    Tl,
    /// Product of hat functions (Radiance-style).
    Hat,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum SpacingArg {
    /// Rmin/Rmax as fractions of the scene size.
    World,
    /// Rmin/Rmax as footprints in projected pixels.
    Pixels,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum GradientsArg {
    None,
    Rot,
    Trans,
    Both,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ErrorControlArg {
    /// The split-sphere heuristics of the class (R from ray lengths).
    Split,
    /// Hessian-based error control with elliptical records (Schwarzhaupt et al. 2012).
    Hessian,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum DistanceArg {
    /// Harmonic mean of the ray lengths.
    Mean,
    /// Minimum ray length.
    Min,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum FirstPassArg {
    Scanline,
    Hierarchical,
    Best,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum SecondPassArg {
    /// Misses are sampled but not stored (deterministic; each miss is a full-cost sample
    /// thrown away).
    ReadOnly,
    /// Misses are inserted.
    Insert,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum LightSelectionArg {
    Area,
    Power,
}

fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>().map_err(|e| format!("'{c}': {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("expected x,y,z, got '{s}'")),
    }
}

/// Renders a scene with an irradiance cache (or a path tracer for reference).
#[derive(Debug, Parser)]
#[command(name = "render", version)]
struct Args {
    /// A named scene (cornell, thin, cracks, corner, glossy, motion, atrium, veach-ajar,
    /// veach-ajar-glossy, courtyard), or a path to an OBJ file or a Mitsuba 0.5 XML scene.
    #[arg(long, default_value = "cornell")]
    scene: String,
    /// Write the scene as OBJ + MTL to this path and exit.
    #[arg(long, value_name = "PATH")]
    export_obj: Option<PathBuf>,
    /// Image width [default: 256].
    #[arg(long)]
    width: Option<u32>,
    /// Image height [default: 256, or the width at the aspect ratio of the scene's film].
    #[arg(long)]
    height: Option<u32>,
    /// Samples per pixel [default: 1 for ic (or the scene's suggestion), 64 for path].
    #[arg(long)]
    spp: Option<u32>,
    #[arg(long, value_enum, default_value_t = IntegratorArg::Ic)]
    integrator: IntegratorArg,
    /// Jitter camera samples over the pixel; off sends them all through the pixel centre,
    /// as a 1-spp render does [default: on when spp > 1].
    #[arg(long, value_enum)]
    jitter: Option<Switch>,
    /// Maximum number of reflections along a path.
    #[arg(long, default_value_t = 16)]
    max_depth: u32,
    /// Light (NEE) samples per pixel at the primary hit [default: 64 for ic, 1 per sample
    /// for path].
    #[arg(long)]
    light_samples: Option<u32>,
    /// ic: from 128 light samples up, a pilot of a quarter of them sets how many more a
    /// pixel takes (penumbrae more, lit walls fewer); off: the same count everywhere.
    #[arg(long, value_enum, default_value_t = Switch::On)]
    adaptive_light_samples: Switch,
    /// Glossy paths per pixel at the primary hit, ic only [default: 64].
    #[arg(long)]
    glossy_samples: Option<u32>,
    /// Shade the hits of record rays diffuse only [default: on when the scene has glossy
    /// materials].
    #[arg(long, value_enum)]
    diffuse_only_records: Option<Switch>,
    /// Records carry the sky's dome: the primary hit's diffuse lobe then samples only the
    /// emitters and the sun [default: on when the scene has a sky].
    #[arg(long, value_enum)]
    sky_in_cache: Option<Switch>,
    /// How next-event estimation picks an emissive triangle.
    #[arg(long, value_enum, default_value_t = LightSelectionArg::Power)]
    light_selection: LightSelectionArg,
    /// Camera position x,y,z [default: the scene's camera, or framed from its bounds].
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    eye: Option<Vec3>,
    /// Point the camera looks at, x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    target: Option<Vec3>,
    /// Camera up vector, x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    up: Option<Vec3>,
    /// Vertical field of view, degrees.
    #[arg(long)]
    fov: Option<f32>,

    /// Cache accuracy a [default: the library's, 0.2].
    #[arg(long)]
    accuracy: Option<f32>,
    /// Weight function [default: tl].
    #[arg(long, value_enum)]
    weight: Option<WeightArg>,
    /// Space of the spacing limits [default: pixels].
    #[arg(long, value_enum)]
    spacing: Option<SpacingArg>,
    /// Rmin: fraction of the scene size (world) or projected pixels (pixels; the footprint
    /// a·Rmin is a times that) [default: 0.005 / 7.5; 3 pixels when the records carry the
    /// sky].
    #[arg(long)]
    rmin: Option<f32>,
    /// Rmax: fraction of the scene size (world) or projected pixels (pixels)
    /// [default: 0.32 / 50].
    #[arg(long)]
    rmax: Option<f32>,
    #[arg(long, value_enum)]
    neighbor_clamping: Option<Switch>,
    /// The gradient limit R ≤ E/‖∇t E‖.
    #[arg(long, value_enum)]
    gradient_limit: Option<Switch>,
    /// Gradients used by extrapolation [default: both].
    #[arg(long, value_enum)]
    gradients: Option<GradientsArg>,
    /// Ray length that sets R [default: mean].
    #[arg(long, value_enum)]
    distance: Option<DistanceArg>,
    /// Error control that sizes records [default: split].
    #[arg(long, value_enum)]
    error_control: Option<ErrorControlArg>,
    /// Light samples at the hit of each hemisphere ray of a record [default: 1].
    #[arg(long)]
    record_light_samples: Option<u32>,
    /// Shade record rays' hits with a secondary cache instead of continuing them as paths
    /// (Radiance's ambient bounces) [default: off].
    #[arg(long, value_enum)]
    secondary: Option<Switch>,
    /// Accuracy a of the secondary cache [default: 0.3].
    #[arg(long)]
    secondary_accuracy: Option<f32>,
    /// Pixel order of the first pass.
    #[arg(long, value_enum, default_value_t = FirstPassArg::Best)]
    first_pass: FirstPassArg,
    /// 2: a first pass fills the cache, then the image; 1: one scanline pass.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=2))]
    passes: u32,
    /// What the second pass does with misses.
    #[arg(long, value_enum, default_value_t = SecondPassArg::Insert)]
    second_pass: SecondPassArg,
    /// Multiplier on a in the second pass [default: the library's, 1.5].
    #[arg(long)]
    second_pass_multiplier: Option<f32>,
    /// The contrast rule's threshold t: a pixel whose records disagree by more than 1 + t
    /// gets its own record (try 0.5, for low-noise records) [default: off]; 0 turns it off.
    #[arg(long)]
    contrast: Option<f32>,
    /// Brightness spacing: first-pass records closer where the irradiance is above a
    /// reference, `mean` (the records' mean irradiance), a number (a fixed reference
    /// irradiance) or `off` [default: off].
    #[arg(long)]
    brightness_spacing: Option<String>,
    /// Polar cells M of the hemisphere sampler [default: 16].
    #[arg(long)]
    polar: Option<u32>,
    /// Azimuthal cells N of the hemisphere sampler [default: 50].
    #[arg(long)]
    azimuthal: Option<u32>,
    /// Pixels per wave of fill_wave [default: 256 for the best-candidate first pass, 32 for
    /// the scanline and hierarchical orders (whose consecutive pixels are neighbours, so a
    /// wave samples misses its own earlier records then cover), 1 in one-pass mode].
    #[arg(long)]
    wave_size: Option<usize>,

    /// Worker threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Camera samples at edge pixels (outlines of emitters and objects), as a multiple of
    /// --spp, when the samples are jittered; 1 turns it off.
    #[arg(long, default_value_t = 4)]
    edge_spp: u32,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Exposure of the PNGs, in stops.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    exposure: f32,
    /// A directory with a reference render (render.exr, indirect.exr) to compare against;
    /// two directories (comma-separated) of independent renders are averaged and their own
    /// noise, RMSE(A, B)/2, is subtracted from the errors.
    #[arg(long, value_name = "DIR[,DIR]", value_delimiter = ',')]
    reference: Vec<PathBuf>,
    /// Start from the records of this cache file (ic only; a missing file starts empty, a
    /// file made with other parameters is refused).
    #[arg(long, value_name = "FILE")]
    cache_in: Option<PathBuf>,
    /// Save the cache to this file after rendering (atomically; may equal --cache-in, so a
    /// fly-through extends one cache frame by frame).
    #[arg(long, value_name = "FILE")]
    cache_out: Option<PathBuf>,
    /// Use the --cache-in records as they are: no first pass, nothing inserted.
    #[arg(long)]
    cache_readonly: bool,
}

/// Progress bars on stderr (indicatif hides them when stderr is not a terminal).
struct Bars {
    bar: Mutex<Option<ProgressBar>>,
}

impl Progress for Bars {
    fn begin(&self, pass: &str, total: u64) {
        let style = ProgressStyle::with_template(
            "{prefix:>10} {wide_bar} {pos}/{len} px [{elapsed_precise}, eta {eta}]",
        )
        .expect("valid template");
        let bar = ProgressBar::new(total).with_style(style);
        bar.set_prefix(pass.to_owned());
        *self.bar.lock().expect("progress lock") = Some(bar);
    }

    fn advance(&self, n: u64) {
        if let Some(bar) = self.bar.lock().expect("progress lock").as_ref() {
            bar.inc(n);
        }
    }

    fn end(&self) {
        if let Some(bar) = self.bar.lock().expect("progress lock").take() {
            bar.finish_and_clear();
        }
    }
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn load_scene(name: &str) -> Result<SceneData, String> {
    if let Some(scene) = procedural_scene(name) {
        return scene;
    }
    let path = Path::new(name);
    if !path.is_file() {
        return Err(format!(
            "unknown scene '{name}': neither one of {} nor an OBJ or Mitsuba XML file",
            SCENE_NAMES.join(", ")
        ));
    }
    let (data, warnings) = if path.extension().is_some_and(|e| e == "xml") {
        load_mitsuba(path, Conductors::Diffuse)?
    } else {
        load_obj(path)?
    };
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(data)
}

fn settings_from(args: &Args, scene: &Scene) -> Result<RenderSettings, String> {
    let integrator = match args.integrator {
        IntegratorArg::Path => IntegratorKind::Path,
        IntegratorArg::Ic => IntegratorKind::IrradianceCache,
    };
    let mut s = RenderSettings::new(integrator);
    if integrator == IntegratorKind::IrradianceCache
        && let Some(spp) = scene.suggested_spp
    {
        s.spp = spp;
    }
    s.spp = args.spp.unwrap_or(s.spp).max(1);
    s.jitter = args.jitter.map(Switch::on);
    s.max_depth = args.max_depth;
    s.seed = args.seed;
    s.edge_spp_factor = args.edge_spp.max(1);
    if let Some(n) = args.light_samples {
        s.light_samples = n;
    }
    s.adaptive_light_samples = args.adaptive_light_samples.on();
    if let Some(n) = args.glossy_samples {
        s.glossy_samples = n;
    }
    s.diffuse_only_records = args.diffuse_only_records.map(Switch::on);
    s.sky_in_cache = args.sky_in_cache.map(Switch::on);

    let c = &mut s.cache;
    if let Some(a) = args.accuracy {
        c.accuracy = a;
    }
    if let Some(m) = args.second_pass_multiplier {
        c.second_pass_multiplier = m;
    }
    if let Some(t) = args.contrast {
        c.contrast_threshold = (t != 0.0).then_some(t);
    }
    if let Some(b) = &args.brightness_spacing {
        c.brightness_spacing = match b.as_str() {
            "off" => None,
            "mean" => Some(BrightnessSpacing::default()),
            e => Some(BrightnessSpacing {
                reference: ReferenceIrradiance::Fixed(e.parse().map_err(|_| {
                    format!("--brightness-spacing takes mean, off or a number, got '{e}'")
                })?),
                ..BrightnessSpacing::default()
            }),
        };
    }
    if let Some(w) = args.weight {
        c.weighting = match w {
            WeightArg::Ward => Weighting::Ward(Ward),
            WeightArg::Tl => Weighting::TabellionLamorlette(TabellionLamorlette::default()),
            WeightArg::Hat => Weighting::HatProduct(HatProduct::default()),
        };
    }
    let pixels = match args.spacing {
        Some(kind) => kind == SpacingArg::Pixels,
        None => matches!(c.spacing.limits, SpacingLimits::Pixels { .. }),
    };
    if args.spacing.is_some() || args.rmin.is_some() || args.rmax.is_some() {
        let base = match (pixels, c.spacing.limits) {
            (true, l @ SpacingLimits::Pixels { .. }) | (false, l @ SpacingLimits::World { .. }) => {
                l
            }
            (true, _) => SpacingLimits::PIXELS_DEFAULT,
            (false, _) => SpacingLimits::WORLD_DEFAULT,
        };
        let (SpacingLimits::Pixels { min, max } | SpacingLimits::World { min, max }) = base;
        let (min, max) = (args.rmin.unwrap_or(min), args.rmax.unwrap_or(max));
        if args.rmin.is_some() {
            // An explicit Rmin holds with the sky in the records too.
            c.sky_min_pixels = None;
        }
        c.spacing.limits = if pixels {
            SpacingLimits::Pixels { min, max }
        } else {
            SpacingLimits::World { min, max }
        };
    }
    if let Some(on) = args.neighbor_clamping {
        c.spacing.neighbor_clamping = on.on();
    }
    if let Some(on) = args.gradient_limit {
        c.spacing.gradient_limit = on.on();
    }
    if let Some(d) = args.distance {
        c.spacing.distance = match d {
            DistanceArg::Mean => DistanceMeasure::HarmonicMean,
            DistanceArg::Min => DistanceMeasure::Minimum,
        };
    }
    if let Some(e) = args.error_control {
        c.spacing.error_control = match e {
            ErrorControlArg::Split => ErrorControl::SplitSphere,
            ErrorControlArg::Hessian => ErrorControl::Hessian,
        };
    }
    if let Some(n) = args.record_light_samples {
        c.record_light_samples = n.max(1);
    }
    if args.secondary.is_some_and(|s| s.on()) || args.secondary_accuracy.is_some() {
        let mut s = tracer::render::SecondarySettings::default();
        if let Some(a) = args.secondary_accuracy {
            s.accuracy = a;
        }
        c.secondary = Some(s);
    }
    if args.secondary.is_some_and(|s| !s.on()) {
        c.secondary = None;
    }
    if let Some(g) = args.gradients {
        c.gradients = GradientTerms {
            rotational: matches!(g, GradientsArg::Rot | GradientsArg::Both),
            translational: matches!(g, GradientsArg::Trans | GradientsArg::Both),
        };
    }
    c.first_pass_order = match args.first_pass {
        FirstPassArg::Scanline => PixelOrder::Scanline,
        FirstPassArg::Hierarchical => PixelOrder::Hierarchical,
        FirstPassArg::Best => PixelOrder::BestCandidate,
    };
    c.passes = args.passes;
    c.second_pass = match args.second_pass {
        SecondPassArg::ReadOnly => SecondPass::ReadOnly,
        SecondPassArg::Insert => SecondPass::Insert,
    };
    if let Some(m) = args.polar {
        c.polar_cells = m;
    }
    if let Some(n) = args.azimuthal {
        c.azimuthal_cells = n;
    }
    c.wave_size = args.wave_size;
    c.readonly = args.cache_readonly;
    if args.cache_readonly && (args.cache_in.is_none() || args.cache_out.is_some()) {
        return Err("--cache-readonly needs --cache-in and excludes --cache-out".into());
    }
    if c.polar_cells < 2 || c.azimuthal_cells < 3 {
        return Err("the hemisphere needs at least 2 × 3 cells (--polar, --azimuthal)".into());
    }
    CacheConfig {
        accuracy: c.accuracy,
        second_pass_multiplier: c.second_pass_multiplier,
        weighting: c.weighting,
        gradients: c.gradients,
        spacing: irradiance_cache::config::SpacingConfig {
            brightness: c.brightness_spacing,
            ..c.spacing
        },
        contrast_threshold: c.contrast_threshold,
    }
    .validate()
    .map_err(|e| format!("invalid cache configuration: {e}"))?;
    Ok(s)
}

/// The image size: the arguments, else 256 wide and as high as the scene's film aspect
/// ratio makes it (256 without one).
fn image_size(args: &Args, scene: &Scene) -> (u32, u32) {
    let aspect = scene
        .resolution
        .filter(|&(w, h)| w > 0 && h > 0)
        .map_or(1.0, |(w, h)| f64::from(h) / f64::from(w));
    match (args.width, args.height) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, ((f64::from(w) * aspect).round() as u32).max(1)),
        (None, Some(h)) => (((f64::from(h) / aspect).round() as u32).max(1), h),
        (None, None) => (256, ((256.0 * aspect).round() as u32).max(1)),
    }
}

fn camera_from(args: &Args, scene: &Scene) -> Camera {
    let fov = args
        .fov
        .or(scene.camera.map(|c| c.fov_degrees))
        .unwrap_or(50.0);
    let base = scene
        .camera
        .unwrap_or_else(|| CameraPose::framing(&scene.bounds, fov));
    let pose = CameraPose {
        eye: args.eye.unwrap_or(base.eye),
        target: args.target.unwrap_or(base.target),
        up: args.up.unwrap_or(base.up),
        fov_degrees: fov,
    };
    let (width, height) = image_size(args, scene);
    Camera::new(pose, width, height)
}

fn on_off(b: bool) -> &'static str {
    if b { "on" } else { "off" }
}

fn run(args: Args) -> Result<(), String> {
    if args.width == Some(0) || args.height == Some(0) {
        return Err("--width and --height must be positive".into());
    }
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| e.to_string())?;
    }
    let start = Instant::now();
    let data = load_scene(&args.scene)?;
    if let Some(path) = &args.export_obj {
        export_obj(&data, path).map_err(|e| format!("{}: {e}", path.display()))?;
        println!(
            "exported '{}' ({} triangles) to {} (+ .mtl)",
            data.name,
            data.triangles.len(),
            path.display()
        );
        return Ok(());
    }
    let selection = match args.light_selection {
        LightSelectionArg::Area => LightSelection::Area,
        LightSelectionArg::Power => LightSelection::Power,
    };
    let scene = Scene::build(data, selection);
    let setup = start.elapsed();
    let settings = settings_from(&args, &scene)?;
    let camera = camera_from(&args, &scene);
    let features = scene.features();

    let mut report = String::new();
    let _ = writeln!(
        report,
        "scene '{}': {} triangles, {} materials, {} emissive triangles{}{}; loaded and built in {:.2} s",
        scene.name,
        scene.triangle_count(),
        scene.materials.len(),
        scene.lights.triangles().len(),
        if features.sky { ", sky" } else { "" },
        if features.motion {
            ", moving object"
        } else {
            ""
        },
        setup.as_secs_f64()
    );
    let p = camera.pose;
    let _ = writeln!(
        report,
        "camera: eye {:?} target {:?} up {:?} fov {:.1}°; {}×{}, {} spp, {} threads",
        p.eye.to_array(),
        p.target.to_array(),
        p.up.to_array(),
        p.fov_degrees,
        camera.width,
        camera.height,
        settings.spp,
        rayon::current_num_threads()
    );
    print!("{report}");

    let ic = settings.integrator == IntegratorKind::IrradianceCache;
    let fingerprint = cache_fingerprint(&scene, &settings);
    let cache = if ic {
        let cache = build_cache(&scene, &settings);
        if let Some(path) = &args.cache_in {
            if path.exists() {
                let loaded = persist::load_into(&cache, path, fingerprint)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                // The pass statistics count the render's work, not the loading.
                cache.reset_stats();
                let _ = writeln!(
                    report,
                    "cache: loaded {} records from {}",
                    loaded.inserted,
                    path.display()
                );
            } else if args.cache_readonly {
                return Err(format!("{}: no such cache file", path.display()));
            } else {
                let _ = writeln!(
                    report,
                    "cache: {} does not exist yet, starting empty",
                    path.display()
                );
            }
            print!(
                "{}",
                report
                    .lines()
                    .last()
                    .map_or(String::new(), |l| format!("{l}\n"))
            );
        }
        Some(cache)
    } else {
        None
    };

    let (output, cache) = render_with_cache(
        &scene,
        &camera,
        &settings,
        &Bars {
            bar: Mutex::new(None),
        },
        cache,
    );
    if let (Some(path), Some(cache)) = (&args.cache_out, &cache) {
        persist::save(cache, path, fingerprint).map_err(|e| format!("{}: {e}", path.display()))?;
        let line = format!(
            "cache: saved {} records to {}\n",
            cache.len(),
            path.display()
        );
        print!("{line}");
        report.push_str(&line);
    }

    let summary = summarize(&settings, &output, &features);
    print!("{summary}");
    report.push_str(&summary);
    write_outputs(&args, &camera, &output, &mut report)?;
    std::fs::write(args.out.join("stats.txt"), &report)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    Ok(())
}

fn summarize(
    settings: &RenderSettings,
    output: &RenderOutput,
    scene: &tracer::scene::SceneFeatures,
) -> String {
    let mut s = String::new();
    let ic = settings.integrator == IntegratorKind::IrradianceCache;
    let c = &settings.cache;
    if ic {
        let f = &output.features;
        let _ = writeln!(
            s,
            "features: diffuse-only records {} (glossy materials: {}), sky in the cache {} \
             (sky: {}), reprojection {} (motion: {}), last-query reuse {} (spp {})",
            on_off(f.diffuse_only_records),
            if scene.glossy { "yes" } else { "no" },
            on_off(f.sky_in_cache),
            if scene.sky { "yes" } else { "no" },
            on_off(f.reprojection),
            if scene.motion { "yes" } else { "no" },
            on_off(f.query_reuse),
            settings.spp
        );
        let _ = writeln!(
            s,
            "cache: a = {}, second-pass × {}, contrast threshold {:?}, brightness spacing {:?}, \
             {:?}, \
             gradients rot {} trans {}, {:?} error control, {:?}, limits {:?}, \
             neighbor clamping {}, gradient limit {}, {}×{} cells, \
             {} light samples per record ray, {} pass(es), first pass {:?}, second pass {:?}, \
             waves of {}",
            c.accuracy,
            c.second_pass_multiplier,
            c.contrast_threshold,
            c.brightness_spacing,
            c.weighting,
            on_off(c.gradients.rotational),
            on_off(c.gradients.translational),
            c.spacing.error_control,
            c.spacing.distance,
            c.spacing.limits,
            on_off(c.spacing.neighbor_clamping),
            on_off(c.spacing.gradient_limit),
            c.polar_cells,
            c.azimuthal_cells,
            c.record_light_samples,
            c.passes,
            c.first_pass_order,
            c.second_pass,
            c.effective_wave_size()
        );
    }
    let t = &output.timings;
    let _ = writeln!(
        s,
        "time: overture {:.2} s, first pass {:.2} s, image pass {:.2} s, total {:.2} s",
        t.overture.as_secs_f64(),
        t.first_pass.as_secs_f64(),
        t.image_pass.as_secs_f64(),
        t.total().as_secs_f64()
    );
    let mut stats_line = |name: &str, st: &CacheStats| {
        let _ = writeln!(
            s,
            "{name}: {} lookups, {} hits ({:.1}%), {} misses, {} inserts, {} sampled only, \
             {} redundant samples, {} neighbor clamps, {} reclamps, {} rejected, {} sanitised, \
             {} contact resamples, {} contrast misses",
            st.lookups,
            st.hits,
            100.0 * st.hit_rate(),
            st.misses,
            st.inserts,
            st.sampled_not_inserted,
            st.redundant_samples,
            st.neighbor_clamps,
            st.reclamps,
            st.rejected_estimates,
            st.sanitised_estimates,
            st.contact_resamples,
            st.contrast_misses
        );
    };
    if let Some(st) = &output.first_pass_stats {
        stats_line("first pass", st);
    }
    if let Some(st) = &output.image_pass_stats {
        stats_line(
            if c.passes == 1 {
                "one pass"
            } else {
                "image pass"
            },
            st,
        );
    }
    if let Some(st) = &output.secondary_stats {
        let _ = writeln!(
            s,
            "secondary cache: {} records, {} lookups by record rays, {} hits ({:.1}%; misses \
             continue as paths)",
            output.secondary_records,
            st.lookups,
            st.hits,
            100.0 * st.hit_rate()
        );
    }
    if ic {
        let _ = writeln!(
            s,
            "records: {}{}",
            output.records.len(),
            radius_range(&output.records).map_or(String::new(), |(lo, hi)| format!(
                ", R' from {lo:.4} (blue) to {hi:.4} (red)"
            ))
        );
        if output.features.query_reuse {
            let (reused, computed) = output.reuse;
            let _ = writeln!(
                s,
                "last-query reuse: {reused} reused, {computed} computed ({:.1}% reused)",
                100.0 * reused as f64 / (reused + computed).max(1) as f64
            );
        }
        if output.cache_errors > 0 {
            let _ = writeln!(s, "cache errors: {}", output.cache_errors);
        }
    }
    let bad = output.image.non_finite_count();
    if bad > 0 {
        let _ = writeln!(s, "WARNING: {bad} non-finite pixels");
    }
    s
}

fn write_outputs(
    args: &Args,
    camera: &Camera,
    output: &RenderOutput,
    report: &mut String,
) -> Result<(), String> {
    let dir = &args.out;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let final_png = output.image.to_srgb8(args.exposure);
    output.image.write_exr(&dir.join("render.exr"))?;
    final_png.write_png(&dir.join("render.png"))?;
    output.indirect.write_exr(&dir.join("indirect.exr"))?;
    output
        .indirect
        .to_srgb8(args.exposure)
        .write_png(&dir.join("indirect.png"))?;
    let mut written = vec!["render.exr", "render.png", "indirect.exr", "indirect.png"];
    if args.integrator == IntegratorArg::Ic {
        records_overlay(&final_png, camera, &output.records)
            .stacked(&ramp_legend(camera.width, 6))
            .write_png(&dir.join("records.png"))?;
        pixels_overlay(&final_png, &output.record_pixels).write_png(&dir.join("first-pass.png"))?;
        written.extend(["records.png", "first-pass.png"]);
    }
    let line = format!("wrote {} in {}\n", written.join(", "), dir.display());
    print!("{line}");
    report.push_str(&line);

    if !args.reference.is_empty() {
        let line = compare_with_reference(&args.reference, output)?;
        print!("{line}");
        report.push_str(&line);
    }
    Ok(())
}

/// The relative RMSE of the full and indirect images and their mean ratios against one
/// reference render, or against the average of two with their noise subtracted:
/// error² = RMSE(image, (A+B)/2)² − (RMSE(A, B)/2)².
fn compare_with_reference(dirs: &[PathBuf], output: &RenderOutput) -> Result<String, String> {
    let load = |dir: &PathBuf| -> Result<(Image, Image), String> {
        let full = Image::read_exr(&dir.join("render.exr"))?;
        let indirect = Image::read_exr(&dir.join("indirect.exr"))?;
        if (full.width, full.height) != (output.image.width, output.image.height) {
            return Err(format!(
                "reference {} is {}×{}, this render {}×{}",
                dir.display(),
                full.width,
                full.height,
                output.image.width,
                output.image.height
            ));
        }
        Ok((full, indirect))
    };
    let (full, indirect, noise) = match dirs {
        [one] => {
            let (full, indirect) = load(one)?;
            (full, indirect, (0.0, 0.0))
        }
        [a, b] => {
            let ((fa, ia), (fb, ib)) = (load(a)?, load(b)?);
            let noise = (fa.rmse(&fb) / 2.0, ia.rmse(&ib) / 2.0);
            (fa.average(&fb), ia.average(&ib), noise)
        }
        _ => return Err("--reference takes one or two directories".into()),
    };
    let corrected = |image: &Image, reference: &Image, noise: f64| {
        let rmse = image.rmse(reference);
        (rmse * rmse - noise * noise).max(0.0).sqrt() / reference.mean().max(1e-12)
    };
    Ok(format!(
        "vs reference {}: relative RMSE full {:.4}, indirect {:.4}{}; mean / reference: full \
         {:.4}, indirect {:.4}\n",
        dirs.iter()
            .map(|d| d.display().to_string())
            .collect::<Vec<_>>()
            .join(" + "),
        corrected(&output.image, &full, noise.0),
        corrected(&output.indirect, &indirect, noise.1),
        if dirs.len() == 2 {
            " (reference noise subtracted)"
        } else {
            ""
        },
        output.image.mean() / full.mean(),
        output.indirect.mean() / indirect.mean(),
    ))
}
