//! Insertion and traversal of the [`Octree`](super::Octree).
//!
//! Insertion follows pbrt-v2's `Octree::Add`: descend into every child the support sphere
//! overlaps until a node's edge is smaller than the sphere's diameter (node diagonal below
//! the sphere box's diagonal) and store the record there. All nodes of one level are the
//! same size, so a record lives on exactly one level, and every point of its sphere lies in a
//! node at that level which references it: a point lookup needs only the one path of nodes
//! containing the point.

use glam::Vec3;
use smallvec::SmallVec;

use super::Octree;
use crate::index::{Cube, NO_CHILD, child_bounds, child_or_insert, grow_root, octant};
use crate::record::RecordId;

/// The deepest level any record is stored at, whatever [`super::OctreeParams::max_depth`]
/// says: from the largest `f64` root down to the smallest `f32` radius is under 300 halvings.
const MAX_LEVELS: u32 = 300;

impl Octree {
    /// Doubles the root towards `center` until it contains the sphere. Gives up without
    /// changing anything if that would take more than the growth the tree has left
    /// ([`OctreeParams::max_growth`] doublings over its lifetime), or if a grown root would
    /// not hold the old one exactly as its child ([`grow_towards`]). Returns whether the root
    /// now contains the sphere.
    pub(super) fn grow_to_contain(&mut self, center: Vec3, radius: f32) -> bool {
        grow_root(
            &mut self.nodes,
            &mut self.root,
            &mut self.bounds,
            &mut self.growth,
            self.params.max_growth,
            center,
            radius,
            |b| b.contains_sphere(center, radius),
        )
    }

    /// Stores `id` in every node of its level that the sphere overlaps, below `node`.
    pub(super) fn insert_below(
        &mut self,
        node: u32,
        bounds: Cube,
        depth: u32,
        id: RecordId,
        center: Vec3,
        radius: f32,
    ) {
        let edge = bounds.edge();
        // `!(a >= b)` also stops for a NaN radius; MAX_LEVELS bounds a zero one. A box too
        // small for f64 to split (far from the origin) is a leaf: its children would all be
        // the same box, and a sphere would be stored in each of them, level after level.
        let deep = depth >= self.params.max_depth.min(MAX_LEVELS);
        let c = bounds.center();
        let splittable = c.cmpgt(bounds.min).all() && c.cmplt(bounds.max).all();
        if deep || !splittable || !(edge >= 2.0 * f64::from(radius)) {
            self.nodes[node as usize].records.push(id);
            return;
        }
        for i in 0..8 {
            let child = child_bounds(&bounds, i);
            if child.intersects_sphere(center, radius) {
                let child_node = self.child_or_insert(node, i);
                self.insert_below(child_node, child, depth + 1, id, center, radius);
            }
        }
    }

    fn child_or_insert(&mut self, node: u32, octant: usize) -> u32 {
        child_or_insert(&mut self.nodes, node, octant)
    }

    /// Visits the records of the nodes on the path from the root to the leaf holding `p`.
    #[inline]
    pub(super) fn walk_path(&self, p: Vec3, mut visit: impl FnMut(RecordId)) {
        self.oversized.iter().copied().for_each(&mut visit);
        if !self.bounds.contains(p) {
            return;
        }
        let mut node = &self.nodes[self.root as usize];
        let mut bounds = self.bounds;
        loop {
            node.records.iter().copied().for_each(&mut visit);
            let center = bounds.center();
            let i = octant(center, p);
            let child = node.children[i];
            if child == NO_CHILD {
                return;
            }
            node = &self.nodes[child as usize];
            // Only the centre of the next cube is needed; halve the box around it.
            bounds = child_bounds(&bounds, i);
        }
    }

    /// Visits the records of every node that overlaps the sphere (with repetitions).
    pub(super) fn walk_sphere(&self, center: Vec3, radius: f32, mut visit: impl FnMut(RecordId)) {
        self.oversized.iter().copied().for_each(&mut visit);
        let mut stack: SmallVec<[(u32, Cube); 64]> = SmallVec::new();
        if self.bounds.intersects_sphere(center, radius) {
            stack.push((self.root, self.bounds));
        }
        while let Some((index, bounds)) = stack.pop() {
            let node = &self.nodes[index as usize];
            node.records.iter().copied().for_each(&mut visit);
            for (i, &child) in node.children.iter().enumerate() {
                if child == NO_CHILD {
                    continue;
                }
                let child_box = child_bounds(&bounds, i);
                if child_box.intersects_sphere(center, radius) {
                    stack.push((child, child_box));
                }
            }
        }
    }
}
