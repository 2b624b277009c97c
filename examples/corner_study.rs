//! Does the translational-gradient clamp remove the dark and bright patches in corners?
//!
//! ```text
//! cargo run --release --example corner_study        # 160², ~4–5 min the first time, ~20 s after
//! cargo run --release --example corner_study -- 96  # a trial size, images under target/
//! ```
//!
//! Renders two scenes — the tracer's `corner` scene and a sunlit room corner built here —
//! with the irradiance cache three ways:
//!
//! 1. gradients with the gradient limit R ≤ E/‖∇t E‖ and gradient scaling ∇t E · R/R' (the
//!    library's default: ‖∇t E‖ · R' ≤ E);
//! 2. gradients without the limit and the scaling (the gradient is used over R' as sampled);
//! 3. no gradients (Ward 1988 interpolation);
//!
//! and compares the indirect image of each with a reference: the indirect irradiance at each
//! pixel's shading point, Kd/π · E, estimated by the library's stratified sampler with
//! 2 × 32 × 32 path-traced hemisphere rays — exactly the quantity the cache interpolates there.
//! The reference is cached under `target/corner_study/` (delete it to recompute).
//!
//! Prints Markdown tables (records, relative RMSE, per-pixel relative error percentiles and
//! the fractions of pixels off by more than 10% and 25%, split into too dark and too bright,
//! over all pixels and over the corner zone where records are raised to Rmin) and writes
//! false-colour error images to `docs/images/corner-*.png`. See `docs/robustness.md`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::record::GradientTerms;
use irradiance_cache::{
    HemisphereSampler, QueryPoint, SampleRay, SampleResult, StratifiedParams, StratifiedSampler,
};
use irradiance_cache_tracer::camera::{Camera, CameraPose};
use irradiance_cache_tracer::image::{Image, Rgb8};
use irradiance_cache_tracer::integrator::{Integrator, RecordCaster};
use irradiance_cache_tracer::light::{LightSelection, Sky, Sun};
use irradiance_cache_tracer::material::Material;
use irradiance_cache_tracer::ray::Ray;
use irradiance_cache_tracer::render::{IntegratorKind, RenderSettings, cache_fingerprint, render};
use irradiance_cache_tracer::scene::procedural::corner;
use irradiance_cache_tracer::scene::{Scene, SceneData, Triangle};
use rayon::prelude::*;

/// Default image edge in pixels.
const SIZE: u32 = 160;
/// Hemisphere cells of each half of the reference: 32 × 32 = 1024 rays, 2048 per pixel in all.
const REFERENCE_CELLS: (u32, u32) = (32, 32);
/// Light samples at the hit of each reference ray.
const REFERENCE_LIGHT_SAMPLES: u32 = 4;
/// Per-pixel relative errors are taken against max(reference, FLOOR · mean(reference)), so
/// that a nearly black pixel cannot dominate with a meaningless ratio.
const FLOOR: f64 = 0.05;
/// The signed relative error at which the false colours saturate.
const SATURATION: f64 = 0.5;

/// One cache configuration of the study.
struct Config {
    name: &'static str,
    /// `docs/images/corner-<scene>-<file>.png`.
    file: &'static str,
    gradients: GradientTerms,
    clamp: bool,
}

const CONFIGS: [Config; 3] = [
    Config {
        name: "gradients, limit + scaling (default)",
        file: "clamped",
        gradients: GradientTerms::BOTH,
        clamp: true,
    },
    Config {
        name: "gradients, no limit, no scaling",
        file: "unclamped",
        gradients: GradientTerms::BOTH,
        clamp: false,
    },
    Config {
        name: "no gradients",
        file: "no-gradients",
        gradients: GradientTerms::NONE,
        clamp: true,
    },
];

