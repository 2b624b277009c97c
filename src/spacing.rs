//! Insertion heuristics: how large a new record's validity region is.
//!
//! The pipeline, in the order of Křivánek et al. 2008 (SIGGRAPH class, ch. 2–3), each step a
//! switch in [`SpacingConfig`](crate::config::SpacingConfig):
//!
//! 1. **Ray length.** R = harmonic mean N / Σ 1/dᵢ (Ward 1988) or the minimum dᵢ of the
//!    hemisphere rays ([`DistanceMeasure`]).
//! 2. **Gradient limit** (Křivánek et al. 2006). R = min(R, 1/‖∇t E/E‖): first-order
//!    extrapolation may not change E by more than 100% over R. Taken per colour channel, the
//!    most restrictive channel wins ([`gradient_radius_limit`]).
//! 3. **Clamp** (Tabellion & Lamorlette 2004). R' = max(min(R, Rmax), Rmin), with \[Rmin, Rmax\]
//!    in world space or from the projected pixel size ([`SpacingLimits`]).
//! 4. **Gradient scaling.** If R < R': ∇t E ← ∇t E · R/R', so the gradient limit of step 2
//!    still holds over the enlarged radius R'.
//! 5. **Neighbor clamping** (Křivánek et al. 2006, [`crate::neighbor`]): R may shrink later;
//!    [`reclamp`] then redoes steps 3–4 from the record's stored Rmin/Rmax.
//!
//! After steps 2–4, ‖∇t E_c‖ · R' ≤ E_c for every channel c: over the footprint a·R' the
//! translational term changes a channel by at most a·100%.
//!
//! [`ErrorControl::Hessian`] replaces steps 1–2 by second-order error control: an elliptical
//! record sized from the irradiance Hessian ([`hessian_ellipse`]); steps 3–5 stay.

use glam::{DVec3, Vec3};

use crate::config::{DistanceMeasure, ErrorControl, SpacingConfig};
use crate::error::EstimateError;
use crate::estimate::{HemisphereEstimate, TangentHessian};
use crate::query::QueryPoint;
use crate::record::{Anisotropy, Gradient, Record};

/// What sanitising an estimate changed (see [`prepare_record`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sanitised {
    /// Negative irradiance channels were raised to 0.
    pub negative_irradiance: bool,
    /// A gradient with a NaN or infinite component was replaced by zero.
    pub non_finite_gradient: bool,
    /// A negative ray distance was raised to 0.
    pub negative_distance: bool,
}

impl Sanitised {
    /// Whether anything was changed.
    pub fn any(&self) -> bool {
        self.negative_irradiance || self.non_finite_gradient || self.negative_distance
    }
}

/// The largest radius over which the first-order extrapolation changes no channel by more
/// than 100%: min over channels c of E_c / ‖∇t E_c‖ (Křivánek et al. 2006).
///
/// A channel darker than 1/1000 of the brightest is measured against that floor, so an
/// invisible channel cannot collapse the radius. `f32::INFINITY` when there is no gradient.
pub fn gradient_radius_limit(irradiance: Vec3, translational_gradient: &Gradient) -> f32 {
    // In f64: squaring an f32 gradient beyond 1.8·10¹⁹ (or below 10⁻¹⁹) would overflow
    // (underflow) and skip the limit.
    radius_limit(irradiance, translational_gradient, DVec3::length)
}

/// Per channel c, the change the first-order term may make over a record: E_c, but at least
/// 1/1000 of the brightest channel, so an invisible channel cannot collapse the radius (the
/// one brightness floor of the gradient limit, the elliptical limit and the ellipse cap).
fn allowed_changes(irradiance: Vec3) -> [f64; 3] {
    let floor = 1e-3 * f64::from(irradiance.max_element());
    std::array::from_fn(|c| f64::from(irradiance[c]).max(floor))
}

/// min over channels of [`allowed_changes`]_c / `rate(∇t E_c)` for the channels whose rate is
/// positive; `f32::INFINITY` when none is.
fn radius_limit(irradiance: Vec3, gradient: &Gradient, rate: impl Fn(DVec3) -> f64) -> f32 {
    let allowed = allowed_changes(irradiance);
    let mut limit = f64::INFINITY;
    for (c, g) in gradient.iter().enumerate() {
        let rate = rate(g.as_dvec3());
        if rate > 0.0 {
            limit = limit.min(allowed[c] / rate);
        }
    }
    limit as f32
}

