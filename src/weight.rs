//! Weighting functions: how much a record contributes at a query point.
//!
//! The interpolated irradiance is E(p) = Σ wᵢ Eᵢ(p) / Σ wᵢ over the records with wᵢ > 0,
//! Eᵢ(p) the record's extrapolation (`crate::Record::extrapolate`). Every built-in weight
//! is zero outside the footprint ‖p − pᵢ‖ < a·R'ᵢ, for opposite-facing normals, and for
//! records in front of the point ([`is_in_front`]). Distances are measured with
//! [`Record::relative_distance`], so every weight also honours the ellipse of a
//! Hessian-based record (the table writes the spherical case).
//!
//! "Inside the footprint" is [`crate::geometry::in_support`] with radius a·R' for every
//! built-in weight: the same `f64` test the record store and the octrees use, so no index
//! sees a record another one misses.
//!
//! | weight | formula | at the border |
//! |---|---|---|
//! | [`Ward`] (1988) | w = 1/ε, ε = ‖p−pᵢ‖/R' + √(1 − n·nᵢ), used if ε < a | 1/a: a step |
//! | [`TabellionLamorlette`] (2004) | w = 1 − max(‖p−pᵢ‖/(aR'), √(1−n·nᵢ)/√(1−cos θmax)) | 0 |
//! | [`HatProduct`] (Radiance-style) | w = (1 − ‖p−pᵢ‖/(aR')) · (1 − ‖n−nᵢ‖/‖n−nᵢ‖max) | 0 |
//!
//! Implement [`WeightFunction`] to plug in your own.

use crate::error::ConfigError;
use crate::query::QueryPoint;
use crate::record::Record;

/// How much a record contributes at a query point.
///
/// `weight` must be finite and non-negative, and zero wherever the point is farther from
/// the record than [`support_radius`](Self::support_radius): the spatial index only offers
/// records whose support sphere contains the point. Non-finite weights are ignored.
pub trait WeightFunction: Send + Sync {
    /// The weight wᵢ(p) ≥ 0 of `record` at `point` for accuracy `a`; 0 means unused.
    fn weight(&self, record: &Record, point: &QueryPoint, accuracy: f32) -> f32;

    /// Radius of the sphere around the record outside which [`weight`](Self::weight) is 0
    /// for accuracy `a`. The default, a·R', fits every built-in weight.
    fn support_radius(&self, record: &Record, accuracy: f32) -> f32 {
        record.footprint(accuracy)
    }

    /// Runs `visitor` with the concrete weight function: an enum over several weights (such
    /// as [`Weighting`]) matches once here, so that the per-record loop of a lookup is
    /// compiled for the selected weight instead of matching for every candidate. The
    /// crate's mechanics, not part of the API: `WeightVisitor` cannot be named outside the
    /// crate, so the method can be neither called nor overridden there.
    #[doc(hidden)]
    fn dispatch<V: WeightVisitor>(&self, visitor: V) -> V::Output
    where
        Self: Sized,
    {
        visitor.visit(self)
    }
}

/// Work to run with a concrete weight function, through `WeightFunction::dispatch`. Public
/// in a private module: the crate's lookups implement it, nobody else can name it.
pub trait WeightVisitor {
    /// What the work returns.
    type Output;
    /// Does the work with `weight`.
    fn visit<W: WeightFunction>(self, weight: &W) -> Self::Output;
}

/// Scale-free tolerance of the "in front" test, as a fraction of the record's footprint a·R'.
pub const IN_FRONT_TOLERANCE: f32 = 0.05;

