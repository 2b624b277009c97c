//! Light sources and their sampling for next-event estimation.
//!
//! Two kinds of emitters:
//! * **emissive triangles**: one is chosen with probability proportional to its area or to
//!   its power (area · luminance(Ke)), then a point uniformly on it (density 1/A). The
//!   solid-angle density at the receiver is p_ω = P(tri) / A · d² / cos θ_l;
//! * **the sky** ([`Sky`]): constant radiance, optionally with a sun disk. Directions are
//!   drawn cosine-weighted around the receiver's normal (the sky's share) or uniformly in the
//!   sun's cone.
//!
//! When both exist, each NEE sample picks the triangles or the sky with probability ½. Every
//! density is exposed ([`Lights::triangle_pdf`], [`Lights::sky_pdf`]) so that paths which
//! hit an emitter by BSDF sampling can be weighted by multiple importance sampling.
//!
//! With [`LightSelection::Receiver`] (the default) the triangles are grouped into lights
//! ([`groups`]) and each receiver picks a light by its estimated contribution there, then a
//! triangle of it by power: [`Lights::at`] holds that choice for one receiver.

pub mod groups;

use irradiance_cache::glam::{Vec2, Vec3};

use groups::{EmitterGroup, GroupSelection, MAX_GROUPS};

use crate::sampling::{
    Frame, cosine_hemisphere, cosine_hemisphere_pdf, luminance, uniform_cone, uniform_cone_pdf,
    uniform_triangle,
};

/// How the NEE picks an emissive triangle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LightSelection {
    /// In proportion to area.
    Area,
    /// In proportion to emitted power, area · luminance(Ke).
    Power,
    /// A light (a group of coplanar, connected triangles) by its estimated contribution at
    /// the receiver, then one of its triangles by power ([`groups`]); by power alone in a
    /// scene of more than [`MAX_GROUPS`] lights.
    #[default]
    Receiver,
}

/// A sun: a disk of constant radiance seen under a small cone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Unit direction towards the sun.
    pub direction: Vec3,
    /// Radiance of the disk.
    pub radiance: Vec3,
    /// cos of the disk's angular radius.
    pub cos_radius: f32,
}

impl Sun {
    /// A sun towards `direction` of angular radius `radius_degrees` producing irradiance
    /// `irradiance` on a surface facing it: L = E / Ω, Ω = 2π (1 − cos θ).
    pub fn with_irradiance(direction: Vec3, irradiance: Vec3, radius_degrees: f32) -> Self {
        let cos_radius = radius_degrees.to_radians().cos();
        let solid_angle = std::f32::consts::TAU * (1.0 - cos_radius);
        Self {
            direction: direction.normalize(),
            radiance: irradiance / solid_angle,
            cos_radius,
        }
    }
}

/// The environment: light arriving along rays that leave the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    /// Constant radiance from every direction.
    pub radiance: Vec3,
    pub sun: Option<Sun>,
}

impl Sky {
    /// A constant sky.
    pub fn constant(radiance: Vec3) -> Self {
        Self {
            radiance,
            sun: None,
        }
    }

    /// Radiance seen along `direction`.
    pub fn radiance(&self, direction: Vec3) -> Vec3 {
        match self.sun {
            Some(sun) if direction.dot(sun.direction) >= sun.cos_radius => {
                self.radiance + sun.radiance
            }
            _ => self.radiance,
        }
    }

    /// The probability of sampling the sun rather than the sky dome: in proportion to the
    /// irradiance each gives a surface facing it (π L_sky against Ω_sun L_sun).
    fn sun_probability(&self) -> f32 {
        let Some(sun) = self.sun else { return 0.0 };
        let sky = std::f32::consts::PI * luminance(self.radiance);
        let disk = std::f32::consts::TAU * (1.0 - sun.cos_radius) * luminance(sun.radiance);
        if sky + disk > 0.0 {
            disk / (sky + disk)
        } else {
            0.0
        }
    }

    /// Solid-angle density of [`sample`](Self::sample) at a receiver with normal `normal`.
    pub fn pdf(&self, direction: Vec3, normal: Vec3) -> f32 {
        let p_sun = self.sun_probability();
        let mut pdf = (1.0 - p_sun) * cosine_hemisphere_pdf(direction.dot(normal));
        if let Some(sun) = self.sun
            && direction.dot(sun.direction) >= sun.cos_radius
        {
            pdf += p_sun * uniform_cone_pdf(sun.cos_radius);
        }
        pdf
    }

