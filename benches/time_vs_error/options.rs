//! The harness's options, parsed once from the command line ([`Options::parse`]).

use std::path::PathBuf;

use clap::{Args, Parser};
use irradiance_cache::glam::Vec3;
use irradiance_cache_tracer::cli::{CameraOverrides, parse_vec3};
use irradiance_cache_tracer::measure::suite;

use crate::settings::CacheRun;
use crate::variant::Variant;

/// Each render's default candidate share of pixels for the deep reference
/// (`--deep-candidates`): its worst by the raw squared difference to the full reference.
pub const DEEP_CANDIDATES: f64 = 0.04;

/// Scenes whose quick run takes a longer reference and longer path runs.
const INTERIORS: [&str; 4] = [
    "veach-ajar",
    "veach-ajar-glossy",
    "courtyard",
    "courtyard-smooth",
];

/// The command line (see the bench's module doc).
#[derive(Parser, Debug)]
#[command(
    name = "time_vs_error",
    about = "Run time against error: path tracing and the irradiance cache against a \
             converged reference"
)]
struct Cli {
    /// 128² and fewer points (with --suite: 320 wide, the Cornell box 256²).
    #[arg(long)]
    quick: bool,
    /// Every suite scene at the tracer's defaults against anti-aliased references
    /// (see the bench's module doc); --width overrides every scene's width,
    /// --reference-spp is per half.
    #[arg(long)]
    suite: bool,
    /// With --suite: only these suite scenes (cornell, veach-ajar, courtyard, modern-hall,
    /// studio).
    #[arg(long, value_delimiter = ',', value_name = "NAME,…")]
    suite_scenes: Option<Vec<String>>,
    /// Any scene the example tracer loads (procedural name, .obj or Mitsuba .xml).
    #[arg(long, default_value = "cornell")]
    scene: String,
    /// Image width (default: from the scene's film aspect).
    #[arg(long)]
    width: Option<u32>,
    /// Image height (default: from the width and the film aspect).
    #[arg(long)]
    height: Option<u32>,
    #[command(flatten)]
    camera: CameraArgs,
    /// Samples per pixel of the reference (default 1024 quick, 4096 quick on the
    /// interiors, 8192 otherwise; with --suite per half, default 512 quick, 2048).
    #[arg(long)]
    reference_spp: Option<u32>,
    /// The cache runs, `a:M:N:rls[:a2[:ls[:t]]],…`: accuracy, hemisphere cells, light
    /// samples per record ray, accuracy of a secondary cache for record rays, light
    /// samples per pixel at the primary hit, the contrast rule's threshold.
    #[arg(long, value_delimiter = ',', value_name = "a:M:N:rls[:a2[:ls[:t]]],…")]
    runs: Option<Vec<CacheRun>>,
    /// Second-pass multiplier of the cache runs (default: the library's).
    #[arg(long)]
    multiplier: Option<f32>,
    /// Seed of the cache runs (default: the tracer's), to tell a run's noise from a bias.
    #[arg(long)]
    seed: Option<u64>,
    /// The setting the ablations and the Hessian comparison start from, `a:M:N:rls[:a2]`.
    #[arg(long, value_name = "a:M:N:rls[:a2]")]
    study: Option<CacheRun>,
    /// Skip the ablations and the first-pass orders.
    #[arg(long)]
    no_ablations: bool,
    /// Skip the Hessian against the split sphere.
    #[arg(long)]
    no_hessian: bool,
    /// Heuristics switched in every cache run, in order: nograd, norot, notrans, nolimit,
    /// world, noclamp, mult1, hat, ward, hessian, cap150, rminX, fixedls, contrast,
    /// contrast=T, bright, bright=E, bmin=S, none.
    #[arg(long = "variant", value_delimiter = ',', value_name = "NAME,…")]
    variants: Vec<Variant>,
    /// Write the best run's and the reference's indirect and full images as raw f32.
    #[arg(long)]
    dump: bool,
    #[command(flatten)]
    deep: DeepOptions,
    /// Passed by `cargo bench` to every harness-less bench; ignored.
    #[arg(long, hide = true)]
    bench: bool,
}

/// Overrides of the scene's camera.
#[derive(Args, Clone, Copy, Debug)]
pub struct CameraArgs {
    /// Eye position x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, value_name = "x,y,z")]
    pub eye: Option<Vec3>,
    /// Look-at point x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, value_name = "x,y,z")]
    pub target: Option<Vec3>,
    /// Up vector x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, value_name = "x,y,z")]
    pub up: Option<Vec3>,
    /// Vertical field of view, degrees.
    #[arg(long)]
    pub fov: Option<f32>,
}

impl CameraArgs {
    /// The overrides as the tracer's command lines share them.
    pub fn overrides(&self) -> CameraOverrides {
        CameraOverrides {
            eye: self.eye,
            target: self.target,
            up: self.up,
            fov: self.fov,
        }
    }
}

