//! The converged reference: high-spp path tracing, rendered once and cached under target/.

use std::path::{Path, PathBuf};
use std::time::Instant;

use irradiance_cache::QueryPoint;
use irradiance_cache::glam::{DVec3, Vec2, Vec3};
use irradiance_cache::persist::UserFingerprint;
use irradiance_cache::sampler::{HemisphereSampler, StratifiedParams, StratifiedSampler};
use irradiance_cache::sampler::{Pcg32, mix64};
use rayon::prelude::*;
use std::f32::consts::FRAC_1_PI;

use super::metrics::{BatchStatistics, DeepEstimates, Reference, variance_of_mean};
use crate::camera::Camera;
use crate::image::Image;
use crate::integrator::{Integrator, RecordCaster};
use crate::ray::Ray;
use crate::render::{IntegratorKind, RenderSettings, render};
use crate::scene::Scene;

/// Bump whenever the tracer's output changes, so stale references are not reused.
pub const TRACER_VERSION: u32 = 1;

/// Independent batches the reference is split into (for its per-pixel variance).
pub const BATCHES: u32 = 16;

/// Path-tracing settings shared by the reference and the timed path runs: no jitter, so
/// every sample goes through the pixel centre like the cache's 1-spp image.
pub fn path_settings(spp: u32, seed: u64) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::Path);
    s.spp = spp;
    s.jitter = Some(false);
    s.seed = seed;
    s
}

/// A key naming the reference: scene, view, resolution, samples and tracer version.
fn key(scene: &Scene, camera: &Camera, spp: u32) -> u64 {
    key_with(scene, camera, spp, Footprint::PixelCentre)
}

/// [`key`] for either footprint: a jittered reference's key also holds the jitter flag and
/// its batch count (a pixel-centre reference's is unchanged, so cached files stay valid).
fn key_with(scene: &Scene, camera: &Camera, spp: u32, footprint: Footprint) -> u64 {
    let p = camera.pose;
    let settings = path_settings(spp, 0);
    let mut f = UserFingerprint::new()
        .u32(TRACER_VERSION)
        .bytes(scene.name.as_bytes())
        .u64(scene.triangles.len() as u64)
        .u32(camera.width)
        .u32(camera.height)
        .u32(spp)
        .u32(settings.max_depth)
        .u32(settings.rr_depth);
    for v in [p.eye, p.target, p.up] {
        f = f.f32(v.x).f32(v.y).f32(v.z);
    }
    f = f.f32(p.fov_degrees);
    for v in scene.sampled_vertices(256) {
        f = f.f32(v.x).f32(v.y).f32(v.z);
    }
    if footprint == Footprint::Jittered {
        f = f.bytes(b"jitter").u32(1).u32(footprint.batches());
    }
    f.finish()
}

/// Where a reference's camera samples fall in each pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Footprint {
    /// Every sample through the pixel centre ([`path_settings`]), in [`BATCHES`] batches:
    /// the footprint of a 1-spp render.
    PixelCentre,
    /// Jittered over the pixel exactly as the tracer jitters a render of more than one
    /// sample (the same camera rays, so the same box filter), in two independent halves of
    /// different seeds ([`jittered_path_settings`]): the anti-aliased image a user sees.
    /// The variance of the mean from two halves, (A − B)²/4 per pixel channel, is what
    /// [`super::metrics::noise_of_average`] subtracts.
    Jittered,
}

impl Footprint {
    /// Independent batches the reference is rendered in.
    pub const fn batches(self) -> u32 {
        match self {
            Self::PixelCentre => BATCHES,
            Self::Jittered => 2,
        }
    }

    /// Path-tracing settings of one batch of `spp` samples.
    pub fn settings(self, spp: u32, seed: u64) -> RenderSettings {
        match self {
            Self::PixelCentre => path_settings(spp, seed),
            Self::Jittered => jittered_path_settings(spp, seed),
        }
    }
}

