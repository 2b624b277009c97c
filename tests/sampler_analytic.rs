//! The stratified sampler against closed-form irradiance fields.

use std::f64::consts::PI;

use irradiance_cache::glam::{DVec3, Vec3};
use irradiance_cache::sampler::{
    HemisphereSampler, SampleRay, SampleResult, StratifiedParams, StratifiedSampler,
};
use irradiance_cache::{HemisphereEstimate, QueryPoint};
use proptest::prelude::*;

fn params(polar: u32, azimuthal: u32, seed: u64) -> StratifiedParams {
    StratifiedParams {
        polar_cells: polar,
        azimuthal_cells: azimuthal,
        seed,
        ..StratifiedParams::default()
    }
}

fn sample(
    caster: impl Fn(&SampleRay) -> SampleResult,
    point: QueryPoint,
    polar: u32,
    azimuthal: u32,
    seed: u64,
) -> HemisphereEstimate {
    StratifiedSampler::new(caster, params(polar, azimuthal, seed))
        .unwrap()
        .sample(&point)
}

#[test]
fn uniform_environment_gives_pi_l_and_no_gradients() {
    let l = Vec3::new(0.5, 1.0, 2.0);
    for normal in [Vec3::Z, Vec3::new(0.3, -0.8, 0.2).normalize(), -Vec3::X] {
        let point = QueryPoint::new(Vec3::new(1.0, 2.0, 3.0), normal);
        let e = sample(|_| SampleResult::escaped(l), point, 16, 50, 7);
        let expected = l * std::f32::consts::PI;
        assert!((e.irradiance - expected).abs().max_element() <= 1e-5 * expected.max_element());
        for c in 0..3 {
            assert!(
                e.rotational_gradient[c].length() < 1e-4,
                "{:?}",
                e.rotational_gradient
            );
            assert_eq!(e.translational_gradient[c], Vec3::ZERO);
        }
        assert_eq!(e.harmonic_mean_distance, f32::INFINITY);
        assert_eq!(e.minimum_distance, f32::INFINITY);
        assert_eq!(e.ray_count, 800);
        // Every direction lies in the hemisphere of the normal.
    }
}

#[test]
fn every_ray_leaves_the_surface_and_uses_a_fresh_seed() {
    let point = QueryPoint::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0).normalize());
    let rays = std::cell::RefCell::new(Vec::new());
    sample(
        |r: &SampleRay| {
            rays.borrow_mut().push(*r);
            SampleResult::escaped(Vec3::ONE)
        },
        point,
        8,
        24,
        3,
    );
    let rays = rays.into_inner();
    assert_eq!(rays.len(), 8 * 24);
    assert!(
        rays.iter()
            .all(|r| r.direction.dot(point.normal) > 0.0 && !r.diffuse_only)
    );
    let mut seeds: Vec<u64> = rays.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), rays.len());
}

#[test]
fn same_seed_and_point_give_the_same_record() {
    let caster =
        |r: &SampleRay| SampleResult::hit(1.0 + r.direction.x, Vec3::splat(r.direction.y.max(0.0)));
    let point = QueryPoint::new(Vec3::new(0.1, 0.2, 0.3), Vec3::Z);
    let a = sample(caster, point, 8, 25, 11);
    let b = sample(caster, point, 8, 25, 11);
    let c = sample(caster, point, 8, 25, 12);
    assert_eq!(a, b);
    assert_ne!(a, c);
}

