//! Light selection per receiver: lights grouped from triangles, densities that match the
//! samples, the same irradiance as selection by power, with less variance.

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache_tracer::light::groups::group;
use irradiance_cache_tracer::light::{EmissiveTriangle, LightSelection, Lights};

/// The two triangles of a square of side `side` centred at `center` in a plane y = const,
/// emitting downwards (`down`) or upwards, first scene triangle index `first`.
fn square(
    center: Vec3,
    side: f32,
    down: bool,
    radiance: Vec3,
    first: u32,
) -> [EmissiveTriangle; 2] {
    let h = side / 2.0;
    let [a, b, c, d] = [
        center + Vec3::new(-h, 0.0, -h),
        center + Vec3::new(h, 0.0, -h),
        center + Vec3::new(h, 0.0, h),
        center + Vec3::new(-h, 0.0, h),
    ];
    let normal = if down { Vec3::NEG_Y } else { Vec3::Y };
    let tri = |vertices: [Vec3; 3], triangle| EmissiveTriangle {
        triangle,
        vertices,
        normal,
        area: side * side / 2.0,
        radiance,
    };
    [tri([a, b, c], first), tri([a, c, d], first + 1)]
}

/// A small bright square above the receiver, a large dim one far off, and one that faces
/// away from it: 6 triangles, 3 lights.
fn emitters() -> Vec<EmissiveTriangle> {
    let near = square(Vec3::new(0.3, 1.0, 0.0), 0.2, true, Vec3::splat(20.0), 0);
    let far = square(Vec3::new(8.0, 3.0, 0.0), 4.0, true, Vec3::splat(2.0), 2);
    let away = square(Vec3::new(0.0, 2.0, 0.0), 1.0, false, Vec3::splat(5.0), 4);
    [near, far, away].concat()
}

/// Irradiance at the origin (normal +y) by `n` light samples, and the variance of one.
fn irradiance(lights: &Lights, n: u32, seed: u64) -> (f64, f64) {
    let receiver = lights.at(Vec3::ZERO, Vec3::Y);
    let mut rng = Pcg32::new(seed, 3);
    let (mut sum, mut square_sum) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let u = [0.0, rng.next_f32(), rng.next_f32(), rng.next_f32()];
        let value = receiver.sample(u).map_or(0.0, |s| {
            f64::from(s.radiance.x * s.direction.dot(Vec3::Y).max(0.0) / s.pdf)
        });
        sum += value;
        square_sum += value * value;
    }
    let mean = sum / f64::from(n);
    (mean, square_sum / f64::from(n) - mean * mean)
}

#[test]
fn triangles_group_into_connected_coplanar_lights() {
    let e = emitters();
    let weights: Vec<f32> = e.iter().map(|t| t.area).collect();
    let (groups, group_of) = group(&e, &weights);
    assert_eq!(groups.len(), 3);
    assert_eq!(group_of[0], group_of[1]);
    assert_eq!(group_of[2], group_of[3]);
    assert_ne!(group_of[0], group_of[2]);
    assert_ne!(group_of[2], group_of[4]);
}

#[test]
fn receiver_selection_keeps_the_irradiance_and_cuts_its_variance() {
    let power = Lights::new(emitters(), 6, None, LightSelection::Power);
    let receiver = Lights::new(emitters(), 6, None, LightSelection::Receiver);
    let n = 400_000;
    let (e_power, var_power) = irradiance(&power, n, 1);
    let (e_receiver, var_receiver) = irradiance(&receiver, n, 2);
    let sigma = ((var_power + var_receiver) / f64::from(n)).sqrt();
    assert!(
        (e_power - e_receiver).abs() < 4.0 * sigma,
        "power {e_power}, receiver {e_receiver}, σ {sigma}"
    );
    assert!(
        var_receiver < 0.5 * var_power,
        "variance per sample: receiver {var_receiver}, power {var_power}"
    );
}

#[test]
fn a_sample_density_matches_the_density_of_its_point() {
    // One triangle per light, told apart by radiance.
    let e: Vec<EmissiveTriangle> = emitters()
        .into_iter()
        .step_by(2)
        .enumerate()
        .map(|(i, t)| EmissiveTriangle {
            triangle: i as u32,
            radiance: Vec3::splat(1.0 + i as f32),
            ..t
        })
        .collect();
    let lights = Lights::new(e, 3, None, LightSelection::Receiver);
    let (position, normal) = (
        Vec3::new(0.1, 0.0, 0.2),
        Vec3::new(0.2, 1.0, 0.0).normalize(),
    );
    let receiver = lights.at(position, normal);
    let mut rng = Pcg32::new(9, 1);
    let mut seen = [0u32; 3];
    for _ in 0..2_000 {
        let u = [0.0, rng.next_f32(), rng.next_f32(), rng.next_f32()];
        let Some(s) = receiver.sample(u) else {
            continue;
        };
        let triangle = (s.radiance.x - 1.0).round() as u32;
        seen[triangle as usize] += 1;
        let point = s.point.expect("a triangle sample has a point");
        let pdf = lights.triangle_pdf(triangle, position, normal, point);
        assert!((pdf - s.pdf).abs() <= 1e-4 * s.pdf, "{pdf} vs {}", s.pdf);
    }
    // The light that faces away gets no samples; the others do.
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
    assert_eq!(seen[2], 0);
    assert_eq!(
        lights.triangle_pdf(2, position, normal, Vec3::new(0.0, 2.0, 0.0)),
        0.0
    );
}

#[test]
fn lights_below_the_horizon_get_no_samples() {
    // A receiver facing down, below every light: nothing can reach it.
    let lights = Lights::new(emitters(), 6, None, LightSelection::Receiver);
    let receiver = lights.at(Vec3::ZERO, Vec3::NEG_Y);
    let mut rng = Pcg32::new(4, 2);
    for _ in 0..1_000 {
        let u = [0.0, rng.next_f32(), rng.next_f32(), rng.next_f32()];
        assert!(receiver.sample(u).is_none());
    }
}