fn main() {
    let size = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("the argument is the image edge in pixels"))
        .unwrap_or(SIZE);
    // Only the documented size goes to docs/; trial sizes stay under target/.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let images = if size == SIZE {
        root.join("docs/images")
    } else {
        root.join("target/corner_study/images")
    };
    std::fs::create_dir_all(&images).expect("create the image directory");
    let start = Instant::now();
    for (view, data) in [("scene", corner()), ("sunlit", sunlit_corner())] {
        let scene = Scene::build(data, LightSelection::Power);
        let camera = Camera::new(scene.camera.expect("the scene has a camera"), size, size);
        study(view, &scene, &camera, &images);
    }
    println!(
        "images: {}/corner-*.png; {:.0} s in all",
        images.display(),
        start.elapsed().as_secs_f64()
    );
}

/// The table rows and images of one scene.
fn study(view: &str, scene: &Scene, camera: &Camera, images: &Path) {
    let settings = ic_settings(&CONFIGS[0]);
    let start = Instant::now();
    let [half_a, half_b] = reference(scene, camera, &settings);
    let reference = half_a.average(&half_b);
    println!(
        "## {}: {}² px; reference 2 × {} rays per pixel, {:.1} s",
        scene.name,
        camera.width,
        REFERENCE_CELLS.0 * REFERENCE_CELLS.1,
        start.elapsed().as_secs_f64()
    );
    let exposure = (0.18 / reference.mean()).log2() as f32;
    reference
        .to_srgb8(exposure)
        .write_png(&images.join(format!("corner-{view}-reference.png")))
        .expect("write the reference PNG");

    // The halves differ by √2 σ_half and their average is off by σ_half/√2: half their
    // difference is the reference's own per-pixel error.
    let noise: Vec<f64> = relative_errors(&half_a, &reference)
        .iter()
        .map(|e| e.abs())
        .collect();
    let sigma = (noise.iter().map(|e| e * e).sum::<f64>() / noise.len() as f64).sqrt();
    println!(
        "reference noise per pixel: σ = {:.1}%, largest {:.1}%",
        100.0 * sigma,
        100.0 * noise.iter().copied().fold(0.0, f64::max)
    );
    let all = vec![true; reference.pixels.len()];
    let zone = corner_zone(scene, camera);
    let zone_share = zone.iter().filter(|&&z| z).count() as f64 / zone.len() as f64;
    println!(
        "corner zone (harmonic-mean ray length below the default Rmin): {:.1}% of the pixels",
        100.0 * zone_share
    );
    println!();
    println!(
        "| configuration | records (R' > R) | pixels | rel. RMSE | p99 rel. error \
         | max rel. error | > 10% (dark / bright) | > 25% (dark / bright) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for config in &CONFIGS {
        let output = render(scene, camera, &ic_settings(config));
        assert_eq!(output.indirect.non_finite_count(), 0, "{}", config.name);
        // Records clamped up to Rmin: those whose sampled gradient the scaling shrinks.
        let raised = output
            .records
            .iter()
            .filter(|r| r.radius > r.radius_unclamped)
            .count();
        println!(
            "| {} | {} ({raised}) | all | {} |",
            config.name,
            output.records.len(),
            Metrics::new(&output.indirect, &reference, &all).row()
        );
        println!(
            "| | | corner zone | {} |",
            Metrics::new(&output.indirect, &reference, &zone).row()
        );
        let path = images.join(format!("corner-{view}-{}.png", config.file));
        output
            .indirect
            .to_srgb8(exposure)
            .stacked(&error_map(&output.indirect, &reference))
            .stacked(&legend(camera.width, (camera.width / 16).max(4)))
            .write_png(&path)
            .expect("write the error image");
    }
    println!();
}

