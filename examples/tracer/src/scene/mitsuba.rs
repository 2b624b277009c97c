//! A reader for the subset of Mitsuba 0.5 scene XML that scenes like Veach Ajar use.
//!
//! Understood:
//! * `<sensor type="perspective">`: `fov` with `fovAxis` (x by default, as in Mitsuba 0.5),
//!   `toWorld` and the film's `width`/`height`. Mitsuba looks along the camera's +z with +y
//!   up, so eye = M·(0,0,0,1), view direction = M·ẑ, up = M·ŷ. The tracer's fov is vertical:
//!   for `fovAxis` x it is 2 atan(tan(fov/2) · h/w) at the film's aspect ratio.
//! * `<transform>`: `matrix` (16 values, row-major), `translate`, `scale`, `rotate` and
//!   `lookat`, each applied after the ones before it (T ← op · T), as in Mitsuba.
//! * `<bsdf>`: `twosided` (the tracer's surfaces are two-sided anyway), `diffuse`
//!   (`reflectance` as `rgb`, `spectrum`, or a texture), `conductor`/`roughconductor`,
//!   `plastic`/`roughplastic` (their diffuse part). Textures become a plain colour: a
//!   `checkerboard` its two colours' mean, a `bitmap` a colour from [`bitmap_colour`].
//!   Conductors reflect sR · F0 per channel with the normal-incidence Fresnel reflectance
//!   F0 = ((η − 1)² + k²) / ((η + 1)² + k²) (η, k relative to `extEta`); as a Lambertian
//!   surface of that albedo by default, or with [`Conductors::Glossy`] as a normalized Phong
//!   lobe of exponent n = 2/α² − 2 (Walter et al. 2007, eq. 22, Beckmann α ↔ Phong n).
//!   Anything else (e.g. `dielectric`) becomes white diffuse 0.8, with a warning.
//! * `<shape>`: `obj` (a file relative to the XML, loaded with [`load_obj`]) and `rectangle`
//!   (\[−1, 1\]² in the z = 0 plane, front +z), each with `toWorld`, a `<ref id>` or inline
//!   `<bsdf>`, an `area` emitter's `radiance`, and the flags `faceNormals` (drop the OBJ's
//!   `vn` normals) and `flipNormals`. Positions go through M, normals through M⁻ᵀ; a
//!   mirroring M (det < 0) reverses the winding so the front face (the emitting side) keeps
//!   its orientation. Missing OBJ files and other shape types are skipped with a warning.
//!
//! The XML itself is read by a small tokenizer: elements and attributes, comments, `<?…?>`
//! and `<!…>` skipped, the five predefined entities decoded.

use std::collections::HashMap;
use std::path::Path;

use irradiance_cache::glam::{Mat3, Mat4, Vec3};

use crate::camera::CameraPose;
use crate::material::Material;
use crate::scene::obj::load_obj;
use crate::scene::{SceneData, SceneFormat, Triangle};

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

/// One XML element: its name, attributes and child elements (text is ignored).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Element {
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
}

impl Element {
    /// The value of attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The child elements called `name`.
    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The first child with attribute `name` = `value`, e.g. `<float name="fov" …>`.
    fn property(&self, name: &str) -> Option<&Element> {
        self.children
            .iter()
            .find(|c| c.attribute("name") == Some(name))
    }

    fn float(&self, name: &str) -> Option<f32> {
        self.property(name)?.attribute("value")?.trim().parse().ok()
    }

    fn string(&self, name: &str) -> Option<&str> {
        self.property(name)?.attribute("value")
    }

    fn boolean(&self, name: &str) -> bool {
        self.string(name).is_some_and(|v| v.trim() == "true")
    }

    fn colour(&self, name: &str) -> Option<Vec3> {
        let p = self.property(name)?;
        match p.name.as_str() {
            "rgb" | "srgb" | "spectrum" | "float" => parse_colour(p.attribute("value")?),
            "texture" => Some(texture_colour(p)),
            _ => None,
        }
    }
}