/// The deep references at each cache run's worst-pixel candidates ([`crate::deep`]).
#[derive(Args, Clone, Copy, Debug)]
pub struct DeepOptions {
    /// Path tracing at N spp (0: none).
    #[arg(long = "deep-spp", default_value_t = 0, value_name = "N")]
    pub spp: u32,
    /// Stratified hemisphere sampling, M,N cells (purely diffuse scenes).
    #[arg(long = "deep-stratified", value_parser = parse_cells, value_name = "M,N")]
    pub stratified: Option<[u32; 2]>,
    /// Each run's worst share F of the pixels taken as candidates, in (0, 1].
    #[arg(long = "deep-candidates", default_value_t = DEEP_CANDIDATES, value_parser = parse_share, value_name = "F")]
    pub candidates: f64,
    /// A window x0,y0,x1,y1 whose every pixel is added.
    #[arg(long = "deep-window", value_parser = parse_window, value_name = "x0,y0,x1,y1")]
    pub window: Option<[u32; 4]>,
}

impl DeepOptions {
    /// Whether any deep reference is asked for.
    pub fn any(&self) -> bool {
        self.spp > 0 || self.stratified.is_some()
    }
}

/// The suite mode's choices ([`crate::suite`]).
pub struct SuiteOptions {
    /// Samples per pixel of each half of the jittered references.
    pub reference_spp_per_half: u32,
    /// Only these scenes (by label), if given.
    pub scenes: Option<Vec<String>>,
}

/// What to run, with every default resolved.
pub struct Options {
    pub quick: bool,
    /// `--suite`: the suite instead of the one-scene study.
    pub suite: Option<SuiteOptions>,
    pub scene: String,
    /// Image size if given (else from the scene's film aspect, see [`crate::setup`]).
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub camera: CameraArgs,
    pub reference_spp: u32,
    pub path_spp: Vec<u32>,
    pub cache_runs: Vec<CacheRun>,
    pub ablations: bool,
    /// Compare Hessian-based error control with the split sphere.
    pub hessian: bool,
    /// Second-pass multiplier of the cache runs (`None`: the library's default).
    pub multiplier: Option<f32>,
    /// Seed of the cache runs (`None`: the tracer's default).
    pub seed: Option<u64>,
    /// The setting the ablations and the Hessian comparison start from.
    pub study: CacheRun,
    /// Heuristics switched in every cache run, in order.
    pub variants: Vec<Variant>,
    /// Write the best run's and the reference's images as raw `f32`.
    pub dump: bool,
    pub deep: DeepOptions,
    /// Where the references, the CSV and the plots go.
    pub out: PathBuf,
}

impl Options {
    /// Parses the command line (exits with a usage message on an error).
    pub fn parse() -> Self {
        Self::from(Cli::parse())
    }
}

impl From<Cli> for Options {
    fn from(cli: Cli) -> Self {
        // The interiors lit through openings have heavy-tailed path-tracing noise: in quick
        // mode a 4× longer reference and path runs up to 256 spp.
        let interior = INTERIORS.contains(&cli.scene.as_str());
        let (reference_spp, path_spp) = match (cli.quick, interior) {
            (true, false) => (1024, vec![4, 16, 64]),
            (true, true) => (4096, vec![16, 64, 256]),
            (false, _) => (8192, vec![16, 64, 256, 1024]),
        };
        let suite = cli.suite.then(|| SuiteOptions {
            reference_spp_per_half: cli
                .reference_spp
                .unwrap_or(suite::reference_spp_per_half(cli.quick)),
            scenes: cli.suite_scenes.clone(),
        });
        Self {
            quick: cli.quick,
            suite,
            width: cli.width,
            height: cli.height,
            camera: cli.camera,
            reference_spp: cli.reference_spp.unwrap_or(reference_spp),
            path_spp,
            cache_runs: cli.runs.unwrap_or_else(|| CacheRun::defaults(cli.quick)),
            ablations: !cli.no_ablations,
            hessian: !cli.no_hessian,
            multiplier: cli.multiplier,
            seed: cli.seed,
            study: cli
                .study
                .unwrap_or_else(|| CacheRun::study_baseline(cli.quick)),
            variants: cli.variants,
            dump: cli.dump,
            deep: cli.deep,
            out: PathBuf::from(
                std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()),
            )
            .join("time_vs_error"),
            scene: cli.scene,
        }
    }
}

fn parse_list<T: std::str::FromStr, const N: usize>(s: &str) -> Result<[T; N], String> {
    let values = s
        .split(',')
        .map(|c| c.trim().parse().map_err(|_| format!("cannot parse '{c}'")))
        .collect::<Result<Vec<T>, String>>()?;
    let n = values.len();
    values
        .try_into()
        .map_err(|_| format!("expected {N} comma-separated values, got {n}"))
}

fn parse_cells(s: &str) -> Result<[u32; 2], String> {
    match parse_list(s)? {
        [m, n] if m >= 1 && n >= 1 => Ok([m, n]),
        _ => Err("M,N takes at least 1 each".into()),
    }
}

fn parse_window(s: &str) -> Result<[u32; 4], String> {
    parse_list(s)
}

fn parse_share(s: &str) -> Result<f64, String> {
    match s.parse() {
        Ok(f) if f > 0.0 && f <= 1.0 => Ok(f),
        _ => Err(format!("a share in (0, 1], got '{s}'")),
    }
}
