//! Materials and their BSDF: a Lambertian lobe, a normalized Phong lobe, emission.
//!
//! * Lambertian (Kd): f_d = Kd / π.
//! * Glossy (Ks, Ns): the modified Phong BRDF normalized for energy conservation
//!   (Lafortune & Willems 1994), f_s(ωo, ωi) = Ks · (n + 2)/(2π) · cosⁿ α, α the angle
//!   between ωi and the mirror direction of ωo. Its directional albedo never exceeds Ks.
//! * Emission (Ke): one-sided, leaving the front face (the side the winding's normal
//!   points to), radiance Ke.
//! * Texture: Kd may come from a bitmap [`Texture`] looked up at the hit's uv
//!   ([`Material::diffuse_at`]); `diffuse` then holds the texture's mean, for surfaces without
//!   uv and for the decisions made per material (whether it has a diffuse lobe).
//! * Glass ([`Dielectric`]): a delta BSDF drawn by the integrators' path walk itself; its
//!   [`Bsdf`] is black (no diffuse or glossy lobe), so next-event estimation, MIS and the
//!   cache skip it.
//!
//! Kd + Ks is scaled down per channel where it exceeds 1 so that no material creates energy.

use std::sync::Arc;

use irradiance_cache::glam::{Vec2, Vec3};
use irradiance_cache::sampler::Pcg32;

use crate::dielectric::Dielectric;
use crate::sampling::{
    Frame, cosine_hemisphere, cosine_hemisphere_pdf, luminance, next_2d, phong_lobe,
    phong_lobe_pdf, reflect,
};
use crate::texture::Texture;

/// A surface material (the MTL subset the tracer understands).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Lambertian reflectance Kd.
    pub diffuse: Vec3,
    /// Glossy reflectance Ks (zero: no glossy lobe).
    pub specular: Vec3,
    /// Phong exponent Ns.
    pub exponent: f32,
    /// Emitted radiance Ke.
    pub emission: Vec3,
    /// A bitmap for Kd, looked up at the hit's uv (`diffuse` is then its mean).
    pub diffuse_texture: Option<Arc<Texture>>,
    /// Smooth glass: the material is a delta BSDF (its other lobes are ignored).
    pub dielectric: Option<Dielectric>,
}

impl Material {
    /// A Lambertian material.
    pub fn diffuse(name: &str, kd: Vec3) -> Self {
        Self {
            name: name.to_owned(),
            diffuse: kd,
            specular: Vec3::ZERO,
            exponent: 0.0,
            emission: Vec3::ZERO,
            diffuse_texture: None,
            dielectric: None,
        }
    }

    /// Smooth glass of `int_ior` inside (behind the front face) and `ext_ior` outside.
    pub fn glass(name: &str, int_ior: f32, ext_ior: f32) -> Self {
        Self {
            dielectric: Some(Dielectric::new(int_ior, ext_ior)),
            ..Self::diffuse(name, Vec3::ZERO)
        }
    }

    /// The same material with Kd from `texture` (and `diffuse` its mean, kept with Ks ≤ 1).
    pub fn with_diffuse_texture(mut self, texture: Arc<Texture>) -> Self {
        self.diffuse = texture.mean();
        self.diffuse_texture = Some(texture);
        self.energy_conserving()
    }

    /// Kd at texture coordinates `uv`: the texture's value there (clamped to \[0, 1\] and to
    /// 1 − Ks per channel), or `diffuse` without a texture or uv.
    pub fn diffuse_at(&self, uv: Option<Vec2>) -> Vec3 {
        match (&self.diffuse_texture, uv) {
            (Some(t), Some(uv)) => {
                let kd = t.lookup(uv);
                let kd = Vec3::select(kd.is_finite_mask(), kd, Vec3::ZERO);
                kd.clamp(Vec3::ZERO, Vec3::ONE - self.specular)
            }
            _ => self.diffuse,
        }
    }

    /// A Lambertian + normalized-Phong material (Kd + Ks rescaled to at most 1).
    pub fn glossy(name: &str, kd: Vec3, ks: Vec3, exponent: f32) -> Self {
        Self {
            specular: ks,
            exponent,
            ..Self::diffuse(name, kd)
        }
        .energy_conserving()
    }

