//! What a lookup may do: the cache's modes.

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
    /// cache, then depends on thread timing; use
    /// [`InterpolateAndSample`](Self::InterpolateAndSample) for caches that must be
    /// bit-reproducible.
    InterpolateAndFill = 1,
    /// Second pass without inserts: lookups at a · multiplier; a miss is still sampled at
    /// full cost and answered, but not stored, so the cache does not change (cache files
    /// opened read-only, fly-throughs, reproducible renders). Counted in
    /// [`crate::CacheStats::sampled_not_inserted`].
    InterpolateAndSample = 2,
}

impl CacheMode {
    pub(crate) fn from_u8(v: u8) -> Self {
        match v {
            1 => Self::InterpolateAndFill,
            2 => Self::InterpolateAndSample,
            _ => Self::Fill,
        }
    }
}
