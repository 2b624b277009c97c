//! # irradiance-cache
//!
//! Irradiance caching (Ward, Rubinstein & Clear 1988) for any CPU ray tracer, with the
//! production heuristics collected in the SIGGRAPH 2008 class *Practical Global
//! Illumination with Irradiance Caching* (Křivánek, Gautron, Ward, Jensen, Tabellion,
//! Christensen):
//!
//! * record spacing from the harmonic-mean or minimum ray length, limited by the
//!   translational gradient and clamped to \[Rmin, Rmax\] in world space or in projected
//!   pixels ([`config::SpacingConfig`]);
//! * Hessian-based error control with elliptical records (Schwarzhaupt, Jensen & Jarosz
//!   2012) as an alternative to the split sphere ([`config::ErrorControl`]);
//! * neighbor clamping on the unclamped radius;
//! * Ward–Heckbert rotational and translational gradients ([`record::Record::extrapolate`]);
//! * Ward's weight and bounded weights that vanish at the record's border
//!   ([`config::Weighting`]);
//! * a PBRT-style octree whose lookups walk a single path ([`config::OctreeParams`]);
//! * a thread-safe facade with two-pass modes and statistics ([`IrradianceCache`]);
//! * first-pass pixel orders ([`passes`]), last-query reuse and a reprojection hook for
//!   motion blur ([`query`]);
//! * versioned, checksummed cache files with parameter fingerprints, atomic saves and
//!   deterministic merges ([`persist`]).
//!
//! The crate root holds the names a tracer needs; [`config`] the types of the configuration's
//! fields. The internals (record store, spatial indices, neighbor clamping, the Hessian's
//! derivatives) are private; the `internals` cargo feature makes them public for this crate's
//! own tests and benchmarks, without semver guarantees.
//!
//! The renderer supplies shading points ([`CacheQuery`]) and a hemisphere estimator
//! ([`HemisphereSampler`]); the cache decides when to sample and interpolates otherwise.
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
//!     let x = -0.5 + i as f32 / 100.0;
//!     let shading = QueryPoint::new(Vec3::new(x, 0.0, 0.0), Vec3::Z);
//!     let outcome = cache.get_or_insert_with(&shading, &mut sampler)?;
//!     assert!(outcome.irradiance().is_finite());
//!     sampled += usize::from(!outcome.is_hit());
//! }
//! // Most points were interpolated, not sampled.
//! assert_eq!(cache.len(), sampled);
//! assert!(cache.stats().hits > 50);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## A tracer with its own vector types
//!
//! Positions, normals and radiances go in as anything that converts to `[f32; 3]`: every
//! glam version, nalgebra, cgmath and ultraviolet vectors and `mint` types do, so a tracer
//! on another math library (or another glam) passes its own values. What comes back
//! ([`SampleRay`]'s fields, irradiances) is this crate's [`glam::Vec3`]; `.to_array()` turns
//! it into yours. [`sampler::SamplerPool`] gives each render thread its own sampler.
//!
//! ```
//! use irradiance_cache::{Aabb, CacheQuery, IrradianceCache, RayCaster, SampleRay};
//! use irradiance_cache::{SampleResult, StratifiedParams, StratifiedSampler};
//!
//! // The tracer's own vector type (think `glam` 0.32's `Vec3` or nalgebra's `Vector3`).
//! #[derive(Clone, Copy, Debug, PartialEq)]
//! struct V3 { x: f32, y: f32, z: f32 }
//! impl From<V3> for [f32; 3] {
//!     fn from(v: V3) -> Self { [v.x, v.y, v.z] }
//! }
//! impl From<[f32; 3]> for V3 {
//!     fn from([x, y, z]: [f32; 3]) -> Self { V3 { x, y, z } }
//! }
//!
//! // Its scene: a grey wall at x = 1 next to a floor point, under a white sky.
//! #[derive(Clone)]
//! struct Scene { wall: V3, sky: V3 }
//! impl RayCaster for Scene {
//!     fn trace(&self, ray: &SampleRay) -> SampleResult {
//!         let (o, d) = (V3::from(ray.origin.to_array()), V3::from(ray.direction.to_array()));
//!         if d.x > 0.0 {
//!             SampleResult::hit((1.0 - o.x) / d.x, self.wall)
//!         } else {
//!             SampleResult::escaped(self.sky)
//!         }
//!     }
//! }
//!
//! // Its hit record, described to the cache (or fill a `QueryPoint::new(p, n)` instead).
//! struct Hit { p: V3, n: V3, pixel_size: f32 }
//! impl CacheQuery for Hit {
//!     fn position(&self) -> [f32; 3] { self.p.into() }
//!     fn normal(&self) -> [f32; 3] { self.n.into() }
//!     fn projected_pixel_size(&self) -> Option<f32> { Some(self.pixel_size) }
//! }
//!
//! let scene = Scene { wall: V3 { x: 0.2, y: 0.2, z: 0.2 }, sky: V3 { x: 1.0, y: 1.0, z: 1.0 } };
//! let bounds = Aabb::from_points([V3 { x: -1.0, y: -1.0, z: 0.0 }, V3 { x: 1.0, y: 1.0, z: 1.0 }])
//!     .expect("two points");
//! let cache = IrradianceCache::builder(bounds).build()?;
//! let samplers = StratifiedSampler::per_thread(scene, StratifiedParams::default())?;
//! let up = V3 { x: 0.0, y: 0.0, z: 1.0 };
//! std::thread::scope(|s| {
//!     for t in 0..2 {
//!         let (cache, samplers) = (&cache, &samplers);
//!         s.spawn(move || {
//!             let p = V3 { x: -0.5 + 0.01 * t as f32, y: 0.0, z: 0.0 };
//!             let hit = Hit { p, n: up, pixel_size: 0.01 };
//!             let e = cache.get_or_insert_with(&hit, &mut &*samplers).unwrap();
//!             let e = V3::from(e.irradiance().to_array());
//!             // Part sky (π), part wall (0.2 π).
//!             assert!(e.x > 0.2 * std::f32::consts::PI && e.x < std::f32::consts::PI);
//!         });
//!     }
//! });
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! See `docs/design.md` for the module map and the formulas of the insertion pipeline, and
//! `docs/integration.md` for linking the crate into an existing tracer.
#![deny(missing_docs)]
// `!(x < y)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// Declares modules that are public with the `internals` cargo feature (for this crate's
/// tests and benchmarks; not covered by semantic versioning) and private otherwise. Without
/// the feature, items only those tests reach are unused, hence `allow(dead_code)`.
macro_rules! internal_modules {
    ($($name:ident),* $(,)?) => {$(
        #[cfg(feature = "internals")]
        pub mod $name;
        #[cfg(not(feature = "internals"))]
        #[allow(dead_code, unused_imports)]
        mod $name;
    )*};
}

mod builder;
pub mod config;
mod estimate;
pub mod passes;
pub mod persist;
pub mod query;
pub mod record;
mod rng;
pub mod sampler;
mod sync;
internal_modules!(
    brightness, cache, error, geometry, index, neighbor, spacing, stats, store, weight
);

pub use glam;

// The names a tracer needs (25); configuration types are in [`config`].
pub use builder::CacheBuilder;
pub use cache::{CacheMode, IrradianceCache, Outcome};
pub use config::CacheConfig;
pub use error::{CacheError, ConfigError, EstimateError, QueryError};
pub use estimate::HemisphereEstimate;
pub use geometry::Aabb;
pub use persist::{CacheFile, PersistError};
pub use query::{CacheQuery, QueryPoint, QueryReuse, Reprojection};
pub use sampler::{
    HemisphereSampler, RayCaster, SampleRay, SampleResult, StratifiedParams, StratifiedSampler,
};
pub use stats::CacheStats;
pub use store::Interpolation;