/// Radiance 1 from directions with ω·b > 0 (b = (cos α, sin α, 0)), nothing elsewhere:
/// E = π/2, and rotating the normal z towards b by δ gives dE/dδ = ∫ ω·b dω over that
/// quarter sphere = π/2, so ∇r E = (π/2) z × b.
#[test]
fn half_bright_environment_matches_closed_form() {
    let point = QueryPoint::new(Vec3::ZERO, Vec3::Z);
    for alpha in [0.0f32, 0.3] {
        let b = Vec3::new(alpha.cos(), alpha.sin(), 0.0);
        let caster = |r: &SampleRay| {
            SampleResult::escaped(Vec3::splat(if r.direction.dot(b) > 0.0 {
                1.0
            } else {
                0.0
            }))
        };
        let expected = (DVec3::Z.cross(b.as_dvec3())) * (PI / 2.0);
        let mut previous = f64::INFINITY;
        for (m, n) in [(8, 24), (16, 48), (32, 96), (64, 192)] {
            // Mean errors over a few jitter seeds.
            let (mut e_error, mut g_error) = (0.0, 0.0);
            for seed in 0..8 {
                let e = sample(caster, point, m, n, seed);
                e_error += (f64::from(e.irradiance.x) - PI / 2.0).abs() / (PI / 2.0) / 8.0;
                let g = e.rotational_gradient[0].as_dvec3();
                g_error += (g - expected).length() / (PI / 2.0) / 8.0;
                assert_eq!(e.translational_gradient[0], Vec3::ZERO);
            }
            if alpha == 0.0 {
                // The wall falls on cell walls (N divisible by 4): with the exact cell
                // integrals both E and ∇r E are exact.
                assert!(
                    e_error < 1e-6 && g_error < 1e-5,
                    "{m}x{n}: E {e_error}, ∇r {g_error}"
                );
            } else {
                // Cells straddling the wall are sampled by one jittered ray: the error
                // shrinks with the column count.
                assert!(
                    g_error < 0.05 && e_error < 0.05,
                    "{m}x{n}: E {e_error}, ∇r {g_error}"
                );
                assert!(
                    g_error < previous,
                    "{m}x{n}: ∇r error {g_error} ≥ {previous}"
                );
                previous = g_error;
            }
        }
    }
}

/// Irradiance at `p` (normal +z) from a uniform emitting polygon of radiance 1 entirely
/// above the tangent plane: Lambert's contour formula E = ½ Σᵢ θᵢ (n · Γᵢ), θᵢ the angle the
/// edge subtends at p, Γᵢ the unit normal of the plane through p and the edge.
pub fn polygon_irradiance(p: DVec3, vertices: &[DVec3]) -> f64 {
    let n = DVec3::Z;
    let mut sum = 0.0;
    for i in 0..vertices.len() {
        let a = (vertices[i] - p).normalize();
        let b = (vertices[(i + 1) % vertices.len()] - p).normalize();
        let theta = a.dot(b).clamp(-1.0, 1.0).acos();
        sum += theta * n.dot(a.cross(b).normalize());
    }
    (0.5 * sum).abs()
}

/// A rectangular emitter of radiance 1, facing down, at height `HEIGHT` above the plane z = 0.
const LIGHT: [[f64; 2]; 4] = [[0.2, -0.5], [1.2, -0.5], [1.2, 0.5], [0.2, 0.5]];
const HEIGHT: f64 = 1.0;

fn light_vertices() -> Vec<DVec3> {
    LIGHT
        .iter()
        .map(|v| DVec3::new(v[0], v[1], HEIGHT))
        .collect()
}

fn light_caster(r: &SampleRay) -> SampleResult {
    if r.direction.z <= 0.0 {
        return SampleResult::escaped(Vec3::ZERO);
    }
    let t = (HEIGHT as f32 - r.origin.z) / r.direction.z;
    let hit = r.origin + r.direction * t;
    let inside = hit.x >= LIGHT[0][0] as f32
        && hit.x <= LIGHT[1][0] as f32
        && hit.y >= LIGHT[0][1] as f32
        && hit.y <= LIGHT[2][1] as f32;
    if inside {
        SampleResult::hit(t, Vec3::ONE)
    } else {
        SampleResult::escaped(Vec3::ZERO)
    }
}

/// Central finite differences of the closed-form irradiance, in the tangent plane.
fn finite_difference_gradient(p: DVec3) -> DVec3 {
    let h = 1e-4;
    let e = |q: DVec3| polygon_irradiance(q, &light_vertices());
    DVec3::new(
        (e(p + DVec3::X * h) - e(p - DVec3::X * h)) / (2.0 * h),
        (e(p + DVec3::Y * h) - e(p - DVec3::Y * h)) / (2.0 * h),
        0.0,
    )
}

