//! The secondary cache for the hits of record rays.

use std::f32::consts::FRAC_1_PI;

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{IrradianceCache, QueryPoint, StratifiedParams, StratifiedSampler};

use super::direct::{BsdfStrategy, Nee};
use super::{Integrator, PathStart, RecordCaster};
use crate::material::{Bsdf, Lobes};
use crate::ray::{Hit, Ray};

/// A second irradiance cache for the hits of record rays — Radiance's "ambient bounces".
///
/// A hemisphere ray continued as a path carries the noise of every later bounce into the
/// record. With a secondary cache the ray's hit is shaded like a primary `ic` hit instead:
/// direct light by NEE, the glossy lobe by a path, and the diffuse indirect term Kd/π · E₂
/// interpolated from records of the secondary cache, whose own rays are path traced. E₂'s
/// noise is low-frequency and averaged over the many hits of one record's hemisphere, so
/// records become much less noisy per ray. The renderer fills the secondary cache before
/// the first pass and keeps it read-only while records sample, so caches stay deterministic;
/// a ray whose hit it does not cover is continued as a path, as without a secondary cache.
#[derive(Clone, Copy)]
pub struct SecondaryCache<'a> {
    pub cache: &'a IrradianceCache,
    /// The hemisphere grid of secondary records.
    pub params: StratifiedParams,
    /// Light samples at the hits of secondary record rays.
    pub light_samples: u32,
}

impl SecondaryCache<'_> {
    /// E₂ at a hit, if the (read-only) cache covers it.
    pub fn irradiance(&self, hit: &Hit) -> Option<Vec3> {
        let query = QueryPoint::new(hit.position, hit.shading_normal)
            .with_geometric_normal(hit.geometric_normal);
        self.cache
            .lookup(&query)
            .ok()
            .flatten()
            .map(|i| i.irradiance)
    }

    /// A sampler for the secondary cache's own records: their rays are path traced, and they
    /// never carry the sky (the hits they serve count it by next-event estimation).
    pub fn sampler<'s>(&self, integrator: Integrator<'s>) -> StratifiedSampler<RecordCaster<'s>> {
        let caster = RecordCaster {
            integrator: Integrator {
                sky_in_cache: false,
                ..integrator
            },
            light_samples: self.light_samples,
            secondary: None,
        };
        StratifiedSampler::new(caster, self.params).expect("invalid sampler parameters")
    }
}

impl Integrator<'_> {
    /// The radiance leaving the hit of a record ray towards the record, without the hit's
    /// emission, with the secondary cache for its diffuse indirect light: NEE, the glossy
    /// lobe by one path (unless `diffuse_only`), and Kd/π · E₂.
    pub(super) fn record_hit_cached(
        &self,
        ray: &Ray,
        hit: &Hit,
        diffuse_only: bool,
        light_samples: u32,
        secondary_irradiance: Vec3,
        rng: &mut Pcg32,
    ) -> Vec3 {
        if self.max_depth <= 1 {
            return Vec3::ZERO;
        }
        let lobes = if diffuse_only {
            Lobes::DIFFUSE
        } else {
            Lobes::ALL
        };
        let material = self.scene.material(hit);
        let bsdf = Bsdf::new(material, hit.uv, hit.shading_normal, -ray.direction, lobes);
        if bsdf.is_black() {
            return Vec3::ZERO;
        }
        let glossy = bsdf.lobes().glossy;
        let mis = BsdfStrategy::PerLobe(if glossy { Lobes::GLOSSY } else { Lobes::NONE });
        let lights = &self.scene.lights;
        let nee = Nee::new(lights, hit, &bsdf, mis, ray.time);
        let mut radiance = self.direct(nee, light_samples, rng);
        let glossy_sample = glossy.then(|| bsdf.sample(Lobes::GLOSSY, rng)).flatten();
        if let Some(s) = glossy_sample.filter(|s| s.direction.dot(hit.geometric_normal) > 0.0) {
            let start = PathStart::continuation(self.scene, hit, &s, ray.time, 2, false);
            radiance += self.trace(start, rng).0.total();
        }
        let albedo = bsdf.diffuse_albedo();
        if albedo != Vec3::ZERO {
            radiance += albedo * FRAC_1_PI * secondary_irradiance;
        }
        radiance
    }
}
