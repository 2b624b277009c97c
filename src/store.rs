//! The record store: the records, their spatial index, and interpolation.
//!
//! [`RecordStore`] is the single-threaded core that [`crate::IrradianceCache`] wraps in its
//! lock; the crate's benches reach it through `__bench` to run the same interpolation over
//! any [`RecordIndex`].

use glam::{DVec3, Vec3};

use crate::error::CacheError;
use crate::geometry::{Aabb, in_support};
use crate::index::{Octree, RecordIndex};
use crate::query::{Contributors, QueryPoint};
use crate::record::{GradientTerms, Record, RecordId};
use crate::weight::WeightFunction;

/// The result of interpolating the cache at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interpolation {
    /// E(p) = Σ wᵢ Eᵢ(p) / Σ wᵢ: finite and non-negative.
    pub irradiance: Vec3,
    /// Σ wᵢ over the contributing records (finite, > 0).
    pub weight_sum: f32,
    /// Number of records with wᵢ > 0.
    pub records_used: u32,
    /// What the contrast rule judged ([`contributors`](Self::contributors)).
    pub(crate) contributors: Option<Contributors>,
}

impl Interpolation {
    /// What the records the contrast rule judged look like (how much they disagree, the
    /// nearest); `None` unless the rule judged this lookup
    /// ([`crate::CacheConfig::contrast_threshold`]).
    pub fn contributors(&self) -> Option<Contributors> {
        self.contributors
    }

    /// The answer of a single record at the point, with irradiance `irradiance`.
    #[must_use]
    pub(crate) fn single(irradiance: Vec3) -> Self {
        let mean = irradiance.element_sum() / 3.0;
        Self {
            irradiance,
            weight_sum: 1.0,
            records_used: 1,
            contributors: Some(Contributors {
                darkest: mean,
                brightest: mean,
                nearest_distance: 0.0,
                nearest_irradiance: irradiance,
            }),
        }
    }
}

/// Records and their spatial index.
#[derive(Clone, Debug)]
pub struct RecordStore<I = Octree> {
    records: Vec<Record>,
    /// Per record, its position and the support radius it was indexed with: 16 bytes that
    /// reject most of the candidates an index proposes without touching the 150-byte record
    /// ([`in_support`], the rule the octree's box tests agree with). Radii only shrink
    /// later, so the bound stays conservative.
    keys: Vec<(Vec3, f32)>,
    index: I,
    /// Per-record stamps that deduplicate the candidates of one sphere search.
    stamps: Vec<u32>,
    generation: u32,
    /// Σ over records of the mean of the irradiance's channels.
    irradiance_sum: f64,
}

impl<I: RecordIndex> Default for RecordStore<I> {
    fn default() -> Self {
        Self::new(Aabb::cube(Vec3::ZERO, 1.0))
    }
}

impl<I: RecordIndex> RecordStore<I> {
    /// An empty store whose index covers `bounds` initially.
    #[must_use]
    pub fn new(bounds: Aabb) -> Self {
        Self::with_index(I::with_bounds(bounds))
    }

    /// An empty store over `index` (which must hold no record).
    pub(crate) fn with_index(index: I) -> Self {
        debug_assert!(index.is_empty());
        Self {
            records: Vec::new(),
            keys: Vec::new(),
            index,
            stamps: Vec::new(),
            generation: 0,
            irradiance_sum: 0.0,
        }
    }

    /// All records, indexed by [`RecordId::index`].
    pub(crate) fn records(&self) -> &[Record] {
        &self.records
    }

    /// Number of records.
    pub(crate) fn len(&self) -> usize {
        self.records.len()
    }

    /// The mean over the records of their irradiance (mean of channels); `None` when empty.
    pub(crate) fn mean_irradiance(&self) -> Option<f32> {
        (!self.records.is_empty()).then(|| (self.irradiance_sum / self.records.len() as f64) as f32)
    }

    /// The spatial index.
    #[cfg(test)]
    pub(crate) fn index(&self) -> &I {
        &self.index
    }

    /// Adds a record as it is (no heuristics), indexed with support sphere radius
    /// `support_radius` (finite and positive, at least as large as the radius any lookup's
    /// weight function will use).
    ///
    /// # Errors
    /// [`CacheError::Full`] when the store already holds `u32::MAX` records.
    pub fn push(&mut self, record: Record, support_radius: f32) -> Result<RecordId, CacheError> {
        let id = u32::try_from(self.records.len())
            .ok()
            .filter(|&i| i < u32::MAX)
            .ok_or(CacheError::Full)?;
        let id = RecordId(id);
        self.index.insert(id, record.position, support_radius);
        self.keys.push((record.position, support_radius));
        self.irradiance_sum += f64::from(record.irradiance.element_sum() / 3.0);
        self.records.push(record);
        self.stamps.push(0);
        Ok(id)
    }

    pub(crate) fn record_mut(&mut self, id: RecordId) -> &mut Record {
        &mut self.records[id.index()]
    }

