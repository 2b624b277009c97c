//! The public facade: a thread-safe irradiance cache.

use std::sync::atomic::{AtomicU8, Ordering};

use glam::Vec3;

use crate::brightness::{RECORD_MEAN_MIN_RECORDS, ReferenceIrradiance, brightness_scale};
use crate::config::CacheConfig;
use crate::error::{CacheError, ConfigError, QueryError};
use crate::geometry::Aabb;
use crate::index::{Octree, RecordIndex};
use crate::neighbor::{ClampReport, ClampScratch, clamp_new_record, propagate};
use crate::query::{CacheQuery, Contributors, QueryPoint};
use crate::record::{GradientTerms, Record, RecordId};
use crate::sampler::{HemisphereEstimate, HemisphereSampler};
use crate::spacing::prepare_record;
use crate::stats::{CacheStats, Counter, StatsCounters};
use crate::store::{Interpolation, RecordStore};
use crate::sync::ShardedRwLock;
use crate::weight::{WeightFunction, WeightVisitor, Weighting};

/// What a lookup may do, switchable between passes through `&self`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u8)]
#[non_exhaustive]
pub enum CacheMode {
    /// First pass (or one-pass rendering): lookups at accuracy a; misses are sampled and
    /// inserted.
    #[default]
    Fill = 0,
    /// Second pass: lookups at a · second-pass multiplier; a miss is sampled and inserted, so
    /// no full-cost sample is thrown away (the few records it adds fill the first pass's
    /// holes: jittered samples, points seen in mirrors). Insertion order, and with it the
    /// cache, then depends on thread timing; use [`ReadOnly`](Self::ReadOnly) for caches
    /// that must be bit-reproducible.
    InterpolateAndFill = 1,
    /// Second pass, read-only: lookups at a · multiplier; a miss is sampled and answered but
    /// not inserted, so the cache does not change (cache files opened read-only, fly-throughs,
    /// reproducible renders). Every miss costs a full hemisphere and is discarded.
    ReadOnly = 2,
}

impl CacheMode {
    fn from_u8(v: u8) -> Self {
        match v {
            1 => Self::InterpolateAndFill,
            2 => Self::ReadOnly,
            _ => Self::Fill,
        }
    }
}

/// The answer of [`IrradianceCache::get_or_insert_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Interpolated from the records already cached.
    Hit(Interpolation),
    /// A miss: sampled, inserted as record `id`, then interpolated at the point with the new
    /// record included.
    Inserted {
        /// The new record.
        id: RecordId,
        /// The interpolation at the query point after the insertion.
        interpolation: Interpolation,
    },
    /// A miss in [`CacheMode::ReadOnly`]: the sampled irradiance, not stored.
    Sampled {
        /// The (sanitised) irradiance of the estimate.
        irradiance: Vec3,
    },
}

impl Outcome {
    /// The irradiance to shade with: finite and non-negative.
    pub fn irradiance(&self) -> Vec3 {
        match self {
            Self::Hit(i)
            | Self::Inserted {
                interpolation: i, ..
            } => i.irradiance,
            Self::Sampled { irradiance } => *irradiance,
        }
    }

    /// Whether the lookup found cached records.
    pub fn is_hit(&self) -> bool {
        matches!(self, Self::Hit(_))
    }
}

#[derive(Clone, Debug)]
struct Inner<I> {
    store: RecordStore<I>,
    scratch: ClampScratch,
}

impl<I: RecordIndex> Default for Inner<I> {
    fn default() -> Self {
        Self {
            store: RecordStore::default(),
            scratch: ClampScratch::default(),
        }
    }
}

