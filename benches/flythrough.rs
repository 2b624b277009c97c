//! A fly-through of an interior (the Cornell box) with one cache shared between frames:
//! independent frames vs incremental (frame k starts from frame k − 1's cache) vs a prepass
//! every n-th frame, merged, against path tracing at equal time per frame.
//!
//! ```text
//! cargo bench --bench flythrough                       # 30 moving + 6 static frames, 64²
//! cargo bench --bench flythrough -- --size 48 --frames 30 --hold 6 --every 5
//! ```
//!
//! Prints the total time of each mode, the records added per frame, the error against a
//! path-traced reference on every `--ref-every`-th frame (relative RMSE of the whole image,
//! the reference's own noise not subtracted), and two flicker figures: the mean relative
//! RMSE between consecutive indirect images on the static segment (the last `--hold`
//! frames and the one before, where the camera does not move, so any change is noise that
//! moves from frame to frame), and the same between consecutive moving frames after
//! reprojecting the previous one ([`reprojected_flicker`]).

use std::time::{Duration, Instant};

use clap::Parser;
use irradiance_cache::glam::Vec2;
use irradiance_cache_tracer::camera::Camera;
use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::ray::Ray;
use irradiance_cache_tracer::render::{
    CameraPath, FrameCache, IntegratorKind, RenderSettings, render, render_frames,
};
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::procedural::{CORNELL_CAMERA, cornell};

#[derive(Debug, Parser)]
struct Options {
    /// Image side in pixels.
    #[arg(long, default_value_t = 64)]
    size: u32,
    /// Moving frames.
    #[arg(long, default_value_t = 30)]
    frames: u32,
    /// Static frames at the end (the flicker segment).
    #[arg(long, default_value_t = 6)]
    hold: u32,
    /// The prepass mode's stride n.
    #[arg(long, default_value_t = 5)]
    every: u32,
    /// Light samples per pixel of the ic frames.
    #[arg(long, default_value_t = 64)]
    light_samples: u32,
    /// Samples per pixel of the path-traced reference frames.
    #[arg(long, default_value_t = 1024)]
    ref_spp: u32,
    /// A reference every this many frames (and the last).
    #[arg(long, default_value_t = 7)]
    ref_every: usize,
    /// Cargo passes `--bench`.
    #[arg(long, hide = true)]
    bench: bool,
}

/// What one mode produced: the total time, the records added per frame, the images kept
/// (the reference frames' full images and the static segment's indirect images).
struct Run {
    name: String,
    /// The first frame of the static segment.
    hold_from: usize,
    time: Duration,
    added: Vec<usize>,
    full: Vec<(usize, Image)>,
    indirect: Vec<Image>,
}

impl Run {
    /// A run named `name` with nothing measured yet.
    fn new(name: String, o: &Options) -> Self {
        Run {
            name,
            hold_from: o.frames as usize,
            time: Duration::ZERO,
            added: Vec::new(),
            full: Vec::new(),
            indirect: Vec::new(),
        }
    }
}

fn ic_settings(o: &Options) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    s.spp = 1;
    s.light_samples = o.light_samples;
    s
}

fn path_settings(spp: u32, seed: u64) -> RenderSettings {
    let mut s = RenderSettings::new(IntegratorKind::Path);
    s.spp = spp;
    // Through the pixel centres, the footprint of the 1-spp ic frames.
    s.jitter = Some(false);
    s.seed = seed;
    s
}

fn is_reference_frame(o: &Options, k: usize, last: usize) -> bool {
    k % o.ref_every == 0 || k == last
}

fn run_ic(scene: &Scene, path: &CameraPath, o: &Options, mode: FrameCache) -> Run {
    let last = path.poses.len() - 1;
    let mut run = Run::new(format!("{mode:?}"), o);
    let start = Instant::now();
    let mut frame_time = Duration::ZERO;
    let (prepass, _) = render_frames(
        scene,
        path,
        (o.size, o.size),
        &ic_settings(o),
        (mode, None),
        &mut |k, frame| {
            frame_time += frame.time;
            run.added.push(frame.records_added);
            if is_reference_frame(o, k, last) {
                run.full.push((k, frame.output.image.clone()));
            }
            run.indirect.push(frame.output.indirect.clone());
        },
    )
    .expect("the frames render");
    run.time = start.elapsed();
    if prepass.records > 0 {
        println!(
            "{}: prepasses {:.2} s, {} merged records; frames {:.2} s",
            run.name,
            prepass.time.as_secs_f64(),
            prepass.records,
            frame_time.as_secs_f64()
        );
    }
    run
}

/// Path tracing at `spp`, every frame with its own seed.
fn run_path(scene: &Scene, path: &CameraPath, o: &Options, spp: u32) -> Run {
    let last = path.poses.len() - 1;
    let mut run = Run::new(format!("path {spp} spp"), o);
    let start = Instant::now();
    for (k, pose) in path.poses.iter().enumerate() {
        let out = render(
            scene,
            &Camera::new(*pose, o.size, o.size),
            &path_settings(spp, k as u64),
        );
        if is_reference_frame(o, k, last) {
            run.full.push((k, out.image));
        }
        run.indirect.push(out.indirect);
    }
    run.time = start.elapsed();
    run
}

/// Mean relative RMSE between consecutive images.
fn flicker(images: &[Image]) -> f64 {
    let pairs: Vec<f64> = images
        .windows(2)
        .map(|w| w[1].relative_rmse(&w[0]))
        .collect();
    pairs.iter().sum::<f64>() / pairs.len().max(1) as f64
}

