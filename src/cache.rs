//! The public facade: a thread-safe irradiance cache.

use crate::algorithm::{CacheCore, wave};
use crate::config::CacheConfig;
use crate::error::{CacheError, ConfigError, QueryError};
use crate::geometry::Aabb;
use crate::index::{Octree, RecordIndex};
use crate::mode::CacheMode;
use crate::outcome::Outcome;
use crate::query::{CacheQuery, QueryPoint};
use crate::record::{Record, RecordId};
use crate::sampler::{HemisphereEstimate, HemisphereSampler};
use crate::stats::CacheStats;
use crate::store::Interpolation;
use crate::weight::{WeightFunction, Weighting};

/// A thread-safe irradiance cache: records, octree, insertion heuristics and weighting.
///
/// All operations take `&self`, so renderers can call it from many (rayon) threads at
/// once. Lookups read through a per-thread shard of a reader-sharded lock and never
/// contend with each other; an insertion briefly excludes lookups while it links the record
/// and runs neighbor clamping. Hemisphere sampling, the expensive part of a miss, runs
/// outside any lock.
///
/// `W` is the weight function ([`Weighting`] by default, or your own [`WeightFunction`]).
///
/// ```
/// use irradiance_cache::{Aabb, CacheMode, HemisphereEstimate, IrradianceCache, QueryPoint};
/// use irradiance_cache::glam::Vec3;
///
/// let cache = IrradianceCache::builder(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)))
///     .build()
///     .unwrap();
/// // The renderer's estimator: here a uniform environment of radiance 1 (E = π) whose
/// // geometry is 5 units away.
/// let mut sampler =
///     |_: &QueryPoint| HemisphereEstimate::uniform(Vec3::splat(std::f32::consts::PI), 5.0);
///
/// let point = QueryPoint::new(Vec3::new(5.0, 5.0, 0.0), Vec3::Z).with_pixel_size(0.01);
/// let first = cache.get_or_insert_with(&point, &mut sampler).unwrap();
/// assert!(!first.is_hit());
/// // A neighbouring point interpolates the record instead of sampling again.
/// let near = QueryPoint::new(Vec3::new(5.01, 5.0, 0.0), Vec3::Z).with_pixel_size(0.01);
/// let second = cache.get_or_insert_with(&near, &mut sampler).unwrap();
/// assert!(second.is_hit());
/// assert_eq!(second.irradiance(), Vec3::splat(std::f32::consts::PI));
///
/// // Second pass: larger footprints, no more inserts.
/// cache.set_mode(CacheMode::InterpolateAndSample);
/// assert_eq!(cache.stats().records, 1);
/// ```
pub struct IrradianceCache<W = Weighting> {
    core: CacheCore<W, Octree>,
}

impl<W: std::fmt::Debug> std::fmt::Debug for IrradianceCache<W> {
    /// The configuration, bounds, mode and statistics; not the records (see
    /// [`IrradianceCache::records`]).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let core = &self.core;
        let records = core.inner.read().store.len();
        f.debug_struct("IrradianceCache")
            .field("config", &core.config)
            .field("bounds", &core.bounds)
            .field("mode", &core.mode())
            .field("records", &records)
            .field("stats", &core.stats.snapshot(records as u64))
            .finish_non_exhaustive()
    }
}

impl<W: WeightFunction> IrradianceCache<W> {
    /// An empty cache for a scene inside `bounds` (its longest edge is the scene size that
    /// world-space spacing limits refer to), over an octree with the default
    /// [`OctreeParams`](crate::config::OctreeParams).
    ///
    /// # Errors
    /// [`ConfigError`] for invalid bounds or parameters.
    pub fn new(bounds: Aabb, config: CacheConfig<W>) -> Result<Self, ConfigError> {
        Self::with_index(bounds, config, Octree::with_bounds(bounds))
    }

    /// [`new`](Self::new) over a given empty octree (the builder's parameters).
    pub(crate) fn with_index(
        bounds: Aabb,
        config: CacheConfig<W>,
        index: Octree,
    ) -> Result<Self, ConfigError> {
        let core = CacheCore::new(bounds, config, index)?;
        Ok(Self { core })
    }

    /// The state behind the facade, for the crate's own tests.
    #[cfg(test)]
    pub(crate) fn core(&self) -> &CacheCore<W, Octree> {
        &self.core
    }

    /// The configuration.
    pub fn config(&self) -> &CacheConfig<W> {
        &self.core.config
    }

    /// The scene bounds given at construction.
    pub fn scene_bounds(&self) -> Aabb {
        self.core.bounds
    }

    /// The scene size S (longest edge of the scene bounds).
    pub fn scene_size(&self) -> f32 {
        self.core.scene_size
    }

    /// The current mode.
    pub fn mode(&self) -> CacheMode {
        self.core.mode()
    }

    /// Switches the mode (e.g. between the two passes); takes effect for later calls.
    pub fn set_mode(&self, mode: CacheMode) {
        self.core.set_mode(mode);
    }

    /// The accuracy lookups use in `mode`: a, or a · multiplier in the second-pass modes.
    pub fn lookup_accuracy(&self, mode: CacheMode) -> f32 {
        self.core.lookup_accuracy(mode)
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.core.len()
    }

    /// Whether the cache holds no record.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A snapshot of the statistics.
    pub fn stats(&self) -> CacheStats {
        self.core.stats()
    }

    /// Resets every counter (the record count stays).
    pub fn reset_stats(&self) {
        self.core.stats.reset();
    }

    /// A copy of every record, indexed by [`RecordId::index`].
    pub fn records(&self) -> Vec<Record> {
        self.core.records()
    }

