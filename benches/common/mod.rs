//! Synthetic record sets shaped like a real cache, shared by the benchmarks.
#![allow(dead_code)]

use irradiance_cache::__bench::RecordIndex;
use irradiance_cache::__bench::RecordStore;
use irradiance_cache::config::{WeightFunction, Weighting};
use irradiance_cache::glam::Vec3;
use irradiance_cache::record::Record;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{Aabb, QueryPoint};

/// A 10 × 10 × 10 room: six walls plus two inner slabs, so records lie on surfaces.
pub const ROOM: f32 = 10.0;

pub fn room_bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::splat(ROOM))
}

/// A random point on one of the room's surfaces, with its normal.
pub fn surface_point(rng: &mut Pcg32) -> (Vec3, Vec3) {
    let (u, v) = (rng.next_f32() * ROOM, rng.next_f32() * ROOM);
    match rng.next_u32() % 8 {
        0 => (Vec3::new(u, v, 0.0), Vec3::Z),
        1 => (Vec3::new(u, v, ROOM), -Vec3::Z),
        2 => (Vec3::new(u, 0.0, v), Vec3::Y),
        3 => (Vec3::new(u, ROOM, v), -Vec3::Y),
        4 => (Vec3::new(0.0, u, v), Vec3::X),
        5 => (Vec3::new(ROOM, u, v), -Vec3::X),
        6 => (Vec3::new(u, v, 3.0), Vec3::Z),
        _ => (Vec3::new(u * 0.5, 6.0, v), -Vec3::Y),
    }
}

/// Total surface area of the room's surfaces above.
pub fn surface_area() -> f32 {
    6.0 * ROOM * ROOM + ROOM * ROOM + 0.5 * ROOM * ROOM
}

/// `count` records on the room's surfaces whose footprints a·R' cover every point about
/// `coverage` times on average (R' log-uniform over a factor 4, like a real cache's mix of
/// corners and open walls).
pub fn records(count: usize, coverage: f32, accuracy: f32, seed: u64) -> Vec<Record> {
    let mut rng = Pcg32::new(seed, 1);
    let mean_footprint = (coverage * surface_area() / (std::f32::consts::PI * count as f32)).sqrt();
    (0..count)
        .map(|_| {
            let (position, normal) = surface_point(&mut rng);
            let footprint = mean_footprint * 2.0f32.powf(2.0 * rng.next_f32() - 1.0);
            let radius = footprint / accuracy;
            let e = 1.0 + rng.next_f32();
            Record {
                position,
                normal,
                irradiance: Vec3::new(e, 0.9 * e, 0.8 * e),
                rotational_gradient: [Vec3::new(0.1, -0.1, 0.0); 3],
                translational_gradient: [Vec3::new(0.01, 0.02, 0.0); 3],
                radius_unclamped: radius,
                radius,
                radius_min: radius * 0.25,
                radius_max: radius * 4.0,
                anisotropy: None,
            }
        })
        .collect()
}

/// Query points on the same surfaces.
pub fn queries(count: usize, seed: u64) -> Vec<QueryPoint> {
    let mut rng = Pcg32::new(seed, 2);
    (0..count)
        .map(|_| {
            let (p, n) = surface_point(&mut rng);
            QueryPoint::new(p, n)
        })
        .collect()
}

/// A store over index `I` holding `records`, indexed for lookups up to `max_accuracy`.
pub fn store<I: RecordIndex>(records: &[Record], max_accuracy: f32) -> RecordStore<I> {
    let weighting = Weighting::default();
    let mut store = RecordStore::<I>::new(room_bounds());
    for r in records {
        store
            .push(*r, weighting.support_radius(r, max_accuracy))
            .unwrap();
    }
    store
}
