//! Occlusion-aware irradiance gradient and Hessian from the hemisphere's hit points
//! (Schwarzhaupt, Jensen & Jarosz 2012, after Jarosz et al. 2012).
//!
//! The hit points of the M × N grid are joined into a triangle mesh over the hemisphere (two
//! triangles per pair of neighbouring cells, the ring of the first band closing the cap).
//! Each triangle is a polygon of constant radiance valued at its **farthest** vertex: nearer
//! vertices belong to occluders in front of it, and it is the background that a moving point
//! sees appear and disappear behind them. The irradiance of a polygon at the origin with
//! normal n is Lambert's contour sum over its edges,
//!
//! E = ½ Σₑ fₑ,  fₑ = (n · (r₀ × e)) · I₁,  I₁ = ∫₀¹ dt / |r₀ + t e|² = θₑ / |r₀ × e|,
//!
//! for the edge from r₀ to r₁ = r₀ + e (θₑ the angle it subtends). Translating the point by x
//! moves every rᵢ by −x, so, differentiating under the integral,
//!
//! ∇fₑ = (n × e) I₁ + 2 (n · c) g,        g = I₂ r₀ + J₂ e,
//!
//! Hₑ = 2 [(n × e) gᵀ + g (n × e)ᵀ] + 2 (n · c) [4 (I₃ r₀r₀ᵀ + J₃ (r₀eᵀ + e r₀ᵀ) + K₃ eeᵀ) − I₂ 𝟙],
//!
//! with c = r₀ × e and Iₖ = ∫ dt/q^k, Jₖ = ∫ t dt/q^k, K₃ = ∫ t² dt/q³ over t ∈ \[0, 1\],
//! q(t) = |r₀ + t e|² = a t² + 2 b t + c₀ — closed forms from the recurrence
//! ∫ dt/q^{k+1} = (a t + b)/(2kΔ q^k) + (2k − 1) a/(2kΔ) ∫ dt/q^k, Δ = a c₀ − b² = |c|².
//!
//! An interior edge is shared by two triangles traversing it in opposite directions, so the
//! mesh sums Σₑ (v_left − v_right) over its edges: only edges between differently valued
//! triangles and the mesh's border (near the horizon) contribute.

use glam::{DMat3, DVec3, Vec3};

use super::grid::{HemisphereCell, HemisphereGrid};
pub use crate::estimate::TangentHessian;

/// The integrals of one edge, in `f64`.
#[derive(Clone, Copy, Debug)]
struct EdgeIntegrals {
    i1: f64,
    i2: f64,
    j2: f64,
    i3: f64,
    j3: f64,
    k3: f64,
}

impl EdgeIntegrals {
    /// The integrals for the edge from `r0` to `r0 + e`; `None` for an edge whose line
    /// passes through the origin (Δ ≈ 0) or has zero length.
    fn new(r0: DVec3, e: DVec3) -> Option<Self> {
        let a = e.length_squared();
        let b = e.dot(r0);
        let q0 = r0.length_squared();
        let q1 = (r0 + e).length_squared();
        let delta = r0.cross(e).length_squared();
        if !(a > 0.0 && q0 > 0.0 && q1 > 0.0 && delta > 1e-24 * a * q0) {
            return None;
        }
        // I₁ = θ/|c|, θ from atan2 (accurate for small and obtuse angles alike).
        let r1 = r0 + e;
        let theta = r0.cross(r1).length().atan2(r0.dot(r1));
        let i1 = theta / delta.sqrt();
        // The recurrence, k = 1 and 2: [(a t + b)/(2kΔ q^k)]₀¹ + (2k − 1) a/(2kΔ) I_k.
        let i2 = ((a + b) / q1 - b / q0) / (2.0 * delta) + a / (2.0 * delta) * i1;
        let i3 =
            ((a + b) / (q1 * q1) - b / (q0 * q0)) / (4.0 * delta) + 3.0 * a / (4.0 * delta) * i2;
        // ∫ t/q^{k+1} = (1/a) [−1/(2k q^k)]₀¹ − (b/a) I_{k+1}.
        let j2 = (0.5 * (1.0 / q0 - 1.0 / q1) - b * i2) / a;
        let j3 = (0.25 * (1.0 / (q0 * q0) - 1.0 / (q1 * q1)) - b * i3) / a;
        // t² = (q − 2 b t − c₀)/a.
        let k3 = (i2 - 2.0 * b * j3 - q0 * i3) / a;
        Some(Self {
            i1,
            i2,
            j2,
            i3,
            j3,
            k3,
        })
    }
}

