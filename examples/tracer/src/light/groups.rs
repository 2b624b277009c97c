//! Emitters grouped into lights, and the selection of a light as a receiver sees it.
//!
//! Next-event estimation that picks emitters in proportion to their power spends most of
//! its samples on the brightest emitters of the whole scene, wherever the receiver is: in
//! an interior lit by a large panel and a row of small spots, the spots beside a receiver
//! get a few samples and their light is noisy. Weighing each light by an estimate of its
//! unoccluded contribution at the receiver, Φ · cos θ_r · cos θ_l / d² (Shirley, Wang and
//! Zimmerman 1996), sends the samples where the light comes from.
//!
//! A *group* is a connected set of coplanar emissive triangles of one radiance: a disk, a
//! rectangle, a panel. Its contribution is estimated from its centre; a group that lies
//! entirely behind the receiver's horizon, or whose emitting side faces away, gets no
//! samples (its light cannot reach the receiver, so the estimator stays unbiased). A share
//! [`DEFENSIVE_SHARE`] of the selection stays in proportion to power among the other groups,
//! which bounds the variance where the centre misjudges a large group.

use std::collections::HashMap;

use irradiance_cache::glam::Vec3;

use super::EmissiveTriangle;

/// Receivers weigh at most this many groups; a scene with more selects by power alone.
pub const MAX_GROUPS: usize = 32;

/// Share of the per-receiver selection kept in proportion to the groups' power.
pub const DEFENSIVE_SHARE: f32 = 0.1;

/// Smallest cosine a group reaching the receiver is estimated with (its centre may be at
/// grazing angle while most of it is not).
const MIN_COSINE: f32 = 0.05;

/// A light: coplanar, connected emissive triangles of one radiance.
#[derive(Clone, Copy, Debug)]
pub struct EmitterGroup {
    /// Area-weighted centre.
    pub center: Vec3,
    /// The largest squared distance from the centre to a vertex.
    pub radius_squared: f32,
    /// Normal of the emitting side, and n · p for the points p of its plane.
    pub normal: Vec3,
    pub plane_offset: f32,
    /// The corners of its bounding box.
    pub corners: [Vec3; 8],
    /// Selection weight (the sum of its triangles' power or area weights).
    pub weight: f32,
}

impl EmitterGroup {
    /// The estimated unoccluded contribution of the group at a receiver (before its
    /// weight), or 0 where none of its light can reach the receiver: the receiver lies
    /// behind its emitting side, or every corner is below the receiver's horizon.
    fn geometry_term(&self, position: Vec3, normal: Vec3) -> f32 {
        let height = self.normal.dot(position) - self.plane_offset;
        let above = self.corners.iter().any(|&c| normal.dot(c - position) > 0.0);
        if height <= 0.0 || !above {
            return 0.0;
        }
        let to = self.center - position;
        let distance_squared = to.length_squared();
        let distance = distance_squared.sqrt();
        let cos_receiver = (normal.dot(to) / distance).max(MIN_COSINE);
        let cos_light = (height / distance).max(MIN_COSINE);
        let term = cos_receiver * cos_light / distance_squared.max(self.radius_squared);
        if term.is_finite() { term } else { 0.0 }
    }
}

