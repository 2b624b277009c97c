//! The two integrators, `path` and `ic`, and the ray caster that builds cache records.
//!
//! # Path tracing with next-event estimation
//! At every vertex, direct light is estimated by sampling a light (a shadow ray), and the
//! path continues along a BSDF sample. Emitters hit by a BSDF sample are weighted against
//! the light sampler with the power heuristic (Veach 1997), so both strategies combine
//! without double counting. Russian roulette starts after [`Integrator::rr_depth`] bounces
//! with survival probability min(max throughput, 0.95).
//!
//! Vertex k of a path is its k-th surface hit (0: seen from the camera). Light is *direct*
//! if it reflects at most once before reaching the camera: emission at vertices 0 and 1 and
//! NEE at vertex 0. Everything else is *indirect*; [`Radiance`] keeps the two apart, so both
//! integrators produce an indirect-only image.
//!
//! # Irradiance caching
//! At the primary hit, `ic` computes emission, direct light (NEE) and the glossy lobe (path
//! traced) as usual, and takes the indirect diffuse term from the cache:
//! L_indirect,diffuse = Kd/π · E_cached. A record's irradiance must therefore hold
//! *indirect* light only: [`RecordCaster`] returns, for each hemisphere ray, the radiance
//! leaving the surface it hits **excluding that surface's emission** (and the sky seen
//! directly) — that light is the primary hit's direct lighting, already counted by NEE.
//! With [`Integrator::sky_in_cache`] the records carry the sky's dome instead: their rays
//! that escape see it, and the primary hit's diffuse lobe samples only the emitters and the
//! sun.

use std::f32::consts::FRAC_1_PI;
use std::ops::AddAssign;

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;
use irradiance_cache::{
    IrradianceCache, QueryPoint, RayCaster, SampleRay, SampleResult, StratifiedParams,
    StratifiedSampler,
};

use super::light::Lights;
use super::material::{Bsdf, BsdfSample, Lobes};
use super::ray::{Hit, Ray};
use super::sampling::{Kronecker, luminance, power_heuristic};
use super::scene::Scene;

/// Radiance split into direct and indirect light.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Radiance {
    pub direct: Vec3,
    pub indirect: Vec3,
}

impl Radiance {
    /// Direct + indirect.
    pub fn total(&self) -> Vec3 {
        self.direct + self.indirect
    }

    fn add(&mut self, direct: bool, value: Vec3) {
        if direct {
            self.direct += value;
        } else {
            self.indirect += value;
        }
    }

    /// Both parts scaled.
    pub fn scaled(self, s: f32) -> Self {
        Self {
            direct: self.direct * s,
            indirect: self.indirect * s,
        }
    }
}

impl AddAssign for Radiance {
    fn add_assign(&mut self, rhs: Self) {
        self.direct += rhs.direct;
        self.indirect += rhs.indirect;
    }
}

/// How the ray that reached a vertex was sampled: what MIS needs at an emitter it hits.
#[derive(Clone, Copy, Debug)]
struct Bounce {
    /// Solid-angle density of the BSDF sample.
    pdf: f32,
    /// The vertex it left from and its shading normal.
    position: Vec3,
    normal: Vec3,
}

impl Bounce {
    /// The BSDF sample `s` drawn at `hit`.
    fn at(hit: &Hit, s: &BsdfSample) -> Self {
        Bounce {
            pdf: s.pdf,
            position: hit.position,
            normal: hit.shading_normal,
        }
    }
}

/// The BSDF-sampling strategies that next-event estimation is combined with by multiple
/// importance sampling (power heuristic, Veach 1997).
#[derive(Clone, Copy, Debug)]
enum BsdfStrategy {
    /// One direction from the mixture of these lobes (a path tracer's continuation).
    Mixture(Lobes),
    /// Separate directions from each of these lobes (`ic`: the glossy paths and the diffuse
    /// emission samples); lobes not listed are light-sampled alone.
    PerLobe(Lobes),
}

/// Where a path (or the rest of one) starts.
#[derive(Clone, Copy, Debug)]
struct PathStart {
    ray: Ray,
    /// Vertex index of the ray's first hit.
    depth: u32,
    throughput: Vec3,
    /// `None` for rays not drawn from a BSDF (camera and hemisphere rays).
    bounce: Option<Bounce>,
    /// Whether light emitted at (or escaping past) the first hit counts.
    first_emission: bool,
    /// The lobes used at the first hit.
    first_lobes: Lobes,
    /// Light samples at the first hit (the primary hit of a camera path, the hit of a
    /// hemisphere ray); one at every later vertex.
    start_light_samples: u32,
}