/// A white 4 × 3 × 4 m room open on its +x side, lit only by a low sun (28° high) shining in
/// through the opening: the wall x = 0 and the floor are lit strongly from one side, the wall
/// z = 0 faces away from the sun, and the rest is lit by their light only.
fn sunlit_corner() -> SceneData {
    let white = Material::diffuse("white", Vec3::splat(0.75));
    let mut triangles = Vec::new();
    // A quad a-b-c-d, counter-clockwise seen from its front.
    let mut quad = |q: [Vec3; 4]| {
        for vertices in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            triangles.push(Triangle {
                vertices,
                normals: None,
                uvs: None,
                material: 0,
                moving: false,
            });
        }
    };
    let (x, y, z) = (4.0, 3.0, 4.0);
    let v = Vec3::new;
    quad([v(0., 0., 0.), v(0., 0., z), v(x, 0., z), v(x, 0., 0.)]); // floor, facing +y
    quad([v(0., y, 0.), v(x, y, 0.), v(x, y, z), v(0., y, z)]); // ceiling, facing −y
    quad([v(0., 0., 0.), v(0., y, 0.), v(0., y, z), v(0., 0., z)]); // x = 0, facing +x
    quad([v(0., 0., 0.), v(x, 0., 0.), v(x, y, 0.), v(0., y, 0.)]); // z = 0, facing +z
    quad([v(0., 0., z), v(0., y, z), v(x, y, z), v(x, 0., z)]); // z = 4, facing −z
    SceneData {
        name: "sunlit corner".into(),
        materials: vec![white],
        triangles,
        sky: Some(Sky {
            radiance: Vec3::ZERO,
            sun: Some(Sun::with_irradiance(
                v(1.0, 0.55, -0.3),
                Vec3::splat(20.0),
                0.5,
            )),
        }),
        camera: Some(CameraPose {
            eye: v(2.8, 1.5, 3.2),
            target: v(0.2, 0.4, 0.6),
            up: Vec3::Y,
            fov_degrees: 55.0,
        }),
        ..SceneData::default()
    }
}

/// The `ic` settings of a configuration: the library's defaults (a = 0.2, footprints of
/// 1.5–10 px, Tabellion–Lamorlette weights, 16 × 50 rays, two passes) but for the
/// gradient switches. Direct light is not compared, so one light sample per pixel does.
fn ic_settings(config: &Config) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    s.spp = 1;
    s.light_samples = 1;
    s.cache.config.gradients = config.gradients;
    s.cache.config.spacing.gradient_limit = config.clamp;
    s.cache.config.spacing.gradient_scaling = config.clamp;
    s
}

/// The two halves of the reference, from `target/corner_study/` or computed and saved there.
fn reference(scene: &Scene, camera: &Camera, settings: &RenderSettings) -> [Image; 2] {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/corner_study");
    let (m, n) = REFERENCE_CELLS;
    let pose = camera.pose;
    let view: Vec<u32> = [pose.eye, pose.target, pose.up]
        .iter()
        .flat_map(|v| v.to_array())
        .chain([pose.fov_degrees])
        .map(f32::to_bits)
        .collect();
    let key = format!(
        "{:016x}-{:08x}-{}x{}-{m}x{n}x{REFERENCE_LIGHT_SAMPLES}",
        cache_fingerprint(scene, settings),
        view.iter().fold(0u32, |h, &b| h.rotate_left(5) ^ b),
        camera.width,
        camera.height
    );
    let file = |half: u64| -> PathBuf { dir.join(format!("reference-{key}-{half}.exr")) };
    if let (Ok(a), Ok(b)) = (Image::read_exr(&file(1)), Image::read_exr(&file(2))) {
        return [a, b];
    }
    std::fs::create_dir_all(&dir).expect("create target/corner_study");
    [1, 2].map(|half| {
        let image = indirect_irradiance(scene, camera, settings, half);
        image.write_exr(&file(half)).expect("cache the reference");
        image
    })
}