/// The mean relative RMSE between frame k's indirect image and frame k − 1's reprojected
/// onto it, over the moving frames: each pixel centre's primary hit is projected into the
/// previous frame and compared with the nearest pixel there, if the previous camera sees the
/// same point (the indirect light of a diffuse scene does not depend on the view, so what
/// differs is error that moved). Nearest-pixel resampling adds the same small term to every
/// mode.
fn reprojected_flicker(scene: &Scene, path: &CameraPath, o: &Options, indirect: &[Image]) -> f64 {
    let cameras: Vec<Camera> = path
        .poses
        .iter()
        .map(|p| Camera::new(*p, o.size, o.size))
        .collect();
    let moving = (o.frames as usize).min(indirect.len());
    let figures: Vec<f64> = (1..moving)
        .map(|k| {
            let (now, before) = (&cameras[k], &cameras[k - 1]);
            let (mut squares, mut sum, mut n) = (0.0, 0.0, 0usize);
            for y in 0..o.size {
                for x in 0..o.size {
                    let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let ray = Ray::new(now.pose.eye, now.direction(centre), 0.0);
                    let Some(hit) = scene.intersect(&ray) else {
                        continue;
                    };
                    let Some(q) = before.project(hit.position) else {
                        continue;
                    };
                    let (px, py) = (q.x.floor(), q.y.floor());
                    if px < 0.0 || py < 0.0 || px >= o.size as f32 || py >= o.size as f32 {
                        continue;
                    }
                    let to = hit.position - before.pose.eye;
                    let back = Ray::new(before.pose.eye, to.normalize(), 0.0);
                    let seen = scene
                        .intersect(&back)
                        .is_some_and(|h| (h.t - to.length()).abs() <= 1e-3 * to.length());
                    if !seen {
                        continue;
                    }
                    let a = indirect[k].get(x, y);
                    let b = indirect[k - 1].get(px as u32, py as u32);
                    squares += f64::from((a - b).length_squared()) / 3.0;
                    sum += f64::from(b.element_sum()) / 3.0;
                    n += 1;
                }
            }
            let n = n.max(1) as f64;
            (squares / n).sqrt() / (sum / n).max(1e-12)
        })
        .collect();
    figures.iter().sum::<f64>() / figures.len().max(1) as f64
}

fn hold_from(run: &Run) -> usize {
    run.hold_from.saturating_sub(1).min(run.indirect.len())
}

fn report(run: &Run, references: &[(usize, Image)], frames: usize, moving_flicker: f64) {
    let errors: Vec<f64> = run
        .full
        .iter()
        .zip(references)
        .map(|((k, image), (kr, reference))| {
            assert_eq!(k, kr);
            image.relative_rmse(reference)
        })
        .collect();
    let error = errors.iter().sum::<f64>() / errors.len().max(1) as f64;
    println!(
        "{:<18} total {:>7.2} s ({:>6.3} s/frame), error {:>6.2} %, flicker: static {:>6.3} %, \
         moving (reprojected) {:>6.2} %",
        run.name,
        run.time.as_secs_f64(),
        run.time.as_secs_f64() / frames as f64,
        100.0 * error,
        100.0 * flicker(&run.indirect[hold_from(run)..]),
        100.0 * moving_flicker
    );
}

fn main() {
    let o = Options::parse();
    let scene = Scene::build(
        cornell().expect("cornell-box.obj loads"),
        LightSelection::Power,
    );
    let path = CameraPath::flythrough(CORNELL_CAMERA, o.frames, o.hold);
    let frames = path.poses.len();
    println!(
        "fly-through: Cornell box, {frames} frames ({} moving, {} static) at {}², ic 1 spp \
         with {} light samples, {} threads",
        o.frames,
        o.hold,
        o.size,
        o.light_samples,
        rayon::current_num_threads()
    );
    let last = frames - 1;
    let references: Vec<(usize, Image)> = (0..frames)
        .filter(|&k| is_reference_frame(&o, k, last))
        .map(|k| {
            let camera = Camera::new(path.poses[k], o.size, o.size);
            (
                k,
                render(&scene, &camera, &path_settings(o.ref_spp, 1_000 + k as u64)).image,
            )
        })
        .collect();

    let modes = [
        FrameCache::Independent,
        FrameCache::Incremental,
        FrameCache::PrepassEvery(o.every),
    ];
    let runs: Vec<Run> = modes
        .iter()
        .map(|&m| run_ic(&scene, &path, &o, m))
        .collect();
    // Path tracing at the incremental frames' time: spp scaled from a 16-spp calibration.
    let calibration = Instant::now();
    let camera = Camera::new(path.poses[0], o.size, o.size);
    render(&scene, &camera, &path_settings(16, 0));
    let per_spp = calibration.elapsed().as_secs_f64() / 16.0;
    let budget = runs[1].time.as_secs_f64() / frames as f64;
    let spp = ((budget / per_spp).round() as u32).max(1);
    let path_run = run_path(&scene, &path, &o, spp);

    println!(
        "reference: path {} spp on frames {:?}",
        o.ref_spp,
        references.iter().map(|(k, _)| *k).collect::<Vec<_>>()
    );
    for run in runs.iter().chain([&path_run]) {
        let moving = reprojected_flicker(&scene, &path, &o, &run.indirect);
        report(run, &references, frames, moving);
    }
    for run in &runs {
        println!("{} records added per frame: {:?}", run.name, run.added);
    }
    let speedup = runs[0].time.as_secs_f64() / runs[1].time.as_secs_f64();
    println!("incremental vs independent: {speedup:.2}× less time");
}
