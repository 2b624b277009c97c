//! A reader for the subset of Mitsuba 0.5 scene XML that scenes like Veach Ajar and the
//! Modern Hall use.
//!
//! Understood:
//! * `<sensor type="perspective">`: `fov` with `fovAxis` (x by default, as in Mitsuba 0.5),
//!   `toWorld` and the film's `width`/`height`. Mitsuba looks along the camera's +z with +y
//!   up, so eye = M·(0,0,0,1), view direction = M·ẑ, up = M·ŷ. The tracer's fov is vertical:
//!   for `fovAxis` x it is 2 atan(tan(fov/2) · h/w) at the film's aspect ratio.
//! * `<transform>`: `matrix` (16 values, row-major), `translate`, `scale`, `rotate` and
//!   `lookat`, each applied after the ones before it (T ← op · T), as in Mitsuba.
//! * `<bsdf>` (`bsdf.rs`): `twosided` (the tracer's surfaces are two-sided anyway),
//!   `diffuse` (`reflectance` as `rgb`, `spectrum`, or a texture), `plastic`/`roughplastic`
//!   (Kd = `diffuseReflectance` under a normalized Phong lobe of Ks = sR · F₀, F₀ =
//!   ((η − 1)/(η + 1))² for η = intIOR/extIOR, 0.04 at 1.5), `conductor`/`roughconductor`
//!   (Ks = sR · F₀ per channel with F₀ = ((η − 1)² + k²) / ((η + 1)² + k²), η and k relative
//!   to `extEta`; as a normalized Phong lobe with [`Conductors::Glossy`], the default for XML
//!   files, or as a Lambertian surface of that albedo with [`Conductors::Diffuse`]),
//!   `dielectric`/`roughdielectric` (smooth glass of `intIOR`/`extIOR`, see
//!   [`crate::dielectric`]). A rough lobe of roughness α becomes a Phong lobe of exponent
//!   n = 2/α² − 2 (Walter et al. 2007, eq. 22). Anything else becomes white diffuse 0.8,
//!   with a warning.
//! * Textures: a `bitmap` is decoded ([`crate::texture::Texture`], 8-bit values as sRGB,
//!   bilinear, repeating) and looked up at the hit's uv; a bitmap whose file is missing
//!   becomes the plain colour [`bitmap_colour`] (Veach Ajar's images are not shipped), a
//!   `checkerboard` its two colours' mean.
//! * `<shape>` (`shape.rs`): `obj` (a file relative to the XML, loaded with
//!   [`load_obj`](crate::scene::obj::load_obj), uv from `vt`), `rectangle` (\[−1, 1\]² in
//!   the z = 0 plane, front +z) and `disk` (the unit disk in z = 0, front +z, as a fan of
//!   [`DISK_SEGMENTS`] triangles of area π), each with `toWorld`, a `<ref id>` or inline
//!   `<bsdf>`, an `area` emitter's `radiance`, and the flags `faceNormals` (drop the OBJ's
//!   `vn` normals) and `flipNormals`. Positions go through M, normals through M⁻ᵀ; a
//!   mirroring M (det < 0) reverses the winding so the front face (the emitting side) keeps
//!   its orientation. Missing OBJ files and other shape types are skipped with a warning.
//!
//! # What is approximated
//! The loader collects what it renders differently from Mitsuba and reports it once, as one
//! warning starting with [`APPROXIMATED`], for the BSDFs the shapes use: microfacet lobes
//! (GGX, Beckmann) as normalized Phong lobes with a constant Fresnel weight F₀ (no rise at
//! grazing angles); `roughplastic`'s `nonlinear` internal scattering and the coating's
//! attenuation of Kd; conductors' spectral η, k taken per RGB channel; media (e.g. a glass's
//! interior, even commented out in the XML) not rendered: glass is clear. The integrator's
//! `maxDepth` and the sampler are not read (the tracer's own settings apply).

mod bsdf;
mod shape;
mod xml;

use std::collections::HashMap;
use std::path::Path;

use irradiance_cache::glam::{Mat4, Vec3};

use crate::camera::CameraPose;
use crate::scene::{SceneData, SceneFormat};

