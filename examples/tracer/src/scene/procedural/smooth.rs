//! `smooth`: coarse meshes with vertex normals.

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, white};
use crate::camera::CameraPose;
use crate::light::Sky;
use crate::material::Material;
use crate::scene::SceneData;

/// Coarse meshes with vertex normals in a room lit by the sky through a roof opening: a
/// 12 × 6 sphere, a 16 × 8 torus and an 8-segment arch, whose shading normals differ from
/// the face normals by up to ≈ 15–25°, and a room and a pedestal whose normals are averaged
/// across their edges (up to 54.7°, as in many exported models). The scene on which `ic` and
/// `path` must estimate the same integral with shading normals
/// (`examples/tracer/tests/render_smooth_normals.rs`).
pub fn smooth() -> SceneData {
    let mut b = Builder::new("smooth");
    let w = white(&mut b);
    let clay = b.material(Material::diffuse("clay", Vec3::new(0.7, 0.45, 0.3)));
    let (size, height) = (4.0, 3.0);
    // Floor and walls with averaged normals at every concave edge (the room's own ceiling
    // face is dropped); the flat ceiling leaves an opening [1, 3] × [1, 3].
    b.averaged_box(Vec3::ZERO, Vec3::new(size, height, size), true, w);
    b.data
        .triangles
        .retain(|t| t.vertices.iter().any(|v| v.y < height));
    let (o0, o1) = (1.0, 3.0);
    for (a, c) in [
        (Vec3::new(0.0, height, 0.0), Vec3::new(size, height, o0)),
        (Vec3::new(0.0, height, o1), Vec3::new(size, height, size)),
        (Vec3::new(0.0, height, o0), Vec3::new(o0, height, o1)),
        (Vec3::new(o1, height, o0), Vec3::new(size, height, o1)),
    ] {
        b.plane(a, c, -Vec3::Y, w);
    }
    b.sphere(Vec3::new(1.2, 0.6, 2.6), 0.6, 12, 6, clay);
    b.torus(Vec3::new(2.9, 0.25, 2.4), 0.55, 0.25, 16, 8, w);
    b.arch(Vec3::new(2.0, 0.0, 3.4), 1.6, 0.25, 0.4, 8, clay);
    b.averaged_box(Vec3::new(2.7, 0.0, 0.9), Vec3::new(3.5, 0.8, 1.5), false, w);
    let mut data = b.finish();
    data.sky = Some(Sky {
        radiance: Vec3::new(2.0, 2.3, 2.8),
        sun: None,
    });
    data.camera = Some(CameraPose {
        eye: Vec3::new(2.0, 1.6, 0.2),
        target: Vec3::new(2.0, 0.6, 2.8),
        up: Vec3::Y,
        fov_degrees: 65.0,
    });
    data
}
