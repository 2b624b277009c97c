//! A shading point as the renderer describes it, and its projected pixel size.

use glam::Vec3;

use crate::error::QueryError;
use crate::geometry::vec3;

/// A shading point as a renderer describes it to the cache.
///
/// Implement it on your own hit type, or fill a [`QueryPoint`]. Only the position and the
/// normal are required; everything else refines the heuristics when present:
/// * [`projected_pixel_size`](Self::projected_pixel_size) enables spacing limits in pixels
///   (Tabellion & Lamorlette 2004) and last-query reuse;
/// * [`pixel`](Self::pixel), [`shader_id`](Self::shader_id) enable last-query reuse for
///   supersampling;
/// * [`time`](Self::time) lets a reprojection hook map a moving hit back to the cache's frame.
///
/// # A tracer with its own vector types
///
/// Positions, normals and radiances go in as anything that converts to `[f32; 3]`: every
/// glam version, nalgebra, cgmath and ultraviolet vectors and `mint` types do, so a tracer
/// on another math library (or another glam) passes its own values. What comes back
/// ([`SampleRay`](crate::SampleRay)'s fields, irradiances) is this crate's [`glam::Vec3`]; `.to_array()` turns
/// it into yours. [`SamplerPool`](crate::sampler::SamplerPool) gives each render thread its own sampler.
///
/// ```
/// use irradiance_cache::{Aabb, CacheQuery, IrradianceCache, RayCaster, SampleRay};
/// use irradiance_cache::{SampleResult, StratifiedParams, StratifiedSampler};
///
/// // The tracer's own vector type (think `glam` 0.32's `Vec3` or nalgebra's `Vector3`).
/// #[derive(Clone, Copy, Debug, PartialEq)]
/// struct V3 { x: f32, y: f32, z: f32 }
/// impl From<V3> for [f32; 3] {
///     fn from(v: V3) -> Self { [v.x, v.y, v.z] }
/// }
/// impl From<[f32; 3]> for V3 {
///     fn from([x, y, z]: [f32; 3]) -> Self { V3 { x, y, z } }
/// }
///
/// // Its scene: a grey wall at x = 1 next to a floor point, under a white sky.
/// #[derive(Clone)]
/// struct Scene { wall: V3, sky: V3 }
/// impl RayCaster for Scene {
///     fn trace(&self, ray: &SampleRay) -> SampleResult {
///         let (o, d) = (V3::from(ray.origin.to_array()), V3::from(ray.direction.to_array()));
///         if d.x > 0.0 {
///             SampleResult::hit((1.0 - o.x) / d.x, self.wall)
///         } else {
///             SampleResult::escaped(self.sky)
///         }
///     }
/// }
///
/// // Its hit record, described to the cache (or fill a `QueryPoint::new(p, n)` instead).
/// struct Hit { p: V3, n: V3, pixel_size: f32 }
/// impl CacheQuery for Hit {
///     fn position(&self) -> [f32; 3] { self.p.into() }
///     fn normal(&self) -> [f32; 3] { self.n.into() }
///     fn projected_pixel_size(&self) -> Option<f32> { Some(self.pixel_size) }
/// }
///
/// let scene = Scene { wall: V3 { x: 0.2, y: 0.2, z: 0.2 }, sky: V3 { x: 1.0, y: 1.0, z: 1.0 } };
/// let bounds = Aabb::from_points([V3 { x: -1.0, y: -1.0, z: 0.0 }, V3 { x: 1.0, y: 1.0, z: 1.0 }])
///     .expect("two points");
/// let cache = IrradianceCache::builder(bounds).build()?;
/// let samplers = StratifiedSampler::per_thread(scene, StratifiedParams::default())?;
/// let up = V3 { x: 0.0, y: 0.0, z: 1.0 };
/// std::thread::scope(|s| {
///     for t in 0..2 {
///         let (cache, samplers) = (&cache, &samplers);
///         s.spawn(move || {
///             let p = V3 { x: -0.5 + 0.01 * t as f32, y: 0.0, z: 0.0 };
///             let hit = Hit { p, n: up, pixel_size: 0.01 };
///             let e = cache.get_or_insert_with_shared(&hit, samplers).unwrap();
///             let e = V3::from(e.irradiance().to_array());
///             // Part sky (π), part wall (0.2 π).
///             assert!(e.x > 0.2 * std::f32::consts::PI && e.x < std::f32::consts::PI);
///         });
///     }
/// });
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait CacheQuery {
    /// World-space position of the shading point (`[f32; 3]`, so that any math library's
    /// vector converts with `.into()`).
    fn position(&self) -> [f32; 3];
    /// Surface normal (need not be unit length; the cache normalises it). Use the shading
    /// normal (interpolated vertex normals, bump mapping) facing the incoming ray: records
    /// sample the hemisphere around it and the weights compare it.
    fn normal(&self) -> [f32; 3];
    /// The geometric (true face) normal, if it differs from [`normal`](Self::normal), on
    /// either side (the cache orients it to the shading normal).
    ///
    /// Give it for meshes with vertex normals: hemisphere directions below the geometric
    /// surface then carry no light (as in a path tracer, which cannot continue a diffuse
    /// reflection into the surface) and are not traced, and rays start off the geometric
    /// plane ([`SampleRay::geometric_normal`](crate::SampleRay::geometric_normal)). Without
    /// it, the two normals are taken to be equal.
    fn geometric_normal(&self) -> Option<[f32; 3]> {
        None
    }
    /// World-space size of one pixel's footprint at this point, if known
    /// (e.g. from ray differentials, or distance × pixel angle for a pinhole camera).
    fn projected_pixel_size(&self) -> Option<f32> {
        None
    }
    /// The image pixel this query belongs to, if any.
    fn pixel(&self) -> Option<[u32; 2]> {
        None
    }
    /// An id of the shader or material at the point, if any.
    fn shader_id(&self) -> Option<u32> {
        None
    }
    /// The time of the sample within the shutter interval, if any.
    fn time(&self) -> Option<f32> {
        None
    }
}

