//! Smooth glass: a delta BSDF that reflects or refracts, chosen by the Fresnel reflectance.
//!
//! * Fresnel: the unpolarised reflectance of a smooth dielectric interface,
//!   F = (r_s² + r_p²)/2 with r_s = (η_i cos θ_i − η_t cos θ_t)/(η_i cos θ_i + η_t cos θ_t) and
//!   r_p = (η_t cos θ_i − η_i cos θ_t)/(η_t cos θ_i + η_i cos θ_t); at normal incidence
//!   F₀ = ((η − 1)/(η + 1))², 0.04 for η = 1.5.
//! * Snell's law: η_i sin θ_i = η_t sin θ_t; past the critical angle (sin θ_t > 1) all light is
//!   reflected (total internal reflection, F = 1).
//! * Sampling: reflection with probability F, refraction with 1 − F, each with weight 1, so
//!   the expected throughput is F + (1 − F) = 1 and glass never creates energy. The radiance
//!   scaling 1/η² of refraction is left out: it cancels on a path that enters and leaves a
//!   closed glass object.
//!
//! The front face (the side the triangle winding's normal points to) is the outside, of
//! index `ext_ior`; the inside has `int_ior` (Mitsuba's `intIOR`/`extIOR`).

use irradiance_cache::glam::Vec3;
use irradiance_cache::sampler::Pcg32;

/// A smooth dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// Index of refraction inside (behind the front face).
    pub int_ior: f32,
    /// Index of refraction outside.
    pub ext_ior: f32,
}

/// A direction drawn from a [`Dielectric`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricSample {
    /// The new direction (unit, pointing away from the surface).
    pub direction: Vec3,
    /// Whether it is the mirror reflection (else the refraction).
    pub reflected: bool,
    /// The Fresnel reflectance at this incidence (1 under total internal reflection).
    pub fresnel: f32,
}

/// Unpolarised Fresnel reflectance for light arriving at cos θ_i ∈ \[0, 1\] from the medium of
/// index `eta_i` onto the medium of index `eta_t`; 1 under total internal reflection.
pub fn fresnel_dielectric(cos_i: f32, eta_i: f32, eta_t: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    let f = 0.5 * (rs * rs + rp * rp);
    if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// The refraction of `wo` (unit, towards the viewer) through a surface of unit normal `n` on
/// `wo`'s side, for the index ratio `eta` = η_i/η_t; `None` under total internal reflection.
pub fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(n).clamp(0.0, 1.0);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo * eta + n * (eta * cos_i - cos_t)).normalize())
}

impl Dielectric {
    /// An interface of `int_ior` inside and `ext_ior` outside; non-finite or non-positive
    /// indices become 1 (no interface).
    pub fn new(int_ior: f32, ext_ior: f32) -> Self {
        let valid = |v: f32| if v.is_finite() && v > 0.0 { v } else { 1.0 };
        Self {
            int_ior: valid(int_ior),
            ext_ior: valid(ext_ior),
        }
    }

    /// The indices (η_i, η_t) seen from a ray arriving on the front (outside) or back face.
    fn indices(&self, front_face: bool) -> (f32, f32) {
        if front_face {
            (self.ext_ior, self.int_ior)
        } else {
            (self.int_ior, self.ext_ior)
        }
    }

    /// Draws reflection or refraction of `wo` (unit, towards the viewer) at a surface of unit
    /// normal `n` on `wo`'s side, hit from the front face or not; `u` uniform in \[0, 1).
    pub fn sample(&self, wo: Vec3, n: Vec3, front_face: bool, u: f32) -> DielectricSample {
        let (eta_i, eta_t) = self.indices(front_face);
        let cos_i = wo.dot(n);
        let fresnel = fresnel_dielectric(cos_i, eta_i, eta_t);
        let mirror = n * (2.0 * cos_i) - wo;
        let refracted = (u >= fresnel)
            .then(|| refract(wo, n, eta_i / eta_t))
            .flatten();
        match refracted {
            Some(direction) => DielectricSample {
                direction,
                reflected: false,
                fresnel,
            },
            None => DielectricSample {
                direction: mirror,
                reflected: true,
                fresnel,
            },
        }
    }

    /// [`sample`](Self::sample) with a number drawn from `rng`.
    pub fn sample_with(
        &self,
        wo: Vec3,
        n: Vec3,
        front_face: bool,
        rng: &mut Pcg32,
    ) -> DielectricSample {
        self.sample(wo, n, front_face, rng.next_f32())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snell_holds_for_refraction() {
        let n = Vec3::Z;
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let t = refract(wo, n, 1.0 / 1.5).unwrap();
        let sin_i = 0.6;
        let sin_t = (1.0 - t.z * t.z).sqrt();
        assert!((sin_i - 1.5 * sin_t).abs() < 1e-5);
        assert!(
            t.z < 0.0 && t.x < 0.0,
            "the ray goes through, bent towards −n: {t}"
        );
    }
}
