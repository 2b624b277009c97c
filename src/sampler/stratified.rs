//! Stratified cosine-weighted hemisphere sampling with Ward–Heckbert gradients.
//!
//! The hemisphere above a point is split into M × N cells of equal projected solid angle
//! π/(MN) (Ward & Heckbert 1992): cell (j, k) spans sin²θ ∈ \[j/M, (j+1)/M) and
//! φ ∈ \[2πk/N, 2π(k+1)/N). One jittered ray per cell,
//!
//! θⱼ = asin √((j + ξ₁)/M),  φₖ = 2π(k + ξ₂)/N,
//!
//! samples the cosine-weighted hemisphere, so E = π/(MN) · Σ Lⱼₖ. From the same rays:
//!
//! * **rotational gradient** (Ward & Heckbert 1992): ∇r E = ∫ L(ω) (n × ω) dω, with L
//!   constant over each cell: ∇r E = Σⱼₖ Lⱼₖ · ∫ⱼ sin²θ dθ · 2 sin(π/N) · tₖ, where tₖ = n × uₖ
//!   is perpendicular to the column's centre azimuth uₖ. Ward & Heckbert approximate the
//!   band integral by tan θⱼ/(2M) at the band centre; the exact integral avoids their low
//!   bias in the band next to the horizon, where tan θ varies without bound;
//! * **translational gradient** (Ward & Heckbert 1992 in the form of Křivánek, Gautron et
//!   al. 2005, *Improved radiance gradient computation*): each cell wall moves as the point
//!   moves, by an angle inversely proportional to the distance of the nearer of the two cells
//!   it separates:
//!
//!   ```text
//!   ∇t E = Σₖ uₖ Σⱼ₌₁ 2 sin(π/N) sin θⱼ₋ cos² θⱼ₋ / min(rⱼₖ, rⱼ₋₁ₖ) · (Lⱼₖ − Lⱼ₋₁ₖ)
//!        + Σₖ vₖ₋ Σⱼ cos θⱼ (cos θⱼ₋ − cos θⱼ₊) / (sin θⱼ · min(rⱼₖ, rⱼₖ₋₁)) · (Lⱼₖ − Lⱼₖ₋₁)
//!   ```
//!
//!   θⱼ₋, θⱼ₊ the polar walls of cell j, uₖ the centre azimuth of column k, and vₖ₋ the
//!   tangent perpendicular to the wall between columns k − 1 and k (2 sin(π/N) is the exact
//!   azimuth integral of uₖ over the column, 2π/N in the original);
//! * the harmonic-mean distance N / Σ 1/rᵢ (escaped rays count 1/∞ = 0) and the minimum
//!   distance over rays more than [`StratifiedParams::grazing_angle`] above the tangent plane.
//!
//! [`HemisphereGrid`] is the reusable core: a renderer that batches its rays can generate the
//! directions, trace them its own way, fill in the results and ask the grid for the estimate.
//! [`StratifiedSampler`] drives the grid with a [`RayCaster`].

use glam::Vec3;

use super::HemisphereSampler;
use super::grid::{HemisphereGrid, check_cells};
use super::hessian::occlusion_derivatives;
use super::pool::SamplerPool;
use crate::error::ConfigError;
use crate::estimate::HemisphereEstimate;
use crate::geometry::vec3;

use crate::query::QueryPoint;
use crate::rng::{Pcg32, mix64, point_seed};

/// A ray the hemisphere sampler asks the renderer to trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleRay {
    /// The shading point, on the surface (see [`RayCaster`] for where the ray starts).
    pub origin: Vec3,
    /// Unit direction, in the hemisphere of `normal` and above the geometric surface
    /// (`direction · geometric_normal > 0`).
    pub direction: Vec3,
    /// Unit shading normal at the origin (the query's normal).
    pub normal: Vec3,
    /// Unit geometric normal at the origin, on the side of `normal` (equal to it when the
    /// query gave none): offset the ray's start along this one.
    pub geometric_normal: Vec3,
    /// A request to shade what the ray hits with its diffuse part only
    /// ([`StratifiedParams::diffuse_only`]). Honouring it makes records smoother (the class:
    /// glossy terms in indirect sampling make noisy estimates and wrong gradients) but
    /// **drops the specular and glossy indirect light**: a metal object turns black to
    /// hemisphere rays and the cache no longer estimates what your path tracer does.
    /// Ignoring it keeps the records an unbiased estimate of your path tracer's indirect
    /// light, at the price of noisier records near glossy surfaces.
    pub diffuse_only: bool,
    /// A per-ray seed for whatever random decisions the renderer makes (further bounces),
    /// so that a record is reproducible.
    pub seed: u64,
    /// Path depth of the ray's origin: the number of surface vertices from the eye up to and
    /// including the record's point ([`StratifiedParams::path_depth`], 1 for records at
    /// camera hits). Continue your path from here as your path tracer would after spawning
    /// a bounce ray at this depth, so that depth caps and roulette start where they would
    /// (docs/integration.md, "Bounce budget").
    pub depth: u32,
}

