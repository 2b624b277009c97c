//! The derivatives against finite differences and closed forms.

use super::*;
use crate::query::QueryPoint;
use crate::sampler::Pcg32;

fn numeric_edge(r0: DVec3, r1: DVec3, n: DVec3, x: DVec3) -> f64 {
    EdgeDerivatives::new(r0 - x, r1 - x, n).value
}

#[test]
fn edge_value_is_lamberts_term() {
    let (r0, r1, n) = (
        DVec3::new(1.0, 0.0, 1.0),
        DVec3::new(0.0, 1.0, 1.0),
        DVec3::Z,
    );
    let theta = r0.normalize().dot(r1.normalize()).acos();
    let lambert = theta * n.dot(r0.cross(r1).normalize());
    assert!((EdgeDerivatives::new(r0, r1, n).value - lambert).abs() < 1e-12);
}

#[test]
fn edge_derivatives_match_finite_differences() {
    let mut rng = Pcg32::new(3, 3);
    let mut r = || f64::from(rng.next_f32()) * 2.0 - 1.0;
    for _ in 0..200 {
        let r0 = DVec3::new(r(), r(), 0.2 + r().abs());
        let r1 = DVec3::new(r(), r(), 0.2 + r().abs());
        let n = DVec3::new(0.2 * r(), 0.2 * r(), 1.0).normalize();
        let d = EdgeDerivatives::new(r0, r1, n);
        let h = 1e-5;
        for axis in 0..3 {
            let mut dx = DVec3::ZERO;
            dx[axis] = h;
            let fd = (numeric_edge(r0, r1, n, dx) - numeric_edge(r0, r1, n, -dx)) / (2.0 * h);
            assert!(
                (fd - d.gradient[axis]).abs() < 1e-6 * (1.0 + fd.abs()),
                "grad {axis}: {fd} vs {}",
                d.gradient[axis]
            );
            let fd_grad = (EdgeDerivatives::new(r0 - dx, r1 - dx, n).gradient
                - EdgeDerivatives::new(r0 + dx, r1 + dx, n).gradient)
                / (2.0 * h);
            let column = d.hessian.col(axis);
            assert!(
                (fd_grad - column).length() < 1e-5 * (1.0 + column.length()),
                "hessian column {axis}: {fd_grad:?} vs {column:?}"
            );
        }
    }
}

#[test]
fn mesh_of_a_dome_covers_the_hemisphere_up_to_its_border() {
    // Unit dome, radiance 1: E of the mesh is π minus the uncovered ring below the last
    // band (projected solid angle ≈ π/(2M) or less), and positive: the orientation is right.
    let mut grid = HemisphereGrid::new(16, 48).unwrap();
    let mut rng = Pcg32::new(1, 2);
    grid.jitter(&QueryPoint::new(Vec3::ZERO, Vec3::Z), &mut rng);
    for c in grid.cells_mut() {
        c.distance = 1.0;
        c.radiance = Vec3::ONE;
    }
    let values = vec![1.0; grid.cells().len()];
    let e = mesh_derivatives(&grid, &values).value;
    let pi = std::f64::consts::PI;
    assert!(e > pi * (1.0 - 1.0 / 16.0) && e < pi, "{e}");
}

#[test]
fn mesh_derivatives_match_finite_differences_of_the_mesh() {
    // A room-like hemisphere: distances and values vary per cell.
    let mut grid = HemisphereGrid::new(8, 24).unwrap();
    let mut rng = Pcg32::new(9, 9);
    grid.jitter(&QueryPoint::new(Vec3::ZERO, Vec3::Z), &mut rng);
    let mut values = Vec::new();
    for c in grid.cells_mut() {
        c.distance = 0.5 + 2.0 * rng.next_f32();
        values.push(f64::from(rng.next_f32()));
    }
    let verts = vertices(&grid);
    let at = |x: DVec3| mesh_derivatives_at(&grid, &verts, &[&values], x)[0];
    let d = at(DVec3::ZERO);
    let h = 1e-5;
    for axis in 0..2 {
        let mut dx = DVec3::ZERO;
        dx[axis] = h;
        let fd = (at(dx).value - at(-dx).value) / (2.0 * h);
        assert!(
            (fd - d.gradient[axis]).abs() < 1e-6,
            "{fd} vs {}",
            d.gradient[axis]
        );
        let fd_grad = (at(dx).gradient - at(-dx).gradient) / (2.0 * h);
        assert!((fd_grad - d.hessian.col(axis)).length() < 1e-4 * (1.0 + fd_grad.length()));
    }
}

#[test]
fn tangent_eigen_decomposition() {
    let h = DMat3::from_cols(
        DVec3::new(3.0, 1.0, 0.0),
        DVec3::new(1.0, 3.0, 0.0),
        DVec3::new(0.0, 0.0, 7.0),
    );
    let th = tangent_hessian(&h, Vec3::X, Vec3::Y);
    assert!((th.major_eigenvalue - 2.0).abs() < 1e-6 && (th.minor_eigenvalue - 4.0).abs() < 1e-6);
    let expected = Vec3::new(1.0, -1.0, 0.0).normalize();
    assert!(th.major_axis.dot(expected).abs() > 1.0 - 1e-6);
    assert!(th.minor_axis.dot(th.major_axis).abs() < 1e-6);
}

