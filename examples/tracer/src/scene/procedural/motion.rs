//! `motion`: a moving box.

use irradiance_cache::glam::Vec3;

use super::builder::{Builder, lamp, room_camera, white};
use crate::material::Material;
use crate::scene::{Motion, SceneData};

/// A 0.6 m box sliding 0.3 m along x over the shutter in a lit room.
pub fn motion() -> SceneData {
    let mut b = Builder::new("motion");
    let w = white(&mut b);
    let red = b.material(Material::diffuse("red", Vec3::new(0.63, 0.065, 0.05)));
    let green = b.material(Material::diffuse("green", Vec3::new(0.14, 0.45, 0.091)));
    let orange = b.material(Material::diffuse("orange", Vec3::new(0.8, 0.4, 0.1)));
    let light = lamp(&mut b, Vec3::new(16.0, 15.0, 13.0));
    b.room(
        Vec3::ZERO,
        Vec3::new(4.0, 3.0, 4.0),
        w,
        w,
        [red, green, w, w],
    );
    b.ceiling_light(Vec3::new(2.0, 2.999, 2.0), Vec3::new(1.0, 0.0, 1.0), light);
    b.cuboid(Vec3::new(2.9, 0.6, 3.1), Vec3::new(0.4, 0.6, 0.4), 0.3, w);
    b.moving = true;
    b.cuboid(
        Vec3::new(1.2, 0.3, 2.0),
        Vec3::new(0.3, 0.3, 0.3),
        0.2,
        orange,
    );
    let mut data = b.finish();
    data.motion = Some(Motion {
        translation: Vec3::new(0.3, 0.0, 0.0),
    });
    data.camera = Some(room_camera(0.8));
    data.suggested_spp = Some(32);
    data
}