/// The tracer's path tracing as a user gets it, jittered over the pixel (and its edge
/// pixels refined as it does by default), `spp` samples, `seed`.
pub fn jittered_path_settings(spp: u32, seed: u64) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::Path);
    s.spp = spp;
    s.jitter = Some(true);
    s.seed = seed;
    s
}

/// The scene's name with everything but ASCII letters and digits replaced by `-`.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

fn path_for(dir: &Path, scene: &Scene, camera: &Camera, spp: u32, footprint: Footprint) -> PathBuf {
    let kind = match footprint {
        Footprint::PixelCentre => "",
        Footprint::Jittered => "jittered-",
    };
    dir.join(format!(
        "reference-{kind}{}-{}x{}-{spp}spp-{:016x}.bin",
        file_safe(&scene.name),
        camera.width,
        camera.height,
        key_with(scene, camera, spp, footprint)
    ))
}

/// The reference for this scene and view: loaded if cached, else rendered and cached.
/// Through the pixel centres ([`Footprint::PixelCentre`]), `spp` in all.
pub fn get(dir: &Path, scene: &Scene, camera: &Camera, spp: u32) -> Reference {
    get_with(dir, scene, camera, spp, Footprint::PixelCentre)
}

/// The anti-aliased reference ([`Footprint::Jittered`]): two halves of `spp_per_half`
/// samples each, loaded if cached, else rendered (its time printed) and cached.
pub fn get_jittered(dir: &Path, scene: &Scene, camera: &Camera, spp_per_half: u32) -> Reference {
    let footprint = Footprint::Jittered;
    get_with(
        dir,
        scene,
        camera,
        spp_per_half * footprint.batches(),
        footprint,
    )
}

/// The reference of `spp` samples in all, in `footprint`'s batches.
fn get_with(
    dir: &Path,
    scene: &Scene,
    camera: &Camera,
    spp: u32,
    footprint: Footprint,
) -> Reference {
    let batches = footprint.batches();
    let path = path_for(dir, scene, camera, spp, footprint);
    if let Some(reference) = load(&path, camera) {
        println!(
            "reference: {} ({} spp, cached)",
            path.display(),
            reference.spp
        );
        return reference;
    }
    println!(
        "reference: rendering {} spp in {batches} batches (cached afterwards in {})",
        spp,
        path.display()
    );
    let start = Instant::now();
    let pixels = (camera.width * camera.height) as usize;
    let (mut full, mut indirect) = (BatchStatistics::new(pixels), BatchStatistics::new(pixels));
    let per_batch = (spp / batches).max(1);
    for batch in 0..batches {
        let settings = footprint.settings(per_batch, 0x5eed_0000 + u64::from(batch));
        let out = render(scene, camera, &settings);
        full.add(&out.image);
        indirect.add(&out.indirect);
    }
    let (full_image, full_variance) = full.finish(camera.width, camera.height);
    let (indirect_image, indirect_variance) = indirect.finish(camera.width, camera.height);
    let reference = Reference {
        full: full_image,
        indirect: indirect_image,
        full_variance,
        indirect_variance,
        spp: per_batch * batches,
        seconds: start.elapsed().as_secs_f64(),
    };
    if footprint == Footprint::Jittered {
        println!("reference: rendered in {:.1} s", reference.seconds);
    }
    if let Err(e) = save(&path, &reference) {
        eprintln!("warning: could not cache the reference: {e}");
    }
    reference
}

const MAGIC: &[u8; 8] = b"ICREF\x00\x00\x01";

