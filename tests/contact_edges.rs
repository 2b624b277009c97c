//! Records at concave edges and cracks: a shading point that lies on another surface must
//! not make an outlier record.
//!
//! The analytic scene: a floor y = 0 (x ≥ 0) meets a wall x = 0 (y ≥ g, facing +x, a crack
//! of height g under it when g > 0), both of radiance 0.5. Rays that escape see the sky
//! inside the room (radiance 1, every escaping direction with dₓ ≥ 0) or, having slipped
//! under or through the wall, the bright exterior (radiance 5, dₓ < 0). An infinite wall
//! covers exactly the half-hemisphere dₓ < 0 of every floor point, so the exact irradiance
//! is the same everywhere on the floor: E = π(½·0.5 + ½·1) = 0.75π.
//!
//! The floor's underside is lit by the exterior too (radiance 5), as a tracer shades a
//! two-sided surface seen from below. A point exactly on the edge, or a rounding error behind
//! the wall, or beside a crack, leaks: without contact handling its record sees the exterior through half its hemisphere
//! (E ≈ 3π, four times its neighbours). The ray caster below follows the contract of
//! `RayCaster`: it starts rays off the geometric plane, reports every hit at t ≥ 0 and says
//! whether it hit a back face.

use std::f32::consts::PI;

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::{SampleRay, SampleResult, StratifiedParams, StratifiedSampler};
use irradiance_cache::{Aabb, HemisphereSampler, IrradianceCache, QueryPoint};

const PIXEL: f32 = 0.01;
const EXACT: f32 = 0.75 * PI;

/// The floor-and-wall scene with a crack of height `gap` under the wall.
fn edge_caster(gap: f32) -> impl Fn(&SampleRay) -> SampleResult + Clone {
    move |ray: &SampleRay| {
        let o = ray.origin + ray.geometric_normal * 1e-6;
        let d = ray.direction;
        let mut best: Option<SampleResult> = None;
        let mut consider = |t: f32, result: SampleResult| {
            if t >= 0.0 && best.is_none_or(|b| t < b.distance) {
                best = Some(result);
            }
        };
        if d.y < 0.0 && o.y >= 0.0 {
            let t = -o.y / d.y;
            if o.x + t * d.x >= 0.0 {
                consider(t, SampleResult::hit(t, Vec3::splat(0.5)));
            }
        }
        // The floor seen from below, lit by the exterior (a two-sided surface, as tracers
        // shade it).
        if d.y > 0.0 && o.y < 0.0 {
            let t = -o.y / d.y;
            if o.x + t * d.x >= 0.0 {
                consider(t, SampleResult::hit_back_face(t, Vec3::splat(5.0)));
            }
        }
        // The wall, approached from the room (front) or from behind it (back).
        let front = o.x >= 0.0 && d.x < 0.0;
        if front || (o.x < 0.0 && d.x > 0.0) {
            let t = -o.x / d.x;
            if o.y + t * d.y >= gap {
                let result = if front {
                    SampleResult::hit(t, Vec3::splat(0.5))
                } else {
                    SampleResult::hit_back_face(t, Vec3::ZERO)
                };
                consider(t, result);
            }
        }
        best.unwrap_or_else(|| {
            SampleResult::escaped(Vec3::splat(if d.x < 0.0 { 5.0 } else { 1.0 }))
        })
    }
}

fn floor_point(x: f32) -> QueryPoint {
    QueryPoint::new(Vec3::new(x, 0.0, 0.0), Vec3::Y).with_pixel_size(PIXEL)
}

fn params(contact_pixels: f32) -> StratifiedParams {
    StratifiedParams {
        contact_pixels,
        ..StratifiedParams::default()
    }
}

fn irradiance(gap: f32, x: f32, contact_pixels: f32) -> (f32, bool) {
    let mut sampler = StratifiedSampler::new(edge_caster(gap), params(contact_pixels))
        .expect("valid sampler parameters");
    let e = sampler.sample(&floor_point(x));
    (e.irradiance.x, e.contact_resampled)
}

#[test]
fn a_point_two_pixels_from_the_wall_is_exact() {
    let (e, resampled) = irradiance(0.0, 2.0 * PIXEL, 0.05);
    assert!(!resampled);
    assert!((e / EXACT - 1.0).abs() < 0.01, "{e} vs {EXACT}");
}

