//! Next-event estimation: light samples combined with BSDF samples by multiple importance
//! sampling (power heuristic, Veach 1997), and the MIS weights of emitters and the sky hit by
//! BSDF samples.

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;

use super::{Bounce, Integrator};
use crate::light::Lights;
use crate::material::{Bsdf, Lobes};
use crate::ray::{Hit, Ray};
use crate::sampling::{Kronecker, luminance, power_heuristic};

/// The BSDF-sampling strategies that next-event estimation is combined with by multiple
/// importance sampling (power heuristic, Veach 1997).
#[derive(Clone, Copy, Debug)]
pub(super) enum BsdfStrategy {
    /// One direction from the mixture of these lobes (a path tracer's continuation).
    Mixture(Lobes),
    /// Separate directions from each of these lobes (`ic`: the glossy paths and the diffuse
    /// emission samples); lobes not listed are light-sampled alone.
    PerLobe(Lobes),
}

/// Where next-event estimation runs: the lights to sample, the hit and its BSDF, the lobes
/// that MIS weighs against BSDF sampling, and the time.
#[derive(Clone, Copy)]
pub(super) struct Nee<'s> {
    pub(super) lights: &'s Lights,
    pub(super) hit: &'s Hit,
    pub(super) bsdf: &'s Bsdf,
    pub(super) mis: BsdfStrategy,
    pub(super) time: f32,
    /// Select lights by their estimated contribution at this receiver
    /// ([`Lights::at_with`]); off, by the scene-wide weights.
    pub(super) per_receiver: bool,
}

impl<'s> Nee<'s> {
    pub(super) fn new(
        lights: &'s Lights,
        hit: &'s Hit,
        bsdf: &'s Bsdf,
        mis: BsdfStrategy,
        time: f32,
    ) -> Self {
        Self {
            lights,
            hit,
            bsdf,
            mis,
            time,
            per_receiver: false,
        }
    }

    /// The same, selecting lights per receiver: for a vertex with many light samples (a
    /// primary `ic` hit), where the selection's cost is shared by all of them.
    pub(super) fn per_receiver(self) -> Self {
        Self {
            per_receiver: true,
            ..self
        }
    }
}

