//! The M × N stratified hemisphere grid (Ward & Heckbert 1992): cell directions, the
//! renderer's results, and the estimate with gradients computed from them (formulas in
//! `stratified`). Both the [`StratifiedSampler`](super::StratifiedSampler) and the Hessian
//! computation ([`super::hessian`]) read it.

use std::f32::consts::{PI, TAU};
use std::f64::consts::PI as PI_F64;

use glam::{DVec3, Vec2, Vec3};

use crate::error::ConfigError;
use crate::estimate::HemisphereEstimate;
use crate::geometry::tangent_frame;
use crate::query::QueryPoint;
use crate::rng::Pcg32;

/// The most cells a grid may have ([`StratifiedParams::MAX_CELLS`](super::StratifiedParams::MAX_CELLS)).
pub(crate) const MAX_CELLS: u32 = 1 << 20;

pub(crate) fn check_cells(polar: u32, azimuthal: u32) -> Result<(), ConfigError> {
    if polar == 0 || azimuthal == 0 {
        return Err(ConfigError::InvalidSampler(
            "polar and azimuthal cell counts must be at least 1",
        ));
    }
    if u64::from(polar) * u64::from(azimuthal) > u64::from(MAX_CELLS) {
        return Err(ConfigError::InvalidSampler(
            "polar × azimuthal cells must be at most StratifiedParams::MAX_CELLS",
        ));
    }
    Ok(())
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
    /// The ray hit the back of a surface ([`SampleResult::back_face`](super::SampleResult::back_face)).
    pub back_face: bool,
}

impl HemisphereCell {
    /// The radiance with a negative or non-finite channel read as 0, as the Hessian uses it.
    /// [`HemisphereGrid::estimate`] instead drops a ray with a non-finite channel (or a NaN
    /// distance) and reads only negative channels as 0.
    #[must_use]
    pub fn sanitised_radiance(&self) -> Vec3 {
        let l = self.radiance;
        Vec3::select(l.cmpge(Vec3::ZERO) & l.is_finite_mask(), l, Vec3::ZERO)
    }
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
    pub(super) origin: Vec3,
    normal: Vec3,
    /// The geometric normal of the last jitter (the shading normal where none was given).
    geometric_normal: Vec3,
    tangent: Vec3,
    bitangent: Vec3,
    pub(super) cells: Vec<HemisphereCell>,
}

impl HemisphereGrid {
    /// A grid of `polar` × `azimuthal` cells (gradients need at least 2 × 3).
    ///
    /// # Errors
    /// [`ConfigError::InvalidSampler`] for a zero count or more than
    /// [`StratifiedParams::MAX_CELLS`](super::StratifiedParams::MAX_CELLS) cells.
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
        let geometric_normal = point.geometric_or_shading_normal();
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
        let closest = self.closest_hit()?;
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

    /// The traced cell with the closest hit (`None` if no cell above the surface was
    /// traced). Rays with a NaN distance are dropped, here as in `estimate`.
    pub(crate) fn closest_hit(&self) -> Option<&HemisphereCell> {
        self.cells
            .iter()
            .filter(|c| !c.below_surface && !c.distance.is_nan())
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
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
    /// A ray with a NaN or infinite radiance channel, or a NaN distance (a ray the caster
    /// could not trace), is dropped: it carries no light, no distance and no gradient wall,
    /// and the irradiance and rotational gradient are scaled by the rays above the surface
    /// over the rays kept (the kept rays stand in for it). A negative radiance channel counts
    /// as 0, a negative distance as 0. Both are counted in
    /// [`HemisphereEstimate::invalid_samples`]; `ray_count` counts the rays kept, so an
    /// estimate whose every ray was dropped has invalid samples and no ray, and the cache
    /// refuses it ([`EstimateError::NoValidRays`](crate::EstimateError::NoValidRays)). Walls at distance 0 contribute no gradient
    /// term (the harmonic mean is then 0 and the record gets the minimum radius). A gradient
    /// that still overflows is reported as zero.
    pub fn estimate(&self, grazing_angle: f32) -> HemisphereEstimate {
        let (m, n) = (self.polar as usize, self.azimuthal as usize);
        let mut invalid = 0_u32;
        let mut radiance = Vec::with_capacity(self.cells.len());
        let mut distance = Vec::with_capacity(self.cells.len());
        // Per cell: traced and kept (above the surface, not dropped).
        let mut kept = Vec::with_capacity(self.cells.len());
        for cell in &self.cells {
            let l = cell.radiance;
            let dropped = !l.is_finite() || cell.distance.is_nan();
            kept.push(!cell.below_surface && !dropped);
            if cell.below_surface || dropped {
                invalid += u32::from(!cell.below_surface);
                radiance.push(Vec3::ZERO);
                distance.push(f32::INFINITY);
                continue;
            }
            let clean = cell.sanitised_radiance();
            let d = cell.distance.max(0.0);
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
        let open = |i: usize| kept[i];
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

        // Dropped rays: the kept ones stand in for them (rays above the surface / kept).
        let above = self.cells.iter().filter(|c| !c.below_surface).count() as u32;
        let stand_in = if traced > 0 && traced < above {
            f64::from(above) / f64::from(traced)
        } else {
            1.0
        };
        rotational = rotational.map(|g| g * stand_in as f32);
        let finite_or_zero = |g: [Vec3; 3]| g.map(|v| if v.is_finite() { v } else { Vec3::ZERO });
        // Radiance near f32::MAX saturates instead of overflowing.
        let irradiance = (sum * cell_weight * stand_in).min(DVec3::splat(f64::from(f32::MAX)));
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
