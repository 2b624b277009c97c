//! What the cache does, apart from its public face: the state behind
//! [`IrradianceCache`](crate::IrradianceCache), generic over the spatial index, and the
//! operations it runs.
//!
//! * [`lookup`] — classification, blending, the contrast rule, brightness spacing;
//! * [`insert`] — the insertion pipeline: spacing, neighbor clamping, indexing;
//! * [`wave`] — deterministic batches of first-pass queries.
//!
//! Each takes what it needs as arguments; [`CacheCore`] holds the lock and the counters
//! and calls them.

pub(crate) mod insert;
pub(crate) mod lookup;
pub(crate) mod wave;

use std::sync::atomic::{AtomicU8, Ordering};

use crate::config::CacheConfig;
use crate::error::{CacheError, ConfigError, QueryError};
use crate::estimate::HemisphereEstimate;
use crate::geometry::Aabb;
use crate::index::RecordIndex;
use crate::mode::CacheMode;
use crate::neighbor::ClampScratch;
use crate::outcome::Outcome;
use crate::query::QueryPoint;
use crate::record::{Record, RecordId};
use crate::sampler::HemisphereSampler;
use crate::stats::{CacheStats, Counter, StatsCounters};
use crate::store::{Interpolation, RecordStore};
use crate::sync::ShardedRwLock;
use crate::weight::WeightFunction;

use lookup::Found;

/// What the lock guards: the records with their index, and neighbor clamping's buffers.
#[derive(Clone, Debug)]
pub(crate) struct Inner<I> {
    pub(crate) store: RecordStore<I>,
    pub(crate) scratch: ClampScratch,
}

impl<I: RecordIndex> Default for Inner<I> {
    fn default() -> Self {
        Self {
            store: RecordStore::default(),
            scratch: ClampScratch::default(),
        }
    }
}

/// The cache's state over any spatial index `I`: configuration, records behind a
/// reader-sharded lock, mode and counters.
pub(crate) struct CacheCore<W, I> {
    pub(crate) config: CacheConfig<W>,
    pub(crate) bounds: Aabb,
    pub(crate) scene_size: f32,
    pub(crate) inner: ShardedRwLock<Inner<I>>,
    mode: AtomicU8,
    pub(crate) stats: StatsCounters,
}

impl<W, I> CacheCore<W, I> {
    pub(crate) fn mode(&self) -> CacheMode {
        CacheMode::from_u8(self.mode.load(Ordering::Relaxed))
    }
}