fn save(path: &Path, r: &Reference) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut bytes = Vec::new();
    bytes.extend_from_slice(MAGIC);
    for v in [r.full.width, r.full.height, r.spp] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes.extend_from_slice(&r.seconds.to_le_bytes());
    for image in [&r.full, &r.indirect] {
        for y in 0..image.height {
            for x in 0..image.width {
                for c in image.get(x, y).to_array() {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
    }
    for variance in [&r.full_variance, &r.indirect_variance] {
        for v in variance {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let temporary = path.with_extension("tmp");
    std::fs::write(&temporary, &bytes)?;
    std::fs::rename(temporary, path)
}

/// Reads a cached reference; `None` if it is missing, of another size, or damaged.
fn load(path: &Path, camera: &Camera) -> Option<Reference> {
    let bytes = std::fs::read(path).ok()?;
    let (w, h) = (camera.width, camera.height);
    let channels = 3 * (w * h) as usize;
    let expected = 8 + 12 + 8 + 2 * channels * 4 + 2 * channels * 8;
    if bytes.len() != expected || &bytes[..8] != MAGIC {
        return None;
    }
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap_or_default());
    if (u32_at(8), u32_at(12)) != (w, h) {
        return None;
    }
    let spp = u32_at(16);
    let seconds = f64::from_le_bytes(bytes[20..28].try_into().ok()?);
    let mut at = 28;
    let mut image = || {
        let mut img = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let mut c = [0.0f32; 3];
                for v in &mut c {
                    *v = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap_or_default());
                    at += 4;
                }
                img.set(x, y, Vec3::from_array(c));
            }
        }
        img
    };
    let (full, indirect) = (image(), image());
    let mut variance = || {
        (0..channels)
            .map(|_| {
                let v = f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap_or_default());
                at += 8;
                v
            })
            .collect::<Vec<f64>>()
    };
    let (full_variance, indirect_variance) = (variance(), variance());
    Some(Reference {
        full,
        indirect,
        full_variance,
        indirect_variance,
        spp,
        seconds,
    })
}

/// Seed of the deep reference's streams, apart from the full reference's batches.
const DEEP_SEED: u64 = 0xdee9_5eed;

/// One pixel of the deep reference: the indirect image's mean and Σ_c of its variance.
type DeepPixel = (Vec3, f64);

/// A deeper reference at a few pixels: its estimates, and how they were rendered.
pub struct DeepReference {
    /// The indirect image's mean and variance at each pixel.
    pub estimates: DeepEstimates,
    /// How it was rendered.
    pub kind: DeepKind,
    /// Wall-clock seconds its pixels not cached took.
    pub seconds: f64,
}

/// How a deep reference estimates the indirect image at its pixels.
#[derive(Clone, Copy, Debug)]
pub enum DeepKind {
    /// Path tracing through the pixel centre, `spp` samples in [`BATCHES`] batches.
    Path { spp: u32 },
    /// Kd/π · E at the pixel centre's hit, E by [`STRATIFIED_REPLICATES`] independent
    /// stratified hemisphere grids of M × N rays, each ray continued as a path: the first
    /// bounce, which carries most of the noise where hot spots beside a light are seen
    /// through a gap (Veach Ajar), is stratified. The whole indirect term only in a purely
    /// diffuse scene.
    Stratified { polar: u32, azimuthal: u32 },
}

impl DeepKind {
    /// Rays (path samples or hemisphere rays) per pixel.
    pub fn samples(self) -> u32 {
        match self {
            Self::Path { spp } => (spp / BATCHES).max(1) * BATCHES,
            Self::Stratified { polar, azimuthal } => STRATIFIED_REPLICATES * polar * azimuthal,
        }
    }
}

impl std::fmt::Display for DeepKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Path { .. } => write!(f, "path tracing, {} spp", self.samples()),
            Self::Stratified { polar, azimuthal } => write!(
                f,
                "stratified, {STRATIFIED_REPLICATES} × {polar}×{azimuthal} rays"
            ),
        }
    }
}

/// Independent replicates of a stratified deep reference, for its variance.
pub const STRATIFIED_REPLICATES: u32 = 4;

