//! The single-reference octree of Ward et al. 1988 and Radiance.

use glam::Vec3;
use smallvec::SmallVec;

use super::{
    Cube, NO_CHILD, RecordIndex, child_bounds, child_or_insert, grow_root, octant, root_cube,
};
use crate::geometry::Aabb;
use crate::record::RecordId;

const MAX_DEPTH: u32 = 20;
/// Doublings of the root over the tree's lifetime.
const MAX_GROWTH: u32 = 64;

/// A node of this tree: two records inline (each record is stored once).
type Node = super::Node<[RecordId; 2]>;

/// Each record stored once, in the deepest node that holds its centre and whose edge is at
/// least its support diameter. The record's sphere then lies inside the node's cube grown by
/// half its edge, so a lookup visits every node whose grown cube contains the point: several
/// paths, where the [`Octree`](super::Octree) walks one.
#[derive(Clone, Debug)]
pub struct SingleReferenceOctree {
    bounds: Cube,
    nodes: Vec<Node>,
    root: u32,
    len: usize,
    growth: u32,
    oversized: Vec<RecordId>,
}

impl SingleReferenceOctree {
    /// `bounds` grown by half its edge (and a hair more for rounding): it holds the support
    /// of every record stored in the node.
    fn grown(bounds: &Cube) -> Cube {
        bounds.grown(0.5 * bounds.edge() * (1.0 + 1e-9))
    }

    fn grown_contains(bounds: &Cube, p: Vec3) -> bool {
        Self::grown(bounds).contains(p)
    }

    fn grown_intersects(bounds: &Cube, center: Vec3, radius: f32) -> bool {
        Self::grown(bounds).intersects_sphere(center, radius)
    }

    fn visit_where(&self, mut enter: impl FnMut(&Cube) -> bool, mut visit: impl FnMut(RecordId)) {
        self.oversized.iter().copied().for_each(&mut visit);
        let mut stack: SmallVec<[(u32, Cube); 64]> = SmallVec::new();
        stack.push((self.root, self.bounds));
        while let Some((index, bounds)) = stack.pop() {
            if !enter(&bounds) {
                continue;
            }
            let node = &self.nodes[index as usize];
            node.records.iter().copied().for_each(&mut visit);
            for (i, &child) in node.children.iter().enumerate() {
                if child != NO_CHILD {
                    stack.push((child, child_bounds(&bounds, i)));
                }
            }
        }
    }
}

impl RecordIndex for SingleReferenceOctree {
    fn with_bounds(bounds: Aabb) -> Self {
        Self {
            bounds: root_cube(bounds),
            nodes: vec![Node::default()],
            root: 0,
            len: 0,
            growth: 0,
            oversized: Vec::new(),
        }
    }

    fn insert(&mut self, id: RecordId, center: Vec3, radius: f32) {
        self.len += 1;
        // A record out of reach leaves the root as it was.
        let fits = |b: &Cube| b.contains(center) && b.edge() >= 2.0 * f64::from(radius);
        if !grow_root(
            &mut self.nodes,
            &mut self.root,
            &mut self.bounds,
            &mut self.growth,
            MAX_GROWTH,
            center,
            0.0,
            fits,
        ) {
            self.oversized.push(id);
            return;
        }
        let mut node = self.root;
        let mut bounds = self.bounds;
        for _ in 0..MAX_DEPTH {
            if 0.5 * bounds.edge() < 2.0 * f64::from(radius) {
                break;
            }
            let i = octant(bounds.center(), center);
            node = child_or_insert(&mut self.nodes, node, i);
            bounds = child_bounds(&bounds, i);
        }
        self.nodes[node as usize].records.push(id);
    }

    fn visit_point(&self, p: Vec3, visit: impl FnMut(RecordId)) {
        self.visit_where(|b| Self::grown_contains(b, p), visit);
    }

    fn visit_sphere(&self, center: Vec3, radius: f32, visit: impl FnMut(RecordId)) {
        self.visit_where(|b| Self::grown_intersects(b, center, radius), visit);
    }

    fn len(&self) -> usize {
        self.len
    }
}
