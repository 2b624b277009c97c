//! The cache's ray caster: record rays traced as paths (or shaded with a secondary cache).

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{RayCaster, SampleRay, SampleResult};

use super::{Integrator, PathStart, SecondaryCache};
use crate::material::Lobes;
use crate::ray::{Hit, Ray};

/// The [`RayCaster`] behind the cache's [`irradiance_cache::StratifiedSampler`].
///
/// Each hemisphere ray is traced in the reference configuration (t = 0) and continued as a
/// path-traced path seeded by [`SampleRay::seed`], so a record is reproducible. The radiance
/// returned is what leaves the hit point towards the record *without its emission*: direct
/// lighting at the hit (NEE) plus everything that bounced further. With
/// [`SampleRay::diffuse_only`] the hit is shaded with its diffuse lobe only.
#[derive(Clone, Copy)]
pub struct RecordCaster<'a> {
    pub integrator: Integrator<'a>,
    /// Light samples at each hemisphere ray's hit: direct light there is most of a record's
    /// irradiance, so a few samples cut the record's noise for the price of shadow rays only.
    pub light_samples: u32,
    /// A cache for the indirect light at the hits (see [`SecondaryCache`]); `None`: continue
    /// every hemisphere ray as a path.
    pub secondary: Option<SecondaryCache<'a>>,
}

impl RecordCaster<'_> {
    /// What a record ray that leaves the scene at once sees ([`Integrator::record_dome`]).
    fn escaped(&self) -> SampleResult {
        SampleResult::escaped(self.integrator.record_dome())
    }
}

impl RayCaster for RecordCaster<'_> {
    fn trace(&self, ray: &SampleRay) -> SampleResult {
        let scene = self.integrator.scene;
        let epsilon = scene.offset.epsilon(ray.origin);
        // Off the geometric plane (the shading normal can point into a neighbouring face),
        // then half that offset back along the ray: a surface through the shading point — the
        // wall at a concave edge the point lies on — is hit at ≈ 0 and reported, as the
        // sampler's contact handling needs, instead of being skipped at t = 0. Distances are
        // measured from the shading point.
        let back = 0.5 * epsilon;
        let origin = ray.origin + ray.geometric_normal * epsilon - ray.direction * back;
        let result = |hit: &Hit, radiance: Vec3| {
            let distance = (hit.t - back).max(0.0);
            if hit.front_face {
                SampleResult::hit(distance, radiance)
            } else {
                SampleResult::hit_back_face(distance, radiance)
            }
        };
        let mut rng = Pcg32::new(ray.seed, 0x1c);
        if let Some(secondary) = &self.secondary {
            let traced = Ray::new(origin, ray.direction, 0.0);
            let Some(hit) = scene.intersect(&traced) else {
                return self.escaped();
            };
            // Glass has no diffuse lobe to take E₂: its ray goes on as a path below.
            let glass = scene.material(&hit).is_dielectric();
            if let Some(e2) = secondary.irradiance(&hit).filter(|_| !glass) {
                let radiance = self.integrator.record_hit_cached(
                    &traced,
                    &hit,
                    ray.diffuse_only,
                    self.light_samples.max(1),
                    e2,
                    &mut rng,
                );
                return result(&hit, radiance);
            }
        }
        let lobes = if ray.diffuse_only {
            Lobes::DIFFUSE
        } else {
            Lobes::ALL
        };
        let traced = Ray::new(origin, ray.direction, 0.0);
        let start = PathStart::hemisphere(traced, lobes, self.light_samples.max(1));
        match self.integrator.trace(start, &mut rng) {
            (_, None) => self.escaped(),
            (radiance, Some(hit)) => result(&hit, radiance.total()),
        }
    }
}
