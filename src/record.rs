//! The irradiance record: one cached hemisphere estimate and its validity region.

use glam::Vec3;

use crate::geometry::in_support;

/// Index of a record in its cache, stable for the cache's lifetime.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RecordId(pub(crate) u32);

impl RecordId {
    /// The index as `usize`, for slicing [`crate::IrradianceCache::records`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Irradiance gradients, one world-space 3-vector per colour channel (`[r, g, b]`).
///
/// Entry `c` is the gradient of channel `c` of the irradiance.
pub type Gradient = [Vec3; 3];

/// One irradiance record (Ward et al. 1988) with the spacing state of Křivánek et al. 2008.
///
/// The validity region is a sphere of radius `a · radius` around `position` (`a` the cache's
/// accuracy); a weight function decides how much the record contributes inside it.
///
/// # Spacing state
/// The insertion heuristics (`crate::spacing`) derive
/// * `radius_unclamped` — R: the ray-length radius, limited by the translational gradient
///   (R ≤ E/‖∇t E‖) and by neighbor clamping (R ≤ R_k + ‖p − p_k‖);
/// * `radius_min`, `radius_max` — the limits \[Rmin, Rmax\] in force when the record was created
///   (world space, or from the query's projected pixel size);
/// * `radius` — R' = max(min(R, Rmax), Rmin), the radius the weights use.
///
/// Keeping all four lets neighbor clamping shrink R later and redo the clamp; clamping always
/// operates on R, never on R'.
///
/// # Anisotropic validity
/// Hessian-based error control (Schwarzhaupt et al. 2012, [`crate::config::ErrorControl`])
/// replaces the sphere by an ellipse in the tangent plane ([`Anisotropy`]): R and R' then
/// describe the major semi-axis, so the spatial index and neighbor clamping keep working on
/// the bounding sphere, and the minor semi-axis is a fixed fraction of R'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Where the hemisphere was sampled.
    pub position: Vec3,
    /// Unit surface normal at `position`.
    pub normal: Vec3,
    /// Irradiance E (RGB), every channel finite and non-negative.
    pub irradiance: Vec3,
    /// Rotational gradient ∇r E (Ward & Heckbert 1992): the change of E per radian of
    /// rotation of the normal about each axis.
    pub rotational_gradient: Gradient,
    /// Translational gradient ∇t E, already scaled by min(1, R/R') (the class's gradient
    /// limit when R < R').
    pub translational_gradient: Gradient,
    /// R: the unclamped radius.
    pub radius_unclamped: f32,
    /// R': R clamped to \[`radius_min`, `radius_max`\].
    pub radius: f32,
    /// Rmin in force for this record.
    pub radius_min: f32,
    /// Rmax in force for this record.
    pub radius_max: f32,
    /// The elliptical shape of a Hessian-based record; `None` for a sphere.
    pub anisotropy: Option<Anisotropy>,
}

/// The elliptical validity region of a Hessian-based record: semi-axis R' along
/// `normal × minor_axis` and `ratio · R'` along `minor_axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anisotropy {
    /// Unit tangent along the minor semi-axis: the direction in which the irradiance changes
    /// fastest (the eigenvector of the Hessian's larger eigenvalue).
    pub minor_axis: Vec3,
    /// Minor semi-axis over major semi-axis, in \[1/2, 1\]: anisotropy is limited to 2:1.
    pub ratio: f32,
}

impl Anisotropy {
    /// The smallest ratio allowed: 2:1 anisotropy.
    pub const MIN_RATIO: f32 = 0.5;
}

