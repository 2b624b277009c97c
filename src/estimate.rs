//! What a hemisphere sampler reports and a record is made from: the data types shared by
//! the samplers ([`crate::sampler`]) and the insertion heuristics ([`crate::spacing`]).

use glam::Vec3;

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
    /// Number of rays the estimate is made from: cast (of the final hemisphere, without
    /// those below the geometric surface) and not dropped.
    pub ray_count: u32,
    /// Rays dropped (a NaN or infinite radiance channel, or a NaN distance: a ray the caster
    /// could not trace) or sanitised (a negative radiance channel read as 0, a negative
    /// distance as 0). An estimate with such rays is counted in
    /// [`CacheStats::sanitised_estimates`](crate::CacheStats::sanitised_estimates); one with
    /// invalid samples and a `ray_count` of 0 is refused
    /// ([`EstimateError::NoValidRays`](crate::EstimateError::NoValidRays)).
    pub invalid_samples: u32,
    /// The point touched another surface and the hemisphere was sampled again from beside
    /// it ([`StratifiedParams::contact_pixels`](crate::sampler::StratifiedParams::contact_pixels));
    /// the estimate is the moved one if that left the contact, else the first.
    pub contact_resampled: bool,
    /// The tangent-plane Hessian of the relative irradiance, for Hessian-based error control
    /// (`hessian`); `None` when the sampler does not compute it. When present,
    /// `translational_gradient` is the occlusion-aware gradient computed with it.
    pub hessian: Option<TangentHessian>,
}

impl HemisphereEstimate {
    /// An estimate of constant irradiance with no gradients, all rays at `distance`.
    #[must_use]
    pub fn uniform(irradiance: impl Into<[f32; 3]>, distance: f32) -> Self {
        Self {
            irradiance: crate::geometry::vec3(irradiance),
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

/// The second-order description of the irradiance at a record, in its tangent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentHessian {
    /// Unit tangent along the first eigenvector.
    pub major_axis: Vec3,
    /// Unit tangent along the second eigenvector (normal × `major_axis`).
    pub minor_axis: Vec3,
    /// Eigenvalue along `major_axis`, the smaller in magnitude (the irradiance changes
    /// slowest along it, so the validity region is longest there).
    pub major_eigenvalue: f32,
    /// Eigenvalue along `minor_axis`, the larger in magnitude.
    pub minor_eigenvalue: f32,
}
