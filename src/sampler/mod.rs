//! What produces a new record: hemisphere sampling at a shading point.
//!
//! [`HemisphereSampler`] is the renderer-agnostic interface; the cache calls it on a miss.
//! Closures `FnMut(&QueryPoint) -> HemisphereEstimate` implement it, so any renderer can
//! plug in its own estimator. [`StratifiedSampler`] is the built-in one: Ward–Heckbert
//! stratified sampling with gradients, driven by the renderer's [`RayCaster`].

pub mod hessian;
pub mod rng;
pub mod stratified;

pub use hessian::TangentHessian;
pub use rng::Pcg32;
pub use stratified::{
    HemisphereCell, HemisphereGrid, RayCaster, SampleRay, SampleResult, StratifiedParams,
    StratifiedSampler,
};

use glam::Vec3;

use crate::query::QueryPoint;
use crate::record::Gradient;

/// A hemisphere estimate at one point: everything a new record is made from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemisphereEstimate {
    /// Irradiance E (RGB).
    pub irradiance: Vec3,
    /// Rotational gradient ∇r E, one vector per channel.
    pub rotational_gradient: Gradient,
    /// Translational gradient ∇t E, one vector per channel.
    pub translational_gradient: Gradient,
    /// Harmonic mean of the ray lengths, N / Σ 1/dᵢ; escaped rays count as 1/∞ = 0, so it is
    /// `f32::INFINITY` when every ray escaped.
    pub harmonic_mean_distance: f32,
    /// Shortest ray length (rays near the tangent plane excluded), `f32::INFINITY` when every
    /// ray escaped.
    pub minimum_distance: f32,
    /// Number of rays cast (of the final hemisphere, without those below the geometric
    /// surface).
    pub ray_count: u32,
    /// Rays whose radiance or distance had to be sanitised (NaN, infinite or negative).
    pub invalid_samples: u32,
    /// The point touched another surface and the hemisphere was sampled again from beside
    /// it ([`StratifiedParams::contact_pixels`](stratified::StratifiedParams::contact_pixels)).
    pub contact_resampled: bool,
    /// The tangent-plane Hessian of the relative irradiance, for Hessian-based error control
    /// ([`hessian`]); `None` when the sampler does not compute it. When present,
    /// `translational_gradient` is the occlusion-aware gradient computed with it.
    pub hessian: Option<TangentHessian>,
}

impl HemisphereEstimate {
    /// An estimate of constant irradiance with no gradients, all rays at `distance`.
    pub fn uniform(irradiance: Vec3, distance: f32) -> Self {
        Self {
            irradiance,
            rotational_gradient: [Vec3::ZERO; 3],
            translational_gradient: [Vec3::ZERO; 3],
            harmonic_mean_distance: distance,
            minimum_distance: distance,
            ray_count: 0,
            invalid_samples: 0,
            contact_resampled: false,
            hessian: None,
        }
    }
}

/// Produces the estimate for a new record at a shading point.
///
/// The cache calls [`sample`](Self::sample) only on a miss, outside its locks, so a sampler
/// may be as slow as it needs. Implementations must be deterministic for a given point if the
/// renderer wants reproducible caches (seed their RNG from the point).
pub trait HemisphereSampler {
    /// Samples the hemisphere above `point` (unit normal, finite position).
    fn sample(&mut self, point: &QueryPoint) -> HemisphereEstimate;
}

impl<F: FnMut(&QueryPoint) -> HemisphereEstimate> HemisphereSampler for F {
    fn sample(&mut self, point: &QueryPoint) -> HemisphereEstimate {
        self(point)
    }
}

/// A test double: returns the same estimate everywhere and counts its calls.
#[derive(Clone, Debug)]
pub struct FixedSampler {
    /// The estimate returned for every point.
    pub estimate: HemisphereEstimate,
    /// How many times [`HemisphereSampler::sample`] was called.
    pub calls: u64,
}

impl FixedSampler {
    /// A sampler that always answers `estimate`.
    pub fn new(estimate: HemisphereEstimate) -> Self {
        Self { estimate, calls: 0 }
    }
}

impl HemisphereSampler for FixedSampler {
    fn sample(&mut self, _point: &QueryPoint) -> HemisphereEstimate {
        self.calls += 1;
        self.estimate
    }
}
