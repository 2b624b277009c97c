//! Last-query reuse for supersampling: one remembered answer per thread or per pixel.

use glam::Vec3;

use super::QueryPoint;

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
/// N · N_last > [`QueryReuse::MIN_NORMAL_COSINE`]. A query without a finite, positive pixel
/// size (which the cache itself ignores) is never reused.
fn may_reuse(point: &QueryPoint, position: Vec3, normal: Vec3, shader_id: Option<u32>) -> bool {
    let valid = |s: &f32| s.is_finite() && *s > 0.0;
    let Some(pixel_size) = point.projected_pixel_size.filter(valid) else {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
