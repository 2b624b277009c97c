//! Sampling warps, a shading frame and small colour helpers.
//!
//! Every warp maps a uniform point of the unit square to a direction or a point and states
//! its density, so that estimators can divide by it and MIS can compare strategies.

use std::f32::consts::{FRAC_1_PI, TAU};

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::sampler::tangent_frame;

/// Two uniform numbers in \[0, 1).
pub fn next_2d(rng: &mut Pcg32) -> Vec2 {
    Vec2::new(rng.next_f32(), rng.next_f32())
}

/// A Kronecker (R_d) sequence: point i is frac(s + i·α) with αₖ = φ_d⁻ᵏ, φ_d the positive
/// root of x^(d+1) = x + 1 (Roberts 2018, the generalised golden ratio). Every prefix of it is
/// well spread in all `D` dimensions, so any sample count — not only squares — is stratified,
/// and a sampler that stops early keeps what it has. The random shift s (Cranley–Patterson
/// rotation) makes each estimate unbiased.
#[derive(Clone, Copy, Debug)]
pub struct Kronecker<const D: usize> {
    shift: [f64; D],
    alpha: [f64; D],
}

impl<const D: usize> Kronecker<D> {
    /// αₖ = φ_d⁻ᵏ: φ₂ the plastic number, φ₄ = 1.1673…, others by Newton's method on
    /// x^(d+1) − x − 1 (this runs for every pixel's and every hit's sequence).
    fn alpha() -> [f64; D] {
        let phi = match D {
            2 => 1.324_717_957_244_746,
            4 => 1.167_303_978_261_418_7,
            _ => {
                let mut phi = 1.5_f64;
                for _ in 0..16 {
                    let f = phi.powi(D as i32 + 1) - phi - 1.0;
                    let df = (D as f64 + 1.0) * phi.powi(D as i32) - 1.0;
                    phi -= f / df;
                }
                phi
            }
        };
        std::array::from_fn(|k| phi.powi(-(k as i32 + 1)))
    }

    /// A sequence with a random shift from `rng`.
    pub fn new(rng: &mut Pcg32) -> Self {
        Self {
            shift: std::array::from_fn(|_| f64::from(rng.next_f32())),
            alpha: Self::alpha(),
        }
    }

    /// Point `i`, every coordinate in \[0, 1).
    pub fn point(&self, i: u32) -> [f32; D] {
        std::array::from_fn(|k| {
            let x = (self.shift[k] + f64::from(i) * self.alpha[k]).fract() as f32;
            // f64 → f32 can round 0.99999999 up to 1.
            x.min(1.0 - f32::EPSILON / 2.0)
        })
    }
}

/// An orthonormal frame `(t, b, n)` around a unit normal.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub tangent: Vec3,
    pub bitangent: Vec3,
    pub normal: Vec3,
}

impl Frame {
    /// The frame of Duff et al. (JCGT 2017) around `normal` (unit length).
    pub fn new(normal: Vec3) -> Self {
        let (tangent, bitangent) = tangent_frame(normal);
        Self {
            tangent,
            bitangent,
            normal,
        }
    }

    /// A local direction (z along the normal) in world space.
    pub fn to_world(self, v: Vec3) -> Vec3 {
        self.tangent * v.x + self.bitangent * v.y + self.normal * v.z
    }
}

/// Cosine-weighted hemisphere around +z (Malley's method): p(ω) = cos θ / π.
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let r = u.x.sqrt();
    let (sin_phi, cos_phi) = (TAU * u.y).sin_cos();
    Vec3::new(r * cos_phi, r * sin_phi, (1.0 - u.x).max(0.0).sqrt())
}

/// Density of [`cosine_hemisphere`] for a direction with cosine `cos_theta` to the axis.
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) * FRAC_1_PI
}

/// A Phong lobe cosⁿ α around +z: cos α = u₁^(1/(n+1)), p(ω) = (n+1)/(2π) · cosⁿ α.
pub fn phong_lobe(u: Vec2, exponent: f32) -> Vec3 {
    let cos_alpha = u.x.powf(1.0 / (exponent + 1.0));
    let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
    let (sin_phi, cos_phi) = (TAU * u.y).sin_cos();
    Vec3::new(sin_alpha * cos_phi, sin_alpha * sin_phi, cos_alpha)
}

/// Density of [`phong_lobe`] at a direction whose cosine to the lobe axis is `cos_alpha`.
pub fn phong_lobe_pdf(cos_alpha: f32, exponent: f32) -> f32 {
    if cos_alpha <= 0.0 {
        return 0.0;
    }
    (exponent + 1.0) / TAU * cos_alpha.powf(exponent)
}

/// Uniform directions in a cone of half-angle θmax around +z:
/// cos θ = 1 − u₁ (1 − cos θmax), p(ω) = 1 / (2π (1 − cos θmax)).
pub fn uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let cos_theta = 1.0 - u.x * (1.0 - cos_max);
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let (sin_phi, cos_phi) = (TAU * u.y).sin_cos();
    Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta)
}

/// Density of [`uniform_cone`] inside the cone.
pub fn uniform_cone_pdf(cos_max: f32) -> f32 {
    1.0 / (TAU * (1.0 - cos_max))
}

/// Uniform barycentrics on a triangle (Turk 1990): b₀ = 1 − √u₁, b₁ = u₂ √u₁; the point
/// b₀ v₀ + b₁ v₁ + (1 − b₀ − b₁) v₂ has density 1/area.
pub fn uniform_triangle(u: Vec2) -> (f32, f32) {
    let su = u.x.sqrt();
    (1.0 - su, u.y * su)
}

/// Veach's power heuristic (β = 2) for the strategy of density `a` against `b`.
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 { a2 / (a2 + b2) } else { 0.0 }
}

/// Rec. 709 luminance.
pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// Mirror reflection of `wo` (pointing away from the surface) about `n`: 2(n·ωo)n − ωo.
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(wo) * n - wo
}

/// Area of a triangle.
pub fn triangle_area(v: &[Vec3; 3]) -> f32 {
    0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length()
}