// ---------------------------------------------------------------------------------------
// The occlusion-aware Hessian against Lambert's closed form for a black rectangle.

use std::f64::consts::PI;

use glam::Vec3;

use crate::sampler::{
    HemisphereSampler, SampleRay, SampleResult, StratifiedParams, StratifiedSampler,
};

/// E, ∇E and H of the grid's mesh for per-cell `values` (one per cell, row-major), each
/// polygon valued at its farthest vertex. Points are relative to the grid origin, the normal
/// is the grid's.
fn mesh_derivatives(grid: &HemisphereGrid, values: &[f64]) -> MeshDerivatives {
    let verts = vertices(grid);
    mesh_derivatives_at(grid, &verts, &[values], DVec3::ZERO)[0]
}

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

fn sample_mesh(occluder: &Occluder, p: DVec3, m: u32, n: u32, seed: u64) -> (f64, DVec3, [f64; 3]) {
    let params = StratifiedParams {
        polar_cells: m,
        azimuthal_cells: n,
        seed,
        ..StratifiedParams::default()
    };
    let mut sampler = StratifiedSampler::new(occluder.caster(), params).unwrap();
    sampler.sample(&QueryPoint::new(p.as_vec3(), Vec3::Z));
    let grid = sampler.grid();
    let values: Vec<f64> = grid
        .cells()
        .iter()
        .map(|c| f64::from(c.radiance.x))
        .collect();
    let d = mesh_derivatives(grid, &values);
    let h = d.hessian;
    (
        d.value,
        d.gradient,
        [h.x_axis.x, 0.5 * (h.y_axis.x + h.x_axis.y), h.y_axis.y],
    )
}

#[test]
fn occluder_hessian_converges_to_the_closed_form() {
    let occluder = Occluder {
        x: [-0.3, 0.7],
        y: [-0.4, 0.4],
        z: 0.5,
    };
    let points = [
        DVec3::ZERO,
        DVec3::new(0.4, 0.2, 0.0),
        DVec3::new(-0.5, 0.0, 0.0),
    ];
    println!("| M × N | rays | rel. error of E | rel. error of ∇E | rel. error of H |");
    println!("|---|---|---|---|---|");
    let mut previous = f64::INFINITY;
    for (m, n) in [(8, 25), (16, 50), (32, 100), (64, 200)] {
        let (mut e_err, mut g_err, mut h_err, mut count) = (0.0, 0.0, 0.0, 0.0);
        for &p in &points {
            let exact_e = occluder.irradiance(p);
            let (exact_g, exact_h) = occluder.derivatives(p);
            let h_norm = exact_h.iter().map(|v| v * v).sum::<f64>().sqrt();
            for seed in 0..4 {
                let (e, g, h) = sample_mesh(&occluder, p, m, n, seed);
                e_err += (e - exact_e).abs() / exact_e;
                g_err += (DVec3::new(g.x, g.y, 0.0) - exact_g).length() / exact_g.length();
                let dh: f64 = h
                    .iter()
                    .zip(&exact_h)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt();
                h_err += dh / h_norm;
                count += 1.0;
            }
        }
        let (e_err, g_err, h_err) = (e_err / count, g_err / count, h_err / count);
        println!(
            "| {m} × {n} | {} | {e_err:.2e} | {g_err:.2e} | {h_err:.2e} |",
            m * n
        );
        assert!(
            h_err < previous,
            "{m}x{n}: Hessian error {h_err} did not shrink"
        );
        previous = h_err;
    }
    assert!(previous < 0.1, "finest grid Hessian error {previous}");
}

#[test]
fn eigen_axes_follow_the_occluder() {
    // A long thin occluder along y above the receiver: E changes fastest across it (x), so
    // the minor axis (larger |λ|) is x and the major axis is y.
    let occluder = Occluder {
        x: [-0.1, 0.1],
        y: [-3.0, 3.0],
        z: 0.4,
    };
    let (_, _, h) = sample_mesh(&occluder, DVec3::ZERO, 32, 100, 1);
    let th = tangent_hessian(
        &DMat3::from_cols(
            DVec3::new(h[0], h[1], 0.0),
            DVec3::new(h[1], h[2], 0.0),
            DVec3::ZERO,
        ),
        Vec3::X,
        Vec3::Y,
    );
    let (_, exact) = occluder.derivatives(DVec3::ZERO);
    assert!(th.minor_axis.x.abs() > 0.99, "{th:?}");
    assert!(th.major_axis.y.abs() > 0.99, "{th:?}");
    assert!(
        (f64::from(th.minor_eigenvalue) / exact[0] - 1.0).abs() < 0.15,
        "{th:?} vs {exact:?}"
    );
}

#[test]
fn hessian_records_take_their_radii_from_the_closed_form_eigenvalues() {
    use crate::config::{ErrorControl, SpacingLimits};
    use crate::{Aabb, IrradianceCache};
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
