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
//! insertion** and queries its neighbours once. A bound Rₓ ≤ R_s + d only ever rises along a
//! path (d ≥ 0), so a finalised record cannot be lowered again.
//!
//! Near-coincident records would still cost one neighbour query each (n² work for n records
//! at one spot). Records within θ = 2⁻¹² a·R'ⱼ of the new record j that shrink are therefore
//! set to Rⱼ itself (at most θ below the triangle bound Rⱼ + d) and need no query of their own:
//! every record they overlap is found by one query around j, grown to cover their regions,
//! and gets Rₓ ≤ Rⱼ + max(0, d − 2θ − 2·10⁻⁶ d), which no longer exceeds Rⱼ + ‖pₖ − pₓ‖ for
//! any of them (‖pₖ − pₓ‖ ≥ d − θ, the extra margin covers f32 rounding). Without
//! near-coincident records the bounds are exactly Rⱼ + d.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::index::RecordIndex;
use crate::record::{Record, RecordId};
use crate::spacing::reclamp;
use crate::store::RecordStore;

/// Records closer than this fraction of the new record's influence radius (a·R') count as
/// near-coincident.
pub const NEAR_COINCIDENT: f32 = 1.0 / 4096.0;

/// What neighbor clamping changed for one insertion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ClampReport {
    /// Whether the new record's R was lowered by a neighbour (step 1).
    pub new_record_clamped: bool,
    /// How many existing records had their R lowered (steps 2–3); each at most once.
    pub reclamps: u64,
}

/// Scratch buffers reused across insertions.
#[derive(Clone, Debug, Default)]
pub struct ClampScratch {
    neighbors: Vec<RecordId>,
    near: Vec<RecordId>,
    /// (tentative R bits, id): R ≥ 0, so the bits order like the values.
    heap: BinaryHeap<Reverse<(u32, u32)>>,
    /// Per record: the generation of its tentative bound, the bound, and whether it is final.
    tentative: Vec<(u32, f32, bool)>,
    generation: u32,
}

impl ClampScratch {
    /// Starts a new insertion over `len` records.
    fn begin(&mut self, len: usize) {
        self.heap.clear();
        self.near.clear();
        if self.tentative.len() < len {
            self.tentative.resize(len, (0, 0.0, false));
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.tentative.fill((0, 0.0, false));
            self.generation = 1;
        }
    }

    fn is_final(&self, id: RecordId) -> bool {
        let (generation, _, done) = self.tentative[id.index()];
        generation == self.generation && done
    }

    fn finalise(&mut self, id: RecordId) {
        let entry = &mut self.tentative[id.index()];
        *entry = (self.generation, entry.1, true);
    }

    /// Lowers the tentative bound of `id` (current R `current`) to `limit` if that is
    /// smaller, and queues it.
    fn relax(&mut self, id: RecordId, current: f32, limit: f32) {
        // + 0.0 turns −0.0 into +0.0, so the heap's bits order like the values.
        let limit = limit.max(0.0) + 0.0;
        let entry = &mut self.tentative[id.index()];
        let best = if entry.0 == self.generation {
            if entry.2 {
                return;
            }
            entry.1.min(current)
        } else {
            current
        };
        // `!(a < b)` also refuses NaN.
        if !(limit < best) {
            return;
        }
        *entry = (self.generation, limit, false);
        self.heap.push(Reverse((limit.to_bits(), id.0)));
    }
}