/// A plain [`CacheQuery`]: the sanitised form the cache works with internally.
///
/// [`QueryPoint::from_query`] checks and normalises any [`CacheQuery`]; every entry point of
/// the cache (also [`crate::IrradianceCache::lookup_with_accuracy`]) runs it, so a `QueryPoint` built
/// by hand with public fields is checked too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QueryPoint {
    /// World-space position.
    pub position: Vec3,
    /// Unit normal (the shading normal).
    pub normal: Vec3,
    /// Unit geometric normal on the side of `normal`, when the renderer gives one
    /// ([`CacheQuery::geometric_normal`]).
    pub geometric_normal: Option<Vec3>,
    /// Projected pixel size, positive and finite when present.
    pub projected_pixel_size: Option<f32>,
    /// Image pixel.
    pub pixel: Option<[u32; 2]>,
    /// Shader or material id.
    pub shader_id: Option<u32>,
    /// Time within the shutter interval, finite when present.
    pub time: Option<f32>,
}

impl QueryPoint {
    /// A query with only a position and a normal, normalised here after dividing by its
    /// largest component, so huge (1e30), tiny (1e-30) and subnormal normals keep their
    /// direction. A zero, NaN or infinite normal becomes zero and is rejected by the cache
    /// ([`QueryError::DegenerateNormal`]).
    #[must_use]
    pub fn new(position: impl Into<[f32; 3]>, normal: impl Into<[f32; 3]>) -> Self {
        Self {
            position: vec3(position),
            normal: unit_normal(vec3(normal)).unwrap_or(Vec3::ZERO),
            geometric_normal: None,
            projected_pixel_size: None,
            pixel: None,
            shader_id: None,
            time: None,
        }
    }

    /// The same query with a geometric normal ([`CacheQuery::geometric_normal`]), turned to
    /// the side of the shading normal; a zero or non-finite one is ignored.
    ///
    /// Neither its length nor its side matters, so a triangle's normal is one call: the
    /// cross product of two edges, whatever the winding. Give it where it differs from the
    /// shading normal (interpolated vertex normals, bump maps).
    ///
    /// ```
    /// use irradiance_cache::{QueryPoint, glam::Vec3};
    ///
    /// let (a, b, c) = (Vec3::ZERO, Vec3::new(0.0, 2.0, 0.0), Vec3::new(2.0, 0.0, 0.0));
    /// let query = QueryPoint::new([0.5, 0.5, 0.0], [0.1, 0.0, 1.0])
    ///     .with_geometric_normal((b - a).cross(c - a));
    /// assert_eq!(query.geometric_normal, Some(Vec3::Z));
    /// ```
    #[must_use]
    pub fn with_geometric_normal(mut self, geometric_normal: impl Into<[f32; 3]>) -> Self {
        self.geometric_normal = oriented_geometric_normal(vec3(geometric_normal), self.normal);
        self
    }

    /// The geometric normal, or the shading normal where none was given.
    pub fn geometric_or_shading_normal(&self) -> Vec3 {
        self.geometric_normal.unwrap_or(self.normal)
    }