impl<W: WeightFunction, I: RecordIndex> CacheCore<W, I> {
    /// An empty cache over `index` (which holds no record).
    pub(crate) fn new(bounds: Aabb, config: CacheConfig<W>, index: I) -> Result<Self, ConfigError> {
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

    pub(crate) fn set_mode(&self, mode: CacheMode) {
        self.mode.store(mode as u8, Ordering::Relaxed);
    }

    /// a in [`CacheMode::Fill`], a · multiplier in the second-pass modes.
    pub(crate) fn lookup_accuracy(&self, mode: CacheMode) -> f32 {
        match mode {
            CacheMode::Fill => self.config.accuracy,
            CacheMode::InterpolateAndFill | CacheMode::InterpolateAndSample => {
                self.config.max_lookup_accuracy()
            }
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.inner.read().store.len()
    }

    pub(crate) fn stats(&self) -> CacheStats {
        self.stats.snapshot(self.len() as u64)
    }

    /// Runs `f` with read access to the record store.
    #[cfg(test)]
    pub(crate) fn with_store<R>(&self, f: impl FnOnce(&RecordStore<I>) -> R) -> R {
        f(&self.inner.read().store)
    }

    pub(crate) fn records(&self) -> Vec<Record> {
        self.inner.read().store.records().to_vec()
    }

    /// A lookup in the current mode, at its accuracy.
    pub(crate) fn lookup(&self, point: &QueryPoint) -> Option<Interpolation> {
        let mode = self.mode();
        self.lookup_checked(point, self.lookup_accuracy(mode), mode)
            .hit()
    }

    /// A lookup at `accuracy` with the contrast rule of a second pass.
    ///
    /// # Errors
    /// [`QueryError::InvalidAccuracy`] for an accuracy that is not finite and positive.
    pub(crate) fn lookup_with_accuracy(
        &self,
        point: &QueryPoint,
        accuracy: f32,
    ) -> Result<Option<Interpolation>, QueryError> {
        if !(accuracy.is_finite() && accuracy > 0.0) {
            return Err(QueryError::InvalidAccuracy);
        }
        let found = self.lookup_checked(point, accuracy, CacheMode::InterpolateAndSample);
        Ok(found.hit())
    }

    /// [`lookup::classify`] under the read lock, counted.
    pub(crate) fn lookup_checked(
        &self,
        point: &QueryPoint,
        accuracy: f32,
        mode: CacheMode,
    ) -> Found {
        let found = lookup::classify(
            &self.config,
            &self.inner.read().store,
            point,
            accuracy,
            mode,
        );
        if found == Found::Disagreement {
            self.stats.add(Counter::ContrastMisses, 1);
        }
        // One atomic add per lookup: the lookup count is hits + misses.
        let hit = matches!(found, Found::Hit(_));
        self.stats
            .add(if hit { Counter::Hits } else { Counter::Misses }, 1);
        found
    }

    /// Steps 1–4 of the insertion pipeline ([`insert::prepare`]).
    pub(crate) fn prepare(
        &self,
        point: &QueryPoint,
        estimate: &HemisphereEstimate,
    ) -> Result<Record, CacheError> {
        insert::prepare(&self.config, self.scene_size, &self.stats, point, estimate)
    }

    /// Neighbor clamping and indexing ([`insert::link`]) in `inner`, under the write lock.
    pub(crate) fn link(
        &self,
        inner: &mut Inner<I>,
        record: Record,
    ) -> Result<RecordId, CacheError> {
        let Inner { store, scratch } = inner;
        let id = insert::link(&self.config, store, scratch, &self.stats, record)?;
        if self.mode() == CacheMode::InterpolateAndFill {
            self.stats.add(Counter::SecondPassInserts, 1);
        }
        Ok(id)
    }

    /// A new record from `estimate` at `point`, inserted whatever the mode.
    pub(crate) fn insert(
        &self,
        point: &QueryPoint,
        estimate: &HemisphereEstimate,
    ) -> Result<RecordId, CacheError> {
        let record = self.prepare(point, estimate)?;
        self.link(&mut self.inner.write(), record)
    }

    /// A finished record, validated, inserted with neighbor clamping only.
    pub(crate) fn insert_record(&self, record: Record) -> Result<RecordId, CacheError> {
        record.validate().map_err(CacheError::InvalidRecord)?;
        self.link(&mut self.inner.write(), record)
    }

    /// Looks `point` up; on a miss samples it and, unless the mode only samples, inserts.
    pub(crate) fn get_or_insert_with<S: HemisphereSampler + ?Sized>(
        &self,
        point: &QueryPoint,
        sampler: &mut S,
    ) -> Result<Outcome, CacheError> {
        let mode = self.mode();
        let accuracy = self.lookup_accuracy(mode);
        let disagreement = match self.lookup_checked(point, accuracy, mode) {
            Found::Hit(hit) => return Ok(Outcome::Hit(hit)),
            found => found == Found::Disagreement,
        };
        let estimate = sampler.sample(point);
        let record = self.prepare(point, &estimate)?;
        if mode == CacheMode::InterpolateAndSample {
            self.stats.add(Counter::SampledNotInserted, 1);
            return Ok(Outcome::Sampled {
                irradiance: record.irradiance,
            });
        }
        let mut inner = self.inner.write();
        let id = self.link(&mut inner, record)?;
        let interpolation = lookup::answer_miss(
            &inner.store,
            &self.config,
            point,
            accuracy,
            &record,
            disagreement,
        );
        Ok(Outcome::Inserted { id, interpolation })
    }
}