    /// A direction towards the sky for a receiver with normal `normal`, from the uniform
    /// numbers `choice` (sun or dome) and `u` (the direction).
    pub fn sample(&self, normal: Vec3, choice: f32, u: Vec2) -> Vec3 {
        match self.sun {
            Some(sun) if choice < self.sun_probability() => {
                Frame::new(sun.direction).to_world(uniform_cone(u, sun.cos_radius))
            }
            _ => Frame::new(normal).to_world(cosine_hemisphere(u)),
        }
    }

    /// Whether the sky emits anything.
    pub fn is_black(&self) -> bool {
        self.radiance.max_element() <= 0.0
            && self.sun.is_none_or(|s| s.radiance.max_element() <= 0.0)
    }
}

/// An emissive triangle, as the light sampler sees it.
#[derive(Clone, Copy, Debug)]
pub struct EmissiveTriangle {
    /// Index into the scene's triangles.
    pub triangle: u32,
    pub vertices: [Vec3; 3],
    /// Unit normal of the emitting side.
    pub normal: Vec3,
    pub area: f32,
    pub radiance: Vec3,
}

/// A point drawn on a light, seen from a receiver.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the receiver towards the light.
    pub direction: Vec3,
    /// The point on the light (`None` for the sky: the shadow ray is unbounded).
    pub point: Option<Vec3>,
    /// Emitted radiance towards the receiver.
    pub radiance: Vec3,
    /// Solid-angle density at the receiver, including every selection probability.
    pub pdf: f32,
}

/// Every emitter of a scene.
#[derive(Clone, Debug)]
pub struct Lights {
    triangles: Vec<EmissiveTriangle>,
    /// Cumulative selection probabilities of `triangles` (last entry 1).
    cdf: Vec<f32>,
    /// Selection probability of each of `triangles`.
    pmf: Vec<f32>,
    /// The lights the triangles form, when receivers select among them (`triangles` are
    /// then sorted by group); empty otherwise.
    groups: Vec<EmitterGroup>,
    /// The range of `triangles` of each group.
    group_ranges: Vec<std::ops::Range<u32>>,
    /// For each of `triangles`: its group, and its probability within the group.
    group_of: Vec<u32>,
    in_group_pmf: Vec<f32>,
    /// Cumulative `in_group_pmf` within each group (its last entry 1).
    in_group_cdf: Vec<f32>,
    /// For each scene triangle, its index in `triangles` (`u32::MAX` for non-emitters).
    slot: Vec<u32>,
    sky: Option<Sky>,
    /// Probability that a sample goes to the sky rather than the triangles.
    sky_share: f32,
}

impl Lights {
    /// The lights of a scene with `triangle_count` triangles, of which `emitters` emit.
    pub fn new(
        emitters: Vec<EmissiveTriangle>,
        triangle_count: usize,
        sky: Option<Sky>,
        selection: LightSelection,
    ) -> Self {
        let emitters: Vec<_> = emitters.into_iter().filter(|e| e.area > 0.0).collect();
        let weight = |e: &EmissiveTriangle| match selection {
            LightSelection::Area => e.area,
            LightSelection::Power | LightSelection::Receiver => {
                e.area * luminance(e.radiance).max(1e-6)
            }
        };
        let weights: Vec<f32> = emitters.iter().map(weight).collect();
        let (mut groups, group_of) = match selection {
            LightSelection::Receiver => groups::group(&emitters, &weights),
            LightSelection::Area | LightSelection::Power => (Vec::new(), Vec::new()),
        };
        if groups.len() > MAX_GROUPS {
            groups.clear();
        }
        // Sorted by group (stable: a single group keeps the scene's order).
        let mut order: Vec<usize> = (0..emitters.len()).collect();
        if !groups.is_empty() {
            order.sort_by_key(|&i| group_of[i]);
        }
        let emitters: Vec<EmissiveTriangle> = order.iter().map(|&i| emitters[i]).collect();
        let weights: Vec<f32> = order.iter().map(|&i| weights[i]).collect();
        let group_of: Vec<u32> = if groups.is_empty() {
            Vec::new()
        } else {
            order.iter().map(|&i| group_of[i]).collect()
        };
        let (group_ranges, in_group_pmf, in_group_cdf) = in_group(&groups, &group_of, &weights);
        let (mut pmf, mut cdf) = (Vec::new(), Vec::new());
        push_distribution(&weights, &mut pmf, &mut cdf);
        let mut slot = vec![u32::MAX; triangle_count];
        for (i, e) in emitters.iter().enumerate() {
            slot[e.triangle as usize] = i as u32;
        }
        let sky = sky.filter(|s| !s.is_black());
        let sky_share = sky_share(sky.is_some(), !emitters.is_empty());
        Self {
            triangles: emitters,
            cdf,
            pmf,
            groups,
            group_ranges,
            group_of,
            in_group_pmf,
            in_group_cdf,
            slot,
            sky,
            sky_share,
        }
    }