/// Parses an XML document into its root element.
///
/// # Errors
/// A message for unbalanced or malformed tags.
pub fn parse_xml(text: &str) -> Result<Element, String> {
    let mut stack: Vec<Element> = vec![Element::default()];
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        rest = &rest[start..];
        let skip_to = |rest: &str, end: &str| {
            rest.find(end)
                .map(|i| i + end.len())
                .ok_or(format!("unterminated '{}'", &rest[..rest.len().min(20)]))
        };
        if rest.starts_with("<!--") {
            rest = &rest[skip_to(rest, "-->")?..];
        } else if rest.starts_with("<?") {
            rest = &rest[skip_to(rest, "?>")?..];
        } else if rest.starts_with("<!") {
            rest = &rest[skip_to(rest, ">")?..];
        } else if let Some(close) = rest.strip_prefix("</") {
            let end = close.find('>').ok_or("unterminated closing tag")?;
            let name = close[..end].trim();
            let element = stack.pop().filter(|_| !stack.is_empty());
            match element {
                Some(e) if e.name == name => stack
                    .last_mut()
                    .expect("the document element stays")
                    .children
                    .push(e),
                _ => return Err(format!("unexpected closing tag </{name}>")),
            }
            rest = &close[end + 1..];
        } else {
            let (element, self_closing, after) = open_tag(&rest[1..])?;
            if self_closing {
                stack
                    .last_mut()
                    .expect("the document element stays")
                    .children
                    .push(element);
            } else {
                stack.push(element);
            }
            rest = after;
        }
    }
    let mut document = stack.pop().filter(|_| stack.is_empty()).ok_or_else(|| {
        format!(
            "unclosed element <{}>",
            stack.last().map_or("", |e| e.name.as_str())
        )
    })?;
    match document.children.len() {
        1 => Ok(document.children.remove(0)),
        n => Err(format!("expected one document element, found {n}")),
    }
}

/// Reads `name a="v" …>` or `… />`: the element, whether it closes itself, the rest.
fn open_tag(s: &str) -> Result<(Element, bool, &str), String> {
    let name_end = s
        .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
        .ok_or("unterminated tag")?;
    let mut element = Element {
        name: s[..name_end].to_owned(),
        ..Element::default()
    };
    if element.name.is_empty() {
        return Err("empty tag name".into());
    }
    let mut rest = &s[name_end..];
    loop {
        rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix("/>") {
            return Ok((element, true, after));
        }
        if let Some(after) = rest.strip_prefix('>') {
            return Ok((element, false, after));
        }
        let eq = rest
            .find('=')
            .ok_or(format!("attribute without value in <{}>", element.name))?;
        let key = rest[..eq].trim().to_owned();
        let value = rest[eq + 1..].trim_start();
        let quote = value
            .chars()
            .next()
            .filter(|c| *c == '"' || *c == '\'')
            .ok_or(format!("unquoted attribute '{key}'"))?;
        let end = value[1..]
            .find(quote)
            .ok_or(format!("unterminated attribute '{key}'"))?;
        element
            .attributes
            .push((key, decode_entities(&value[1..1 + end])));
        rest = &value[end + 2..];
    }
}

fn decode_entities(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Numbers separated by commas and/or white space.
fn parse_numbers(s: &str) -> Option<Vec<f32>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().ok())
        .collect()
}

/// "r, g, b" or one grey value.
fn parse_colour(s: &str) -> Option<Vec3> {
    match parse_numbers(s)?[..] {
        [v] => Some(Vec3::splat(v)),
        [r, g, b] => Some(Vec3::new(r, g, b)),
        _ => None,
    }
}

fn parse_vec3_attribute(e: &Element, name: &str) -> Option<Vec3> {
    parse_numbers(e.attribute(name)?).and_then(|v| match v[..] {
        [x, y, z] => Some(Vec3::new(x, y, z)),
        _ => None,
    })
}

/// The plain colour standing in for a bitmap texture: for Veach Ajar's three textures a
/// colour chosen by eye for the material they depict (the images are not shipped), else
/// grey 0.5.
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