/// fₑ, ∇fₑ and Hₑ of one edge from `r0` to `r1` (points relative to the receiver) for the
/// receiver normal `n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeDerivatives {
    /// fₑ = (n · (r₀ × e)) I₁: twice the edge's share of the irradiance of unit radiance.
    pub value: f64,
    /// ∇fₑ with respect to translating the receiver.
    pub gradient: DVec3,
    /// Hₑ, the 3 × 3 Hessian with respect to translating the receiver.
    pub hessian: DMat3,
}

impl EdgeDerivatives {
    /// The derivatives of the edge from `r0` to `r1`, zero for a degenerate edge.
    #[must_use]
    pub fn new(r0: DVec3, r1: DVec3, n: DVec3) -> Self {
        let e = r1 - r0;
        let Some(k) = EdgeIntegrals::new(r0, e) else {
            return Self {
                value: 0.0,
                gradient: DVec3::ZERO,
                hessian: DMat3::ZERO,
            };
        };
        let n_dot_c = n.dot(r0.cross(e));
        let n_cross_e = n.cross(e);
        let g = k.i2 * r0 + k.j2 * e;
        let outer = |u: DVec3, v: DVec3| DMat3::from_cols(u * v.x, u * v.y, u * v.z);
        let symmetric = |u: DVec3, v: DVec3| outer(u, v) + outer(v, u);
        let second_moment = outer(r0, r0) * k.i3 + symmetric(r0, e) * k.j3 + outer(e, e) * k.k3;
        let hessian = symmetric(n_cross_e, g) * 2.0
            + (second_moment * 4.0 - DMat3::IDENTITY * k.i2) * (2.0 * n_dot_c);
        Self {
            value: n_dot_c * k.i1,
            gradient: n_cross_e * k.i1 + g * (2.0 * n_dot_c),
            hessian,
        }
    }
}

/// Irradiance, gradient and Hessian of a mesh of constant-valued polygons, accumulated edge
/// by edge as (v_left − v_right) · ½ (fₑ, ∇fₑ, Hₑ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshDerivatives {
    /// E of the mesh.
    pub value: f64,
    /// ∇E with respect to translating the receiver.
    pub gradient: DVec3,
    /// The 3 × 3 Hessian of E with respect to translating the receiver.
    pub hessian: DMat3,
}

impl Default for MeshDerivatives {
    fn default() -> Self {
        Self {
            value: 0.0,
            gradient: DVec3::ZERO,
            hessian: DMat3::ZERO,
        }
    }
}

impl MeshDerivatives {
    fn add(&mut self, edge: &EdgeDerivatives, weight: f64) {
        let w = 0.5 * weight;
        self.value += w * edge.value;
        self.gradient += w * edge.gradient;
        self.hessian += edge.hessian * w;
    }
}

/// What the occlusion-aware computation reports for one hemisphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OcclusionDerivatives {
    /// Occlusion-aware translational gradient of each RGB channel (absolute units).
    pub translational_gradient: [Vec3; 3],
    /// The Hessian of the *relative* irradiance in the tangent plane, eigen-decomposed: of
    /// the sample values vᵢ = 0.99 · L̄ᵢ/mean(L̄) + 0.01, L̄ the mean of a sample's channels
    /// (all vᵢ = 1 when every sample is black).
    pub hessian: TangentHessian,
}

/// The sample values the Hessian is computed from: vᵢ = 0.99 · L̄ᵢ/mean(L̄) + 0.01, with L̄
/// the mean of a sample's channels. The Hessian then measures *relative* error, and the small
/// constant keeps black occluders (whose relative error would explode) visible through the
/// geometry they add. When every sample is black, all vᵢ = 1: a purely geometric Hessian
/// from where the mesh's border lies.
pub fn relative_values(radiance: &[Vec3]) -> Vec<f64> {
    let luminance: Vec<f64> = radiance
        .iter()
        .map(|l| f64::from(l.x + l.y + l.z) / 3.0)
        .collect();
    let mean = luminance.iter().sum::<f64>() / luminance.len().max(1) as f64;
    if mean > 0.0 && mean.is_finite() {
        luminance.iter().map(|l| 0.99 * l / mean + 0.01).collect()
    } else {
        vec![1.0; luminance.len()]
    }
}

/// The vertex position of every cell relative to the grid origin: the hit point, or for an
/// escaped ray a point far along its direction (100 × the farthest hit, standing in for
/// infinity relative to the scene; 1 when nothing was hit, a case the callers handle first).
fn vertices(grid: &HemisphereGrid) -> Vec<DVec3> {
    let farthest = grid
        .cells()
        .iter()
        .filter(|c| c.distance.is_finite())
        .map(|c| f64::from(c.distance))
        .fold(0.0, f64::max);
    let far = if farthest > 0.0 {
        100.0 * farthest
    } else {
        1.0
    };
    grid.cells()
        .iter()
        .map(|c| {
            let d = if c.distance.is_finite() && c.distance > 0.0 {
                f64::from(c.distance)
            } else if c.distance.is_finite() {
                // A zero distance has no direction information left: keep it tiny.
                1e-6 * far
            } else {
                far
            };
            c.direction.as_dvec3() * d
        })
        .collect()
}

