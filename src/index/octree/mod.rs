//! The PBRT-style octree (pbrt-v2 `core/octree.h`, used by its irradiance cache).
//!
//! Its tuning knobs are [`OctreeParams`] (in `config`); [`algorithm`] holds the insertion
//! and traversal.

mod algorithm;

use glam::Vec3;

use super::{Cube, RecordIndex, root_cube};
use crate::config::OctreeParams;
use crate::geometry::Aabb;
use crate::record::RecordId;

/// A node of this tree: six records inline.
type Node = super::Node<[RecordId; 6]>;

/// A PBRT-style octree: each record is referenced from every node it overlaps on the level
/// where nodes first become smaller than its support sphere, so a lookup walks one path.
///
/// Node lists are inline [`SmallVec`](smallvec::SmallVec)s. The root doubles towards records that fall outside
/// it (the old root becomes one of its children).
#[derive(Clone, Debug)]
pub struct Octree {
    params: OctreeParams,
    /// The root cube, in `f64` (node boxes are halved from it on every walk).
    bounds: Cube,
    nodes: Vec<Node>,
    root: u32,
    len: usize,
    /// Doublings of the root so far.
    growth: u32,
    /// Records the root could not grow to hold ([`OctreeParams::max_growth`]); always visited.
    oversized: Vec<RecordId>,
}

impl Octree {
    /// An empty octree whose root cube covers `bounds`, with explicit parameters.
    #[must_use]
    pub fn with_params(bounds: Aabb, params: OctreeParams) -> Self {
        Self {
            params,
            bounds: root_cube(bounds),
            nodes: vec![Node::default()],
            root: 0,
            len: 0,
            growth: 0,
            oversized: Vec::new(),
        }
    }

    /// The current root cube (its `f64` corners rounded to `f32`).
    pub fn bounds(&self) -> Aabb {
        self.bounds.to_aabb()
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Total number of record references over all nodes (≥ the number of records).
    pub fn reference_count(&self) -> usize {
        self.oversized.len() + self.nodes.iter().map(|n| n.records.len()).sum::<usize>()
    }
}

impl RecordIndex for Octree {
    fn with_bounds(bounds: Aabb) -> Self {
        Self::with_params(bounds, OctreeParams::default())
    }

    fn insert(&mut self, id: RecordId, center: Vec3, radius: f32) {
        self.len += 1;
        if !self.grow_to_contain(center, radius) {
            self.oversized.push(id);
            return;
        }
        self.insert_below(self.root, self.bounds, 0, id, center, radius);
    }

    #[inline]
    fn visit_point(&self, p: Vec3, visit: impl FnMut(RecordId)) {
        self.walk_path(p, visit);
    }

    fn visit_sphere(&self, center: Vec3, radius: f32, visit: impl FnMut(RecordId)) {
        self.walk_sphere(center, radius, visit);
    }

    fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lookup_finds_each_record_once_and_growth_keeps_them() {
        let mut tree = Octree::with_bounds(Aabb::new(Vec3::ZERO, Vec3::ONE));
        tree.insert(RecordId(0), Vec3::splat(0.5), 0.1);
        tree.insert(RecordId(1), Vec3::splat(0.52), 0.01);
        // Far outside: the root must grow.
        tree.insert(RecordId(2), Vec3::splat(40.0), 0.5);
        let mut seen = Vec::new();
        tree.visit_point(Vec3::splat(0.51), |id| seen.push(id));
        seen.sort();
        assert_eq!(seen, vec![RecordId(0), RecordId(1)]);
        let mut seen = Vec::new();
        tree.visit_point(Vec3::splat(40.2), |id| seen.push(id));
        assert_eq!(seen, vec![RecordId(2)]);
        assert!(tree.bounds().contains(Vec3::splat(40.5)));
        assert!(tree.reference_count() >= 3);
    }

    #[test]
    fn hopeless_records_do_not_grow_the_root_or_the_node_count() {
        let mut tree = Octree::with_bounds(Aabb::new(Vec3::ZERO, Vec3::splat(10.0)));
        let root = tree.bounds();
        tree.insert(RecordId(0), Vec3::new(1e25, 0.0, 0.0), 1.0);
        tree.insert(RecordId(1), Vec3::new(1e30, 0.0, 0.0), 1.0);
        assert_eq!(tree.bounds(), root);
        // A huge sphere inside the root's reach stops at the root instead of filling 8²⁰ nodes.
        tree.insert(RecordId(2), Vec3::ONE, 1e20);
        assert!(tree.node_count() < 100, "{}", tree.node_count());
        let mut seen = Vec::new();
        tree.visit_point(Vec3::splat(2.0), |id| seen.push(id));
        assert!(seen.contains(&RecordId(2)));
    }

    #[test]
    fn oversized_records_are_always_visited() {
        let params = OctreeParams {
            max_growth: 0,
            ..OctreeParams::default()
        };
        let mut tree = Octree::with_params(Aabb::new(Vec3::ZERO, Vec3::ONE), params);
        tree.insert(RecordId(7), Vec3::splat(5.0), 1.0);
        let mut seen = Vec::new();
        tree.visit_point(Vec3::splat(5.5), |id| seen.push(id));
        assert_eq!(seen, vec![RecordId(7)]);
    }
}
