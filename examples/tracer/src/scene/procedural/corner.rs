//! `corner`: a narrow wedge.

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, lamp, white};
use crate::camera::CameraPose;
use crate::material::Material;
use crate::scene::SceneData;

/// Inner corners and a narrow (25°) wedge standing on the floor, opening towards the camera.
pub fn corner() -> SceneData {
    let mut b = Builder::new("corner");
    let w = white(&mut b);
    let red = b.material(Material::diffuse("red", Vec3::new(0.63, 0.065, 0.05)));
    let light = lamp(&mut b, Vec3::new(10.0, 9.4, 8.1));
    b.room(Vec3::ZERO, Vec3::new(4.0, 3.0, 4.0), w, w, [red, w, w, w]);
    b.ceiling_light(Vec3::new(2.0, 2.999, 2.0), Vec3::new(1.0, 0.0, 1.0), light);
    // The wedge: two 1.4 m panels from an apex near the back wall.
    let apex = Vec3::new(2.3, 0.0, 3.7);
    let half_angle = 12.5_f32.to_radians();
    for sign in [-1.0, 1.0] {
        let arm = Vec3::new(sign * half_angle.sin(), 0.0, -half_angle.cos()) * 1.4;
        let up = Vec3::Y * 1.6;
        b.quad([apex, apex + arm, apex + arm + up, apex + up], w);
    }
    // A block in the back corner (three more inner corners).
    b.cuboid(Vec3::new(0.4, 0.5, 3.6), Vec3::new(0.4, 0.5, 0.4), 0.0, w);
    let mut data = b.finish();
    data.camera = Some(CameraPose {
        eye: Vec3::new(2.3, 1.7, 0.2),
        target: Vec3::new(2.3, 0.5, 3.7),
        up: Vec3::Y,
        fov_degrees: 60.0,
    });
    data
}
