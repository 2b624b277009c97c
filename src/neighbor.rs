//! Neighbor clamping (Křivánek et al., EGSR 2006; the class, §3.4).
//!
//! Distances to geometry obey the triangle inequality: a record k at distance ‖pⱼ − pₖ‖ from
//! record j cannot see its nearest geometry farther than Rⱼ + ‖pⱼ − pₖ‖. Applying it spreads
//! the knowledge of small features and closes leaks through cracks that one record's rays
//! missed:
//!
//! 1. new record j: Rⱼ = min(Rⱼ, Rₖ + ‖pⱼ − pₖ‖) over every existing k whose influence
//!    region overlaps j's;
//! 2. then, with the clamped Rⱼ: Rₖ = min(Rₖ, Rⱼ + ‖pⱼ − pₖ‖) for each of them;
//! 3. every record whose R shrinks gets R' and its gradient scale re-derived
//!    ([`crate::spacing::reclamp`]) and passes the shrink on to its own overlapping
//!    neighbours, so the inequality holds for *every* overlapping pair afterwards, not only
//!    for pairs involving the newest record.
//!
//! Clamping uses the unclamped R, never R'. Influence regions only shrink, so a pair that
//! stops overlapping is no longer constrained.
//!
//! # Bounded work
//! Steps 2–3 are a shortest-path relaxation from the new record (Dijkstra's order): records
//! are finalised in increasing order of their new R, each is re-clamped **at most once per
//! insertion**. A bound Rₓ ≤ R_s + d only ever rises along a path (d ≥ 0), so a finalised
//! record cannot be lowered again.
//!
//! A record k that overlaps the new record j gets the direct bound Rⱼ + ‖pⱼ − pₖ‖, and by the
//! triangle inequality no path through another record beats it. Such a record, finalised at
//! its direct bound, therefore needs no neighbour query of its own: it only has to relax the
//! records that do *not* overlap j, and those are all found by one query around j grown to the
//! lowered records' influence regions (kept only if their R exceeds Rⱼ + d, i.e. if any path
//! could still lower them). A record lowered through a chain queries its neighbours as usual.
//! The work of one insertion is thus: two index queries around j (step 1's, whose
//! candidates also hold j's overlap set N, and the grown set G), O(|N| log |N|) for the heap
//! (none when no outer record exists), |N| · |outer| distance tests, and one query per record
//! lowered through a chain — linear in the size of a cluster of records around j, where a
//! query per lowered record costs n² for n records.
//!
//! Two records both lowered directly keep the inequality up to f32 rounding: each bound is
//! one f32 sum, the test of the pair another, so Rₓ ≤ (Rₖ + ‖pₓ − pₖ‖)·(1 + 2⁻²⁰).
//! Every other pair keeps it exactly as computed in f32.
//!
//! # No user code during the mutation
//! The weight function (`influence`, possibly the caller's
//! [`WeightFunction`](crate::config::WeightFunction)) is called while the clamping is
//! *planned*, on copies of the records; the plan ([`ClampScratch::lowered`]) is applied afterwards by crate code alone. A
//! panicking weight function therefore leaves the store as it was.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::Vec3;

use crate::index::RecordIndex;
use crate::record::{Record, RecordId};
use crate::spacing::reclamp;
use crate::store::RecordStore;

/// The relative f32 rounding up to which two records lowered directly by the same insertion
/// keep the triangle inequality (2⁻²⁰, sixteen units in the last place).
#[cfg(test)]
pub(crate) const ROUNDING: f32 = 1.0 / 1_048_576.0;

/// What neighbor clamping changed for one insertion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ClampReport {
    /// Whether the new record's R was lowered by a neighbour (step 1).
    pub new_record_clamped: bool,
    /// How many existing records had their R lowered (steps 2–3); each at most once.
    pub reclamps: u64,
}

/// A record's state during one insertion's relaxation.
#[derive(Clone, Copy, Debug, Default)]
struct Tentative {
    /// The insertion this entry belongs to ([`ClampScratch::generation`]).
    generation: u32,
    /// The tentative bound on R.
    bound: f32,
    /// The bound is final.
    done: bool,
    /// The bound from the new record itself, if the record overlaps it and that lowered it.
    direct: Option<f32>,
}

