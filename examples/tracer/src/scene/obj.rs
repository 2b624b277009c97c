//! Wavefront OBJ/MTL: loading with tobj, and exporting a scene description.
//!
//! MTL mapping: Kd → Lambertian reflectance (default 0.8 white), Ks/Ns → normalized Phong
//! lobe (ignored for `illum 0` and `illum 1`, which have no highlight), Ke → emission.
//! Texture coordinates (`vt`) are kept per vertex with v flipped (v = 0 at the image's top,
//! as Mitsuba's `flipTexCoords` does by default); MTL texture maps are not read.
//! Faces without a material, and every face of an OBJ whose MTL is missing, get the default
//! white diffuse material.

use std::fmt::Write as _;
use std::path::Path;

use irradiance_cache::glam::{Vec2, Vec3};

use crate::material::Material;
use crate::scene::{SceneData, SceneFormat, Triangle};

/// Wavefront OBJ/MTL ([`load_obj`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Obj;

impl SceneFormat for Obj {
    fn load(&self, path: &Path) -> Result<(SceneData, Vec<String>), String> {
        load_obj(path)
    }
}

/// Loads an OBJ file (and its MTL, if any) as a static scene without a sky or camera.
///
/// # Errors
/// A message if the OBJ cannot be read or parsed. A missing or broken MTL is not an
/// error: it is reported in the returned warnings and the default material is used.
pub fn load_obj(path: &Path) -> Result<(SceneData, Vec<String>), String> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) =
        tobj::load_obj(path, &options).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut warnings = Vec::new();
    let mut scene_materials: Vec<Material> = match materials {
        Ok(list) => list.iter().map(convert_material).collect(),
        Err(e) => {
            warnings.push(format!(
                "{}: material library not loaded ({e}); using a white diffuse material",
                path.display()
            ));
            Vec::new()
        }
    };
    let default_material = scene_materials.len() as u32;
    scene_materials.push(Material::default_white());

    let mut triangles = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let position = |i: u32| {
            let i = 3 * i as usize;
            Vec3::new(
                mesh.positions[i],
                mesh.positions[i + 1],
                mesh.positions[i + 2],
            )
        };
        let has_normals = mesh.normals.len() == mesh.positions.len();
        let normal = |i: u32| {
            let i = 3 * i as usize;
            Vec3::new(mesh.normals[i], mesh.normals[i + 1], mesh.normals[i + 2])
        };
        let has_uvs =
            !mesh.texcoords.is_empty() && mesh.texcoords.len() / 2 == mesh.positions.len() / 3;
        // v flipped: OBJ's v runs up the image, the textures' down (Mitsuba's flipTexCoords).
        let uv = |i: u32| {
            let i = 2 * i as usize;
            Vec2::new(mesh.texcoords[i], 1.0 - mesh.texcoords[i + 1])
        };
        let material = mesh
            .material_id
            .map_or(default_material, |m| (m as u32).min(default_material));
        for face in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [face[0], face[1], face[2]];
            triangles.push(Triangle {
                vertices: [position(a), position(b), position(c)],
                normals: has_normals.then(|| [normal(a), normal(b), normal(c)]),
                uvs: has_uvs.then(|| [uv(a), uv(b), uv(c)]),
                material,
                moving: false,
            });
        }
    }
    if triangles.is_empty() {
        return Err(format!("{}: no triangles", path.display()));
    }
    let name = path
        .file_stem()
        .map_or_else(|| "obj".to_owned(), |s| s.to_string_lossy().into_owned());
    Ok((
        SceneData {
            name,
            materials: scene_materials,
            triangles,
            ..SceneData::default()
        },
        warnings,
    ))
}

fn convert_material(m: &tobj::Material) -> Material {
    let vec = |v: Option<[f32; 3]>| v.map(Vec3::from_array);
    let has_highlight = !matches!(m.illumination_model, Some(0 | 1));
    let emission = vec(m.emissive)
        .or_else(|| m.unknown_param.get("Ke").and_then(|s| parse_vec3(s)))
        .unwrap_or(Vec3::ZERO);
    Material {
        name: m.name.clone(),
        diffuse: vec(m.diffuse).unwrap_or(Vec3::splat(0.8)),
        specular: if has_highlight {
            vec(m.specular).unwrap_or(Vec3::ZERO)
        } else {
            Vec3::ZERO
        },
        exponent: m.shininess.unwrap_or(0.0),
        emission,
        diffuse_texture: None,
        dielectric: None,
    }
    .energy_conserving()
}

fn parse_vec3(s: &str) -> Option<Vec3> {
    let v: Vec<f32> = s
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    match v[..] {
        [x] => Some(Vec3::splat(x)),
        [x, y, z] => Some(Vec3::new(x, y, z)),
        _ => None,
    }
}

/// Writes `scene` as `path` (OBJ) and the MTL beside it (same stem). The moving object, if
/// any, is written at t = 0 as the object `moving`, its motion in a comment.
///
/// # Errors
/// I/O errors.
pub fn export_obj(scene: &SceneData, path: &Path) -> std::io::Result<()> {
    let mtl_path = path.with_extension("mtl");
    let mtl_name = mtl_path
        .file_name()
        .map_or_else(|| "scene.mtl".into(), |s| s.to_string_lossy().into_owned());

    let mut mtl = format!("# Materials of scene '{}'\n", scene.name);
    for m in &scene.materials {
        let v = |v: Vec3| format!("{} {} {}", v.x, v.y, v.z);
        let _ = write!(
            mtl,
            "\nnewmtl {}\nKd {}\nKs {}\nNs {}\nKe {}\nillum {}\n",
            m.name,
            v(m.diffuse),
            v(m.specular),
            m.exponent,
            v(m.emission),
            if m.is_glossy() { 2 } else { 1 }
        );
    }

    let mut obj = format!(
        "# Scene '{}' exported by the irradiance-cache example tracer\nmtllib {mtl_name}\n",
        scene.name
    );
    let (mut v_count, mut n_count) = (0usize, 0usize);
    for moving in [false, true] {
        let group: Vec<&Triangle> = scene
            .triangles
            .iter()
            .filter(|t| t.moving == moving)
            .collect();
        if group.is_empty() {
            continue;
        }
        if moving {
            let t = scene.motion.map_or(Vec3::ZERO, |m| m.translation);
            let _ = writeln!(
                obj,
                "\n# Moves by ({} {} {}) over the shutter; written at t = 0.\no moving",
                t.x, t.y, t.z
            );
        } else {
            obj.push_str("\no static\n");
        }
        let mut current = u32::MAX;
        for t in group {
            if t.material != current {
                current = t.material;
                let name = scene
                    .materials
                    .get(current as usize)
                    .map_or("default", |m| m.name.as_str());
                let _ = writeln!(obj, "usemtl {name}");
            }
            for v in t.vertices {
                let _ = writeln!(obj, "v {} {} {}", v.x, v.y, v.z);
            }
            if let Some(normals) = t.normals {
                for n in normals {
                    let _ = writeln!(obj, "vn {} {} {}", n.x, n.y, n.z);
                }
                let _ = writeln!(
                    obj,
                    "f {a}//{d} {b}//{e} {c}//{f}",
                    a = v_count + 1,
                    b = v_count + 2,
                    c = v_count + 3,
                    d = n_count + 1,
                    e = n_count + 2,
                    f = n_count + 3
                );
                n_count += 3;
            } else {
                let _ = writeln!(obj, "f {} {} {}", v_count + 1, v_count + 2, v_count + 3);
            }
            v_count += 3;
        }
    }
    std::fs::write(&mtl_path, mtl)?;
    std::fs::write(path, obj)
}
