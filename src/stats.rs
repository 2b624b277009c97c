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
}

impl CacheStats {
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
}

const COUNTERS: usize = 11;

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