pub use bsdf::{APPROXIMATED, bitmap_colour, conductor_f0, dielectric_f0, phong_exponent};
pub use shape::{DISK_SEGMENTS, unit_disk};
pub use xml::{Element, parse_xml};

use bsdf::BsdfContext;
use xml::parse_numbers;
use xml::parse_vec3_attribute;

/// Mitsuba 0.5 XML ([`load_mitsuba`]) with its conductors loaded as the field says.
#[derive(Clone, Copy, Debug, Default)]
pub struct Mitsuba(pub Conductors);

impl SceneFormat for Mitsuba {
    fn load(&self, path: &Path) -> Result<(SceneData, Vec<String>), String> {
        load_mitsuba(path, self.0)
    }
}

/// How rough conductors (metals) are loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Conductors {
    /// Lambertian of the conductor's albedo sR · F0: the scene stays purely diffuse.
    #[default]
    Diffuse,
    /// A normalized Phong lobe Ks = sR · F0, n = 2/α² − 2.
    Glossy,
}

/// A `<transform>` element as a matrix.
fn transform(t: &Element) -> Result<Mat4, String> {
    let mut m = Mat4::IDENTITY;
    for op in &t.children {
        let op_matrix = match op.name.as_str() {
            "matrix" => {
                let v = op
                    .attribute("value")
                    .and_then(parse_numbers)
                    .filter(|v| v.len() == 16)
                    .ok_or("a <matrix> needs 16 values")?;
                // Row-major in the file; glam reads column-major.
                Mat4::from_cols_slice(&v).transpose()
            }
            "translate" => Mat4::from_translation(xyz(op, 0.0)),
            "scale" => match op.attribute("value").and_then(|v| v.trim().parse().ok()) {
                Some(s) => Mat4::from_scale(Vec3::splat(s)),
                None => Mat4::from_scale(xyz(op, 1.0)),
            },
            "rotate" => {
                let angle: f32 = op
                    .attribute("angle")
                    .and_then(|a| a.trim().parse().ok())
                    .unwrap_or(0.0);
                Mat4::from_axis_angle(xyz(op, 0.0).normalize_or(Vec3::Y), angle.to_radians())
            }
            "lookat" => {
                let origin = parse_vec3_attribute(op, "origin").ok_or("lookat needs origin")?;
                let target = parse_vec3_attribute(op, "target").ok_or("lookat needs target")?;
                let up = parse_vec3_attribute(op, "up").unwrap_or(Vec3::Y);
                // Mitsuba: columns (left, up', dir, origin), left = up × dir.
                let dir = (target - origin).normalize();
                let left = up.cross(dir).normalize();
                let new_up = dir.cross(left);
                Mat4::from_cols(
                    left.extend(0.0),
                    new_up.extend(0.0),
                    dir.extend(0.0),
                    origin.extend(1.0),
                )
            }
            other => return Err(format!("unsupported transform <{other}>")),
        };
        m = op_matrix * m;
    }
    Ok(m)
}

/// The `x`, `y`, `z` attributes of a transform operation, `default` where absent.
fn xyz(e: &Element, default: f32) -> Vec3 {
    let c = |n: &str| {
        e.attribute(n)
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(default)
    };
    Vec3::new(c("x"), c("y"), c("z"))
}

pub(super) fn to_world(e: &Element) -> Result<Mat4, String> {
    e.children_named("transform")
        .find(|t| t.attribute("name") == Some("toWorld"))
        .map_or(Ok(Mat4::IDENTITY), transform)
}