    /// Interpolates the cache at a query with the current mode's accuracy.
    ///
    /// `Ok(None)` is a miss: no record covers the point.
    ///
    /// # Errors
    /// [`QueryError`] for a non-finite position or a degenerate normal.
    pub fn lookup<Q: CacheQuery + ?Sized>(
        &self,
        query: &Q,
    ) -> Result<Option<Interpolation>, QueryError> {
        let point = QueryPoint::from_query(query)?;
        Ok(self.core.lookup(&point))
    }

    /// Interpolates at a point with an explicit accuracy, clamped to at most
    /// [`CacheConfig::max_lookup_accuracy`] (records are indexed for that support), with the
    /// contrast rule of a second pass.
    ///
    /// The point is checked and sanitised like [`lookup`](Self::lookup)'s query
    /// ([`QueryPoint::from_query`]), so a hand-built point with a non-unit normal is
    /// normalised.
    ///
    /// # Errors
    /// [`QueryError`] for a non-finite position or a degenerate normal;
    /// [`QueryError::InvalidAccuracy`] for an accuracy that is NaN, infinite, zero or negative.
    pub fn lookup_with_accuracy(
        &self,
        point: &QueryPoint,
        accuracy: f32,
    ) -> Result<Option<Interpolation>, QueryError> {
        let point = QueryPoint::from_query(point)?;
        self.core.lookup_with_accuracy(&point, accuracy)
    }

    /// Turns an estimate at a query into a record with the insertion heuristics and
    /// neighbor clamping, and inserts it, whatever the mode.
    ///
    /// # Errors
    /// [`CacheError::Query`] for a bad query, [`CacheError::Estimate`] for an estimate with
    /// NaN or infinite irradiance, a NaN distance or no ray left
    /// ([`EstimateError::NoValidRays`](crate::EstimateError::NoValidRays): every ray of the
    /// sampler dropped), [`CacheError::Full`] at 2³² − 1 records.
    ///
    /// A panic in the weight function during the insertion leaves the cache as it was: every
    /// call of it happens before the first change.
    pub fn insert<Q: CacheQuery + ?Sized>(
        &self,
        query: &Q,
        estimate: &HemisphereEstimate,
    ) -> Result<RecordId, CacheError> {
        let point = QueryPoint::from_query(query)?;
        self.core.insert(&point, estimate)
    }

    /// Inserts a finished record as it is (no spacing heuristics), e.g. one loaded from a
    /// cache file. Neighbor clamping, if configured, still runs against the records already
    /// cached, so merged caches keep its invariant.
    ///
    /// # Errors
    /// [`CacheError::InvalidRecord`] if the record breaks an invariant
    /// ([`Record::validate`]), [`CacheError::Full`] at 2³² − 1 records.
    pub fn insert_record(&self, record: Record) -> Result<RecordId, CacheError> {
        self.core.insert_record(record)
    }

    /// Looks the query up; on a miss, samples with `sampler` (outside any lock) and, unless
    /// the mode is [`CacheMode::InterpolateAndSample`], inserts the new record.
    ///
    /// # Errors
    /// As [`insert`](Self::insert); the sampler is not called for a bad query.
    pub fn get_or_insert_with<Q: CacheQuery + ?Sized, S: HemisphereSampler + ?Sized>(
        &self,
        query: &Q,
        sampler: &mut S,
    ) -> Result<Outcome, CacheError> {
        let point = QueryPoint::from_query(query)?;
        self.core.get_or_insert_with(&point, sampler)
    }

    /// [`get_or_insert_with`](Self::get_or_insert_with) with a sampler many threads share
    /// through `&`, such as a [`SamplerPool`](crate::sampler::SamplerPool): anything whose
    /// shared reference is a [`HemisphereSampler`].
    ///
    /// # Errors
    /// As [`insert`](Self::insert); the sampler is not called for a bad query.
    pub fn get_or_insert_with_shared<Q, P>(
        &self,
        query: &Q,
        samplers: &P,
    ) -> Result<Outcome, CacheError>
    where
        Q: CacheQuery + ?Sized,
        P: ?Sized,
        for<'a> &'a P: HemisphereSampler,
    {
        self.get_or_insert_with(query, &mut { samplers })
    }

    /// Answers a batch ("wave") of queries deterministically: the same cache and the same
    /// answers whatever the number of threads.
    ///
    /// 1. every query is looked up against the cache as it was before the wave;
    /// 2. the misses are sampled, in parallel with the `rayon` feature — each with a sampler
    ///    from `make_sampler` (one per worker), which must itself be deterministic per point;
    /// 3. unless the mode is [`CacheMode::InterpolateAndSample`], the new records are
    ///    inserted one by one in the order of `queries` (neighbor clamping is
    ///    order-dependent, so the order is fixed), skipping those that the records inserted
    ///    before them already cover;
    /// 4. each miss is then answered by interpolating the updated cache.
    ///
    /// A first pass made of waves in a fixed pixel order ([`crate::passes`]) thus builds a
    /// bit-identical cache with 1 or 64 threads. A miss that records inserted earlier in the
    /// same wave already cover is answered from them and not inserted, as in a sequential
    /// pass (its sample is counted in [`CacheStats::redundant_samples`]); orders that spread
    /// each wave over the image, such as best-candidate, waste few samples.
    pub fn fill_wave<Q, S, F>(
        &self,
        queries: &[Q],
        make_sampler: F,
    ) -> Vec<Result<Outcome, CacheError>>
    where
        Q: CacheQuery + Sync,
        S: HemisphereSampler,
        F: Fn() -> S + Sync,
    {
        wave::fill_wave(&self.core, queries, make_sampler)
    }
}