/// A thread-safe irradiance cache: records, octree, insertion heuristics and weighting.
///
/// All operations take `&self`, so renderers can call it from many (rayon) threads at
/// once. Lookups read through a per-thread shard of a reader-sharded lock and never
/// contend with each other; an insertion briefly excludes lookups while it links the record
/// and runs neighbor clamping. Hemisphere sampling, the expensive part of a miss, runs
/// outside any lock.
///
/// `W` is the weight function ([`Weighting`] by default, or your own [`WeightFunction`]);
/// `I` the spatial index (`Octree` by default).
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
/// cache.set_mode(CacheMode::ReadOnly);
/// assert_eq!(cache.stats().records, 1);
/// ```
pub struct IrradianceCache<W = Weighting, I = Octree> {
    config: CacheConfig<W>,
    bounds: Aabb,
    scene_size: f32,
    inner: ShardedRwLock<Inner<I>>,
    mode: AtomicU8,
    stats: StatsCounters,
}

impl<W: std::fmt::Debug, I: RecordIndex> std::fmt::Debug for IrradianceCache<W, I> {
    /// The configuration, bounds, mode and statistics; not the records (see
    /// `IrradianceCache::with_store`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let records = self.inner.read().store.len();
        f.debug_struct("IrradianceCache")
            .field("config", &self.config)
            .field("bounds", &self.bounds)
            .field(
                "mode",
                &CacheMode::from_u8(self.mode.load(Ordering::Relaxed)),
            )
            .field("records", &records)
            .field("stats", &self.stats.snapshot(records as u64))
            .finish_non_exhaustive()
    }
}

impl<W: WeightFunction, I: RecordIndex> IrradianceCache<W, I> {
    /// An empty cache for a scene inside `bounds` (its longest edge is the scene size that
    /// world-space spacing limits refer to).
    ///
    /// # Errors
    /// [`ConfigError`] for invalid bounds or parameters.
    pub fn new(bounds: Aabb, config: CacheConfig<W>) -> Result<Self, ConfigError> {
        Self::with_index(bounds, config, I::with_bounds(bounds))
    }

