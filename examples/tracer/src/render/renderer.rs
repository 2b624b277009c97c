//! The state of one render and what every pass does with a camera sample: its random
//! stream, its ray, its cache query and its shading.

use std::time::Instant;

use irradiance_cache::config::ErrorControl;
use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::query::NoMotion;
use irradiance_cache::sampler::{Pcg32, mix64};
use irradiance_cache::{
    CacheMode, IrradianceCache, QueryPoint, Reprojection, StratifiedParams, StratifiedSampler,
};

use super::{
    Features, IntegratorKind, Progress, RenderOutput, RenderSettings, SecondPass, build_cache,
};
use crate::camera::Camera;
use crate::integrator::{Integrator, Radiance, RecordCaster, SecondaryCache};
use crate::ray::{Hit, Ray};
use crate::sampling::Kronecker;
use crate::scene::Scene;

/// A camera sample traced to its first hit, with its cache query.
#[derive(Clone, Copy, Debug)]
pub(super) struct Primary {
    pub(super) ray: Ray,
    pub(super) hit: Option<Hit>,
    pub(super) query: Option<QueryPoint>,
}

/// One render: the scene, the camera, the settings, the integrator and the caches.
pub(super) struct Renderer<'a> {
    pub(super) scene: &'a Scene,
    pub(super) camera: &'a Camera,
    pub(super) settings: &'a RenderSettings,
    pub(super) integrator: Integrator<'a>,
    pub(super) cache: Option<IrradianceCache>,
    /// The secondary cache for record rays' hits, if enabled.
    pub(super) secondary: Option<IrradianceCache>,
    pub(super) params: StratifiedParams,
    pub(super) features: Features,
}

impl<'a> Renderer<'a> {
    pub(super) fn new(
        scene: &'a Scene,
        camera: &'a Camera,
        settings: &'a RenderSettings,
        cache: Option<IrradianceCache>,
    ) -> Self {
        let scene_features = scene.features();
        let ic = settings.integrator == IntegratorKind::IrradianceCache;
        let features = Features {
            diffuse_only_records: ic
                && settings
                    .diffuse_only_records
                    .unwrap_or(scene_features.glossy),
            sky_in_cache: ic && settings.sky_in_cache.unwrap_or(scene_features.sky),
            reprojection: ic && scene_features.motion,
            query_reuse: ic && settings.spp > 1,
        };
        let c = &settings.cache;
        let cache = ic.then(|| cache.unwrap_or_else(|| build_cache(scene, settings)));
        let params = StratifiedParams {
            polar_cells: c.polar_cells,
            azimuthal_cells: c.azimuthal_cells,
            seed: settings.seed,
            diffuse_only: features.diffuse_only_records,
            hessian: c.config.spacing.error_control == ErrorControl::Hessian,
            ..StratifiedParams::default()
        };
        let secondary = c.secondary.filter(|_| ic).map(|s| {
            IrradianceCache::builder(scene.bounds)
                .accuracy(s.accuracy)
                .limits(irradiance_cache::config::SpacingLimits::WORLD_DEFAULT)
                .build()
                .expect("invalid secondary cache configuration")
        });
        Self {
            scene,
            camera,
            settings,
            integrator: Integrator {
                sky_in_cache: features.sky_in_cache,
                adaptive_light_samples: ic && settings.adaptive_light_samples,
                ..Integrator::new(scene, settings.max_depth, settings.rr_depth)
            },
            cache,
            secondary,
            params,
            features,
        }
    }

    pub(super) fn run(&self, progress: &dyn Progress) -> RenderOutput {
        let (w, h) = (self.camera.width, self.camera.height);
        let mut output = RenderOutput::empty(w, h, self.features);
        let Some(cache) = &self.cache else {
            let start = Instant::now();
            self.tiles(&mut output, progress);
            output.timings.image_pass = start.elapsed();
            return output;
        };
        if !self.settings.cache.readonly {
            self.overture(&mut output);
        }
        if self.settings.cache.readonly {
            let start = Instant::now();
            cache.set_mode(CacheMode::InterpolateAndSample);
            self.tiles(&mut output, progress);
            output.timings.image_pass = start.elapsed();
        } else if self.settings.cache.passes >= 2 {
            let start = Instant::now();
            cache.set_mode(CacheMode::Fill);
            self.first_pass(&mut output, progress);
            output.timings.first_pass = start.elapsed();
            output.first_pass_stats = Some(cache.stats());
            cache.reset_stats();

            let start = Instant::now();
            cache.set_mode(match self.settings.cache.second_pass {
                SecondPass::Sample => CacheMode::InterpolateAndSample,
                SecondPass::Insert => CacheMode::InterpolateAndFill,
            });
            self.tiles(&mut output, progress);
            output.timings.image_pass = start.elapsed();
        } else {
            let start = Instant::now();
            cache.set_mode(CacheMode::Fill);
            self.one_pass(&mut output, progress);
            output.timings.image_pass = start.elapsed();
        }
        output.image_pass_stats = Some(cache.stats());
        output.records = cache.records();
        if let Some(secondary) = &self.secondary {
            output.secondary_records = secondary.len();
            output.secondary_stats = Some(secondary.stats());
        }
        output
    }