    /// An emitter of radiance `ke` with reflectance `kd`.
    pub fn emitter(name: &str, kd: Vec3, ke: Vec3) -> Self {
        Self {
            emission: ke,
            ..Self::diffuse(name, kd)
        }
    }

    /// The default for faces without a material: white (0.8) diffuse.
    pub fn default_white() -> Self {
        Self::diffuse("default", Vec3::splat(0.8))
    }

    /// The same material with Kd and Ks clamped to \[0, 1\] and scaled so Kd + Ks ≤ 1 per
    /// channel, and a finite exponent ≥ 0.
    pub fn energy_conserving(mut self) -> Self {
        let sanitize =
            |v: Vec3| Vec3::select(v.is_finite_mask(), v, Vec3::ZERO).clamp(Vec3::ZERO, Vec3::ONE);
        self.diffuse = sanitize(self.diffuse);
        self.specular = sanitize(self.specular);
        let sum = self.diffuse + self.specular;
        let scale = Vec3::select(sum.cmpgt(Vec3::ONE), Vec3::ONE / sum, Vec3::ONE);
        self.diffuse *= scale;
        self.specular *= scale;
        self.exponent = if self.exponent.is_finite() {
            self.exponent.max(0.0)
        } else {
            0.0
        };
        self.emission =
            Vec3::select(self.emission.is_finite_mask(), self.emission, Vec3::ZERO).max(Vec3::ZERO);
        self
    }

    /// Whether the material has a Lambertian lobe.
    pub fn has_diffuse(&self) -> bool {
        self.diffuse.max_element() > 0.0
    }

    /// Whether the material has a glossy lobe.
    pub fn is_glossy(&self) -> bool {
        self.specular.max_element() > 0.0
    }

    /// Whether the material is smooth glass.
    pub fn is_dielectric(&self) -> bool {
        self.dielectric.is_some()
    }

    /// Whether the material emits light.
    pub fn is_emissive(&self) -> bool {
        self.emission.max_element() > 0.0
    }
}

/// Which lobes of a BSDF take part in an evaluation or a sampling decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lobes {
    pub diffuse: bool,
    pub glossy: bool,
}

impl Lobes {
    pub const ALL: Self = Self {
        diffuse: true,
        glossy: true,
    };
    pub const DIFFUSE: Self = Self {
        diffuse: true,
        glossy: false,
    };
    pub const GLOSSY: Self = Self {
        diffuse: false,
        glossy: true,
    };
    pub const NONE: Self = Self {
        diffuse: false,
        glossy: false,
    };

    /// The lobes in both sets.
    pub fn and(self, other: Self) -> Self {
        Self {
            diffuse: self.diffuse && other.diffuse,
            glossy: self.glossy && other.glossy,
        }
    }
}

/// A direction drawn from a [`Bsdf`].
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// The incident direction ωi (world space, unit, pointing away from the surface).
    pub direction: Vec3,
    /// f(ωo, ωi) · cos θi / p(ωi): the throughput factor.
    pub weight: Vec3,
    /// p(ωi), solid-angle density of the lobe mixture that drew it.
    pub pdf: f32,
}

/// The BSDF at a shading point: the material's lobes in the frame of the shading normal,
/// for one outgoing direction.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    frame: Frame,
    wo: Vec3,
    diffuse: Vec3,
    specular: Vec3,
    exponent: f32,
    /// The mirror direction of ωo: the glossy lobe's axis.
    mirror: Vec3,
}

impl Bsdf {
    /// The BSDF of `material` at texture coordinates `uv` and shading normal `normal` (unit,
    /// on the side of `wo`) seen from `wo` (unit, pointing away from the surface), restricted
    /// to `lobes`. Glass has neither lobe: its BSDF is black.
    pub fn new(
        material: &Material,
        uv: Option<Vec2>,
        normal: Vec3,
        wo: Vec3,
        lobes: Lobes,
    ) -> Self {
        let opaque = !material.is_dielectric();
        Self {
            frame: Frame::new(normal),
            wo,
            diffuse: if lobes.diffuse && opaque {
                material.diffuse_at(uv)
            } else {
                Vec3::ZERO
            },
            specular: if lobes.glossy && opaque {
                material.specular
            } else {
                Vec3::ZERO
            },
            exponent: material.exponent,
            mirror: reflect(wo, normal),
        }
    }