impl PathStart {
    /// A path continuing from `hit` along a BSDF sample `s`, its first hit vertex `depth`.
    fn continuation(scene: &Scene, hit: &Hit, s: &BsdfSample, time: f32, depth: u32) -> Self {
        PathStart {
            ray: scene.offset.spawn(hit, s.direction, time),
            depth,
            throughput: s.weight,
            bounce: Some(Bounce::at(hit, s)),
            first_emission: true,
            first_lobes: Lobes::ALL,
            start_light_samples: 1,
        }
    }
}

/// The spread σ/μ of one light sample at which [`Integrator::direct_adaptive`] takes its
/// nominal count (¾ of the budget after the pilot): a penumbra takes more, a lit wall fewer.
/// At 0.5 the Cornell box's pixels take 0.72 of the budget on average.
pub const ADAPTIVE_SPREAD: f32 = 0.5;

/// The smallest budget [`Integrator::direct_adaptive`] adapts: below it the pilot (a quarter
/// of the budget) is too short to tell a penumbra from its own noise, and a fixed count of
/// low-discrepancy samples does better (docs/benchmarks.md).
pub const ADAPTIVE_MIN_BUDGET: u32 = 128;

/// The light samples [`Integrator::direct_adaptive`] takes in all for a `budget` (at least
/// [`ADAPTIVE_MIN_BUDGET`]) when its pilot of budget/4 samples measured `spread` = σ/μ:
/// n = n₁ + ¾·budget · spread/[`ADAPTIVE_SPREAD`], clamped to \[n₁ + budget/8, 4·budget\].
pub fn adaptive_sample_count(budget: u32, spread: f32) -> u32 {
    let pilot = budget / 4;
    // `max` also maps a NaN spread to 0: the minimum.
    let more = ((budget - pilot) as f32 * spread.max(0.0) / ADAPTIVE_SPREAD)
        .clamp((budget / 8) as f32, (4 * budget - pilot) as f32);
    pilot + more.round() as u32
}

/// Where next-event estimation runs: the lights to sample, the hit and its BSDF, the lobes
/// that MIS weighs against BSDF sampling, and the time.
#[derive(Clone, Copy)]
struct Nee<'s> {
    lights: &'s Lights,
    hit: &'s Hit,
    bsdf: &'s Bsdf,
    mis: BsdfStrategy,
    time: f32,
}

impl<'s> Nee<'s> {
    fn new(lights: &'s Lights, hit: &'s Hit, bsdf: &'s Bsdf, mis: BsdfStrategy, time: f32) -> Self {
        Self {
            lights,
            hit,
            bsdf,
            mis,
            time,
        }
    }
}

/// A path tracer over a scene: the machinery shared by both integrators.
#[derive(Clone, Copy)]
pub struct Integrator<'a> {
    pub scene: &'a Scene,
    /// Maximum number of reflections along a path.
    pub max_depth: u32,
    /// Reflections before Russian roulette starts.
    pub rr_depth: u32,
    /// `ic`'s records carry the sky's dome (its constant radiance, seen directly by their
    /// rays): the primary hit's diffuse lobe then takes only the emitters and the sun from
    /// next-event estimation ([`Scene::lights_without_sky_dome`]). A sky seen through an
    /// opening is smooth, expensive to sample per pixel and what a cache is good at.
    pub sky_in_cache: bool,
    /// `ic`: the primary hit's light samples adapt to the spread of a pilot
    /// ([`Integrator::direct_adaptive`]); off, every pixel takes the same count.
    pub adaptive_light_samples: bool,
}

