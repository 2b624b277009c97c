//! `ic` at a primary hit: everything but the indirect diffuse term as a path tracer does
//! it, and that term from the cache.

use std::f32::consts::{FRAC_1_PI, PI};

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::sampler::Pcg32;

use super::direct::{BsdfStrategy, Nee};
use super::{Integrator, PathStart, Radiance};
use crate::material::{Bsdf, Lobes};
use crate::ray::{Hit, Ray};
use crate::sampling::{Frame, cosine_hemisphere};

impl Integrator<'_> {
    /// `ic` at a primary hit: emission, direct light (`light_samples` NEE samples), the
    /// glossy lobe by path tracing (`glossy_samples` paths), and the indirect diffuse term
    /// Kd/π · E from the cached `irradiance` (`None`: the point has no diffuse lobe).
    pub fn irradiance_cached(
        &self,
        ray: &Ray,
        hit: &Hit,
        irradiance: Option<Vec3>,
        light_samples: u32,
        glossy_samples: u32,
        rng: &mut Pcg32,
    ) -> Radiance {
        if self.scene.material(hit).is_dielectric() {
            // Glass: no diffuse lobe to query the cache for, and a delta lobe that NEE cannot
            // sample; the camera path goes on through it: max(glossy_samples, 1) paths, each
            // re-tracing the primary ray (and so counting the hit's emission, if any).
            let paths = glossy_samples.max(1);
            let mut sum = Radiance::default();
            for _ in 0..paths {
                sum += self.path(*ray, light_samples, rng);
            }
            return sum.scaled(1.0 / paths as f32);
        }
        let lights = &self.scene.lights;
        let mut out = Radiance {
            direct: self.emitted(lights, hit, None),
            indirect: Vec3::ZERO,
        };
        if self.max_depth == 0 {
            return out;
        }
        let material = self.scene.material(hit);
        let (normal, wo) = (hit.shading_normal, -ray.direction);
        let bsdf = Bsdf::new(material, hit.uv, normal, wo, Lobes::ALL);
        let glossy = bsdf.lobes().glossy && glossy_samples > 0;
        let (time, n) = (ray.time, light_samples);
        // Both lobes also reach the lights by BSDF sampling below: the glossy lobe by paths,
        // the diffuse lobe by emission samples (light sampling alone has unbounded variance
        // on surfaces beside large emitters, such as the atrium's skylight well).
        if self.sky_in_cache {
            // The diffuse lobe without the dome (the records carry it), the glossy lobe with.
            let diffuse = Bsdf::new(material, hit.uv, normal, wo, Lobes::DIFFUSE);
            let direct_lights = &self.scene.lights_without_sky_dome;
            let mis = BsdfStrategy::PerLobe(Lobes::DIFFUSE);
            let nee = Nee::new(direct_lights, hit, &diffuse, mis, time).per_receiver();
            out.direct += self.primary_direct(nee, n, rng);
            out.direct += self.diffuse_emission(direct_lights, hit, &diffuse, time, n, rng);
            if bsdf.lobes().glossy {
                let specular = Bsdf::new(material, hit.uv, normal, wo, Lobes::GLOSSY);
                let mis = BsdfStrategy::PerLobe(if glossy { Lobes::GLOSSY } else { Lobes::NONE });
                let nee = Nee::new(lights, hit, &specular, mis, time).per_receiver();
                out.direct += self.direct(nee, n, rng);
            }
        } else {
            let mis = BsdfStrategy::PerLobe(Lobes {
                diffuse: true,
                glossy,
            });
            let nee = Nee::new(lights, hit, &bsdf, mis, time).per_receiver();
            out.direct += self.primary_direct(nee, n, rng);
            out.direct += self.diffuse_emission(lights, hit, &bsdf, time, n, rng);
        }
        if glossy {
            let mut sum = Radiance::default();
            for _ in 0..glossy_samples {
                let Some(s) = bsdf.sample(Lobes::GLOSSY, rng) else {
                    continue;
                };
                if s.direction.dot(hit.geometric_normal) <= 0.0 {
                    continue;
                }
                let start = PathStart::continuation(self.scene, hit, &s, ray.time, 1, true);
                sum += self.trace(start, rng).0;
            }
            out += sum.scaled(1.0 / glossy_samples as f32);
        }
        if let Some(e) = irradiance {
            out.indirect += bsdf.diffuse_albedo() * FRAC_1_PI * e;
        }
        out
    }

    /// An unbiased estimate of what a record at `hit` would hold, from `paths` cosine-
    /// weighted hemisphere paths: E ≈ π/n · Σ L, with L traced as [`super::RecordCaster`]
    /// traces record rays (indirect light only: no emission at the rays' hits, the sky's
    /// dome only if the records carry it). For where the cache must not insert.
    pub fn irradiance_by_paths(&self, hit: &Hit, paths: u32, time: f32, rng: &mut Pcg32) -> Vec3 {
        let frame = Frame::new(hit.shading_normal);
        let dome = self.record_dome();
        let mut sum = Vec3::ZERO;
        for _ in 0..paths {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let direction = frame.to_world(cosine_hemisphere(u));
            if direction.dot(hit.geometric_normal) <= 0.0 {
                continue;
            }
            let ray = self.scene.offset.spawn(hit, direction, time);
            let start = PathStart::hemisphere(ray, Lobes::ALL, 1);
            sum += match self.trace(start, rng) {
                (radiance, Some(_)) => radiance.total(),
                (_, None) => dome,
            };
        }
        sum * (PI / paths.max(1) as f32)
    }
}
