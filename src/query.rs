//! The renderer's side of a cache lookup: a shading point as the renderer describes it.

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
/// the cache (also [`crate::IrradianceCache::lookup_point`]) runs it, so a `QueryPoint` built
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
    #[must_use]
    pub fn with_geometric_normal(mut self, geometric_normal: impl Into<[f32; 3]>) -> Self {
        self.geometric_normal = oriented_geometric_normal(vec3(geometric_normal), self.normal);
        self
    }

    /// The geometric normal, or the shading normal where none was given.
    pub fn surface_normal(&self) -> Vec3 {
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

/// Maps a shading point at its sample time to where the same surface point is at the cache's
/// reference time — the hook a renderer implements for motion blur (Tabellion & Lamorlette
/// 2004; the class, "temporal reprojection").
///
/// A moving object's records are computed and looked up in the reference configuration
/// (t = 0): reproject the hit before querying the cache, and trace the hemisphere rays of new
/// records in the reference scene. The irradiance then belongs to the surface point, not to
/// a place in space, and one cache serves every time in the shutter interval.
pub trait Reprojection {
    /// `point` (with its [`QueryPoint::time`]) moved to the reference time.
    fn to_reference(&self, point: &QueryPoint) -> QueryPoint;
}

/// No motion: every point is already at the reference time.
#[derive(Clone, Copy, Debug, Default)]
pub struct Static;

impl Reprojection for Static {
    fn to_reference(&self, point: &QueryPoint) -> QueryPoint {
        *point
    }
}

/// Last-query reuse for supersampling (the class, ch. 3): the samples of one pixel usually
/// hit nearly the same point, so a thread remembers its last answer and reuses it when
///
/// * the pixel is the same, the shader id is the same,
/// * ‖P − P_last‖ < the projected pixel size, and
/// * N · N_last > 0.95.
///
/// Keep one per thread (it is cheap: one point and one colour). Queries without a pixel,
/// a shader id or a pixel size are never reused.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QueryReuse {
    last: Option<(QueryPoint, Vec3)>,
    reused: u64,
    computed: u64,
}

impl QueryReuse {
    /// The minimum N · N_last for reuse.
    pub const MIN_NORMAL_COSINE: f32 = 0.95;

    /// An empty reuse slot.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The remembered irradiance if `point` may reuse it.
    pub fn get(&self, point: &QueryPoint) -> Option<Vec3> {
        let (last, irradiance) = self.last.as_ref()?;
        let same_pixel = point.pixel.is_some() && point.pixel == last.pixel;
        (same_pixel && may_reuse(point, last.position, last.normal, last.shader_id))
            .then_some(*irradiance)
    }

    /// Remembers `irradiance` as the answer at `point`.
    pub fn store(&mut self, point: &QueryPoint, irradiance: Vec3) {
        self.last = Some((*point, irradiance));
    }

    /// The remembered answer if `point` may reuse it, otherwise `compute()` (remembered for
    /// the next query).
    pub fn get_or_compute<E>(
        &mut self,
        point: &QueryPoint,
        compute: impl FnOnce() -> Result<Vec3, E>,
    ) -> Result<Vec3, E> {
        if let Some(e) = self.get(point) {
            self.reused += 1;
            return Ok(e);
        }
        let e = compute()?;
        self.computed += 1;
        self.store(point, e);
        Ok(e)
    }

    /// Queries answered from the remembered value.
    pub fn reused(&self) -> u64 {
        self.reused
    }

    /// Queries that had to be computed.
    pub fn computed(&self) -> u64 {
        self.computed
    }

    /// Forgets the remembered answer (e.g. at the end of a pixel).
    pub fn clear(&mut self) {
        self.last = None;
    }
}

/// The class's reuse rule apart from "same pixel": same shader, ‖P − P_last‖ < pixel size,
/// N · N_last > [`QueryReuse::MIN_NORMAL_COSINE`].
fn may_reuse(point: &QueryPoint, position: Vec3, normal: Vec3, shader_id: Option<u32>) -> bool {
    let Some(pixel_size) = point.projected_pixel_size else {
        return false;
    };
    let same_shader = point.shader_id.is_some() && point.shader_id == shader_id;
    let close = point.position.distance_squared(position) < pixel_size * pixel_size;
    let aligned = point.normal.dot(normal) > QueryReuse::MIN_NORMAL_COSINE;
    same_shader && close && aligned
}

