//! Generators of records, queries and parameters for the comparisons.

use glam::Vec3;
use proptest::prelude::*;

use crate::config::{HatProduct, TabellionLamorlette, Ward, Weighting};
use crate::{HemisphereEstimate, QueryPoint};

/// A coordinate inside the bounds, or ±10^e for e in [−30, 30]: around and far outside them.
pub(super) fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        2 => 0.0f32..10.0,
        1 => (any::<bool>(), -30.0f32..30.0).prop_map(|(negative, e)| {
            let v = 10f32.powf(e);
            if negative { -v } else { v }
        }),
        1 => (0.0f32..10.0, -30.0f32..0.0).prop_map(|(x, e)| x + 10f32.powf(e)),
    ]
}

pub(super) fn position() -> impl Strategy<Value = Vec3> {
    (coordinate(), coordinate(), coordinate()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

pub(super) fn weighting(kind: u8) -> Weighting {
    match kind {
        0 => Weighting::Ward(Ward),
        1 => Weighting::TabellionLamorlette(TabellionLamorlette::default()),
        _ => Weighting::HatProduct(HatProduct::default()),
    }
}

/// Floats at the edges: NaN, infinities, signed zeros, subnormals, tiny, huge, negative.
pub(super) fn extreme_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f32::from_bits(1)),
        Just(f32::MIN_POSITIVE),
        Just(1e-30),
        Just(1e30),
        Just(f32::MAX),
        Just(f32::MIN),
        Just(-1.0),
        Just(0.5),
        Just(1.0),
        Just(2.0),
        -1e3f32..1e3,
    ]
}

pub(super) fn extreme_vec3() -> impl Strategy<Value = Vec3> {
    (extreme_f32(), extreme_f32(), extreme_f32()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A shading point on one of a few planes of a 10-unit box (so records cluster on
/// surfaces, as in a scene), with a slightly perturbed normal and a pixel size.
pub(super) fn surface_point() -> impl Strategy<Value = QueryPoint> {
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
pub(super) fn clustered_point() -> impl Strategy<Value = QueryPoint> {
    (0usize..3, 0.0f32..1.0, 0.0f32..1.0, 0.005f32..0.05).prop_map(|(plane, u, v, pixel)| {
        let (position, normal) = match plane {
            0 => (Vec3::new(u, v, 0.0), Vec3::Z),
            1 => (Vec3::new(u, 0.0, v), Vec3::Y),
            _ => (Vec3::new(0.0, u, v), Vec3::X),
        };
        QueryPoint::new(position, normal).with_pixel_size(pixel)
    })
}

pub(super) fn vec3(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
    (range.clone(), range.clone(), range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A ray distance: tiny, ordinary, or infinite (all rays escaped).
pub(super) fn distance() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => 0.01f32..20.0,
        1 => 0.0f32..0.01,
        1 => Just(f32::INFINITY),
    ]
}

/// A valid estimate with random irradiance, gradients and distances.
pub(super) fn estimate() -> impl Strategy<Value = HemisphereEstimate> {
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
pub(super) fn near(p: &QueryPoint, offset: Vec3, tilt: Vec3, reach: f32) -> QueryPoint {
    let mut q = QueryPoint::new(p.position + offset * reach, p.normal + tilt * 0.2);
    q.projected_pixel_size = p.projected_pixel_size;
    q
}

pub(super) fn unit_offsets() -> impl Strategy<Value = (Vec3, Vec3)> {
    (vec3(-1.0..1.0), vec3(-1.0..1.0))
}
