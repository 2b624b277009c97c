//! Shared generators for the integration tests.
#![allow(dead_code)]

use irradiance_cache::glam::Vec3;
use irradiance_cache::record::Record;
use irradiance_cache::{HemisphereEstimate, QueryPoint};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// A shading point on one of a few planes of a 10-unit box (so records cluster on
/// surfaces, as in a scene), with a slightly perturbed normal and a pixel size.
pub fn surface_point() -> impl Strategy<Value = QueryPoint> {
    (
        0usize..4,
        0.0f32..10.0,
        0.0f32..10.0,
        -0.2f32..0.2,
        -0.2f32..0.2,
        0.005f32..0.05,
    )
        .prop_map(|(plane, u, v, du, dv, pixel)| {
            let (position, normal) = match plane {
                0 => (Vec3::new(u, v, 0.0), Vec3::new(du, dv, 1.0)),
                1 => (Vec3::new(u, 0.0, v), Vec3::new(du, 1.0, dv)),
                2 => (Vec3::new(0.0, u, v), Vec3::new(1.0, du, dv)),
                _ => (Vec3::new(u, v, 10.0), Vec3::new(du, dv, -1.0)),
            };
            QueryPoint::new(position, normal).with_pixel_size(pixel)
        })
}

/// Points clustered in a 1-unit corner of the box: many overlapping records.
pub fn clustered_point() -> impl Strategy<Value = QueryPoint> {
    (0usize..3, 0.0f32..1.0, 0.0f32..1.0, 0.005f32..0.05).prop_map(|(plane, u, v, pixel)| {
        let (position, normal) = match plane {
            0 => (Vec3::new(u, v, 0.0), Vec3::Z),
            1 => (Vec3::new(u, 0.0, v), Vec3::Y),
            _ => (Vec3::new(0.0, u, v), Vec3::X),
        };
        QueryPoint::new(position, normal).with_pixel_size(pixel)
    })
}

fn vec3(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
    (range.clone(), range.clone(), range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A ray distance: tiny, ordinary, or infinite (all rays escaped).
pub fn distance() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => 0.01f32..20.0,
        1 => 0.0f32..0.01,
        1 => Just(f32::INFINITY),
    ]
}

/// A valid estimate with random irradiance, gradients and distances.
pub fn estimate() -> impl Strategy<Value = HemisphereEstimate> {
    (
        vec3(0.0..10.0),
        [vec3(-5.0..5.0), vec3(-5.0..5.0), vec3(-5.0..5.0)],
        [vec3(-20.0..20.0), vec3(-20.0..20.0), vec3(-20.0..20.0)],
        distance(),
        distance(),
    )
        .prop_map(|(e, rot, trans, d1, d2)| HemisphereEstimate {
            irradiance: e,
            rotational_gradient: rot,
            translational_gradient: trans,
            harmonic_mean_distance: d1.max(d2),
            minimum_distance: d1.min(d2),
            ray_count: 64,
            invalid_samples: 0,
            contact_resampled: false,
            hessian: None,
        })
}

/// `p` nudged by up to `reach` along each axis and its normal tilted a little.
pub fn near(p: &QueryPoint, offset: Vec3, tilt: Vec3, reach: f32) -> QueryPoint {
    let mut q = QueryPoint::new(p.position + offset * reach, p.normal + tilt * 0.2);
    q.projected_pixel_size = p.projected_pixel_size;
    q
}

pub fn unit_offsets() -> impl Strategy<Value = (Vec3, Vec3)> {
    (vec3(-1.0..1.0), vec3(-1.0..1.0))
}

/// Every property the class implies for a set of records.
/// 1 + 2⁻²⁰: the f32 rounding up to which neighbor clamping keeps the triangle inequality.
pub const TRIANGLE_ROUNDING: f32 = 1.0 + 1.0 / 1_048_576.0;

pub fn check_invariants(records: &[Record], accuracy: f32) -> Result<(), TestCaseError> {
    for (j, rj) in records.iter().enumerate() {
        // Rmin ≤ R' ≤ Rmax, and R' is exactly the clamp of the current R.
        prop_assert!(rj.radius_min > 0.0 && rj.radius_min <= rj.radius_max);
        prop_assert!(rj.radius_max.is_finite());
        prop_assert!(rj.radius >= rj.radius_min && rj.radius <= rj.radius_max);
        prop_assert_eq!(
            rj.radius,
            rj.radius_unclamped.clamp(rj.radius_min, rj.radius_max)
        );
        // The gradient limit: over R' (over the ellipse for a Hessian record) the translational
        // term changes a channel by at most its own value (channels below 1/1000 of the
        // brightest measured against that floor).
        let floor = 1e-3 * rj.irradiance.max_element();
        for c in 0..3 {
            let g = rj.translational_gradient[c];
            let reach = match rj.anisotropy {
                None => g.length(),
                Some(a) => {
                    let u = g.dot(a.minor_axis);
                    ((g.length_squared() - u * u).max(0.0) + (a.ratio * u).powi(2)).sqrt()
                }
            };
            let change = reach * rj.radius;
            let allowed = rj.irradiance[c].max(floor);
            prop_assert!(
                change <= allowed * (1.0 + 1e-4) + 1e-30,
                "record {j} channel {c}: ‖∇t‖·R' = {change} > {allowed}"
            );
        }
        if let Some(a) = rj.anisotropy {
            prop_assert!(a.ratio >= 0.5 && a.ratio <= 1.0);
            prop_assert!(a.minor_axis.dot(rj.normal).abs() < 1e-3);
        }
        // Neighbor clamping: Rj ≤ Rk + ‖pj − pk‖ for every overlapping pair, up to the f32
        // rounding of two bounds from the same insertion (docs/design.md, 2⁻²⁰).
        for rk in records {
            let d = rj.position.distance(rk.position);
            if d < accuracy * (rj.radius + rk.radius) {
                prop_assert!(
                    rj.radius_unclamped <= (rk.radius_unclamped + d) * TRIANGLE_ROUNDING,
                    "R_j = {} > R_k + d = {} + {d}",
                    rj.radius_unclamped,
                    rk.radius_unclamped
                );
            }
        }
    }
    Ok(())
}

/// A valid round record at (1, 2, 3): E = 1, no gradients, R = R' = 0.5 in \[0.1, 1\].
pub fn plain_record() -> Record {
    Record {
        position: Vec3::new(1.0, 2.0, 3.0),
        normal: Vec3::Z,
        irradiance: Vec3::ONE,
        rotational_gradient: [Vec3::ZERO; 3],
        translational_gradient: [Vec3::ZERO; 3],
        radius_unclamped: 0.5,
        radius: 0.5,
        radius_min: 0.1,
        radius_max: 1.0,
        anisotropy: None,
    }
}

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78) of `bytes`, bit by bit: the checksum
/// cache files carry (docs/file-format.md), for tests that forge files behind valid checksums.
pub fn crc32c(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0x82F6_3B78
            } else {
                crc >> 1
            };
        }
    }
    !crc
}