/// Builds a new record from a hemisphere estimate with steps 1–4 of the pipeline (neighbor
/// clamping is the store's job, it needs the other records).
///
/// # Errors
/// [`EstimateError::NonFiniteIrradiance`] if an irradiance channel is NaN or infinite;
/// [`EstimateError::NanDistance`] if the chosen ray distance is NaN.
///
/// # Sanitisation
/// Negative irradiance channels become 0; a gradient vector with a non-finite component
/// becomes zero; a negative distance becomes 0 (R' is then Rmin). An infinite distance (all
/// rays escaped) is valid and clamps to Rmax. The returned [`Sanitised`] says what changed.
pub fn prepare_record(
    point: &QueryPoint,
    estimate: &HemisphereEstimate,
    config: &SpacingConfig,
    scene_size: f32,
) -> Result<(Record, Sanitised), EstimateError> {
    let mut sanitised = Sanitised::default();
    if !estimate.irradiance.is_finite() {
        return Err(EstimateError::NonFiniteIrradiance);
    }
    let irradiance = estimate.irradiance.max(Vec3::ZERO);
    sanitised.negative_irradiance = irradiance != estimate.irradiance;

    let mut finite_or_zero = |g: &Gradient| {
        g.map(|v| {
            if v.is_finite() {
                v
            } else {
                sanitised.non_finite_gradient = true;
                Vec3::ZERO
            }
        })
    };
    let rotational_gradient = finite_or_zero(&estimate.rotational_gradient);
    let mut translational_gradient = finite_or_zero(&estimate.translational_gradient);

    // Steps 1–2.
    let (mut radius_unclamped, anisotropy) = match (config.error_control, estimate.hessian) {
        (ErrorControl::Hessian, Some(hessian)) => {
            let hessian = tangent_to(&hessian, point.normal);
            let ellipse = hessian_ellipse(
                &hessian,
                irradiance,
                &translational_gradient,
                config.gradient_limit,
                scene_size,
            );
            (ellipse.major_radius, Some(ellipse.anisotropy))
        }
        _ => {
            let distance = match config.distance {
                DistanceMeasure::HarmonicMean => estimate.harmonic_mean_distance,
                DistanceMeasure::Minimum => estimate.minimum_distance,
            };
            if distance.is_nan() {
                return Err(EstimateError::NanDistance);
            }
            if distance < 0.0 {
                sanitised.negative_distance = true;
            }
            let mut radius = distance.max(0.0);
            if config.gradient_limit {
                radius = radius.min(gradient_radius_limit(irradiance, &translational_gradient));
            }
            (radius, None)
        }
    };
    if radius_unclamped.is_nan() {
        radius_unclamped = 0.0;
    }

    // Step 3.
    let (radius_min, radius_max) = config
        .limits
        .radius_range(point.projected_pixel_size, scene_size);
    let radius = clamp_radius(radius_unclamped, radius_min, radius_max);

    // Step 4.
    if config.gradient_scaling {
        let scale = gradient_scale(radius_unclamped, radius);
        translational_gradient = translational_gradient.map(|g| g * scale);
        if let Some(a) = anisotropy {
            cap_gradient_over_ellipse(&mut translational_gradient, irradiance, radius, &a);
        }
    }

    let record = Record {
        position: point.position,
        normal: point.normal,
        irradiance,
        rotational_gradient,
        translational_gradient,
        radius_unclamped,
        radius,
        radius_min,
        radius_max,
        anisotropy,
    };
    Ok((record, sanitised))
}

/// The ellipse Hessian-based error control gives a record (see [`ErrorControl::Hessian`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HessianEllipse {
    /// The major semi-axis: the record's unclamped R.
    pub major_radius: f32,
    /// The minor axis and the ratio of the semi-axes.
    pub anisotropy: Anisotropy,
}