/// Groups `emitters` (with selection weights `weights`) into lights; returns the groups and
/// each emitter's group index.
pub fn group(emitters: &[EmissiveTriangle], weights: &[f32]) -> (Vec<EmitterGroup>, Vec<u32>) {
    let mut parent: Vec<usize> = (0..emitters.len()).collect();
    let mut first_at: HashMap<[u32; 3], usize> = HashMap::new();
    for (i, e) in emitters.iter().enumerate() {
        for v in e.vertices {
            let key = v.to_array().map(f32::to_bits);
            let j = *first_at.entry(key).or_insert(i);
            if j != i && same_light(&emitters[i], &emitters[j]) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut index_of_root: HashMap<usize, u32> = HashMap::new();
    let mut group_of = Vec::with_capacity(emitters.len());
    let mut members: Vec<Vec<usize>> = Vec::new();
    for i in 0..emitters.len() {
        let root = find(&mut parent, i);
        let g = *index_of_root.entry(root).or_insert_with(|| {
            members.push(Vec::new());
            (members.len() - 1) as u32
        });
        members[g as usize].push(i);
        group_of.push(g);
    }
    let groups = members
        .iter()
        .map(|m| build_group(m.iter().map(|&i| (&emitters[i], weights[i]))))
        .collect();
    (groups, group_of)
}

/// Whether two emissive triangles that share a vertex belong to one light: same radiance,
/// same plane.
fn same_light(a: &EmissiveTriangle, b: &EmissiveTriangle) -> bool {
    let scale = a.area.max(b.area).sqrt().max(f32::MIN_POSITIVE);
    a.radiance == b.radiance
        && a.normal.dot(b.normal) > 1.0 - 1e-4
        && (a.normal.dot(b.vertices[0] - a.vertices[0])).abs() <= 1e-4 * scale
}

/// Union-find root with path halving.
fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn build_group<'e>(
    members: impl Iterator<Item = (&'e EmissiveTriangle, f32)> + Clone,
) -> EmitterGroup {
    let (mut area, mut center, mut weight) = (0.0f32, Vec3::ZERO, 0.0f32);
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (e, w) in members.clone() {
        let [a, b, c] = e.vertices;
        center += (a + b + c) / 3.0 * e.area;
        area += e.area;
        weight += w;
        for v in e.vertices {
            min = min.min(v);
            max = max.max(v);
        }
    }
    let center = center / area;
    let (first, _) = members.clone().next().expect("a group has a member");
    let radius_squared = members
        .flat_map(|(e, _)| e.vertices)
        .map(|v| v.distance_squared(center))
        .fold(0.0, f32::max);
    let corners = std::array::from_fn(|k| {
        Vec3::new(
            if k & 1 == 0 { min.x } else { max.x },
            if k & 2 == 0 { min.y } else { max.y },
            if k & 4 == 0 { min.z } else { max.z },
        )
    });
    EmitterGroup {
        center,
        radius_squared,
        normal: first.normal,
        plane_offset: first.normal.dot(first.vertices[0]),
        corners,
        weight,
    }
}

/// The probabilities of selecting each group at a receiver.
#[derive(Clone, Copy, Debug)]
pub struct GroupSelection {
    pmf: [f32; MAX_GROUPS],
    cdf: [f32; MAX_GROUPS],
    len: usize,
}

impl GroupSelection {
    /// The selection at a receiver at `position` with normal `normal`: 1 − [`DEFENSIVE_SHARE`]
    /// by estimated contribution, the rest by weight, among the groups that can reach it.
    ///
    /// # Panics
    /// If there are more than [`MAX_GROUPS`] groups.
    pub fn at(groups: &[EmitterGroup], position: Vec3, normal: Vec3) -> Self {
        let len = groups.len();
        assert!(len <= MAX_GROUPS, "at most {MAX_GROUPS} groups");
        let mut estimate = [0.0f32; MAX_GROUPS];
        let mut reachable = [0.0f32; MAX_GROUPS];
        for (k, g) in groups.iter().enumerate() {
            let term = g.geometry_term(position, normal);
            estimate[k] = g.weight * term;
            reachable[k] = if term > 0.0 { g.weight } else { 0.0 };
        }
        let (sum_estimate, sum_reachable): (f32, f32) =
            (estimate[..len].iter().sum(), reachable[..len].iter().sum());
        let mut pmf = [0.0f32; MAX_GROUPS];
        let mut cdf = [0.0f32; MAX_GROUPS];
        if sum_estimate > 0.0 && sum_estimate.is_finite() && sum_reachable > 0.0 {
            let mut running = 0.0;
            for k in 0..len {
                pmf[k] = (1.0 - DEFENSIVE_SHARE) * estimate[k] / sum_estimate
                    + DEFENSIVE_SHARE * reachable[k] / sum_reachable;
                running += pmf[k];
                cdf[k] = running;
            }
            // The last reachable group closes the distribution at exactly 1.
            if let Some(last) = (0..len).rev().find(|&k| pmf[k] > 0.0) {
                cdf[last..len].iter_mut().for_each(|c| *c = 1.0);
            }
        }
        Self { pmf, cdf, len }
    }

    /// The group `u` ∈ [0, 1) selects and `u` rescaled to [0, 1) within it (so stratified
    /// numbers stay stratified); `None` if no group can reach the receiver.
    pub fn sample(&self, u: f32) -> Option<(usize, f32)> {
        let cdf = &self.cdf[..self.len];
        if cdf.last().is_none_or(|&c| c < 1.0) {
            return None;
        }
        let k = cdf.partition_point(|&c| c <= u).min(self.len - 1);
        let below = if k == 0 { 0.0 } else { cdf[k - 1] };
        let rescaled = ((u - below) / self.pmf[k]).clamp(0.0, 1.0 - f32::EPSILON);
        (self.pmf[k] > 0.0).then_some((k, rescaled))
    }

    /// The probability of selecting group `k`.
    pub fn pmf(&self, k: usize) -> f32 {
        self.pmf[..self.len].get(k).copied().unwrap_or(0.0)
    }
}
