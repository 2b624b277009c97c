//! Spatial indices over records' support spheres.
//!
//! * [`Octree`] — the PBRT-style octree the cache uses: a record is referenced from every node
//!   at one level that its support sphere overlaps, so a point lookup walks a single
//!   root-to-leaf path.
//! * [`SingleReferenceOctree`] — Ward's/Radiance's layout: each record in exactly one node,
//!   a lookup visits every node whose cube, grown by half its edge, holds the point.
//! * [`BruteForce`] — every record is a candidate: the reference implementation.
//!
//! An index only proposes candidates; the weight function decides. Tests and benchmarks
//! check that every index yields the same contributing records.

#[cfg(test)]
mod against_brute_force;
mod brute_force;
mod octree;
mod single_reference;

pub use brute_force::BruteForce;
pub use octree::Octree;
pub use single_reference::SingleReferenceOctree;

use glam::{DVec3, Vec3};
use smallvec::SmallVec;

use crate::geometry::{Aabb, squared_norm};
use crate::record::RecordId;

/// A spatial index over support spheres (a centre and a radius per record).
pub trait RecordIndex: Clone + Send + Sync {
    /// An empty index sized for `bounds` (it grows when records fall outside).
    fn with_bounds(bounds: Aabb) -> Self;

    /// Adds record `id` with support sphere (`center`, `radius`); `center` finite and
    /// `radius` finite and positive.
    fn insert(&mut self, id: RecordId, center: Vec3, radius: f32);

    /// Calls `visit` with every record whose support sphere may contain `p`, each at most
    /// once. May propose records that do not contain `p`; must not miss one that does.
    fn visit_point(&self, p: Vec3, visit: impl FnMut(RecordId));

    /// Calls `visit` with every record whose support sphere may overlap the sphere
    /// (`center`, `radius`); a record may be proposed more than once.
    fn visit_sphere(&self, center: Vec3, radius: f32, visit: impl FnMut(RecordId));

    /// Number of records inserted.
    fn len(&self) -> usize;

    /// Whether no record was inserted.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A node box of the octrees, in `f64`: finer than any `f32` coordinate a record or a query
/// has, so point-in-box and sphere-box tests are exact comparisons of `f32` inputs with the
/// box's corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cube {
    min: DVec3,
    max: DVec3,
}

impl Cube {
    fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }

    fn edge(&self) -> f64 {
        self.max.x - self.min.x
    }

    fn contains(&self, p: Vec3) -> bool {
        let p = p.as_dvec3();
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    fn contains_sphere(&self, center: Vec3, radius: f32) -> bool {
        let (c, r) = (center.as_dvec3(), f64::from(radius));
        (c - r).cmpge(self.min).all() && (c + r).cmple(self.max).all()
    }

    /// Whether the sphere touches the box (closed): ‖c − closest‖² ≤ r² with the arithmetic
    /// of [`crate::geometry::in_support`], so a box holding a point inside a record's support
    /// always passes (|c − closest| ≤ |c − p| per axis, and rounding is monotone).
    fn intersects_sphere(&self, center: Vec3, radius: f32) -> bool {
        let c = center.as_dvec3();
        let closest = c.clamp(self.min, self.max);
        let r = f64::from(radius);
        squared_norm(c - closest) <= r * r
    }

    /// This box grown by `margin` on every side.
    fn grown(&self, margin: f64) -> Self {
        Self {
            min: self.min - margin,
            max: self.max + margin,
        }
    }

    fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    /// The box rounded to `f32` (for display and the public `bounds()`).
    fn to_aabb(self) -> Aabb {
        Aabb {
            min: self.min.as_vec3(),
            max: self.max.as_vec3(),
        }
    }
}

/// Index of the octant of `p` relative to `center`: bit 0 set for x ≥ centre, bit 1 for y,
/// bit 2 for z.
#[inline]
fn octant(center: DVec3, p: Vec3) -> usize {
    let p = p.as_dvec3();
    (p.x >= center.x) as usize
        | ((p.y >= center.y) as usize) << 1
        | ((p.z >= center.z) as usize) << 2
}

/// The cube of octant `i` of `bounds` (a cube): split at [`Cube::center`], so the point
/// [`octant`] sends to child `i` lies in it.
#[inline]
fn child_bounds(bounds: &Cube, i: usize) -> Cube {
    let c = bounds.center();
    let pick = |bit: usize, axis: usize| {
        if i & bit != 0 {
            (c[axis], bounds.max[axis])
        } else {
            (bounds.min[axis], c[axis])
        }
    };
    let (x0, x1) = pick(1, 0);
    let (y0, y1) = pick(2, 1);
    let (z0, z1) = pick(4, 2);
    Cube {
        min: DVec3::new(x0, y0, z0),
        max: DVec3::new(x1, y1, z1),
    }
}

/// A root cube for `bounds`: edge 2e with e the smallest power of two ≥ the longest edge,
/// corners on the grid of multiples of e.
fn root_cube(bounds: Aabb) -> Cube {
    let bounds = if bounds.is_valid() && bounds.extent().is_finite() {
        bounds
    } else {
        Aabb::cube(Vec3::ZERO, 1.0)
    };
    let longest = f64::from(bounds.longest_edge()).max(1e-6);
    let e = longest.log2().ceil().exp2();
    let e = if e < longest { 2.0 * e } else { e };
    let min = (bounds.min.as_dvec3() / e).floor() * e;
    Cube {
        min,
        max: min + DVec3::splat(2.0 * e),
    }
}