/// Whether the record lies in front of the query point (Ward et al. 1988):
///
/// dᵢ(p) = (p − pᵢ)·(n + nᵢ)/2 < −τ·a·R'ᵢ,  τ = [`IN_FRONT_TOLERANCE`],
///
/// and, for a query with a geometric normal n_g, also (p − pᵢ)·n_g < −τ·a·R'ᵢ.
///
/// Such a record sits on a surface closer to the light (a step, a ledge) and would leak
/// its illumination. dᵢ vanishes to second order on smooth surfaces (exactly on spheres and
/// cylinders), so the tolerance only has to absorb tessellation; scaling it by the footprint
/// makes the test independent of the scene's units.
///
/// The second condition is for shading normals that lean off the surface, as vertex normals
/// averaged over hard edges do across a whole face: there dᵢ is not zero on a flat face,
/// and the first test alone would reject the records on one side of the point only (those
/// the normals lean away from), biasing interpolation. A real step fails both.
pub fn is_in_front(record: &Record, point: &QueryPoint, accuracy: f32) -> bool {
    let offset = point.position - record.position;
    let tolerance = -IN_FRONT_TOLERANCE * record.footprint(accuracy);
    let d = 0.5 * offset.dot(point.normal + record.normal);
    d < tolerance
        && point
            .geometric_normal
            .is_none_or(|n| offset.dot(n) < tolerance)
}

/// The built-in weights' cheap rejections, run before anything else because most candidates
/// an index proposes fail one of them: `Some(n·nᵢ)` if the normals face the same side
/// (n·nᵢ > 0) and the point lies inside the support sphere a·R' ([`Record::supports`]).
#[inline]
fn facing_in_support(record: &Record, point: &QueryPoint, accuracy: f32) -> Option<f32> {
    let cos = point.normal.dot(record.normal);
    (cos > 0.0 && record.supports(point.position, accuracy)).then_some(cos)
}

/// The classical weight of Ward et al. 1988: w = 1/ε with
/// ε = ‖p − pᵢ‖/R'ᵢ + √(1 − n·nᵢ), the record used if ε < a. Unbounded (infinite at the
/// record, clamped to 10⁶/a) and discontinuous at the border, where it jumps from 1/a to 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ward;

impl WeightFunction for Ward {
    #[inline]
    fn weight(&self, record: &Record, point: &QueryPoint, accuracy: f32) -> f32 {
        let Some(cos) = facing_in_support(record, point, accuracy) else {
            return 0.0;
        };
        let epsilon = record.relative_distance(point.position) + (1.0 - cos).max(0.0).sqrt();
        if !(epsilon < accuracy) || is_in_front(record, point, accuracy) {
            return 0.0;
        }
        1.0 / epsilon.max(1e-6 * accuracy)
    }
}

/// The bounded weight of Tabellion & Lamorlette 2004:
/// w = 1 − max(‖p − pᵢ‖/(a·R'ᵢ), √(1 − n·nᵢ)/√(1 − cos θmax)), w clamped at 0.
///
/// In their notation w = 1 − κ·max(…) with the distance term ‖p − pᵢ‖/R; here κ = 1 and
/// their R is our footprint a·R'. It lies in \[0, 1\], is 1 at the record, and 0 at and
/// beyond the footprint's border and for normals θmax apart (10° in the paper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TabellionLamorlette {
    max_normal_angle: f32,
    inv_normal_term_max: f32,
}

impl TabellionLamorlette {
    /// The paper's normal limit, 10°.
    pub const DEFAULT_MAX_NORMAL_ANGLE: f32 = 10.0 * std::f32::consts::PI / 180.0;

    /// A weight whose normal term vanishes at `max_normal_angle` (radians, in (0, π/2]).
    pub fn new(max_normal_angle: f32) -> Result<Self, ConfigError> {
        let angle = check_angle(max_normal_angle)?;
        Ok(Self {
            max_normal_angle: angle,
            inv_normal_term_max: 1.0 / (1.0 - angle.cos()).sqrt(),
        })
    }

    /// The normal deviation at which the weight vanishes, in radians.
    pub fn max_normal_angle(&self) -> f32 {
        self.max_normal_angle
    }
}

impl Default for TabellionLamorlette {
    fn default() -> Self {
        Self {
            max_normal_angle: Self::DEFAULT_MAX_NORMAL_ANGLE,
            // 1/√(1 − cos 10°) = 1/0.123257…
            inv_normal_term_max: 8.113_099,
        }
    }
}

impl WeightFunction for TabellionLamorlette {
    #[inline]
    fn weight(&self, record: &Record, point: &QueryPoint, accuracy: f32) -> f32 {
        let Some(cos) = facing_in_support(record, point, accuracy) else {
            return 0.0;
        };
        let position_term = record.relative_distance(point.position) / accuracy;
        let normal_term = (1.0 - cos).max(0.0).sqrt() * self.inv_normal_term_max;
        let w = 1.0 - position_term.max(normal_term);
        if !(w > 0.0) || is_in_front(record, point, accuracy) {
            return 0.0;
        }
        w
    }
}