/// Semi-axes from a tangent Hessian: rᵢ = (4 S²/|λᵢ|)^{1/4}, each capped by the gradient along
/// it if `gradient_limit`, then anisotropy limited to 2:1 (the longer axis shortened).
pub fn hessian_ellipse(
    hessian: &TangentHessian,
    irradiance: Vec3,
    translational_gradient: &Gradient,
    gradient_limit: bool,
    scene_size: f32,
) -> HessianEllipse {
    let from_eigenvalue = |lambda: f32| {
        let lambda = f64::from(lambda.abs());
        if lambda > 0.0 && lambda.is_finite() {
            (4.0 * f64::from(scene_size).powi(2) / lambda).powf(0.25) as f32
        } else {
            f32::INFINITY
        }
    };
    // Along an axis u the first-order term changes channel c by |∇t E_c · u| per unit length.
    let along = |axis: Vec3| {
        if !gradient_limit {
            return f32::INFINITY;
        }
        radius_limit(irradiance, translational_gradient, |g| {
            g.dot(axis.as_dvec3()).abs()
        })
    };
    let (mut u_major, mut u_minor) = (hessian.major_axis, hessian.minor_axis);
    let mut major = from_eigenvalue(hessian.major_eigenvalue).min(along(u_major));
    let mut minor = from_eigenvalue(hessian.minor_eigenvalue).min(along(u_minor));
    if minor > major {
        std::mem::swap(&mut major, &mut minor);
        std::mem::swap(&mut u_major, &mut u_minor);
    }
    // Anisotropy ≤ 2:1.
    major = major.min(2.0 * minor);
    let ratio = if major > 0.0 && major.is_finite() {
        (minor / major).clamp(Anisotropy::MIN_RATIO, 1.0)
    } else {
        1.0
    };
    HessianEllipse {
        major_radius: major,
        anisotropy: Anisotropy {
            minor_axis: u_minor,
            ratio,
        },
    }
}

/// The Hessian's axes made exact unit tangents of `normal` (a renderer's own Hessian may be
/// slightly off the plane), and non-finite eigenvalues read as 0 (an unbounded axis).
fn tangent_to(hessian: &TangentHessian, normal: Vec3) -> TangentHessian {
    let projected = hessian.minor_axis - normal * normal.dot(hessian.minor_axis);
    let minor_axis = projected
        .try_normalize()
        .unwrap_or_else(|| crate::geometry::tangent_frame(normal).0);
    let finite = |l: f32| if l.is_finite() { l } else { 0.0 };
    TangentHessian {
        major_axis: normal.cross(minor_axis),
        minor_axis,
        major_eigenvalue: finite(hessian.major_eigenvalue),
        minor_eigenvalue: finite(hessian.minor_eigenvalue),
    }
}

/// Scales each channel's translational gradient so that over the ellipse (semi-axes R' and
/// ρR') the first-order term changes it by at most its own value:
/// R' · √((∇t E_c · v)² + ρ² (∇t E_c · u)²) ≤ E_c.
fn cap_gradient_over_ellipse(
    gradient: &mut Gradient,
    irradiance: Vec3,
    radius: f32,
    anisotropy: &Anisotropy,
) {
    let allowed_changes = allowed_changes(irradiance);
    for (c, g) in gradient.iter_mut().enumerate() {
        // In f64, for the same reason as `gradient_radius_limit`.
        let gd = g.as_dvec3();
        let u = gd.dot(anisotropy.minor_axis.as_dvec3());
        let v_squared = (gd.length_squared() - u * u).max(0.0);
        let ratio = f64::from(anisotropy.ratio);
        let change = f64::from(radius) * (v_squared + (ratio * u).powi(2)).sqrt();
        let allowed = allowed_changes[c];
        if change > allowed {
            *g = (gd * (allowed / change)).as_vec3();
        }
    }
}

/// Shrinks a record's unclamped radius R to `radius_unclamped` (if smaller) and redoes steps
/// 3–4 from its stored Rmin/Rmax: R' = max(min(R, Rmax), Rmin) ([`clamp_radius`]), and with
/// `gradient_scaling` the translational gradient rescaled to min(1, R/R') of its sampled
/// value ([`gradient_scale`]). Returns whether R shrank. Neighbor clamping calls it; clamping
/// always operates on R, never on R'.
pub(crate) fn reclamp(record: &mut Record, radius_unclamped: f32, gradient_scaling: bool) -> bool {
    // `!(a < b)` also refuses NaN.
    if !(radius_unclamped < record.radius_unclamped) {
        return false;
    }
    let old_scale = gradient_scale(record.radius_unclamped, record.radius);
    record.radius_unclamped = radius_unclamped.max(0.0);
    record.radius = clamp_radius(
        record.radius_unclamped,
        record.radius_min,
        record.radius_max,
    );
    if gradient_scaling {
        let new_scale = gradient_scale(record.radius_unclamped, record.radius);
        // The scale only ever shrinks; from a zero scale the gradient is already zero.
        let ratio = if old_scale > 0.0 {
            new_scale / old_scale
        } else {
            0.0
        };
        if ratio < 1.0 {
            record.translational_gradient = record.translational_gradient.map(|g| g * ratio);
        }
    }
    true
}