    /// The same query with a projected pixel size: the world-space size of one pixel's
    /// footprint at the point, `distance · pixel_angle / √max(cos θ_view, 0.5)` for a pinhole
    /// camera (the side of a square of the footprint's area, stretched at most √2 at grazing
    /// angles; [`with_pinhole_pixel_size`](Self::with_pinhole_pixel_size) computes it), with
    /// `distance` the world distance from the eye (`t · ‖d‖` for an unnormalised camera ray
    /// direction d); see docs/integration.md, "Conventions".
    #[must_use]
    pub fn with_pixel_size(mut self, size: f32) -> Self {
        self.projected_pixel_size = Some(size);
        self
    }

    /// The same query with the projected pixel size of a pinhole camera,
    /// [`pinhole_pixel_size`]`(distance, pixel_angle, cos_view)`.
    ///
    /// ```
    /// use irradiance_cache::{QueryPoint, glam::Vec3};
    ///
    /// // 2 units from the eye, 1 mrad pixels, seen head-on: a footprint 2 mm wide.
    /// let q = QueryPoint::new(Vec3::ZERO, Vec3::Z).with_pinhole_pixel_size(2.0, 1e-3, 1.0);
    /// assert_eq!(q.projected_pixel_size, Some(2e-3));
    /// ```
    #[must_use]
    pub fn with_pinhole_pixel_size(self, distance: f32, pixel_angle: f32, cos_view: f32) -> Self {
        self.with_pixel_size(pinhole_pixel_size(distance, pixel_angle, cos_view))
    }

    /// The same query with an image pixel.
    #[must_use]
    pub fn with_pixel(mut self, pixel: [u32; 2]) -> Self {
        self.pixel = Some(pixel);
        self
    }

    /// The same query with a shader id.
    #[must_use]
    pub fn with_shader_id(mut self, id: u32) -> Self {
        self.shader_id = Some(id);
        self
    }

    /// The same query with a time.
    #[must_use]
    pub fn with_time(mut self, time: f32) -> Self {
        self.time = Some(time);
        self
    }

    /// Checks and sanitises any [`CacheQuery`].
    ///
    /// # Errors
    /// * [`QueryError::NonFinitePosition`] if a coordinate is NaN or infinite;
    /// * [`QueryError::DegenerateNormal`] if the normal is zero or not finite (any other
    ///   normal, however small or large, is rescaled).
    ///
    /// # Sanitisation
    /// The normals are normalised and the geometric normal turned to the shading normal's
    /// side; a geometric normal that is zero, not finite or perpendicular to the shading
    /// normal is dropped (the shading normal stands in for it). A projected pixel size that
    /// is not positive and finite, and a time that is not finite, are dropped (treated as
    /// unknown).
    pub fn from_query<Q: CacheQuery + ?Sized>(query: &Q) -> Result<Self, QueryError> {
        let position = vec3(query.position());
        if !position.is_finite() {
            return Err(QueryError::NonFinitePosition);
        }
        let normal = unit_normal(vec3(query.normal())).ok_or(QueryError::DegenerateNormal)?;
        Ok(Self {
            position,
            normal,
            geometric_normal: query
                .geometric_normal()
                .and_then(|g| oriented_geometric_normal(vec3(g), normal)),
            projected_pixel_size: query
                .projected_pixel_size()
                .filter(|s| s.is_finite() && *s > 0.0),
            pixel: query.pixel(),
            shader_id: query.shader_id(),
            time: query.time().filter(|t| t.is_finite()),
        })
    }
}

/// `n` scaled to unit length, or `None` if it is zero or not finite.
///
/// Divides by the largest component first, so neither tiny (1e-30) nor huge (1e30)
/// components underflow or overflow.
pub(crate) fn unit_normal(n: Vec3) -> Option<Vec3> {
    let largest = n.abs().max_element();
    // `max_element` skips NaN, so check every component.
    if !n.is_finite() || largest <= 0.0 {
        return None;
    }
    Some((n / largest).normalize())
}

/// `geometric` as a unit vector on the side of the unit `shading` normal; `None` if it is
/// degenerate or perpendicular to it.
fn oriented_geometric_normal(geometric: Vec3, shading: Vec3) -> Option<Vec3> {
    let g = unit_normal(geometric)?;
    let side = g.dot(shading);
    if side.is_nan() || side == 0.0 {
        return None;
    }
    Some(if side < 0.0 { -g } else { g })
}

