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

use std::f32::consts::{PI, TAU};
use std::f64::consts::PI as PI_F64;

use glam::{DVec3, Vec2, Vec3};

use super::rng::{Pcg32, mix64, point_seed};
use super::{HemisphereEstimate, HemisphereSampler};
use crate::error::ConfigError;
use crate::geometry::tangent_frame;
use crate::query::QueryPoint;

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
    /// Shade what the ray hits as diffuse only (the class: glossy terms in indirect
    /// sampling make noisy estimates and wrong gradients). The renderer should honour it.
    pub diffuse_only: bool,
    /// A per-ray seed for whatever random decisions the renderer makes (further bounces),
    /// so that a record is reproducible.
    pub seed: u64,
}

/// What a traced ray saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleResult {
    /// Incoming radiance along the ray (RGB).
    pub radiance: Vec3,
    /// Distance to the hit, `f32::INFINITY` if the ray escaped.
    pub distance: f32,
    /// The ray hit the back of a surface (the side its normal points away from). Close to
    /// the origin, that means the shading point lies just behind that surface, as at a
    /// concave edge whose rounding put the point inside the neighbouring wall.
    pub back_face: bool,
}

impl SampleResult {
    /// A ray that hit the front of a surface at `distance`.
    pub fn hit(distance: f32, radiance: Vec3) -> Self {
        Self {
            radiance,
            distance,
            back_face: false,
        }
    }

    /// A ray that hit the back of a surface at `distance`.
    pub fn hit_back_face(distance: f32, radiance: Vec3) -> Self {
        Self {
            back_face: true,
            ..Self::hit(distance, radiance)
        }
    }