/// Doubles `root` (a cube) towards the sphere (`center`, `radius`): the grown cube and the
/// octant the old cube occupies in it, or `None` if the grown cube's child in that octant
/// would not be the old cube bit for bit.
///
/// On an axis where the sphere sticks out, the cube grows that way; on the others it grows so
/// that its corner stays on the grid of multiples of its edge (towards zero), which keeps the
/// corners exact in `f64`. Every node box is computed by halving from the root, by insertion
/// and lookup alike, so they agree on every path as long as the old root is exactly the new
/// root's child: checked here instead of assumed.
fn grow_towards(root: &Cube, center: Vec3, radius: f32) -> Option<(Cube, usize)> {
    let edge = root.edge();
    let (c, r) = (center.as_dvec3(), f64::from(radius));
    let mut min = root.min;
    let mut max = root.max;
    let mut old_octant = 0;
    let middle = root.center();
    for axis in 0..3 {
        let below = c[axis] - r < root.min[axis];
        let above = c[axis] + r > root.max[axis];
        let down = match (below, above) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => c[axis] < middle[axis],
            // Free: keep the corner a multiple of the grown edge.
            (false, false) => (root.min[axis] / (2.0 * edge)).fract() != 0.0,
        };
        if down {
            // The old cube is the upper half on this axis.
            min[axis] -= edge;
            old_octant |= 1 << axis;
        } else {
            max[axis] += edge;
        }
    }
    let grown = Cube { min, max };
    (grown.is_finite() && child_bounds(&grown, old_octant) == *root).then_some((grown, old_octant))
}

/// "No child" in [`Node::children`].
pub(crate) const NO_CHILD: u32 = u32::MAX;

/// A node of either octree: eight child slots into the tree's node vector and the records
/// stored here (inline up to `A`'s length, the rest on the heap).
#[derive(Clone, Debug)]
pub(crate) struct Node<A: smallvec::Array<Item = RecordId>> {
    pub(crate) children: [u32; 8],
    pub(crate) records: SmallVec<A>,
}

impl<A: smallvec::Array<Item = RecordId>> Default for Node<A> {
    fn default() -> Self {
        Self {
            children: [NO_CHILD; 8],
            records: SmallVec::new(),
        }
    }
}

/// The child of `node` in `octant`, created empty if missing.
pub(crate) fn child_or_insert<A: smallvec::Array<Item = RecordId>>(
    nodes: &mut Vec<Node<A>>,
    node: u32,
    octant: usize,
) -> u32 {
    let existing = nodes[node as usize].children[octant];
    if existing != NO_CHILD {
        return existing;
    }
    nodes.push(Node::default());
    let created = (nodes.len() - 1) as u32;
    nodes[node as usize].children[octant] = created;
    created
}

/// The root-growth planner both octrees share: doubles the root cube `bounds` towards the
/// sphere (`center`, `toward_radius`) ([`grow_towards`]) until `fits` accepts it, then pushes
/// one new root node per doubling (the old root as its child) and updates `root`, `bounds`
/// and `growth`. Plans on a copy first, so a hopeless record — more than `max_growth`
/// doublings over the tree's lifetime, or a grown root that would not hold the old one
/// exactly — leaves the tree as it was. Returns whether the root now fits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn grow_root<A: smallvec::Array<Item = RecordId>>(
    nodes: &mut Vec<Node<A>>,
    root: &mut u32,
    bounds: &mut Cube,
    growth: &mut u32,
    max_growth: u32,
    center: Vec3,
    toward_radius: f32,
    fits: impl Fn(&Cube) -> bool,
) -> bool {
    let mut planned = Vec::new();
    let mut grown = *bounds;
    while !fits(&grown) {
        if *growth + planned.len() as u32 >= max_growth {
            return false;
        }
        let Some((next, old_octant)) = grow_towards(&grown, center, toward_radius) else {
            return false;
        };
        planned.push(old_octant);
        grown = next;
    }
    for old_octant in planned {
        let mut new_root = Node::default();
        new_root.children[old_octant] = *root;
        nodes.push(new_root);
        *root = (nodes.len() - 1) as u32;
        *growth += 1;
    }
    *bounds = grown;
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octants_and_children_agree() {
        let b = root_cube(Aabb::new(Vec3::ZERO, Vec3::splat(2.0)));
        for i in 0..8 {
            let child = child_bounds(&b, i);
            assert_eq!(octant(b.center(), child.center().as_vec3()), i);
        }
        let (grown, o) = grow_towards(&b, Vec3::new(-5.0, 5.0, 1.5), 0.1).unwrap();
        assert_eq!(child_bounds(&grown, o), b);
        let root = root_cube(Aabb::new(
            Vec3::new(-3.1, 0.2, 7.0),
            Vec3::new(1.0, 0.3, 7.5),
        ));
        assert_eq!(root.max - root.min, DVec3::splat(16.0));
        assert!(
            root.contains(Vec3::new(-3.1, 0.2, 7.0)) && root.contains(Vec3::new(1.0, 0.3, 7.5))
        );
    }
}