impl Record {
    /// Checks the invariants every record in a cache satisfies: finite position, unit
    /// normal, finite non-negative irradiance, finite gradients, 0 < Rmin ≤ Rmax < ∞,
    /// R ≥ 0 (∞ allowed: all rays escaped) and R' = max(min(R, Rmax), Rmin).
    pub fn validate(&self) -> Result<(), &'static str> {
        if !self.position.is_finite() {
            return Err("position is not finite");
        }
        if !self.normal.is_finite() || (self.normal.length_squared() - 1.0).abs() > 1e-4 {
            return Err("normal is not unit length");
        }
        if !self.irradiance.is_finite() || self.irradiance.min_element() < 0.0 {
            return Err("irradiance is negative or not finite");
        }
        let gradients = self
            .rotational_gradient
            .iter()
            .chain(&self.translational_gradient);
        if !gradients.into_iter().all(|g| g.is_finite()) {
            return Err("a gradient is not finite");
        }
        let limits_ordered = self.radius_min > 0.0 && self.radius_min <= self.radius_max;
        if !limits_ordered || !self.radius_max.is_finite() {
            return Err("radius limits must satisfy 0 < Rmin <= Rmax < inf");
        }
        if !(self.radius_unclamped >= 0.0) {
            return Err("unclamped radius is negative or NaN");
        }
        if self.radius
            != self
                .radius_unclamped
                .clamp(self.radius_min, self.radius_max)
        {
            return Err("clamped radius differs from the clamp of the unclamped radius");
        }
        if let Some(a) = self.anisotropy {
            if !(a.ratio >= Anisotropy::MIN_RATIO && a.ratio <= 1.0) {
                return Err("anisotropy ratio must lie in [1/2, 1]");
            }
            let unit =
                a.minor_axis.is_finite() && (a.minor_axis.length_squared() - 1.0).abs() <= 1e-4;
            if !unit || a.minor_axis.dot(self.normal).abs() > 1e-3 {
                return Err("anisotropy axis must be a unit tangent");
            }
        }
        Ok(())
    }

    /// The support radius a·R' at accuracy a: the sphere around [`position`](Self::position)
    /// outside which every built-in weight is 0, and the footprint neighbor clamping, the
    /// in-front tolerance and the index's fallback key measure against.
    #[inline]
    #[must_use]
    pub fn footprint(&self, accuracy: f32) -> f32 {
        accuracy * self.radius
    }

    /// Whether `p` lies strictly inside the support sphere a·R' (`in_support`, the one rule
    /// the weights, the store and the indices share).
    #[inline]
    #[must_use]
    pub fn supports(&self, p: Vec3, accuracy: f32) -> bool {
        in_support(self.position, self.footprint(accuracy), p)
    }

    /// ‖p − pᵢ‖ in units of R', stretched along the minor axis of an elliptical record:
    ///
    /// √(d² + (1/ρ² − 1)(d·u)²) / R',  d = p − pᵢ, u the minor axis, ρ the ratio.
    ///
    /// The validity region at accuracy a is where this is below a: a sphere of radius a·R', or
    /// an ellipse with semi-axes a·R' and a·ρR' (extended along the normal like the major
    /// axis). It is never smaller than ‖d‖/R', so the region stays inside the support sphere.
    #[inline]
    pub fn relative_distance(&self, position: Vec3) -> f32 {
        let d = position - self.position;
        let mut squared = d.length_squared();
        if let Some(a) = self.anisotropy {
            let along = d.dot(a.minor_axis);
            squared += (1.0 / (a.ratio * a.ratio) - 1.0) * along * along;
        }
        squared.sqrt() / self.radius
    }

    /// The record's irradiance extrapolated to a point and normal with its gradients
    /// (Ward & Heckbert 1992; Křivánek et al. 2008, eq. 2.7):
    ///
    /// E_i(p) = E_i + (n_i × n)·∇r E_i + (p − p_i)·∇t E_i,
    ///
    /// each channel clamped so it is never negative (a NaN from overflowing terms becomes 0).
    pub fn extrapolate(&self, position: Vec3, normal: Vec3, gradients: GradientTerms) -> Vec3 {
        let mut e = self.irradiance;
        if gradients.rotational {
            let axis = self.normal.cross(normal);
            e += Vec3::new(
                axis.dot(self.rotational_gradient[0]),
                axis.dot(self.rotational_gradient[1]),
                axis.dot(self.rotational_gradient[2]),
            );
        }
        if gradients.translational {
            let offset = position - self.position;
            e += Vec3::new(
                offset.dot(self.translational_gradient[0]),
                offset.dot(self.translational_gradient[1]),
                offset.dot(self.translational_gradient[2]),
            );
        }
        // `f32::max` returns the non-NaN operand, so NaN also becomes 0.
        Vec3::new(e.x.max(0.0), e.y.max(0.0), e.z.max(0.0))
    }
}

/// Which gradient terms extrapolation uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GradientTerms {
    /// Use the rotational gradient.
    pub rotational: bool,
    /// Use the translational gradient.
    pub translational: bool,
}

impl GradientTerms {
    /// Both gradients (the default).
    pub const BOTH: Self = Self {
        rotational: true,
        translational: true,
    };
    /// Plain Ward 1988 interpolation: no gradients.
    pub const NONE: Self = Self {
        rotational: false,
        translational: false,
    };
}

impl Default for GradientTerms {
    fn default() -> Self {
        Self::BOTH
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record() -> Record {
        Record {
            position: Vec3::ZERO,
            normal: Vec3::Z,
            irradiance: Vec3::splat(1.0),
            rotational_gradient: [Vec3::X; 3],
            translational_gradient: [Vec3::new(2.0, 0.0, 0.0); 3],
            radius_unclamped: 1.0,
            radius: 1.0,
            radius_min: 0.1,
            radius_max: 10.0,
            anisotropy: None,
        }
    }

    #[test]
    fn elliptical_records_measure_distance_along_their_axes() {
        let mut r = record();
        r.radius = 2.0;
        r.radius_unclamped = 2.0;
        assert_eq!(r.relative_distance(Vec3::new(1.0, 0.0, 0.0)), 0.5);
        r.anisotropy = Some(Anisotropy {
            minor_axis: Vec3::X,
            ratio: 0.5,
        });
        assert!((r.relative_distance(Vec3::new(1.0, 0.0, 0.0)) - 1.0).abs() < 1e-6);
        assert!((r.relative_distance(Vec3::new(0.0, 1.0, 0.0)) - 0.5).abs() < 1e-6);
        assert!(r.validate().is_ok());
        r.anisotropy = Some(Anisotropy {
            minor_axis: Vec3::Z,
            ratio: 0.5,
        });
        assert!(r.validate().is_err());
    }

    #[test]
    fn extrapolation_adds_both_terms_and_clamps_at_zero() {
        let r = record();
        let e = r.extrapolate(Vec3::new(0.25, 0.0, 0.0), Vec3::Z, GradientTerms::BOTH);
        assert_eq!(e, Vec3::splat(1.5));
        let e = r.extrapolate(Vec3::new(-1.0, 0.0, 0.0), Vec3::Z, GradientTerms::BOTH);
        assert_eq!(e, Vec3::ZERO);
        // (n_i × n) for n tilted towards -y is along +x: the rotational term adds sin θ.
        let n = Vec3::new(0.0, -0.6, 0.8);
        let e = r.extrapolate(Vec3::ZERO, n, GradientTerms::BOTH);
        assert!((e.x - 1.6).abs() < 1e-6);
        assert_eq!(r.extrapolate(Vec3::ONE, n, GradientTerms::NONE), Vec3::ONE);
    }
}
