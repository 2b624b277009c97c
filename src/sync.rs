//! A reader-sharded lock: lookups from many threads never touch a shared cache line.
//!
//! A plain `RwLock` makes every reader write the lock's counter; with two cores hammering one
//! counter the cache line ping-pongs and lookups stop scaling. Here each thread reads through
//! its own shard (`RwLock<Arc<T>>`, one per cache line), and a writer takes every shard's
//! write lock in order, so it excludes all readers. All shards hold clones of one `Arc`: the
//! writer drops the clones of shards 1.., mutates the now-unique value in place, and hands
//! the clones back when its guard drops. No `unsafe`.
//!
//! Poisoning is ignored on purpose: no caller code runs while a writer changes the value (an
//! insertion plans its neighbor clamping, calling the weight function, before its first
//! change), so a panic under the lock leaves the value as consistent as before it.

use std::ops::{Deref, DerefMut};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, PoisonError, RwLock, RwLockReadGuard, RwLockWriteGuard};

/// The shard slot of the calling thread: threads are numbered in the order they first ask.
pub(crate) fn thread_slot() -> usize {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    thread_local! {
        static SLOT: usize = NEXT.fetch_add(1, Ordering::Relaxed);
    }
    SLOT.with(|slot| *slot)
}

/// How many shards to use: twice the hardware threads, a power of two in \[4, 64\].
pub(crate) fn default_shard_count() -> usize {
    let threads = std::thread::available_parallelism().map_or(4, |n| n.get());
    (2 * threads).next_power_of_two().clamp(4, 64)
}

#[repr(align(128))]
struct Shard<T>(RwLock<Arc<T>>);

pub(crate) struct ShardedRwLock<T> {
    shards: Box<[Shard<T>]>,
    /// What shards 1.. hold while a writer owns the value (any value not shared with them).
    spare: Arc<T>,
}

impl<T: Clone + Default> ShardedRwLock<T> {
    pub(crate) fn new(value: T) -> Self {
        let value = Arc::new(value);
        let shards = (0..default_shard_count())
            .map(|_| Shard(RwLock::new(Arc::clone(&value))))
            .collect();
        Self {
            shards,
            spare: Arc::new(T::default()),
        }
    }
}

impl<T: Clone> ShardedRwLock<T> {
    /// Shared access through the calling thread's shard.
    pub(crate) fn read(&self) -> ReadGuard<'_, T> {
        let shard = &self.shards[thread_slot() & (self.shards.len() - 1)];
        ReadGuard(shard.0.read().unwrap_or_else(PoisonError::into_inner))
    }

    /// Exclusive access: waits for every reader of every shard.
    pub(crate) fn write(&self) -> WriteGuard<'_, T> {
        // Always in shard order, so two writers cannot deadlock.
        let mut guards: Vec<RwLockWriteGuard<'_, Arc<T>>> = self
            .shards
            .iter()
            .map(|s| s.0.write().unwrap_or_else(PoisonError::into_inner))
            .collect();
        for guard in &mut guards[1..] {
            **guard = Arc::clone(&self.spare);
        }
        WriteGuard { guards }
    }
}

pub(crate) struct ReadGuard<'a, T>(RwLockReadGuard<'a, Arc<T>>);

impl<T> Deref for ReadGuard<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

pub(crate) struct WriteGuard<'a, T: Clone> {
    guards: Vec<RwLockWriteGuard<'a, Arc<T>>>,
}

impl<T: Clone> Deref for WriteGuard<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.guards[0]
    }
}

impl<T: Clone> DerefMut for WriteGuard<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        // Unique here: the other shards hold the spare. Should anything else hold a clone,
        // `make_mut` copies instead of failing.
        Arc::make_mut(&mut self.guards[0])
    }
}

impl<T: Clone> Drop for WriteGuard<'_, T> {
    fn drop(&mut self) {
        let (first, rest) = self.guards.split_at_mut(1);
        for guard in rest {
            **guard = Arc::clone(&first[0]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writers_see_and_publish_one_value() {
        let lock = ShardedRwLock::new(vec![1, 2, 3]);
        lock.write().push(4);
        assert_eq!(*lock.read(), vec![1, 2, 3, 4]);
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| {
                    for _ in 0..100 {
                        lock.write().push(0);
                        assert!(lock.read().len() >= 4);
                    }
                });
            }
        });
        assert_eq!(lock.read().len(), 404);
        // Every shard sees the same value.
        for shard in lock.shards.iter() {
            assert_eq!(shard.0.read().unwrap().len(), 404);
        }
    }
}
