//! Mitsuba BSDFs as the tracer's materials (see the module docs of [`super`]), and their
//! textures.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use irradiance_cache::glam::Vec3;

use super::Conductors;
use super::xml::Element;
use crate::material::Material;
use crate::texture::Texture;

/// The start of every approximation note: what the tracer renders differently from Mitsuba.
/// The loader merges the notes of the BSDFs a scene uses into one warning with this prefix.
pub const APPROXIMATED: &str = "approximated: ";

/// What BSDFs read besides their element: the scene's folder (texture files are relative to
/// it), how conductors load, and the textures decoded so far (each file once).
pub(super) struct BsdfContext<'a> {
    pub dir: &'a Path,
    pub conductors: Conductors,
    pub textures: HashMap<PathBuf, Arc<Texture>>,
}

impl<'a> BsdfContext<'a> {
    pub fn new(dir: &'a Path, conductors: Conductors) -> Self {
        Self {
            dir,
            conductors,
            textures: HashMap::new(),
        }
    }
}

/// A reflectance property: a plain colour or a decoded bitmap.
enum Reflectance {
    Colour(Vec3),
    Bitmap(Arc<Texture>),
}

/// The plain colour standing in for a bitmap texture whose file is not there: for Veach
/// Ajar's three textures a colour chosen by eye for the material they depict (the images are
/// not shipped), else grey 0.5.
pub fn bitmap_colour(filename: &str) -> Vec3 {
    let file = filename.rsplit(['/', '\\']).next().unwrap_or(filename);
    match file {
        // An oil landscape: greens, blue sky, brown foreground.
        "landscape-with-a-lake.jpg" => Vec3::new(0.32, 0.34, 0.28),
        // The table's light wood.
        "Good Textures_005844.jpg" => Vec3::new(0.50, 0.36, 0.22),
        // Cherry wood of the door.
        "cherry-wood-texture.jpg" => Vec3::new(0.42, 0.20, 0.10),
        _ => Vec3::splat(0.5),
    }
}

/// A colour property: `rgb`, `srgb`, `spectrum` or `float` (textures become their mean).
fn colour(
    e: &Element,
    name: &str,
    ctx: &mut BsdfContext<'_>,
    notes: &mut Vec<String>,
) -> Option<Vec3> {
    match reflectance(e, name, ctx, notes)? {
        Reflectance::Colour(c) => Some(c),
        Reflectance::Bitmap(t) => Some(t.mean()),
    }
}

/// A reflectance property, decoding a `bitmap` texture's file (see [`Texture`]).
fn reflectance(
    e: &Element,
    name: &str,
    ctx: &mut BsdfContext<'_>,
    notes: &mut Vec<String>,
) -> Option<Reflectance> {
    let p = e.property(name)?;
    match p.name.as_str() {
        "texture" => Some(texture(p, ctx, notes)),
        _ => e.plain_colour(name).map(Reflectance::Colour),
    }
}

/// A `<texture>`: a decoded `bitmap`, or a plain colour (a `checkerboard` its two colours'
/// mean, a missing or undecodable bitmap [`bitmap_colour`]).
fn texture(t: &Element, ctx: &mut BsdfContext<'_>, notes: &mut Vec<String>) -> Reflectance {
    match t.attribute("type") {
        Some("bitmap") => {
            let filename = t.string("filename").unwrap_or("");
            let path = ctx.dir.join(filename);
            if let Some(texture) = ctx.textures.get(&path) {
                return Reflectance::Bitmap(Arc::clone(texture));
            }
            match Texture::load(&path) {
                Ok(texture) => {
                    let texture = Arc::new(texture);
                    ctx.textures.insert(path, Arc::clone(&texture));
                    Reflectance::Bitmap(texture)
                }
                Err(_) => {
                    notes.push("bitmap textures whose file is missing as a plain colour".into());
                    Reflectance::Colour(bitmap_colour(filename))
                }
            }
        }
        Some("checkerboard") => {
            let mut c = |name, default| colour(t, name, ctx, notes).unwrap_or(default);
            let (a, b) = (c("color0", Vec3::splat(0.4)), c("color1", Vec3::splat(0.2)));
            notes.push("checkerboard textures as their two colours' mean".into());
            Reflectance::Colour(0.5 * (a + b))
        }
        other => {
            notes.push(format!("texture type {other:?} as grey 0.5"));
            Reflectance::Colour(Vec3::splat(0.5))
        }
    }
}

/// Normal-incidence Fresnel reflectance of a conductor, per channel:
/// F₀ = ((η − 1)² + k²) / ((η + 1)² + k²).
pub fn conductor_f0(eta: Vec3, k: Vec3) -> Vec3 {
    let one = Vec3::ONE;
    ((eta - one) * (eta - one) + k * k) / ((eta + one) * (eta + one) + k * k)
}

/// Normal-incidence Fresnel reflectance of a dielectric interface of relative index η:
/// F₀ = ((η − 1)/(η + 1))², 0.04 for η = 1.5.
pub fn dielectric_f0(eta: f32) -> f32 {
    ((eta - 1.0) / (eta + 1.0)).powi(2)
}

/// The normalized Phong exponent matching a microfacet roughness α: n = 2/α² − 2 (Walter et
/// al. 2007, eq. 22, Beckmann α ↔ Phong n), clamped to \[1, 10⁴\].
pub fn phong_exponent(alpha: f32) -> f32 {
    (2.0 / (alpha * alpha).max(1e-4) - 2.0).clamp(1.0, 1e4)
}

/// A numeric index of refraction (named materials such as "bk7" take `default`).
fn ior(e: &Element, name: &str, default: f32) -> f32 {
    e.float(name)
        .filter(|v| v.is_finite() && *v > 0.0)
        .unwrap_or(default)
}

