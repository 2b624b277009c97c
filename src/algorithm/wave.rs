//! Waves: batches of queries answered the same way whatever the number of threads.

use super::CacheCore;
use super::lookup::{self, Found};
use crate::error::CacheError;
use crate::index::RecordIndex;
use crate::mode::CacheMode;
use crate::outcome::Outcome;
use crate::query::{CacheQuery, QueryPoint};
use crate::record::{Record, RecordId};
use crate::sampler::HemisphereSampler;
use crate::stats::Counter;
use crate::weight::WeightFunction;

/// A miss of a wave, sampled: its point, its record, and whether it was the records'
/// disagreement ([`Found::Disagreement`]).
struct Miss {
    point: QueryPoint,
    record: Record,
    disagreement: bool,
}

/// A lookup's first step in a wave: a hit, a sampled-only miss, or a miss to insert.
type Looked = Result<Result<Outcome, Miss>, CacheError>;

/// Answers `queries` as one wave (the steps are documented on
/// [`IrradianceCache::fill_wave`](crate::IrradianceCache::fill_wave)).
pub(crate) fn fill_wave<W, I, Q, S, F>(
    cache: &CacheCore<W, I>,
    queries: &[Q],
    make_sampler: F,
) -> Vec<Result<Outcome, CacheError>>
where
    W: WeightFunction,
    I: RecordIndex,
    Q: CacheQuery + Sync,
    S: HemisphereSampler,
    F: Fn() -> S + Sync,
{
    let mode = cache.mode();
    let accuracy = cache.lookup_accuracy(mode);
    let looked_up = look_up_and_sample(cache, queries, make_sampler, mode, accuracy);
    let linked = insert_in_order(cache, &looked_up, mode, accuracy);
    answer(cache, looked_up, linked, accuracy)
}

/// Steps 1–2: every query looked up against the cache as it was before the wave, and the
/// misses sampled (in parallel with the `rayon` feature, one sampler per worker).
fn look_up_and_sample<W, I, Q, S, F>(
    cache: &CacheCore<W, I>,
    queries: &[Q],
    make_sampler: F,
    mode: CacheMode,
    accuracy: f32,
) -> Vec<Looked>
where
    W: WeightFunction,
    I: RecordIndex,
    Q: CacheQuery + Sync,
    S: HemisphereSampler,
    F: Fn() -> S + Sync,
{
    let first = |sampler: &mut S, query: &Q| -> Looked {
        let point = QueryPoint::from_query(query)?;
        let disagreement = match cache.lookup_checked(&point, accuracy, mode) {
            Found::Hit(hit) => return Ok(Ok(Outcome::Hit(hit))),
            found => found == Found::Disagreement,
        };
        let record = cache.prepare(&point, &sampler.sample(&point))?;
        if mode == CacheMode::InterpolateAndSample {
            cache.stats.add(Counter::SampledNotInserted, 1);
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
    {
        use rayon::prelude::*;
        queries
            .par_iter()
            .map_init(&make_sampler, |sampler, q| first(sampler, q))
            .collect()
    }
    #[cfg(not(feature = "rayon"))]
    {
        let mut sampler = make_sampler();
        queries.iter().map(|q| first(&mut sampler, q)).collect()
    }
}

/// Step 3: the new records inserted in query order, skipping those that records inserted
/// before them in this wave already cover (as a sequential pass would never have sampled
/// them).
fn insert_in_order<W: WeightFunction, I: RecordIndex>(
    cache: &CacheCore<W, I>,
    looked_up: &[Looked],
    mode: CacheMode,
    accuracy: f32,
) -> Vec<Option<Result<RecordId, CacheError>>> {
    let mut linked = vec![None; looked_up.len()];
    let mut inner = cache.inner.write();
    for (slot, result) in linked.iter_mut().zip(looked_up) {
        let Ok(Err(Miss { point, record, .. })) = result else {
            continue;
        };
        // At the record, with the query's pixel size for the contrast rule.
        let mut at = QueryPoint::new(record.position, record.normal);
        at.projected_pixel_size = point.projected_pixel_size;
        let found = lookup::classify(&cache.config, &inner.store, &at, accuracy, mode);
        if matches!(found, Found::Hit(_)) {
            cache.stats.add(Counter::RedundantSamples, 1);
        } else {
            *slot = Some(cache.link(&mut inner, *record));
        }
    }
    linked
}

/// Step 4: every miss answered by interpolating the updated cache.
fn answer<W: WeightFunction, I: RecordIndex>(
    cache: &CacheCore<W, I>,
    looked_up: Vec<Looked>,
    linked: Vec<Option<Result<RecordId, CacheError>>>,
    accuracy: f32,
) -> Vec<Result<Outcome, CacheError>> {
    let inner = cache.inner.read();
    let (store, config) = (&inner.store, &cache.config);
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
                let interpolation =
                    lookup::answer_miss(store, config, &point, accuracy, &record, disagreement);
                return Ok(Outcome::Inserted {
                    id: id?,
                    interpolation,
                });
            }
            match (
                disagreement,
                lookup::interpolate(store, config, &point, accuracy),
            ) {
                (false, Some(hit)) => Ok(Outcome::Hit(hit)),
                // Covered at its record's position but not at the query's (a custom weight),
                // or a disagreement that records of the same wave resolved: answer with the
                // sample itself.
                _ => Ok(Outcome::Sampled {
                    irradiance: record.irradiance,
                }),
            }
        })
        .collect()
}
