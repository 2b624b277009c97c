//! The image pass: the tile loop, each pixel's camera samples, and their radiance (pbrt-v4's
//! layers: tiles → pixel sample → Li).

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{HemisphereSampler, QueryError, QueryPoint, QueryReuse, StratifiedSampler};
use rayon::prelude::*;

use super::renderer::Renderer;
use super::{IntegratorKind, Progress, RenderOutput, RenderSettings};

/// Edge pixels where a light (an emitter or the sky) meets a surface take this many times an
/// edge pixel's samples: their coverage contrast, tens of times the surfaces', rules an
/// anti-aliased image's error (the Cornell box's emitter outline).
const LIGHT_OUTLINE_FACTOR: u32 = 4;

/// Paths that estimate the irradiance of an edge pixel's extra sample where no record
/// covers it ([`Renderer::irradiance_without_insert`]).
const EXTRA_SAMPLE_PATHS: u32 = 1;

/// What the corner rays of a pixel see ([`Renderer::edge`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Edge {
    /// One surface (or the sky everywhere).
    None,
    /// Different surfaces.
    Surfaces,
    /// A light beside a surface that does not emit.
    Light,
}
use crate::integrator::Radiance;
use crate::ray::{Hit, Ray};

/// Per-worker state of the image pass (the hemisphere samplers are shared: a
/// [`irradiance_cache::sampler::SamplerPool`]).
pub(super) struct Worker {
    pub(super) reuse: QueryReuse,
    pub(super) errors: u64,
}