    pub(super) fn cache(&self) -> &IrradianceCache {
        self.cache.as_ref().expect("the ic integrator has a cache")
    }

    /// The ray caster of this render's records.
    pub(super) fn caster(&self) -> RecordCaster<'_> {
        RecordCaster {
            integrator: self.integrator,
            light_samples: self.settings.cache.record_light_samples,
            secondary: self.secondary_cache(),
        }
    }

    pub(super) fn sampler(&self) -> StratifiedSampler<RecordCaster<'_>> {
        StratifiedSampler::new(self.caster(), self.params).expect("invalid sampler parameters")
    }

    /// The secondary cache as record rays see it.
    pub(super) fn secondary_cache(&self) -> Option<SecondaryCache<'_>> {
        let (cache, s) = (self.secondary.as_ref()?, self.settings.cache.secondary?);
        Some(SecondaryCache {
            cache,
            params: StratifiedParams {
                polar_cells: s.polar_cells,
                azimuthal_cells: s.azimuthal_cells,
                ..self.params
            },
            light_samples: 1,
        })
    }

    /// The random stream of one pixel in one pass.
    pub(super) fn pixel_rng(&self, [x, y]: [u32; 2], pass: u64) -> Pcg32 {
        let key = (u64::from(y) << 32) | u64::from(x);
        Pcg32::new(mix64(self.settings.seed ^ mix64(key)), pass)
    }

    /// Camera sample `index` of a pixel: the pixel centre without jitter, else point
    /// `index` of a randomly shifted Kronecker sequence over the pixel — low-discrepancy for
    /// any sample count, so 128 spp is as well stratified as 64 or 256 (the shift depends on
    /// the pixel and the seed only); a uniform time in \[0, 1) when the scene moves.
    pub(super) fn camera_ray(&self, [x, y]: [u32; 2], index: u32, rng: &mut Pcg32) -> Ray {
        let spp = self.settings.spp;
        let offset = if !self.settings.jitter.unwrap_or(spp > 1) {
            Vec2::splat(0.5)
        } else {
            let sequence = Kronecker::<2>::new(&mut self.pixel_rng([x, y], 9));
            Vec2::from_array(sequence.point(index))
        };
        let time = if self.scene.moving.is_some() {
            rng.next_f32()
        } else {
            0.0
        };
        let p = Vec2::new(x as f32, y as f32) + offset;
        Ray::new(self.camera.pose.eye, self.camera.direction(p), time)
    }

    /// Traces a camera ray and builds its cache query if the hit has a diffuse lobe.
    pub(super) fn primary(&self, ray: Ray, pixel: [u32; 2]) -> Primary {
        let hit = self.scene.intersect(&ray);
        let query = hit.and_then(|hit| {
            let material = self.scene.material(&hit);
            if !material.has_diffuse() || self.settings.max_depth < 2 {
                return None;
            }
            let cos = hit.shading_normal.dot(ray.direction);
            let size = self.camera.projected_pixel_size(ray.direction, hit.t, cos);
            let mut q = QueryPoint::new(hit.position, hit.shading_normal)
                .with_geometric_normal(hit.geometric_normal)
                .with_pixel_size(size)
                .with_pixel(pixel)
                .with_shader_id(hit.material);
            if self.features.reprojection {
                q = q.with_time(ray.time);
                q = match (&self.scene.moving, hit.moving) {
                    (Some(m), true) => m.motion.to_reference(&q),
                    _ => NoMotion.to_reference(&q),
                };
            }
            Some(q)
        });
        Primary { ray, hit, query }
    }

    /// Shades a camera sample, one of its pixel's `camera_samples`, given its cached
    /// irradiance.
    pub(super) fn shade(
        &self,
        primary: &Primary,
        irradiance: Option<Vec3>,
        camera_samples: u32,
        rng: &mut Pcg32,
    ) -> Radiance {
        let Some(hit) = &primary.hit else {
            return self.integrator.path(primary.ray, 1, rng);
        };
        self.integrator.irradiance_cached(
            &primary.ray,
            hit,
            irradiance,
            RenderSettings::per_sample(self.settings.light_samples, camera_samples),
            RenderSettings::per_sample(self.settings.glossy_samples, camera_samples),
            rng,
        )
    }
}