/// Last-query reuse for tracers that render whole-image passes (every pixel's first sample,
/// then every pixel's second, …): one [`QueryReuse`]-style slot per pixel, so a pixel's later
/// samples reuse its earlier answer however many other pixels were shaded in between. Same
/// rule as [`QueryReuse`]; queries without a pixel inside the image are computed.
///
/// A slot takes 44 bytes (about 90 MB at 1920 × 1080). For parallel passes, split the slots
/// by rows with [`rows_mut`](Self::rows_mut).
///
/// ```
/// use irradiance_cache::query::ImageReuse;
/// use irradiance_cache::{QueryPoint, glam::Vec3};
///
/// let mut reuse = ImageReuse::new(640, 480);
/// let sample = |dx: f32| {
///     QueryPoint::new(Vec3::new(dx, 0.0, 0.0), Vec3::Z)
///         .with_pixel([10, 20])
///         .with_shader_id(3)
///         .with_pixel_size(0.01)
/// };
/// // Pass 1 computes; pass 2, at a point 0.002 away in the same pixel, reuses.
/// let e1 = reuse.get_or_compute(&sample(0.0), || Ok::<_, ()>(Vec3::ONE)).unwrap();
/// let e2 = reuse.get_or_compute(&sample(0.002), || Ok::<_, ()>(Vec3::ZERO)).unwrap();
/// assert_eq!((e1, e2), (Vec3::ONE, Vec3::ONE));
/// assert_eq!((reuse.computed(), reuse.reused()), (1, 1));
/// ```
#[derive(Clone, Debug, Default)]
pub struct ImageReuse {
    width: u32,
    slots: Vec<ReuseSlot>,
    reused: u64,
    computed: u64,
}

/// One pixel's remembered answer (`shader_id` `None`: empty).
#[derive(Clone, Copy, Debug, Default)]
struct ReuseSlot {
    position: Vec3,
    normal: Vec3,
    shader_id: Option<u32>,
    irradiance: Vec3,
}

impl ReuseSlot {
    /// The remembered irradiance if `point` may reuse it (the caller checked the pixel).
    fn get(&self, point: &QueryPoint) -> Option<Vec3> {
        may_reuse(point, self.position, self.normal, self.shader_id).then_some(self.irradiance)
    }

    /// The remembered irradiance if `point` may reuse it (`true`), else `compute()`'s,
    /// remembered for the next query (`false`).
    fn get_or_compute<E>(
        &mut self,
        point: &QueryPoint,
        compute: impl FnOnce() -> Result<Vec3, E>,
    ) -> Result<(Vec3, bool), E> {
        if let Some(e) = self.get(point) {
            return Ok((e, true));
        }
        let e = compute()?;
        *self = ReuseSlot {
            position: point.position,
            normal: point.normal,
            shader_id: point.shader_id,
            irradiance: e,
        };
        Ok((e, false))
    }
}

impl ImageReuse {
    /// Empty slots for a `width` × `height` image.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            slots: vec![ReuseSlot::default(); width as usize * height as usize],
            reused: 0,
            computed: 0,
        }
    }

    fn slot(&mut self, point: &QueryPoint) -> Option<&mut ReuseSlot> {
        let [x, y] = point.pixel?;
        if x >= self.width {
            return None;
        }
        let i = y as usize * self.width as usize + x as usize;
        self.slots.get_mut(i)
    }

    /// The pixel's remembered answer if `point` may reuse it, otherwise `compute()`
    /// (remembered for the pixel's next sample).
    pub fn get_or_compute<E>(
        &mut self,
        point: &QueryPoint,
        compute: impl FnOnce() -> Result<Vec3, E>,
    ) -> Result<Vec3, E> {
        let Some(slot) = self.slot(point) else {
            self.computed += 1;
            return compute();
        };
        let (e, reused) = slot.get_or_compute(point, compute)?;
        if reused {
            self.reused += 1;
        } else {
            self.computed += 1;
        }
        Ok(e)
    }

    /// The slots, row by row (`width` slots each), to hand rows to parallel workers; use
    /// [`ReuseRow::get_or_compute`] on each.
    pub fn rows_mut(&mut self) -> impl Iterator<Item = ReuseRow<'_>> {
        let width = self.width.max(1) as usize;
        self.slots.chunks_mut(width).map(|slots| ReuseRow { slots })
    }

    /// Queries answered from a remembered value (through [`get_or_compute`](Self::get_or_compute)).
    pub fn reused(&self) -> u64 {
        self.reused
    }

    /// Queries that had to be computed (through [`get_or_compute`](Self::get_or_compute)).
    pub fn computed(&self) -> u64 {
        self.computed
    }

    /// Forgets every remembered answer (e.g. when the camera moves).
    pub fn clear(&mut self) {
        self.slots.fill(ReuseSlot::default());
    }
}

/// One image row of an [`ImageReuse`], for a worker of a parallel pass.
#[derive(Debug)]
pub struct ReuseRow<'a> {
    slots: &'a mut [ReuseSlot],
}

impl ReuseRow<'_> {
    /// As [`ImageReuse::get_or_compute`], for the pixels of this row (the query's `y` is not
    /// checked; its `x` indexes the row).
    pub fn get_or_compute<E>(
        &mut self,
        point: &QueryPoint,
        compute: impl FnOnce() -> Result<Vec3, E>,
    ) -> Result<Vec3, E> {
        let slot = point
            .pixel
            .and_then(|[x, _]| self.slots.get_mut(x as usize));
        let Some(slot) = slot else {
            return compute();
        };
        slot.get_or_compute(point, compute).map(|(e, _)| e)
    }
}