/// The mesh over the grid: its edges with the indices of the triangles (or the cap) on their
/// left and right, from which [`mesh_derivatives`] sums (v_left − v_right) fₑ.
struct Mesh {
    polar: usize,
    azimuthal: usize,
}

/// Which polygon lies on one side of an edge.
#[derive(Clone, Copy)]
enum Side {
    /// Triangle 1 or 2 of quad (band j, column k).
    Upper(usize, usize),
    Lower(usize, usize),
    /// The polygon of band 0's ring around the zenith.
    Cap,
    /// Outside the mesh (beyond the last band).
    Outside,
}

impl Mesh {
    fn vertex(&self, j: usize, k: usize) -> usize {
        j * self.azimuthal + k % self.azimuthal
    }

    /// Every edge once: (from, to, left, right).
    fn edges(&self) -> Vec<(usize, usize, Side, Side)> {
        let (m, n) = (self.polar, self.azimuthal);
        let mut out = Vec::with_capacity(3 * m * n);
        for j in 0..m {
            for k in 0..n {
                let kp = (k + 1) % n;
                let km = (k + n - 1) % n;
                // Along band j, from column k to k + 1. Upper(j, k) = (V[j][k], V[j][k+1],
                // V[j+1][k+1]) traverses it forwards; Lower(j−1, k) = (V[j−1][k],
                // V[j][k+1], V[j][k]) backwards.
                let left = if j + 1 < m {
                    Side::Upper(j, k)
                } else {
                    Side::Outside
                };
                let right = if j == 0 {
                    Side::Cap
                } else {
                    Side::Lower(j - 1, k)
                };
                out.push((self.vertex(j, k), self.vertex(j, kp), left, right));
                if j + 1 < m {
                    // Down column k: Upper(j, k−1) forwards, Lower(j, k) backwards.
                    out.push((
                        self.vertex(j, k),
                        self.vertex(j + 1, k),
                        Side::Upper(j, km),
                        Side::Lower(j, k),
                    ));
                    // The diagonal V[j][k] → V[j+1][k+1]: Lower(j, k) forwards, Upper(j, k)
                    // backwards.
                    out.push((
                        self.vertex(j, k),
                        self.vertex(j + 1, kp),
                        Side::Lower(j, k),
                        Side::Upper(j, k),
                    ));
                }
            }
        }
        out
    }

    /// The three vertices of a triangle, in its traversal order.
    fn triangle(&self, side: Side) -> Option<[usize; 3]> {
        match side {
            Side::Upper(j, k) => Some([
                self.vertex(j, k),
                self.vertex(j, k + 1),
                self.vertex(j + 1, k + 1),
            ]),
            Side::Lower(j, k) => Some([
                self.vertex(j, k),
                self.vertex(j + 1, k + 1),
                self.vertex(j + 1, k),
            ]),
            Side::Cap | Side::Outside => None,
        }
    }
}

/// E, ∇E and H of the grid's mesh for several per-cell value sets at once (each edge's
/// derivatives are computed once), with the receiver moved by `offset`.
fn mesh_derivatives_at(
    grid: &HemisphereGrid,
    verts: &[DVec3],
    value_sets: &[&[f64]],
    offset: DVec3,
) -> Vec<MeshDerivatives> {
    let mesh = Mesh {
        polar: grid.polar_cells() as usize,
        azimuthal: grid.azimuthal_cells() as usize,
    };
    let normal = grid.frame().2.as_dvec3();
    let distance = |i: usize| verts[i].length_squared();
    // The farthest vertex of every polygon, found once for all value sets.
    let farthest = |ids: &[usize]| {
        ids.iter()
            .copied()
            .max_by(|&a, &b| distance(a).total_cmp(&distance(b)))
    };
    let cap: Vec<usize> = (0..mesh.azimuthal).map(|k| mesh.vertex(0, k)).collect();
    let cap_vertex = farthest(&cap);
    let vertex_of = |side: Side| match side {
        Side::Cap => cap_vertex,
        Side::Outside => None,
        triangle => mesh.triangle(triangle).and_then(|ids| farthest(&ids)),
    };
    let mut out = vec![MeshDerivatives::default(); value_sets.len()];
    for (from, to, left, right) in mesh.edges() {
        let (left, right) = (vertex_of(left), vertex_of(right));
        if left == right {
            continue; // same polygon value on both sides, for every value set
        }
        let value = |values: &[f64], v: Option<usize>| v.map_or(0.0, |i| values[i]);
        // φ grows counter-clockwise seen from above the surface, so the grid's triangles run
        // clockwise seen from the receiver: Lambert's sum needs the opposite sign.
        let weights: Vec<f64> = value_sets
            .iter()
            .map(|values| value(values, right) - value(values, left))
            .collect();
        if weights.iter().all(|&w| w == 0.0) {
            continue;
        }
        let edge = EdgeDerivatives::new(verts[from] - offset, verts[to] - offset, normal);
        for (acc, &w) in out.iter_mut().zip(&weights) {
            if w != 0.0 {
                acc.add(&edge, w);
            }
        }
    }
    out
}

