//! What produces a new record: hemisphere sampling at a shading point.
//!
//! [`HemisphereSampler`] is the renderer-agnostic interface; the cache calls it on a miss.
//! Closures `FnMut(&QueryPoint) -> HemisphereEstimate` implement it, so any renderer can
//! plug in its own estimator. [`StratifiedSampler`] is the built-in one: Ward–Heckbert
//! stratified sampling with gradients, driven by the renderer's [`RayCaster`].

mod grid;
mod hessian;
mod pool;
mod stratified;
mod trace_colour;

pub use crate::estimate::{HemisphereEstimate, TangentHessian};
/// The sampler's own tools, for a ray caster that wants the same: [`Pcg32`] seeded from
/// [`SampleRay::seed`] (with [`mix64`] to derive further seeds) keeps a renderer's own random
/// decisions reproducible per record, and [`tangent_frame`] is the frame the grid is laid out in.
pub use crate::geometry::tangent_frame;
pub use crate::rng::{Pcg32, mix64};

pub use grid::{HemisphereCell, HemisphereGrid};
pub use hessian::{OcclusionDerivatives, occlusion_derivatives};
pub use pool::SamplerPool;
pub use stratified::{RayCaster, SampleRay, SampleResult, StratifiedParams, StratifiedSampler};
pub use trace_colour::{FirstHit, TraceColour};

use crate::query::QueryPoint;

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