/// The records behind an answer ([`crate::Interpolation::contributors`]), as the contrast
/// rule ([`crate::CacheConfig::contrast_threshold`]) sees them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contributors {
    /// The least irradiance (mean of channels) of a contributing record, at its own position.
    pub darkest: f32,
    /// The greatest, likewise.
    pub brightest: f32,
    /// Distance from the point to the nearest contributing record.
    pub nearest_distance: f32,
    /// That record's irradiance extrapolated to the point.
    pub nearest_irradiance: Vec3,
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
    fn reuse_follows_the_class_rule() {
        let base = QueryPoint::new(Vec3::ZERO, Vec3::Z)
            .with_pixel([3, 4])
            .with_shader_id(1)
            .with_pixel_size(0.1);
        let mut reuse = QueryReuse::new();
        assert_eq!(reuse.get(&base), None);
        reuse.store(&base, Vec3::ONE);
        let moved = |p: Vec3| QueryPoint {
            position: p,
            ..base
        };
        assert_eq!(
            reuse.get(&moved(Vec3::new(0.05, 0.0, 0.0))),
            Some(Vec3::ONE)
        );
        assert_eq!(reuse.get(&moved(Vec3::new(0.15, 0.0, 0.0))), None);
        assert_eq!(reuse.get(&base.with_pixel([3, 5])), None);
        assert_eq!(reuse.get(&base.with_shader_id(2)), None);
        let tilted = QueryPoint::new(Vec3::ZERO, Vec3::new(0.0, 0.4, 1.0))
            .with_pixel([3, 4])
            .with_shader_id(1)
            .with_pixel_size(0.1);
        assert_eq!(reuse.get(&tilted), None); // cos ≈ 0.93
        let mut no_shader = base;
        no_shader.shader_id = None;
        assert_eq!(reuse.get(&no_shader), None);
        let mut calls = 0;
        for _ in 0..3 {
            let e: Result<Vec3, ()> = reuse.get_or_compute(&base.with_pixel([9, 9]), || {
                calls += 1;
                Ok(Vec3::X)
            });
            assert_eq!(e, Ok(Vec3::X));
        }
        assert_eq!((calls, reuse.computed(), reuse.reused()), (1, 1, 2));
    }

    /// Whole-image passes: the second pass over the same points reuses every pixel's answer,
    /// a point moved by more than a pixel or another shader computes, and the row view used
    /// by parallel workers reuses the same slots.
    #[test]
    fn image_reuse_serves_whole_image_passes() {
        let point = |x: u32, y: u32, dx: f32| {
            QueryPoint::new(Vec3::new(x as f32 + dx, y as f32, 0.0), Vec3::Z)
                .with_pixel([x, y])
                .with_shader_id(1)
                .with_pixel_size(0.1)
        };
        let mut reuse = ImageReuse::new(4, 3);
        let mut calls = 0;
        let mut pass = |reuse: &mut ImageReuse, dx: f32, shader: u32| {
            for y in 0..3 {
                for x in 0..4 {
                    let q = point(x, y, dx).with_shader_id(shader);
                    let e = reuse
                        .get_or_compute(&q, || {
                            calls += 1;
                            Ok::<_, ()>(Vec3::splat((y * 4 + x) as f32))
                        })
                        .unwrap();
                    assert_eq!(e, Vec3::splat((y * 4 + x) as f32));
                }
            }
        };
        pass(&mut reuse, 0.0, 1);
        assert_eq!((reuse.computed(), reuse.reused()), (12, 0));
        pass(&mut reuse, 0.05, 1);
        assert_eq!((reuse.computed(), reuse.reused()), (12, 12));
        pass(&mut reuse, 0.5, 1);
        pass(&mut reuse, 0.5, 2);
        assert_eq!((reuse.computed(), reuse.reused()), (36, 12));
        assert_eq!(calls, 36);
        // Rows reuse the slots the whole-image pass filled (shader 2, moved by 0.5).
        for (y, mut row) in reuse.rows_mut().enumerate() {
            for x in 0..4 {
                let q = point(x, y as u32, 0.5).with_shader_id(2);
                let e = row.get_or_compute(&q, || Err(())).expect("reused");
                assert_eq!(e, Vec3::splat((y as u32 * 4 + x) as f32));
            }
        }
        // A query outside the image or without a pixel is computed, never stored.
        let outside = point(7, 1, 0.0);
        assert_eq!(
            reuse.get_or_compute(&outside, || Ok::<_, ()>(Vec3::ONE)),
            Ok(Vec3::ONE)
        );
        reuse.clear();
        assert!(reuse.get_or_compute(&point(0, 0, 0.5), || Err(())).is_err());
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