/// min(1, R/R'): the factor step 4 of the pipeline scales the translational gradient by.
#[must_use]
fn gradient_scale(radius_unclamped: f32, radius: f32) -> f32 {
    if radius_unclamped >= radius {
        1.0
    } else {
        radius_unclamped / radius
    }
}

/// R' = max(min(R, Rmax), Rmin): step 3 of the pipeline, for a new record and for every
/// re-clamp ([`reclamp`]).
#[inline]
#[must_use]
fn clamp_radius(radius_unclamped: f32, radius_min: f32, radius_max: f32) -> f32 {
    radius_unclamped.clamp(radius_min, radius_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SpacingLimits;

    fn estimate(distance: f32, gradient: Vec3) -> HemisphereEstimate {
        HemisphereEstimate {
            translational_gradient: [gradient; 3],
            ..HemisphereEstimate::uniform(Vec3::ONE, distance)
        }
    }

    #[test]
    fn pipeline_follows_the_class() {
        let point = QueryPoint::new(Vec3::ZERO, Vec3::Z);
        let config = SpacingConfig {
            limits: SpacingLimits::World { min: 0.1, max: 1.0 },
            ..SpacingConfig::default()
        };
        // Gradient 1/0.5 relative: R = min(2, 0.5) = 0.5; inside [0.1, 1].
        let (r, _) = prepare_record(&point, &estimate(2.0, Vec3::X * 2.0), &config, 1.0).unwrap();
        assert_eq!((r.radius_unclamped, r.radius), (0.5, 0.5));
        assert_eq!(r.translational_gradient[0], Vec3::X * 2.0);
        // Gradient 1/0.05: R = 0.05 < Rmin = 0.1: R' = 0.1, gradient halved.
        let (r, _) = prepare_record(&point, &estimate(2.0, Vec3::X * 20.0), &config, 1.0).unwrap();
        assert_eq!((r.radius_unclamped, r.radius), (0.05, 0.1));
        assert!((r.translational_gradient[0].x - 10.0).abs() < 1e-5);
        // ‖∇t‖·R' ≤ E.
        assert!(r.translational_gradient[0].length() * r.radius <= 1.0 + 1e-6);
    }

    #[test]
    fn pixel_limits_scale_with_the_pixel_size() {
        let limits = SpacingLimits::Pixels { min: 2.0, max: 8.0 };
        let (lo, hi) = limits.radius_range(Some(0.01), 100.0);
        assert!((lo - 0.02).abs() < 1e-6 && (hi - 0.08).abs() < 1e-6);
        // Rmax stays within the scene.
        let (lo, hi) = limits.radius_range(Some(50.0), 100.0);
        assert_eq!((lo, hi), (100.0, 100.0));
        // Without a pixel size: the world default.
        let (lo, hi) = limits.radius_range(None, 100.0);
        assert!((lo - 0.5).abs() < 1e-5 && (hi - 32.0).abs() < 1e-4);
    }

    #[test]
    fn limits_that_overflow_or_underflow_stay_representable() {
        let world = SpacingLimits::World {
            min: 0.5,
            max: 1e30,
        };
        assert_eq!(world.radius_range(None, 1e30), (5e29, f32::MAX));
        let tiny = SpacingLimits::World {
            min: 1e-20,
            max: 1e-10,
        };
        let (lo, hi) = tiny.radius_range(None, 1e-30);
        assert_eq!(lo, f32::MIN_POSITIVE);
        assert!(hi > 0.0 && lo <= hi);
        let pixels = SpacingLimits::Pixels {
            min: 1e-20,
            max: 1e-10,
        };
        let (lo, hi) = pixels.radius_range(Some(1e-30), 1.0);
        assert_eq!(lo, f32::MIN_POSITIVE);
        assert!(hi > 0.0 && hi.is_finite() && lo <= hi);
    }

    #[test]
    fn escaped_rays_clamp_to_rmax_and_zero_distance_to_rmin() {
        let point = QueryPoint::new(Vec3::ZERO, Vec3::Z);
        let config = SpacingConfig {
            limits: SpacingLimits::World { min: 0.1, max: 1.0 },
            ..SpacingConfig::default()
        };
        let (r, _) =
            prepare_record(&point, &estimate(f32::INFINITY, Vec3::ZERO), &config, 1.0).unwrap();
        assert_eq!(r.radius, 1.0);
        let (r, s) = prepare_record(&point, &estimate(-1.0, Vec3::X), &config, 1.0).unwrap();
        assert_eq!((r.radius_unclamped, r.radius), (0.0, 0.1));
        assert!(s.negative_distance);
        assert_eq!(r.translational_gradient[0], Vec3::ZERO);
    }

    fn hessian(major: f32, minor: f32) -> TangentHessian {
        TangentHessian {
            major_axis: Vec3::X,
            minor_axis: Vec3::Y,
            major_eigenvalue: major,
            minor_eigenvalue: minor,
        }
    }

    #[test]
    fn hessian_radii_follow_the_eigenvalues_with_limited_anisotropy() {
        let flat = [Vec3::ZERO; 3];
        // λ = 4·S²/r⁴: S = 10, r = 5 ⇒ λ = 0.64; r = 4 ⇒ λ = 400/256.
        let e = hessian_ellipse(&hessian(0.64, 400.0 / 256.0), Vec3::ONE, &flat, true, 10.0);
        assert!((e.major_radius - 5.0).abs() < 1e-4, "{e:?}");
        assert!((e.anisotropy.ratio - 0.8).abs() < 1e-4);
        assert_eq!(e.anisotropy.minor_axis, Vec3::Y);
        // 16:1 in eigenvalues is 2:1 in radii; 256:1 is capped to 2:1.
        let e = hessian_ellipse(&hessian(0.64, 0.64 * 256.0), Vec3::ONE, &flat, true, 10.0);
        assert!(
            (e.major_radius - 2.5).abs() < 1e-4 && e.anisotropy.ratio == 0.5,
            "{e:?}"
        );
        // A zero eigenvalue is an unbounded axis, limited by the other one.
        let e = hessian_ellipse(&hessian(0.0, 0.64), Vec3::ONE, &flat, true, 10.0);
        assert!((e.major_radius - 10.0).abs() < 1e-3 && e.anisotropy.ratio == 0.5);
        // A steep gradient along the major axis shortens it below the minor one: the axes swap.
        let steep = [Vec3::new(1.0, 0.0, 0.0); 3];
        let e = hessian_ellipse(&hessian(0.64, 400.0 / 256.0), Vec3::ONE, &steep, true, 10.0);
        assert!((e.major_radius - 2.0).abs() < 1e-4, "{e:?}");
        assert_eq!(e.anisotropy.minor_axis, Vec3::X);
        assert_eq!(e.anisotropy.ratio, 0.5);
    }

    #[test]
    fn hessian_records_fall_back_to_the_split_sphere_without_a_hessian() {
        let point = QueryPoint::new(Vec3::ZERO, Vec3::Z);
        let config = SpacingConfig {
            error_control: ErrorControl::Hessian,
            limits: SpacingLimits::World {
                min: 0.01,
                max: 1.0,
            },
            ..SpacingConfig::default()
        };
        let (r, _) = prepare_record(&point, &estimate(0.5, Vec3::ZERO), &config, 10.0).unwrap();
        assert_eq!((r.radius, r.anisotropy), (0.5, None));
        let with = HemisphereEstimate {
            hessian: Some(hessian(0.64, 400.0 / 256.0)),
            ..estimate(0.5, Vec3::new(0.0, 0.5, 0.0))
        };
        let (r, _) = prepare_record(&point, &with, &config, 10.0).unwrap();
        // Major 5 (gradient along x is 0), minor min(4, 1/0.5 = 2) = 2 → major capped at 4.
        assert!((r.radius - 4.0).abs() < 1e-4, "{r:?}");
        let a = r.anisotropy.unwrap();
        assert_eq!((a.minor_axis, a.ratio), (Vec3::Y, 0.5));
        // The gradient is capped over the ellipse: 4 · 0.5 · 0.5 = 1 ≤ E = 1.
        assert!(r.translational_gradient[0].y * a.ratio * r.radius <= 1.0 + 1e-5);
    }

    #[test]
    fn reclamp_only_shrinks_and_rescales() {
        let point = QueryPoint::new(Vec3::ZERO, Vec3::Z);
        let config = SpacingConfig {
            limits: SpacingLimits::World { min: 0.1, max: 1.0 },
            ..SpacingConfig::default()
        };
        let (mut r, _) = prepare_record(&point, &estimate(0.5, Vec3::X), &config, 1.0).unwrap();
        assert!(!reclamp(&mut r, 0.6, true));
        assert!(reclamp(&mut r, 0.05, true));
        assert_eq!((r.radius_unclamped, r.radius), (0.05, 0.1));
        assert!((r.translational_gradient[0].x - 0.5).abs() < 1e-6);
        assert!(reclamp(&mut r, 0.025, true));
        assert!((r.translational_gradient[0].x - 0.25).abs() < 1e-6);
    }
}