/// Mean relative errors of E and of ∇t E over receiver points and seeds, for one grid size.
pub fn emitter_errors(m: u32, n: u32, seeds: u64) -> (f64, f64) {
    let points = [[0.0, 0.0], [-0.4, 0.3], [0.5, 0.2], [1.6, -0.3], [0.7, 0.9]];
    let (mut e_error, mut g_error, mut count) = (0.0, 0.0, 0.0);
    for [x, y] in points {
        let p = DVec3::new(x, y, 0.0);
        let exact = polygon_irradiance(p, &light_vertices());
        let gradient = finite_difference_gradient(p);
        for seed in 0..seeds {
            let q = QueryPoint::new(p.as_vec3(), Vec3::Z);
            let est = sample(light_caster, q, m, n, seed);
            e_error += (f64::from(est.irradiance.x) - exact).abs() / exact;
            let g = est.translational_gradient[0].as_dvec3();
            g_error += (g - gradient).length() / gradient.length();
            count += 1.0;
        }
    }
    (e_error / count, g_error / count)
}

#[test]
fn emitter_above_a_plane_matches_closed_form_and_finite_differences() {
    // The contour formula against a brute-force check: a tiny emitter straight above behaves
    // like a point of solid angle A/h² at normal incidence.
    let tiny: Vec<DVec3> = [[-1e-3, -1e-3], [1e-3, -1e-3], [1e-3, 1e-3], [-1e-3, 1e-3]]
        .iter()
        .map(|v| DVec3::new(v[0], v[1], 1.0))
        .collect();
    assert!((polygon_irradiance(DVec3::ZERO, &tiny) / 4e-6 - 1.0).abs() < 1e-5);

    // The table in docs/sampler.md: `cargo test --release --test sampler_analytic emitter -- --nocapture`.
    println!(
        "| M × N | rays | mean rel. error of E | mean rel. error of ∇t E vs finite differences |"
    );
    println!("|---|---|---|---|");
    let mut previous = (f64::INFINITY, f64::INFINITY);
    for (m, n) in [(4, 12), (8, 25), (16, 50), (32, 100), (64, 200)] {
        let (e, g) = emitter_errors(m, n, 8);
        println!("| {m} × {n} | {} | {e:.2e} | {g:.2e} |", m * n);
        assert!(e < previous.0 && g < previous.1, "{m}x{n}: E {e}, ∇t {g}");
        previous = (e, g);
    }
    // At the default 16×50 and finer the gradient is within a few percent.
    let (e, g) = emitter_errors(64, 200, 2);
    assert!(e < 0.01 && g < 0.05, "E {e}, ∇t {g}");
}

#[test]
fn gradients_predict_a_small_move() {
    // First-order extrapolation with the sampled gradient beats the zeroth-order one.
    let p = Vec3::new(0.5, 0.2, 0.0);
    let est = sample(light_caster, QueryPoint::new(p, Vec3::Z), 32, 100, 1);
    let step = Vec3::new(0.05, -0.03, 0.0);
    let exact = polygon_irradiance((p + step).as_dvec3(), &light_vertices());
    let zeroth = f64::from(est.irradiance.x);
    let first = zeroth + f64::from(step.dot(est.translational_gradient[0]));
    assert!((first - exact).abs() < 0.3 * (zeroth - exact).abs());
}

/// A black vertical strip x = d, 0 ≤ z ≤ h (infinitely long in y) under a uniform white sky.
/// In the x–z cross-section it spans polar angles from atan(d/h) to 90°, so (Nusselt, 2-D)
/// it blocks F = (1 − d/√(d² + h²))/2 of the hemisphere: E(d) = π (1 − F), and
/// dE/dd = (π/2) h² / (d² + h²)^{3/2}. Moving the point by +x brings it closer to the
/// wall: ∂E/∂x = −dE/dd. This is the occlusion case the min(r) rule of the gradient is for.
fn wall_caster(d: f32, h: f32) -> impl Fn(&SampleRay) -> SampleResult {
    move |r: &SampleRay| {
        if r.direction.x > 0.0 {
            let t = (d - r.origin.x) / r.direction.x;
            let z = r.origin.z + r.direction.z * t;
            if (0.0..=h).contains(&z) {
                return SampleResult::hit(t, Vec3::ZERO);
            }
        }
        SampleResult::escaped(Vec3::ONE)
    }
}

