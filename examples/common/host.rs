//! The host renderer of the three integration examples (`host_*.rs`) and of their test
//! (`tests/host_examples.rs`): a small path tracer written without the cache in mind.
//!
//! Scene: a grey ground plane (z = 0, diffuse albedo 0.5) and a unit sphere resting on it,
//! a coated material that reflects like a mirror (0.9) or diffusely (albedo 0.8), the lobe
//! picked at random at each hit; a sky reached only by bouncing (no light sampling). Its
//! path tracer continues paths with Russian roulette from the third vertex and caps them at
//! [`MAX_DEPTH`] vertices.
#![allow(dead_code)]

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::FirstHit;

/// The examples' image size and samples per pixel.
pub const WIDTH: u32 = 160;
pub const HEIGHT: u32 = 120;
pub const SPP: u32 = 4;

/// The most surface vertices of a path (the camera hit is vertex 1).
pub const MAX_DEPTH: u32 = 12;
/// Mirror reflectance and diffuse albedo of the sphere's two lobes, and the ground's albedo.
pub const MIRROR: f32 = 0.9;
pub const SPHERE_ALBEDO: f32 = 0.8;
pub const GROUND_ALBEDO: f32 = 0.5;
/// The probability of the sphere's mirror lobe.
pub const MIRROR_CHANCE: f32 = 0.5;

/// What a ray hit.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f32,
    pub position: Vec3,
    /// The surface's normal (geometric = shading here), facing out of the surface.
    pub normal: Vec3,
    pub sphere: bool,
    pub back_face: bool,
}

impl Hit {
    /// The diffuse albedo of the surface.
    pub fn albedo(&self) -> f32 {
        if self.sphere {
            SPHERE_ALBEDO
        } else {
            GROUND_ALBEDO
        }
    }
}

/// The host's random numbers: SplitMix64.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x853c_49e6_748f_ea9b)
    }
    pub fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The sky's radiance in direction `d`: brighter towards the zenith.
pub fn sky(d: Vec3) -> Vec3 {
    Vec3::new(0.6, 0.8, 1.0) * (1.0 + d.z.max(0.0))
}

/// The closest hit beyond `t > 1e-4`.
pub fn intersect(origin: Vec3, dir: Vec3) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    let t = -origin.z / dir.z;
    if dir.z != 0.0 && t > 1e-4 {
        let back_face = dir.z > 0.0;
        best = Some(Hit {
            t,
            position: origin + dir * t,
            normal: Vec3::Z,
            sphere: false,
            back_face,
        });
    }
    let oc = origin - Vec3::Z;
    let (b, c) = (oc.dot(dir), oc.length_squared() - 1.0);
    let disc = b * b - c;
    if disc > 0.0 {
        let root = disc.sqrt();
        let t = if -b - root > 1e-4 {
            -b - root
        } else {
            -b + root
        };
        if t > 1e-4 && best.is_none_or(|h| t < h.t) {
            let position = origin + dir * t;
            let normal = (position - Vec3::Z).normalize();
            let back_face = dir.dot(normal) > 0.0;
            best = Some(Hit {
                t,
                position,
                normal,
                sphere: true,
                back_face,
            });
        }
    }
    best
}

/// A cosine-distributed direction around `n`.
pub fn cosine_direction(n: Vec3, rng: &mut Rng) -> Vec3 {
    let (u, v) = (rng.next_f32(), rng.next_f32());
    let (r, phi) = (u.sqrt(), std::f32::consts::TAU * v);
    let (t, b) = n.any_orthonormal_pair();
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u).max(0.0).sqrt()).normalize()
}

/// The mirror direction of `d` about `n`.
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}

/// Picks the lobe at `hit` for a path arriving along `d`: the next direction and the
/// throughput factor, `None` for the diffuse lobe (whose direction the caller samples).
pub fn pick_lobe(hit: &Hit, d: Vec3, rng: &mut Rng) -> Option<(Vec3, f32)> {
    (hit.sphere && rng.next_f32() < MIRROR_CHANCE).then(|| (reflect(d, hit.normal), MIRROR))
}