/// Step 1: lowers `record.radius_unclamped` to min over overlapping k of Rₖ + ‖p − pₖ‖ and
/// redoes its clamp. Returns whether it changed.
///
/// `influence` gives a record's influence radius (the footprint a·R' at the cache's base
/// accuracy); two records overlap when ‖pⱼ − pₖ‖ < influence(j) + influence(k).
pub fn clamp_new_record<I: RecordIndex>(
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

/// Steps 2–3: from record `start`, lowers every overlapping neighbour k to
/// Rₖ = min(Rₖ, R_start + ‖p_start − pₖ‖), and continues from every record that shrank, in
/// Dijkstra's order (see the module docs). Returns the number of records lowered; each is
/// lowered at most once.
pub fn propagate<I: RecordIndex>(
    store: &mut RecordStore<I>,
    start: RecordId,
    influence: &impl Fn(&Record) -> f32,
    gradient_scaling: bool,
    scratch: &mut ClampScratch,
) -> u64 {
    let mut reclamps = 0;
    scratch.begin(store.len());
    scratch.finalise(start);
    let source = store.records()[start.index()];
    let r_start = source.radius_unclamped;
    let base = influence(&source);
    // θ ≪ the footprint, so near-coincident records always overlap the new one.
    let theta = NEAR_COINCIDENT * base;
    let mut neighbors = std::mem::take(&mut scratch.neighbors);
    // One query, grown by θ so that it usually also covers the near-coincident records'
    // neighbours; without near-coincident records only the overlapping ones are relaxed.
    let mut queried = (base + theta) * (1.0 + 1e-6);
    store.overlapping_unordered(source.position, queried, influence, &mut neighbors);

    // Near-coincident records that shrink: set to R_start, final, no query of their own.
    let mut reach = base;
    for &k in &neighbors {
        let record = store.record_mut(k);
        let d = source.position.distance(record.position);
        if k != start && d <= theta && r_start < record.radius_unclamped {
            reclamp(record, r_start, gradient_scaling);
            reclamps += 1;
            scratch.near.push(k);
            reach = reach.max(d + influence(record));
        }
    }
    for i in 0..scratch.near.len() {
        let k = scratch.near[i];
        scratch.finalise(k);
    }
    let slack = !scratch.near.is_empty();
    let reach = reach * (1.0 + 1e-6);
    if slack && reach > queried {
        // One more query that holds every neighbour of the near-coincident records.
        queried = reach;
        store.overlapping_unordered(source.position, queried, influence, &mut neighbors);
    }
    debug_assert!(queried >= base);
    for &x in &neighbors {
        if scratch.is_final(x) {
            continue;
        }
        let record = &store.records()[x.index()];
        let d = source.position.distance(record.position);
        let limit = if slack {
            let reduced = f64::from(d) - 2.0 * f64::from(theta) - 2e-6 * f64::from(d);
            r_start + reduced.max(0.0) as f32
        } else if d < base + influence(record) {
            r_start + d
        } else {
            continue; // found by the grown query only: not a neighbour
        };
        scratch.relax(x, record.radius_unclamped, limit);
    }

    // Dijkstra: finalise the smallest tentative bound, then relax its neighbours.
    while let Some(Reverse((bits, id))) = scratch.heap.pop() {
        let x = RecordId(id);
        let limit = f32::from_bits(bits);
        let (generation, best, done) = scratch.tentative[x.index()];
        if done || generation != scratch.generation || best.to_bits() != bits {
            continue; // stale entry
        }
        scratch.finalise(x);
        let record = store.record_mut(x);
        if !reclamp(record, limit, gradient_scaling) {
            continue;
        }
        reclamps += 1;
        let source = *record;
        store.overlapping_unordered(
            source.position,
            influence(&source),
            influence,
            &mut neighbors,
        );
        for &y in &neighbors {
            if y == x {
                continue;
            }
            let target = &store.records()[y.index()];
            let limit = source.radius_unclamped + source.position.distance(target.position);
            scratch.relax(y, target.radius_unclamped, limit);
        }
    }
    scratch.neighbors = neighbors;
    reclamps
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
        let id = store.push(small, 0.05).unwrap();
        let reclamps = propagate(&mut store, id, &influence, true, &mut scratch);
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
                    assert!(a.radius_unclamped <= b.radius_unclamped + d);
                }
            }
        }
    }
}