impl<'a> Integrator<'a> {
    /// An integrator with the given depth limits.
    pub fn new(scene: &'a Scene, max_depth: u32, rr_depth: u32) -> Self {
        Self {
            scene,
            max_depth,
            rr_depth,
            sky_in_cache: false,
            adaptive_light_samples: false,
        }
    }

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
        let bsdf = Bsdf::new(material, normal, wo, Lobes::ALL);
        let glossy = bsdf.lobes().glossy && glossy_samples > 0;
        let (time, n) = (ray.time, light_samples);
        // Both lobes also reach the lights by BSDF sampling below: the glossy lobe by paths,
        // the diffuse lobe by emission samples (light sampling alone has unbounded variance
        // on surfaces beside large emitters, such as the atrium's skylight well).
        if self.sky_in_cache {
            // The diffuse lobe without the dome (the records carry it), the glossy lobe with.
            let diffuse = Bsdf::new(material, normal, wo, Lobes::DIFFUSE);
            let direct_lights = &self.scene.lights_without_sky_dome;
            let mis = BsdfStrategy::PerLobe(Lobes::DIFFUSE);
            let nee = Nee::new(direct_lights, hit, &diffuse, mis, time);
            out.direct += self.primary_direct(nee, n, rng);
            out.direct += self.diffuse_emission(direct_lights, hit, &diffuse, time, n, rng);
            if bsdf.lobes().glossy {
                let specular = Bsdf::new(material, normal, wo, Lobes::GLOSSY);
                let mis = BsdfStrategy::PerLobe(if glossy { Lobes::GLOSSY } else { Lobes::NONE });
                out.direct += self.direct(Nee::new(lights, hit, &specular, mis, time), n, rng);
            }
        } else {
            let mis = BsdfStrategy::PerLobe(Lobes {
                diffuse: true,
                glossy,
            });
            out.direct += self.primary_direct(Nee::new(lights, hit, &bsdf, mis, time), n, rng);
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
                let start = PathStart::continuation(self.scene, hit, &s, ray.time, 1);
                sum += self.trace(start, rng).0;
            }
            out += sum.scaled(1.0 / glossy_samples as f32);
        }
        if let Some(e) = irradiance {
            out.indirect += bsdf.diffuse_albedo() * FRAC_1_PI * e;
        }
        out
    }

    /// The radiance leaving the hit of a record ray towards the record, without the hit's
    /// emission, with the secondary cache for its diffuse indirect light: NEE, the glossy
    /// lobe by one path (unless `diffuse_only`), and Kd/π · E₂.
    fn record_hit_cached(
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
        let bsdf = Bsdf::new(material, hit.shading_normal, -ray.direction, lobes);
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
            let start = PathStart::continuation(self.scene, hit, &s, ray.time, 2);
            radiance += self.trace(start, rng).0.total();
        }
        let albedo = bsdf.diffuse_albedo();
        if albedo != Vec3::ZERO {
            radiance += albedo * FRAC_1_PI * secondary_irradiance;
        }
        radiance
    }

    /// Follows a path; returns its radiance and its first hit (`None` if it escaped).
    fn trace(&self, start: PathStart, rng: &mut Pcg32) -> (Radiance, Option<Hit>) {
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
            let bsdf = Bsdf::new(
                self.scene.material(&hit),
                hit.shading_normal,
                -ray.direction,
                lobes,
            );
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
            if depth >= self.rr_depth {
                let survive = throughput.max_element().min(0.95);
                if survive <= 0.0 || rng.next_f32() >= survive {
                    break;
                }
                throughput /= survive;
            }
            bounce = Some(Bounce::at(&hit, &s));
            ray = self.scene.offset.spawn(&hit, s.direction, ray.time);
        }
        (out, first_hit)
    }

    /// Emitted radiance towards the ray at `hit`, MIS-weighted against sampling `lights` if
    /// the ray was a BSDF sample.
    fn emitted(&self, lights: &Lights, hit: &Hit, bounce: Option<Bounce>) -> Vec3 {
        let material = self.scene.material(hit);
        if !hit.front_face || hit.moving || !material.is_emissive() {
            return Vec3::ZERO;
        }
        let weight = bounce.map_or(1.0, |b| {
            let light_pdf = lights.triangle_pdf(hit.triangle, b.position, hit.position);
            power_heuristic(b.pdf, light_pdf)
        });
        material.emission * weight
    }

    /// Sky radiance along an escaped ray, MIS-weighted like [`emitted`](Self::emitted).
    fn escaped(&self, lights: &Lights, ray: &Ray, bounce: Option<Bounce>) -> Vec3 {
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
    /// (the rays stop at their first hit; everything further comes from the cache).
    fn diffuse_emission(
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
            let bounce = Some(Bounce::at(hit, &s));
            let ray = self.scene.offset.spawn(hit, s.direction, time);
            let emitted = match self.scene.intersect(&ray) {
                Some(light) => self.emitted(lights, &light, bounce),
                None => self.escaped(lights, &ray, bounce),
            };
            sum += s.weight * emitted;
        }
        sum / samples as f32
    }

    /// Next-event estimation at a primary hit: [`Self::direct_adaptive`] or [`Self::direct`],
    /// as [`Self::adaptive_light_samples`] says.
    fn primary_direct(&self, nee: Nee<'_>, samples: u32, rng: &mut Pcg32) -> Vec3 {
        if self.adaptive_light_samples {
            self.direct_adaptive(nee, samples, rng)
        } else {
            self.direct(nee, samples, rng)
        }
    }

    /// Next-event estimation with a sample count that follows the light's variance at the
    /// point, for an average of about `budget` samples.
    ///
    /// Budgets below [`ADAPTIVE_MIN_BUDGET`] take the fixed count. A pilot of
    /// n₁ = budget/4 samples gives the spread s = σ/μ of one sample's luminance.
    /// A lit wall under a large emitter has s ≈ 0.3, a penumbra or a point beside several
    /// emitters s ≈ 1–3, full shadow s = 0. The same low-discrepancy sequence then runs on to
    /// n = n₁ + ¾·budget · s/[`ADAPTIVE_SPREAD`] samples, clamped to
    /// \[n₁ + budget/8, 4·budget\], and the estimate is their mean. Strictly the count
    /// depends on the pilot's values, so the mean is not exactly unbiased; on the Cornell box
    /// its whole-image mean matches the fixed count's to 0.01 %.
    fn direct_adaptive(&self, nee: Nee<'_>, budget: u32, rng: &mut Pcg32) -> Vec3 {
        if budget < ADAPTIVE_MIN_BUDGET || nee.lights.is_empty() {
            return self.direct(nee, budget, rng);
        }
        let sequence = Kronecker::<4>::new(rng);
        let pilot = budget / 4;
        let (sum, square_sum) = self.light_samples(nee, &sequence, 0..pilot);
        let n1 = f64::from(pilot);
        let mean = f64::from(luminance(sum)) / n1;
        let spread = if mean > 0.0 {
            (square_sum / n1 - mean * mean).max(0.0).sqrt() / mean
        } else {
            0.0
        };
        let n = adaptive_sample_count(budget, spread as f32);
        let (rest, _) = self.light_samples(nee, &sequence, pilot..n);
        (sum + rest) / n as f32
    }

    /// Next-event estimation of `nee.lights` at `nee.hit` with `samples` light samples, for
    /// every lobe of `nee.bsdf`.
    ///
    /// The lobes that `mis` also samples by the BSDF are weighted by the power heuristic
    /// against that strategy's density; the others (e.g. the diffuse lobe of a record ray's
    /// hit, whose reflected light comes from a cache) get weight 1:
    /// L = Le · cos θ · (f_mis · w + f_rest) / p_light.
    fn direct(&self, nee: Nee<'_>, samples: u32, rng: &mut Pcg32) -> Vec3 {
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
    fn light_samples(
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
        } = nee;
        let offset = &self.scene.offset;
        let (mut sum, mut square_sum) = (Vec3::ZERO, 0.0f64);
        for i in range {
            let Some(ls) = lights.sample_with(hit.position, bsdf.normal(), sequence.point(i))
            else {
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

impl RecordCaster<'_> {
    /// What a record ray that leaves the scene at once sees: the sky's dome if the records
    /// carry it ([`Integrator::sky_in_cache`]), else nothing (the primary hit's direct light
    /// counts the sky).
    fn escaped(&self) -> SampleResult {
        let sky = self.integrator.scene.lights.sky();
        let dome = sky
            .filter(|_| self.integrator.sky_in_cache)
            .map(|s| s.radiance);
        SampleResult::escaped(dome.unwrap_or(Vec3::ZERO))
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
            if let Some(e2) = secondary.irradiance(&hit) {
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
        let start = PathStart {
            ray: Ray::new(origin, ray.direction, 0.0),
            depth: 1,
            throughput: Vec3::ONE,
            bounce: None,
            first_emission: false,
            first_lobes: if ray.diffuse_only {
                Lobes::DIFFUSE
            } else {
                Lobes::ALL
            },
            start_light_samples: self.light_samples.max(1),
        };
        match self.integrator.trace(start, &mut rng) {
            (_, None) => self.escaped(),
            (radiance, Some(hit)) => result(&hit, radiance.total()),
        }
    }
}