impl Renderer<'_> {
    /// The image pass in parallel tiles (`path`, or the second pass of `ic`).
    pub(super) fn tiles(&self, output: &mut RenderOutput, progress: &dyn Progress) {
        let (w, h) = (self.camera.width, self.camera.height);
        let t = self.settings.tile_size.max(1);
        let tiles: Vec<[u32; 4]> = (0..h.div_ceil(t))
            .flat_map(|ty| (0..w.div_ceil(t)).map(move |tx| [tx * t, ty * t]))
            .map(|[x0, y0]| [x0, y0, (x0 + t).min(w), (y0 + t).min(h)])
            .collect();
        progress.begin("render", u64::from(w) * u64::from(h));
        // One sampler per thread, built on its first miss (docs/integration.md).
        let samplers = StratifiedSampler::per_thread(self.caster(), self.params)
            .expect("invalid sampler parameters");
        let results: Vec<_> = tiles
            .par_iter()
            .map_init(
                || Worker {
                    reuse: QueryReuse::new(),
                    errors: 0,
                },
                |worker, &tile| {
                    let before = (
                        worker.reuse.reused(),
                        worker.reuse.computed(),
                        worker.errors,
                    );
                    let pixels = self.render_tile(worker, &samplers, tile);
                    progress.advance(u64::from((tile[2] - tile[0]) * (tile[3] - tile[1])));
                    let after = (
                        worker.reuse.reused(),
                        worker.reuse.computed(),
                        worker.errors,
                    );
                    (
                        tile,
                        pixels,
                        [after.0 - before.0, after.1 - before.1, after.2 - before.2],
                    )
                },
            )
            .collect();
        progress.end();
        for ([x0, y0, x1, _], pixels, counts) in results {
            let width = (x1 - x0) as usize;
            for (i, r) in pixels.iter().enumerate() {
                let (x, y) = (x0 + (i % width) as u32, y0 + (i / width) as u32);
                output.image.set(x, y, r.total());
                output.indirect.set(x, y, r.indirect);
            }
            output.reuse.0 += counts[0];
            output.reuse.1 += counts[1];
            output.cache_errors += counts[2];
        }
    }

    /// Whether rays through the corners of `pixel` see different things
    /// ([`RenderSettings::edge_spp_factor`]).
    pub(super) fn is_edge(&self, pixel: [u32; 2]) -> bool {
        self.edge(pixel) != Edge::None
    }

    /// What rays through the corners of `pixel` see: one surface, different surfaces
    /// (materials, emission, or depths more than 10 % apart), or a light (an emitter or the
    /// sky) beside a surface that does not emit.
    pub(super) fn edge(&self, [x, y]: [u32; 2]) -> Edge {
        let seen = |dx: u32, dy: u32| {
            let p = Vec2::new((x + dx) as f32, (y + dy) as f32);
            let ray = Ray::new(self.camera.pose.eye, self.camera.direction(p), 0.0);
            self.scene.intersect(&ray).map(|hit| {
                let emits = hit.front_face && self.scene.material(&hit).is_emissive();
                (hit.material, emits, hit.t)
            })
        };
        let corners = [seen(0, 0), seen(1, 0), seen(0, 1), seen(1, 1)];
        let sky = self.scene.lights.sky().is_some();
        let lit = |c: &Option<(u32, bool, f32)>| c.map_or(sky, |(_, emits, _)| emits);
        if corners.iter().any(lit) && !corners.iter().all(lit) {
            return Edge::Light;
        }
        let differs = corners[1..].iter().any(|c| match (corners[0], c) {
            (None, None) => false,
            (Some((m0, e0, t0)), Some((m, e, t))) => {
                m0 != *m || e0 != *e || (t - t0).abs() > 0.1 * t.min(t0)
            }
            _ => true,
        });
        if differs { Edge::Surfaces } else { Edge::None }
    }

    /// The mean radiance of every pixel of a tile, row-major.
    pub(super) fn render_tile<P>(
        &self,
        worker: &mut Worker,
        samplers: &P,
        [x0, y0, x1, y1]: [u32; 4],
    ) -> Vec<Radiance>
    where
        for<'p> &'p P: HemisphereSampler,
    {
        let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
        for y in y0..y1 {
            for x in x0..x1 {
                out.push(self.render_pixel(worker, samplers, [x, y]));
            }
        }
        out
    }

    /// The mean radiance of a pixel's camera samples: `spp` of them, times
    /// [`RenderSettings::edge_spp_factor`](super::RenderSettings::edge_spp_factor) (at least
    /// [`RenderSettings::edge_min_spp`](super::RenderSettings::edge_min_spp)) at an edge of
    /// jittered samples.
    fn render_pixel<P>(&self, worker: &mut Worker, samplers: &P, pixel: [u32; 2]) -> Radiance
    where
        for<'p> &'p P: HemisphereSampler,
    {
        let base_spp = self.settings.spp.max(1);
        let jittered = self.settings.jitter.unwrap_or(base_spp > 1);
        let refine = jittered && self.settings.edge_spp_factor > 1;
        let edge = if refine { self.edge(pixel) } else { Edge::None };
        let edge_spp = (base_spp * self.settings.edge_spp_factor).max(self.settings.edge_min_spp);
        let spp = match edge {
            Edge::None => base_spp,
            Edge::Surfaces => edge_spp,
            Edge::Light => edge_spp * LIGHT_OUTLINE_FACTOR,
        };
        let mut rng = self.pixel_rng(pixel, 3);
        let mut sum = Radiance::default();
        for i in 0..spp {
            let ray = self.camera_ray(pixel, i, &mut rng);
            let inserts = i < base_spp || self.features.reprojection;
            sum += self.li(worker, samplers, ray, pixel, spp, inserts, &mut rng);
        }
        worker.reuse.clear();
        sum.scaled(1.0 / spp as f32)
    }

    /// The radiance along a camera ray through `pixel`, one of its `camera_samples`, by the
    /// render's integrator; `inserts`: whether a cache miss makes a record
    /// ([`Renderer::irradiance`]).
    #[allow(clippy::too_many_arguments)]
    fn li<P>(
        &self,
        worker: &mut Worker,
        samplers: &P,
        ray: Ray,
        pixel: [u32; 2],
        camera_samples: u32,
        inserts: bool,
        rng: &mut Pcg32,
    ) -> Radiance
    where
        for<'p> &'p P: HemisphereSampler,
    {
        match self.settings.integrator {
            IntegratorKind::Path => {
                let light_samples =
                    RenderSettings::per_sample(self.settings.light_samples, camera_samples);
                self.integrator.path(ray, light_samples, rng)
            }
            IntegratorKind::IrradianceCache => {
                let primary = self.primary(ray, pixel);
                let e = match (primary.query, primary.hit) {
                    (Some(q), Some(hit)) if !inserts => {
                        let time = primary.ray.time;
                        Some(self.irradiance_without_insert(worker, &q, &hit, time, rng))
                    }
                    (Some(q), _) => Some(self.irradiance(worker, samplers, &q)),
                    (None, _) => None,
                };
                self.shade(&primary, e, camera_samples, rng)
            }
        }
    }

    /// The irradiance at an edge pixel's extra camera sample (beyond `spp`): interpolated
    /// where records cover it, else estimated by [`EXTRA_SAMPLE_PATHS`] paths
    /// ([`Integrator::irradiance_by_paths`]) — never a new record. Those samples, up to
    /// thousands per pixel at the outlines, would otherwise seed records in every gap
    /// between the first pass's (the image pass's inserts); one path each, averaged over
    /// the pixel, costs less than a record and keeps the estimate unbiased.
    ///
    /// [`Integrator::irradiance_by_paths`]: crate::integrator::Integrator::irradiance_by_paths
    fn irradiance_without_insert(
        &self,
        worker: &mut Worker,
        query: &QueryPoint,
        hit: &Hit,
        time: f32,
        rng: &mut Pcg32,
    ) -> Vec3 {
        let cache = self.cache();
        self.reused(worker, query, || {
            let found = cache.lookup(query)?.map(|i| i.irradiance);
            Ok::<_, QueryError>(found.unwrap_or_else(|| {
                self.integrator
                    .irradiance_by_paths(hit, EXTRA_SAMPLE_PATHS, time, rng)
            }))
        })
    }

    /// The cached irradiance at a query (through last-query reuse when enabled).
    pub(super) fn irradiance<P>(
        &self,
        worker: &mut Worker,
        samplers: &P,
        query: &QueryPoint,
    ) -> Vec3
    where
        for<'p> &'p P: HemisphereSampler,
    {
        let cache = self.cache();
        self.reused(worker, query, || {
            cache
                .get_or_insert_with_shared(query, samplers)
                .map(|o| o.irradiance())
        })
    }

    /// `compute`'s irradiance at a query, through the worker's last-query reuse when
    /// enabled; a failed computation counts as an error and gives black.
    fn reused<E>(
        &self,
        worker: &mut Worker,
        query: &QueryPoint,
        compute: impl FnOnce() -> Result<Vec3, E>,
    ) -> Vec3 {
        let Worker { reuse, errors } = worker;
        let result = if self.features.query_reuse {
            reuse.get_or_compute(query, compute)
        } else {
            compute()
        };
        result.unwrap_or_else(|_| {
            *errors += 1;
            Vec3::ZERO
        })
    }
}