/// On the edge, or a rounding error in front of or behind the wall: the rays touch the
/// wall (front or back), the point is moved half a pixel into the room and the record
/// matches its neighbour. Without contact handling the point behind the wall leaks (the
/// test shows it does) and the others make zero-distance records.
#[test]
fn points_on_a_concave_edge_give_records_like_their_neighbours() {
    for x in [-1e-7, 0.0, 1e-7] {
        let (unhandled, _) = irradiance(0.0, x, 0.0);
        let (e, resampled) = irradiance(0.0, x, 0.05);
        println!(
            "x = {x:e}: E/exact unhandled {:.3}, handled {:.4}",
            unhandled / EXACT,
            e / EXACT
        );
        if x < 0.0 {
            assert!(unhandled > 2.0 * EXACT, "behind the wall it does not leak");
        }
        assert!(resampled, "x = {x}");
        assert!((e / EXACT - 1.0).abs() < 0.01, "x = {x}: {e} vs {EXACT}");
    }
}

/// A crack of 10⁻⁴ under the wall (a T-junction's gap at this scale): a point beside it,
/// whose steep rays touch the wall's foot, is moved half a pixel, where the crack subtends a
/// negligible angle. (A point inside the crack's mouth sees the exterior through it as
/// through a window: no ray touches anything, and nothing tells it from a real opening.)
#[test]
fn a_point_beside_a_crack_gives_a_record_like_its_neighbours() {
    for x in [1e-5, 3e-5] {
        let (leaky, _) = irradiance(1e-4, x, 0.0);
        let (e, resampled) = irradiance(1e-4, x, 0.05);
        println!(
            "x = {x:e}: leaky E/exact {:.3}, handled {:.4}",
            leaky / EXACT,
            e / EXACT
        );
        assert!(
            leaky > 2.0 * EXACT,
            "x = {x}: the crack does not leak ({leaky})"
        );
        assert!(resampled, "x = {x}");
        assert!((e / EXACT - 1.0).abs() < 0.02, "x = {x}: {e} vs {EXACT}");
    }
}

/// Through the cache: records on the edge and two pixels away interpolate the same value.
#[test]
fn the_cache_has_no_blotch_along_the_edge() {
    let cache = IrradianceCache::builder(Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)))
        .build()
        .expect("valid configuration");
    let mut sampler = StratifiedSampler::new(edge_caster(0.0), StratifiedParams::default())
        .expect("valid sampler parameters");
    let edge = cache
        .get_or_insert_with(&floor_point(0.0), &mut sampler)
        .expect("valid query")
        .irradiance();
    let beside = cache
        .get_or_insert_with(&floor_point(2.0 * PIXEL), &mut sampler)
        .expect("valid query")
        .irradiance();
    assert!((edge.x / beside.x - 1.0).abs() < 0.02, "{edge} vs {beside}");
    assert_eq!(cache.stats().contact_resamples, 1);
}

/// A caster that reports distance 0 for every ray (contacts all around: moving does not
/// help) gives a finite record of the minimum radius that does not spread.
#[test]
fn a_caster_that_touches_everywhere_gives_a_minimum_radius_record() {
    let touching = |_: &SampleRay| SampleResult::hit(0.0, Vec3::ONE);
    let mut sampler = StratifiedSampler::new(touching, StratifiedParams::default())
        .expect("valid sampler parameters");
    let estimate = sampler.sample(&floor_point(0.0));
    assert!(estimate.contact_resampled, "moved once, to no avail");
    assert_eq!(estimate.harmonic_mean_distance, 0.0);
    assert!(estimate.irradiance.is_finite());
    let cache = IrradianceCache::builder(Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)))
        .build()
        .expect("valid configuration");
    cache
        .get_or_insert_with(&floor_point(0.0), &mut sampler)
        .expect("valid query");
    let record = cache.records()[0];
    assert_eq!(record.radius, record.radius_min);
    assert!(record.irradiance.is_finite());
    // Its support is the minimum footprint: a point a few pixels away is not covered.
    let far = floor_point(record.radius_min * 0.5);
    assert!(cache.lookup(&far).expect("valid query").is_none());
}