/// What a traced ray saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleResult {
    /// Incoming radiance along the ray (RGB).
    pub radiance: Vec3,
    /// Distance to the hit, `f32::INFINITY` if the ray escaped.
    pub distance: f32,
    /// The ray hit the back of a surface: `direction · n_g > 0` for the hit surface's
    /// **geometric** (face) normal n_g as your mesh orients it (its outside), not the
    /// shading normal. Close to the origin, that means the shading point lies just behind
    /// that surface, as at a concave edge whose rounding put the point inside the
    /// neighbouring wall, and the sampler moves the point towards that surface (see
    /// [`StratifiedParams::contact_pixels`]). The flag is used for nothing else: the
    /// radiance of a back-face hit counts like any other, so return what your path tracer
    /// would (0 inside a closed solid, a two-sided material's radiance for a thin sheet).
    /// Surfaces without an outside (two-sided sheets) may always report front faces.
    pub back_face: bool,
}

impl SampleResult {
    /// A ray that hit the front of a surface at `distance`.
    #[must_use]
    pub fn hit(distance: f32, radiance: impl Into<[f32; 3]>) -> Self {
        Self {
            radiance: vec3(radiance),
            distance,
            back_face: false,
        }
    }

    /// A ray that hit the back of a surface at `distance`.
    #[must_use]
    pub fn hit_back_face(distance: f32, radiance: impl Into<[f32; 3]>) -> Self {
        Self {
            back_face: true,
            ..Self::hit(distance, radiance)
        }
    }

    /// A ray that left the scene, seeing `radiance`: the environment's radiance in the ray's
    /// direction if your path tracer reaches the environment by bouncing, 0 only if your
    /// direct lighting already samples it as a light (and the hemisphere ray's emission is
    /// excluded, as for any light).
    #[must_use]
    pub fn escaped(radiance: impl Into<[f32; 3]>) -> Self {
        Self::hit(f32::INFINITY, radiance)
    }
}

/// The renderer's side of hemisphere sampling: trace one ray.
///
/// # Contract
/// * **Start** the ray a small distance off the surface along
///   [`SampleRay::geometric_normal`] (never along the shading normal: at a concave edge or on
///   a curved mesh that can put the start inside the neighbouring surface), and report every
///   hit beyond that start, however close: a record at a concave edge must see the wall
///   beside it, at distance ≈ 0, not slip under it.
/// * **Radiance**: what arrives along the ray from the surface it hits, *without* emitted
///   light the renderer already counts as direct lighting at the shading point, computed as
///   the renderer's path tracer would continue a path from vertex
///   [`SampleRay::depth`]` + 1` (Russian roulette, not a throughput cut-off, ends it without
///   bias). A ray that escapes sees the environment: return its radiance with
///   [`SampleResult::escaped`], unless direct lighting already samples it.
/// * **Back faces**: report a hit on the side the surface's geometric normal points away
///   from as such ([`SampleResult::back_face`]).
/// * **Distance**: to the hit, `f32::INFINITY` for a ray that leaves the scene. Distances
///   are what the record's radius is made of; a ray that hits at distance 0 makes a record
///   of the minimum radius. The sampler treats hits closer than its contact distance as a
///   sign that the shading point sits on another surface (a concave edge or a crack) and
///   samples again from a point moved off it (see [`StratifiedParams::contact_distance`]).
/// * A NaN or infinite radiance channel, or a NaN distance, drops the ray (see
///   [`HemisphereGrid::estimate`]); if every ray is dropped
///   the cache refuses the estimate (`EstimateError::NoValidRays`).
///
/// Implemented for closures `Fn(&SampleRay) -> SampleResult`; a renderer whose scene type
/// implements it can hand the sampler a closure `|ray| scene.trace(ray)` to lend it by
/// reference. A renderer whose tracing function returns a colour wraps it in a
/// [`TraceColour`](super::TraceColour). docs/integration.md walks through both.
pub trait RayCaster {
    /// Traces `ray` and reports its radiance and hit distance.
    fn trace(&self, ray: &SampleRay) -> SampleResult;
}

impl<F: Fn(&SampleRay) -> SampleResult> RayCaster for F {
    fn trace(&self, ray: &SampleRay) -> SampleResult {
        self(ray)
    }
}