/// The host's path tracer: radiance arriving at `origin` from `dir`, the ray's hit being
/// path vertex `depth` (1 for a camera ray). The first hit is reported to `first_hit`
/// (the denoiser's first-hit buffers want it too).
pub fn trace(origin: Vec3, dir: Vec3, depth: u32, rng: &mut Rng, first_hit: &mut FirstHit) -> Vec3 {
    let (mut origin, mut dir, mut beta) = (origin, dir, Vec3::ONE);
    for vertex in depth..=MAX_DEPTH {
        let Some(hit) = intersect(origin, dir) else {
            return beta * sky(dir);
        };
        if vertex == depth {
            first_hit.hit(hit.t, hit.back_face);
        }
        // A lobe picked at random; the diffuse one's weight is its albedo (cosine sampling).
        let (next, weight) = pick_lobe(&hit, dir, rng)
            .unwrap_or_else(|| (cosine_direction(hit.normal, rng), hit.albedo()));
        beta *= weight;
        // Russian roulette from the third vertex: survive with q = min(max β, 0.95), β /= q.
        if vertex >= 3 {
            let q = beta.max_element().min(0.95);
            if rng.next_f32() >= q {
                return Vec3::ZERO;
            }
            beta /= q;
        }
        (origin, dir) = (hit.position + hit.normal * 1e-4, next);
    }
    Vec3::ZERO
}

/// The shade-from-a-hit entry point: radiance leaving `hit` (path vertex `depth`) back
/// along `dir`, one lobe picked at random and the path continued by [`trace`].
pub fn shade(hit: &Hit, dir: Vec3, depth: u32, rng: &mut Rng) -> Vec3 {
    let (next, weight) = pick_lobe(hit, dir, rng)
        .unwrap_or_else(|| (cosine_direction(hit.normal, rng), hit.albedo()));
    let start = hit.position + hit.normal * 1e-4;
    weight * trace(start, next, depth + 1, rng, &mut FirstHit::default())
}

/// `shade` with its diffuse lobe left out, for a renderer that takes the diffuse lobe's
/// indirect light from elsewhere: the other lobes' radiance (the mirror traced with a
/// deterministic lobe split), and the diffuse lobe's weight (its share times its albedo).
pub fn shade_without_diffuse(hit: &Hit, dir: Vec3, depth: u32, rng: &mut Rng) -> (Vec3, f32) {
    if !hit.sphere {
        return (Vec3::ZERO, hit.albedo());
    }
    let start = hit.position + hit.normal * 1e-4;
    let mirror = trace(
        start,
        reflect(dir, hit.normal),
        depth + 1,
        rng,
        &mut FirstHit::default(),
    );
    (
        MIRROR_CHANCE * MIRROR * mirror,
        (1.0 - MIRROR_CHANCE) * hit.albedo(),
    )
}

/// Where a camera path reaches its first diffuse lobe ([`first_diffuse`]): at `hit`,
/// arriving along `dir` with throughput `beta` after `travelled` world units.
pub struct DiffuseVertex {
    pub beta: Vec3,
    pub hit: Hit,
    pub dir: Vec3,
    pub travelled: f32,
}

/// The camera path of pixel (x, y) with `rng` (a jittered camera ray, its lobes picked as
/// [`trace`] picks them) up to its first diffuse vertex, or the radiance it carried out of
/// the scene first: the host's camera loop, stopped where a renderer with an irradiance
/// cache takes over.
pub fn first_diffuse(
    camera: &Camera,
    x: u32,
    y: u32,
    rng: &mut Rng,
) -> Result<DiffuseVertex, Vec3> {
    let mut dir = camera.direction(x as f32 + rng.next_f32(), y as f32 + rng.next_f32());
    let (mut origin, mut beta, mut travelled) = (camera.eye, Vec3::ONE, 0.0);
    for _ in 1..MAX_DEPTH {
        let Some(hit) = intersect(origin, dir) else {
            return Err(beta * sky(dir));
        };
        travelled += hit.t;
        let Some((next, weight)) = pick_lobe(&hit, dir, rng) else {
            return Ok(DiffuseVertex {
                beta,
                hit,
                dir,
                travelled,
            });
        };
        (origin, dir, beta) = (hit.position + hit.normal * 1e-4, next, beta * weight);
    }
    Err(Vec3::ZERO)
}