impl Integrator<'_> {
    /// Emitted radiance towards the ray at `hit`, MIS-weighted against sampling `lights` if
    /// the ray was a BSDF sample.
    pub(super) fn emitted(&self, lights: &Lights, hit: &Hit, bounce: Option<Bounce>) -> Vec3 {
        let material = self.scene.material(hit);
        if !hit.front_face || hit.moving || !material.is_emissive() {
            return Vec3::ZERO;
        }
        let weight = bounce.map_or(1.0, |b| {
            let receiver = lights.at_with(b.position, b.normal, b.per_receiver);
            let light_pdf = receiver.triangle_pdf(hit.triangle, hit.position);
            power_heuristic(b.pdf, light_pdf)
        });
        material.emission * weight
    }

    /// Sky radiance along an escaped ray, MIS-weighted like [`emitted`](Self::emitted).
    pub(super) fn escaped(&self, lights: &Lights, ray: &Ray, bounce: Option<Bounce>) -> Vec3 {
        let Some(sky) = lights.sky() else {
            return Vec3::ZERO;
        };
        let weight = bounce.map_or(1.0, |b| {
            power_heuristic(b.pdf, lights.sky_pdf(ray.direction, b.normal))
        });
        sky.radiance(ray.direction) * weight
    }

    /// Emission reaching `hit` along `samples` directions drawn from the diffuse lobe, MIS-
    /// weighted against light sampling: the BSDF-sampled half of `ic`'s diffuse direct light
    /// (the rays stop at their first hit; everything further comes from the cache), against
    /// the per-receiver light selection of its NEE ([`Nee::per_receiver`]).
    pub(super) fn diffuse_emission(
        &self,
        lights: &Lights,
        hit: &Hit,
        bsdf: &Bsdf,
        time: f32,
        samples: u32,
        rng: &mut Pcg32,
    ) -> Vec3 {
        if lights.is_empty() || samples == 0 || !bsdf.lobes().diffuse {
            return Vec3::ZERO;
        }
        let mut sum = Vec3::ZERO;
        for _ in 0..samples {
            let Some(s) = bsdf.sample(Lobes::DIFFUSE, rng) else {
                continue;
            };
            if s.direction.dot(hit.geometric_normal) <= 0.0 {
                continue;
            }
            let bounce = Some(Bounce::at(hit, &s, true));
            let ray = self.scene.offset.spawn(hit, s.direction, time);
            let emitted = match self.scene.intersect(&ray) {
                Some(light) => self.emitted(lights, &light, bounce),
                None => self.escaped(lights, &ray, bounce),
            };
            sum += s.weight * emitted;
        }
        sum / samples as f32
    }

    /// Next-event estimation of `nee.lights` at `nee.hit` with `samples` light samples, for
    /// every lobe of `nee.bsdf`.
    ///
    /// The lobes that `mis` also samples by the BSDF are weighted by the power heuristic
    /// against that strategy's density; the others (e.g. the diffuse lobe of a record ray's
    /// hit, whose reflected light comes from a cache) get weight 1:
    /// L = Le · cos θ · (f_mis · w + f_rest) / p_light.
    pub(super) fn direct(&self, nee: Nee<'_>, samples: u32, rng: &mut Pcg32) -> Vec3 {
        if nee.lights.is_empty() || samples == 0 {
            return Vec3::ZERO;
        }
        // Low-discrepancy light samples: any count is stratified over the lights' areas.
        let sequence = Kronecker::<4>::new(rng);
        let (sum, _) = self.light_samples(nee, &sequence, 0..samples);
        sum / samples as f32
    }

    /// The sum of the light samples `range` of `sequence` (see [`Self::direct`]) and the
    /// sum of their squared luminances.
    pub(super) fn light_samples(
        &self,
        nee: Nee<'_>,
        sequence: &Kronecker<4>,
        range: std::ops::Range<u32>,
    ) -> (Vec3, f64) {
        let Nee {
            lights,
            hit,
            bsdf,
            mis,
            time,
            per_receiver,
        } = nee;
        let offset = &self.scene.offset;
        let (mut sum, mut square_sum) = (Vec3::ZERO, 0.0f64);
        let receiver = lights.at_with(hit.position, bsdf.normal(), per_receiver);
        for i in range {
            let Some(ls) = receiver.sample(sequence.point(i)) else {
                continue;
            };
            let wi = ls.direction;
            let cos = wi.dot(bsdf.normal());
            if cos <= 0.0 || wi.dot(hit.geometric_normal) <= 0.0 {
                continue;
            }
            let f_all = bsdf.eval(wi, Lobes::ALL);
            if f_all == Vec3::ZERO {
                continue;
            }
            let shadow = match ls.point {
                Some(p) => offset.spawn_to(hit, p, time),
                None => Some(offset.spawn(hit, wi, time)),
            };
            if shadow.is_none_or(|r| self.scene.occluded(&r)) {
                continue;
            }
            let mut f = f_all;
            match mis {
                BsdfStrategy::Mixture(lobes) => {
                    let w = power_heuristic(ls.pdf, bsdf.pdf(wi, lobes));
                    f -= bsdf.eval(wi, lobes) * (1.0 - w);
                }
                BsdfStrategy::PerLobe(lobes) => {
                    for lobe in [Lobes::DIFFUSE, Lobes::GLOSSY] {
                        if lobes.and(lobe) != Lobes::NONE {
                            let w = power_heuristic(ls.pdf, bsdf.pdf(wi, lobe));
                            f -= bsdf.eval(wi, lobe) * (1.0 - w);
                        }
                    }
                }
            }
            let contribution = ls.radiance * (f * (cos / ls.pdf));
            square_sum += f64::from(luminance(contribution)).powi(2);
            sum += contribution;
        }
        (sum, square_sum)
    }
}