    /// [`new`](Self::new) over a given empty index (the builder's octree parameters).
    pub(crate) fn with_index(
        bounds: Aabb,
        config: CacheConfig<W>,
        index: I,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        let scene_size = bounds.longest_edge();
        if !(bounds.is_valid() && scene_size > 0.0 && scene_size.is_finite()) {
            return Err(ConfigError::InvalidBounds);
        }
        Ok(Self {
            config,
            bounds,
            scene_size,
            inner: ShardedRwLock::new(Inner {
                store: RecordStore::with_index(index),
                scratch: ClampScratch::default(),
            }),
            mode: AtomicU8::new(CacheMode::Fill as u8),
            stats: StatsCounters::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CacheConfig<W> {
        &self.config
    }

    /// The scene bounds given at construction.
    pub fn scene_bounds(&self) -> Aabb {
        self.bounds
    }

    /// The scene size S (longest edge of the scene bounds).
    pub fn scene_size(&self) -> f32 {
        self.scene_size
    }

    /// The current mode.
    pub fn mode(&self) -> CacheMode {
        CacheMode::from_u8(self.mode.load(Ordering::Relaxed))
    }

    /// Switches the mode (e.g. between the two passes); takes effect for later calls.
    pub fn set_mode(&self, mode: CacheMode) {
        self.mode.store(mode as u8, Ordering::Relaxed);
    }

    /// The accuracy lookups use in `mode`: a, or a · multiplier in the second-pass modes.
    pub fn lookup_accuracy(&self, mode: CacheMode) -> f32 {
        match mode {
            CacheMode::Fill => self.config.accuracy,
            CacheMode::InterpolateAndFill | CacheMode::ReadOnly => {
                self.config.max_lookup_accuracy()
            }
        }
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.inner.read().store.len()
    }

    /// Whether the cache holds no record.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A snapshot of the statistics.
    pub fn stats(&self) -> CacheStats {
        self.stats.snapshot(self.len() as u64)
    }

    /// Resets every counter (the record count stays).
    pub fn reset_stats(&self) {
        self.stats.reset();
    }

    /// Runs `f` with read access to the record store (lookups by other threads continue;
    /// insertions wait until `f` returns).
    #[cfg(feature = "internals")]
    pub fn with_store<R>(&self, f: impl FnOnce(&RecordStore<I>) -> R) -> R {
        f(&self.inner.read().store)
    }

    /// A copy of every record, indexed by [`RecordId::index`].
    pub fn records(&self) -> Vec<Record> {
        self.inner.read().store.records().to_vec()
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
        let mode = self.mode();
        Ok(self.lookup_checked(&point, self.lookup_accuracy(mode), mode).hit())
    }

    /// Interpolates at a point with an explicit accuracy, clamped to at most
    /// [`CacheConfig::max_lookup_accuracy`] (records are indexed for that support).
    ///
    /// The point is checked and sanitised like [`lookup`](Self::lookup)'s query
    /// ([`QueryPoint::from_query`]), so a hand-built point with a non-unit normal is
    /// normalised.
    ///
    /// # Errors
    /// [`QueryError`] for a non-finite position or a degenerate normal;
    /// [`QueryError::InvalidAccuracy`] for an accuracy that is NaN, infinite, zero or negative.
    pub fn lookup_point(
        &self,
        point: &QueryPoint,
        accuracy: f32,
    ) -> Result<Option<Interpolation>, QueryError> {
        let point = QueryPoint::from_query(point)?;
        if !(accuracy.is_finite() && accuracy > 0.0) {
            return Err(QueryError::InvalidAccuracy);
        }
        Ok(self.lookup_checked(&point, accuracy, CacheMode::ReadOnly).hit())
    }

    /// [`lookup_point`](Self::lookup_point) for a point from [`QueryPoint::from_query`] and
    /// a positive accuracy, with the contrast rule of `mode`.
    fn lookup_checked(&self, point: &QueryPoint, accuracy: f32, mode: CacheMode) -> Found {
        let found = self.classify(&self.inner.read().store, point, accuracy, mode);
        if found == Found::Disagreement {
            self.stats.add(Counter::ContrastMisses, 1);
        }
        self.count_lookup(matches!(found, Found::Hit(_)));
        found
    }

    /// What `store` answers at `point` for a lookup at `accuracy` in `mode`, with the
    /// contrast rule ([`CacheConfig::contrast_threshold`]): the records judged are those
    /// the second pass will blend (at a · multiplier); in the first pass ([`CacheMode::Fill`])
    /// their disagreement makes a miss, and in every mode a point whose own record is among
    /// them is answered by that record alone. The later passes never insert for it, so they
    /// stay as reproducible as before.
    fn classify<J: RecordIndex>(
        &self,
        store: &RecordStore<J>,
        point: &QueryPoint,
        accuracy: f32,
        mode: CacheMode,
    ) -> Found {
        let widest = self.config.max_lookup_accuracy();
        let mut accuracy = accuracy.min(widest);
        let contrast_rule = self
            .config
            .contrast_threshold
            .zip(point.projected_pixel_size);
        let brightness = mode == CacheMode::Fill && self.config.brightness_spacing.is_some();
        // The blend the second pass will make here (at a · multiplier), computed once: the
        // contrast rule judges its records, brightness spacing reads its irradiance.
        let wide = if contrast_rule.is_some() || brightness {
            blend(store, &self.config, point, widest, contrast_rule.is_some())
        } else {
            None
        };
        if brightness {
            accuracy *= self.brightness_scale_at(store, wide.as_ref());
        }
        let Some((threshold, pixel)) = contrast_rule else {
            return interpolate(store, &self.config, point, accuracy).map_or(Found::Miss, Found::Hit);
        };
        let narrow = if accuracy >= widest {
            wide
        } else {
            interpolate(store, &self.config, point, accuracy)
        };
        let Some(interpolation) = narrow else {
            return Found::Miss;
        };
        let judged = wide.unwrap_or(interpolation);
        // The answer reports the records the rule judged.
        let answer = Interpolation {
            contributors: judged.contributors,
            ..interpolation
        };
        let verdict = judged
            .contributors
            .map_or(Contrast::Agree, |c| contrast(threshold, pixel, &c));
        match verdict {
            Contrast::Agree => Found::Hit(answer),
            Contrast::Nearest(own) => Found::Hit(Interpolation::single(own)),
            Contrast::Disagree if mode == CacheMode::Fill => Found::Disagreement,
            Contrast::Disagree => Found::Hit(answer),
        }
    }

    /// The first pass's scale on a under brightness spacing
    /// ([`CacheConfig::brightness_spacing`]; 1 without it) at a point where the records
    /// already cached blend to `wide` at the second pass's accuracy, never from a record
    /// about to be made.
    fn brightness_scale_at<J: RecordIndex>(
        &self,
        store: &RecordStore<J>,
        wide: Option<&Interpolation>,
    ) -> f32 {
        let Some(spacing) = self.config.brightness_spacing else {
            return 1.0;
        };
        let reference = match spacing.reference {
            ReferenceIrradiance::Fixed(e) => e,
            ReferenceIrradiance::RecordMean if store.len() >= RECORD_MEAN_MIN_RECORDS => {
                store.mean_irradiance().unwrap_or(0.0)
            }
            ReferenceIrradiance::RecordMean => return 1.0,
        };
        wide.map_or(1.0, |wide| {
            brightness_scale(
                wide.irradiance.element_sum() / 3.0,
                reference,
                spacing.min_scale,
            )
        })
    }

    /// One atomic add per lookup: the lookup count is hits + misses.
    fn count_lookup(&self, hit: bool) {
        self.stats
            .add(if hit { Counter::Hits } else { Counter::Misses }, 1);
    }

    /// Turns an estimate at a query into a record with the insertion heuristics
    /// (`crate::spacing`) and neighbor clamping (`crate::neighbor`), and inserts it,
    /// whatever the mode.
    ///
    /// # Errors
    /// [`CacheError::Query`] for a bad query, [`CacheError::Estimate`] for an estimate with
    /// NaN or infinite irradiance or a NaN distance, [`CacheError::Full`] at 2³² − 1 records.
    pub fn insert<Q: CacheQuery + ?Sized>(
        &self,
        query: &Q,
        estimate: &HemisphereEstimate,
    ) -> Result<RecordId, CacheError> {
        let point = QueryPoint::from_query(query)?;
        let record = self.prepare(&point, estimate)?;
        let mut inner = self.inner.write();
        self.link(&mut inner, record)
    }

    /// Inserts a finished record as it is (no spacing heuristics), e.g. one loaded from a
    /// cache file. Neighbor clamping, if configured, still runs against the records already
    /// cached, so merged caches keep its invariant.
    ///
    /// # Errors
    /// [`CacheError::InvalidRecord`] if the record breaks an invariant
    /// ([`Record::validate`]), [`CacheError::Full`] at 2³² − 1 records.
    pub fn insert_record(&self, record: Record) -> Result<RecordId, CacheError> {
        record.validate().map_err(CacheError::InvalidRecord)?;
        let mut inner = self.inner.write();
        self.link(&mut inner, record)
    }

    /// Looks the query up; on a miss, samples with `sampler` (outside any lock) and, unless
    /// the mode is [`CacheMode::ReadOnly`], inserts the new record.
    ///
    /// # Errors
    /// As [`insert`](Self::insert); the sampler is not called for a bad query.
    pub fn get_or_insert_with<Q: CacheQuery + ?Sized, S: HemisphereSampler + ?Sized>(
        &self,
        query: &Q,
        sampler: &mut S,
    ) -> Result<Outcome, CacheError> {
        let point = QueryPoint::from_query(query)?;
        let mode = self.mode();
        let accuracy = self.lookup_accuracy(mode);
        let disagreement = match self.lookup_checked(&point, accuracy, mode) {
            Found::Hit(hit) => return Ok(Outcome::Hit(hit)),
            found => found == Found::Disagreement,
        };
        let estimate = sampler.sample(&point);
        let record = self.prepare(&point, &estimate)?;
        if mode == CacheMode::ReadOnly {
            self.stats.add(Counter::SampledOnly, 1);
            return Ok(Outcome::Sampled {
                irradiance: record.irradiance,
            });
        }
        let mut inner = self.inner.write();
        let id = self.link(&mut inner, record)?;
        let (store, config) = (&inner.store, &self.config);
        let interpolation = answer_miss(store, config, &point, accuracy, &record, disagreement);
        Ok(Outcome::Inserted { id, interpolation })
    }

    /// Answers a batch ("wave") of queries deterministically: the same cache and the same
    /// answers whatever the number of threads.
    ///
    /// 1. every query is looked up against the cache as it was before the wave;
    /// 2. the misses are sampled, in parallel with the `rayon` feature — each with a sampler
    ///    from `make_sampler` (one per worker), which must itself be deterministic per point;
    /// 3. unless the mode is [`CacheMode::ReadOnly`], the new records are inserted one by
    ///    one in the order of `queries` (neighbor clamping is order-dependent, so the order is
    ///    fixed), skipping those that the records inserted before them already cover;
    /// 4. each miss is then answered by interpolating the updated cache.
    ///
    /// A first pass made of waves in a fixed pixel order ([`crate::passes`]) thus builds a
    /// bit-identical cache with 1 or 64 threads. A miss that records inserted earlier in the
    /// same wave already cover is answered from them and not inserted, as in a sequential
    /// pass (its sample is counted in [`crate::CacheStats::redundant_samples`]); orders that
    /// spread each wave over the image, such as best-candidate, waste few samples.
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
        let mode = self.mode();
        let accuracy = self.lookup_accuracy(mode);
        // Steps 1–2: look up, and sample the misses.
        let first = |sampler: &mut S, query: &Q| -> Result<Result<Outcome, Miss>, CacheError> {
            let point = QueryPoint::from_query(query)?;
            let disagreement = match self.lookup_checked(&point, accuracy, mode) {
                Found::Hit(hit) => return Ok(Ok(Outcome::Hit(hit))),
                found => found == Found::Disagreement,
            };
            let record = self.prepare(&point, &sampler.sample(&point))?;
            if mode == CacheMode::ReadOnly {
                self.stats.add(Counter::SampledOnly, 1);
                return Ok(Ok(Outcome::Sampled {
                    irradiance: record.irradiance,
                }));
            }
            Ok(Err(Miss {
                point,
                record,
                disagreement,
            }))
        };
        #[cfg(feature = "rayon")]
        let looked_up: Vec<_> = {
            use rayon::prelude::*;
            queries
                .par_iter()
                .map_init(&make_sampler, |sampler, q| first(sampler, q))
                .collect()
        };
        #[cfg(not(feature = "rayon"))]
        let looked_up: Vec<_> = {
            let mut sampler = make_sampler();
            queries.iter().map(|q| first(&mut sampler, q)).collect()
        };

        // Step 3: insert in query order, skipping records that those inserted before them in
        // this wave already cover (as a sequential pass would never have sampled them).
        let mut linked: Vec<Option<Result<RecordId, CacheError>>> = vec![None; queries.len()];
        {
            let mut inner = self.inner.write();
            for (slot, result) in linked.iter_mut().zip(&looked_up) {
                let Ok(Err(Miss { point, record, .. })) = result else {
                    continue;
                };
                // At the record, with the query's pixel size for the contrast rule.
                let mut at = QueryPoint::new(record.position, record.normal);
                at.projected_pixel_size = point.projected_pixel_size;
                let covered = matches!(
                    self.classify(&inner.store, &at, accuracy, mode),
                    Found::Hit(_)
                );
                if covered {
                    self.stats.add(Counter::RedundantSamples, 1);
                } else {
                    *slot = Some(self.link(&mut inner, *record));
                }
            }
        }

        // Step 4: answer the misses from the updated cache.
        let inner = self.inner.read();
        looked_up
            .into_iter()
            .zip(linked)
            .map(|(result, linked)| {
                let Miss {
                    point,
                    record,
                    disagreement,
                } = match result? {
                    Ok(outcome) => return Ok(outcome),
                    Err(miss) => miss,
                };
                if let Some(id) = linked {
                    let interpolation = answer_miss(
                        &inner.store,
                        &self.config,
                        &point,
                        accuracy,
                        &record,
                        disagreement,
                    );
                    return Ok(Outcome::Inserted { id: id?, interpolation });
                }
                let interpolation = interpolate(&inner.store, &self.config, &point, accuracy);
                match (disagreement, interpolation) {
                    (false, Some(hit)) => Ok(Outcome::Hit(hit)),
                    // Covered at its record's position but not at the query's (a custom weight),
                    // or a disagreement that records of the same wave resolved: answer with
                    // the sample itself.
                    _ => Ok(Outcome::Sampled {
                        irradiance: record.irradiance,
                    }),
                }
            })
            .collect()
    }

    /// Steps 1–4 of the spacing pipeline, with statistics.
    fn prepare(
        &self,
        point: &QueryPoint,
        estimate: &HemisphereEstimate,
    ) -> Result<Record, CacheError> {
        if estimate.contact_resampled {
            self.stats.add(Counter::ContactResamples, 1);
        }
        match prepare_record(point, estimate, &self.config.spacing, self.scene_size) {
            Ok((record, sanitised)) => {
                if sanitised.any() {
                    self.stats.add(Counter::SanitisedEstimates, 1);
                }
                Ok(record)
            }
            Err(e) => {
                self.stats.add(Counter::RejectedEstimates, 1);
                Err(e.into())
            }
        }
    }

    /// Neighbor clamping and insertion, under the write lock.
    fn link(&self, inner: &mut Inner<I>, mut record: Record) -> Result<RecordId, CacheError> {
        let base_accuracy = self.config.accuracy;
        let weighting = &self.config.weighting;
        let influence = |r: &Record| weighting.support_radius(r, base_accuracy);
        let spacing = &self.config.spacing;
        let Inner { store, scratch } = inner;
        let mut report = ClampReport::default();
        if spacing.neighbor_clamping {
            report.new_record_clamped = clamp_new_record(
                store,
                &mut record,
                &influence,
                spacing.gradient_scaling,
                scratch,
            );
        }
        let support = self.index_support(&record);
        let id = store.push(record, support)?;
        if spacing.neighbor_clamping {
            report.reclamps = propagate(store, id, &influence, spacing.gradient_scaling, scratch);
        }
        self.stats.add(Counter::Inserts, 1);
        self.stats.add(
            Counter::NeighborClamps,
            u64::from(report.new_record_clamped),
        );
        self.stats.add(Counter::Reclamps, report.reclamps);
        Ok(id)
    }

    /// The support radius a record is indexed with: at the largest lookup accuracy,
    /// falling back to a·R' if a custom weight answers something unusable.
    fn index_support(&self, record: &Record) -> f32 {
        let accuracy = self.config.max_lookup_accuracy();
        let support = self.config.weighting.support_radius(record, accuracy);
        if support.is_finite() && support > 0.0 {
            support
        } else {
            record.footprint(accuracy).max(f32::MIN_POSITIVE)
        }
    }
}

/// A miss of a wave ([`IrradianceCache::fill_wave`]), sampled: its point, its record, and
/// whether it was the records' disagreement ([`Found::Disagreement`]).
struct Miss {
    point: QueryPoint,
    record: Record,
    disagreement: bool,
}

/// What a lookup found.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Found {
    /// Records cover the point and agree.
    Hit(Interpolation),
    /// No record covers the point.
    Miss,
    /// Records cover it but disagree and none is the point's own ([`contrast`]): a miss
    /// of the first pass.
    Disagreement,
}

impl Found {
    fn hit(self) -> Option<Interpolation> {
        match self {
            Self::Hit(i) => Some(i),
            _ => None,
        }
    }
}

/// The answer to a miss whose `record` was just inserted: the interpolation at the point,
/// or, where the records around it disagreed, the point's own sample (a blend of both
/// sides of the change is what the disagreement rules out).
fn answer_miss<W: WeightFunction, I: RecordIndex>(
    store: &RecordStore<I>,
    config: &CacheConfig<W>,
    point: &QueryPoint,
    accuracy: f32,
    record: &Record,
    disagreement: bool,
) -> Interpolation {
    let own = Interpolation::single(record.irradiance);
    if disagreement {
        return own;
    }
    interpolate(store, config, point, accuracy).unwrap_or(own)
}

/// What the contrast rule makes of an interpolation.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Contrast {
    /// The records agree (or the rule does not apply): interpolate.
    Agree,
    /// They disagree, and the nearest lies within half a pixel: it is the point's own,
    /// answer with it alone (its irradiance extrapolated to the point).
    Nearest(Vec3),
    /// They disagree and none is the point's own: a miss.
    Disagree,
}