/// A product of hat functions in distance and in normal deviation, after Radiance's weight:
/// w = (1 − ‖p − pᵢ‖/(a·R'ᵢ)) · (1 − ‖n − nᵢ‖/(2 sin(θmax/2))), each factor clamped at 0.
///
/// ‖n − nᵢ‖ = 2 sin(θ/2) is the chord of the angle θ between the normals (≈ θ, no `acos`).
/// The weight lies in \[0, 1\] and falls to 0 continuously at the footprint's border and at
/// θmax; unlike [`TabellionLamorlette`] it is smooth inside (no `max` crease).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HatProduct {
    max_normal_angle: f32,
    inv_max_chord: f32,
}

impl HatProduct {
    /// Default normal limit, 15°.
    pub const DEFAULT_MAX_NORMAL_ANGLE: f32 = 15.0 * std::f32::consts::PI / 180.0;

    /// A weight whose normal factor vanishes at `max_normal_angle` (radians, in (0, π/2]).
    pub fn new(max_normal_angle: f32) -> Result<Self, ConfigError> {
        let angle = check_angle(max_normal_angle)?;
        Ok(Self {
            max_normal_angle: angle,
            inv_max_chord: 1.0 / (2.0 * (0.5 * angle).sin()),
        })
    }

    /// The normal deviation at which the weight vanishes, in radians.
    pub fn max_normal_angle(&self) -> f32 {
        self.max_normal_angle
    }
}

impl Default for HatProduct {
    fn default() -> Self {
        Self {
            max_normal_angle: Self::DEFAULT_MAX_NORMAL_ANGLE,
            // 1/(2 sin 7.5°) = 1/0.261052…
            inv_max_chord: 3.830_649,
        }
    }
}

impl WeightFunction for HatProduct {
    #[inline]
    fn weight(&self, record: &Record, point: &QueryPoint, accuracy: f32) -> f32 {
        let Some(cos) = facing_in_support(record, point, accuracy) else {
            return 0.0;
        };
        let distance_hat = 1.0 - record.relative_distance(point.position) / accuracy;
        let chord = (2.0 - 2.0 * cos).max(0.0).sqrt();
        let normal_hat = 1.0 - chord * self.inv_max_chord;
        if !(distance_hat > 0.0 && normal_hat > 0.0) || is_in_front(record, point, accuracy) {
            return 0.0;
        }
        distance_hat * normal_hat
    }
}

/// The built-in weights, selectable at run time (for a command line or a config file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weighting {
    /// [`Ward`].
    Ward(Ward),
    /// [`TabellionLamorlette`].
    TabellionLamorlette(TabellionLamorlette),
    /// [`HatProduct`].
    HatProduct(HatProduct),
}

impl Default for Weighting {
    /// [`TabellionLamorlette`] with the paper's 10° normal limit.
    fn default() -> Self {
        Self::TabellionLamorlette(TabellionLamorlette::default())
    }
}

impl WeightFunction for Weighting {
    #[inline]
    fn weight(&self, record: &Record, point: &QueryPoint, accuracy: f32) -> f32 {
        match self {
            Self::Ward(w) => w.weight(record, point, accuracy),
            Self::TabellionLamorlette(w) => w.weight(record, point, accuracy),
            Self::HatProduct(w) => w.weight(record, point, accuracy),
        }
    }

    fn dispatch<V: WeightVisitor>(&self, visitor: V) -> V::Output {
        match self {
            Self::Ward(w) => visitor.visit(w),
            Self::TabellionLamorlette(w) => visitor.visit(w),
            Self::HatProduct(w) => visitor.visit(w),
        }
    }
}

