//! The brute-force reference index: every record is a candidate.

use glam::Vec3;

use super::RecordIndex;
use crate::geometry::Aabb;
use crate::record::RecordId;

/// Proposes every record for every query: O(n) lookups, trivially correct.
#[derive(Clone, Debug, Default)]
pub struct BruteForce {
    len: u32,
}

impl RecordIndex for BruteForce {
    fn with_bounds(_bounds: Aabb) -> Self {
        Self::default()
    }

    fn insert(&mut self, id: RecordId, _center: Vec3, _radius: f32) {
        // Records are numbered densely from 0 by the store.
        self.len = self.len.max(id.0 + 1);
    }

    fn visit_point(&self, _p: Vec3, visit: impl FnMut(RecordId)) {
        (0..self.len).map(RecordId).for_each(visit);
    }

    fn visit_sphere(&self, _center: Vec3, _radius: f32, visit: impl FnMut(RecordId)) {
        (0..self.len).map(RecordId).for_each(visit);
    }

    fn len(&self) -> usize {
        self.len as usize
    }
}