    /// A ray that left the scene, seeing `radiance` (the environment).
    pub fn escaped(radiance: Vec3) -> Self {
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
///   light the renderer already counts as direct lighting at the shading point.
/// * **Distance**: to the hit, `f32::INFINITY` for a ray that leaves the scene. Distances
///   are what the record's radius is made of; a ray that hits at distance 0 makes a record
///   of the minimum radius. The sampler treats hits closer than its contact distance as a
///   sign that the shading point sits on another surface (a concave edge or a crack) and
///   samples again from a point moved off it (see [`StratifiedParams::contact_distance`]).
///
/// Implemented for closures `Fn(&SampleRay) -> SampleResult`; a renderer whose scene type
/// implements it can hand the sampler a closure `|ray| scene.trace(ray)` to lend it by
/// reference.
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
    /// Ask the renderer to shade indirect hits diffusely ([`SampleRay::diffuse_only`]).
    /// Default on.
    pub diffuse_only: bool,
    /// Rays less than this angle above the tangent plane do not count for the minimum
    /// distance (they hit the surface's own neighbourhood). Default 10° (as Mitsuba).
    pub grazing_angle: f32,
    /// Also compute the occlusion-aware translational gradient and the irradiance Hessian
    /// from the hit points ([`super::hessian`]), as Hessian-based error control needs. The
    /// estimate's translational gradient is then the occlusion-aware one. Default off (it
    /// costs about as much as the Ward–Heckbert sums again, but no rays).
    pub hessian: bool,
    /// Hits closer than this many projected pixels mark a shading point that lies on another
    /// surface: a concave edge, a crack, a T-junction. Such a point's rays can start inside
    /// or slip under the neighbouring surface and see light that is not there (a bright,
    /// zero-radius outlier). The sampler then traces the hemisphere again from the point
    /// moved ten times this distance along the tangent plane away from the close hits — half
    /// a pixel at the default 0.05, inside the pixel the sample stands for — and reports
    /// [`HemisphereEstimate::contact_resampled`]. Used for queries with a pixel size; 0
    /// disables it.
    pub contact_pixels: f32,
    /// The same threshold in world units, for queries without a pixel size. Default 0 (off:
    /// the sampler knows no length scale of the scene).
    pub contact_distance: f32,
}

impl StratifiedParams {
    /// The most cells (rays) a hemisphere may have: 2²⁰, far beyond any useful record
    /// (pbrt-v2 uses 4096) and still a grid of 40 MiB.
    pub const MAX_CELLS: u32 = 1 << 20;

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

fn check_cells(polar: u32, azimuthal: u32) -> Result<(), ConfigError> {
    if polar == 0 || azimuthal == 0 {
        return Err(ConfigError::InvalidSampler(
            "polar and azimuthal cell counts must be at least 1",
        ));
    }
    if u64::from(polar) * u64::from(azimuthal) > u64::from(StratifiedParams::MAX_CELLS) {
        return Err(ConfigError::InvalidSampler(
            "polar × azimuthal cells must be at most StratifiedParams::MAX_CELLS",
        ));
    }
    Ok(())
}

impl Default for StratifiedParams {
    fn default() -> Self {
        Self {
            polar_cells: 16,
            azimuthal_cells: 50,
            seed: 0,
            diffuse_only: true,
            grazing_angle: 10.0_f32.to_radians(),
            hessian: false,
            contact_pixels: 0.05,
            contact_distance: 0.0,
        }
    }
}

/// One cell of a [`HemisphereGrid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemisphereCell {
    /// The jittered world-space direction of the cell's ray.
    pub direction: Vec3,
    /// Cosine of the direction's angle to the normal.
    pub cos_theta: f32,
    /// The direction points below the geometric surface (shading normals only): no ray is
    /// traced, the cell carries no light and no distance, and its walls no gradient.
    pub below_surface: bool,
    /// Incoming radiance (set by whoever traces the ray).
    pub radiance: Vec3,
    /// Hit distance, `f32::INFINITY` for an escaped ray.
    pub distance: f32,
    /// The ray hit the back of a surface ([`SampleResult::back_face`]).
    pub back_face: bool,
}

/// Per-band constants of the grid (sin θ, cos θ at the walls and the centre).
#[derive(Clone, Copy, Debug)]
struct Band {
    /// sin θⱼ₋, cos θⱼ₋ of the band's upper wall (sin² = j/M).
    sin_wall: f32,
    cos_wall: f32,
    /// cos θⱼ₊ of the lower wall (sin² = (j+1)/M).
    cos_next_wall: f32,
    /// sin θⱼ, cos θⱼ of the band centre (sin² = (j+½)/M).
    sin_center: f32,
    cos_center: f32,
    /// ∫ sin²θ dθ over the band: the polar part of the rotational gradient's cell integral.
    rotational_weight: f32,
}

/// Per-column constants, in the local frame (x, y tangent coordinates).
#[derive(Clone, Copy, Debug)]
struct Column {
    /// uₖ: the column's centre azimuth.
    center: Vec2,
    /// tₖ = n × uₖ: perpendicular to the centre azimuth.
    center_perp: Vec2,
    /// vₖ₋: perpendicular to the wall between columns k − 1 and k.
    wall_perp: Vec2,
}

/// An M × N stratified hemisphere: directions, results, and the estimate computed from them.
#[derive(Clone, Debug)]
pub struct HemisphereGrid {
    polar: u32,
    azimuthal: u32,
    bands: Vec<Band>,
    columns: Vec<Column>,
    origin: Vec3,
    normal: Vec3,
    /// The geometric normal of the last jitter (the shading normal where none was given).
    geometric_normal: Vec3,
    tangent: Vec3,
    bitangent: Vec3,
    cells: Vec<HemisphereCell>,
}

impl HemisphereGrid {
    /// A grid of `polar` × `azimuthal` cells (gradients need at least 2 × 3).
    ///
    /// # Errors
    /// [`ConfigError::InvalidSampler`] for a zero count or more than
    /// [`StratifiedParams::MAX_CELLS`] cells.
    pub fn new(polar: u32, azimuthal: u32) -> Result<Self, ConfigError> {
        check_cells(polar, azimuthal)?;
        let (m, n) = (polar, azimuthal);
        let mf = m as f32;
        let bands = (0..m)
            .map(|j| {
                let j = j as f32;
                let sin2_center = (j + 0.5) / mf;
                // ∫ sin²θ dθ = θ/2 − sin 2θ / 4, between the band's walls.
                let antiderivative = |sin2: f32| {
                    let theta = sin2.min(1.0).sqrt().asin();
                    0.5 * theta - 0.25 * (2.0 * theta).sin()
                };
                Band {
                    sin_wall: (j / mf).sqrt(),
                    cos_wall: (1.0 - j / mf).sqrt(),
                    cos_next_wall: (1.0 - (j + 1.0) / mf).max(0.0).sqrt(),
                    sin_center: sin2_center.sqrt(),
                    cos_center: (1.0 - sin2_center).sqrt(),
                    rotational_weight: antiderivative((j + 1.0) / mf) - antiderivative(j / mf),
                }
            })
            .collect();
        let columns = (0..n)
            .map(|k| {
                let (sin_c, cos_c) = (TAU * (k as f32 + 0.5) / n as f32).sin_cos();
                let (sin_w, cos_w) = (TAU * k as f32 / n as f32).sin_cos();
                Column {
                    center: Vec2::new(cos_c, sin_c),
                    center_perp: Vec2::new(-sin_c, cos_c),
                    wall_perp: Vec2::new(-sin_w, cos_w),
                }
            })
            .collect();
        let empty = HemisphereCell {
            direction: Vec3::Z,
            cos_theta: 1.0,
            below_surface: false,
            radiance: Vec3::ZERO,
            distance: f32::INFINITY,
            back_face: false,
        };
        Ok(Self {
            polar: m,
            azimuthal: n,
            bands,
            columns,
            origin: Vec3::ZERO,
            normal: Vec3::Z,
            geometric_normal: Vec3::Z,
            tangent: Vec3::X,
            bitangent: Vec3::Y,
            cells: vec![empty; (m * n) as usize],
        })
    }