/// A caster that leaks half its rays everywhere (every dₓ < 0 ray sees the exterior, no
/// close hit anywhere) cannot be told from a real window: the records are uniformly
/// brighter, never a spot, and the record count stays that of a smooth field.
#[test]
fn a_caster_that_leaks_half_its_rays_gives_smooth_records() {
    let leaking = |ray: &SampleRay| {
        let l = if ray.direction.x < 0.0 { 5.0 } else { 1.0 };
        SampleResult::escaped(Vec3::splat(l))
    };
    let mut sampler = StratifiedSampler::new(leaking, StratifiedParams::default())
        .expect("valid sampler parameters");
    let values: Vec<f32> = [0.0, 0.1, 0.2, 0.3]
        .iter()
        .map(|&x| sampler.sample(&floor_point(x)).irradiance.x)
        .collect();
    for v in &values {
        assert!((v / (3.0 * PI) - 1.0).abs() < 0.01, "{values:?}");
    }
}

/// Normals averaged across the edge (the shading normal leans 45° towards the room's
/// diagonal, the geometric one is the floor's): the point is moved along the floor, not
/// along the tilted tangent plane, which would sink it under the floor and let it see
/// the exterior. Edge records then match their neighbours two pixels away.
#[test]
fn points_on_an_edge_with_averaged_normals_give_records_like_their_neighbours() {
    let shading = Vec3::new(1.0, 1.0, 0.0).normalize();
    let at = |x: f32| {
        let mut sampler = StratifiedSampler::new(edge_caster(0.0), params(0.05))
            .expect("valid sampler parameters");
        let query = QueryPoint::new(Vec3::new(x, 0.0, 0.0), shading)
            .with_geometric_normal(Vec3::Y)
            .with_pixel_size(PIXEL);
        sampler.sample(&query).irradiance.x
    };
    let neighbour = at(2.0 * PIXEL);
    for x in [-1e-7, 0.0, 1e-7] {
        let e = at(x);
        println!(
            "averaged normals, x = {x:e}: E / neighbour {:.4}",
            e / neighbour
        );
        assert!(
            (e / neighbour - 1.0).abs() < 0.02,
            "x = {x}: {e} vs {neighbour}"
        );
    }
}

/// A ceiling z = 0 (facing −z) with a single-sided panel 0.1 below it over x ≥ 0, as a
/// Cornell-box light hangs just under its ceiling; the panel's top is a black back face and
/// the room below is radiance 1. A camera ray grazing past the panel's edge lands on the
/// ceiling in the thin gap above it; its closest hit is the panel straight below.
fn gap_caster(ray: &SampleRay) -> SampleResult {
    let o = ray.origin;
    let d = ray.direction;
    if d.z < 0.0 {
        let t = (-0.1 - o.z) / d.z;
        let x = o.x + t * d.x;
        if t >= 0.0 && (0.0..=10.0).contains(&x) {
            return SampleResult::hit_back_face(t, Vec3::ZERO);
        }
    }
    SampleResult::escaped(Vec3::ONE)
}

/// Moving a point in a thin gap "away from" a contact straight below it can only take it
/// deeper into the gap, where every ray meets the panel (E ≈ 0, a black record). The sampler
/// keeps the moved hemisphere only if its closest hit is farther than the first one's: for
/// every jitter seed the estimate is the gap point's own (as without contact handling) or
/// one from outside the gap, never darker.
#[test]
fn a_point_in_a_thin_gap_is_not_moved_deeper_into_it() {
    let sampler = |seed, contact_pixels| {
        StratifiedSampler::new(
            gap_caster,
            StratifiedParams {
                seed,
                contact_pixels,
                ..StratifiedParams::default()
            },
        )
        .expect("valid sampler parameters")
    };
    for seed in 0..16 {
        let (mut handled, mut unhandled) = (sampler(seed, 0.05), sampler(seed, 0.0));
        for x in [0.02, 0.05, 0.1] {
            let point = QueryPoint::new(Vec3::new(x, 0.0, 0.0), -Vec3::Z).with_pixel_size(4.0);
            let (e, own) = (handled.sample(&point), unhandled.sample(&point));
            assert!(e.contact_resampled, "seed {seed}, x = {x}: a contact");
            assert!(
                e.irradiance.x >= own.irradiance.x && own.irradiance.x > 0.1 * PI,
                "seed {seed}, x = {x}: E = {} against the point's own {}",
                e.irradiance.x,
                own.irradiance.x
            );
        }
    }
}