/// Scratch buffers reused across insertions.
#[derive(Clone, Debug, Default)]
pub struct ClampScratch {
    neighbors: Vec<RecordId>,
    /// Records of the grown query that do not overlap the new record and could still shrink,
    /// with their influence radius.
    outer: Vec<(RecordId, f32)>,
    /// The plan: each record to lower, with its new R, in the order they were finalised.
    pub(crate) lowered: Vec<(RecordId, f32)>,
    /// (tentative R bits, id): R ≥ 0, so the bits order like the values.
    heap: BinaryHeap<Reverse<(u32, u32)>>,
    tentative: Vec<Tentative>,
    generation: u32,
}

impl ClampScratch {
    /// Starts a new insertion over `len` records.
    fn begin(&mut self, len: usize) {
        self.heap.clear();
        self.outer.clear();
        self.lowered.clear();
        if self.tentative.len() < len {
            self.tentative.resize(len, Tentative::default());
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.tentative.fill(Tentative::default());
            self.generation = 1;
        }
    }

    fn entry(&mut self, id: RecordId) -> &mut Tentative {
        let generation = self.generation;
        let entry = &mut self.tentative[id.index()];
        if entry.generation != generation {
            *entry = Tentative {
                generation,
                bound: f32::INFINITY,
                done: false,
                direct: None,
            };
        }
        entry
    }

    /// Lowers the tentative bound of `id` (current R `current`) to `limit` if that is
    /// smaller, and queues it. Returns whether it did.
    fn relax(&mut self, id: RecordId, current: f32, limit: f32) -> bool {
        // + 0.0 turns −0.0 into +0.0, so the heap's bits order like the values.
        let limit = limit.max(0.0) + 0.0;
        let entry = self.entry(id);
        // `!(a < b)` also refuses NaN.
        if entry.done || !(limit < entry.bound.min(current)) {
            return false;
        }
        entry.bound = limit;
        self.heap.push(Reverse((limit.to_bits(), id.0)));
        true
    }
}

/// Plans the clamping of one insertion: step 1 lowers `record` (the new record, not yet in
/// the store) in place; steps 2–3 leave the records to lower and their new R in
/// [`ClampScratch::lowered`] for [`apply`], without changing the store.
///
/// `influence` gives a record's influence radius (the footprint a·R' at the cache's base
/// accuracy); two records overlap when ‖pⱼ − pₖ‖ < influence(j) + influence(k).
pub fn plan<I: RecordIndex>(
    store: &mut RecordStore<I>,
    record: &mut Record,
    influence: &impl Fn(&Record) -> f32,
    gradient_scaling: bool,
    scratch: &mut ClampScratch,
) -> ClampReport {
    let new_record_clamped = clamp_new_record(store, record, influence, gradient_scaling, scratch);
    let reclamps = propagate(store, record, influence, gradient_scaling, scratch);
    ClampReport {
        new_record_clamped,
        reclamps,
    }
}

/// Step 1: lowers `record.radius_unclamped` to min over overlapping k of Rₖ + ‖p − pₖ‖ and
/// redoes its clamp. Returns whether it changed. Leaves the records it overlapped in
/// `scratch.neighbors` (a superset of those it overlaps after the clamp).
fn clamp_new_record<I: RecordIndex>(
    store: &mut RecordStore<I>,
    record: &mut Record,
    influence: &impl Fn(&Record) -> f32,
    gradient_scaling: bool,
    scratch: &mut ClampScratch,
) -> bool {
    store.overlapping_unordered(
        record.position,
        influence(record),
        influence,
        &mut scratch.neighbors,
    );
    let mut limit = record.radius_unclamped;
    for &k in &scratch.neighbors {
        let neighbor = &store.records()[k.index()];
        limit = limit.min(neighbor.radius_unclamped + record.position.distance(neighbor.position));
    }
    reclamp(record, limit, gradient_scaling)
}

