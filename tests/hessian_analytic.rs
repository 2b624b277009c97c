//! The occlusion-aware gradient and Hessian against closed forms.

use std::f64::consts::PI;

use irradiance_cache::QueryPoint;
use irradiance_cache::glam::{DVec3, Vec3};
use irradiance_cache::sampler::{
    HemisphereSampler, SampleRay, SampleResult, StratifiedParams, StratifiedSampler,
};

/// Lambert's contour formula for a polygon above the receiver (normal +z) at `p`.
fn polygon_irradiance(p: DVec3, vertices: &[DVec3]) -> f64 {
    let mut sum = 0.0;
    for i in 0..vertices.len() {
        let a = (vertices[i] - p).normalize();
        let b = (vertices[(i + 1) % vertices.len()] - p).normalize();
        sum += a.dot(b).clamp(-1.0, 1.0).acos() * DVec3::Z.dot(a.cross(b).normalize());
    }
    (0.5 * sum).abs()
}

/// A black rectangle [x0, x1] × [y0, y1] at height z under a white sky: E = π − E_rect.
struct Occluder {
    x: [f64; 2],
    y: [f64; 2],
    z: f64,
}

impl Occluder {
    fn corners(&self) -> Vec<DVec3> {
        vec![
            DVec3::new(self.x[0], self.y[0], self.z),
            DVec3::new(self.x[1], self.y[0], self.z),
            DVec3::new(self.x[1], self.y[1], self.z),
            DVec3::new(self.x[0], self.y[1], self.z),
        ]
    }

    fn irradiance(&self, p: DVec3) -> f64 {
        PI - polygon_irradiance(p, &self.corners())
    }

    fn caster(&self) -> impl Fn(&SampleRay) -> SampleResult + '_ {
        move |r: &SampleRay| {
            if r.direction.z > 0.0 {
                let t = (self.z as f32 - r.origin.z) / r.direction.z;
                let hit = r.origin + r.direction * t;
                let inside = (self.x[0] as f32..=self.x[1] as f32).contains(&hit.x)
                    && (self.y[0] as f32..=self.y[1] as f32).contains(&hit.y);
                if inside {
                    return SampleResult::hit(t, Vec3::ZERO);
                }
            }
            SampleResult::escaped(Vec3::ONE)
        }
    }

    /// Central differences of the closed form: gradient and tangent Hessian (xx, xy, yy).
    fn derivatives(&self, p: DVec3) -> (DVec3, [f64; 3]) {
        let h = 1e-3;
        let e = |dx: f64, dy: f64| self.irradiance(p + DVec3::new(dx, dy, 0.0));
        let gradient = DVec3::new(
            (e(h, 0.0) - e(-h, 0.0)) / (2.0 * h),
            (e(0.0, h) - e(0.0, -h)) / (2.0 * h),
            0.0,
        );
        let xx = (e(h, 0.0) - 2.0 * e(0.0, 0.0) + e(-h, 0.0)) / (h * h);
        let yy = (e(0.0, h) - 2.0 * e(0.0, 0.0) + e(0.0, -h)) / (h * h);
        let xy = (e(h, h) - e(h, -h) - e(-h, h) + e(-h, -h)) / (4.0 * h * h);
        (gradient, [xx, xy, yy])
    }
}

#[test]
fn hessian_records_take_their_radii_from_the_closed_form_eigenvalues() {
    use irradiance_cache::config::{ErrorControl, SpacingLimits};
    use irradiance_cache::{Aabb, IrradianceCache};
    // The long occluder along y: across it (x) E curves strongly, along it hardly at all.
    let occluder = Occluder {
        x: [-0.1, 0.1],
        y: [-3.0, 3.0],
        z: 0.4,
    };
    let params = StratifiedParams {
        polar_cells: 48,
        azimuthal_cells: 150,
        hessian: true,
        ..StratifiedParams::default()
    };
    let mut sampler = StratifiedSampler::new(occluder.caster(), params).unwrap();
    let point = QueryPoint::new(Vec3::ZERO, Vec3::Z);
    let estimate = sampler.sample(&point);
    let cache = IrradianceCache::builder(Aabb::new(Vec3::splat(-5.0), Vec3::splat(5.0)))
        .error_control(ErrorControl::Hessian)
        .limits(SpacingLimits::World {
            min: 1e-4,
            max: 10.0,
        })
        .build()
        .unwrap();
    let id = cache.insert(&point, &estimate).unwrap();
    let record = cache.records()[id.index()];
    let anisotropy = record.anisotropy.expect("a Hessian record is elliptical");

    // The Hessian is taken of the relative values 0.99·L/mean(L) + 0.01; with cosine-weighted
    // samples mean(L) = E/π, so λ_relative = 0.99·π·λ_E/E.
    let exact_e = occluder.irradiance(DVec3::ZERO);
    let (_, exact_h) = occluder.derivatives(DVec3::ZERO);
    let lambda = 0.99 * PI * exact_h[0] / exact_e;
    let scene_size = 10.0f64;
    let expected_minor = (4.0 * scene_size * scene_size / lambda.abs()).powf(0.25);
    let minor = f64::from(record.radius * anisotropy.ratio);
    assert!(
        (minor / expected_minor - 1.0).abs() < 0.05,
        "minor {minor} vs {expected_minor}"
    );
    // Along the occluder E hardly changes: the 2:1 limit sets the major semi-axis.
    assert_eq!(anisotropy.ratio, 0.5);
    assert!(anisotropy.minor_axis.x.abs() > 0.99, "{anisotropy:?}");
}