    /// The same lights without the sky's dome (its constant radiance); a sun stays. The
    /// direct light of a receiver whose records carry the dome ([`crate::render::RenderSettings::sky_in_cache`]).
    pub fn without_sky_dome(&self) -> Lights {
        let sky = self.sky.and_then(|s| {
            s.sun.map(|sun| Sky {
                radiance: Vec3::ZERO,
                sun: Some(sun),
            })
        });
        let sky_share = sky_share(sky.is_some(), !self.triangles.is_empty());
        Lights {
            sky,
            sky_share,
            ..self.clone()
        }
    }

    /// The emissive triangles.
    pub fn triangles(&self) -> &[EmissiveTriangle] {
        &self.triangles
    }

    /// The sky, if it emits.
    pub fn sky(&self) -> Option<&Sky> {
        self.sky.as_ref()
    }

    /// Whether there is anything to sample.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty() && self.sky.is_none()
    }

    /// The lights as a receiver at `position` with shading normal `normal` selects them:
    /// build it once for the light samples of one receiver.
    pub fn at(&self, position: Vec3, normal: Vec3) -> LightsAt<'_> {
        self.at_with(position, normal, true)
    }

    /// [`at`](Self::at), selecting by the receiver's estimates only if `per_receiver` (else
    /// by the scene-wide weights: cheaper for a vertex that takes one light sample).
    pub fn at_with(&self, position: Vec3, normal: Vec3, per_receiver: bool) -> LightsAt<'_> {
        let selection = (per_receiver && !self.groups.is_empty())
            .then(|| GroupSelection::at(&self.groups, position, normal));
        LightsAt {
            lights: self,
            position,
            normal,
            selection,
        }
    }

    /// The solid-angle density with which [`LightsAt::sample`] would have produced the
    /// point `point` on triangle `triangle` for a receiver at `position` with shading normal
    /// `normal`.
    pub fn triangle_pdf(&self, triangle: u32, position: Vec3, normal: Vec3, point: Vec3) -> f32 {
        self.at(position, normal).triangle_pdf(triangle, point)
    }

    /// The solid-angle density with which [`LightsAt::sample`] would have produced the
    /// sky direction `direction` for a receiver with normal `normal`.
    pub fn sky_pdf(&self, direction: Vec3, normal: Vec3) -> f32 {
        self.sky
            .as_ref()
            .map_or(0.0, |sky| self.sky_share * sky.pdf(direction, normal))
    }
}

/// The probability that a light sample goes to the sky: all of them without triangles, half
/// with.
fn sky_share(sky: bool, triangles: bool) -> f32 {
    match (sky, triangles) {
        (false, _) => 0.0,
        (true, false) => 1.0,
        (true, true) => 0.5,
    }
}

/// The lights as one receiver selects them ([`Lights::at`]).
#[derive(Clone, Copy, Debug)]
pub struct LightsAt<'a> {
    lights: &'a Lights,
    position: Vec3,
    normal: Vec3,
    /// The receiver's choice among the groups (`None`: by the scene-wide weights).
    selection: Option<GroupSelection>,
}