    /// M, the number of polar bands.
    pub fn polar_cells(&self) -> u32 {
        self.polar
    }

    /// N, the number of azimuthal columns.
    pub fn azimuthal_cells(&self) -> u32 {
        self.azimuthal
    }

    /// The cells, row-major: cell (j, k) at `j * N + k`.
    pub fn cells(&self) -> &[HemisphereCell] {
        &self.cells
    }

    /// The cells, to fill in radiance and distance after tracing.
    pub fn cells_mut(&mut self) -> &mut [HemisphereCell] {
        &mut self.cells
    }

    /// The point the grid was last jittered at.
    pub fn origin(&self) -> Vec3 {
        self.origin
    }

    /// The local frame `(tangent, bitangent, normal)` of the last jitter.
    pub fn frame(&self) -> (Vec3, Vec3, Vec3) {
        (self.tangent, self.bitangent, self.normal)
    }

    /// World-space hit point of cell (j, k), `None` for an escaped ray or a cell outside the
    /// grid.
    pub fn hit_point(&self, j: u32, k: u32) -> Option<Vec3> {
        if j >= self.polar || k >= self.azimuthal {
            return None;
        }
        let cell = &self.cells[(j * self.azimuthal + k) as usize];
        cell.distance
            .is_finite()
            .then(|| self.origin + cell.direction * cell.distance)
    }

    /// Sets one jittered direction per cell above `point` and resets the results (radiance
    /// 0, escaped). Cells whose direction is not above the point's geometric normal are
    /// marked [`below_surface`](HemisphereCell::below_surface).
    pub fn jitter(&mut self, point: &QueryPoint, rng: &mut Pcg32) {
        let geometric_normal = point.surface_normal();
        let (tangent, bitangent) = tangent_frame(point.normal);
        self.origin = point.position;
        self.normal = point.normal;
        self.geometric_normal = geometric_normal;
        self.tangent = tangent;
        self.bitangent = bitangent;
        let (m, n) = (self.polar as f32, self.azimuthal as f32);
        for j in 0..self.polar {
            for k in 0..self.azimuthal {
                let sin2 = (j as f32 + rng.next_f32()) / m;
                let cos_theta = (1.0 - sin2).max(0.0).sqrt();
                let sin_theta = sin2.sqrt();
                let (sin_phi, cos_phi) = (TAU * (k as f32 + rng.next_f32()) / n).sin_cos();
                let direction = (tangent * (sin_theta * cos_phi)
                    + bitangent * (sin_theta * sin_phi)
                    + point.normal * cos_theta)
                    .normalize();
                self.cells[(j * self.azimuthal + k) as usize] = HemisphereCell {
                    direction,
                    cos_theta,
                    below_surface: direction.dot(geometric_normal) <= 0.0,
                    radiance: Vec3::ZERO,
                    distance: f32::INFINITY,
                    back_face: false,
                };
            }
        }
    }

