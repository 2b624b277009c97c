//! The passes that fill the cache: the overture (the secondary cache), the first pass, and
//! one-pass rendering.

use std::time::Instant;

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::passes::{PixelOrder, pixel_order};
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{CacheMode, Outcome, QueryPoint};
use rayon::prelude::*;

use super::renderer::{Primary, Renderer};
use super::{Progress, RenderOutput};
use crate::integrator::Radiance;
use crate::ray::Ray;

impl Renderer<'_> {
    /// Fills the secondary cache where record rays will hit (see [`SecondarySettings`]) and
    /// makes it read-only.
    pub(super) fn overture(&self, output: &mut RenderOutput) {
        let (Some(secondary), Some(s)) = (&self.secondary, self.settings.cache.secondary) else {
            return;
        };
        let start = Instant::now();
        let (w, h) = (self.camera.width, self.camera.height);
        let order = pixel_order(PixelOrder::BestCandidate, w, h, self.settings.seed);
        let stride = s.overture_stride.max(1) as usize;
        let pixels: Vec<[u32; 2]> = order.iter().copied().step_by(stride).collect();
        let rays = s.overture_rays.max(1);
        let points: Vec<QueryPoint> = pixels
            .par_iter()
            .flat_map_iter(|&pixel| {
                let mut rng = self.pixel_rng(pixel, 7);
                let [x, y] = pixel;
                let center = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let ray = Ray::new(self.camera.pose.eye, self.camera.direction(center), 0.0);
                let hit = self
                    .primary(ray, pixel)
                    .query
                    .and(self.scene.intersect(&ray));
                let mut out = Vec::new();
                if let Some(hit) = hit {
                    for _ in 0..rays {
                        let (u, v) = (rng.next_f32(), rng.next_f32());
                        let local = crate::sampling::cosine_hemisphere(Vec2::new(u, v));
                        let frame = crate::sampling::Frame::new(hit.shading_normal);
                        let d = frame.to_world(local);
                        if d.dot(hit.geometric_normal) <= 0.0 {
                            continue;
                        }
                        let r = self.scene.offset.spawn(&hit, d, 0.0);
                        // Only surfaces with a diffuse lobe use E₂ (not glass or metal).
                        let h2 = self.scene.intersect(&r);
                        if let Some(h2) = h2.filter(|h| self.scene.material(h).has_diffuse()) {
                            out.push(
                                QueryPoint::new(h2.position, h2.shading_normal)
                                    .with_geometric_normal(h2.geometric_normal),
                            );
                        }
                    }
                }
                out
            })
            .collect();
        let cache = self.secondary_cache().expect("secondary cache present");
        secondary.set_mode(CacheMode::Fill);
        for wave in points.chunks(256) {
            let outcomes = secondary.fill_wave(wave, || cache.sampler(self.integrator));
            output.cache_errors += outcomes.iter().filter(|o| o.is_err()).count() as u64;
        }
        secondary.set_mode(CacheMode::InterpolateAndSample);
        secondary.reset_stats();
        output.timings.overture = start.elapsed();
    }

    /// The first pass: records at the pixel centres, in waves, no image; then, with
    /// [`CacheSettings::first_pass_edge_queries`] and jittered camera samples, four sweeps over the edge pixels in the
    /// same order, one quarter-pixel point each, so that the points of one wave stay as far
    /// apart as the pixels are (a wave whose points are neighbours samples misses that its
    /// own first record then covers).
    ///
    /// [`CacheSettings::first_pass_edge_queries`]: super::CacheSettings::first_pass_edge_queries
    pub(super) fn first_pass(&self, output: &mut RenderOutput, progress: &dyn Progress) {
        self.first_pass_within(output, progress, &|_| true);
    }

    /// [`first_pass`](Self::first_pass) over the pixels `keep` accepts, in the whole image's
    /// order (a region of a render farm, `region.rs`).
    pub(super) fn first_pass_within(
        &self,
        output: &mut RenderOutput,
        progress: &dyn Progress,
        keep: &(dyn Fn([u32; 2]) -> bool + Sync),
    ) {
        const CENTRE: [f32; 2] = [0.5, 0.5];
        const QUARTERS: [[f32; 2]; 4] = [[0.25, 0.25], [0.75, 0.75], [0.75, 0.25], [0.25, 0.75]];
        let (w, h) = (self.camera.width, self.camera.height);
        let order = pixel_order(
            self.settings.cache.first_pass_order,
            w,
            h,
            self.settings.seed,
        );
        let order: Vec<[u32; 2]> = order.into_iter().filter(|&p| keep(p)).collect();
        progress.begin("first pass", order.len() as u64);
        self.first_pass_sweep(&order, CENTRE, output, &mut |n| progress.advance(n));
        progress.end();
        let jittered = self.settings.jitter.unwrap_or(self.settings.spp > 1);
        if !(self.settings.cache.first_pass_edge_queries && jittered) {
            return;
        }
        let edges: Vec<[u32; 2]> = order
            .par_iter()
            .copied()
            .filter(|&pixel| self.is_edge(pixel))
            .collect();
        progress.begin("first pass, edge pixels", 4 * edges.len() as u64);
        for offset in QUARTERS {
            self.first_pass_sweep(&edges, offset, output, &mut |n| progress.advance(n));
        }
        progress.end();
    }

    /// One sweep of the first pass: a query at `offset` inside each pixel, in waves.
    fn first_pass_sweep(
        &self,
        pixels: &[[u32; 2]],
        offset: [f32; 2],
        output: &mut RenderOutput,
        advance: &mut dyn FnMut(u64),
    ) {
        let cache = self.cache();
        for wave in pixels.chunks(self.settings.cache.effective_wave_size()) {
            let queries: Vec<([u32; 2], QueryPoint)> = wave
                .par_iter()
                .filter_map(|&pixel| {
                    let mut rng = self.pixel_rng(pixel, 1);
                    let time = if self.scene.moving.is_some() {
                        rng.next_f32()
                    } else {
                        0.0
                    };
                    let p = Vec2::new(pixel[0] as f32, pixel[1] as f32) + Vec2::from(offset);
                    let ray = Ray::new(self.camera.pose.eye, self.camera.direction(p), time);
                    self.primary(ray, pixel).query.map(|q| (pixel, q))
                })
                .collect();
            let points: Vec<QueryPoint> = queries.iter().map(|(_, q)| *q).collect();
            let outcomes = cache.fill_wave(&points, || self.sampler());
            for ((pixel, _), outcome) in queries.iter().zip(outcomes) {
                match outcome {
                    Ok(Outcome::Inserted { .. }) => output.record_pixels.push(*pixel),
                    Ok(_) => {}
                    Err(_) => output.cache_errors += 1,
                }
            }
            advance(wave.len() as u64);
        }
    }

    /// One-pass rendering: shade while the cache fills, scanline waves.
    pub(super) fn one_pass(&self, output: &mut RenderOutput, progress: &dyn Progress) {
        let (w, h) = (self.camera.width, self.camera.height);
        let order = pixel_order(PixelOrder::Scanline, w, h, 0);
        let spp = self.settings.spp.max(1);
        progress.begin("one pass", order.len() as u64);
        let cache = self.cache();
        for wave in order.chunks(self.settings.cache.effective_wave_size()) {
            let samples: Vec<([u32; 2], Primary, Pcg32)> = wave
                .par_iter()
                .flat_map_iter(|&pixel| {
                    let mut rng = self.pixel_rng(pixel, 2);
                    (0..spp)
                        .map(|i| {
                            let ray = self.camera_ray(pixel, i, &mut rng);
                            let primary = self.primary(ray, pixel);
                            // An independent stream for the shading of this sample.
                            (pixel, primary, Pcg32::new(rng.next_u64(), 4))
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            let (slots, points): (Vec<usize>, Vec<QueryPoint>) = samples
                .iter()
                .enumerate()
                .filter_map(|(i, (_, p, _))| p.query.map(|q| (i, q)))
                .unzip();
            let mut answers: Vec<Option<Vec3>> = vec![None; samples.len()];
            for (slot, outcome) in slots
                .iter()
                .zip(cache.fill_wave(&points, || self.sampler()))
            {
                match outcome {
                    Ok(o) => {
                        if matches!(o, Outcome::Inserted { .. }) {
                            output.record_pixels.push(samples[*slot].0);
                        }
                        answers[*slot] = Some(o.irradiance());
                    }
                    Err(_) => output.cache_errors += 1,
                }
            }
            let shaded: Vec<Radiance> = samples
                .into_par_iter()
                .zip(answers)
                .map(|((_, primary, mut rng), e)| {
                    // A query whose answer failed is shaded without indirect diffuse.
                    let e = primary.query.map(|_| e.unwrap_or(Vec3::ZERO));
                    self.shade(&primary, e, spp, &mut rng)
                })
                .collect();
            for (pixel_samples, &[x, y]) in shaded.chunks(spp as usize).zip(wave) {
                let mut sum = Radiance::default();
                for s in pixel_samples {
                    sum += *s;
                }
                let mean = sum.scaled(1.0 / spp as f32);
                output.image.set(x, y, mean.total());
                output.indirect.set(x, y, mean.indirect);
            }
            progress.advance(wave.len() as u64);
        }
        progress.end();
    }
}