/// A `<bsdf>` as a material (see the module docs); `notes` gets what is approximated,
/// `warnings` what is not supported.
pub(super) fn bsdf(
    e: &Element,
    name: &str,
    ctx: &mut BsdfContext<'_>,
    notes: &mut Vec<String>,
    warnings: &mut Vec<String>,
) -> Material {
    let kind = e.attribute("type").unwrap_or("");
    match kind {
        "twosided" => match e.children_named("bsdf").next() {
            Some(inner) => bsdf(inner, name, ctx, notes, warnings),
            None => Material::default_white(),
        },
        "diffuse" | "roughdiffuse" => {
            if kind == "roughdiffuse" {
                notes.push("roughdiffuse (Oren–Nayar) as Lambertian".into());
            }
            textured(Material::diffuse, name, e, "reflectance", ctx, notes)
        }
        "plastic" | "roughplastic" => plastic(e, name, ctx, notes),
        "conductor" | "roughconductor" => conductor(e, name, ctx, notes),
        "dielectric" | "roughdielectric" => {
            if kind == "roughdielectric" {
                notes.push("roughdielectric as smooth glass".into());
            }
            Material::glass(name, ior(e, "intIOR", 1.5046), ior(e, "extIOR", 1.000277))
        }
        other => {
            warnings.push(format!(
                "bsdf '{name}' of type '{other}' is not supported: white diffuse 0.8"
            ));
            Material::diffuse(name, Vec3::splat(0.8))
        }
    }
}

/// `make(name, Kd)` with Kd from the property `property` (default 0.5), textured if a bitmap.
fn textured(
    make: impl FnOnce(&str, Vec3) -> Material,
    name: &str,
    e: &Element,
    property: &str,
    ctx: &mut BsdfContext<'_>,
    notes: &mut Vec<String>,
) -> Material {
    match reflectance(e, property, ctx, notes) {
        Some(Reflectance::Bitmap(t)) => make(name, t.mean()).with_diffuse_texture(t),
        Some(Reflectance::Colour(c)) => make(name, c),
        None => make(name, Vec3::splat(0.5)),
    }
}

/// `plastic`/`roughplastic`: the (textured) diffuse base under a glossy lobe standing in for
/// the coating: Ks = sR · F₀(intIOR/extIOR), n = 2/α² − 2.
fn plastic(
    e: &Element,
    name: &str,
    ctx: &mut BsdfContext<'_>,
    notes: &mut Vec<String>,
) -> Material {
    let eta = ior(e, "intIOR", 1.49) / ior(e, "extIOR", 1.000277);
    let alpha = match e.attribute("type") {
        Some("plastic") => 0.0,
        _ => e.float("alpha").unwrap_or(0.1),
    };
    let ks = colour(e, "specularReflectance", ctx, notes).unwrap_or(Vec3::ONE) * dielectric_f0(eta);
    notes.push(
        "roughplastic's GGX/Beckmann coating as a normalized Phong lobe (n = 2/α² − 2, Ks = F₀ \
         at normal incidence, no Fresnel rise at grazing angles) over Kd, Kd + Ks ≤ 1"
            .into(),
    );
    if e.boolean("nonlinear") {
        notes.push("roughplastic's `nonlinear` internal scattering (Kd taken as is)".into());
    }
    let n = phong_exponent(alpha);
    textured(
        |name, kd| Material::glossy(name, kd, ks, n),
        name,
        e,
        "diffuseReflectance",
        ctx,
        notes,
    )
}

/// `conductor`/`roughconductor`: Ks = sR · F₀(η, k) (η, k relative to `extEta`), as a Phong
/// lobe of n = 2/α² − 2 or, with [`Conductors::Diffuse`], a Lambertian surface of that albedo.
fn conductor(
    e: &Element,
    name: &str,
    ctx: &mut BsdfContext<'_>,
    notes: &mut Vec<String>,
) -> Material {
    let ext = e.float("extEta").unwrap_or(1.0).max(1e-3);
    // Mitsuba's default conductor is copper.
    let eta = colour(e, "eta", ctx, notes).unwrap_or(Vec3::new(0.2004, 0.9240, 1.1022)) / ext;
    let k = colour(e, "k", ctx, notes).unwrap_or(Vec3::new(3.9129, 2.4528, 2.1421)) / ext;
    let albedo =
        colour(e, "specularReflectance", ctx, notes).unwrap_or(Vec3::ONE) * conductor_f0(eta, k);
    let alpha = match e.attribute("type") {
        Some("conductor") => 0.0,
        _ => e.float("alpha").unwrap_or(0.1),
    };
    match ctx.conductors {
        Conductors::Diffuse => {
            notes.push("conductors as Lambertian surfaces of albedo sR · F₀".into());
            Material::diffuse(name, albedo)
        }
        Conductors::Glossy => {
            notes.push(
                "roughconductor's GGX/Beckmann lobe as a normalized Phong lobe (n = 2/α² − 2) of \
                 Ks = sR · F₀(η, k) per RGB channel (the Fresnel term at normal incidence)"
                    .into(),
            );
            Material::glossy(name, Vec3::ZERO, albedo, phong_exponent(alpha))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_at_normal_incidence() {
        assert!((dielectric_f0(1.5) - 0.04).abs() < 1e-6);
        // A perfect conductor (k → ∞) reflects everything; η = 1, k = 0 nothing.
        assert!(conductor_f0(Vec3::ONE, Vec3::splat(1e4)).min_element() > 0.999);
        assert_eq!(conductor_f0(Vec3::ONE, Vec3::ZERO), Vec3::ZERO);
        assert!((phong_exponent(0.1) - 198.0).abs() < 1e-3);
        assert_eq!(phong_exponent(0.0), 1e4);
    }
}