    /// The unit tangent direction that moves the point off the surface its rays touch: away
    /// from the closest hit if it is a front face closer than `contact`, towards it if it is a
    /// back face (the point is behind that surface). `None` without such a hit, or if it lies
    /// straight along the normal. The tangent plane is the geometric one: with a shading
    /// normal leaning towards the wall (normals averaged across a concave edge) a move in the
    /// shading plane would sink the point into the floor.
    ///
    /// The closest hit, not an average: beside a wall, the rays that touch it run almost
    /// parallel to it, their azimuths spread over a half-circle and a mean mostly cancels;
    /// the closest one leaves the wall most steeply.
    pub fn away_from_contacts(&self, contact: f32) -> Option<Vec3> {
        // NaN distances are sanitised to escaped in `estimate`; `total_cmp` puts them last.
        let closest = self
            .cells
            .iter()
            .filter(|c| !c.below_surface && !c.distance.is_nan())
            .min_by(|a, b| a.distance.total_cmp(&b.distance))?;
        if closest.distance >= contact {
            return None;
        }
        let (d, n) = (closest.direction, self.geometric_normal);
        let tangential = (d - n * d.dot(n)).try_normalize()?;
        Some(if closest.back_face {
            tangential
        } else {
            -tangential
        })
    }

    fn to_world(&self, v: Vec2) -> Vec3 {
        self.tangent * v.x + self.bitangent * v.y
    }