/// The contrast rule ([`CacheConfig::contrast_threshold`]) with threshold `threshold` at a
/// point of projected pixel size `pixel`: the records `c` describes disagree when the
/// brightest exceeds (1 + t) times the darkest. A blend of both sides of such a change is
/// wrong on both, so the point takes its own record, the nearest if it lies within half a
/// pixel, or gets one.
fn contrast(threshold: f32, pixel: f32, c: &Contributors) -> Contrast {
    if c.brightest <= (1.0 + threshold) * c.darkest {
        Contrast::Agree
    } else if c.nearest_distance <= 0.5 * pixel {
        Contrast::Nearest(c.nearest_irradiance)
    } else {
        Contrast::Disagree
    }
}

/// [`RecordStore::interpolate`] with the configured weight, dispatched once per lookup
/// ([`WeightFunction::dispatch`]) so the loop over candidates is compiled for the concrete
/// weight.
fn interpolate<W: WeightFunction, I: RecordIndex>(
    store: &RecordStore<I>,
    config: &CacheConfig<W>,
    point: &QueryPoint,
    accuracy: f32,
) -> Option<Interpolation> {
    blend(store, config, point, accuracy, false)
}

/// [`interpolate`], also reporting the contributors if `contributors`.
fn blend<W: WeightFunction, I: RecordIndex>(
    store: &RecordStore<I>,
    config: &CacheConfig<W>,
    point: &QueryPoint,
    accuracy: f32,
    contributors: bool,
) -> Option<Interpolation> {
    struct Interpolate<'a, I> {
        store: &'a RecordStore<I>,
        point: &'a QueryPoint,
        accuracy: f32,
        gradients: GradientTerms,
        contributors: bool,
    }
    impl<I: RecordIndex> WeightVisitor for Interpolate<'_, I> {
        type Output = Option<Interpolation>;
        fn visit<V: WeightFunction>(self, weight: &V) -> Self::Output {
            let (store, p, a, g) = (self.store, self.point, self.accuracy, self.gradients);
            if self.contributors {
                store.blend::<true, V>(p, a, weight, g)
            } else {
                store.blend::<false, V>(p, a, weight, g)
            }
        }
    }
    config.weighting.dispatch(Interpolate {
        store,
        point,
        accuracy,
        gradients: config.gradients,
        contributors,
    })
}