/// Kd/π · E at each pixel centre's hit, E the indirect irradiance from M × N stratified
/// path-traced rays (the tracer's record caster: the light leaving the hit points without
/// their emission, which is the primary hit's direct light).
fn indirect_irradiance(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderSettings,
    seed: u64,
) -> Image {
    let integrator = Integrator::new(scene, settings.max_depth, settings.rr_depth);
    // More light samples at the hemisphere rays' hits: the same expectation, less noise.
    let caster = RecordCaster {
        integrator,
        light_samples: REFERENCE_LIGHT_SAMPLES,
        secondary: None,
    };
    let params = StratifiedParams {
        polar_cells: REFERENCE_CELLS.0,
        azimuthal_cells: REFERENCE_CELLS.1,
        seed,
        ..StratifiedParams::default()
    };
    let (w, h) = (camera.width, camera.height);
    let pixels = (0..w * h)
        .into_par_iter()
        .map_init(
            || StratifiedSampler::new(caster, params).expect("valid sampler parameters"),
            |sampler, i| {
                let centre = Vec2::new((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
                let ray = Ray::new(camera.pose.eye, camera.direction(centre), 0.0);
                let Some(hit) = scene.intersect(&ray) else {
                    return Vec3::ZERO;
                };
                let kd = scene.diffuse_at(&hit);
                let e = sampler.sample(&QueryPoint::new(hit.position, hit.shading_normal));
                kd * std::f32::consts::FRAC_1_PI * e.irradiance
            },
        )
        .collect();
    Image {
        width: w,
        height: h,
        pixels,
    }
}

/// The pixels where the clamp acts: whose shading point's harmonic-mean ray length R (the
/// split sphere's radius before the gradient limit) is below the default Rmin — 7.5
/// projected pixels, a footprint of 1.5 px at a = 0.2 — so the record there is raised to
/// R' = Rmin > R and its gradient scaled by R/R'. They lie within a few Rmin of a corner.
fn corner_zone(scene: &Scene, camera: &Camera) -> Vec<bool> {
    let distance = |ray: &SampleRay| {
        let origin = ray.origin + ray.geometric_normal * scene.offset.epsilon(ray.origin);
        let hit = scene.intersect(&Ray::new(origin, ray.direction, 0.0));
        SampleResult::hit(hit.map_or(f32::INFINITY, |h| h.t), Vec3::ZERO)
    };
    let params = StratifiedParams {
        polar_cells: 8,
        azimuthal_cells: 25,
        ..StratifiedParams::default()
    };
    let w = camera.width;
    (0..w * camera.height)
        .into_par_iter()
        .map_init(
            || StratifiedSampler::new(distance, params).expect("valid sampler parameters"),
            |sampler, i| {
                let centre = Vec2::new((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
                let ray = Ray::new(camera.pose.eye, camera.direction(centre), 0.0);
                scene.intersect(&ray).is_some_and(|hit| {
                    let cos = hit.shading_normal.dot(ray.direction);
                    let pixel = camera.projected_pixel_size(ray.direction, hit.t, cos);
                    let point = QueryPoint::new(hit.position, hit.shading_normal);
                    sampler.sample(&point).harmonic_mean_distance < 7.5 * pixel
                })
            },
        )
        .collect()
}

/// Mean of the channels: the per-pixel value the relative errors compare.
fn value(p: Vec3) -> f64 {
    (f64::from(p.x) + f64::from(p.y) + f64::from(p.z)) / 3.0
}

/// Signed per-pixel relative errors (image − reference) / max(reference, FLOOR · mean).
fn relative_errors(image: &Image, reference: &Image) -> Vec<f64> {
    let floor = FLOOR * reference.mean();
    image
        .pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(a, b)| (value(*a) - value(*b)) / value(*b).max(floor))
        .collect()
}

/// The study's error metrics of one image against the reference.
struct Metrics {
    relative_rmse: f64,
    p99: f64,
    max: f64,
    /// Fractions of pixels darker / brighter than the reference by more than 10% and 25%.
    dark: [f64; 2],
    bright: [f64; 2],
}

impl Metrics {
    /// The metrics over the pixels where `mask` is true.
    fn new(image: &Image, reference: &Image, mask: &[bool]) -> Self {
        let selected = |values: Vec<f64>| -> Vec<f64> {
            values
                .into_iter()
                .zip(mask)
                .filter_map(|(v, &m)| m.then_some(v))
                .collect()
        };
        let errors = selected(relative_errors(image, reference));
        let mut magnitudes: Vec<f64> = errors.iter().map(|e| e.abs()).collect();
        if magnitudes.is_empty() {
            magnitudes.push(0.0);
        }
        magnitudes.sort_by(f64::total_cmp);
        let n = errors.len().max(1) as f64;
        let fraction =
            |keep: &dyn Fn(f64) -> bool| errors.iter().filter(|&&e| keep(e)).count() as f64 / n;
        // RMSE over all channels of the selected pixels, over their mean (Image::relative_rmse
        // for the whole image).
        let pairs = || image.pixels.iter().zip(&reference.pixels);
        let squared = selected(
            pairs()
                .map(|(a, b)| (*a - *b).as_dvec3().length_squared() / 3.0)
                .collect(),
        );
        let means = selected(reference.pixels.iter().map(|b| value(*b)).collect());
        let rms = (squared.iter().sum::<f64>() / n).sqrt();
        let mean = means.iter().sum::<f64>() / n;
        Self {
            relative_rmse: rms / mean.max(1e-12),
            p99: magnitudes[((0.99 * n) as usize).min(magnitudes.len() - 1)],
            max: magnitudes.last().copied().unwrap_or(0.0),
            dark: [0.10, 0.25].map(|t| fraction(&|e| e < -t)),
            bright: [0.10, 0.25].map(|t| fraction(&|e| e > t)),
        }
    }

    /// The table cells from "rel. RMSE" on.
    fn row(&self) -> String {
        let percent = |x: f64| format!("{:.1}%", 100.0 * x);
        let split = |i: usize| {
            format!(
                "{} ({} / {})",
                percent(self.dark[i] + self.bright[i]),
                percent(self.dark[i]),
                percent(self.bright[i])
            )
        };
        format!(
            "{} | {} | {} | {} | {}",
            percent(self.relative_rmse),
            percent(self.p99),
            percent(self.max),
            split(0),
            split(1)
        )
    }
}

/// The diverging false colour of a signed relative error: white where exact, blue where the
/// image is too dark, red where too bright, saturating at ±[`SATURATION`].
fn false_colour(error: f64) -> [u8; 3] {
    let t = (error / SATURATION).clamp(-1.0, 1.0) as f32;
    let end = if t < 0.0 {
        Vec3::new(0.1, 0.25, 0.85)
    } else {
        Vec3::new(0.85, 0.1, 0.1)
    };
    Vec3::ONE
        .lerp(end, t.abs())
        .to_array()
        .map(|c| (c * 255.0 + 0.5) as u8)
}

fn error_map(image: &Image, reference: &Image) -> Rgb8 {
    Rgb8 {
        width: image.width,
        height: image.height,
        data: relative_errors(image, reference)
            .into_iter()
            .flat_map(false_colour)
            .collect(),
    }
}

/// The colour scale, −SATURATION (left) to +SATURATION (right), with black ticks at ±10%
/// and ±25%.
fn legend(width: u32, height: u32) -> Rgb8 {
    let at = |x: u32| SATURATION * (2.0 * (f64::from(x) + 0.5) / f64::from(width) - 1.0);
    let step = 2.0 * SATURATION / f64::from(width);
    let tick = |e: f64| {
        [-0.25, -0.1, 0.1, 0.25]
            .iter()
            .any(|t| (e - t).abs() < 0.5 * step)
    };
    let row: Vec<u8> = (0..width)
        .flat_map(|x| {
            if tick(at(x)) {
                [0; 3]
            } else {
                false_colour(at(x))
            }
        })
        .collect();
    Rgb8 {
        width,
        height,
        data: row.repeat(height as usize),
    }
}