fn check_angle(angle: f32) -> Result<f32, ConfigError> {
    if angle.is_finite() && angle > 0.0 && angle <= std::f32::consts::FRAC_PI_2 {
        Ok(angle)
    } else {
        Err(ConfigError::InvalidWeight(
            "maximum normal angle must be in (0, π/2] radians",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn record() -> Record {
        Record {
            position: Vec3::ZERO,
            normal: Vec3::Z,
            irradiance: Vec3::ONE,
            rotational_gradient: [Vec3::ZERO; 3],
            translational_gradient: [Vec3::ZERO; 3],
            radius_unclamped: 1.0,
            radius: 1.0,
            radius_min: 0.1,
            radius_max: 10.0,
            anisotropy: None,
        }
    }

    #[test]
    fn precomputed_defaults_match_constructors() {
        let tl = TabellionLamorlette::new(TabellionLamorlette::DEFAULT_MAX_NORMAL_ANGLE).unwrap();
        assert!(
            (tl.inv_normal_term_max / TabellionLamorlette::default().inv_normal_term_max - 1.0)
                .abs()
                < 1e-5
        );
        let hat = HatProduct::new(HatProduct::DEFAULT_MAX_NORMAL_ANGLE).unwrap();
        assert!((hat.inv_max_chord / HatProduct::default().inv_max_chord - 1.0).abs() < 1e-5);
        assert!(HatProduct::new(0.0).is_err() && TabellionLamorlette::new(f32::NAN).is_err());
    }

    #[test]
    fn weights_vanish_at_the_border_and_for_records_in_front() {
        let r = record();
        let a = 0.5;
        let weights: [&dyn WeightFunction; 2] =
            [&TabellionLamorlette::default(), &HatProduct::default()];
        for w in weights {
            let at = |p: Vec3, n: Vec3| w.weight(&r, &QueryPoint::new(p, n), a);
            assert_eq!(at(Vec3::ZERO, Vec3::Z), 1.0);
            assert_eq!(at(Vec3::new(0.5, 0.0, 0.0), Vec3::Z), 0.0);
            assert!(at(Vec3::new(0.49, 0.0, 0.0), Vec3::Z) > 0.0);
            // The query lies below the record's plane: the record is in front.
            assert_eq!(at(Vec3::new(0.1, 0.0, -0.1), Vec3::Z), 0.0);
            assert_eq!(at(Vec3::ZERO, -Vec3::Z), 0.0);
        }
        let ward = |p: Vec3| Ward.weight(&r, &QueryPoint::new(p, Vec3::Z), a);
        assert!((ward(Vec3::new(0.25, 0.0, 0.0)) - 4.0).abs() < 1e-5);
        assert_eq!(ward(Vec3::new(0.5, 0.0, 0.0)), 0.0);
        assert!(ward(Vec3::ZERO).is_finite());
    }

    /// A flat face (geometric normal +z) whose shading normals all lean 8° towards −x, as
    /// averaged vertex normals do: a record on the side they lean away from is not in front
    /// when the query gives its geometric normal, and a real step still is.
    #[test]
    fn leaning_shading_normals_on_a_flat_face_keep_their_records() {
        let (sin, cos) = 8.0f32.to_radians().sin_cos();
        let lean = Vec3::new(-sin, 0.0, cos);
        let record = Record {
            normal: lean,
            ..record()
        };
        let a = 0.5;
        // At +x of the record, the side the normals lean away from:
        // (p − pᵢ)·(n + nᵢ)/2 = −0.2 sin 8° = −0.028 < −τ·a·R' = −0.025.
        let query = QueryPoint::new(Vec3::new(0.2, 0.0, 0.0), lean);
        assert!(
            is_in_front(&record, &query, a),
            "the shading-normal test alone"
        );
        let query = query.with_geometric_normal(Vec3::Z);
        assert!(!is_in_front(&record, &query, a));
        let weights: [&dyn WeightFunction; 3] = [
            &Ward,
            &TabellionLamorlette::default(),
            &HatProduct::default(),
        ];
        for w in weights {
            assert!(w.weight(&record, &query, a) > 0.0);
        }
        // A step: the record 0.1 above the query's plane is in front by both tests.
        let step = Record {
            position: Vec3::new(0.0, 0.0, 0.1),
            ..record
        };
        assert!(is_in_front(&step, &query, a));
        for w in weights {
            assert_eq!(w.weight(&step, &query, a), 0.0);
        }
    }
}