/// Steps 2–3, planned, right after [`clamp_new_record`] of `source`: every record k it
/// overlaps gets Rₖ = min(Rₖ, R_source + ‖p_source − pₖ‖), and every record that shrank
/// passes the shrink on, in Dijkstra's order (see the module docs). Returns the number of
/// records to lower; each appears at most once in [`ClampScratch::lowered`].
fn propagate<I: RecordIndex>(
    store: &mut RecordStore<I>,
    source: &Record,
    influence: &impl Fn(&Record) -> f32,
    gradient_scaling: bool,
    scratch: &mut ClampScratch,
) -> u64 {
    scratch.begin(store.len());
    let base = influence(source);
    let reach = direct_bounds(store, source, base, influence, gradient_scaling, scratch);
    if scratch.lowered.is_empty() {
        return 0;
    }
    find_outer(store, source, base, reach, influence, scratch);
    if scratch.outer.is_empty() {
        // Nothing else can shrink: the direct bounds are the plan.
        return scratch.lowered.len() as u64;
    }
    // Outer records to reach: the direct bounds join Dijkstra's queue.
    for i in 0..scratch.lowered.len() {
        let (k, bound) = scratch.lowered[i];
        let entry = scratch.entry(k);
        (entry.bound, entry.direct) = (bound, Some(bound));
        scratch.heap.push(Reverse((bound.to_bits(), k.0)));
    }
    scratch.lowered.clear();
    let mut neighbors = std::mem::take(&mut scratch.neighbors);
    // Dijkstra: finalise the smallest tentative bound, then relax its neighbours.
    while let Some(Reverse((bits, id))) = scratch.heap.pop() {
        let x = RecordId(id);
        let entry = *scratch.entry(x);
        if entry.done || entry.bound.to_bits() != bits {
            continue; // stale entry
        }
        scratch.entry(x).done = true;
        let mut record = store.records()[x.index()];
        if !reclamp(&mut record, entry.bound, gradient_scaling) {
            continue;
        }
        scratch.lowered.push((x, entry.bound));
        let radius = influence(&record);
        if entry.direct.is_some_and(|d| d.to_bits() == bits) {
            // Finalised at its direct bound: only the outer records can still shrink.
            relax_outer(store, &record, radius, scratch);
            continue;
        }
        store.overlapping_unordered(record.position, radius, influence, &mut neighbors);
        for &y in &neighbors {
            let target = &store.records()[y.index()];
            let limit = record.radius_unclamped + record.position.distance(target.position);
            scratch.relax(y, target.radius_unclamped, limit);
        }
    }
    scratch.neighbors = neighbors;
    scratch.lowered.len() as u64
}

/// The direct bounds, into [`ClampScratch::lowered`]: every record overlapping `source`
/// (influence `base`; among step 1's candidates in `scratch.neighbors`) that
/// R_source + d lowers. Returns the reach of the grown query that holds every neighbour of
/// the records lowered.
fn direct_bounds<I: RecordIndex>(
    store: &RecordStore<I>,
    source: &Record,
    base: f32,
    influence: &impl Fn(&Record) -> f32,
    gradient_scaling: bool,
    scratch: &mut ClampScratch,
) -> f32 {
    let mut reach = base;
    for &k in &scratch.neighbors {
        let target = store.records()[k.index()];
        let d = target.position.distance(source.position);
        // The test of `RecordStore::overlapping_unordered` at radius `base`.
        let limit = source.radius_unclamped + d;
        if !(limit < target.radius_unclamped) || !(d < base + influence(&target)) {
            continue;
        }
        let mut lowered = target;
        reclamp(&mut lowered, limit, gradient_scaling);
        scratch.lowered.push((k, lowered.radius_unclamped));
        reach = reach.max(d + influence(&lowered));
    }
    reach
}

