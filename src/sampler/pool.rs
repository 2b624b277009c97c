//! Hemisphere samplers for many threads without threading `&mut` through the render loop.

use std::sync::{Mutex, PoisonError};

use super::HemisphereSampler;
use crate::estimate::HemisphereEstimate;
use crate::query::QueryPoint;
use crate::sync::{default_shard_count, thread_slot};

/// One hemisphere sampler per thread, built on a thread's first miss by `make`.
///
/// A sampler owns mutable state (the [`StratifiedSampler`](super::StratifiedSampler)'s grid),
/// so [`IrradianceCache::get_or_insert_with`](crate::IrradianceCache::get_or_insert_with)
/// takes it by `&mut`. Share one `SamplerPool` among the render threads instead (it is `Sync`
/// when the samplers are `Send` and `make` is `Sync`) and pass `&pool` to
/// [`IrradianceCache::get_or_insert_with_shared`](crate::IrradianceCache::get_or_insert_with_shared):
/// a shared reference is itself a sampler. Each thread takes its own slot's sampler out for the
/// duration of a miss, so no thread waits for another's hemisphere; if two threads ever
/// share a slot at the same time, the second builds a sampler of its own. Samplers are
/// deterministic per point, so which one serves a miss does not change the record.
///
/// ```
/// use irradiance_cache::{Aabb, IrradianceCache, QueryPoint, SampleRay, SampleResult};
/// use irradiance_cache::{StratifiedParams, StratifiedSampler};
///
/// let cache = IrradianceCache::builder(Aabb::new([-1.0; 3], [1.0; 3])).build()?;
/// let sky = |_: &SampleRay| SampleResult::escaped([1.0, 1.0, 1.0]);
/// // `SamplerPool::new(|| ..)` takes any sampler factory; this one validates the parameters.
/// let samplers = StratifiedSampler::per_thread(sky, StratifiedParams::default())?;
/// std::thread::scope(|s| {
///     for t in 0..2 {
///         let (cache, samplers) = (&cache, &samplers);
///         s.spawn(move || {
///             let point = QueryPoint::new([0.5 * t as f32, 0.0, 0.0], [0.0, 0.0, 1.0]);
///             let e = cache.get_or_insert_with_shared(&point, samplers).unwrap();
///             assert!((e.irradiance().x - std::f32::consts::PI).abs() < 1e-3);
///         });
///     }
/// });
/// # Ok::<(), irradiance_cache::ConfigError>(())
/// ```
pub struct SamplerPool<S, F> {
    make: F,
    slots: Box<[Mutex<Option<S>>]>,
}

impl<S, F: Fn() -> S> SamplerPool<S, F> {
    /// A pool that builds each thread's sampler with `make` (called once per thread, on its
    /// first miss).
    #[must_use]
    pub fn new(make: F) -> Self {
        Self {
            make,
            slots: (0..default_shard_count())
                .map(|_| Mutex::new(None))
                .collect(),
        }
    }
}

impl<S, F> std::fmt::Debug for SamplerPool<S, F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SamplerPool")
            .field("slots", &self.slots.len())
            .finish_non_exhaustive()
    }
}

impl<S: HemisphereSampler, F: Fn() -> S> HemisphereSampler for &SamplerPool<S, F> {
    fn sample(&mut self, point: &QueryPoint) -> HemisphereEstimate {
        let slot = &self.slots[thread_slot() % self.slots.len()];
        let taken = slot.lock().unwrap_or_else(PoisonError::into_inner).take();
        let mut sampler = taken.unwrap_or_else(&self.make);
        let estimate = sampler.sample(point);
        let mut guard = slot.lock().unwrap_or_else(PoisonError::into_inner);
        if guard.is_none() {
            *guard = Some(sampler);
        }
        estimate
    }
}

impl<S: HemisphereSampler, F: Fn() -> S> HemisphereSampler for SamplerPool<S, F> {
    fn sample(&mut self, point: &QueryPoint) -> HemisphereEstimate {
        (&*self).sample(point)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use glam::Vec3;

    use super::*;

    #[test]
    fn one_sampler_per_thread_built_on_first_use() {
        let built = AtomicUsize::new(0);
        let pool = SamplerPool::new(|| {
            built.fetch_add(1, Ordering::Relaxed);
            |p: &QueryPoint| HemisphereEstimate::uniform(p.position, 1.0)
        });
        assert_eq!(built.load(Ordering::Relaxed), 0);
        std::thread::scope(|s| {
            for t in 0..3 {
                let pool = &pool;
                s.spawn(move || {
                    for i in 0..50 {
                        let p = QueryPoint::new([t as f32, i as f32, 0.0], Vec3::Z);
                        assert_eq!((&mut &*pool).sample(&p).irradiance, p.position);
                    }
                });
            }
        });
        // Each thread builds at most one sampler unless two threads shared a slot at once.
        let n = built.load(Ordering::Relaxed);
        assert!((1..=150).contains(&n));
        let before = n;
        let p = QueryPoint::new(Vec3::ONE, Vec3::Z);
        for _ in 0..10 {
            (&mut &pool).sample(&p);
        }
        assert!(built.load(Ordering::Relaxed) <= before + 1);
    }
}