/// Parameters of the stratified sampler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StratifiedParams {
    /// M, the number of polar bands. Default 16.
    pub polar_cells: u32,
    /// N, the number of azimuthal columns. Default 50 ≈ π·M, which makes the cells roughly
    /// square (Ward & Heckbert 1992). 800 rays a record sits between Mitsuba's 14×28–14×42
    /// and pbrt-v2's 4096; see docs/tuning.md.
    pub azimuthal_cells: u32,
    /// Seed of the jitter; with the point's position and normal it fixes every ray.
    pub seed: u64,
    /// Ask the renderer to shade indirect hits diffusely ([`SampleRay::diffuse_only`]): a
    /// request the caster may honour (smoother records, but the specular and glossy
    /// indirect light is lost) or ignore (unbiased against your path tracer). Default off:
    /// out of the box the records estimate what a path tracer does; the class's shortcut
    /// is an opt-in.
    pub diffuse_only: bool,
    /// The path depth of the records' points, handed to every ray as [`SampleRay::depth`]:
    /// 1 (the default) for records at camera hits. Records are shared by every query, so
    /// one depth serves them all; see docs/integration.md, "Bounce budget".
    pub path_depth: u32,
    /// Rays less than this angle above the tangent plane do not count for the minimum
    /// distance (they hit the surface's own neighbourhood). Default 10° (as Mitsuba).
    pub grazing_angle: f32,
    /// Also compute the occlusion-aware translational gradient and the irradiance Hessian
    /// from the hit points (`super::hessian`), as Hessian-based error control needs. The
    /// estimate's translational gradient is then the occlusion-aware one. Default off (it
    /// costs about as much as the Ward–Heckbert sums again, but no rays).
    pub hessian: bool,
    /// Hits closer than this many projected pixels mark a shading point that lies on another
    /// surface: a concave edge, a crack, a T-junction. Such a point's rays can start inside
    /// or slip under the neighbouring surface and see light that is not there (a bright,
    /// zero-radius outlier). The sampler then traces the hemisphere again from the point
    /// moved ten times this distance along the tangent plane away from the close hits — half
    /// a pixel at the default 0.05, inside the pixel the sample stands for — and reports
    /// [`HemisphereEstimate::contact_resampled`]. The moved hemisphere is kept only if its
    /// closest hit is farther than the first one's (a point in a thin gap, whose closest hit
    /// lies along the normal, keeps its own). Used for queries with a pixel size; 0
    /// disables it.
    pub contact_pixels: f32,
    /// The same threshold in world units, for queries without a pixel size. Default 0 (off:
    /// the sampler knows no length scale of the scene).
    pub contact_distance: f32,
}

impl StratifiedParams {
    /// The most cells (rays) a hemisphere may have: 2²⁰, far beyond any useful record
    /// (pbrt-v2 uses 4096) and still a grid of 40 MiB.
    pub const MAX_CELLS: u32 = super::grid::MAX_CELLS;

    /// Checks the parameters: M ≥ 1, N ≥ 1, M·N ≤ [`Self::MAX_CELLS`], and a grazing angle
    /// in \[0, π/2\].
    ///
    /// # Errors
    /// [`ConfigError::InvalidSampler`] naming the parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_cells(self.polar_cells, self.azimuthal_cells)?;
        let g = self.grazing_angle;
        if !(0.0..=std::f32::consts::FRAC_PI_2).contains(&g) {
            return Err(ConfigError::InvalidSampler(
                "grazing angle must be in [0, π/2] radians",
            ));
        }
        Ok(())
    }
}

impl Default for StratifiedParams {
    fn default() -> Self {
        Self {
            polar_cells: 16,
            azimuthal_cells: 50,
            seed: 0,
            diffuse_only: false,
            path_depth: 1,
            grazing_angle: 10.0_f32.to_radians(),
            hessian: false,
            contact_pixels: 0.05,
            contact_distance: 0.0,
        }
    }
}

/// A [`HemisphereSampler`] that traces one jittered ray per cell with a [`RayCaster`].
///
/// Keep one per thread (it owns its grid). The jitter comes from `Pcg32` seeded by
/// `params.seed` and the point, so the same point always gives the same record.
///
/// ```
/// use irradiance_cache::sampler::{RayCaster, SampleRay, SampleResult, StratifiedParams, StratifiedSampler};
/// use irradiance_cache::{HemisphereSampler, QueryPoint, glam::Vec3};
///
/// // A uniform white sky and nothing else: E = π.
/// let sky = |_: &SampleRay| SampleResult::escaped(Vec3::ONE);
/// let mut sampler = StratifiedSampler::new(sky, StratifiedParams::default())?;
/// let e = sampler.sample(&QueryPoint::new(Vec3::ZERO, Vec3::Z));
/// assert!((e.irradiance - Vec3::splat(std::f32::consts::PI)).abs().max_element() < 1e-4);
/// assert_eq!(e.harmonic_mean_distance, f32::INFINITY);
/// # Ok::<(), irradiance_cache::ConfigError>(())
/// ```
#[derive(Clone, Debug)]
pub struct StratifiedSampler<C> {
    caster: C,
    params: StratifiedParams,
    grid: HemisphereGrid,
}