/// Loads a Mitsuba 0.5 XML scene (see the module docs) with its camera and film aspect.
///
/// The warnings end with one [`APPROXIMATED`] note of what renders differently from Mitsuba,
/// if anything does.
///
/// # Errors
/// A message if the XML cannot be read or parsed, or a transform is malformed. Missing
/// meshes and unsupported elements are warnings.
pub fn load_mitsuba(
    path: &Path,
    conductors: Conductors,
) -> Result<(SceneData, Vec<String>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let root = parse_xml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if root.name != "scene" {
        return Err(format!(
            "{}: the root element is not <scene>",
            path.display()
        ));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut ctx = BsdfContext::new(dir, conductors);
    let (mut warnings, mut notes) = (Vec::new(), Vec::new());
    let mut data = SceneData {
        name: scene_name(path),
        ..SceneData::default()
    };
    let mut by_id: HashMap<String, u32> = HashMap::new();
    // Warnings and notes of named bsdfs, reported only if a shape uses them.
    let mut unused: HashMap<String, (Vec<String>, Vec<String>)> = HashMap::new();

    for e in &root.children {
        match e.name.as_str() {
            "sensor" => {
                let (camera, resolution) = sensor(e)?;
                data.camera = Some(camera);
                data.resolution = Some(resolution);
            }
            "bsdf" => {
                let id = e.attribute("id").unwrap_or("bsdf").to_owned();
                let (mut own_warnings, mut own_notes) = (Vec::new(), Vec::new());
                let material = bsdf::bsdf(e, &id, &mut ctx, &mut own_notes, &mut own_warnings);
                data.materials.push(material);
                by_id.insert(id.clone(), data.materials.len() as u32 - 1);
                unused.insert(id, (own_warnings, own_notes));
            }
            "shape" => {
                let reference = e
                    .children_named("ref")
                    .next()
                    .and_then(|r| r.attribute("id"));
                if let Some((w, n)) = reference.and_then(|id| unused.remove(id)) {
                    warnings.extend(w);
                    notes.extend(n);
                }
                shape::shape(e, &mut ctx, &mut data, &by_id, &mut notes, &mut warnings)?;
            }
            "integrator" => {}
            other => warnings.push(format!("<{other}> ignored")),
        }
    }
    if data.triangles.is_empty() {
        return Err(format!("{}: no triangles", path.display()));
    }
    if text.contains("<medium") {
        notes.push("participating media not rendered (glass interiors are clear)".into());
    }
    if let Some(note) = approximation_note(notes) {
        warnings.push(note);
    }
    Ok((data, warnings))
}

/// The scene's name: the file's stem, or its folder's name for a file called `scene.xml`
/// (`examples/scenes/modern-hall/scene.xml` is `modern-hall`).
pub fn scene_name(path: &Path) -> String {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    let folder = path.canonicalize().ok().and_then(|p| {
        p.parent()?
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
    });
    match (stem, folder) {
        (Some(stem), Some(folder)) if stem == "scene" => folder,
        (Some(stem), _) => stem,
        (None, _) => "mitsuba".to_owned(),
    }
}

/// The notes, each once in the order first seen, as one [`APPROXIMATED`] warning.
fn approximation_note(notes: Vec<String>) -> Option<String> {
    let mut distinct: Vec<String> = Vec::new();
    for n in notes {
        if !distinct.contains(&n) {
            distinct.push(n);
        }
    }
    (!distinct.is_empty()).then(|| format!("{APPROXIMATED}{}", distinct.join("; ")))
}

/// The camera of a `<sensor>` and its film size.
fn sensor(e: &Element) -> Result<(CameraPose, (u32, u32)), String> {
    let film = e.children_named("film").next();
    let size = |name: &str, default: f32| film.and_then(|f| f.float(name)).unwrap_or(default);
    let (w, h) = (size("width", 768.0), size("height", 576.0));
    let fov = e.float("fov").unwrap_or(50.0).to_radians();
    let tan_half = (0.5 * fov).tan();
    // tan of the vertical half-angle.
    let vertical = match e.string("fovAxis").unwrap_or("x") {
        "y" => tan_half,
        "diagonal" => tan_half * h / (w * w + h * h).sqrt(),
        "smaller" if h < w => tan_half,
        "larger" if h > w => tan_half,
        _ => tan_half * h / w,
    };
    let m = to_world(e)?;
    let eye = m.transform_point3(Vec3::ZERO);
    let forward = m.transform_vector3(Vec3::Z).normalize();
    let up = m.transform_vector3(Vec3::Y).normalize();
    Ok((
        CameraPose {
            eye,
            target: eye + forward,
            up,
            fov_degrees: 2.0 * vertical.atan().to_degrees(),
        },
        (w as u32, h as u32),
    ))
}