/// The camera: a pinhole above the ground looking at the sphere.
pub struct Camera {
    pub width: u32,
    pub height: u32,
    pub eye: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
}

/// The horizontal field of view's tangent of half the angle.
const TAN_HALF_FOV: f32 = 0.5;

impl Camera {
    pub fn new(width: u32, height: u32) -> Self {
        let eye = Vec3::new(0.0, -3.5, 4.5);
        let forward = (Vec3::new(0.0, 0.0, 0.5) - eye).normalize();
        let right = forward.cross(Vec3::Z).normalize();
        Self {
            width,
            height,
            eye,
            forward,
            right,
            up: right.cross(forward),
        }
    }

    /// The unit direction through image point (x, y) in pixels (pixel centres at + 0.5).
    pub fn direction(&self, x: f32, y: f32) -> Vec3 {
        let scale = 2.0 * TAN_HALF_FOV / self.width as f32;
        let u = (x - 0.5 * self.width as f32) * scale;
        let v = (0.5 * self.height as f32 - y) * scale;
        (self.forward + self.right * u + self.up * v).normalize()
    }

    /// The angle one pixel subtends at the image centre.
    pub fn pixel_angle(&self) -> f32 {
        2.0 * TAN_HALF_FOV / self.width as f32
    }
}

/// A per-pixel, per-sample seed.
pub fn pixel_seed(x: u32, y: u32, sample: u32) -> u64 {
    (u64::from(y) << 40) ^ (u64::from(x) << 20) ^ u64::from(sample)
}

/// The host's own image, `spp` jittered paths per pixel: the mean over pixels and channels
/// and its standard error (from the spread of the paths).
pub fn path_traced(camera: &Camera, spp: u32) -> (f64, f64) {
    let (mut sum, mut sum_sq) = (0.0f64, 0.0f64);
    for y in 0..camera.height {
        for x in 0..camera.width {
            for s in 0..spp {
                let mut rng = Rng::new(pixel_seed(x, y, s) ^ 0x7ac3);
                let (jx, jy) = (rng.next_f32(), rng.next_f32());
                let dir = camera.direction(x as f32 + jx, y as f32 + jy);
                let l = trace(camera.eye, dir, 1, &mut rng, &mut FirstHit::default());
                let l = f64::from(l.element_sum()) / 3.0;
                (sum, sum_sq) = (sum + l, sum_sq + l * l);
            }
        }
    }
    let n = f64::from(camera.width * camera.height * spp);
    let mean = sum / n;
    (mean, ((sum_sq / n - mean * mean).max(0.0) / n).sqrt())
}

/// The mean over pixels and channels.
pub fn mean(image: &[Vec3]) -> f64 {
    image
        .iter()
        .map(|c| f64::from(c.element_sum()) / 3.0)
        .sum::<f64>()
        / image.len() as f64
}

/// An example's `main`: its cached render (`render(camera, spp, seed)` → the image and the
/// statistics of its two passes) beside the host's own path tracing, each timed.
pub fn compare_with_path_tracing<S: std::fmt::Debug>(
    render: impl FnOnce(&Camera, u32, u64) -> Result<(Vec<Vec3>, S, S), Box<dyn std::error::Error>>,
) -> Result<(), Box<dyn std::error::Error>> {
    let (camera, spp) = (Camera::new(WIDTH, HEIGHT), SPP);
    let start = std::time::Instant::now();
    let (image, first_pass, image_pass) = render(&camera, spp, 0)?;
    println!(
        "with the cache: mean {:.4} in {:.2?}",
        mean(&image),
        start.elapsed()
    );
    let start = std::time::Instant::now();
    let (path_mean, error) = path_traced(&camera, spp);
    println!(
        "path traced: mean {path_mean:.4} ± {error:.4} in {:.2?}",
        start.elapsed()
    );
    println!("first pass {first_pass:?}\nimage pass {image_pass:?}");
    Ok(())
}
