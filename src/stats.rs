//! Cache statistics, counted per thread so that counting never contends.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::sync::{default_shard_count, thread_slot};

/// A snapshot of the cache's counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Records in the cache.
    pub records: u64,
    /// Lookups made, hits + misses: every call of `lookup`, `lookup_with_accuracy` and
    /// `get_or_insert_with`, and every query of `fill_wave`.
    pub lookups: u64,
    /// Lookups that found at least one contributing record.
    pub hits: u64,
    /// Lookups that found none.
    pub misses: u64,
    /// Records inserted.
    pub inserts: u64,
    /// Misses sampled and answered but not stored ([`crate::CacheMode::InterpolateAndSample`]).
    pub sampled_not_inserted: u64,
    /// Estimates refused as invalid (NaN or infinite irradiance, NaN distance, every ray
    /// dropped: `EstimateError::NoValidRays`).
    pub rejected_estimates: u64,
    /// Estimates that needed sanitising (negative irradiance, non-finite gradient, negative
    /// distance; see `crate::spacing::prepare_record`), or whose sampler dropped or
    /// sanitised rays ([`crate::HemisphereEstimate::invalid_samples`]).
    pub sanitised_estimates: u64,
    /// New records whose R was lowered by a neighbour (neighbor clamping, step 1).
    pub neighbor_clamps: u64,
    /// Reductions of an existing record's R (neighbor clamping, steps 2–3).
    pub reclamps: u64,
    /// Samples of a wave ([`crate::IrradianceCache::fill_wave`]) not inserted because records
    /// inserted earlier in the same wave already covered them.
    pub redundant_samples: u64,
    /// Estimates whose point touched another surface (a concave edge, a crack) and were
    /// sampled again from beside it ([`crate::HemisphereEstimate::contact_resampled`]).
    pub contact_resamples: u64,
    /// Lookups the contrast rule turned into misses ([`crate::CacheConfig::contrast_threshold`]).
    pub contrast_misses: u64,
    /// The part of [`inserts`](Self::inserts) made in [`crate::CacheMode::InterpolateAndFill`]:
    /// the second pass's misses, kept. Few when the first pass queried every point the
    /// second pass shades (docs/tuning.md, "Keep a·Rmin at one pixel or more").
    pub second_pass_inserts: u64,
}

impl CacheStats {
    /// The counts since `earlier`, a snapshot of the same cache: every counter the
    /// difference (saturating at 0, e.g. across a [`reset_stats`](crate::IrradianceCache::reset_stats)),
    /// `records` as now. The statistics of one pass are `after.since(&before)`.
    ///
    /// ```
    /// use irradiance_cache::{Aabb, HemisphereEstimate, IrradianceCache, QueryPoint, glam::Vec3};
    ///
    /// let cache = IrradianceCache::builder(Aabb::new([0.0; 3], [1.0; 3])).build()?;
    /// let mut sky = |_: &QueryPoint| HemisphereEstimate::uniform(Vec3::splat(3.0), 1.0);
    /// let at = |x: f32| QueryPoint::new([x, 0.5, 0.0], [0.0, 0.0, 1.0]);
    /// cache.get_or_insert_with(&at(0.1), &mut sky)?;
    /// let before = cache.stats();
    /// cache.get_or_insert_with(&at(0.1), &mut sky)?;
    /// let pass = cache.stats().since(&before);
    /// assert_eq!((pass.lookups, pass.hits, pass.inserts, pass.records), (1, 1, 0, 1));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn since(&self, earlier: &CacheStats) -> CacheStats {
        let d = |now: u64, then: u64| now.saturating_sub(then);
        CacheStats {
            records: self.records,
            lookups: d(self.lookups, earlier.lookups),
            hits: d(self.hits, earlier.hits),
            misses: d(self.misses, earlier.misses),
            inserts: d(self.inserts, earlier.inserts),
            sampled_not_inserted: d(self.sampled_not_inserted, earlier.sampled_not_inserted),
            rejected_estimates: d(self.rejected_estimates, earlier.rejected_estimates),
            sanitised_estimates: d(self.sanitised_estimates, earlier.sanitised_estimates),
            neighbor_clamps: d(self.neighbor_clamps, earlier.neighbor_clamps),
            reclamps: d(self.reclamps, earlier.reclamps),
            redundant_samples: d(self.redundant_samples, earlier.redundant_samples),
            contact_resamples: d(self.contact_resamples, earlier.contact_resamples),
            contrast_misses: d(self.contrast_misses, earlier.contrast_misses),
            second_pass_inserts: d(self.second_pass_inserts, earlier.second_pass_inserts),
        }
    }

    /// hits / lookups, 0 without lookups.
    pub fn hit_rate(&self) -> f64 {
        if self.lookups == 0 {
            0.0
        } else {
            self.hits as f64 / self.lookups as f64
        }
    }
}

/// Indices into a shard's counters.
#[derive(Clone, Copy)]
pub(crate) enum Counter {
    Hits,
    Misses,
    Inserts,
    SampledNotInserted,
    RejectedEstimates,
    SanitisedEstimates,
    NeighborClamps,
    Reclamps,
    RedundantSamples,
    ContactResamples,
    ContrastMisses,
    SecondPassInserts,
}

const COUNTERS: usize = 12;

#[repr(align(128))]
#[derive(Default)]
struct Shard([AtomicU64; COUNTERS]);

/// Counters sharded by thread: each thread adds to its own cache line.
pub(crate) struct StatsCounters {
    shards: Box<[Shard]>,
}

impl Default for StatsCounters {
    fn default() -> Self {
        Self {
            shards: (0..default_shard_count())
                .map(|_| Shard::default())
                .collect(),
        }
    }
}

impl StatsCounters {
    #[inline]
    pub(crate) fn add(&self, counter: Counter, n: u64) {
        let shard = &self.shards[thread_slot() & (self.shards.len() - 1)];
        shard.0[counter as usize].fetch_add(n, Ordering::Relaxed);
    }

    fn total(&self, counter: Counter) -> u64 {
        self.shards
            .iter()
            .map(|s| s.0[counter as usize].load(Ordering::Relaxed))
            .sum()
    }

    pub(crate) fn snapshot(&self, records: u64) -> CacheStats {
        CacheStats {
            records,
            lookups: self.total(Counter::Hits) + self.total(Counter::Misses),
            hits: self.total(Counter::Hits),
            misses: self.total(Counter::Misses),
            inserts: self.total(Counter::Inserts),
            sampled_not_inserted: self.total(Counter::SampledNotInserted),
            rejected_estimates: self.total(Counter::RejectedEstimates),
            sanitised_estimates: self.total(Counter::SanitisedEstimates),
            neighbor_clamps: self.total(Counter::NeighborClamps),
            reclamps: self.total(Counter::Reclamps),
            redundant_samples: self.total(Counter::RedundantSamples),
            contact_resamples: self.total(Counter::ContactResamples),
            contrast_misses: self.total(Counter::ContrastMisses),
            second_pass_inserts: self.total(Counter::SecondPassInserts),
        }
    }

    pub(crate) fn reset(&self) {
        for shard in self.shards.iter() {
            for c in &shard.0 {
                c.store(0, Ordering::Relaxed);
            }
        }
    }
}