fn wall_errors(m: u32, n: u32, seeds: u64) -> (f64, f64) {
    let (mut e_error, mut g_error, mut count) = (0.0, 0.0, 0.0);
    let h = 1.0f64;
    for d in [0.25f64, 0.5, 1.0, 2.0] {
        let exact_e = PI * (1.0 - 0.5 * (1.0 - d / (d * d + h * h).sqrt()));
        let exact_g = -(PI / 2.0) * h * h / (d * d + h * h).powf(1.5);
        for seed in 0..seeds {
            let est = sample(
                wall_caster(d as f32, h as f32),
                QueryPoint::new(Vec3::ZERO, Vec3::Z),
                m,
                n,
                seed,
            );
            e_error += (f64::from(est.irradiance.x) - exact_e).abs() / exact_e;
            let g = est.translational_gradient[0].as_dvec3();
            g_error += (g - DVec3::new(exact_g, 0.0, 0.0)).length() / exact_g.abs();
            count += 1.0;
        }
    }
    (e_error / count, g_error / count)
}

#[test]
fn occluding_wall_matches_closed_form_gradient() {
    // The table in docs/sampler.md: `cargo test --release --test sampler_analytic occluding -- --nocapture`.
    println!("| M × N | rays | mean rel. error of E | mean rel. error of ∇t E vs closed form |");
    println!("|---|---|---|---|");
    let mut previous = f64::INFINITY;
    for (m, n) in [(4, 12), (8, 25), (16, 50), (32, 100), (64, 200)] {
        let (e, g) = wall_errors(m, n, 8);
        println!("| {m} × {n} | {} | {e:.2e} | {g:.2e} |", m * n);
        assert!(g < previous, "{m}x{n}: ∇t error {g} ≥ {previous}");
        previous = g;
        // First-order convergence: the wall between a sky cell and a wall cell is placed at the
        // wall cell's ray, which hits below the wall's edge, nearer than the edge itself.
        assert!(g * f64::from(m) < 2.5, "{m}x{n}: ∇t error {g}");
        if m >= 16 {
            assert!(e < 0.01, "{m}x{n}: E error {e}");
        }
    }
}

fn arbitrary_radiance() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => 0.0f32..10.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(-1.0f32),
        1 => Just(1e30f32),
        1 => Just(f32::MAX),
    ]
}

fn arbitrary_distance() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => 1e-6f32..10.0,
        1 => Just(0.0f32),
        1 => Just(-0.0f32),
        1 => Just(f32::MIN_POSITIVE),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(-3.0f32),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Corners (distances → 0), rays that all escape, and NaN or infinite radiance from the
    /// caster never produce NaN or infinity in the estimate.
    #[test]
    fn degenerate_casters_give_finite_estimates(
        table in proptest::collection::vec((arbitrary_radiance(), arbitrary_distance()), 1..64),
        m in 1u32..8,
        n in 1u32..12,
        normal in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
    ) {
        let normal = Vec3::new(normal.0, normal.1, normal.2).try_normalize().unwrap_or(Vec3::Z);
        let caster = |r: &SampleRay| {
            let i = (r.seed % table.len() as u64) as usize;
            let (l, d) = table[i];
            SampleResult::hit(d, Vec3::new(l, l * 0.5, 1.0))
        };
        let e = sample(caster, QueryPoint::new(Vec3::ONE, normal), m, n, 0);
        prop_assert!(e.irradiance.is_finite() && e.irradiance.min_element() >= 0.0, "{e:?}");
        for c in 0..3 {
            prop_assert!(e.rotational_gradient[c].is_finite());
            prop_assert!(e.translational_gradient[c].is_finite());
        }
        prop_assert!(!e.harmonic_mean_distance.is_nan() && e.harmonic_mean_distance >= 0.0);
        prop_assert!(!e.minimum_distance.is_nan() && e.minimum_distance >= 0.0);
    }
}