/// A texture's plain colour (see the module docs).
fn texture_colour(t: &Element) -> Vec3 {
    match t.attribute("type") {
        Some("bitmap") => bitmap_colour(t.string("filename").unwrap_or("")),
        Some("checkerboard") => {
            let a = t.colour("color0").unwrap_or(Vec3::splat(0.4));
            let b = t.colour("color1").unwrap_or(Vec3::splat(0.2));
            0.5 * (a + b)
        }
        _ => Vec3::splat(0.5),
    }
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

fn to_world(e: &Element) -> Result<Mat4, String> {
    e.children_named("transform")
        .find(|t| t.attribute("name") == Some("toWorld"))
        .map_or(Ok(Mat4::IDENTITY), transform)
}

/// Normal-incidence Fresnel reflectance of a conductor, per channel.
fn conductor_f0(eta: Vec3, k: Vec3) -> Vec3 {
    let one = Vec3::ONE;
    ((eta - one) * (eta - one) + k * k) / ((eta + one) * (eta + one) + k * k)
}

/// A `<bsdf>` as a material (see the module docs); warnings for what is approximated.
fn bsdf(e: &Element, name: &str, conductors: Conductors, warnings: &mut Vec<String>) -> Material {
    let kind = e.attribute("type").unwrap_or("");
    match kind {
        "twosided" => match e.children_named("bsdf").next() {
            Some(inner) => bsdf(inner, name, conductors, warnings),
            None => Material::default_white(),
        },
        "diffuse" | "roughdiffuse" => {
            Material::diffuse(name, e.colour("reflectance").unwrap_or(Vec3::splat(0.5)))
        }
        "plastic" | "roughplastic" => Material::diffuse(
            name,
            e.colour("diffuseReflectance").unwrap_or(Vec3::splat(0.5)),
        ),
        "conductor" | "roughconductor" => {
            let ext = e.float("extEta").unwrap_or(1.0).max(1e-3);
            // Mitsuba's default conductor is copper.
            let eta = e.colour("eta").unwrap_or(Vec3::new(0.2004, 0.9240, 1.1022)) / ext;
            let k = e.colour("k").unwrap_or(Vec3::new(3.9129, 2.4528, 2.1421)) / ext;
            let albedo =
                e.colour("specularReflectance").unwrap_or(Vec3::ONE) * conductor_f0(eta, k);
            let alpha = if kind == "conductor" {
                0.0
            } else {
                e.float("alpha").unwrap_or(0.1)
            };
            match conductors {
                Conductors::Diffuse => Material::diffuse(name, albedo),
                Conductors::Glossy => Material::glossy(
                    name,
                    Vec3::ZERO,
                    albedo,
                    (2.0 / (alpha * alpha).max(1e-4) - 2.0).clamp(1.0, 1e4),
                ),
            }
        }
        other => {
            warnings.push(format!(
                "bsdf '{name}' of type '{other}' is not supported: white diffuse 0.8"
            ));
            Material::diffuse(name, Vec3::splat(0.8))
        }
    }
}

/// Loads a Mitsuba 0.5 XML scene (see the module docs) with its camera and film aspect.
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
    let mut warnings = Vec::new();
    let mut data = SceneData {
        name: path.file_stem().map_or_else(
            || "mitsuba".to_owned(),
            |s| s.to_string_lossy().into_owned(),
        ),
        ..SceneData::default()
    };
    let mut by_id: HashMap<String, u32> = HashMap::new();
    // Warnings of named bsdfs, reported only if a shape uses them.
    let mut unused: HashMap<String, Vec<String>> = HashMap::new();

    for e in &root.children {
        match e.name.as_str() {
            "sensor" => {
                let (camera, resolution) = sensor(e)?;
                data.camera = Some(camera);
                data.resolution = Some(resolution);
            }
            "bsdf" => {
                let id = e.attribute("id").unwrap_or("bsdf").to_owned();
                let mut own = Vec::new();
                data.materials.push(bsdf(e, &id, conductors, &mut own));
                by_id.insert(id.clone(), data.materials.len() as u32 - 1);
                unused.insert(id, own);
            }
            "shape" => {
                if let Some(id) = e
                    .children_named("ref")
                    .next()
                    .and_then(|r| r.attribute("id"))
                {
                    warnings.extend(unused.remove(id).unwrap_or_default());
                }
                shape(e, dir, conductors, &mut data, &by_id, &mut warnings)?;
            }
            "integrator" => {}
            other => warnings.push(format!("<{other}> ignored")),
        }
    }
    if data.triangles.is_empty() {
        return Err(format!("{}: no triangles", path.display()));
    }
    Ok((data, warnings))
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

/// Appends the triangles of a `<shape>`.
fn shape(
    e: &Element,
    dir: &Path,
    conductors: Conductors,
    data: &mut SceneData,
    by_id: &HashMap<String, u32>,
    warnings: &mut Vec<String>,
) -> Result<(), String> {
    let m = to_world(e)?;
    let mut material = match (
        e.children_named("ref").next(),
        e.children_named("bsdf").next(),
    ) {
        (_, Some(inline)) => {
            data.materials
                .push(bsdf(inline, "inline", conductors, warnings));
            data.materials.len() as u32 - 1
        }
        (Some(r), None) => match r.attribute("id").and_then(|id| by_id.get(id)) {
            Some(&m) => m,
            None => {
                warnings.push(format!("unknown bsdf {:?}: white", r.attribute("id")));
                u32::MAX
            }
        },
        (None, None) => u32::MAX,
    };
    if material == u32::MAX {
        data.materials.push(Material::default_white());
        material = data.materials.len() as u32 - 1;
    }
    if let Some(emitter) = e.children_named("emitter").next() {
        if emitter.attribute("type") == Some("area") {
            let mut m = data.materials[material as usize].clone();
            m.name = format!("{}-emitter", m.name);
            m.emission = emitter.colour("radiance").unwrap_or(Vec3::ONE);
            data.materials.push(m);
            material = data.materials.len() as u32 - 1;
        } else {
            warnings.push(format!("emitter {:?} ignored", emitter.attribute("type")));
        }
    }

    let local: Vec<Triangle> = match e.attribute("type") {
        Some("obj") => {
            let file = dir.join(e.string("filename").unwrap_or(""));
            if !file.is_file() {
                warnings.push(format!("{}: missing, shape skipped", file.display()));
                return Ok(());
            }
            let (mesh, mesh_warnings) = load_obj(&file)?;
            warnings.extend(mesh_warnings);
            mesh.triangles
        }
        Some("rectangle") => {
            let c = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(x, y)| Vec3::new(x, y, 0.0));
            vec![[c[0], c[1], c[2]], [c[0], c[2], c[3]]]
                .into_iter()
                .map(|vertices| Triangle {
                    vertices,
                    normals: None,
                    material,
                    moving: false,
                })
                .collect()
        }
        other => {
            warnings.push(format!("shape type {other:?} not supported, skipped"));
            return Ok(());
        }
    };
    let face_normals = e.boolean("faceNormals");
    // Positions by M, normals by M⁻ᵀ; reverse the winding where M mirrors (or when asked).
    let normal_matrix = Mat3::from_mat4(m).inverse().transpose();
    let reverse = (Mat3::from_mat4(m).determinant() < 0.0) != e.boolean("flipNormals");
    for t in local {
        let mut vertices = t.vertices.map(|v| m.transform_point3(v));
        let mut normals = t
            .normals
            .filter(|_| !face_normals)
            .map(|n| n.map(|n| (normal_matrix * n).normalize_or_zero()));
        if reverse {
            vertices.swap(1, 2);
            if let Some(n) = &mut normals {
                n.swap(1, 2);
            }
        }
        data.triangles.push(Triangle {
            vertices,
            normals,
            material,
            moving: false,
        });
    }
    Ok(())
}