/// The deep reference at `pixels` (row-major indices, ascending), on streams independent
/// of the full reference's. Each pixel's streams depend on the pixel alone, so one file per
/// view and kind keeps every pixel rendered so far: only the pixels it lacks are rendered,
/// and added to it.
pub fn deep(
    dir: &Path,
    scene: &Scene,
    camera: &Camera,
    pixels: &[usize],
    kind: DeepKind,
) -> DeepReference {
    let name = match kind {
        DeepKind::Path { spp } => format!("{spp}spp"),
        DeepKind::Stratified { polar, azimuthal } => format!("stratified-{polar}x{azimuthal}"),
    };
    let path = dir.join(format!(
        "deep-{}-{}x{}-{name}-{:016x}.bin",
        file_safe(&scene.name),
        camera.width,
        camera.height,
        key(scene, camera, kind.samples())
    ));
    let total = (camera.width * camera.height) as usize;
    let mut known = load_deep(&path, total);
    let missing: Vec<usize> = pixels
        .iter()
        .copied()
        .filter(|&p| known[p].is_none())
        .collect();
    println!(
        "deep reference: {} ({kind}; {} of the {} pixels cached, {} to render)",
        path.display(),
        pixels.len() - missing.len(),
        pixels.len(),
        missing.len()
    );
    let start = Instant::now();
    let estimates = match kind {
        DeepKind::Path { .. } => {
            render_path_deep(scene, camera, &missing, kind.samples() / BATCHES)
        }
        DeepKind::Stratified { polar, azimuthal } => {
            render_stratified(scene, camera, &missing, polar, azimuthal)
        }
    };
    for (p, estimate) in missing.iter().zip(estimates) {
        known[*p] = Some(estimate);
    }
    let seconds = start.elapsed().as_secs_f64();
    if !missing.is_empty()
        && let Err(e) = save_deep(&path, &known)
    {
        eprintln!("warning: could not cache the deep reference: {e}");
    }
    let (indirect, variance) = pixels
        .iter()
        .map(|&p| known[p].unwrap_or((Vec3::ZERO, 0.0)))
        .unzip();
    DeepReference {
        estimates: DeepEstimates {
            pixels: pixels.to_vec(),
            indirect,
            variance,
        },
        kind,
        seconds,
    }
}

/// Mean and Σ_c of the variance of the mean ([`variance_of_mean`]) of `k` estimates from
/// their sum and sum of squares.
fn mean_and_variance(sum: DVec3, sum_squares: DVec3, k: f64) -> DeepPixel {
    let mean = sum / k;
    let variance = (0..3)
        .map(|c| variance_of_mean(mean[c], sum_squares[c], k))
        .sum();
    (mean.as_vec3(), variance)
}

/// The camera ray's direction through the centre of pixel `i` (row-major).
fn centre_direction(camera: &Camera, i: usize) -> Vec3 {
    let (x, y) = (i as u32 % camera.width, i as u32 / camera.width);
    camera.direction(Vec2::new(x as f32 + 0.5, y as f32 + 0.5))
}

/// [`DeepKind::Stratified`] at `pixels`.
fn render_stratified(
    scene: &Scene,
    camera: &Camera,
    pixels: &[usize],
    polar: u32,
    azimuthal: u32,
) -> Vec<DeepPixel> {
    let settings = path_settings(1, 0);
    let caster = RecordCaster {
        integrator: Integrator::new(scene, settings.max_depth, settings.rr_depth),
        light_samples: 1,
        secondary: None,
    };
    let k = f64::from(STRATIFIED_REPLICATES);
    pixels
        .par_iter()
        .map(|&i| {
            let direction = centre_direction(camera, i);
            let Some(hit) = scene.intersect(&Ray::new(camera.pose.eye, direction, 0.0)) else {
                return (Vec3::ZERO, 0.0);
            };
            let kd = scene.diffuse_at(&hit);
            if kd == Vec3::ZERO || settings.max_depth < 2 {
                return (Vec3::ZERO, 0.0);
            }
            let query = QueryPoint::new(hit.position, hit.shading_normal)
                .with_geometric_normal(hit.geometric_normal);
            let (mut sum, mut sum_squares) = (DVec3::ZERO, DVec3::ZERO);
            for replicate in 0..STRATIFIED_REPLICATES {
                let params = StratifiedParams {
                    polar_cells: polar,
                    azimuthal_cells: azimuthal,
                    seed: mix64(DEEP_SEED ^ mix64(i as u64) ^ u64::from(replicate)),
                    diffuse_only: false,
                    ..StratifiedParams::default()
                };
                let mut sampler =
                    StratifiedSampler::new(caster, params).expect("valid stratified grid");
                let e = sampler.sample(&query).irradiance;
                let value = (kd * FRAC_1_PI * e).as_dvec3();
                sum += value;
                sum_squares += value * value;
            }
            mean_and_variance(sum, sum_squares, k)
        })
        .collect()
}

