//! The acceleration structure: an obvhs compressed-wide BVH (CWBVH) over triangles, with
//! closest-hit and occlusion queries.

use std::time::Duration;

use irradiance_cache::glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray as BvhRay, RayHit};
use obvhs::triangle::Triangle as BvhTriangle;

/// How far behind its origin every ray starts (see [`Bvh::ray`]): twice obvhs's CWBVH near
/// clip of 10⁻⁴.
const NEAR_CLIP: f32 = 2e-4;

/// A BVH over a set of triangles, each tagged with the caller's id.
pub struct Bvh {
    /// `None` for an empty set.
    bvh: Option<CwBvh>,
    /// The triangles in BVH leaf order, so a leaf index addresses them directly.
    triangles: Vec<BvhTriangle>,
    /// The caller's id of each triangle, in the same order.
    ids: Vec<u32>,
}

impl Bvh {
    /// Builds a BVH over `triangles`, the i-th tagged with `ids[i]`.
    pub fn build(triangles: &[[Vec3; 3]], ids: &[u32]) -> Self {
        assert_eq!(triangles.len(), ids.len());
        if triangles.is_empty() {
            return Self {
                bvh: None,
                triangles: Vec::new(),
                ids: Vec::new(),
            };
        }
        let tris: Vec<BvhTriangle> = triangles
            .iter()
            .map(|t| BvhTriangle {
                v0: t[0].into(),
                v1: t[1].into(),
                v2: t[2].into(),
            })
            .collect();
        let bvh = build_cwbvh_from_tris(
            &tris,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        // Leaves reference `primitive_indices`; reorder once so traversal needs no
        // indirection (a triangle may appear twice if the builder split it).
        let ordered = bvh
            .primitive_indices
            .iter()
            .map(|&i| tris[i as usize])
            .collect();
        let ordered_ids = bvh
            .primitive_indices
            .iter()
            .map(|&i| ids[i as usize])
            .collect();
        Self {
            bvh: Some(bvh),
            triangles: ordered,
            ids: ordered_ids,
        }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether the BVH holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The obvhs ray for `origin` + t·`direction`, t ∈ \[0, tmax\], started [`NEAR_CLIP`]
    /// behind the origin.
    ///
    /// CWBVH traversal skips every node a ray leaves before t = 10⁻⁴ (an absolute near
    /// clip in its box test), so a surface closer than that to the origin — the wall beside a
    /// point on a concave edge — is never hit. Starting the ray `NEAR_CLIP` earlier, with
    /// `tmin = NEAR_CLIP` for the triangle test, moves that clip behind the origin; callers
    /// subtract `NEAR_CLIP` from the distances.
    ///
    /// Negative zeros in the direction become positive (x + 0 = +0): with them, obvhs's
    /// Möller–Trumbore test, which rejects a −0 barycentric, missed every axis-aligned ray.
    fn ray(origin: Vec3, direction: Vec3, tmax: f32) -> BvhRay {
        let direction = direction + Vec3::ZERO;
        BvhRay::new(
            Vec3A::from(origin - direction * NEAR_CLIP),
            Vec3A::from(direction),
            NEAR_CLIP,
            tmax + NEAR_CLIP,
        )
    }

    /// The closest hit within `[0, tmax]`: distance and triangle id.
    pub fn closest(&self, origin: Vec3, direction: Vec3, tmax: f32) -> Option<(f32, u32)> {
        let bvh = self.bvh.as_ref()?;
        let mut hit = RayHit::none();
        let found = bvh.ray_traverse(Self::ray(origin, direction, tmax), &mut hit, |ray, i| {
            self.triangles[i].intersect(ray)
        });
        found.then(|| {
            let t = (hit.t - NEAR_CLIP).max(0.0);
            (t, self.ids[hit.primitive_id as usize])
        })
    }

    /// Whether anything lies within `(0, tmax)` along the ray.
    pub fn occluded(&self, origin: Vec3, direction: Vec3, tmax: f32) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        !bvh.ray_traverse_miss(Self::ray(origin, direction, tmax), |ray, i| {
            self.triangles[i].intersect(ray)
        })
    }
}
