//! `path`: brute-force path tracing with next-event estimation, and the path walk every
//! integrator continues rays with.

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;

use super::direct::{BsdfStrategy, Nee};
use super::{Bounce, Integrator, PathStart, Radiance};
use crate::dielectric::Dielectric;
use crate::material::{Bsdf, Lobes};
use crate::ray::{Hit, Ray};

impl Integrator<'_> {
    /// `path`: brute-force path tracing of a camera ray, with `light_samples` NEE samples
    /// at the primary hit.
    pub fn path(&self, ray: Ray, light_samples: u32, rng: &mut Pcg32) -> Radiance {
        self.trace(
            PathStart {
                ray,
                depth: 0,
                throughput: Vec3::ONE,
                bounce: None,
                first_emission: true,
                first_lobes: Lobes::ALL,
                start_light_samples: light_samples,
            },
            rng,
        )
        .0
    }

    /// Follows a path; returns its radiance and its first hit (`None` if it escaped).
    pub(super) fn trace(&self, start: PathStart, rng: &mut Pcg32) -> (Radiance, Option<Hit>) {
        let PathStart {
            mut ray,
            mut depth,
            mut throughput,
            mut bounce,
            first_emission,
            first_lobes,
            start_light_samples,
        } = start;
        let lights = &self.scene.lights;
        let mut out = Radiance::default();
        let mut first_hit = None;
        let mut first = true;
        loop {
            let emission_counts = first_emission || !first;
            let Some(hit) = self.scene.intersect(&ray) else {
                if emission_counts {
                    out.add(depth <= 1, throughput * self.escaped(lights, &ray, bounce));
                }
                break;
            };
            if first {
                first_hit = Some(hit);
            }
            if emission_counts {
                out.add(depth <= 1, throughput * self.emitted(lights, &hit, bounce));
            }
            if depth >= self.max_depth {
                break;
            }
            let lobes = if first { first_lobes } else { Lobes::ALL };
            let at_start = first;
            first = false;
            let material = self.scene.material(&hit);
            if let Some(glass) = material.dielectric {
                // A delta lobe: no next-event estimation, and the next emitter hit counts
                // in full (no MIS: light sampling cannot find this path).
                let Some(direction) = glass_direction(&glass, &hit, ray.direction, rng) else {
                    break;
                };
                depth += 1;
                if !self.roulette(&mut throughput, depth, rng) {
                    break;
                }
                bounce = None;
                ray = self.scene.offset.spawn(&hit, direction, ray.time);
                continue;
            }
            let bsdf = Bsdf::new(material, hit.uv, hit.shading_normal, -ray.direction, lobes);
            if bsdf.is_black() {
                break;
            }
            let light_samples = if at_start { start_light_samples } else { 1 };
            let mis = BsdfStrategy::Mixture(Lobes::ALL);
            let nee = self.direct(
                Nee::new(lights, &hit, &bsdf, mis, ray.time),
                light_samples,
                rng,
            );
            out.add(depth == 0, throughput * nee);

            let Some(s) = bsdf.sample(Lobes::ALL, rng) else {
                break;
            };
            if s.direction.dot(hit.geometric_normal) <= 0.0 {
                break;
            }
            throughput *= s.weight;
            depth += 1;
            if !self.roulette(&mut throughput, depth, rng) {
                break;
            }
            bounce = Some(Bounce::at(&hit, &s, false));
            ray = self.scene.offset.spawn(&hit, s.direction, ray.time);
        }
        (out, first_hit)
    }

    /// Russian roulette at vertex `depth` (from [`Self::rr_depth`] on): survival with
    /// probability min(max throughput, 0.95), the survivor's throughput divided by it.
    /// Whether the path goes on.
    fn roulette(&self, throughput: &mut Vec3, depth: u32, rng: &mut Pcg32) -> bool {
        if depth < self.rr_depth {
            return true;
        }
        let survive = throughput.max_element().min(0.95);
        if survive <= 0.0 || rng.next_f32() >= survive {
            return false;
        }
        *throughput /= survive;
        true
    }
}

/// The direction a path takes at a glass hit, arriving along `incoming`: reflection or
/// refraction by the Fresnel choice (weight 1, see [`crate::dielectric`]); `None` where the
/// shading normal sends it to the wrong side of the geometric surface.
pub(super) fn glass_direction(
    glass: &Dielectric,
    hit: &Hit,
    incoming: Vec3,
    rng: &mut Pcg32,
) -> Option<Vec3> {
    let s = glass.sample_with(-incoming, hit.shading_normal, hit.front_face, rng);
    let side = s.direction.dot(hit.geometric_normal);
    let valid = if s.reflected { side > 0.0 } else { side < 0.0 };
    (valid && s.direction.is_finite()).then_some(s.direction)
}
