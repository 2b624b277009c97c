//! Small geometric helpers: an axis-aligned box, the support test and a tangent frame.

use glam::{DVec3, Vec3};

use crate::error::ConfigError;

/// Whether `p` lies strictly inside the sphere (`center`, `radius`): ‖p − c‖² < r², with the
/// differences, squares and the sum (x, y, z in this order) in `f64`.
///
/// The one rule for "inside a record's support" everywhere: the record store's candidate
/// test, every built-in weight, the brute-force index and the octrees' box tests (a box
/// holding such a point always passes them), so all indices agree at the border. `f64` is
/// exact for the differences and squares of ordinary `f32` inputs and does not overflow.
#[inline]
pub fn in_support(center: Vec3, radius: f32, p: Vec3) -> bool {
    let r = f64::from(radius);
    squared_norm(p.as_dvec3() - center.as_dvec3()) < r * r
}

/// Any 3-vector of the tracer's own math library as a [`Vec3`]: glam (every version),
/// nalgebra, cgmath and ultraviolet vectors, `mint` types and plain arrays all convert to
/// `[f32; 3]`.
#[inline]
pub(crate) fn vec3(v: impl Into<[f32; 3]>) -> Vec3 {
    Vec3::from(v.into())
}

/// An axis-aligned bounding box, `min <= max` on every axis when valid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Vec3,
    /// The corner with the largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// A box from two corners (the order of the coordinates does not matter).
    ///
    /// A NaN coordinate in either corner makes that axis NaN in both corners, so the box is
    /// not [valid](Self::is_valid) and the cache refuses it ([`ConfigError::InvalidBounds`]);
    /// `f32::min`/`max` would silently drop it and make another box. Use
    /// [`try_new`](Self::try_new) for the error right away.
    #[must_use]
    pub fn new(a: impl Into<[f32; 3]>, b: impl Into<[f32; 3]>) -> Self {
        let (a, b) = (vec3(a), vec3(b));
        let nan = a.is_nan_mask() | b.is_nan_mask();
        Self {
            min: Vec3::select(nan, Vec3::NAN, a.min(b)),
            max: Vec3::select(nan, Vec3::NAN, a.max(b)),
        }
    }

    /// [`new`](Self::new), checked: finite corners (the order does not matter).
    ///
    /// # Errors
    /// [`ConfigError::InvalidBounds`] if a coordinate is NaN or infinite.
    pub fn try_new(a: impl Into<[f32; 3]>, b: impl Into<[f32; 3]>) -> Result<Self, ConfigError> {
        let b = Self::new(a, b);
        if b.is_valid() {
            Ok(b)
        } else {
            Err(ConfigError::InvalidBounds)
        }
    }

    /// The smallest box holding every point (e.g. a mesh's vertices, for the cache's scene
    /// bounds); `None` for an empty iterator.
    pub fn from_points<P: Into<[f32; 3]>>(points: impl IntoIterator<Item = P>) -> Option<Self> {
        let mut points = points.into_iter().map(vec3);
        let first = points.next()?;
        Some(points.fold(Self::new(first, first), |b, p| b.including(p)))
    }

    /// A cube centred at `center` with half edge length `half_extent`.
    #[must_use]
    pub fn cube(center: impl Into<[f32; 3]>, half_extent: f32) -> Self {
        let center = vec3(center);
        Self {
            min: center - Vec3::splat(half_extent),
            max: center + Vec3::splat(half_extent),
        }
    }

    /// This box grown to hold `p` (a NaN coordinate of `p` makes that axis NaN, as in
    /// [`new`](Self::new)).
    #[must_use]
    pub fn including(self, p: Vec3) -> Self {
        let nan = p.is_nan_mask() | self.min.is_nan_mask();
        Self {
            min: Vec3::select(nan, Vec3::NAN, self.min.min(p)),
            max: Vec3::select(nan, Vec3::NAN, self.max.max(p)),
        }
    }

    /// The centre point.
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Edge lengths along x, y and z.
    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }

    /// Length of the longest edge: the "scene size" that world-space spacing limits are
    /// fractions of.
    pub fn longest_edge(&self) -> f32 {
        self.extent().max_element()
    }

    /// Whether both corners are finite and `min <= max`.
    pub fn is_valid(&self) -> bool {
        self.min.is_finite() && self.max.is_finite() && self.min.cmple(self.max).all()
    }

    /// Whether `p` lies inside or on the border.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Whether the sphere lies entirely inside the box.
    pub fn contains_sphere(&self, center: Vec3, radius: f32) -> bool {
        (center - radius).cmpge(self.min).all() && (center + radius).cmple(self.max).all()
    }

    /// Squared distance from `p` to the closest point of the box (0 inside).
    pub fn distance_squared(&self, p: Vec3) -> f32 {
        let closest = p.clamp(self.min, self.max);
        p.distance_squared(closest)
    }

    /// Whether the sphere touches the box (closed test: touching counts). Computed in `f64`
    /// like `in_support`, so radii and distances beyond √f32::MAX do not overflow into
    /// "everything touches".
    pub fn intersects_sphere(&self, center: Vec3, radius: f32) -> bool {
        let closest = center.clamp(self.min, self.max);
        let r = f64::from(radius);
        squared_norm(center.as_dvec3() - closest.as_dvec3()) <= r * r
    }
}

/// Two unit tangents `(t, b)` such that `(t, b, n)` is a right-handed orthonormal frame.
///
/// The branchless construction of Duff et al., "Building an Orthonormal Basis, Revisited"
/// (JCGT 2017); `n` must be unit length.
pub fn tangent_frame(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0_f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bitangent = Vec3::new(b, sign + n.y * n.y * a, -n.y);
    (t, bitangent)
}

/// x² + y² + z² in this order: the sum both support tests use.
#[inline]
pub(crate) fn squared_norm(d: DVec3) -> f64 {
    d.x * d.x + d.y * d.y + d.z * d.z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangent_frame_is_orthonormal_and_right_handed() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
            Vec3::new(1e-8, 0.0, -1.0).normalize(),
        ] {
            let (t, b) = tangent_frame(n);
            assert!((t.length() - 1.0).abs() < 1e-5);
            assert!((b.length() - 1.0).abs() < 1e-5);
            assert!(t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5);
            assert!(t.cross(b).distance(n) < 1e-5);
        }
    }

    #[test]
    fn sphere_box_tests() {
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        assert!(b.intersects_sphere(Vec3::new(1.5, 0.5, 0.5), 0.5));
        assert!(!b.intersects_sphere(Vec3::new(1.5, 0.5, 0.5), 0.49));
        assert!(b.contains_sphere(Vec3::splat(0.5), 0.5));
        assert!(!b.contains_sphere(Vec3::splat(0.5), 0.51));
        assert_eq!(b.longest_edge(), 1.0);
        // Huge radii and far centres do not overflow.
        assert!(!b.intersects_sphere(Vec3::new(3e38, 0.0, 0.0), 1e20));
        assert!(b.intersects_sphere(Vec3::new(1e20, 0.5, 0.5), 1e20));
    }
}