    /// The lobes this BSDF actually has.
    pub fn lobes(&self) -> Lobes {
        Lobes {
            diffuse: self.diffuse.max_element() > 0.0,
            glossy: self.specular.max_element() > 0.0,
        }
    }

    /// Whether it reflects nothing.
    pub fn is_black(&self) -> bool {
        self.lobes() == Lobes::NONE
    }

    /// Kd, the Lambertian albedo (zero if the diffuse lobe is excluded).
    pub fn diffuse_albedo(&self) -> Vec3 {
        self.diffuse
    }

    /// The probability of drawing from the diffuse lobe when sampling `lobes`: in proportion
    /// to the lobes' luminance albedos.
    fn diffuse_probability(&self, lobes: Lobes) -> f32 {
        let lobes = lobes.and(self.lobes());
        let d = if lobes.diffuse {
            luminance(self.diffuse).max(1e-6)
        } else {
            0.0
        };
        let s = if lobes.glossy {
            luminance(self.specular).max(1e-6)
        } else {
            0.0
        };
        if d + s > 0.0 { d / (d + s) } else { 0.0 }
    }

    /// f(ωo, ωi) of the lobes in `lobes` (without the cosine). Zero below the surface.
    pub fn eval(&self, wi: Vec3, lobes: Lobes) -> Vec3 {
        let cos_i = wi.dot(self.frame.normal);
        if cos_i <= 0.0 {
            return Vec3::ZERO;
        }
        let mut f = Vec3::ZERO;
        if lobes.diffuse {
            f += self.diffuse * std::f32::consts::FRAC_1_PI;
        }
        if lobes.glossy && self.specular.max_element() > 0.0 {
            let cos_alpha = wi.dot(self.mirror);
            if cos_alpha > 0.0 {
                let n = self.exponent;
                f += self.specular * ((n + 2.0) / std::f32::consts::TAU * cos_alpha.powf(n));
            }
        }
        f
    }

    /// The density with which [`sample`](Self::sample)`(lobes)` draws `wi`: the lobe mixture
    /// p = P_d · cos θ/π + (1 − P_d) · (n + 1)/(2π) cosⁿ α.
    pub fn pdf(&self, wi: Vec3, lobes: Lobes) -> f32 {
        let lobes = lobes.and(self.lobes());
        if lobes == Lobes::NONE || wi.dot(self.frame.normal) <= 0.0 {
            return 0.0;
        }
        let pd = self.diffuse_probability(lobes);
        let mut p = 0.0;
        if lobes.diffuse {
            p += pd * cosine_hemisphere_pdf(wi.dot(self.frame.normal));
        }
        if lobes.glossy {
            p += (1.0 - pd) * phong_lobe_pdf(wi.dot(self.mirror), self.exponent);
        }
        p
    }

    /// Draws ωi from the mixture of `lobes`; `None` if nothing is drawn (no lobe, or a glossy
    /// direction below the surface).
    pub fn sample(&self, lobes: Lobes, rng: &mut Pcg32) -> Option<BsdfSample> {
        let lobes = lobes.and(self.lobes());
        if lobes == Lobes::NONE {
            return None;
        }
        let pd = self.diffuse_probability(lobes);
        let u = next_2d(rng);
        let wi = if rng.next_f32() < pd {
            self.frame.to_world(cosine_hemisphere(u))
        } else {
            Frame::new(self.mirror).to_world(phong_lobe(u, self.exponent))
        };
        let cos_i = wi.dot(self.frame.normal);
        let pdf = self.pdf(wi, lobes);
        if cos_i <= 0.0 || pdf <= 0.0 || pdf.is_nan() {
            return None;
        }
        let weight = self.eval(wi, lobes) * (cos_i / pdf);
        Some(BsdfSample {
            direction: wi,
            weight,
            pdf,
        })
    }

    /// ωo, the direction towards the viewer.
    pub fn outgoing(&self) -> Vec3 {
        self.wo
    }

    /// The shading normal.
    pub fn normal(&self) -> Vec3 {
        self.frame.normal
    }
}