    /// The estimate from the filled-in cells (formulas in the module docs).
    ///
    /// Cells [`below_surface`](HemisphereCell::below_surface) count as black, take no part
    /// in the distances, and their walls add no translational term: the geometric horizon
    /// moves with the point, so light does not enter or leave through it.
    ///
    /// # Sanitisation
    /// A radiance channel that is negative, NaN or infinite counts as 0; a NaN distance
    /// counts as escaped and a negative one as 0 (both are counted in
    /// [`HemisphereEstimate::invalid_samples`]). Walls at distance 0 contribute no gradient
    /// term (the harmonic mean is then 0 and the record gets the minimum radius). A gradient
    /// that still overflows is reported as zero.
    pub fn estimate(&self, grazing_angle: f32) -> HemisphereEstimate {
        let (m, n) = (self.polar as usize, self.azimuthal as usize);
        let mut invalid = 0_u32;
        let mut radiance = Vec::with_capacity(self.cells.len());
        let mut distance = Vec::with_capacity(self.cells.len());
        for cell in &self.cells {
            if cell.below_surface {
                radiance.push(Vec3::ZERO);
                distance.push(f32::INFINITY);
                continue;
            }
            let l = cell.radiance;
            let clean = Vec3::select(l.cmpge(Vec3::ZERO) & l.is_finite_mask(), l, Vec3::ZERO);
            let d = if cell.distance.is_nan() {
                f32::INFINITY
            } else {
                cell.distance.max(0.0)
            };
            invalid += u32::from(clean != l || d != cell.distance);
            radiance.push(clean);
            distance.push(d);
        }

        let cell_weight = PI_F64 / (m * n) as f64;
        // ∫ over a column of the azimuth vector: 2 sin(π/N) times its centre direction.
        let column_chord = 2.0 * (PI / n as f32).sin();
        let mut sum = DVec3::ZERO;
        let mut inverse_distances = 0.0_f32;
        let mut traced = 0_u32;
        let open = |i: usize| !self.cells[i].below_surface;
        let mut minimum = f32::INFINITY;
        let min_cos = grazing_angle.clamp(0.0, PI / 2.0).sin();
        let mut rotational = [Vec3::ZERO; 3];
        let mut translational = [Vec3::ZERO; 3];
        let add = |g: &mut [Vec3; 3], dl: Vec3, dir: Vec3| {
            g[0] += dir * dl.x;
            g[1] += dir * dl.y;
            g[2] += dir * dl.z;
        };

        for (k, column) in self.columns.iter().enumerate() {
            let center_perp = self.to_world(column.center_perp);
            let center = self.to_world(column.center);
            let wall_perp = self.to_world(column.wall_perp);
            let previous = (k + n - 1) % n;
            let mut rotational_column = Vec3::ZERO;
            let mut polar_column = Vec3::ZERO;
            let mut azimuthal_column = Vec3::ZERO;
            for (j, band) in self.bands.iter().enumerate() {
                let i = j * n + k;
                let (l, r) = (radiance[i], distance[i]);
                sum += l.as_dvec3();
                rotational_column += l * band.rotational_weight;
                if !open(i) {
                    continue;
                }
                traced += 1;
                inverse_distances += 1.0 / r;
                if self.cells[i].cos_theta > min_cos {
                    minimum = minimum.min(r);
                }
                // Polar wall between bands j − 1 and j (none above band 0: sin θ₀₋ = 0).
                if j > 0 && open(i - n) {
                    let above = i - n;
                    let wall = r.min(distance[above]);
                    if wall > 0.0 && wall.is_finite() {
                        let factor =
                            TAU / n as f32 * band.sin_wall * band.cos_wall * band.cos_wall / wall;
                        polar_column += (l - radiance[above]) * factor;
                    }
                }
                // Azimuthal wall between columns k − 1 and k.
                if n > 1 && open(j * n + previous) {
                    let beside = j * n + previous;
                    let wall = r.min(distance[beside]);
                    if wall > 0.0 && wall.is_finite() {
                        let factor = band.cos_center * (band.cos_wall - band.cos_next_wall)
                            / (band.sin_center * wall);
                        azimuthal_column += (l - radiance[beside]) * factor;
                    }
                }
            }
            add(
                &mut rotational,
                rotational_column * column_chord,
                center_perp,
            );
            add(&mut translational, polar_column, center);
            add(&mut translational, azimuthal_column, wall_perp);
        }

        let finite_or_zero = |g: [Vec3; 3]| g.map(|v| if v.is_finite() { v } else { Vec3::ZERO });
        // Radiance near f32::MAX saturates instead of overflowing.
        let irradiance = (sum * cell_weight).min(DVec3::splat(f64::from(f32::MAX)));
        // N / Σ 1/rᵢ over the traced rays; ∞ if none hit anything (or none was traced).
        let harmonic_mean_distance = if inverse_distances > 0.0 {
            traced as f32 / inverse_distances
        } else {
            f32::INFINITY
        };
        HemisphereEstimate {
            irradiance: irradiance.as_vec3(),
            rotational_gradient: finite_or_zero(rotational),
            translational_gradient: finite_or_zero(translational),
            harmonic_mean_distance,
            minimum_distance: minimum,
            ray_count: traced,
            invalid_samples: invalid,
            contact_resampled: false,
            hessian: None,
        }
    }
}

/// A [`HemisphereSampler`] that traces one jittered ray per cell with a [`RayCaster`].
///
/// Keep one per thread (it owns its grid). The jitter comes from [`Pcg32`] seeded by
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
        let geometric_normal = point.surface_normal();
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
            self.trace_grid(point, origin, seed);
        }
        let mut estimate = self.grid.estimate(self.params.grazing_angle);
        estimate.contact_resampled = moved.is_some();
        if self.params.hessian {
            let derivatives = super::hessian::occlusion_derivatives(&self.grid);
            estimate.translational_gradient = derivatives.translational_gradient;
            estimate.hessian = Some(derivatives.hessian);
        }
        estimate
    }
}