    /// Calls `f(id, record, weight)` for every record with a positive, finite weight at
    /// `point` for accuracy `accuracy`.
    #[inline]
    pub(crate) fn for_each_contribution<W: WeightFunction + ?Sized>(
        &self,
        point: &QueryPoint,
        accuracy: f32,
        weight: &W,
        mut f: impl FnMut(RecordId, &Record, f32),
    ) {
        self.index.visit_point(point.position, |id| {
            let (center, support) = self.keys[id.index()];
            // Outside the support sphere every weight is 0 (a lookup's accuracy never
            // exceeds the one records were indexed for).
            if !in_support(center, support, point.position) {
                return;
            }
            let record = &self.records[id.index()];
            let w = weight.weight(record, point, accuracy);
            if w > 0.0 && w.is_finite() {
                f(id, record, w);
            }
        });
    }

    /// The records contributing at `point` with their weights, sorted by id.
    #[cfg(test)]
    pub(crate) fn contributions<W: WeightFunction + ?Sized>(
        &self,
        point: &QueryPoint,
        accuracy: f32,
        weight: &W,
    ) -> Vec<(RecordId, f32)> {
        let mut out = Vec::new();
        self.for_each_contribution(point, accuracy, weight, |id, _, w| out.push((id, w)));
        out.sort_by_key(|&(id, _)| id);
        out
    }

    /// Interpolates the irradiance at `point` (Ward et al. 1988):
    /// E(p) = Σ wᵢ Eᵢ(p) / Σ wᵢ, Eᵢ(p) extrapolated with `gradients`.
    ///
    /// `None` when no record contributes. Sums run in `f64`, so the result does not depend
    /// on the order the index proposes records in (to f32 precision), and records that all
    /// carry the same irradiance interpolate to exactly that value.
    #[inline]
    pub fn interpolate<W: WeightFunction + ?Sized>(
        &self,
        point: &QueryPoint,
        accuracy: f32,
        weight: &W,
        gradients: GradientTerms,
    ) -> Option<Interpolation> {
        self.blend::<false, W>(point, accuracy, weight, gradients)
    }

    /// [`interpolate`](Self::interpolate), also reporting the contributing records'
    /// [`Contributors`] if `CONTRIBUTORS` (a squared distance and a comparison more per
    /// record, so only lookups the contrast rule judges ask for them).
    #[inline]
    pub(crate) fn blend<const CONTRIBUTORS: bool, W: WeightFunction + ?Sized>(
        &self,
        point: &QueryPoint,
        accuracy: f32,
        weight: &W,
        gradients: GradientTerms,
    ) -> Option<Interpolation> {
        let mut weight_sum = 0.0_f64;
        let mut irradiance_sum = DVec3::ZERO;
        let mut records_used = 0_u32;
        let mut contributors = Contributors {
            darkest: f32::INFINITY,
            brightest: 0.0,
            nearest_distance: f32::INFINITY,
            nearest_irradiance: Vec3::ZERO,
        };
        self.for_each_contribution(point, accuracy, weight, |_, record, w| {
            let e = record.extrapolate(point.position, point.normal, gradients);
            weight_sum += f64::from(w);
            irradiance_sum += f64::from(w) * e.as_dvec3();
            records_used += 1;
            if !CONTRIBUTORS {
                return;
            }
            // Channel sums and squared distances here; the mean and the root once below.
            let c = &mut contributors;
            let own = record.irradiance.element_sum();
            (c.darkest, c.brightest) = (c.darkest.min(own), c.brightest.max(own));
            let distance_squared = record.position.distance_squared(point.position);
            if distance_squared < c.nearest_distance {
                (c.nearest_distance, c.nearest_irradiance) = (distance_squared, e);
            }
        });
        if records_used == 0 || !(weight_sum > 0.0) {
            return None;
        }
        let max = f64::from(f32::MAX);
        let irradiance = (irradiance_sum / weight_sum).min(DVec3::splat(max));
        Some(Interpolation {
            irradiance: irradiance.as_vec3(),
            weight_sum: weight_sum.min(max) as f32,
            records_used,
            contributors: CONTRIBUTORS.then(|| Contributors {
                darkest: contributors.darkest / 3.0,
                brightest: contributors.brightest / 3.0,
                nearest_distance: contributors.nearest_distance.sqrt(),
                ..contributors
            }),
        })
    }

    /// Writes into `out` every record, once, whose `influence` region (a sphere of radius
    /// `influence(record)`, at most the support radius it was indexed with) overlaps the
    /// sphere (`center`, `radius`): ‖pₖ − c‖ < radius + influence(k), in the index's
    /// traversal order (neighbor clamping takes minima, so the order does not matter).
    pub(crate) fn overlapping_unordered(
        &mut self,
        center: Vec3,
        radius: f32,
        influence: impl Fn(&Record) -> f32,
        out: &mut Vec<RecordId>,
    ) {
        out.clear();
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamps.fill(0);
            self.generation = 1;
        }
        let generation = self.generation;
        let (records, stamps) = (&self.records, &mut self.stamps);
        self.index.visit_sphere(center, radius, |id| {
            let stamp = &mut stamps[id.index()];
            if *stamp == generation {
                return;
            }
            *stamp = generation;
            let record = &records[id.index()];
            if record.position.distance(center) < radius + influence(record) {
                out.push(id);
            }
        });
    }
}
