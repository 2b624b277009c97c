//! An insertion: the pipeline from a hemisphere estimate to an indexed record.
//!
//! Steps 1–4 (ray length, gradient limit, clamp, gradient scaling) are
//! [`spacing::prepare_record`](crate::spacing::prepare_record); step 5, neighbor clamping
//! ([`crate::neighbor`]), runs under the write lock against the records already cached, and
//! the record is then indexed with its support at the largest lookup accuracy.

use crate::config::CacheConfig;
use crate::error::{CacheError, EstimateError};
use crate::estimate::HemisphereEstimate;
use crate::index::RecordIndex;
use crate::neighbor::{ClampReport, ClampScratch, apply, plan};
use crate::query::QueryPoint;
use crate::record::{Record, RecordId};
use crate::spacing::prepare_record;
use crate::stats::{Counter, StatsCounters};
use crate::store::RecordStore;
use crate::weight::WeightFunction;

/// Steps 1–4 of the pipeline for `estimate` at `point`, counted in `stats` (contact
/// resamples, sanitised and rejected estimates).
///
/// # Errors
/// [`CacheError::Estimate`] for an estimate with NaN or infinite irradiance, a NaN
/// distance, or no ray left ([`EstimateError::NoValidRays`]).
pub(crate) fn prepare<W>(
    config: &CacheConfig<W>,
    scene_size: f32,
    stats: &StatsCounters,
    point: &QueryPoint,
    estimate: &HemisphereEstimate,
) -> Result<Record, CacheError> {
    if estimate.contact_resampled {
        stats.add(Counter::ContactResamples, 1);
    }
    // Rays dropped or sanitised by the sampler; with none left, nothing to make a record of.
    let invalid_rays = estimate.invalid_samples > 0;
    let result = if invalid_rays && estimate.ray_count == 0 {
        Err(EstimateError::NoValidRays)
    } else {
        prepare_record(point, estimate, &config.spacing, scene_size)
    };
    match result {
        Ok((record, sanitised)) => {
            if sanitised.any() || invalid_rays {
                stats.add(Counter::SanitisedEstimates, 1);
            }
            Ok(record)
        }
        Err(e) => {
            stats.add(Counter::RejectedEstimates, 1);
            Err(e.into())
        }
    }
}

/// Step 5 (neighbor clamping, if configured) and indexing of `record` in `store`, counted
/// in `stats`.
///
/// Every call of the weight function — the caller's code for a custom
/// [`WeightFunction`] — happens before the first change to `store`: the clamping is planned
/// on copies ([`propagate`]), then the record is pushed and the plan applied by crate code
/// alone. A panicking weight function thus leaves the store and the counters as they were.
///
/// # Errors
/// [`CacheError::Full`] at 2³² − 1 records (before any work).
pub(crate) fn link<W: WeightFunction, I: RecordIndex>(
    config: &CacheConfig<W>,
    store: &mut RecordStore<I>,
    scratch: &mut ClampScratch,
    stats: &StatsCounters,
    mut record: Record,
) -> Result<RecordId, CacheError> {
    if store.len() >= u32::MAX as usize {
        return Err(CacheError::Full);
    }
    let base_accuracy = config.accuracy;
    let weighting = &config.weighting;
    let influence = |r: &Record| weighting.support_radius(r, base_accuracy);
    let spacing = &config.spacing;
    let mut report = ClampReport::default();
    if spacing.neighbor_clamping {
        report = plan(
            store,
            &mut record,
            &influence,
            spacing.gradient_scaling,
            scratch,
        );
    }
    let support = index_support(config, &record);
    // From here on no user code runs.
    let id = store.push(record, support)?;
    if spacing.neighbor_clamping {
        apply(store, scratch, spacing.gradient_scaling);
    }
    stats.add(Counter::Inserts, 1);
    stats.add(
        Counter::NeighborClamps,
        u64::from(report.new_record_clamped),
    );
    stats.add(Counter::Reclamps, report.reclamps);
    Ok(id)
}

/// The support radius a record is indexed with: at the largest lookup accuracy, falling
/// back to a·R' if a custom weight answers something unusable.
fn index_support<W: WeightFunction>(config: &CacheConfig<W>, record: &Record) -> f32 {
    let accuracy = config.max_lookup_accuracy();
    let support = config.weighting.support_radius(record, accuracy);
    if support.is_finite() && support > 0.0 {
        support
    } else {
        record.footprint(accuracy).max(f32::MIN_POSITIVE)
    }
}