impl CacheQuery for QueryPoint {
    fn position(&self) -> [f32; 3] {
        self.position.into()
    }
    fn normal(&self) -> [f32; 3] {
        self.normal.into()
    }
    fn geometric_normal(&self) -> Option<[f32; 3]> {
        self.geometric_normal.map(Into::into)
    }
    fn projected_pixel_size(&self) -> Option<f32> {
        self.projected_pixel_size
    }
    fn pixel(&self) -> Option<[u32; 2]> {
        self.pixel
    }
    fn shader_id(&self) -> Option<u32> {
        self.shader_id
    }
    fn time(&self) -> Option<f32> {
        self.time
    }
}

/// The least |cos θ_view| [`pinhole_pixel_size`] divides by: a stretch of at most √2.
pub const GRAZING_COS_FLOOR: f32 = 0.5;

/// The projected pixel size of a pinhole camera at a hit `distance` away (world units, from
/// the eye) on a surface whose normal makes cosine `cos_view` with the direction to the eye,
/// for pixels of angular size `pixel_angle` (radians; √Ω for a pixel of solid angle Ω):
///
/// `distance · pixel_angle / √max(|cos θ_view|, GRAZING_COS_FLOOR)`,
///
/// the side of a square of the footprint's area, d²Ω / |cos θ|, with the stretch along the
/// slope held to √2: Rmin and Rmax count in this size, and an unbounded stretch lets a record
/// at the mouth of a crack seen edge-on cover its dark depth (docs/tuning.md §4). A NaN
/// cosine counts as the floor; a bad distance or angle gives a bad size, which
/// [`QueryPoint::from_query`] ignores.
///
/// ```
/// use irradiance_cache::query::pinhole_pixel_size;
///
/// assert_eq!(pinhole_pixel_size(4.0, 0.01, 1.0), 0.04);
/// let grazing = pinhole_pixel_size(4.0, 0.01, 0.01); // stretched at most √2
/// assert!((grazing - 0.04 * 2f32.sqrt()).abs() < 1e-7);
/// ```
pub fn pinhole_pixel_size(distance: f32, pixel_angle: f32, cos_view: f32) -> f32 {
    distance * pixel_angle / cos_view.abs().max(GRAZING_COS_FLOOR).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pinhole_pixel_size_stretches_as_one_over_root_cosine_up_to_root_two() {
        let head_on = pinhole_pixel_size(3.0, 0.002, 1.0);
        assert!((head_on - 0.006).abs() < 1e-9);
        let at_60_degrees = pinhole_pixel_size(3.0, 0.002, 0.5);
        assert!((at_60_degrees / head_on - 2f32.sqrt()).abs() < 1e-6);
        // Beyond the floor, either side, and for a NaN cosine: the √2 cap.
        for cos in [0.3, 0.01, 0.0, -0.01, -1.0, f32::NAN] {
            let size = pinhole_pixel_size(3.0, 0.002, cos);
            let expected = if cos == -1.0 { head_on } else { at_60_degrees };
            assert!((size - expected).abs() < 1e-9, "cos {cos}: {size}");
        }
        let q = QueryPoint::new(Vec3::ZERO, Vec3::Z).with_pinhole_pixel_size(3.0, 0.002, 0.0);
        assert_eq!(q.projected_pixel_size, Some(at_60_degrees));
    }

    #[test]
    fn sanitises_and_rejects() {
        let q = QueryPoint::new(Vec3::ONE, Vec3::Z)
            .with_pixel_size(f32::NAN)
            .with_time(f32::INFINITY);
        let s = QueryPoint::from_query(&q).unwrap();
        assert_eq!(s.projected_pixel_size, None);
        assert_eq!(s.time, None);

        let mut bad = q;
        bad.position.x = f32::NAN;
        assert_eq!(
            QueryPoint::from_query(&bad),
            Err(QueryError::NonFinitePosition)
        );
        let mut bad = q;
        bad.normal = Vec3::ZERO;
        assert_eq!(
            QueryPoint::from_query(&bad),
            Err(QueryError::DegenerateNormal)
        );
        bad.normal = Vec3::new(f32::INFINITY, 0.0, 0.0);
        assert_eq!(
            QueryPoint::from_query(&bad),
            Err(QueryError::DegenerateNormal)
        );
        for n in [
            Vec3::new(0.0, 3.0, 4.0),
            Vec3::splat(1e-30),
            Vec3::splat(1e30),
        ] {
            bad.normal = n;
            let s = QueryPoint::from_query(&bad).unwrap();
            assert!((s.normal.length() - 1.0).abs() < 1e-6);
        }
    }
}