/// The Hessian restricted to the tangent plane and eigen-decomposed (symmetric 2 × 2).
pub fn tangent_hessian(hessian: &DMat3, tangent: Vec3, bitangent: Vec3) -> TangentHessian {
    let (t, b) = (tangent.as_dvec3(), bitangent.as_dvec3());
    let htt = t.dot(*hessian * t);
    let hbb = b.dot(*hessian * b);
    let htb = 0.5 * (t.dot(*hessian * b) + b.dot(*hessian * t));
    // Eigenvalues of [[htt, htb], [htb, hbb]]: mean ± √(half-difference² + htb²).
    let mean = 0.5 * (htt + hbb);
    let spread = (0.25 * (htt - hbb).powi(2) + htb * htb).sqrt();
    let (l1, l2) = (mean + spread, mean - spread);
    // Eigenvector of l1: (htb, l1 − htt), or (l1 − hbb, htb) — whichever is better conditioned.
    let v1 = if (l1 - htt).abs() + htb.abs() > (l1 - hbb).abs() + htb.abs() {
        DVec3::new(htb, l1 - htt, 0.0)
    } else {
        DVec3::new(l1 - hbb, htb, 0.0)
    };
    let v1 = if v1.length_squared() > 0.0 {
        v1.normalize()
    } else {
        DVec3::X
    };
    let axis1 = (t * v1.x + b * v1.y).as_vec3();
    let axis2 = (b * v1.x - t * v1.y).as_vec3();
    // The major axis is the direction of slowest change: the smaller |λ|.
    let (major, minor, lmajor, lminor) = if l1.abs() <= l2.abs() {
        (axis1, axis2, l1, l2)
    } else {
        (axis2, axis1, l2, l1)
    };
    TangentHessian {
        major_axis: major,
        minor_axis: minor,
        major_eigenvalue: lmajor as f32,
        minor_eigenvalue: lminor as f32,
    }
}

/// The occlusion-aware translational gradient (per channel, absolute) and the Hessian of the
/// relative irradiance from a traced grid (Schwarzhaupt, Jensen & Jarosz 2012): the hit
/// points joined into a mesh over the hemisphere, each triangle valued at its farthest
/// vertex, differentiated with Lambert’s contour formula (docs/design.md). What
/// [`StratifiedSampler`](crate::StratifiedSampler) reports with
/// [`StratifiedParams::hessian`](crate::StratifiedParams::hessian), for a tracer that fills
/// its own [`HemisphereGrid`]. Both are zero when every ray escaped; non-finite results are
/// reported as zero.
pub fn occlusion_derivatives(grid: &HemisphereGrid) -> OcclusionDerivatives {
    let (t, b, _) = grid.frame();
    // Every ray escaped: everything the point sees is infinitely far, and translating the
    // point changes nothing — both derivatives are exactly zero.
    if grid.cells().iter().all(|c| !c.distance.is_finite()) {
        return OcclusionDerivatives {
            translational_gradient: [Vec3::ZERO; 3],
            hessian: tangent_hessian(&DMat3::ZERO, t, b),
        };
    }
    let verts = vertices(grid);
    let radiance: Vec<Vec3> = grid
        .cells()
        .iter()
        .map(HemisphereCell::sanitised_radiance)
        .collect();
    let channel = |c: usize| -> Vec<f64> { radiance.iter().map(|l| f64::from(l[c])).collect() };
    let (red, green, blue) = (channel(0), channel(1), channel(2));
    let relative = relative_values(&radiance);
    let sets = mesh_derivatives_at(grid, &verts, &[&red, &green, &blue, &relative], DVec3::ZERO);
    let mut translational_gradient = [Vec3::ZERO; 3];
    for (gradient, set) in translational_gradient.iter_mut().zip(&sets) {
        // Tangential part only: the normal component is not a surface derivative.
        let g = set.gradient.as_vec3();
        *gradient = t * g.dot(t) + b * g.dot(b);
        if !gradient.is_finite() {
            *gradient = Vec3::ZERO;
        }
    }
    let h = sets[3].hessian;
    let hessian = if h.is_finite() {
        tangent_hessian(&h, t, b)
    } else {
        tangent_hessian(&DMat3::ZERO, t, b)
    };
    OcclusionDerivatives {
        translational_gradient,
        hessian,
    }
}

#[cfg(test)]
mod tests;
