//! A ray caster for renderers whose tracing function takes a ray and returns a colour.

use super::stratified::{RayCaster, SampleRay, SampleResult};
use crate::geometry::vec3;

/// Where a hemisphere ray's path first met a surface: the out-parameter of [`TraceColour`].
///
/// It starts as "escaped"; the renderer's trace function calls [`hit`](Self::hit) once, where
/// its loop finds the first intersection, so the cache gets the distance from the same
/// closest-hit search that shades the ray. A trace function that cannot report it can be
/// wrapped by a closure that fills it from the renderer's own intersection routine instead
/// (a second closest-hit search per ray; docs/integration.md measures both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstHit {
    distance: f32,
    back_face: bool,
}

impl Default for FirstHit {
    /// An escaped ray: distance `f32::INFINITY`, front face.
    fn default() -> Self {
        Self {
            distance: f32::INFINITY,
            back_face: false,
        }
    }
}

impl FirstHit {
    /// Reports the first surface the ray hit: its world distance from the ray's start, and
    /// whether the ray met its back ([`SampleResult::back_face`]: the side the surface's
    /// geometric normal points away from). Later calls replace earlier ones.
    pub fn hit(&mut self, distance: f32, back_face: bool) {
        *self = Self {
            distance,
            back_face,
        };
    }

    /// The reported distance, `f32::INFINITY` if nothing was reported.
    pub fn distance(&self) -> f32 {
        self.distance
    }

    /// Whether the reported hit was a back face.
    pub fn back_face(&self) -> bool {
        self.back_face
    }
}

/// A [`RayCaster`] from a "trace this ray, return a colour" function that reports its first
/// hit through a [`FirstHit`].
///
/// `F: Fn(&SampleRay, &mut FirstHit) -> C` returns the radiance arriving along the ray (any
/// `C: Into<[f32; 3]>`, e.g. your own glam's `Vec3`), computed exactly as your path tracer
/// computes it at [`SampleRay::depth`], the environment included for rays that escape. It is
/// `Clone` when `F` is, as a closure over references is, so
/// [`StratifiedSampler::per_thread`](super::StratifiedSampler::per_thread) takes it as it
/// is.
///
/// ```
/// use irradiance_cache::sampler::{FirstHit, RayCaster, SampleRay, TraceColour};
/// use irradiance_cache::{HemisphereSampler, QueryPoint, StratifiedParams, StratifiedSampler};
///
/// // The renderer's function: a ceiling at height 2 of radiance 0.5, a sky of radiance 1
/// // elsewhere (none here, every upward ray meets the ceiling).
/// fn trace(origin: [f32; 3], dir: [f32; 3], first: &mut FirstHit) -> [f32; 3] {
///     if dir[2] > 0.0 {
///         first.hit((2.0 - origin[2]) / dir[2], false);
///         [0.5; 3]
///     } else {
///         [1.0; 3]
///     }
/// }
/// let caster = TraceColour(|ray: &SampleRay, first: &mut FirstHit| {
///     trace(ray.origin.to_array(), ray.direction.to_array(), first)
/// });
/// let mut sampler = StratifiedSampler::new(caster, StratifiedParams::default())?;
/// let e = sampler.sample(&QueryPoint::new([0.0; 3], [0.0, 0.0, 1.0]));
/// // E = π · 0.5 under the ceiling; every ray was 2 / cos θ long (harmonic mean about 3).
/// assert!((e.irradiance.x - 0.5 * std::f32::consts::PI).abs() < 1e-3);
/// assert!(e.harmonic_mean_distance > 2.0 && e.harmonic_mean_distance < 4.0);
/// # Ok::<(), irradiance_cache::ConfigError>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct TraceColour<F>(pub F);

impl<F, C> RayCaster for TraceColour<F>
where
    F: Fn(&SampleRay, &mut FirstHit) -> C,
    C: Into<[f32; 3]>,
{
    fn trace(&self, ray: &SampleRay) -> SampleResult {
        let mut first = FirstHit::default();
        let radiance = vec3((self.0)(ray, &mut first));
        SampleResult {
            radiance,
            distance: first.distance,
            back_face: first.back_face,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::*;
    use crate::query::QueryPoint;
    use crate::sampler::{HemisphereSampler, StratifiedParams, StratifiedSampler};

    #[test]
    fn reports_the_first_hit_and_hands_on_the_records_depth() {
        let depths = Mutex::new(Vec::new());
        // Back faces below 45° of elevation at distance 0.5, escapes (radiance 2) above.
        let caster = TraceColour(|ray: &SampleRay, first: &mut FirstHit| {
            depths.lock().unwrap().push(ray.depth);
            if ray.direction.z < std::f32::consts::FRAC_1_SQRT_2 {
                first.hit(0.5, true);
                return [0.0; 3];
            }
            [2.0; 3]
        });
        let horizontal = SampleRay {
            origin: glam::Vec3::ZERO,
            direction: glam::Vec3::X,
            normal: glam::Vec3::Z,
            geometric_normal: glam::Vec3::Z,
            diffuse_only: false,
            seed: 0,
            depth: 3,
        };
        let result = caster.trace(&horizontal);
        assert_eq!((result.distance, result.back_face), (0.5, true));
        let up = caster.trace(&SampleRay {
            direction: glam::Vec3::Z,
            ..horizontal
        });
        assert_eq!(up, SampleResult::escaped([2.0; 3]));

        let params = StratifiedParams {
            path_depth: 2,
            contact_pixels: 0.0,
            ..Default::default()
        };
        depths.lock().unwrap().clear();
        let mut sampler = StratifiedSampler::new(caster, params).unwrap();
        let e = sampler.sample(&QueryPoint::new([0.0; 3], [0.0, 0.0, 1.0]));
        // Half the cosine-weighted hemisphere (sin²θ > 1/2) sees the sky: E = π.
        assert!(
            (e.irradiance.x - std::f32::consts::PI).abs() < 0.05,
            "{e:?}"
        );
        // Half the rays hit at 0.5: the harmonic mean is 1 / (½ · 2).
        assert!((e.harmonic_mean_distance - 1.0).abs() < 1e-5, "{e:?}");
        assert!(depths.lock().unwrap().iter().all(|&d| d == 2));
    }
}
