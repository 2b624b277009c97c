//! Mitsuba `<shape>`s as triangles: `obj`, `rectangle` and `disk`, with their materials and
//! area emitters.

use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

use irradiance_cache::glam::{Mat3, Vec3};

use super::bsdf::{BsdfContext, bsdf};
use super::to_world;
use super::xml::Element;
use crate::material::Material;
use crate::scene::obj::load_obj;
use crate::scene::{SceneData, Triangle};

/// Segments of the triangle fan that stands for a `disk`.
pub const DISK_SEGMENTS: usize = 64;

/// The unit disk in the z = 0 plane (front +z) as a fan of [`DISK_SEGMENTS`] triangles around
/// its centre. The fan's polygon is scaled by √(π / (N/2 · sin(2π/N))) so that its area is
/// exactly the disk's π (an emitter keeps its power).
pub fn unit_disk() -> Vec<[Vec3; 3]> {
    let n = DISK_SEGMENTS as f32;
    let radius = (PI / (0.5 * n * (TAU / n).sin())).sqrt();
    let rim = |i: usize| {
        let phi = TAU * i as f32 / n;
        Vec3::new(radius * phi.cos(), radius * phi.sin(), 0.0)
    };
    (0..DISK_SEGMENTS)
        .map(|i| [Vec3::ZERO, rim(i), rim(i + 1)])
        .collect()
}

/// The square \[−1, 1\]² in the z = 0 plane, front +z, as two triangles.
fn unit_rectangle() -> Vec<[Vec3; 3]> {
    let c = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vec3::new(x, y, 0.0));
    vec![[c[0], c[1], c[2]], [c[0], c[2], c[3]]]
}

/// The material of a `<shape>`: its inline `<bsdf>` or `<ref id>` (white without either),
/// as an emitter of the `area` emitter's `radiance` if it has one.
fn shape_material(
    e: &Element,
    ctx: &mut BsdfContext<'_>,
    data: &mut SceneData,
    by_id: &HashMap<String, u32>,
    notes: &mut Vec<String>,
    warnings: &mut Vec<String>,
) -> u32 {
    let push = |data: &mut SceneData, m: Material| {
        data.materials.push(m);
        data.materials.len() as u32 - 1
    };
    let inline = e.children_named("bsdf").next();
    let reference = e
        .children_named("ref")
        .next()
        .and_then(|r| r.attribute("id"));
    let material = match (inline, reference) {
        (Some(inline), _) => {
            let m = bsdf(inline, "inline", ctx, notes, warnings);
            push(data, m)
        }
        (None, Some(id)) => match by_id.get(id) {
            Some(&m) => m,
            None => {
                warnings.push(format!("unknown bsdf {id:?}: white"));
                push(data, Material::default_white())
            }
        },
        (None, None) => push(data, Material::default_white()),
    };
    let Some(emitter) = e.children_named("emitter").next() else {
        return material;
    };
    if emitter.attribute("type") != Some("area") {
        warnings.push(format!("emitter {:?} ignored", emitter.attribute("type")));
        return material;
    }
    let mut m = data.materials[material as usize].clone();
    m.name = format!("{}-emitter", m.name);
    m.emission = emitter
        .plain_colour("radiance")
        .unwrap_or(Vec3::ONE)
        .max(Vec3::ZERO);
    push(data, m)
}

/// Appends the triangles of a `<shape>`.
pub(super) fn shape(
    e: &Element,
    ctx: &mut BsdfContext<'_>,
    data: &mut SceneData,
    by_id: &HashMap<String, u32>,
    notes: &mut Vec<String>,
    warnings: &mut Vec<String>,
) -> Result<(), String> {
    let m = to_world(e)?;
    let plain = |vertices| Triangle {
        vertices,
        normals: None,
        uvs: None,
        material: 0,
        moving: false,
    };
    let local: Vec<Triangle> = match e.attribute("type") {
        Some("obj") => {
            let file = ctx.dir.join(e.string("filename").unwrap_or(""));
            if !file.is_file() {
                warnings.push(format!("{}: missing, shape skipped", file.display()));
                return Ok(());
            }
            let (mesh, mesh_warnings) = load_obj(&file)?;
            warnings.extend(mesh_warnings);
            mesh.triangles
        }
        Some("rectangle") => unit_rectangle().into_iter().map(plain).collect(),
        Some("disk") => unit_disk().into_iter().map(plain).collect(),
        other => {
            warnings.push(format!("shape type {other:?} not supported, skipped"));
            return Ok(());
        }
    };
    let material = shape_material(e, ctx, data, by_id, notes, warnings);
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
        let mut uvs = t.uvs;
        if reverse {
            vertices.swap(1, 2);
            if let Some(n) = &mut normals {
                n.swap(1, 2);
            }
            if let Some(uv) = &mut uvs {
                uv.swap(1, 2);
            }
        }
        data.triangles.push(Triangle {
            vertices,
            normals,
            uvs,
            material,
            moving: false,
        });
    }
    Ok(())
}