impl<C: RayCaster> StratifiedSampler<C> {
    /// A sampler tracing with `caster`.
    ///
    /// # Errors
    /// [`ConfigError::InvalidSampler`] for parameters [`StratifiedParams::validate`] refuses.
    pub fn new(caster: C, params: StratifiedParams) -> Result<Self, ConfigError> {
        params.validate()?;
        Ok(Self {
            caster,
            grid: HemisphereGrid::new(params.polar_cells, params.azimuthal_cells)?,
            params,
        })
    }

    /// A [`SamplerPool`] of these samplers, one per thread, each tracing with a clone of
    /// `caster`: share it among the render threads and pass `&pool` to
    /// [`get_or_insert_with_shared`](crate::IrradianceCache::get_or_insert_with_shared).
    ///
    /// # Errors
    /// [`ConfigError::InvalidSampler`] for parameters [`StratifiedParams::validate`] refuses
    /// (checked once here, so building a thread's sampler later cannot fail).
    pub fn per_thread(
        caster: C,
        params: StratifiedParams,
    ) -> Result<SamplerPool<Self, impl Fn() -> Self>, ConfigError>
    where
        C: Clone,
    {
        Self::new(caster.clone(), params)?;
        Ok(SamplerPool::new(move || {
            Self::new(caster.clone(), params).expect("parameters validated by per_thread")
        }))
    }

    /// The parameters.
    pub fn params(&self) -> &StratifiedParams {
        &self.params
    }

    /// The grid of the last sample (directions, radiance and distances per cell).
    pub fn grid(&self) -> &HemisphereGrid {
        &self.grid
    }

    /// The ray caster.
    pub fn caster(&self) -> &C {
        &self.caster
    }
}

impl<C: RayCaster> StratifiedSampler<C> {
    /// The contact threshold for `point` ([`StratifiedParams::contact_pixels`]), if any.
    fn contact_threshold(&self, point: &QueryPoint) -> Option<f32> {
        let threshold = match point.projected_pixel_size {
            Some(size) => self.params.contact_pixels * size,
            None => self.params.contact_distance,
        };
        (threshold > 0.0 && threshold.is_finite()).then_some(threshold)
    }

    /// Jitters the grid for `point` and traces every cell above the surface from `origin`.
    fn trace_grid(&mut self, point: &QueryPoint, origin: Vec3, seed: u64) {
        let mut rng = Pcg32::new(seed, 0x5eed);
        self.grid.jitter(point, &mut rng);
        self.grid.origin = origin;
        let caster = &self.caster;
        let diffuse_only = self.params.diffuse_only;
        let geometric_normal = point.geometric_or_shading_normal();
        for (i, cell) in self.grid.cells.iter_mut().enumerate() {
            if cell.below_surface {
                continue;
            }
            let ray = SampleRay {
                origin,
                direction: cell.direction,
                normal: point.normal,
                geometric_normal,
                diffuse_only,
                seed: mix64(seed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)),
                depth: self.params.path_depth,
            };
            let result = caster.trace(&ray);
            cell.radiance = result.radiance;
            cell.distance = result.distance;
            cell.back_face = result.back_face;
        }
    }
}

impl<C: RayCaster> HemisphereSampler for StratifiedSampler<C> {
    fn sample(&mut self, point: &QueryPoint) -> HemisphereEstimate {
        let seed = point_seed(self.params.seed, point.position, point.normal);
        self.trace_grid(point, point.position, seed);
        // A point on another surface (concave edge, crack): sample again from beside it.
        let moved = self.contact_threshold(point).and_then(|contact| {
            let away = self.grid.away_from_contacts(contact)?;
            Some(point.position + away * (10.0 * contact))
        });
        if let Some(origin) = moved {
            // Keep the moved hemisphere only if it left the contact: its closest hit farther
            // than the first one's. In a thin gap (a panel just under a ceiling) the closest
            // hit lies along the normal and any move goes deeper in, towards a black record.
            let first = self.grid.clone();
            let closest =
                |g: &HemisphereGrid| g.closest_hit().map_or(f32::INFINITY, |c| c.distance);
            self.trace_grid(point, origin, seed);
            if !(closest(&self.grid) > closest(&first)) {
                self.grid = first;
            }
        }
        let mut estimate = self.grid.estimate(self.params.grazing_angle);
        estimate.contact_resampled = moved.is_some();
        if self.params.hessian {
            let derivatives = occlusion_derivatives(&self.grid);
            estimate.translational_gradient = derivatives.translational_gradient;
            estimate.hessian = Some(derivatives.hessian);
        }
        estimate
    }
}