/// The outer records, into [`ClampScratch::outer`]: those within `reach` (plus their own
/// influence) of `source` that do not overlap it and whose R exceeds R_source + d, so that
/// a path could still lower them.
fn find_outer<I: RecordIndex>(
    store: &mut RecordStore<I>,
    source: &Record,
    base: f32,
    reach: f32,
    influence: &impl Fn(&Record) -> f32,
    scratch: &mut ClampScratch,
) {
    let mut neighbors = std::mem::take(&mut scratch.neighbors);
    // Grown a little for f32 rounding: ‖p_source − p_y‖ ≤ d + ‖pₓ − p_y‖ in exact arithmetic.
    let queried = reach * (1.0 + 1e-6);
    store.overlapping_unordered(source.position, queried, influence, &mut neighbors);
    for &y in &neighbors {
        let target = &store.records()[y.index()];
        let d = target.position.distance(source.position);
        if !(source.radius_unclamped + d < target.radius_unclamped) {
            continue;
        }
        let radius = influence(target);
        if !(d < base + radius) {
            scratch.outer.push((y, radius));
        }
    }
    scratch.neighbors = neighbors;
}

/// Relaxes, from `record` (influence `radius`), the outer records it overlaps.
fn relax_outer<I: RecordIndex>(
    store: &RecordStore<I>,
    record: &Record,
    radius: f32,
    scratch: &mut ClampScratch,
) {
    let position: Vec3 = record.position;
    for i in 0..scratch.outer.len() {
        let (y, outer_radius) = scratch.outer[i];
        let target = &store.records()[y.index()];
        let d = target.position.distance(position);
        if d < radius + outer_radius {
            scratch.relax(y, target.radius_unclamped, record.radius_unclamped + d);
        }
    }
}

/// Applies the plan [`propagate`] left in `scratch`: lowers each record to its new R.
/// Crate code only (no weight function), so it cannot panic on the caller's behalf.
pub fn apply<I: RecordIndex>(
    store: &mut RecordStore<I>,
    scratch: &ClampScratch,
    gradient_scaling: bool,
) {
    for &(id, radius_unclamped) in &scratch.lowered {
        reclamp(store.record_mut(id), radius_unclamped, gradient_scaling);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;
    use crate::index::Octree;
    use glam::Vec3;

    fn record(x: f32, r: f32) -> Record {
        Record {
            position: Vec3::new(x, 0.0, 0.0),
            normal: Vec3::Z,
            irradiance: Vec3::ONE,
            rotational_gradient: [Vec3::ZERO; 3],
            translational_gradient: [Vec3::X; 3],
            radius_unclamped: r,
            radius: r,
            radius_min: 0.01,
            radius_max: 100.0,
            anisotropy: None,
        }
    }

    #[test]
    fn a_small_record_shrinks_a_chain_of_neighbours() {
        let influence = |r: &Record| 0.5 * r.radius;
        let mut store =
            RecordStore::<Octree>::new(Aabb::new(Vec3::splat(-10.0), Vec3::splat(10.0)));
        let mut scratch = ClampScratch::default();
        // Records at x = 0, 1, 2 with R = 4 overlap pairwise; the third one does not overlap a
        // record at x = -1 with small R, only through the chain.
        for x in [0.0, 1.0, 2.0] {
            store.push(record(x, 4.0), 2.0).unwrap();
        }
        let mut small = record(-0.5, 0.1);
        assert!(!clamp_new_record(
            &mut store,
            &mut small,
            &influence,
            true,
            &mut scratch
        ));
        let reclamps = propagate(&mut store, &small, &influence, true, &mut scratch);
        // Planned only: nothing changed yet.
        assert!(store.records().iter().all(|r| r.radius_unclamped == 4.0));
        store.push(small, 0.05).unwrap();
        apply(&mut store, &scratch, true);
        let r: Vec<f32> = store.records().iter().map(|r| r.radius_unclamped).collect();
        assert!((r[0] - 0.6).abs() < 1e-6, "{r:?}");
        assert!((r[1] - 1.6).abs() < 1e-6, "{r:?}");
        assert!((r[2] - 2.6).abs() < 1e-6, "{r:?}");
        assert_eq!(reclamps, 3);
        // Every overlapping pair satisfies Rj <= Rk + d.
        let records = store.records();
        for a in records {
            for b in records {
                let d = a.position.distance(b.position);
                if d < influence(a) + influence(b) {
                    assert!(a.radius_unclamped <= (b.radius_unclamped + d) * (1.0 + ROUNDING));
                }
            }
        }
    }
}