/// Path-traces `pixels` at [`BATCHES`] × `per_batch` samples each.
fn render_path_deep(
    scene: &Scene,
    camera: &Camera,
    pixels: &[usize],
    per_batch: u32,
) -> Vec<DeepPixel> {
    let settings = path_settings(per_batch * BATCHES, 0);
    let integrator = Integrator::new(scene, settings.max_depth, settings.rr_depth);
    let k = f64::from(BATCHES);
    pixels
        .par_iter()
        .map(|&i| {
            let direction = centre_direction(camera, i);
            let mut rng = Pcg32::new(mix64(DEEP_SEED ^ mix64(i as u64)), 7);
            let (mut sum, mut sum_squares) = (DVec3::ZERO, DVec3::ZERO);
            for _ in 0..BATCHES {
                let mut batch = DVec3::ZERO;
                for _ in 0..per_batch {
                    let time = if scene.moving.is_some() {
                        rng.next_f32()
                    } else {
                        0.0
                    };
                    let ray = Ray::new(camera.pose.eye, direction, time);
                    batch += integrator.path(ray, 1, &mut rng).indirect.as_dvec3();
                }
                batch /= f64::from(per_batch);
                sum += batch;
                sum_squares += batch * batch;
            }
            mean_and_variance(sum, sum_squares, k)
        })
        .collect()
}

const DEEP_MAGIC: &[u8; 8] = b"ICDEEP\x00\x02";
/// Bytes per pixel in the file: index, mean RGB, variance.
const DEEP_ENTRY: usize = 4 + 12 + 8;

fn save_deep(path: &Path, known: &[Option<DeepPixel>]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut bytes = Vec::from(*DEEP_MAGIC);
    for (p, (mean, variance)) in known
        .iter()
        .enumerate()
        .filter_map(|(p, k)| k.map(|k| (p, k)))
    {
        bytes.extend_from_slice(&(p as u32).to_le_bytes());
        for c in mean.to_array() {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
        bytes.extend_from_slice(&variance.to_le_bytes());
    }
    let temporary = path.with_extension("tmp");
    std::fs::write(&temporary, &bytes)?;
    std::fs::rename(temporary, path)
}

/// The cached pixels of a deep reference, indexed by pixel; none if the file is missing or
/// damaged (a damaged file is rendered again and replaced).
fn load_deep(path: &Path, pixels: usize) -> Vec<Option<DeepPixel>> {
    let mut known = vec![None; pixels];
    let Ok(bytes) = std::fs::read(path) else {
        return known;
    };
    if bytes.len() < 8 || &bytes[..8] != DEEP_MAGIC || (bytes.len() - 8) % DEEP_ENTRY != 0 {
        return known;
    }
    let word = |e: &[u8], i: usize| u32::from_le_bytes([e[i], e[i + 1], e[i + 2], e[i + 3]]);
    for entry in bytes[8..].chunks_exact(DEEP_ENTRY) {
        let p = word(entry, 0) as usize;
        let c = |j: usize| f32::from_bits(word(entry, 4 + 4 * j));
        let variance = f64::from_le_bytes(entry[16..24].try_into().unwrap_or_default());
        let mean = Vec3::new(c(0), c(1), c(2));
        if p >= pixels || !mean.is_finite() || !variance.is_finite() {
            return vec![None; pixels];
        }
        known[p] = Some((mean, variance));
    }
    known
}
