//! # irradiance-cache
//!
//! Irradiance caching (Ward, Rubinstein & Clear 1988) for any CPU ray tracer, with the
//! production heuristics of the SIGGRAPH 2008 class *Practical Global Illumination with
//! Irradiance Caching* (Křivánek et al.): gradients, neighbor clamping, bounded weights,
//! Hessian-based error control, a PBRT-style octree, two-pass modes, cache files.
//!
//! The renderer supplies shading points ([`CacheQuery`]) and a hemisphere estimator
//! ([`HemisphereSampler`], or the built-in [`StratifiedSampler`] over its [`RayCaster`]); the
//! cache decides when to sample and interpolates otherwise. The crate root holds the names a
//! tracer needs; [`config`] the types of the configuration's fields.
//!
//! ```
//! use irradiance_cache::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint};
//! use irradiance_cache::glam::Vec3;
//!
//! let cache = IrradianceCache::builder(Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)))
//!     .accuracy(0.2)
//!     .build()?;
//! // Your estimator: trace rays over the hemisphere, report E, gradients and distances.
//! let mut sampler = |p: &QueryPoint| {
//!     let irradiance = Vec3::new(1.0, 0.8, 0.6) * (1.0 + 0.1 * p.position.x);
//!     HemisphereEstimate::uniform(irradiance, 0.5)
//! };
//! let mut sampled = 0;
//! for i in 0..100 {
//!     let shading = QueryPoint::new(Vec3::new(-0.5 + i as f32 / 100.0, 0.0, 0.0), Vec3::Z);
//!     let outcome = cache.get_or_insert_with(&shading, &mut sampler)?;
//!     sampled += usize::from(!outcome.is_hit());
//! }
//! // Most points were interpolated, not sampled.
//! assert_eq!(cache.len(), sampled);
//! assert!(cache.stats().hits > 50);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! `docs/design.md` maps the modules and gives the formulas; `docs/integration.md` links the
//! crate into an existing tracer, for three shapes of renderer: one that shades from a hit
//! (a [`RayCaster`] closure), one whose tracing function returns a colour
//! ([`sampler::TraceColour`]), and one that renders whole images from a per-pixel function
//! ([`passes::render_two_pass`]); a tracer on its own vector types: [`CacheQuery`].
#![deny(missing_docs)]
// `!(x < y)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod algorithm;
mod brightness;
mod builder;
mod cache;
pub mod config;
mod error;
mod estimate;
mod geometry;
mod index;
mod mode;
mod neighbor;
mod outcome;
pub mod passes;
pub mod persist;
pub mod query;
pub mod record;
mod rng;
pub mod sampler;
mod spacing;
mod stats;
mod store;
mod sync;
mod weight;

pub use glam;

// The names a tracer needs (25); configuration types are in [`config`].
pub use builder::CacheBuilder;
pub use cache::IrradianceCache;
pub use config::CacheConfig;
pub use error::{CacheError, ConfigError, EstimateError, QueryError};
pub use estimate::HemisphereEstimate;
pub use geometry::Aabb;
pub use mode::CacheMode;
pub use outcome::Outcome;
pub use persist::{CacheFile, PersistError};
pub use query::{CacheQuery, QueryPoint, QueryReuse, Reprojection};
pub use sampler::{
    HemisphereSampler, RayCaster, SampleRay, SampleResult, StratifiedParams, StratifiedSampler,
};
pub use stats::CacheStats;
pub use store::Interpolation;

/// docs/integration.md's code blocks, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/integration.md")]
mod integration_guide {}

/// README.md's code blocks, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
mod readme {}

/// Not part of the API, no semver: the spatial indices and the record store, for this
/// crate's own index benchmarks (`benches/index.rs`, `benches/insertion.rs`).
#[doc(hidden)]
pub mod __bench {
    pub use crate::index::{BruteForce, Octree, RecordIndex, SingleReferenceOctree};
    pub use crate::store::RecordStore;

    /// The id of the record at `index` (what a [`RecordIndex`] reports).
    pub fn record_id(index: u32) -> crate::record::RecordId {
        crate::record::RecordId(index)
    }
}
