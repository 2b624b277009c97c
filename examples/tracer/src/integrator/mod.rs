//! The two integrators, `path` and `ic`, and the ray caster that builds cache records.
//!
//! One file per part, all on the shared [`Integrator`]: `path.rs` ([`Integrator::path`] and
//! the path walk), `cached.rs` ([`Integrator::irradiance_cached`], `ic` at a primary hit),
//! `direct.rs` (next-event estimation and its MIS weights), `adaptive.rs` (adaptive light
//! samples), `record.rs` ([`RecordCaster`], the library's [`RayCaster`] for record rays) and
//! `secondary.rs` ([`SecondaryCache`] for the hits of record rays).
//!
//! # Path tracing with next-event estimation
//! At every vertex, direct light is estimated by sampling a light (a shadow ray), and the
//! path continues along a BSDF sample. Emitters hit by a BSDF sample are weighted against
//! the light sampler with the power heuristic (Veach 1997), so both strategies combine
//! without double counting. Russian roulette starts after [`Integrator::rr_depth`] bounces
//! with survival probability min(max throughput, 0.95).
//!
//! Glass ([`crate::dielectric`]) is a delta lobe: at a glass vertex the walk takes no light
//! sample and picks reflection or refraction by the Fresnel reflectance (weight 1), and the
//! emitter or sky it reaches next counts in full (light sampling cannot find that path, so
//! there is nothing to weigh it against). Rays restricted to some lobes (a record ray with
//! `diffuse_only`) pass through glass all the same: the restriction is on the lobes of the
//! surface they shade, and glass shades nothing.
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
//! At a glass hit `ic` queries no cache (glass has no diffuse lobe) and continues the camera
//! path through it. With [`Integrator::sky_in_cache`] the records carry the sky's dome instead: their rays
//! that escape see it, and the primary hit's diffuse lobe samples only the emitters and the
//! sun.
//!
//! [`RayCaster`]: irradiance_cache::RayCaster

mod adaptive;
mod cached;
mod direct;
mod path;
mod record;
mod secondary;

use std::ops::AddAssign;

use irradiance_cache::glam::Vec3;

use crate::material::{BsdfSample, Lobes};
use crate::ray::{Hit, Ray};
use crate::scene::Scene;

pub use adaptive::{ADAPTIVE_MIN_BUDGET, ADAPTIVE_SPREAD, adaptive_sample_count};
pub use record::RecordCaster;
pub use secondary::SecondaryCache;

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
    /// Whether that vertex's light samples were selected per receiver ([`direct::Nee`]).
    per_receiver: bool,
}

impl Bounce {
    /// The BSDF sample `s` drawn at `hit`, whose light samples were selected per receiver
    /// if `per_receiver`.
    fn at(hit: &Hit, s: &BsdfSample, per_receiver: bool) -> Self {
        Bounce {
            pdf: s.pdf,
            position: hit.position,
            normal: hit.shading_normal,
            per_receiver,
        }
    }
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
    /// A hemisphere ray `ray` from a record's (or a query's) point, shading its first hit
    /// with `lobes` and `light_samples` light samples, without that hit's emission (the
    /// point's direct light counts it).
    fn hemisphere(ray: Ray, lobes: Lobes, light_samples: u32) -> Self {
        PathStart {
            ray,
            depth: 1,
            throughput: Vec3::ONE,
            bounce: None,
            first_emission: false,
            first_lobes: lobes,
            start_light_samples: light_samples,
        }
    }

    /// A path continuing from `hit` along a BSDF sample `s`, its first hit vertex `depth`;
    /// `per_receiver`: how the light samples at `hit` were selected ([`direct::Nee`]).
    fn continuation(
        scene: &Scene,
        hit: &Hit,
        s: &BsdfSample,
        time: f32,
        depth: u32,
        per_receiver: bool,
    ) -> Self {
        PathStart {
            ray: scene.offset.spawn(hit, s.direction, time),
            depth,
            throughput: s.weight,
            bounce: Some(Bounce::at(hit, s, per_receiver)),
            first_emission: true,
            first_lobes: Lobes::ALL,
            start_light_samples: 1,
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
    /// (`Integrator::direct_adaptive`); off, every pixel takes the same count.
    pub adaptive_light_samples: bool,
}

impl<'a> Integrator<'a> {
    /// What a hemisphere ray that leaves the scene at once brings a record: the sky's dome
    /// if the records carry it ([`Integrator::sky_in_cache`]), else nothing (the primary
    /// hit's direct light counts the sky).
    pub fn record_dome(&self) -> Vec3 {
        let sky = self.scene.lights.sky();
        sky.filter(|_| self.sky_in_cache)
            .map_or(Vec3::ZERO, |s| s.radiance)
    }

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
}