impl LightsAt<'_> {
    /// A light sample from four uniform numbers: the sky or the triangles, which triangle (or
    /// the sun or the dome), and two for the point — so that a sequence of stratified or
    /// low-discrepancy points gives stratified light samples.
    pub fn sample(&self, u: [f32; 4]) -> Option<LightSample> {
        let lights = self.lights;
        let point_u = Vec2::new(u[2], u[3]);
        if let Some(sky) = &lights.sky
            && (lights.triangles.is_empty() || u[0] < lights.sky_share)
        {
            let direction = sky.sample(self.normal, u[1], point_u);
            let pdf = lights.sky_share * sky.pdf(direction, self.normal);
            return (pdf > 0.0).then(|| LightSample {
                direction,
                point: None,
                radiance: sky.radiance(direction),
                pdf,
            });
        }
        if lights.triangles.is_empty() {
            return None;
        }
        let index = match &self.selection {
            None => lights
                .cdf
                .partition_point(|&c| c <= u[1])
                .min(lights.cdf.len() - 1),
            Some(selection) => {
                let (group, v) = selection.sample(u[1])?;
                let range = lights.group_ranges[group].clone();
                let cdf = &lights.in_group_cdf[range.start as usize..range.end as usize];
                range.start as usize + cdf.partition_point(|&c| c <= v).min(cdf.len() - 1)
            }
        };
        let light = &lights.triangles[index];
        let (b0, b1) = uniform_triangle(point_u);
        let v = &light.vertices;
        let point = v[0] * b0 + v[1] * b1 + v[2] * (1.0 - b0 - b1);
        let to = point - self.position;
        let distance_squared = to.length_squared();
        let direction = to / distance_squared.sqrt();
        let cos_light = -direction.dot(light.normal);
        if cos_light <= 0.0 || !direction.is_finite() {
            return None;
        }
        let pdf = self.selection_pmf(index) / light.area * distance_squared / cos_light;
        Some(LightSample {
            direction,
            point: Some(point),
            radiance: light.radiance,
            pdf,
        })
    }

    /// The solid-angle density of [`sample`](Self::sample) at the point `point` of triangle
    /// `triangle` (a scene triangle index; 0 for one that does not emit).
    pub fn triangle_pdf(&self, triangle: u32, point: Vec3) -> f32 {
        let lights = self.lights;
        let index = lights
            .slot
            .get(triangle as usize)
            .copied()
            .unwrap_or(u32::MAX) as usize;
        let Some(light) = lights.triangles.get(index) else {
            return 0.0;
        };
        let to = point - self.position;
        let distance_squared = to.length_squared();
        let cos_light = -to.normalize_or_zero().dot(light.normal);
        if cos_light <= 0.0 {
            return 0.0;
        }
        self.selection_pmf(index) / light.area * distance_squared / cos_light
    }

    /// The probability that a light sample picks emitter `index` (the sky's share included).
    fn selection_pmf(&self, index: usize) -> f32 {
        let lights = self.lights;
        let p = match &self.selection {
            None => lights.pmf[index],
            Some(selection) => {
                selection.pmf(lights.group_of[index] as usize) * lights.in_group_pmf[index]
            }
        };
        (1.0 - lights.sky_share) * p
    }
}

/// Each group's range of (group-sorted) triangles, and each triangle's probability and
/// cumulative probability within its group; all empty without groups.
fn in_group(
    groups: &[EmitterGroup],
    group_of: &[u32],
    weights: &[f32],
) -> (Vec<std::ops::Range<u32>>, Vec<f32>, Vec<f32>) {
    if groups.is_empty() {
        return (Vec::new(), Vec::new(), Vec::new());
    }
    let mut ranges = vec![0..0; groups.len()];
    let (mut pmf, mut cdf) = (Vec::with_capacity(weights.len()), Vec::new());
    let mut start = 0;
    while start < group_of.len() {
        let g = group_of[start] as usize;
        let end = start
            + group_of[start..]
                .iter()
                .take_while(|&&x| x as usize == g)
                .count();
        push_distribution(&weights[start..end], &mut pmf, &mut cdf);
        ranges[g] = start as u32..end as u32;
        start = end;
    }
    (ranges, pmf, cdf)
}

/// Appends the probabilities of `weights` (normalised) to `pmf` and their running sums to
/// `cdf`, the last of them exactly 1.
fn push_distribution(weights: &[f32], pmf: &mut Vec<f32>, cdf: &mut Vec<f32>) {
    let total: f32 = weights.iter().sum();
    let mut running = 0.0;
    for w in weights {
        pmf.push(w / total);
        running += w / total;
        cdf.push(running);
    }
    if let Some(last) = cdf.last_mut().filter(|_| !weights.is_empty()) {
        *last = 1.0;
    }
}
